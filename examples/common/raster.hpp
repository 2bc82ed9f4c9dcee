// examples/common/raster.hpp - the examples' one software rasterizer.
//
// The core is scan_triangle: it walks the pixel centres a screen triangle
// covers (edges included, a row span at a time) and hands each one, with its
// screen-space and perspective-correct barycentric weights, to the caller's
// fragment function, which does the depth test and the shading. Every
// software preview the examples write is drawn through it:
//   - canvas (below): orthographic or perspective camera around meshes,
//     z-buffer, Lambert shading (two-sided, back faces tinted), optional
//     wireframe, per-region colors and a cut plane; several meshes and
//     side-by-side viewports in one picture, written as PNG through
//     common/png.hpp;
//   - fur_shader's CPU stand-in for fur.vert/fur.frag (alpha test, blending);
//   - pelt-creature's own preview renderer (textures, mip levels, the web
//     viewer's lights, supersampling, row bands through the job hook).
//
// Usage:
//   raster::canvas c(800, 600);
//   raster::view v; v.yaw_deg = 30; v.pitch_deg = 15;
//   c.frame(bounds_min, bounds_max, v);          // orthographic, fitted
//   c.draw(mesh, raster::style{});               // any pelt::mesh
//   raster::camera cam; cam.eye = ...; cam.target = ...;
//   c.look(cam, 0, 400);                         // perspective, left half
//   c.write_png("out.png");
//   raster::render_mesh_png("out.png", mesh, v); // one call
#ifndef PELT_EXAMPLES_COMMON_RASTER_HPP
#define PELT_EXAMPLES_COMMON_RASTER_HPP

#include "pelt/core/mesh.hpp"

#include "png.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

