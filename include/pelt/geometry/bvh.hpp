// pelt/geometry/bvh.hpp - bounding volume hierarchies over triangles, spheres
// and capsules, and a compound of several: closest point, signed distance,
// inside tests, generalized winding number, ray casts, radius queries,
// refit, and triangle-triangle intersection counts.
//
// Techniques:
//   * binned SAH build, 32-byte nodes with adjacent children (bvh_build.hpp);
//   * closest-first depth-first traversal with a small stack, pruned by the
//     squared distance from the query to each child box, with the caller's
//     upper bound as the initial radius;
//   * point-triangle distance by Ericson's region method (distance.hpp);
//   * signed distance with angle-weighted pseudonormals (Baerentzen & Aanaes
//     2005, "Signed distance computation using the angle weighted
//     pseudonormal"): face, edge and vertex pseudonormals are computed at
//     build and refit time;
//   * generalized winding number (Jacobson et al. 2013) as an exact
//     solid-angle sum, with Barill et al. 2018 ("Fast winding numbers for
//     soups and clouds") first-order dipoles for clusters far from the query;
//   * ray casts by Moeller-Trumbore with ordered slab traversal.
//
// Costs: build O(N log N); queries O(log N) typical (closest point),
// O(N) worst case; refit O(N). A triangle_bvh owns copies of the positions
// and indices it needs (about 200 bytes per triangle in total), allocated
// through the context given to build(). Queries allocate nothing, except
// within_radius, which appends to the caller's vector.
//
// Bad input: build() validates the mesh (pelt::validate: empty meshes, NaN
// or Inf positions and out-of-range indices are errors). Zero-area triangles
// are kept and answer distance queries as segments/points; they add nothing
// to the winding number or pseudonormals. Non-finite query points give a
// "not found" hit, signed distance +inf, winding number 0 and inside false;
// never NaN.
#ifndef PELT_GEOMETRY_BVH_HPP
#define PELT_GEOMETRY_BVH_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/shapes.hpp"
#include "pelt/core/status.hpp"
#include "pelt/geometry/bvh_build.hpp"
#include "pelt/geometry/distance.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

PELT_NAMESPACE_BEGIN

constexpr std::uint32_t no_primitive = 0xFFFFFFFFu;

struct closest_hit {
    float distance_squared = std::numeric_limits<float>::infinity();
    std::uint32_t primitive = no_primitive;  ///< triangle / sphere / capsule index (compound: within `part`)
    std::uint32_t part = no_primitive;       ///< compound only: which part
    glm::vec3 point{0.0f};                   ///< closest point on the surface
    glm::vec3 barycentric{0.0f};             ///< triangles only
    closest_feature feature = closest_feature::none;  ///< spheres and capsules report face
    std::uint8_t feature_index = 0;  ///< triangles: vertex 0..2 (a, b, c) or edge 0 (ab), 1 (bc), 2 (ca)
    bool found() const noexcept { return primitive != no_primitive; }
};

struct ray_hit {
    float t = std::numeric_limits<float>::infinity();
    std::uint32_t primitive = no_primitive;
    glm::vec3 barycentric{0.0f};
    bool found() const noexcept { return primitive != no_primitive; }
};

namespace detail {

// Shared with other pelt headers (anatomy.hpp, bvh.hpp): defined once per TU.
#ifndef PELT_DETAIL_FINITE3_DEFINED
#define PELT_DETAIL_FINITE3_DEFINED
PELT_FORCE_INLINE bool finite3(const glm::vec3& p) noexcept {
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}
#endif

// A triangle in leaf order with its edge dot products, 48 bytes. abab is
// stored negated for slivers, which take the robust (slower) kernel.
struct leaf_triangle {
    glm::vec3 a;
    float abab;
    glm::vec3 b;
    float abac;
    glm::vec3 c;
    float acac;
};

inline leaf_triangle make_leaf_triangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) noexcept {
    const glm::vec3 ab = b - a, ac = c - a;
    const float abab = dot3(ab, ab);
    return leaf_triangle{a, is_sliver(a, b, c) ? -abab - 1.0f : abab, b, dot3(ab, ac), c, dot3(ac, ac)};
}

PELT_FORCE_INLINE triangle_closest closest_on_leaf(const glm::vec3& q, const leaf_triangle& t) noexcept {
    if (PELT_UNLIKELY(t.abab < 0.0f)) return closest_on_sliver(q, t.a, t.b, t.c);
    return closest_point_on_triangle(q, t.a, t.b - t.a, t.c - t.a, t.abab, t.abac, t.acac);
}

// Up to four triangles of one leaf in rows of four lanes, for the SIMD
// distance kernel. Rows: a (3), ab (3), ac (3), unit normal (3),
// 1/|ab|^2, 1/|ac|^2, 1/|bc|^2, and the barycentric solve k11, k12, k22.
// Unused lanes repeat the last triangle. Packets holding a sliver or a
// degenerate triangle are flagged and take the scalar kernel instead.
struct alignas(16) tri_packet {
    float row[18][4];
    std::uint32_t first;   // leaf-order index of lane 0
    std::uint32_t count;   // valid lanes
    std::uint32_t scalar;  // 1: use the scalar kernel
    std::uint32_t pad;
};

inline void fill_packet(tri_packet& p, const leaf_triangle* tris, std::uint32_t first, std::uint32_t count) noexcept {
    p.first = first;
    p.count = count;
    p.scalar = 0;
    p.pad = 0;
    for (std::uint32_t lane = 0; lane < 4; ++lane) {
        const leaf_triangle& t = tris[first + std::min(lane, count - 1)];
        if (t.abab < 0.0f) p.scalar = 1;
        const glm::dvec3 a(t.a), ab = glm::dvec3(t.b) - a, ac = glm::dvec3(t.c) - a, bc = ac - ab;
        const glm::dvec3 n = glm::cross(ab, ac);
        const double nl = glm::length(n);
        const double abab = glm::dot(ab, ab), acac = glm::dot(ac, ac), abac = glm::dot(ab, ac), bcbc = glm::dot(bc, bc);
        const double det = abab * acac - abac * abac;
        const double v[18] = {a.x,  a.y,  a.z,  ab.x, ab.y, ab.z, ac.x, ac.y, ac.z,
                              nl > 0 ? n.x / nl : 0.0, nl > 0 ? n.y / nl : 0.0, nl > 0 ? n.z / nl : 0.0,
                              abab > 0 ? 1.0 / abab : 0.0, acac > 0 ? 1.0 / acac : 0.0, bcbc > 0 ? 1.0 / bcbc : 0.0,
                              det > 0 ? acac / det : 0.0, det > 0 ? -abac / det : 0.0, det > 0 ? abab / det : 0.0};
        for (int r = 0; r < 18; ++r) p.row[r][lane] = static_cast<float>(v[r]);
        // a, ab, ac exactly as the scalar kernel sees them.
        const glm::vec3 abf = t.b - t.a, acf = t.c - t.a;
        for (int k = 0; k < 3; ++k) {
            p.row[k][lane] = t.a[k];
            p.row[3 + k][lane] = abf[k];
            p.row[6 + k][lane] = acf[k];
        }
    }
}

