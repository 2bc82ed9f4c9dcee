// pelt/wrinkles/surface_furrows.hpp - furrows described on the surface and
// drawn through a texel map, so a furrow that crosses a UV seam is drawn on
// both sides, continuously.
//
// Technique: the furrow of Wu, Kalra, Moccozet, Magnenat-Thalmann ("Simulating
// wrinkles and skin aging", 1999; see furrows.hpp for the profile) is a cubic
// B-spline through 3D points near the skin. Every texel of the texel map
// (pelt/geometry/texel_map.hpp) knows its surface point; its value is the
// groove-and-bulge profile of its distance to the curve over the half band
// (in surface units), times the end taper at the closest curve parameter.
// The same surface point gets the same value in every chart it appears in,
// gutters included, so seams do not show. The stamp is split into pieces,
// one per 8-connected group of touched texels, each with its own rectangle
// (a furrow over a seam lands in two distant parts of the texture).
//
// Cost: O(S (V + F)) to pull S curve samples onto the mesh (S about eight
// per half band of length; a bounding-sphere test per triangle, the exact
// closest point on the few near ones), O(W H) to test texels against its
// bounding box, O(T S) for the T texels inside it. Allocates the triangle
// bounds, the samples, the scratch image of the box and the pieces through
// the context.
#ifndef PELT_WRINKLES_SURFACE_FURROWS_HPP
#define PELT_WRINKLES_SURFACE_FURROWS_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/status.hpp"
#include "pelt/geometry/spline.hpp"
#include "pelt/geometry/texel_map.hpp"
#include "pelt/wrinkles/furrows.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

PELT_NAMESPACE_BEGIN

namespace detail {
// Bounding spheres of a mesh's triangles and the vertices they use, for closest_on_mesh.
struct furrow_mesh_bounds {
    vector<glm::dvec3> centre;
    vector<double> radius;
    vector<std::uint32_t> used;
    explicit furrow_mesh_bounds(const context& ctx)
        : centre(ctx.allocator_for<glm::dvec3>()), radius(ctx.allocator_for<double>()),
          used(ctx.allocator_for<std::uint32_t>()) {}
    void build(const mesh_view& m, const context& ctx) {
        centre.resize(m.triangle_count());
        radius.resize(m.triangle_count());
        vector<std::uint8_t> seen = ctx.make_vector<std::uint8_t>(m.positions.size(), std::uint8_t(0));
        used.clear();
        for (std::size_t t = 0; t < m.triangle_count(); ++t) {
            const glm::uvec3 f = m.triangle(t);
            for (int k = 0; k < 3; ++k)
                if (!seen[f[k]]) seen[f[k]] = 1, used.push_back(f[k]);
            const glm::dvec3 a(m.positions[f.x]), b(m.positions[f.y]), c(m.positions[f.z]);
            centre[t] = (a + b + c) / 3.0;
            radius[t] = std::max({glm::length(a - centre[t]), glm::length(b - centre[t]), glm::length(c - centre[t])});
        }
    }
};

// The closest point of the mesh to p, on the first triangle (by index) at
// the least distance: brute force over the triangles (for the few points of
// a furrow), skipping those whose bounding sphere lies farther than the
// nearest vertex of a triangle (they cannot be closest, so the answer is the
// full scan's).
inline glm::dvec3 closest_on_mesh(const mesh_view& m, const furrow_mesh_bounds& bounds, const glm::dvec3& p) noexcept {
    double reach = std::numeric_limits<double>::infinity();
    for (std::uint32_t v : bounds.used) {
        const glm::dvec3 d = glm::dvec3(m.positions[v]) - p;
        reach = std::min(reach, glm::dot(d, d));
    }
    reach = std::sqrt(reach) * (1.0 + 1e-9) + 1e-12;
    double best = std::numeric_limits<double>::infinity();
    glm::dvec3 q = p;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const glm::dvec3 e = bounds.centre[t] - p;
        const double r_out = reach + bounds.radius[t];
        if (glm::dot(e, e) > r_out * r_out) continue;  // |p - centre| - radius > reach
        const glm::uvec3 f = m.triangle(t);
        const glm::dvec3 a(m.positions[f.x]), b(m.positions[f.y]), c(m.positions[f.z]);
        const glm::dvec3 bc = closest_barycentric(p, a, b, c);
        const glm::dvec3 r = a * bc.x + b * bc.y + c * bc.z;
        const double d = glm::dot(r - p, r - p);
        if (d < best) best = d, q = r;
    }
    return q;
}
}  // namespace detail