namespace raster {

/// A pixel centre inside a triangle, as scan_triangle hands it over.
struct fragment {
    int x = 0, y = 0;
    float w0 = 0, w1 = 0, w2 = 0;  ///< screen-space barycentric weights of a, b, c (sum 1)
    float q0 = 0, q1 = 0, q2 = 0;  ///< perspective-correct weights (equal to w* when every z is 1)
    float inv_w = 0;               ///< w0 a.z + w1 b.z + w2 c.z: 1/w for a perspective view
};

/// Twice the signed area of a screen triangle; with y down, a triangle that
/// is counter-clockwise in the view has a negative area.
inline float signed_area(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
    return (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
}

/// Calls frag(const fragment&) for every pixel centre (x + 0.5, y + 0.5),
/// x in [col0, col1) and y in [row0, row1), inside the screen triangle a, b,
/// c (x, y in pixels with y down; z is 1/w of a perspective view, larger is
/// nearer, or 1 for an orthographic one). Both windings are drawn; pixels on
/// an edge belong to both triangles. A degenerate triangle draws nothing.
template <class Frag>
void scan_triangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, int col0, int col1, int row0, int row1,
                   Frag&& frag) {
    const float area = signed_area(a, b, c);
    if (!(std::fabs(area) > 1e-12f)) return;
    const int x0 = std::max(col0, int(std::floor(std::min({a.x, b.x, c.x}))));
    const int x1 = std::min(col1 - 1, int(std::ceil(std::max({a.x, b.x, c.x}))));
    const int y0 = std::max(row0, int(std::floor(std::min({a.y, b.y, c.y}))));
    const int y1 = std::min(row1 - 1, int(std::ceil(std::max({a.y, b.y, c.y}))));
    if (x0 > x1 || y0 > y1) return;
    const float inv_area = 1.0f / area;
    // w0, w1, w2 are linear in x along a row: w_i = alpha_i + beta_i * px.
    const float beta0 = (b.y - c.y) * inv_area, beta1 = (c.y - a.y) * inv_area, beta2 = -beta0 - beta1;
    fragment f;
    for (int y = y0; y <= y1; ++y) {
        const float py = float(y) + 0.5f;
        const float alpha0 = (b.x * (c.y - py) - c.x * (b.y - py)) * inv_area;
        const float alpha1 = (c.x * (a.y - py) - a.x * (c.y - py)) * inv_area;
        const float alpha2 = 1.0f - alpha0 - alpha1;
        // The span of the row inside all three edges (one pixel of slack; each
        // pixel is still tested exactly below).
        float lo = float(x0), hi = float(x1) + 1.0f;
        bool empty = false;
        auto clip = [&](float al, float be) {
            if (be > 0.0f)
                lo = std::max(lo, -al / be - 1.0f);
            else if (be < 0.0f)
                hi = std::min(hi, -al / be + 1.0f);
            else if (al < 0.0f)
                empty = true;
        };
        clip(alpha0, beta0);
        clip(alpha1, beta1);
        clip(alpha2, beta2);
        if (empty || lo > hi) continue;
        const int xs = std::max(x0, int(std::floor(lo))), xe = std::min(x1, int(std::ceil(hi)));
        f.y = y;
        for (int x = xs; x <= xe; ++x) {
            const float px = float(x) + 0.5f;
            const float w0 = alpha0 + beta0 * px, w1 = alpha1 + beta1 * px;
            const float w2 = 1.0f - w0 - w1;
            if (w0 < 0.0f || w1 < 0.0f || w2 < 0.0f) continue;
            f.x = x;
            f.w0 = w0, f.w1 = w1, f.w2 = w2;
            f.inv_w = w0 * a.z + w1 * b.z + w2 * c.z;
            f.q0 = w0 * a.z / f.inv_w;
            f.q1 = w1 * b.z / f.inv_w;
            f.q2 = 1.0f - f.q0 - f.q1;
            frag(static_cast<const fragment&>(f));
        }
    }
}

/// Orthographic view around a box, fitted by canvas::frame.
struct view {
    float yaw_deg = 30.0f;    ///< rotation about +y (0: looking along -z at the front)
    float pitch_deg = 10.0f;  ///< rotation about the camera's x axis (positive looks down)
    float margin = 0.06f;     ///< fraction of the image left around the fitted bounds
    int width = 800, height = 600;
};

/// Perspective camera, set by canvas::look.
struct camera {
    glm::vec3 eye{0, 0, 1}, target{0, 0, 0}, up{0, 1, 0};
    float fov_deg = 35.0f;  ///< vertical field of view
};

struct style {
    glm::vec3 color{0.80f, 0.66f, 0.52f};
    bool wireframe = false;
    glm::vec3 wire_color{0.15f, 0.12f, 0.10f};
    bool region_colors = false;  ///< color by mesh.regions (a fixed palette)
    float opacity = 1.0f;        ///< < 1: blended over what is already drawn (no depth write)
    /// Cut plane: when set, triangles with a vertex where
    /// dot(cut_normal, p) > cut_offset are left out (what is inside shows).
    bool cut = false;
    glm::vec3 cut_normal{1, 0, 0};
    float cut_offset = 0.0f;
};

inline glm::vec3 palette(std::uint32_t i) {
    static const float p[12][3] = {{0.85f, 0.70f, 0.55f}, {0.40f, 0.60f, 0.90f}, {0.90f, 0.40f, 0.40f}, {0.50f, 0.80f, 0.45f},
                                   {0.90f, 0.80f, 0.30f}, {0.70f, 0.50f, 0.85f}, {0.35f, 0.80f, 0.80f}, {0.95f, 0.60f, 0.25f},
                                   {0.60f, 0.60f, 0.60f}, {0.80f, 0.45f, 0.65f}, {0.55f, 0.45f, 0.30f}, {0.30f, 0.50f, 0.40f}};
    return glm::vec3(p[i % 12][0], p[i % 12][1], p[i % 12][2]);
}

class canvas {
public:
    canvas(int w, int h, glm::vec3 background = glm::vec3(0.96f, 0.96f, 0.97f))
        : w_(w), h_(h), vx1_(w), rgb_(std::size_t(w) * std::size_t(h), background),
          depth_(std::size_t(w) * std::size_t(h), std::numeric_limits<float>::infinity()) {}

    int width() const { return w_; }
    int height() const { return h_; }