// Squared distances from q to the packet's four triangles: the projection
// when it falls inside, else the nearest of the three edges.
PELT_FORCE_INLINE f4 packet_distance_squared(const tri_packet& p, f4 qx, f4 qy, f4 qz) noexcept {
    const f4 zero = f4::set(0.0f), one = f4::set(1.0f);
    const f4 apx = qx - f4::load(p.row[0]), apy = qy - f4::load(p.row[1]), apz = qz - f4::load(p.row[2]);
    const f4 abx = f4::load(p.row[3]), aby = f4::load(p.row[4]), abz = f4::load(p.row[5]);
    const f4 acx = f4::load(p.row[6]), acy = f4::load(p.row[7]), acz = f4::load(p.row[8]);
    const f4 d1 = abx * apx + aby * apy + abz * apz;
    const f4 d2 = acx * apx + acy * apy + acz * apz;
    const f4 k12 = f4::load(p.row[16]);
    const f4 v = d1 * f4::load(p.row[15]) + d2 * k12;
    const f4 w = d1 * k12 + d2 * f4::load(p.row[17]);
    const f4 h = f4::load(p.row[9]) * apx + f4::load(p.row[10]) * apy + f4::load(p.row[11]) * apz;
    const f4 inside = cmp_ge(v, zero) & cmp_ge(w, zero) & cmp_le(v + w, one);
    // Edge ab.
    f4 t = vmin(vmax(d1 * f4::load(p.row[12]), zero), one);
    f4 ex = apx - t * abx, ey = apy - t * aby, ez = apz - t * abz;
    f4 edge = ex * ex + ey * ey + ez * ez;
    // Edge ac.
    t = vmin(vmax(d2 * f4::load(p.row[13]), zero), one);
    ex = apx - t * acx;
    ey = apy - t * acy;
    ez = apz - t * acz;
    edge = vmin(edge, ex * ex + ey * ey + ez * ez);
    // Edge bc.
    const f4 bpx = apx - abx, bpy = apy - aby, bpz = apz - abz;
    const f4 bcx = acx - abx, bcy = acy - aby, bcz = acz - abz;
    t = vmin(vmax((bpx * bcx + bpy * bcy + bpz * bcz) * f4::load(p.row[14]), zero), one);
    ex = bpx - t * bcx;
    ey = bpy - t * bcy;
    ez = bpz - t * bcz;
    edge = vmin(edge, ex * ex + ey * ey + ez * ez);
    return select(inside, h * h, edge);
}

// First-order far-field data of a node's triangles (Barill et al. 2018).
struct dipole {
    glm::vec3 center{0.0f};   // area-weighted centroid
    float radius = 0.0f;      // every vertex of the node is within radius of center
    glm::vec3 normal{0.0f};   // sum of area-weighted normals
    float area = 0.0f;
};

/// Closest-first traversal: leaf(first, count, best) may lower best.
template <class Leaf>
PELT_FORCE_INLINE void closest_traverse(const bvh_node* nodes, const glm::vec3& q, float& best, Leaf&& leaf) {
    struct entry {
        std::uint32_t node;
        float d;
    };
    entry stack[max_depth + 4];
    int top = 0;
    std::uint32_t cur = 0;
    if (!(point_box_distance_squared(q, nodes[0].lo, nodes[0].hi) < best)) return;
    for (;;) {
        const bvh_node& n = nodes[cur];
        if (n.leaf()) {
            leaf(n.index, n.count, best);
        } else {
            std::uint32_t a = n.index, b = n.index + 1;
            float da = point_box_distance_squared(q, nodes[a].lo, nodes[a].hi);
            float db = point_box_distance_squared(q, nodes[b].lo, nodes[b].hi);
            if (db < da) {
                std::swap(a, b);
                std::swap(da, db);
            }
            if (da < best) {
                if (db < best) stack[top++] = {b, db};
                cur = a;
                continue;
            }
        }
        bool more = false;
        while (top > 0) {
            const entry e = stack[--top];
            if (e.d < best) {
                cur = e.node;
                more = true;
                break;
            }
        }
        if (!more) return;
    }
}

/// Closest-first traversal of four-wide nodes: leaf(first, count, best) may
/// lower best. Children are visited nearest first; the others wait on the
/// stack with their box distance and are dropped when best has shrunk below it.
template <class Leaf>
PELT_FORCE_INLINE void closest_traverse4(const bvh4_node* nodes, const glm::vec3& q, float& best, Leaf&& leaf) {
    struct entry {
        std::uint32_t child, count;
        float d;
    };
    entry stack[3 * max_depth + 8];
    int top = 0;
    const f4 qx = f4::set(q.x), qy = f4::set(q.y), qz = f4::set(q.z), zero = f4::set(0.0f);
    std::uint32_t cur = 0;
    for (;;) {
        const bvh4_node& n = nodes[cur];
        const f4 dx = vmax(vmax(f4::load(n.lo[0]) - qx, qx - f4::load(n.hi[0])), zero);
        const f4 dy = vmax(vmax(f4::load(n.lo[1]) - qy, qy - f4::load(n.hi[1])), zero);
        const f4 dz = vmax(vmax(f4::load(n.lo[2]) - qz, qz - f4::load(n.hi[2])), zero);
        const f4 d2 = dx * dx + dy * dy + dz * dz;
        const int mask = less_mask(d2, f4::set(best));
        float d[4];
        d2.store(d);
        // Hit slots sorted by distance (at most four: insertion sort).
        int hit[4];
        int k = 0;
        for (int lane = 0; lane < 4; ++lane) {
            if (!((mask >> lane) & 1)) continue;
            int j = k++;
            while (j > 0 && d[hit[j - 1]] > d[lane]) {
                hit[j] = hit[j - 1];
                --j;
            }
            hit[j] = lane;
        }
        for (int j = k - 1; j >= 1; --j) stack[top++] = {n.child[hit[j]], n.count[hit[j]], d[hit[j]]};
        bool descend = false;
        if (k > 0) {
            const int lane = hit[0];
            if (n.count[lane] == 0) {
                cur = n.child[lane];
                descend = true;
            } else {
                leaf(n.child[lane], n.count[lane], best);
            }
        }
        if (descend) continue;
        bool more = false;
        while (top > 0) {
            const entry e = stack[--top];
            if (!(e.d < best)) continue;
            if (e.count == 0) {
                cur = e.child;
                more = true;
                break;
            }
            leaf(e.child, e.count, best);
        }
        if (!more) return;
    }
}

/// Every leaf whose box passes `node_test(node)`.
template <class NodeTest, class Leaf>
void overlap_traverse(const bvh_node* nodes, std::size_t node_count, NodeTest&& node_test, Leaf&& leaf) {
    if (node_count == 0 || !node_test(nodes[0])) return;
    std::uint32_t stack[max_depth + 4];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const bvh_node& n = nodes[stack[--top]];
        if (n.leaf()) {
            leaf(n.index, n.count);
            continue;
        }
        if (node_test(nodes[n.index + 1])) stack[top++] = n.index + 1;
        if (node_test(nodes[n.index])) stack[top++] = n.index;
    }
}

