// pelt/geometry/texel_map.hpp - which surface point each texel of a texture
// shows: per texel, the triangle whose UV image holds the texel centre and
// the barycentric coordinates of that centre, plus a gutter `gutter` texels
// wide around every chart whose texels continue the nearest triangle's
// parametrization beyond its edge (barycentrics outside [0, 1]).
//
// Painting through a texel map instead of in texture space is what keeps a
// seam invisible: the two sides of a UV seam are the same surface points, so
// anything computed from the surface point (a furrow's distance, a colour
// from regions, a 3D noise) matches across it, and the gutters carry the same
// values a little further so bilinear filtering and mipmaps read no
// background at the chart edges.
//
// UV convention (glTF): texel (x, y), top row first, covers u in [x/W, (x+1)/W),
// v in [y/H, (y+1)/H); its centre is ((x + 0.5)/W, (y + 0.5)/H).
//
// Cost: O(W H + sum of triangle UV bounding boxes) to rasterize, O(g W H) for
// a gutter of g texels. Allocates the map (16 bytes per texel) and a frontier
// through the context. Deterministic: first triangle in index order wins a
// texel; gutter texels take the first covered neighbour in a fixed order.
#ifndef PELT_GEOMETRY_TEXEL_MAP_HPP
#define PELT_GEOMETRY_TEXEL_MAP_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/image.hpp"
#include "pelt/core/status.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

PELT_NAMESPACE_BEGIN

struct texel_map {
    static constexpr std::uint32_t none = 0xFFFFFFFFu;
    std::uint32_t width = 0, height = 0;
    vector<std::uint32_t> triangle;  ///< per texel, none when outside every chart and gutter
    vector<glm::vec2> bary;          ///< per texel: weights of the triangle's 2nd and 3rd vertex
    vector<std::uint8_t> kind;       ///< 0 empty, 1 inside a triangle, 2 gutter

    explicit texel_map(const context& ctx = default_context())
        : triangle(ctx.allocator_for<std::uint32_t>()), bary(ctx.allocator_for<glm::vec2>()),
          kind(ctx.allocator_for<std::uint8_t>()) {}

    std::size_t index(std::uint32_t x, std::uint32_t y) const noexcept { return std::size_t(y) * width + x; }
    /// The surface point a texel shows (meaningless when triangle is none).
    glm::vec3 position(const mesh_view& m, std::size_t texel) const noexcept {
        const std::uint32_t t = triangle[texel];
        const glm::vec2 b = bary[texel];
        const glm::vec3 a = m.positions[m.indices[3 * std::size_t(t)]], p1 = m.positions[m.indices[3 * std::size_t(t) + 1]],
                        p2 = m.positions[m.indices[3 * std::size_t(t) + 2]];
        return a + b.x * (p1 - a) + b.y * (p2 - a);
    }
};

namespace detail {
// Barycentric weights (of vertex 1 and 2) of point p in the UV triangle a b c;
// false when the triangle has no area.
inline bool texel_bary(glm::dvec2& w, const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c,
                       const glm::dvec2& p) noexcept {
    const glm::dvec2 e1 = b - a, e2 = c - a, d = p - a;
    const double det = e1.x * e2.y - e1.y * e2.x;
    if (!(std::fabs(det) > 1e-300)) return false;
    w = glm::dvec2((d.x * e2.y - d.y * e2.x) / det, (e1.x * d.y - e1.y * d.x) / det);
    return true;
}
}  // namespace detail

