// pelt/geometry/self_intersection.hpp - a guard that keeps a deforming
// triangle mesh free of self-intersections.
//
// Technique: a triangle BVH over the mesh, refit after every move (rebuilt
// once refitting has raised its SAH cost by half); only the
// triangles that moved search it, each for the first triangle it crosses
// (pairs that share a vertex excluded; the exact triangle-triangle test of
// distance.hpp, behind a plane filter: a pair whose one triangle lies strictly
// on one side of the other's plane, by a margin far above the rounding error
// of the double determinant, is rejected without the exact predicates; the
// filter never rejects a pair the exact test would report, so the answers are
// the exact test's). A pair in which neither triangle moved cannot have started
// to cross, so a solver that keeps its mesh clean between two checks needs
// to test only what moved. Against reference positions (the last clean
// state) a pair that already crossed there is not reported as new.
//
// Costs: refit O(N), rebuild O(N log N); a search O(M log N + K) for M tested
// triangles. Allocates the BVH (through the context) and the caller's
// per-triangle output arrays. Deterministic: every triangle's search runs
// alone (through the job hook) and writes only its own entries; the first
// partner is the first crossing triangle met by the BVH traversal, which
// depends only on the tree, not on threads.
#ifndef PELT_GEOMETRY_SELF_INTERSECTION_HPP
#define PELT_GEOMETRY_SELF_INTERSECTION_HPP

#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/jobs.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"
#include "pelt/geometry/bvh.hpp"
#include "pelt/geometry/distance.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

PELT_NAMESPACE_BEGIN

namespace detail {

// A triangle's plane for a quick, conservative separation test: the
// determinant det[b - a, c - a, p - a] in double, and a bound on its rounding
// error (Shewchuk's orient3d filter bound is (7 + 56 eps) eps times the
// permanent; 1e-14 times an upper bound of the permanent is far above it).
struct triangle_plane {
    glm::dvec3 a{0.0}, n{0.0};
    double k = 0.0;  // error bound per unit of |p - a|_1
};

inline triangle_plane make_triangle_plane(const glm::dvec3 t[3]) noexcept {
    triangle_plane pl;
    pl.a = t[0];
    const glm::dvec3 u = t[1] - t[0], v = t[2] - t[0];
    pl.n = glm::cross(u, v);
    const double px = std::fabs(u.y * v.z) + std::fabs(u.z * v.y);
    const double py = std::fabs(u.z * v.x) + std::fabs(u.x * v.z);
    const double pz = std::fabs(u.x * v.y) + std::fabs(u.y * v.x);
    pl.k = 1e-14 * std::max(px, std::max(py, pz));
    return pl;
}

// True only when every corner of `o` is on the same side of the plane with
// its determinant farther from zero than its error bound: then the exact
// orientations agree and triangles_intersect(t, o) is false.
inline bool strictly_one_side(const triangle_plane& pl, const glm::dvec3 o[3]) noexcept {
    int side = 0;
    for (int k = 0; k < 3; ++k) {
        const glm::dvec3 w = o[k] - pl.a;
        const double d = pl.n.x * w.x + pl.n.y * w.y + pl.n.z * w.z;
        const double bound = pl.k * (std::fabs(w.x) + std::fabs(w.y) + std::fabs(w.z));
        const int s = d > bound ? 1 : (d < -bound ? -1 : 0);
        if (s == 0 || (side != 0 && s != side)) return false;
        side = s;
    }
    return true;
}

// triangles_intersect(t1, t2) with the plane filter of t1 (`p1`) in front.
inline bool filtered_triangles_intersect(const glm::dvec3 t1[3], const triangle_plane& p1,
                                         const glm::dvec3 t2[3]) noexcept {
    if (strictly_one_side(p1, t2)) return false;
    if (strictly_one_side(make_triangle_plane(t2), t1)) return false;
    return triangles_intersect(t1, t2);
}

}  // namespace detail

class self_intersection_guard {
public:
    explicit self_intersection_guard(const context& ctx = default_context()) : tree_(ctx) {}

    /// Builds the BVH over `m` (validated by triangle_bvh::build). Crossing
    /// tests need boxes and positions only: the tree is built without the
    /// topology, pseudonormals and dipoles of signed queries, which every
    /// refit would otherwise recompute.
    status reset(const mesh_view& m, const context& ctx = default_context()) {
        bvh_build_options bo;
        bo.closest_point_only = true;
        auto b = triangle_bvh::build(m, bo, ctx);
        if (!b) return b.error();
        tree_ = std::move(*b);
        return status::success();
    }

    /// Moves the BVH to the mesh's current positions (same triangles); rebuilds
    /// it when refitting has made it 1.5 times costlier than a fresh build.
    status refit(const mesh_view& m, const context& ctx = default_context()) {
        if (tree_.empty() || tree_.triangle_count() != m.triangle_count() || tree_.vertex_count() != m.vertex_count())
            return reset(m, ctx);
        PELT_TRY(tree_.refit(m, ctx));
        if (tree_.refit_cost_ratio() > 1.5) return reset(m, ctx);
        return status::success();
    }