PELT_FORCE_INLINE bool box_contains(const bvh_node& n, const glm::vec3& q) noexcept {
    return q.x >= n.lo[0] && q.x <= n.hi[0] && q.y >= n.lo[1] && q.y <= n.hi[1] && q.z >= n.lo[2] && q.z <= n.hi[2];
}

inline glm::vec3 safe_normalize(const glm::dvec3& v) noexcept {
    const double len = glm::length(v);
    return len > 0.0 && std::isfinite(len) ? glm::vec3(v / len) : glm::vec3(0.0f);
}

}  // namespace detail

/// BVH over the triangles of an indexed mesh.
class triangle_bvh {
public:
    explicit triangle_bvh(const context& ctx = default_context())
        : nodes_(ctx.allocator_for<bvh_node>()),
          wide_(ctx.allocator_for<bvh4_node>()),
          wide_src_(ctx.allocator_for<std::uint32_t>()),
          packets_(ctx.allocator_for<detail::tri_packet>()),
          packet_leaves_(ctx.allocator_for<std::uint32_t>()),
          leaf_tris_(ctx.allocator_for<detail::leaf_triangle>()),
          leaf_ids_(ctx.allocator_for<std::uint32_t>()),
          positions_(ctx.allocator_for<glm::vec3>()),
          triangles_(ctx.allocator_for<glm::uvec3>()),
          face_normals_(ctx.allocator_for<glm::vec3>()),
          edge_normals_(ctx.allocator_for<glm::vec3>()),
          tri_edges_(ctx.allocator_for<std::uint32_t>()),
          vertex_normals_(ctx.allocator_for<glm::vec3>()),
          dipoles_(ctx.allocator_for<detail::dipole>()) {}

    /// Validates the mesh (pelt::validate) and builds. O(N log N).
    static result<triangle_bvh> build(const mesh_view& m, const bvh_build_options& o = {},
                                      const context& ctx = default_context()) {
        PELT_TRY(validate(m));
        if (m.triangle_count() >= (std::size_t(1) << 30))
            return status::error(errc::out_of_memory, "mesh has %zu triangles, more than the BVH's 2^30 limit",
                                 m.triangle_count());
        triangle_bvh t(ctx);
        const std::size_t nv = m.vertex_count(), nt = m.triangle_count();
        t.positions_.resize(nv);
        for (std::size_t i = 0; i < nv; ++i) t.positions_[i] = m.positions[i];
        t.triangles_.resize(nt);
        for (std::size_t i = 0; i < nt; ++i) t.triangles_[i] = m.triangle(i);

        PELT_TRY(build_bvh(
            t.nodes_, t.leaf_ids_, nt,
            [&t](std::size_t i, glm::vec3& lo, glm::vec3& hi) {
                const glm::uvec3 f = t.triangles_[i];
                const glm::vec3 &a = t.positions_[f.x], &b = t.positions_[f.y], &c = t.positions_[f.z];
                lo = glm::min(a, glm::min(b, c));
                hi = glm::max(a, glm::max(b, c));
            },
            o, ctx));
        t.leaf_tris_.resize(nt);
        t.build_topology(ctx);
        collapse_bvh4(t.wide_, t.wide_src_, t.nodes_);
        // Leaf slots of the wide nodes point at their first packet.
        std::uint32_t packets = 0;
        for (bvh4_node& w : t.wide_)
            for (int k = 0; k < 4; ++k)
                if (w.count[k] > 0) {
                    t.packet_leaves_.push_back(w.child[k]);
                    t.packet_leaves_.push_back(w.count[k]);
                    w.child[k] = packets;
                    packets += (w.count[k] + 3) / 4;
                }
        t.packets_.resize(packets);
        t.update_geometry(ctx);
        t.build_cost_ = bvh_sah_cost(t.nodes_);
        return t;
    }

    /// The closest point of the surface to q that is closer than max_distance
    /// (an upper bound that prunes the search; the hit is not found when no
    /// triangle is that close, or q is not finite, or the squared distance
    /// overflows float).
    closest_hit closest_point(const glm::vec3& q, float max_distance = std::numeric_limits<float>::infinity()) const {
        closest_hit h;
        if (nodes_.empty() || !detail::finite3(q) || !(max_distance >= 0.0f)) return h;
        float best = std::isinf(max_distance) ? max_distance : max_distance * max_distance;
        std::uint32_t best_i = no_primitive;
        const detail::leaf_triangle* tris = leaf_tris_.data();
        const detail::tri_packet* packets = packets_.data();
        const detail::f4 qx = detail::f4::set(q.x), qy = detail::f4::set(q.y), qz = detail::f4::set(q.z);
        detail::closest_traverse4(wide_.data(), q, best, [&](std::uint32_t pk, std::uint32_t count, float& bd) {
            for (std::uint32_t done = 0; done < count; done += 4, ++pk) {
                const detail::tri_packet& p = packets[pk];
                if (PELT_UNLIKELY(p.scalar != 0)) {
                    for (std::uint32_t i = p.first; i < p.first + p.count; ++i) {
                        const float d2 = detail::closest_on_leaf(q, tris[i]).distance_squared;
                        if (d2 < bd) {
                            bd = d2;
                            best_i = i;
                        }
                    }
                    continue;
                }
                float d[4];
                detail::packet_distance_squared(p, qx, qy, qz).store(d);
                for (std::uint32_t lane = 0; lane < p.count; ++lane)
                    if (d[lane] < bd) {
                        bd = d[lane];
                        best_i = p.first + lane;
                    }
            }
        });
        if (best_i == no_primitive) return h;
        const triangle_closest c = detail::closest_on_leaf(q, tris[best_i]);
        h.distance_squared = c.distance_squared;
        h.primitive = leaf_ids_[best_i];
        h.point = c.point;
        h.barycentric = c.barycentric;
        h.feature = c.feature;
        h.feature_index = c.index;
        return h;
    }

    /// Distance to the surface, negative inside. Closed meshes: the sign comes
    /// from the angle-weighted pseudonormal of the closest feature. Open meshes
    /// (closed() false): from the generalized winding number. +inf for a
    /// non-finite q or an empty BVH.
    float signed_distance(const glm::vec3& q) const {
        const closest_hit h = closest_point(q);
        if (!h.found()) return std::numeric_limits<float>::infinity();
        const float d = std::sqrt(h.distance_squared);
        if (!closed_) return winding_number(q) >= 0.5 ? -d : d;
        const glm::vec3 n = pseudonormal(h.primitive, h.feature, h.feature_index);
        return detail::dot3(q - h.point, n) < 0.0f ? -d : d;
    }

