// pelt/skin/initial_skin.hpp - an enclosing starting skin for the warm towel:
// a subdivided icosahedron (geodesic sphere), optionally stretched into the
// ellipsoid that encloses the bounding box of a point set.
//
// When no bottom-up skin is available (anatomy read from files with no
// feature-point recipe), the warm towel can start from this shell and shrink
// it onto the anatomy. Level L has 20 * 4^L triangles and 10 * 4^L + 2
// vertices; building it is O(F log F) (edge midpoints found by sorting) and
// allocates the mesh plus O(F) scratch through the context.
#ifndef PELT_SKIN_INITIAL_SKIN_HPP
#define PELT_SKIN_INITIAL_SKIN_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

PELT_NAMESPACE_BEGIN

/// One 1-to-4 midpoint subdivision of every triangle (new vertices at edge
/// midpoints, shared between the two triangles of an edge; normals, UVs and
/// regions are dropped). O(F log F).
inline status subdivide_midpoint(mesh& m, const context& ctx = default_context()) {
    vector<edge> edges = ctx.make_vector<edge>();
    PELT_TRY(extract_edges(edges, view_of(m), ctx));
    if (m.positions.size() + edges.size() >= 0xFFFFFFFFu)
        return status::error(errc::out_of_memory, "subdivision would exceed 32-bit vertex ids");
    const std::uint32_t first = static_cast<std::uint32_t>(m.positions.size());
    for (const edge& e : edges) m.positions.push_back(0.5f * (m.positions[e.a] + m.positions[e.b]));
    auto mid = [&](std::uint32_t a, std::uint32_t b) {
        const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
        const auto it = std::lower_bound(edges.begin(), edges.end(), lo, [hi](const edge& e, std::uint32_t x) {
            return e.a < x || (e.a == x && e.b < hi);
        });
        return first + static_cast<std::uint32_t>(it - edges.begin());
    };
    vector<std::uint32_t> next = ctx.make_vector<std::uint32_t>();
    next.reserve(m.indices.size() * 4);
    for (std::size_t f = 0; f + 2 < m.indices.size(); f += 3) {
        const std::uint32_t a = m.indices[f], b = m.indices[f + 1], c = m.indices[f + 2];
        const std::uint32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
        const std::uint32_t tri[12] = {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca};
        next.insert(next.end(), tri, tri + 12);
    }
    m.indices.assign(next.begin(), next.end());
    m.normals.clear();
    m.uvs.clear();
    m.regions.clear();
    return status::success();
}

/// A unit geodesic sphere (radius 1, centred at the origin) with outward
/// normals, counter-clockwise triangles seen from outside. Levels 0 to 8.
inline result<mesh> make_icosphere(int subdivisions, const context& ctx = default_context()) {
    if (subdivisions < 0 || subdivisions > 8)
        return status::error(errc::invalid_argument, "icosphere subdivision level must be in [0, 8], got %d",
                             subdivisions);
    mesh m(ctx);
    const float t = (1.0f + std::sqrt(5.0f)) * 0.5f;
    const glm::vec3 base[12] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    const std::uint32_t faces[60] = {0, 11, 5, 0, 5,  1,  0,  1,  7,  0,  7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                                     4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9,  4,  3, 4,  2,  3, 2, 6, 3, 6, 8,
                                     3, 8,  9, 4, 9,  5, 2, 4, 11, 6, 2, 10, 8, 6, 7,  9, 8, 1};
    for (const glm::vec3& p : base) m.positions.push_back(glm::normalize(p));
    m.indices.assign(faces, faces + 60);
    for (int level = 0; level < subdivisions; ++level) {
        PELT_TRY(subdivide_midpoint(m, ctx));
        for (glm::vec3& p : m.positions) p = glm::normalize(p);
    }
    m.normals.assign(m.positions.begin(), m.positions.end());
    return m;
}

struct bounds_skin_options {
    int subdivisions = 4;  ///< icosphere level: 4 gives 5120 triangles, 5 gives 20480
    float margin = 0.1f;   ///< extra size, as a fraction of the largest half extent
    bool ellipsoid = true; ///< false: a sphere around the box
};

/// A closed skin that encloses every point: the ellipsoid through the corners
/// of the points' bounding box (semi-axes sqrt(3) times the half extents),
/// grown by `margin`. Flat or degenerate boxes get a minimum thickness of 5%
/// of the largest extent.
inline result<mesh> initial_skin_from_bounds(const vec3_view& points, const bounds_skin_options& o = {},
                                             const context& ctx = default_context()) {
    if (points.empty()) return status::error(errc::invalid_argument, "no points to enclose");
    if (!(o.margin >= 0.0f) || !std::isfinite(o.margin))
        return status::error(errc::invalid_argument, "margin must be a finite non-negative fraction, got %g",
                             double(o.margin));
    for (std::size_t i = 0; i < points.size(); ++i) {
        const glm::vec3 p = points[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            return status::error(errc::invalid_argument, "point %zu has a non-finite coordinate (NaN or Inf)", i);
    }
    const aabb box = bounds(points);
    glm::vec3 half = 0.5f * box.extent();
    const float largest = std::max(half.x, std::max(half.y, half.z));
    if (!(largest > 0.0f))
        return status::error(errc::degenerate_input, "all %zu points coincide: there is no extent to enclose",
                             points.size());
    half = glm::max(half, glm::vec3(0.05f * largest));
    glm::vec3 axes = o.ellipsoid ? 1.7320508f * half : glm::vec3(glm::length(half));
    axes += glm::vec3(o.margin * largest);
    auto sphere_r = make_icosphere(o.subdivisions, ctx);
    if (!sphere_r) return sphere_r.error();
    mesh m = std::move(*sphere_r);
    const glm::vec3 c = box.center();
    for (glm::vec3& p : m.positions) p = c + p * axes;
    PELT_TRY(compute_vertex_normals(m, ctx));
    return m;
}

PELT_NAMESPACE_END

#endif  // PELT_SKIN_INITIAL_SKIN_HPP