/// Rasterize `m`'s UVs (one per vertex) into a width x height texel map with
/// a gutter of `gutter` texels (0..64).
inline status build_texel_map(texel_map& out, const mesh_view& m, std::uint32_t width, std::uint32_t height,
                              std::uint32_t gutter, const context& ctx = default_context()) {
    PELT_TRY(validate(m));
    if (m.uvs.empty()) return status::error(errc::invalid_mesh, "mesh has no UVs: a texel map needs texture coordinates");
    PELT_TRY(check_image_size(width, height));
    if (gutter > 64) return status::error(errc::invalid_argument, "texel map gutter %u exceeds 64 texels", gutter);
    for (std::size_t v = 0; v < m.uvs.size(); ++v) {
        const glm::vec2 t = m.uvs[v];
        if (!std::isfinite(t.x) || !std::isfinite(t.y) || std::fabs(t.x) > 4.0f || std::fabs(t.y) > 4.0f)
            return status::error(errc::invalid_mesh, "UV %zu (%g, %g) is not finite or far outside [0, 1]", v, double(t.x),
                                 double(t.y));
    }
    const std::size_t n = std::size_t(width) * height;
    out.width = width;
    out.height = height;
    out.triangle.assign(n, texel_map::none);
    out.bary.assign(n, glm::vec2(0.0f));
    out.kind.assign(n, 0);
    const glm::dvec2 scale(width, height);
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const glm::uvec3 f = m.triangle(t);
        const glm::dvec2 a = glm::dvec2(m.uvs[f.x]) * scale, b = glm::dvec2(m.uvs[f.y]) * scale,
                         c = glm::dvec2(m.uvs[f.z]) * scale;
        const int x0 = std::max(0, int(std::ceil(std::min({a.x, b.x, c.x}) - 0.5)));
        const int x1 = std::min(int(width) - 1, int(std::floor(std::max({a.x, b.x, c.x}) - 0.5)));
        const int y0 = std::max(0, int(std::ceil(std::min({a.y, b.y, c.y}) - 0.5)));
        const int y1 = std::min(int(height) - 1, int(std::floor(std::max({a.y, b.y, c.y}) - 0.5)));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const std::size_t k = out.index(std::uint32_t(x), std::uint32_t(y));
                if (out.kind[k]) continue;
                glm::dvec2 w;
                if (!detail::texel_bary(w, a, b, c, glm::dvec2(x + 0.5, y + 0.5))) continue;
                if (w.x < -1e-9 || w.y < -1e-9 || w.x + w.y > 1.0 + 1e-9) continue;
                out.triangle[k] = std::uint32_t(t);
                out.bary[k] = glm::vec2(w);
                out.kind[k] = 1;
            }
    }
    // Gutter rings: an empty texel next to a mapped one continues that texel's
    // triangle (neighbours tried left, right, up, down, then the diagonals).
    vector<std::uint32_t> ring = ctx.make_vector<std::uint32_t>();
    vector<std::uint32_t> from = ctx.make_vector<std::uint32_t>();
    static const int dx[8] = {-1, 1, 0, 0, -1, 1, -1, 1}, dy[8] = {0, 0, -1, 1, -1, -1, 1, 1};
    for (std::uint32_t pass = 0; pass < gutter; ++pass) {
        ring.clear();
        from.clear();
        for (std::uint32_t y = 0; y < height; ++y)
            for (std::uint32_t x = 0; x < width; ++x) {
                const std::size_t k = out.index(x, y);
                if (out.triangle[k] != texel_map::none) continue;
                for (int d = 0; d < 8; ++d) {
                    const long xx = long(x) + dx[d], yy = long(y) + dy[d];
                    if (xx < 0 || yy < 0 || xx >= long(width) || yy >= long(height)) continue;
                    const std::size_t j = out.index(std::uint32_t(xx), std::uint32_t(yy));
                    if (out.triangle[j] == texel_map::none) continue;
                    ring.push_back(std::uint32_t(k));
                    from.push_back(out.triangle[j]);
                    break;
                }
            }
        if (ring.empty()) break;
        for (std::size_t i = 0; i < ring.size(); ++i) {
            const std::uint32_t t = from[i];
            const glm::uvec3 f = m.triangle(t);
            const std::uint32_t x = ring[i] % width, y = ring[i] / width;
            glm::dvec2 w;
            if (!detail::texel_bary(w, glm::dvec2(m.uvs[f.x]) * scale, glm::dvec2(m.uvs[f.y]) * scale,
                                    glm::dvec2(m.uvs[f.z]) * scale, glm::dvec2(x + 0.5, y + 0.5)))
                continue;
            // A sliver's parametrization runs away quickly: far out, stay on its closest corner or edge.
            if (w.x < -2.0 || w.y < -2.0 || w.x + w.y > 3.0) {
                w.x = std::min(1.0, std::max(0.0, w.x));
                w.y = std::min(1.0 - w.x, std::max(0.0, w.y));
            }
            out.triangle[ring[i]] = t;
            out.bary[ring[i]] = glm::vec2(w);
            out.kind[ring[i]] = 2;
        }
    }
    return status::success();
}

PELT_NAMESPACE_END

#endif  // PELT_GEOMETRY_TEXEL_MAP_HPP