    /// Generalized winding number: ~1 inside a closed, outward-oriented
    /// surface, ~0 outside, fractional near holes. accuracy = beta of Barill
    /// et al.: clusters farther than beta times their radius use a dipole
    /// (2 gives about 1e-3 relative error; 0 or less: exact sum over every
    /// triangle).
    double winding_number(const glm::vec3& q, double accuracy = 2.0) const {
        if (nodes_.empty() || !detail::finite3(q)) return 0.0;
        const glm::dvec3 qd(q);
        double sum = 0.0;
        std::uint32_t stack[detail::max_depth + 4];
        int top = 0;
        stack[top++] = 0;
        const double beta2 = accuracy > 0.0 ? accuracy * accuracy : 0.0;
        while (top > 0) {
            const std::uint32_t ni = stack[--top];
            const bvh_node& n = nodes_[ni];
            if (beta2 > 0.0) {
                const detail::dipole& dp = dipoles_[ni];
                const glm::dvec3 r = glm::dvec3(dp.center) - qd;
                const double r2 = glm::dot(r, r);
                const double rad = dp.radius;
                if (r2 > beta2 * rad * rad) {
                    const double len = std::sqrt(r2);
                    sum += glm::dot(r, glm::dvec3(dp.normal)) / (r2 * len);
                    continue;
                }
            }
            if (n.leaf()) {
                for (std::uint32_t i = n.index; i < n.index + n.count; ++i) {
                    const glm::uvec3 f = triangles_[leaf_ids_[i]];
                    sum += triangle_solid_angle(qd, glm::dvec3(positions_[f.x]), glm::dvec3(positions_[f.y]),
                                                glm::dvec3(positions_[f.z]));
                }
                continue;
            }
            stack[top++] = n.index;
            stack[top++] = n.index + 1;
        }
        return sum / (4.0 * 3.14159265358979323846);
    }

    /// Robust inside test for closed meshes: winding number >= 0.5.
    bool inside(const glm::vec3& q) const { return winding_number(q) >= 0.5; }

    /// Nearest hit of origin + t * dir with t in [0, t_max]. Not found for a
    /// zero or non-finite direction or origin.
    ray_hit raycast(const glm::vec3& origin, const glm::vec3& dir,
                    float t_max = std::numeric_limits<float>::infinity()) const {
        ray_hit h;
        if (nodes_.empty() || !detail::finite3(origin) || !detail::finite3(dir) || !(t_max >= 0.0f)) return h;
        if (dir.x == 0.0f && dir.y == 0.0f && dir.z == 0.0f) return h;
        glm::vec3 inv;
        for (int k = 0; k < 3; ++k) inv[k] = dir[k] != 0.0f ? 1.0f / dir[k] : std::copysign(1e30f, dir[k]);
        auto slab = [&](const bvh_node& n, float t_hi) {
            float t0 = 0.0f, t1 = t_hi;
            for (int k = 0; k < 3; ++k) {
                float a = (n.lo[k] - origin[k]) * inv[k], b = (n.hi[k] - origin[k]) * inv[k];
                if (a > b) std::swap(a, b);
                t0 = a > t0 ? a : t0;
                t1 = b < t1 ? b : t1;
            }
            return t0 <= t1 ? t0 : std::numeric_limits<float>::infinity();
        };
        float best = t_max;
        std::uint32_t best_i = no_primitive;
        float bu = 0.0f, bv = 0.0f;
        struct entry {
            std::uint32_t node;
            float t;
        };
        entry stack[2 * detail::max_depth + 4];
        int top = 0;
        if (slab(nodes_[0], best) == std::numeric_limits<float>::infinity()) return h;
        stack[top++] = {0, 0.0f};
        while (top > 0) {
            const entry e = stack[--top];
            if (e.t > best) continue;
            const bvh_node& n = nodes_[e.node];
            if (n.leaf()) {
                for (std::uint32_t i = n.index; i < n.index + n.count; ++i) {
                    const detail::leaf_triangle& t = leaf_tris_[i];
                    float tt, u, v;
                    if (ray_triangle(tt, u, v, origin, dir, t.a, t.b - t.a, t.c - t.a, 0.0f, best)) {
                        if (tt < best || best_i == no_primitive) {
                            best = tt;
                            best_i = i;
                            bu = u;
                            bv = v;
                        }
                    }
                }
                continue;
            }
            const float ta = slab(nodes_[n.index], best), tb = slab(nodes_[n.index + 1], best);
            const bool a_first = ta <= tb;
            const entry ea{n.index, ta}, eb{n.index + 1, tb};
            const entry& near_e = a_first ? ea : eb;
            const entry& far_e = a_first ? eb : ea;
            if (far_e.t != std::numeric_limits<float>::infinity()) stack[top++] = far_e;
            if (near_e.t != std::numeric_limits<float>::infinity()) stack[top++] = near_e;
        }
        if (best_i == no_primitive) return h;
        h.t = best;
        h.primitive = leaf_ids_[best_i];
        h.barycentric = glm::vec3(1.0f - bu - bv, bu, bv);
        return h;
    }

    /// Ids of every triangle within `radius` of q (distance <= radius),
    /// ascending. `out` is cleared first.
    void within_radius(vector<std::uint32_t>& out, const glm::vec3& q, float radius) const {
        out.clear();
        if (nodes_.empty() || !detail::finite3(q) || !(radius >= 0.0f) || std::isinf(radius)) return;
        const float r2 = radius * radius;
        detail::overlap_traverse(
            nodes_.data(), nodes_.size(),
            [&](const bvh_node& n) { return point_box_distance_squared(q, n.lo, n.hi) <= r2; },
            [&](std::uint32_t first, std::uint32_t count) {
                for (std::uint32_t i = first; i < first + count; ++i)
                    if (detail::closest_on_leaf(q, leaf_tris_[i]).distance_squared <= r2) out.push_back(leaf_ids_[i]);
            });
        std::sort(out.begin(), out.end());
    }

    /// fn(triangle id) for every triangle whose box overlaps [lo, hi].
    template <class Fn>
    void for_each_overlapping(const glm::vec3& lo, const glm::vec3& hi, Fn&& fn) const {
        detail::overlap_traverse(
            nodes_.data(), nodes_.size(),
            [&](const bvh_node& n) {
                return !(n.lo[0] > hi.x || n.hi[0] < lo.x || n.lo[1] > hi.y || n.hi[1] < lo.y || n.lo[2] > hi.z ||
                         n.hi[2] < lo.z);
            },
            [&](std::uint32_t first, std::uint32_t count) {
                for (std::uint32_t i = first; i < first + count; ++i) fn(leaf_ids_[i]);
            });
    }

    /// New positions, same triangles (indices must match the built mesh).
    /// Updates boxes, pseudonormals and dipoles in O(N); the tree shape is
    /// kept, see refit_cost_ratio() for when to rebuild.
    status refit(const mesh_view& moved, const context& ctx = default_context()) {
        PELT_TRY(validate(moved));
        if (moved.vertex_count() != positions_.size() || moved.triangle_count() != triangles_.size())
            return status::error(errc::invalid_argument,
                                 "refit needs the same topology: the BVH has %zu vertices and %zu triangles, the "
                                 "moved mesh %zu and %zu",
                                 positions_.size(), triangles_.size(), moved.vertex_count(), moved.triangle_count());
        for (std::size_t i = 0; i < triangles_.size(); ++i)
            if (moved.triangle(i) != triangles_[i])
                return status::error(errc::invalid_argument,
                                     "refit needs the same topology: triangle %zu has different indices; rebuild "
                                     "the BVH instead",
                                     i);
        for (std::size_t i = 0; i < positions_.size(); ++i) positions_[i] = moved.positions[i];
        update_geometry(ctx);
        return status::success();
    }