    /// Orthographic: fit the camera so the box [lo, hi] fills the viewport
    /// [x0, x0 + vw) x [0, h) (vw < 0: the whole width); drawing is clipped
    /// to the viewport.
    void frame(const glm::vec3& lo, const glm::vec3& hi, const view& v, int x0 = 0, int vw = -1) {
        set_viewport(x0, vw);
        perspective_ = false;
        const float y = v.yaw_deg * 0.017453292f, p = v.pitch_deg * 0.017453292f;
        const float cy = std::cos(y), sy = std::sin(y), cp = std::cos(p), sp = std::sin(p);
        // Yaw about +y, then pitch about +x; the camera looks along -z.
        right_ = glm::vec3(cy, 0.0f, sy);
        up_ = glm::vec3(sp * sy, cp, -sp * cy);
        back_ = glm::vec3(-cp * sy, sp, cp * cy);
        float mnx = 1e30f, mxx = -1e30f, mny = 1e30f, mxy = -1e30f;
        for (int c = 0; c < 8; ++c) {
            const glm::vec3 q((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
            const float qx = glm::dot(right_, q), qy = glm::dot(up_, q);
            mnx = std::min(mnx, qx), mxx = std::max(mxx, qx), mny = std::min(mny, qy), mxy = std::max(mxy, qy);
        }
        const float sx = float(vx1_ - vx0_) * (1.0f - 2.0f * v.margin) / std::max(mxx - mnx, 1e-9f);
        const float sy2 = float(h_) * (1.0f - 2.0f * v.margin) / std::max(mxy - mny, 1e-9f);
        scale_ = std::min(sx, sy2);
        cx_ = 0.5f * (mnx + mxx);
        cy_ = 0.5f * (mny + mxy);
        ox_ = 0.5f * float(vx0_ + vx1_);
        oy_ = 0.5f * float(h_);
    }

    /// Perspective: look through `cam` into the viewport [x0, x0 + vw) x [0, h)
    /// (vw < 0: the whole width); drawing is clipped to the viewport.
    void look(const camera& cam, int x0 = 0, int vw = -1) {
        set_viewport(x0, vw);
        perspective_ = true;
        const glm::vec3 f = glm::normalize(cam.target - cam.eye);
        right_ = glm::normalize(glm::cross(f, cam.up));
        up_ = glm::cross(right_, f);
        back_ = -f;
        eye_ = cam.eye;
        scale_ = 0.5f * float(h_) / std::tan(0.5f * cam.fov_deg * 0.017453292f);  // focal length in pixels
        ox_ = 0.5f * float(vx0_ + vx1_);
        oy_ = 0.5f * float(h_);
    }

    void draw(const pelt::mesh& m, const style& st = {}) {
        // In view space (x right, y up, z toward the viewer): from the upper left, in front.
        const glm::vec3 light = glm::normalize(glm::vec3(-0.4f, 0.6f, 1.0f));
        std::vector<glm::vec3> sp(m.positions.size()), vp(m.positions.size());
        std::vector<char> visible(m.positions.size(), 1);
        for (std::size_t i = 0; i < m.positions.size(); ++i) {
            const glm::vec3 d = perspective_ ? m.positions[i] - eye_ : m.positions[i];
            const glm::vec3 q(glm::dot(right_, d), glm::dot(up_, d), glm::dot(back_, d));
            vp[i] = q;
            if (perspective_) {
                // z = 1/distance in front of the camera; the depth buffer keeps -z (smaller is nearer).
                const float dist = -q.z;
                if (!(dist > 1e-6f)) {
                    visible[i] = 0;
                    continue;
                }
                sp[i] = glm::vec3(ox_ + scale_ * q.x / dist, oy_ - scale_ * q.y / dist, 1.0f / dist);
            } else {
                sp[i] = glm::vec3(ox_ + (q.x - cx_) * scale_, oy_ - (q.y - cy_) * scale_, 1.0f);
            }
            if (st.cut && glm::dot(st.cut_normal, m.positions[i]) > st.cut_offset) visible[i] = 0;
        }
        for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
            const std::uint32_t i0 = m.indices[t], i1 = m.indices[t + 1], i2 = m.indices[t + 2];
            if (i0 >= sp.size() || i1 >= sp.size() || i2 >= sp.size()) continue;
            if (!visible[i0] || !visible[i1] || !visible[i2]) continue;
            const glm::vec3 n = glm::cross(vp[i1] - vp[i0], vp[i2] - vp[i0]);
            const float len = glm::length(n);
            if (!(len > 0.0f)) continue;
            const glm::vec3 nn = n / len;
            // Facing the viewer: toward the eye (perspective) or +z (orthographic).
            const bool back = perspective_ ? glm::dot(nn, vp[i0]) > 0.0f : nn.z < 0.0f;
            const float lambert = std::fabs(glm::dot(nn, light));
            glm::vec3 base = st.color;
            if (st.region_colors && m.regions.size() == m.positions.size()) base = palette(m.regions[i0]);
            if (back) base = base * glm::vec3(0.55f, 0.65f, 0.9f);
            fill(sp[i0], sp[i1], sp[i2], vp[i0].z, vp[i1].z, vp[i2].z, base * (0.25f + 0.75f * lambert), st);
        }
    }

    /// The canvas as 8-bit RGB (each channel clamped to [0, 1] and rounded).
    std::vector<std::uint8_t> rgb8() const {
        std::vector<std::uint8_t> out;
        out.reserve(rgb_.size() * 3);
        for (const glm::vec3& c : rgb_)
            for (int k = 0; k < 3; ++k) out.push_back(static_cast<std::uint8_t>(std::lround(std::min(1.0f, std::max(0.0f, c[k])) * 255.0f)));
        return out;
    }

    bool write_png(const char* path) const {
        const std::vector<std::uint8_t> px = rgb8();
        return example_png::write(path, std::uint32_t(w_), std::uint32_t(h_), 3, px.data());
    }

private:
    void set_viewport(int x0, int vw) {
        vx0_ = std::max(0, std::min(x0, w_));
        vx1_ = vw < 0 ? w_ : std::max(vx0_, std::min(w_, x0 + vw));
    }
    // z0..z2: view-space z of the corners (toward the viewer); depth is -z,
    // interpolated perspective-correctly.
    void fill(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, float z0, float z1, float z2, const glm::vec3& col,
              const style& st) {
        const float area = std::fabs(signed_area(a, b, c));
        const float e_ab = std::hypot(b.x - a.x, b.y - a.y), e_bc = std::hypot(c.x - b.x, c.y - b.y), e_ca = std::hypot(a.x - c.x, a.y - c.y);
        scan_triangle(a, b, c, vx0_, vx1_, 0, h_, [&](const fragment& f) {
            const float z = -(f.q0 * z0 + f.q1 * z1 + f.q2 * z2);
            const std::size_t k = std::size_t(f.y) * std::size_t(w_) + std::size_t(f.x);
            if (z >= depth_[k]) return;
            glm::vec3 out = col;
            if (st.wireframe) {
                // Distance in pixels to the nearest edge.
                const float d = std::min({f.w0 * area / std::max(e_bc, 1e-6f), f.w1 * area / std::max(e_ca, 1e-6f),
                                          f.w2 * area / std::max(e_ab, 1e-6f)});
                if (d < 0.8f) out = st.wire_color;
            }
            if (st.opacity < 1.0f) {
                rgb_[k] = rgb_[k] * (1.0f - st.opacity) + out * st.opacity;
            } else {
                rgb_[k] = out;
                depth_[k] = z;
            }
        });
    }
    int w_, h_, vx0_ = 0, vx1_;
    std::vector<glm::vec3> rgb_;
    std::vector<float> depth_;
    bool perspective_ = false;
    glm::vec3 right_{1, 0, 0}, up_{0, 1, 0}, back_{0, 0, 1}, eye_{0, 0, 0};
    float scale_ = 1.0f, cx_ = 0.0f, cy_ = 0.0f, ox_ = 0.0f, oy_ = 0.0f;
};

/// Tessellate a sphere (latitude/longitude) into `m`, for drawing analytic shapes.
inline void append_sphere(pelt::mesh& m, const glm::vec3& c, float r, int rings = 10, int segments = 16) {
    const std::uint32_t base = std::uint32_t(m.positions.size());
    for (int i = 0; i <= rings; ++i) {
        const float th = 3.14159265f * float(i) / float(rings);
        for (int j = 0; j < segments; ++j) {
            const float ph = 6.2831853f * float(j) / float(segments);
            m.positions.push_back(c + r * glm::vec3(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)));
        }
    }
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            const std::uint32_t a = base + std::uint32_t(i * segments + j), b = base + std::uint32_t(i * segments + (j + 1) % segments);
            const std::uint32_t c2 = a + std::uint32_t(segments), d = b + std::uint32_t(segments);
            m.indices.insert(m.indices.end(), {a, b, c2, b, d, c2});
        }
}

