// A small software rasterizer for previewing shell fur: perspective-correct
// attribute interpolation, depth test, alpha test / alpha blending. It plays
// the role of fur.vert + fur.frag on the CPU so the example can write PNGs
// without a GPU.
#ifndef PELT_EXAMPLES_FUR_RASTER_HPP
#define PELT_EXAMPLES_FUR_RASTER_HPP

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
    glm::vec3 s[3];
    float inv_w[3];
    for (int k = 0; k < 3; ++k) {
        if (v[k]->clip.w <= 1e-4f) return;
        inv_w[k] = 1.0f / v[k]->clip.w;
        const glm::vec3 ndc = glm::vec3(v[k]->clip) * inv_w[k];
        s[k] = glm::vec3((ndc.x * 0.5f + 0.5f) * fb.width, (0.5f - ndc.y * 0.5f) * fb.height, ndc.z);
    }
    const float area = (s[1].x - s[0].x) * (s[2].y - s[0].y) - (s[1].y - s[0].y) * (s[2].x - s[0].x);
    if (std::fabs(area) < 1e-12f) return;
    const int x0 = std::max(0, int(std::floor(std::min({s[0].x, s[1].x, s[2].x}))));
    const int x1 = std::min(fb.width - 1, int(std::ceil(std::max({s[0].x, s[1].x, s[2].x}))));
    const int y0 = std::max(0, int(std::floor(std::min({s[0].y, s[1].y, s[2].y}))));
    const int y1 = std::min(fb.height - 1, int(std::ceil(std::max({s[0].y, s[1].y, s[2].y}))));
    const float inv_area = 1.0f / area;
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
            const float px = x + 0.5f, py = y + 0.5f;
            float w0 = ((s[1].x - px) * (s[2].y - py) - (s[1].y - py) * (s[2].x - px)) * inv_area;
            float w1 = ((s[2].x - px) * (s[0].y - py) - (s[2].y - py) * (s[0].x - px)) * inv_area;
            float w2 = 1.0f - w0 - w1;
            if (w0 < 0 || w1 < 0 || w2 < 0) continue;
            const float z = w0 * s[0].z + w1 * s[1].z + w2 * s[2].z;
            const std::size_t p = std::size_t(y) * fb.width + x;
            if (z > fb.depth[p]) continue;
            // Perspective-correct weights.
            float q0 = w0 * inv_w[0], q1 = w1 * inv_w[1], q2 = w2 * inv_w[2];
            const float qs = 1.0f / (q0 + q1 + q2);
            q0 *= qs;
            q1 *= qs;
            q2 *= qs;
            fragment_in f;
            f.uv = q0 * a.uv + q1 * b.uv + q2 * c.uv;
            f.normal = q0 * a.normal + q1 * b.normal + q2 * c.normal;
            f.tangent = q0 * a.tangent + q1 * b.tangent + q2 * c.tangent;
            f.world = q0 * a.world + q1 * b.world + q2 * c.world;
            f.x = x;
            f.y = y;
            const fragment_out o = shade(f);
            if (!o.keep) continue;
            if (o.alpha >= 1.0f) {
                fb.color[p] = o.rgb;
            } else {
                fb.color[p] = o.rgb * o.alpha + fb.color[p] * (1.0f - o.alpha);
            }
            if (o.write_depth) fb.depth[p] = z;
        }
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