    /// Surface-area cost of the current tree over its cost when built: a
    /// refitted tree whose ratio passes ~1.5 answers queries noticeably slower
    /// than a rebuilt one.
    double refit_cost_ratio() const noexcept {
        return build_cost_ > 0.0 ? bvh_sah_cost(nodes_) / build_cost_ : 1.0;
    }

    /// Every edge is shared by exactly two triangles.
    bool closed() const noexcept { return closed_; }
    std::size_t triangle_count() const noexcept { return triangles_.size(); }
    std::size_t vertex_count() const noexcept { return positions_.size(); }
    std::size_t node_count() const noexcept { return nodes_.size(); }
    bool empty() const noexcept { return nodes_.empty(); }
    /// The box of every triangle (empty aabb for an empty BVH).
    aabb bounds() const noexcept {
        aabb b;
        if (!nodes_.empty()) {
            b.min = glm::vec3(nodes_[0].lo[0], nodes_[0].lo[1], nodes_[0].lo[2]);
            b.max = glm::vec3(nodes_[0].hi[0], nodes_[0].hi[1], nodes_[0].hi[2]);
        }
        return b;
    }
    const vector<glm::vec3>& positions() const noexcept { return positions_; }
    const vector<glm::uvec3>& triangles() const noexcept { return triangles_; }
    const vector<bvh_node>& nodes() const noexcept { return nodes_; }

    /// The angle-weighted pseudonormal of a feature of triangle t (feature
    /// index as in triangle_closest: vertex 0..2, edge 0 = ab, 1 = bc, 2 = ca).
    glm::vec3 pseudonormal(std::uint32_t t, closest_feature f, std::uint8_t index) const noexcept {
        if (t >= triangles_.size()) return glm::vec3(0.0f);
        switch (f) {
            case closest_feature::vertex: return vertex_normals_[triangles_[t][index % 3]];
            case closest_feature::edge: return edge_normals_[tri_edges_[3 * t + index % 3]];
            default: return face_normals_[t];
        }
    }

private:
    // Edge ids per triangle corner and closedness: half-edges bucketed by
    // their smaller vertex, each (small) bucket sorted by the other vertex.
    // O(N) plus the bucket sorts; edge ids ascend with (lo, hi).
    void build_topology(const context& ctx) {
        const std::size_t nt = triangles_.size(), nv = positions_.size();
        vector<std::uint32_t> start = ctx.make_vector<std::uint32_t>(nv + 1, 0u);
        for (std::size_t t = 0; t < nt; ++t)
            for (int k = 0; k < 3; ++k) ++start[std::min(triangles_[t][k], triangles_[t][(k + 1) % 3]) + 1];
        for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
        struct half {
            std::uint32_t hi, id;
        };
        vector<half> halves = ctx.make_vector<half>();
        halves.resize(3 * nt);
        vector<std::uint32_t> fill(start.begin(), start.end() - 1, ctx.allocator_for<std::uint32_t>());
        for (std::size_t t = 0; t < nt; ++t)
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t a = triangles_[t][k], b = triangles_[t][(k + 1) % 3];
                halves[fill[std::min(a, b)]++] = {std::max(a, b), static_cast<std::uint32_t>(3 * t + k)};
            }
        tri_edges_.assign(3 * nt, 0);
        closed_ = true;
        std::uint32_t edges = 0;
        for (std::size_t v = 0; v < nv; ++v) {
            half* first = halves.data() + start[v];
            half* last = halves.data() + start[v + 1];
            std::sort(first, last, [](const half& x, const half& y) { return x.hi != y.hi ? x.hi < y.hi : x.id < y.id; });
            for (half* i = first; i < last;) {
                half* j = i;
                while (j < last && j->hi == i->hi) ++j;
                if (i->hi != v && j - i != 2) closed_ = false;
                for (half* k = i; k < j; ++k) tri_edges_[k->id] = edges;
                ++edges;
                i = j;
            }
        }
        edge_normals_.assign(edges, glm::vec3(0.0f));
    }

    // Leaf triangles, packets, boxes, pseudonormals and dipoles from positions_.
    void update_geometry(const context& ctx) {
        const std::size_t nt = triangles_.size(), nv = positions_.size();
        parallel_for(ctx, nt, 16384, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                const glm::uvec3 f = triangles_[leaf_ids_[i]];
                leaf_tris_[i] = detail::make_leaf_triangle(positions_[f.x], positions_[f.y], positions_[f.z]);
            }
        });
        refit_bvh(nodes_, [&](bvh_node& n) {
            detail::bbox box;
            for (std::uint32_t i = n.index; i < n.index + n.count; ++i) {
                box.grow(leaf_tris_[i].a);
                box.grow(leaf_tris_[i].b);
                box.grow(leaf_tris_[i].c);
            }
            detail::set_node_box(n, box);
        });
        refit_bvh4(wide_, wide_src_, nodes_);
        std::uint32_t pk = 0;
        for (std::size_t l = 0; l + 1 < packet_leaves_.size(); l += 2) {
            const std::uint32_t first = packet_leaves_[l], count = packet_leaves_[l + 1];
            for (std::uint32_t done = 0; done < count; done += 4)
                detail::fill_packet(packets_[pk++], leaf_tris_.data(), first + done, std::min(4u, count - done));
        }

        // Pseudonormals (double accumulation, stored as unit floats).
        face_normals_.resize(nt);
        vector<glm::dvec3> vacc = ctx.make_vector<glm::dvec3>(nv, glm::dvec3(0.0));
        vector<glm::dvec3> eacc = ctx.make_vector<glm::dvec3>(edge_normals_.size(), glm::dvec3(0.0));
        for (std::size_t t = 0; t < nt; ++t) {
            const glm::uvec3 f = triangles_[t];
            const glm::dvec3 p[3] = {glm::dvec3(positions_[f.x]), glm::dvec3(positions_[f.y]),
                                     glm::dvec3(positions_[f.z])};
            const glm::dvec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
            const double len = glm::length(n);
            const glm::dvec3 u = len > 0.0 ? n / len : glm::dvec3(0.0);
            face_normals_[t] = glm::vec3(u);
            for (int k = 0; k < 3; ++k) {
                eacc[tri_edges_[3 * t + k]] += u;
                const glm::dvec3 e0 = p[(k + 1) % 3] - p[k], e1 = p[(k + 2) % 3] - p[k];
                const double l0 = glm::length(e0), l1 = glm::length(e1);
                if (l0 > 0.0 && l1 > 0.0) {
                    const double c = std::max(-1.0, std::min(1.0, glm::dot(e0, e1) / (l0 * l1)));
                    vacc[f[k]] += std::acos(c) * u;
                }
            }
        }
        for (std::size_t e = 0; e < eacc.size(); ++e) edge_normals_[e] = detail::safe_normalize(eacc[e]);
        vertex_normals_.resize(nv);
        for (std::size_t v = 0; v < nv; ++v) vertex_normals_[v] = detail::safe_normalize(vacc[v]);

        // Dipoles bottom-up.
        dipoles_.assign(nodes_.size(), detail::dipole{});
        for (std::size_t i = nodes_.size(); i-- > 0;) {
            if (i == 1 && nodes_.size() > 1) continue;
            const bvh_node& n = nodes_[i];
            detail::dipole& d = dipoles_[i];
            glm::dvec3 c(0.0), nn(0.0);
            double area = 0.0;
            if (n.leaf()) {
                for (std::uint32_t k = n.index; k < n.index + n.count; ++k) {
                    const detail::leaf_triangle& t = leaf_tris_[k];
                    const glm::dvec3 a(t.a), b(t.b), cc(t.c);
                    const glm::dvec3 cr = 0.5 * glm::cross(b - a, cc - a);
                    const double ar = glm::length(cr);
                    nn += cr;
                    area += ar;
                    c += ar * (a + b + cc) / 3.0;
                }
            } else {
                for (std::uint32_t k = n.index; k < n.index + 2; ++k) {
                    const detail::dipole& ch = dipoles_[k];
                    nn += glm::dvec3(ch.normal);
                    area += ch.area;
                    c += double(ch.area) * glm::dvec3(ch.center);
                }
            }
            const glm::dvec3 box_center(0.5 * (double(n.lo[0]) + n.hi[0]), 0.5 * (double(n.lo[1]) + n.hi[1]),
                                        0.5 * (double(n.lo[2]) + n.hi[2]));
            c = area > 0.0 ? c / area : box_center;
            // Radius: enclose the node's box from the center (a bound on every vertex).
            double r2 = 0.0;
            for (int corner = 0; corner < 8; ++corner) {
                const glm::dvec3 p(corner & 1 ? n.hi[0] : n.lo[0], corner & 2 ? n.hi[1] : n.lo[1],
                                   corner & 4 ? n.hi[2] : n.lo[2]);
                r2 = std::max(r2, glm::dot(p - c, p - c));
            }
            d.center = glm::vec3(c);
            d.normal = glm::vec3(nn);
            d.area = static_cast<float>(area);
            d.radius = static_cast<float>(std::sqrt(r2)) * (1.0f + 1e-5f);
        }
    }

    vector<bvh_node> nodes_;
    vector<bvh4_node> wide_;
    vector<std::uint32_t> wide_src_;
    vector<detail::tri_packet> packets_;
    vector<std::uint32_t> packet_leaves_;  // (first, count) per wide leaf slot, in packet order
    vector<detail::leaf_triangle> leaf_tris_;
    vector<std::uint32_t> leaf_ids_;
    vector<glm::vec3> positions_;
    vector<glm::uvec3> triangles_;
    vector<glm::vec3> face_normals_;
    vector<glm::vec3> edge_normals_;
    vector<std::uint32_t> tri_edges_;
    vector<glm::vec3> vertex_normals_;
    vector<detail::dipole> dipoles_;
    double build_cost_ = 0.0;
    bool closed_ = false;
};