    /// For every triangle t with tested[t] != 0 (every triangle when `tested` is
    /// null): hit[t] = 1 and partner[t] = j for the first triangle j it crosses
    /// (sharing no vertex) at the positions of the last refit; when `reference`
    /// (positions indexed like the mesh's) is given, a pair that also crosses at
    /// the reference positions is not new and does not count. Every other
    /// entry of hit is 0. Returns the number of triangles with hit == 1.
    std::size_t find_crossings(vector<unsigned char>& hit, vector<std::uint32_t>& partner,
                               const unsigned char* tested, const glm::vec3* reference,
                               const context& ctx = default_context()) const {
        const std::size_t tri_count = tree_.triangle_count();
        hit.assign(tri_count, 0);
        partner.assign(tri_count, 0);
        const vector<glm::vec3>& pos = tree_.positions();
        const vector<glm::uvec3>& tris = tree_.triangles();
        parallel_for(ctx, tri_count, 256, [&](std::size_t b, std::size_t e) {
            for (std::size_t t = b; t < e; ++t) {
                if (tested && !tested[t]) continue;
                const glm::uvec3 ft = tris[t];
                glm::dvec3 ct[3];
                glm::vec3 lo = pos[ft.x], hi = lo;
                for (int k = 0; k < 3; ++k) {
                    ct[k] = glm::dvec3(pos[ft[k]]);
                    lo = glm::min(lo, pos[ft[k]]);
                    hi = glm::max(hi, pos[ft[k]]);
                }
                const detail::triangle_plane pt_plane = detail::make_triangle_plane(ct);
                bool any = false;
                std::uint32_t with = 0;
                tree_.for_each_overlapping(lo, hi, [&](std::uint32_t j) {
                    if (any || j == t) return;
                    const glm::uvec3 fj = tris[j];
                    if (detail::share_vertex(ft, fj)) return;
                    glm::dvec3 cj[3];
                    for (int k = 0; k < 3; ++k) cj[k] = glm::dvec3(pos[fj[k]]);
                    if (!detail::filtered_triangles_intersect(ct, pt_plane, cj)) return;
                    if (reference) {
                        glm::dvec3 pt[3], pj[3];
                        for (int k = 0; k < 3; ++k) {
                            pt[k] = glm::dvec3(reference[ft[k]]);
                            pj[k] = glm::dvec3(reference[fj[k]]);
                        }
                        if (triangles_intersect(pt, pj)) return;
                    }
                    any = true;
                    with = j;
                });
                hit[t] = any ? 1 : 0;
                partner[t] = with;
            }
        });
        std::size_t count = 0;
        for (unsigned char h : hit) count += h != 0;
        return count;
    }

    /// Every crossing pair (i < j, sharing no vertex) at the positions of the
    /// last refit, in increasing (i, j) order. O(N log N + K), sequential.
    void intersecting_pairs(vector<glm::uvec2>& out, const context& ctx = default_context()) const {
        out.clear();
        const vector<glm::vec3>& pos = tree_.positions();
        const vector<glm::uvec3>& tris = tree_.triangles();
        vector<std::uint32_t> with = ctx.make_vector<std::uint32_t>();
        for (std::size_t i = 0; i < tris.size(); ++i) {
            const glm::uvec3 fi = tris[i];
            glm::dvec3 ti[3];
            glm::vec3 lo = pos[fi.x], hi = lo;
            for (int k = 0; k < 3; ++k) {
                ti[k] = glm::dvec3(pos[fi[k]]);
                lo = glm::min(lo, pos[fi[k]]);
                hi = glm::max(hi, pos[fi[k]]);
            }
            const detail::triangle_plane pi_plane = detail::make_triangle_plane(ti);
            with.clear();
            tree_.for_each_overlapping(lo, hi, [&](std::uint32_t j) {
                if (j <= i || detail::share_vertex(fi, tris[j])) return;
                glm::dvec3 tj[3];
                for (int k = 0; k < 3; ++k) tj[k] = glm::dvec3(pos[tris[j][k]]);
                if (detail::filtered_triangles_intersect(ti, pi_plane, tj)) with.push_back(j);
            });
            std::sort(with.begin(), with.end());
            for (std::uint32_t j : with) out.push_back(glm::uvec2(static_cast<std::uint32_t>(i), j));
        }
    }

    /// The number of crossing pairs (sharing no vertex) at the positions of the
    /// last refit; what count_self_intersections reports for the same mesh.
    std::size_t count_pairs(const context& ctx = default_context()) const {
        return tree_.empty() ? 0 : detail::count_pairs(tree_, tree_, true, ctx);
    }

    const triangle_bvh& tree() const noexcept { return tree_; }

private:
    triangle_bvh tree_;
};

/// tested[t] = 1 for every triangle with a vertex flagged in `vertex_mask`.
/// Returns whether any triangle is flagged.
inline bool mark_triangles_touching(vector<unsigned char>& tested, const vector<std::uint32_t>& indices,
                                    const unsigned char* vertex_mask) {
    const std::size_t tri_count = indices.size() / 3;
    tested.assign(tri_count, 0);
    bool any = false;
    for (std::size_t t = 0; t < tri_count; ++t) {
        const std::uint32_t* f = &indices[3 * t];
        tested[t] = (vertex_mask[f[0]] | vertex_mask[f[1]] | vertex_mask[f[2]]) ? 1 : 0;
        any = any || tested[t];
    }
    return any;
}

PELT_NAMESPACE_END

#endif  // PELT_GEOMETRY_SELF_INTERSECTION_HPP