/// Rasterize a surface furrow at unit depth into `pieces` (replaced). `points`
/// are 3D points near the skin (the curve through them is pulled onto it,
/// sample by sample); `band` is the full band width in surface
/// units; `params` gives the profile (groove, bulge, sharpness, end_taper,
/// interpolate; its band and deviation are texture-space and ignored).
inline status rasterize_surface_furrow(vector<furrow_stamp>& pieces, const texel_map& map, const mesh_view& mesh,
                                       const glm::vec3* points, std::size_t count, float band,
                                       const furrow_params& params, const context& ctx = default_context()) {
    PELT_TRY(validate(mesh));
    PELT_TRY(detail::check_furrow_params(params));
    if (map.triangle.size() != std::size_t(map.width) * map.height || map.width == 0)
        return status::error(errc::invalid_argument, "texel map is empty or its buffers have the wrong size");
    if (!points || count < 2) return status::error(errc::invalid_argument, "a furrow needs at least 2 points, got %zu", count);
    if (count > 4096) return status::error(errc::invalid_argument, "a furrow has %zu points, at most 4096", count);
    if (!(band > 0.0f) || !std::isfinite(band))
        return status::error(errc::invalid_argument, "surface furrow band %g must be finite and positive", double(band));
    for (std::uint32_t t : map.triangle)
        if (t != texel_map::none && t >= mesh.triangle_count())
            return status::error(errc::invalid_argument, "texel map refers to triangle %u, the mesh has %zu", t,
                                 mesh.triangle_count());
    detail::furrow_mesh_bounds bounds(ctx);
    bounds.build(mesh, ctx);
    vector<glm::dvec3> pts = ctx.make_vector<glm::dvec3>();
    for (std::size_t i = 0; i < count; ++i) {
        if (!std::isfinite(points[i].x + points[i].y + points[i].z))
            return status::error(errc::invalid_argument, "furrow point %zu is NaN or infinite", i);
        const glm::dvec3 p = detail::closest_on_mesh(mesh, bounds, glm::dvec3(points[i]));
        if (!pts.empty() && glm::length(p - pts.back()) < 1e-12) continue;
        pts.push_back(p);
    }
    if (pts.size() < 2) return status::error(errc::degenerate_input, "all %zu furrow points coincide", count);
    auto curve = params.interpolate ? cubic_bspline<glm::dvec3>::interpolate(pts.data(), pts.size(), false, ctx)
                                    : cubic_bspline<glm::dvec3>::make(pts.data(), pts.size(), spline_ends::clamped, ctx);
    if (!curve) return curve.error();
    double length = 0.0;
    {
        glm::dvec3 prev = curve->point(0.0);
        for (int i = 1; i <= 256; ++i) {
            const glm::dvec3 p = curve->point(i / 256.0);
            length += glm::length(p - prev);
            prev = p;
        }
    }
    const double half = 0.5 * double(band);
    const std::size_t n = std::size_t(std::min(4096.0, std::max(16.0, std::ceil(8.0 * length / half))));
    vector<glm::dvec3> s = ctx.make_vector<glm::dvec3>(n + 1);
    glm::dvec3 lo(1e300), hi(-1e300);
    for (std::size_t i = 0; i <= n; ++i) {
        s[i] = detail::closest_on_mesh(mesh, bounds, curve->point(double(i) / double(n)));
        lo = glm::min(lo, s[i]);
        hi = glm::max(hi, s[i]);
    }
    lo -= glm::dvec3(half);
    hi += glm::dvec3(half);
    // Texels whose surface point lies in the band's box: evaluate the profile.
    const std::uint32_t w = map.width, h = map.height;
    std::uint32_t bx0 = w, by0 = h, bx1 = 0, by1 = 0;
    vector<std::uint32_t> touched = ctx.make_vector<std::uint32_t>();
    vector<float> touched_value = ctx.make_vector<float>();
    const float e = params.end_taper;
    auto taper = [e](float t) {
        if (e <= 0.0f) return 1.0f;
        return detail::smoothstep01(t / e) * detail::smoothstep01((1.0f - t) / e);
    };
    for (std::uint32_t y = 0; y < h; ++y)
        for (std::uint32_t x = 0; x < w; ++x) {
            const std::size_t k = map.index(x, y);
            if (map.triangle[k] == texel_map::none) continue;
            const glm::dvec3 p(map.position(mesh, k));
            if (p.x < lo.x || p.y < lo.y || p.z < lo.z || p.x > hi.x || p.y > hi.y || p.z > hi.z) continue;
            double best = std::numeric_limits<double>::infinity(), best_t = 0.0;
            for (std::size_t i = 0; i < n; ++i) {
                const glm::dvec3 a = s[i], ab = s[i + 1] - s[i];
                const double ll = glm::dot(ab, ab);
                double u = ll > 0.0 ? glm::dot(p - a, ab) / ll : 0.0;
                u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
                const double d = glm::length(p - (a + u * ab));
                if (d < best) best = d, best_t = (double(i) + u) / double(n);
            }
            if (!(best < half)) continue;
            const float v = furrow_profile(float(best / half), params.groove, params.bulge, params.sharpness) * taper(float(best_t));
            if (v == 0.0f) continue;
            touched.push_back(std::uint32_t(k));
            touched_value.push_back(v);
            bx0 = std::min(bx0, x), by0 = std::min(by0, y), bx1 = std::max(bx1, x + 1), by1 = std::max(by1, y + 1);
        }
    pieces.clear();
    if (touched.empty()) return status::success();
    // Pieces: 8-connected groups of touched texels.
    const std::uint32_t bw = bx1 - bx0, bh = by1 - by0;
    vector<std::int32_t> grid = ctx.make_vector<std::int32_t>(std::size_t(bw) * bh, -1);
    for (std::size_t i = 0; i < touched.size(); ++i)
        grid[std::size_t(touched[i] / w - by0) * bw + (touched[i] % w - bx0)] = std::int32_t(i);
    vector<std::int32_t> group = ctx.make_vector<std::int32_t>(touched.size(), -1);
    vector<std::uint32_t> stack = ctx.make_vector<std::uint32_t>();
    std::int32_t groups = 0;
    for (std::size_t seed = 0; seed < touched.size(); ++seed) {
        if (group[seed] >= 0) continue;
        pixel_rect r{touched[seed] % w, touched[seed] / w, touched[seed] % w + 1, touched[seed] / w + 1};
        group[seed] = groups;
        stack.push_back(std::uint32_t(seed));
        vector<std::uint32_t> members = ctx.make_vector<std::uint32_t>();
        while (!stack.empty()) {
            const std::uint32_t i = stack.back();
            stack.pop_back();
            members.push_back(i);
            const std::uint32_t x = touched[i] % w, y = touched[i] / w;
            r.x0 = std::min(r.x0, x), r.y0 = std::min(r.y0, y), r.x1 = std::max(r.x1, x + 1), r.y1 = std::max(r.y1, y + 1);
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const long xx = long(x) + dx, yy = long(y) + dy;
                    if (xx < long(bx0) || yy < long(by0) || xx >= long(bx1) || yy >= long(by1)) continue;
                    const std::int32_t j = grid[std::size_t(yy - long(by0)) * bw + std::size_t(xx - long(bx0))];
                    if (j < 0 || group[std::size_t(j)] >= 0) continue;
                    group[std::size_t(j)] = groups;
                    stack.push_back(std::uint32_t(j));
                }
        }
        pieces.emplace_back(ctx);
        furrow_stamp& st = pieces.back();
        st.rect = r;
        st.values.assign(std::size_t(r.width()) * r.height(), 0.0f);
        for (std::uint32_t i : members)
            st.values[std::size_t(touched[i] / w - r.y0) * r.width() + (touched[i] % w - r.x0)] = touched_value[i];
        ++groups;
    }
    return status::success();
}

PELT_NAMESPACE_END

#endif  // PELT_WRINKLES_SURFACE_FURROWS_HPP