namespace detail {

// What the analytic BVHs need from a shape.
inline bool shape_valid(const sphere& s) noexcept {
    return finite3(s.center) && std::isfinite(s.radius) && s.radius >= 0.0f;
}
inline bool shape_valid(const capsule& c) noexcept {
    return finite3(c.a) && finite3(c.b) && std::isfinite(c.radius) && c.radius >= 0.0f;
}
inline bbox shape_box(const sphere& s) noexcept {
    bbox b;
    b.lo = s.center - glm::vec3(s.radius);
    b.hi = s.center + glm::vec3(s.radius);
    return b;
}
inline bbox shape_box(const capsule& c) noexcept {
    bbox b;
    b.lo = glm::min(c.a, c.b) - glm::vec3(c.radius);
    b.hi = glm::max(c.a, c.b) + glm::vec3(c.radius);
    return b;
}
// The point of the shape's core (center / segment) closest to q.
PELT_FORCE_INLINE glm::vec3 shape_core_point(const glm::vec3&, const sphere& s) noexcept { return s.center; }
PELT_FORCE_INLINE glm::vec3 shape_core_point(const glm::vec3& q, const capsule& c) noexcept {
    return closest_point_on_segment(q, c.a, c.b);
}
PELT_FORCE_INLINE float shape_signed_distance(const glm::vec3& q, const sphere& s) noexcept {
    const glm::vec3 d = q - s.center;
    return std::sqrt(dot3(d, d)) - s.radius;
}
PELT_FORCE_INLINE float shape_signed_distance(const glm::vec3& q, const capsule& c) noexcept {
    const glm::vec3 d = q - shape_core_point(q, c);
    return std::sqrt(dot3(d, d)) - c.radius;
}
inline glm::vec3 shape_surface_point(const glm::vec3& q, const glm::vec3& core, float radius,
                                     const glm::vec3& fallback_dir) noexcept {
    const glm::vec3 d = q - core;
    const float len = std::sqrt(dot3(d, d));
    if (!(len > 0.0f)) return core + radius * fallback_dir;
    return core + (radius / len) * d;
}
inline glm::vec3 shape_fallback_dir(const sphere&) noexcept { return glm::vec3(1, 0, 0); }
inline glm::vec3 shape_fallback_dir(const capsule& c) noexcept {
    // Any direction perpendicular to the axis.
    const glm::vec3 ax = c.b - c.a;
    glm::vec3 p = std::fabs(ax.x) <= std::fabs(ax.y) && std::fabs(ax.x) <= std::fabs(ax.z)
                      ? glm::vec3(0, -ax.z, ax.y)
                      : (std::fabs(ax.y) <= std::fabs(ax.z) ? glm::vec3(-ax.z, 0, ax.x) : glm::vec3(-ax.y, ax.x, 0));
    const float len = std::sqrt(dot3(p, p));
    return len > 0.0f ? p / len : glm::vec3(1, 0, 0);
}
inline const char* shape_name(const sphere&) noexcept { return "sphere"; }
inline const char* shape_name(const capsule&) noexcept { return "capsule"; }

}  // namespace detail

/// BVH over analytic solids (pelt::sphere or pelt::capsule). Distances are
/// to the surface of the union's members; signed distance is the union's
/// min over members (exact outside, a bound inside).
template <class Shape>
class shape_bvh {
public:
    explicit shape_bvh(const context& ctx = default_context())
        : nodes_(ctx.allocator_for<bvh_node>()),
          shapes_(ctx.allocator_for<Shape>()),
          ids_(ctx.allocator_for<std::uint32_t>()) {}

    /// n == 0 gives an empty BVH (every query: not found / +inf / outside).
    /// Shapes with non-finite data or a negative radius are an error.
    static result<shape_bvh> build(const Shape* s, std::size_t n, const bvh_build_options& o = {},
                                   const context& ctx = default_context()) {
        if (n > 0 && s == nullptr) return status::error(errc::invalid_argument, "%zu shapes given as a null pointer", n);
        for (std::size_t i = 0; i < n; ++i)
            if (!detail::shape_valid(s[i]))
                return status::error(errc::invalid_argument,
                                     "%s %zu has a non-finite coordinate or radius, or a negative radius",
                                     detail::shape_name(s[i]), i);
        shape_bvh b(ctx);
        PELT_TRY(build_bvh(
            b.nodes_, b.ids_, n,
            [s](std::size_t i, glm::vec3& lo, glm::vec3& hi) {
                const detail::bbox box = detail::shape_box(s[i]);
                lo = box.lo;
                hi = box.hi;
            },
            o, ctx));
        b.shapes_.resize(n);
        for (std::size_t i = 0; i < n; ++i) b.shapes_[i] = s[b.ids_[i]];
        return b;
    }