/// A capsule as a tube between two spheres.
inline void append_capsule(pelt::mesh& m, const glm::vec3& a, const glm::vec3& b, float r, int segments = 12) {
    append_sphere(m, a, r, 6, segments);
    append_sphere(m, b, r, 6, segments);
    const glm::vec3 ax = b - a;
    const float len = glm::length(ax);
    if (!(len > 0.0f)) return;
    const glm::vec3 d = ax / len;
    const glm::vec3 h = std::fabs(d.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    const glm::vec3 u = glm::normalize(glm::cross(d, h)), w = glm::cross(d, u);
    const std::uint32_t base = std::uint32_t(m.positions.size());
    for (int j = 0; j < segments; ++j) {
        const float ph = 6.2831853f * float(j) / float(segments);
        const glm::vec3 o = r * (std::cos(ph) * u + std::sin(ph) * w);
        m.positions.push_back(a + o);
        m.positions.push_back(b + o);
    }
    for (int j = 0; j < segments; ++j) {
        const std::uint32_t p0 = base + std::uint32_t(2 * j), p1 = p0 + 1;
        const std::uint32_t q0 = base + std::uint32_t(2 * ((j + 1) % segments)), q1 = q0 + 1;
        m.indices.insert(m.indices.end(), {p0, q0, p1, q0, q1, p1});
    }
}

/// One mesh, one view, one file.
inline bool render_mesh_png(const char* path, const pelt::mesh& m, const view& v = {}, const style& st = {}) {
    canvas c(v.width, v.height);
    const pelt::aabb box = pelt::bounds(m);
    if (box.empty()) return false;
    c.frame(box.min, box.max, v);
    c.draw(m, st);
    return c.write_png(path);
}

}  // namespace raster

#endif  // PELT_EXAMPLES_COMMON_RASTER_HPP
