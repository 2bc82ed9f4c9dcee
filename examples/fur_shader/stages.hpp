// The shader stages of fur_shader's CPU preview: what fur.vert hands on
// (clip position and attributes), perspective-correct attribute
// interpolation, depth test, alpha test / alpha blending. It plays the role
// of fur.vert + fur.frag on the CPU so the example can write PNGs without a
// GPU; the pixels are walked by the examples' one rasterizer,
// common/raster.hpp.
#ifndef PELT_EXAMPLES_FUR_STAGES_HPP
#define PELT_EXAMPLES_FUR_STAGES_HPP

#include "common/raster.hpp"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace fur_preview {

struct framebuffer {
    int width = 0, height = 0;
    std::vector<glm::vec3> color;
    std::vector<float> depth;
    framebuffer(int w, int h) : width(w), height(h), color(std::size_t(w) * h), depth(std::size_t(w) * h, 1e30f) {}
};

/// What the vertex stage hands to the rasterizer.
struct vertex_out {
    glm::vec4 clip;       // clip-space position
    glm::vec2 uv;
    glm::vec3 normal, tangent, world;
};

/// Interpolated fragment inputs.
struct fragment_in {
    glm::vec2 uv;
    glm::vec3 normal, tangent, world;
    int x, y;
};

/// What the fragment stage returns.
struct fragment_out {
    bool keep = false;
    glm::vec3 rgb{0.0f};
    float alpha = 1.0f;     // 1: opaque (replace), < 1: blend over
    bool write_depth = true;
};

inline glm::mat4 perspective(float fovy, float aspect, float znear, float zfar) {
    const float f = 1.0f / std::tan(fovy / 2);
    glm::mat4 m(0.0f);
    m[0][0] = f / aspect;
    m[1][1] = f;
    m[2][2] = (zfar + znear) / (znear - zfar);
    m[2][3] = -1.0f;
    m[3][2] = 2 * zfar * znear / (znear - zfar);
    return m;
}

inline glm::mat4 look_at(const glm::vec3& eye, const glm::vec3& target, const glm::vec3& up) {
    const glm::vec3 f = glm::normalize(target - eye), s = glm::normalize(glm::cross(f, up)), u = glm::cross(s, f);
    glm::mat4 m(1.0f);
    m[0][0] = s.x; m[1][0] = s.y; m[2][0] = s.z;
    m[0][1] = u.x; m[1][1] = u.y; m[2][1] = u.z;
    m[0][2] = -f.x; m[1][2] = -f.y; m[2][2] = -f.z;
    m[3][0] = -glm::dot(s, eye);
    m[3][1] = -glm::dot(u, eye);
    m[3][2] = glm::dot(f, eye);
    return m;
}

/// Rasterize one triangle (both faces). Triangles with a vertex behind the
/// near plane are skipped (the preview camera never gets that close).
template <class Shade>
void draw_triangle(framebuffer& fb, const vertex_out& a, const vertex_out& b, const vertex_out& c, Shade&& shade) {
    const vertex_out* v[3] = {&a, &b, &c};
    glm::vec3 s[3];  // x, y in pixels, z = 1/w
    float ndc_z[3];
    for (int k = 0; k < 3; ++k) {
        if (v[k]->clip.w <= 1e-4f) return;
        const float inv_w = 1.0f / v[k]->clip.w;
        const glm::vec3 ndc = glm::vec3(v[k]->clip) * inv_w;
        s[k] = glm::vec3((ndc.x * 0.5f + 0.5f) * fb.width, (0.5f - ndc.y * 0.5f) * fb.height, inv_w);
        ndc_z[k] = ndc.z;
    }
    raster::scan_triangle(s[0], s[1], s[2], 0, fb.width, 0, fb.height, [&](const raster::fragment& q) {
        // Window depth is linear in screen space.
        const float z = q.w0 * ndc_z[0] + q.w1 * ndc_z[1] + q.w2 * ndc_z[2];
        const std::size_t p = std::size_t(q.y) * fb.width + q.x;
        if (z > fb.depth[p]) return;
        fragment_in f;
        f.uv = q.q0 * a.uv + q.q1 * b.uv + q.q2 * c.uv;
        f.normal = q.q0 * a.normal + q.q1 * b.normal + q.q2 * c.normal;
        f.tangent = q.q0 * a.tangent + q.q1 * b.tangent + q.q2 * c.tangent;
        f.world = q.q0 * a.world + q.q1 * b.world + q.q2 * c.world;
        f.x = q.x;
        f.y = q.y;
        const fragment_out o = shade(f);
        if (!o.keep) return;
        if (o.alpha >= 1.0f) {
            fb.color[p] = o.rgb;
        } else {
            fb.color[p] = o.rgb * o.alpha + fb.color[p] * (1.0f - o.alpha);
        }
        if (o.write_depth) fb.depth[p] = z;
    });
}

/// Bilinear RGBA lookup with repeat wrapping; RGB is averaged over texels
/// that carry a strand (alpha > 0) so strand edges do not darken to black.
inline glm::vec4 sample_rgba8(const std::uint8_t* px, std::uint32_t w, std::uint32_t h, glm::vec2 uv) {
    const float fx = uv.x * w - 0.5f, fy = uv.y * h - 0.5f;
    const float x0f = std::floor(fx), y0f = std::floor(fy);
    const float tx = fx - x0f, ty = fy - y0f;
    const long xi = long(x0f), yi = long(y0f);
    glm::vec3 rgb(0.0f);
    float alpha = 0.0f, wsum = 0.0f;
    for (int k = 0; k < 4; ++k) {
        const long xx = ((xi + (k & 1)) % long(w) + long(w)) % long(w);
        const long yy = ((yi + (k >> 1)) % long(h) + long(h)) % long(h);
        const std::uint8_t* t = px + (std::size_t(yy) * w + std::size_t(xx)) * 4;
        const float wt = ((k & 1) ? tx : 1 - tx) * ((k >> 1) ? ty : 1 - ty);
        alpha += wt * t[3] / 255.0f;
        if (t[3] > 0) {
            rgb += wt * glm::vec3(t[0], t[1], t[2]) / 255.0f;
            wsum += wt;
        }
    }
    if (wsum > 0) rgb /= wsum;
    return glm::vec4(rgb, alpha);
}

}  // namespace fur_preview

#endif