    /// Closest point on the surface of any member (unsigned distance), closer
    /// than max_distance. feature is face; barycentric is unused.
    closest_hit closest_point(const glm::vec3& q, float max_distance = std::numeric_limits<float>::infinity()) const {
        closest_hit h;
        if (nodes_.empty() || !detail::finite3(q) || !(max_distance >= 0.0f)) return h;
        float best = std::isinf(max_distance) ? max_distance : max_distance * max_distance;
        std::uint32_t best_i = no_primitive;
        detail::closest_traverse(nodes_.data(), q, best, [&](std::uint32_t first, std::uint32_t count, float& bd) {
            for (std::uint32_t i = first; i < first + count; ++i) {
                const float sd = detail::shape_signed_distance(q, shapes_[i]);
                const float d2 = sd * sd;
                if (d2 < bd) {
                    bd = d2;
                    best_i = i;
                }
            }
        });
        if (best_i == no_primitive) return h;
        const Shape& s = shapes_[best_i];
        const float sd = detail::shape_signed_distance(q, s);
        h.distance_squared = sd * sd;
        h.primitive = ids_[best_i];
        h.point = detail::shape_surface_point(q, detail::shape_core_point(q, s), s.radius, detail::shape_fallback_dir(s));
        h.feature = closest_feature::face;
        return h;
    }

    /// min over members of their signed distance (negative inside any).
    float signed_distance(const glm::vec3& q) const {
        if (nodes_.empty() || !detail::finite3(q)) return std::numeric_limits<float>::infinity();
        float deepest = 0.0f;
        bool in = false;
        detail::overlap_traverse(
            nodes_.data(), nodes_.size(), [&](const bvh_node& n) { return detail::box_contains(n, q); },
            [&](std::uint32_t first, std::uint32_t count) {
                for (std::uint32_t i = first; i < first + count; ++i) {
                    const float sd = detail::shape_signed_distance(q, shapes_[i]);
                    if (sd <= 0.0f && (!in || sd < deepest)) {
                        deepest = sd;
                        in = true;
                    }
                }
            });
        if (in) return deepest;
        const closest_hit h = closest_point(q);
        return h.found() ? std::sqrt(h.distance_squared) : std::numeric_limits<float>::infinity();
    }

    /// Inside (or on) any member.
    bool inside(const glm::vec3& q) const {
        if (nodes_.empty() || !detail::finite3(q)) return false;
        bool in = false;
        detail::overlap_traverse(
            nodes_.data(), nodes_.size(), [&](const bvh_node& n) { return !in && detail::box_contains(n, q); },
            [&](std::uint32_t first, std::uint32_t count) {
                for (std::uint32_t i = first; i < first + count && !in; ++i)
                    if (detail::shape_signed_distance(q, shapes_[i]) <= 0.0f) in = true;
            });
        return in;
    }

    std::size_t size() const noexcept { return shapes_.size(); }
    bool empty() const noexcept { return nodes_.empty(); }
    aabb bounds() const noexcept {
        aabb b;
        if (!nodes_.empty()) {
            b.min = glm::vec3(nodes_[0].lo[0], nodes_[0].lo[1], nodes_[0].lo[2]);
            b.max = glm::vec3(nodes_[0].hi[0], nodes_[0].hi[1], nodes_[0].hi[2]);
        }
        return b;
    }

private:
    vector<bvh_node> nodes_;
    vector<Shape> shapes_;  // in leaf order
    vector<std::uint32_t> ids_;
};

using sphere_bvh = shape_bvh<sphere>;
using capsule_bvh = shape_bvh<capsule>;

/// Several BVHs queried as one (the anatomy: bone meshes, muscle capsules,
/// organ spheres, markers). Part ids are given in the order of add().
class compound_bvh {
public:
    enum class part_kind : std::uint8_t { triangles, spheres, capsules };

    explicit compound_bvh(const context& ctx = default_context())
        : meshes_(ctx.allocator_for<triangle_bvh>()),
          spheres_(ctx.allocator_for<sphere_bvh>()),
          capsules_(ctx.allocator_for<capsule_bvh>()),
          parts_(ctx.allocator_for<part>()) {}

    std::uint32_t add(triangle_bvh&& b) {
        meshes_.push_back(std::move(b));
        return add_part(part_kind::triangles, meshes_.size() - 1, meshes_.back().bounds());
    }
    std::uint32_t add(sphere_bvh&& b) {
        spheres_.push_back(std::move(b));
        return add_part(part_kind::spheres, spheres_.size() - 1, spheres_.back().bounds());
    }
    std::uint32_t add(capsule_bvh&& b) {
        capsules_.push_back(std::move(b));
        return add_part(part_kind::capsules, capsules_.size() - 1, capsules_.back().bounds());
    }

    /// Closest point over all parts, closer than max_distance.
    closest_hit closest_point(const glm::vec3& q, float max_distance = std::numeric_limits<float>::infinity()) const {
        closest_hit best;
        if (!detail::finite3(q) || !(max_distance >= 0.0f)) return best;
        float bound = max_distance;
        float bound2 = std::isinf(max_distance) ? max_distance : max_distance * max_distance;
        for (std::uint32_t p = 0; p < parts_.size(); ++p) {
            const part& pt = parts_[p];
            if (pt.box.empty() || !(box_distance_squared(pt, q) < bound2)) continue;
            closest_hit h;
            switch (pt.kind) {
                case part_kind::triangles: h = meshes_[pt.index].closest_point(q, bound); break;
                case part_kind::spheres: h = spheres_[pt.index].closest_point(q, bound); break;
                case part_kind::capsules: h = capsules_[pt.index].closest_point(q, bound); break;
            }
            if (h.found() && h.distance_squared < bound2) {
                best = h;
                best.part = p;
                bound2 = h.distance_squared;
                bound = std::sqrt(bound2);
            }
        }
        return best;
    }

    /// min over parts of their signed distance (negative inside any part).
    float signed_distance(const glm::vec3& q) const {
        if (!detail::finite3(q)) return std::numeric_limits<float>::infinity();
        float best = std::numeric_limits<float>::infinity();
        for (const part& pt : parts_) {
            if (pt.box.empty()) continue;
            // Outside a part's box its signed distance is at least the box distance.
            const float bd2 = box_distance_squared(pt, q);
            if (bd2 > 0.0f && best <= 0.0f) continue;
            if (bd2 > 0.0f && std::sqrt(bd2) >= best) continue;
            float sd = std::numeric_limits<float>::infinity();
            switch (pt.kind) {
                case part_kind::triangles: sd = meshes_[pt.index].signed_distance(q); break;
                case part_kind::spheres: sd = spheres_[pt.index].signed_distance(q); break;
                case part_kind::capsules: sd = capsules_[pt.index].signed_distance(q); break;
            }
            best = std::min(best, sd);
        }
        return best;
    }

    /// Inside any part (triangle parts: winding number >= 0.5).
    bool inside(const glm::vec3& q) const {
        if (!detail::finite3(q)) return false;
        for (const part& pt : parts_) {
            if (pt.box.empty() || box_distance_squared(pt, q) > 0.0f) continue;
            bool in = false;
            switch (pt.kind) {
                case part_kind::triangles: in = meshes_[pt.index].inside(q); break;
                case part_kind::spheres: in = spheres_[pt.index].inside(q); break;
                case part_kind::capsules: in = capsules_[pt.index].inside(q); break;
            }
            if (in) return true;
        }
        return false;
    }

    std::size_t part_count() const noexcept { return parts_.size(); }
    part_kind kind(std::uint32_t part_id) const noexcept { return parts_[part_id].kind; }
    /// The triangle BVH of a triangle part (nullptr for other kinds).
    const triangle_bvh* mesh_part(std::uint32_t part_id) const noexcept {
        return part_id < parts_.size() && parts_[part_id].kind == part_kind::triangles
                   ? &meshes_[parts_[part_id].index]
                   : nullptr;
    }
    aabb bounds() const noexcept {
        aabb b;
        for (const part& pt : parts_)
            if (!pt.box.empty()) {
                b.expand(pt.box.min);
                b.expand(pt.box.max);
            }
        return b;
    }

private:
    struct part {
        part_kind kind;
        std::uint32_t index;
        aabb box;
    };
    std::uint32_t add_part(part_kind k, std::size_t index, const aabb& box) {
        parts_.push_back(part{k, static_cast<std::uint32_t>(index), box});
        return static_cast<std::uint32_t>(parts_.size() - 1);
    }
    static float box_distance_squared(const part& pt, const glm::vec3& q) noexcept {
        const float lo[3] = {pt.box.min.x, pt.box.min.y, pt.box.min.z};
        const float hi[3] = {pt.box.max.x, pt.box.max.y, pt.box.max.z};
        return point_box_distance_squared(q, lo, hi);
    }

    vector<triangle_bvh> meshes_;
    vector<sphere_bvh> spheres_;
    vector<capsule_bvh> capsules_;
    vector<part> parts_;
};

namespace detail {

inline bool share_vertex(const glm::uvec3& a, const glm::uvec3& b) noexcept {
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            if (a[i] == b[j]) return true;
    return false;
}

inline void triangle_corners(glm::dvec3 out[3], const triangle_bvh& b, std::uint32_t t) noexcept {
    const glm::uvec3 f = b.triangles()[t];
    for (int k = 0; k < 3; ++k) out[k] = glm::dvec3(b.positions()[f[k]]);
}

// Intersecting pairs between each triangle of `a` and the triangles of
// `tree`; when self is set, only pairs (i, j > i) not sharing a vertex.
inline std::size_t count_pairs(const triangle_bvh& a, const triangle_bvh& tree, bool self, const context& ctx) {
    const std::size_t n = a.triangle_count();
    const std::size_t grain = 1024;
    vector<std::size_t> counts = ctx.make_vector<std::size_t>((n + grain - 1) / grain, 0);
    parallel_for(ctx, n, grain, [&](std::size_t begin, std::size_t end) {
        std::size_t c = 0;
        for (std::size_t i = begin; i < end; ++i) {
            glm::dvec3 ti[3];
            triangle_corners(ti, a, static_cast<std::uint32_t>(i));
            const glm::uvec3 fi = a.triangles()[i];
            glm::vec3 lo = a.positions()[fi.x], hi = lo;
            for (int k = 1; k < 3; ++k) {
                lo = glm::min(lo, a.positions()[fi[k]]);
                hi = glm::max(hi, a.positions()[fi[k]]);
            }
            tree.for_each_overlapping(lo, hi, [&](std::uint32_t j) {
                if (self && (j <= i || share_vertex(fi, tree.triangles()[j]))) return;
                glm::dvec3 tj[3];
                triangle_corners(tj, tree, j);
                if (triangles_intersect(ti, tj)) ++c;
            });
        }
        counts[begin / grain] = c;
    });
    std::size_t total = 0;
    for (std::size_t c : counts) total += c;
    return total;
}

}  // namespace detail

/// Pairs of triangles of m that intersect (touching counts), excluding pairs
/// that share a vertex index. O(N log N + K).
inline result<std::size_t> count_self_intersections(const mesh_view& m, const context& ctx = default_context()) {
    result<triangle_bvh> b = triangle_bvh::build(m, {}, ctx);
    if (!b) return b.error();
    return detail::count_pairs(*b, *b, true, ctx);
}

/// Pairs (triangle of a, triangle of b) that intersect.
inline result<std::size_t> count_intersections(const mesh_view& a, const mesh_view& b,
                                               const context& ctx = default_context()) {
    result<triangle_bvh> ba = triangle_bvh::build(a, {}, ctx);
    if (!ba) return ba.error();
    result<triangle_bvh> bb = triangle_bvh::build(b, {}, ctx);
    if (!bb) return bb.error();
    return detail::count_pairs(*ba, *bb, false, ctx);
}

/// Batch queries through the job hook (chunks of 256 queries). Work with any
/// of triangle_bvh, sphere_bvh, capsule_bvh, compound_bvh.
template <class Bvh>
void closest_points(closest_hit* out, const Bvh& bvh, const glm::vec3* queries, std::size_t n,
                    const context& ctx = default_context(),
                    float max_distance = std::numeric_limits<float>::infinity()) {
    parallel_for(ctx, n, 256, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) out[i] = bvh.closest_point(queries[i], max_distance);
    });
}

template <class Bvh>
void signed_distances(float* out, const Bvh& bvh, const glm::vec3* queries, std::size_t n,
                      const context& ctx = default_context()) {
    parallel_for(ctx, n, 256, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) out[i] = bvh.signed_distance(queries[i]);
    });
}

/// out[i] = 1 when queries[i] is inside.
template <class Bvh>
void inside_tests(std::uint8_t* out, const Bvh& bvh, const glm::vec3* queries, std::size_t n,
                  const context& ctx = default_context()) {
    parallel_for(ctx, n, 256, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) out[i] = bvh.inside(queries[i]) ? 1 : 0;
    });
}

inline void winding_numbers(double* out, const triangle_bvh& bvh, const glm::vec3* queries, std::size_t n,
                            const context& ctx = default_context(), double accuracy = 2.0) {
    parallel_for(ctx, n, 256, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) out[i] = bvh.winding_number(queries[i], accuracy);
    });
}

inline void raycasts(ray_hit* out, const triangle_bvh& bvh, const glm::vec3* origins, const glm::vec3* directions,
                     std::size_t n, const context& ctx = default_context(),
                     float t_max = std::numeric_limits<float>::infinity()) {
    parallel_for(ctx, n, 256, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) out[i] = bvh.raycast(origins[i], directions[i], t_max);
    });
}

PELT_NAMESPACE_END

#endif  // PELT_GEOMETRY_BVH_HPP
