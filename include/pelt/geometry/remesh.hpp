// pelt/geometry/remesh.hpp - isotropic and adaptive surface remeshing with
// edge split, edge collapse, edge flip and tangential relaxation.
//
// Technique: Botsch & Kobbelt, "A remeshing approach to multiresolution
// modeling" (SGP 2004): per iteration, split every edge longer than 4/3 of its
// target length, collapse every edge shorter than 4/5 of it (unless that
// makes an edge longer than 4/3), flip edges that bring the valences of the
// four vertices closer to 6 (4 on a boundary), then move every vertex toward
// the centroid of its neighbours in its tangent plane and project it back
// onto the reference surface. The target length may vary over the surface
// (Dunyach, Vanderhaeghe, Barthe, Botsch, "Adaptive remeshing for real-time
// mesh deformation", Eurographics 2013): from the curvature of the input,
// L = sqrt(6 e / k - 3 e^2) for a tolerance e and the largest absolute normal
// curvature k at a vertex, limited in how fast it grows (gradation), and/or
// from a caller's sizing callback (distance to an anatomy, feature size),
// always clamped to [min_edge_length, max_edge_length].
//
// What the remesher keeps:
//   - manifoldness and orientation: every operation is a local rewrite of a
//     corner table (link condition for collapses, no duplicate edges for
//     flips), checked again on output;
//   - boundary loops (eye, mouth and neck openings, UV seams stored as cut
//     vertices): the input's boundary vertices never move and are not
//     removed (unless boundary_collapse_ratio lets one merge with a nearly
//     coincident neighbour on its loop); boundary edges are split along the
//     boundary and vertices made there may only collapse along it, so each
//     loop keeps its vertices, its order and its polyline;
//   - per-vertex region labels: a collapse needs equal labels, and a vertex
//     on a label border only collapses into another border vertex; a split
//     vertex takes its edge's label (the smaller one across a border);
//   - UVs: a split vertex gets the average of its edge's, a relaxed vertex
//     the value interpolated in its old fan at its new place, a collapse keeps
//     the survivor's, so a field linear over a flat part stays linear;
//   - the midline (optional mirror plane): vertices on the plane stay on it,
//     move only within it, and only collapse into other midline vertices;
//     edges along it are not flipped. In mirror_symmetric mode the positive
//     half is remeshed against the plane (its cut is a boundary whose
//     vertices slide along the plane) and mirrored, so the result is
//     symmetric by construction;
//   - orientation relative to the input normal field: a new or moved triangle
//     whose normal deviates from any of its vertices' reference normals by
//     more than max_normal_deviation_deg is not made;
//   - no self-intersection where the caller gives a guard: it sees the whole
//     mesh after every pass and a pass it rejects is taken back whole.
//
// Complexity: per iteration O(E log E) to rank the candidate edges plus
// O(E d^2) for the local checks (d: vertex valence), and one closest-point
// query (O(log F) typical) per split and relaxed vertex. Allocation: the
// corner table and per-vertex state (about 100 bytes per vertex), a BVH over
// the input when it is the reference (about 250 bytes per input triangle; not
// built when a projector callback is given and curvature adaptation is off),
// and, with a guard, one snapshot of the state per pass; all through the
// context. Operations are applied in a fixed order (candidates sorted by
// length, then by vertex index), so the result is deterministic; they run on
// the calling thread because each one changes what the next one sees.
//
// Bad input (NaN or Inf, out-of-range indices, degenerate or non-manifold
// triangles, inconsistently oriented triangles, bad option values, a
// mirror-symmetric request on a mesh the plane does not cut along its edges)
// gives a status and leaves the mesh unchanged. Vertices no triangle uses are
// dropped.
#ifndef PELT_GEOMETRY_REMESH_HPP
#define PELT_GEOMETRY_REMESH_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"
#include "pelt/geometry/bvh.hpp"

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>

PELT_NAMESPACE_BEGIN

/// Moves a point onto the reference surface. Without one, the reference is
/// the input mesh itself (closest point, normals interpolated from its
/// area-weighted vertex normals).
struct remesh_projector {
    /// Move `point` onto the surface and write the unit surface normal there;
    /// return false when it cannot (the point stays; the normal is ignored).
    bool (*project)(void* user, glm::vec3& point, glm::vec3& normal) = nullptr;
    void* user = nullptr;
};

/// The edge length wanted near a point (feature size, distance to an
/// anatomy, ...). Values that are not finite and positive are ignored.
struct remesh_sizing {
    float (*target)(void* user, const glm::vec3& point) = nullptr;
    void* user = nullptr;
};

/// Decides where a new or moved vertex may go: may adjust `point` (for
/// example push it out of an obstacle along `normal`, the reference normal
/// there) and returns false to refuse the place (the split or move is not made).
struct remesh_placement {
    bool (*place)(void* user, glm::vec3& point, const glm::vec3& normal) = nullptr;
    void* user = nullptr;
    /// Optional, for relaxation: asked with the vertex's old and new place
    /// (after place()); false refuses that one move (the rest of the pass stays).
    bool (*move)(void* user, const glm::vec3& from, const glm::vec3& to) = nullptr;
};

/// Asked after every pass with the whole current mesh (mirrored in
/// mirror_symmetric mode); returning false takes the pass back. A
/// self-intersection guard returns false when the mesh intersects itself.
struct remesh_guard {
    bool (*accept)(void* user, const mesh_view& m) = nullptr;
    void* user = nullptr;
};

struct remesh_options {
    /// Target edge length; 0: the mean edge length of the input.
    float target_edge_length = 0.0f;
    float min_edge_length = 0.0f;  ///< lower bound of the target; 0: target / 8
    float max_edge_length = 0.0f;  ///< upper bound of the target; 0: target
    /// > 0: adapt the target to the input's curvature, L = sqrt(6 e / k - 3 e^2)
    /// with e this tolerance (the allowed distance of an edge midpoint to the
    /// surface). 0: no curvature adaptation.
    float curvature_tolerance = 0.0f;
    /// How fast a curvature target may grow with distance (length per length).
    float gradation = 0.5f;
    int iterations = 8;  ///< split / collapse / flip / relax rounds
    /// Input boundary vertices stay (0), or may collapse along their loop
    /// into a neighbour when the boundary edge between them is shorter than
    /// this times the target (two nearly coincident rim vertices make
    /// slivers no other operation can mend). Never across the boundary.
    float boundary_collapse_ratio = 0.0f;
    /// After the iterations, triangles with a smaller angle than this get a
    /// quality-driven flip or collapse (whichever raises the smallest angle
    /// around them), a relaxation and a second such pass. 0: none.
    float sliver_angle_deg = 20.0f;
    /// Between the two sliver passes every vertex is relaxed (true), or only
    /// the vertices of triangles still below sliver_angle_deg (false: the
    /// rest of the mesh stays where it is, so a fitted skin keeps its
    /// distances to what it was fitted to).
    bool sliver_relax_all = true;
    /// A new or moved triangle may deviate at most this much from the
    /// reference normal of each of its vertices.
    float max_normal_deviation_deg = 60.0f;

    /// Mirror plane dot(mirror_normal, p) == mirror_offset (normal need not be
    /// unit length). Vertices within midline_tolerance of it are on the midline.
    bool use_mirror_plane = false;
    glm::vec3 mirror_normal{1.0f, 0.0f, 0.0f};
    float mirror_offset = 0.0f;
    float midline_tolerance = 0.0f;  ///< 0: 1e-5 of the input's bounding-box diagonal
    /// Remesh the positive half and mirror it (needs use_mirror_plane and a
    /// mesh the plane cuts along its edges; the negative half of the input is
    /// replaced by the mirror image of the positive one). UVs are copied to
    /// the mirrored vertices; labels go through mirror_regions when given
    /// (label l becomes mirror_regions[l] for l < mirror_region_count).
    bool mirror_symmetric = false;
    const region_id* mirror_regions = nullptr;
    std::size_t mirror_region_count = 0;

    remesh_projector projector;
    remesh_sizing sizing;
    remesh_placement placement;
    remesh_guard guard;
    /// Ask the guard once per iteration (and once for the final sliver
    /// passes) instead of after every pass: a quarter of the guard's cost, but
    /// a refusal takes a whole iteration back.
    bool guard_per_iteration = false;
    std::size_t max_triangles = std::size_t(1) << 24;  ///< splitting stops at this many triangles
};

struct remesh_report {
    std::size_t splits = 0, collapses = 0, flips = 0, relaxed = 0;
    std::size_t rejected_moves = 0;    ///< relaxation moves that would have flipped or degenerated a triangle
    std::size_t guard_rejections = 0;  ///< passes taken back because the guard refused them
    int iterations = 0;
    std::size_t triangles_before = 0, triangles_after = 0;
    float target_edge_length = 0.0f;                     ///< as resolved
    float min_angle_before_deg = 0.0f, min_angle_after_deg = 0.0f;
    float max_aspect_before = 0.0f, max_aspect_after = 0.0f;
    double seconds = 0.0;
};

/// Shape of a mesh's triangles.
struct mesh_quality {
    float min_angle_deg = 0.0f;  ///< smallest triangle angle
    float max_aspect = 0.0f;     ///< largest L_max * perimeter / (4 sqrt(3) area); 1 for equilateral, inf for zero area
    float mean_edge_length = 0.0f;
};

/// Min angle, max aspect ratio and mean edge length over all triangles. O(F), no allocation.
inline mesh_quality measure_mesh_quality(const vec3_view& positions, const index_view& indices) noexcept {
    mesh_quality q;
    q.min_angle_deg = 180.0f;
    double edge_sum = 0.0;
    const std::size_t nt = indices.size() / 3;
    for (std::size_t t = 0; t < nt; ++t) {
        const glm::dvec3 p[3] = {glm::dvec3(positions[indices[3 * t]]), glm::dvec3(positions[indices[3 * t + 1]]),
                                 glm::dvec3(positions[indices[3 * t + 2]])};
        double l[3], lmax = 0.0, per = 0.0;
        for (int k = 0; k < 3; ++k) {
            l[k] = glm::length(p[(k + 1) % 3] - p[k]);
            lmax = std::max(lmax, l[k]);
            per += l[k];
            edge_sum += l[k];
        }
        const double area = 0.5 * glm::length(glm::cross(p[1] - p[0], p[2] - p[0]));
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 u = p[(k + 1) % 3] - p[k], v = p[(k + 2) % 3] - p[k];
            const double ang = std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v)) * 57.29577951308232;
            q.min_angle_deg = std::min(q.min_angle_deg, float(ang));
        }
        const double aspect = area > 0.0 ? lmax * per / (4.0 * std::sqrt(3.0) * area)
                                         : std::numeric_limits<double>::infinity();
        q.max_aspect = std::max(q.max_aspect, float(aspect));
    }
    if (nt == 0) q.min_angle_deg = 0.0f;
    q.mean_edge_length = nt ? float(edge_sum / double(3 * nt)) : 0.0f;
    return q;
}

inline mesh_quality measure_mesh_quality(const mesh& m) noexcept {
    const mesh_view v = view_of(m);
    return measure_mesh_quality(v.positions, v.indices);
}

namespace detail {

constexpr std::uint32_t rm_none = 0xFFFFFFFFu;
constexpr float quality_floor = 0.35f;   // radians (20 degrees)
constexpr float collapse_floor = 0.1f;   // radians (5.7 degrees): coarsening passes through worse fans

enum rm_flag : std::uint8_t {
    rm_boundary = 1,  // on a boundary loop of the input
    rm_locked = 2,    // an input boundary vertex: never moves, never goes away
    rm_midline = 4,   // on the mirror plane
    rm_cut = 8,       // on the cut of the half mesh (mirror_symmetric): a boundary that slides along the plane
    rm_dead = 16,
};

inline std::uint32_t rm_next(std::uint32_t c) noexcept { return c - c % 3 + (c + 1) % 3; }
inline std::uint32_t rm_prev(std::uint32_t c) noexcept { return c - c % 3 + (c + 2) % 3; }

// Everything a pass changes; copied whole for a guard's snapshot.
struct rm_state {
    vector<glm::vec3> pos;
    vector<glm::vec2> uv;
    vector<region_id> lab;
    vector<glm::vec3> ref;   // reference normal
    vector<float> curv;      // curvature target (inf when not adapting)
    vector<float> len;       // target edge length
    vector<std::uint8_t> flag;
    vector<std::uint32_t> src;  // input vertex, or rm_none for a vertex the remesher made
    vector<std::uint32_t> V;    // corner -> vertex; V[3f] == rm_none for a dead face
    vector<std::uint32_t> O;    // corner -> opposite corner, rm_none on a boundary
    vector<std::uint8_t> cut;   // corner -> its opposite boundary edge is a cut edge
    vector<std::uint32_t> vc;   // vertex -> one of its corners

    explicit rm_state(const context& ctx)
        : pos(ctx.allocator_for<glm::vec3>()), uv(ctx.allocator_for<glm::vec2>()),
          lab(ctx.allocator_for<region_id>()), ref(ctx.allocator_for<glm::vec3>()),
          curv(ctx.allocator_for<float>()), len(ctx.allocator_for<float>()),
          flag(ctx.allocator_for<std::uint8_t>()), src(ctx.allocator_for<std::uint32_t>()),
          V(ctx.allocator_for<std::uint32_t>()), O(ctx.allocator_for<std::uint32_t>()),
          cut(ctx.allocator_for<std::uint8_t>()), vc(ctx.allocator_for<std::uint32_t>()) {}
};

struct rm_edge {
    float key;  // length relative to the target
    std::uint32_t a, b;
    bool operator<(const rm_edge& o) const noexcept {
        if (key != o.key) return key < o.key;
        if (a != o.a) return a < o.a;
        return b < o.b;
    }
};

class remesher {
public:
    remesher(const remesh_options& o, const context& ctx)
        : o_(o), ctx_(ctx), s_(ctx), snapshot_(ctx), bvh_(ctx), in_normals_(ctx.allocator_for<glm::vec3>()),
          in_curv_(ctx.allocator_for<float>()), in_tris_(ctx.allocator_for<glm::uvec3>()), ring_(ctx.allocator_for<std::uint32_t>()),
          ring2_(ctx.allocator_for<std::uint32_t>()), ring3_(ctx.allocator_for<std::uint32_t>()),
          nb_(ctx.allocator_for<std::uint32_t>()), nb2_(ctx.allocator_for<std::uint32_t>()),
          nb3_(ctx.allocator_for<std::uint32_t>()), edges_(ctx.allocator_for<rm_edge>()), out_(ctx),
          relax_only_(ctx.allocator_for<unsigned char>()) {}

    remesh_report report;

    status run(mesh& m);

private:
    const remesh_options& o_;
    const context& ctx_;
    rm_state s_, snapshot_;
    bool has_uv_ = false, has_lab_ = false, has_normals_ = false, adapt_ = false;
    float target_ = 0.0f, lo_ = 0.0f, hi_ = 0.0f, cos_dev_ = 0.5f, tol_ = 0.0f;
    glm::vec3 pn_{1.0f, 0.0f, 0.0f};
    float pd_ = 0.0f;
    bool plane_ = false, half_ = false, guarding_ = false;
    triangle_bvh bvh_;
    bool have_bvh_ = false;
    vector<glm::vec3> in_normals_;
    vector<float> in_curv_;
    vector<glm::uvec3> in_tris_;
    vector<std::uint32_t> ring_, ring2_, ring3_, nb_, nb2_, nb3_;
    vector<rm_edge> edges_;
    mesh out_;
    vector<unsigned char> relax_only_;  // non-empty: relax_pass moves only the marked vertices

    // ---- small helpers -------------------------------------------------
    bool face_alive(std::uint32_t c) const { return s_.V[c - c % 3] != rm_none; }
    float sd(const glm::vec3& p) const { return glm::dot(pn_, p) - pd_; }
    glm::vec3 snap(const glm::vec3& p) const { return p - pn_ * sd(p); }
    float edge_target(std::uint32_t a, std::uint32_t b) const { return 0.5f * (s_.len[a] + s_.len[b]); }
    bool is_bnd(std::uint32_t v) const { return (s_.flag[v] & (rm_boundary | rm_cut)) != 0; }

    float clamp_len(float l) const { return std::min(hi_, std::max(lo_, l)); }
    float target_at(const glm::vec3& p, float curv) const {
        float l = std::min(target_, curv);
        if (o_.sizing.target) {
            const float c = o_.sizing.target(o_.sizing.user, p);
            if (std::isfinite(c) && c > 0.0f) l = std::min(l, c);
        }
        return clamp_len(l);
    }

    void ring(std::uint32_t v, vector<std::uint32_t>& out) const {
        out.clear();
        const std::uint32_t s = s_.vc[v];
        if (s == rm_none) return;
        std::uint32_t c = s;
        bool open = false;
        for (std::size_t guard = 0; guard < 4096; ++guard) {
            out.push_back(c);
            const std::uint32_t d = s_.O[rm_prev(c)];
            if (d == rm_none) {
                open = true;
                break;
            }
            c = rm_prev(d);
            if (c == s) break;
        }
        if (!open) return;
        c = s;
        for (std::size_t guard = 0; guard < 4096; ++guard) {
            const std::uint32_t d = s_.O[rm_next(c)];
            if (d == rm_none) break;
            c = rm_next(d);
            out.push_back(c);
        }
    }

    void neighbors(std::uint32_t v, vector<std::uint32_t>& out, vector<std::uint32_t>& corners) const {
        ring(v, corners);
        out.clear();
        auto add = [&](std::uint32_t w) {
            for (std::uint32_t u : out)
                if (u == w) return;
            out.push_back(w);
        };
        for (std::uint32_t c : corners) {
            add(s_.V[rm_next(c)]);
            add(s_.V[rm_prev(c)]);
        }
    }

    // The corner opposite edge {a, b}, or rm_none.
    std::uint32_t find_edge(std::uint32_t a, std::uint32_t b) {
        ring(a, ring2_);
        for (std::uint32_t c : ring2_) {
            if (s_.V[rm_next(c)] == b) return rm_prev(c);
            if (s_.V[rm_prev(c)] == b) return rm_next(c);
        }
        return rm_none;
    }

    bool label_border(std::uint32_t v, const vector<std::uint32_t>& nb) const {
        if (!has_lab_) return false;
        for (std::uint32_t w : nb)
            if (s_.lab[w] != s_.lab[v]) return true;
        return false;
    }

    // Whether triangle (a, b, c) is non-degenerate and agrees with the
    // reference normals of the vertices it is made of; its smallest angle.
    bool triangle_ok(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec3& ra,
                     const glm::vec3& rb, const glm::vec3& rc, float* min_angle) const {
        const glm::vec3 n = glm::cross(b - a, c - a);
        const float l2 = std::max(glm::dot(b - a, b - a), std::max(glm::dot(c - b, c - b), glm::dot(a - c, a - c)));
        const float nl = glm::length(n);
        if (!(nl > 1e-7f * l2) || !std::isfinite(nl)) return false;
        // The reference normal field at the centroid: the mean of the corners'.
        const glm::vec3 r = ra + rb + rc;
        if (!(glm::dot(n, r) >= cos_dev_ * nl * glm::length(r))) return false;
        if (min_angle) *min_angle = min_angle_of(a, b, c);
        return true;
    }

    // The smallest angle is the one opposite the shortest edge.
    static float min_angle_of(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
        const glm::vec3 ab = b - a, bc = c - b, ca = a - c;
        const float lab = glm::dot(ab, ab), lbc = glm::dot(bc, bc), lca = glm::dot(ca, ca);
        const float area2 = glm::length(glm::cross(ab, -ca));
        float d;
        if (lab <= lbc && lab <= lca) d = -glm::dot(bc, ca);       // at c
        else if (lbc <= lca) d = -glm::dot(ab, ca);                // at a
        else d = -glm::dot(ab, bc);                                // at b
        return std::atan2(area2, d);
    }

    bool project(glm::vec3& p, glm::vec3& n, float& curv) const {
        if (o_.projector.project) {
            glm::vec3 q = p, qn(0.0f);
            if (!o_.projector.project(o_.projector.user, q, qn)) return false;
            const float l = glm::length(qn);
            if (!detail::finite3(q) || !(l > 0.0f) || !std::isfinite(l)) return false;
            p = q;
            n = qn / l;
            if (have_bvh_ && adapt_) curv = lookup(p, nullptr, nullptr);
            return true;
        }
        if (!have_bvh_) return false;
        glm::vec3 q = p;
        const float c = lookup(q, &n, &q);
        if (!std::isfinite(q.x)) return false;
        p = q;
        if (adapt_) curv = c;
        return true;
    }

    // Closest point on the input: the interpolated curvature target there,
    // and optionally the point and interpolated normal.
    float lookup(const glm::vec3& p, glm::vec3* normal, glm::vec3* point) const {
        const closest_hit h = bvh_.closest_point(p);
        if (!h.found()) {
            if (point) point->x = std::numeric_limits<float>::quiet_NaN();
            return std::numeric_limits<float>::infinity();
        }
        const glm::uvec3 f = in_tris_[h.primitive];
        const glm::vec3 w = h.barycentric;
        if (point) *point = h.point;
        if (normal) {
            glm::vec3 n = w.x * in_normals_[f.x] + w.y * in_normals_[f.y] + w.z * in_normals_[f.z];
            float l = glm::length(n);
            if (!(l > 1e-12f)) {
                n = glm::cross(bvh_.positions()[f.y] - bvh_.positions()[f.x], bvh_.positions()[f.z] - bvh_.positions()[f.x]);
                l = glm::length(n);
            }
            *normal = l > 0.0f ? n / l : glm::vec3(0.0f, 0.0f, 1.0f);
        }
        if (in_curv_.empty()) return std::numeric_limits<float>::infinity();
        // Harmonic-like blend: the smallest corner target dominates near it.
        return w.x * in_curv_[f.x] + w.y * in_curv_[f.y] + w.z * in_curv_[f.z];
    }

    std::size_t alive_faces() const {
        std::size_t n = 0;
        for (std::size_t f = 0; f < s_.V.size() / 3; ++f) n += s_.V[3 * f] != rm_none;
        return n;
    }

    // ---- setup -----------------------------------------------------------
    status setup(const mesh& m);
    void compute_curvature_targets(const mesh& m, const vector<edge>& edges);

    // ---- operations --------------------------------------------------------
    void split(std::uint32_t k, const glm::vec3& pm, const glm::vec3& nm, float curv);
    void flip(std::uint32_t k);
    float collapse_quality(std::uint32_t k, std::uint32_t a, std::uint32_t b);
    void collapse(std::uint32_t k, std::uint32_t a, std::uint32_t b);
    void glue(std::uint32_t c1, std::uint32_t c2);
    void fix_corner(std::uint32_t v, const vector<std::uint32_t>& candidates);

    // ---- passes -----------------------------------------------------------
    std::size_t split_pass();
    std::size_t collapse_pass();
    std::size_t flip_pass();
    std::size_t relax_pass();
    void mark_sliver_vertices();
    std::size_t sliver_pass();
    bool flip_improves(std::uint32_t k, float current);
    template <class Pass>
    std::size_t guarded(Pass&& pass);

    void emit(mesh& out, bool attributes) const;

    // The caller's say on a vertex position (midline vertices go back onto the plane).
    bool place(glm::vec3& p, const glm::vec3& n, bool midline) const {
        if (!o_.placement.place) return true;
        glm::vec3 q = p;
        if (!o_.placement.place(o_.placement.user, q, n) || !detail::finite3(q)) return false;
        p = midline ? snap(q) : q;
        return true;
    }
};

inline void remesher::compute_curvature_targets(const mesh& m, const vector<edge>& edges) {
    const std::size_t n = m.vertex_count();
    vector<float> k = ctx_.make_vector<float>(n, 0.0f);
    for (const edge& e : edges) {
        const glm::vec3 d = m.positions[e.b] - m.positions[e.a];
        const float l2 = glm::dot(d, d);
        if (!(l2 > 0.0f)) continue;
        k[e.a] = std::max(k[e.a], std::abs(2.0f * glm::dot(in_normals_[e.a], d)) / l2);
        k[e.b] = std::max(k[e.b], std::abs(2.0f * glm::dot(in_normals_[e.b], d)) / l2);
    }
    const float eps = o_.curvature_tolerance;
    in_curv_.assign(n, std::numeric_limits<float>::infinity());
    for (std::size_t i = 0; i < n; ++i) {
        if (!(k[i] > 0.0f)) continue;
        const float q = 6.0f * eps / k[i] - 3.0f * eps * eps;
        in_curv_[i] = q > 0.0f ? std::sqrt(q) : lo_;
        in_curv_[i] = clamp_len(in_curv_[i]);
    }
    // Gradation: a target may grow at most `gradation` per unit of distance.
    for (int sweep = 0; sweep < 16; ++sweep) {
        bool changed = false;
        for (const edge& e : edges) {
            const float d = glm::length(m.positions[e.b] - m.positions[e.a]) * o_.gradation;
            if (in_curv_[e.a] + d < in_curv_[e.b]) {
                in_curv_[e.b] = in_curv_[e.a] + d;
                changed = true;
            }
            if (in_curv_[e.b] + d < in_curv_[e.a]) {
                in_curv_[e.a] = in_curv_[e.b] + d;
                changed = true;
            }
        }
        if (!changed) break;
    }
}

inline status remesher::setup(const mesh& m) {
    const mesh_view view = view_of(m);
    PELT_TRY(validate(view));
    if (!m.regions.empty() && m.regions.size() != m.vertex_count())
        return status::error(errc::invalid_mesh, "mesh has %zu region labels for %zu positions", m.regions.size(),
                             m.vertex_count());
    if (m.triangle_count() >= (std::size_t(1) << 29))
        return status::error(errc::out_of_memory, "mesh has %zu triangles, more than the remesher's 2^29 limit",
                             m.triangle_count());
    auto bad = [](float v) { return !std::isfinite(v) || v < 0.0f; };
    if (bad(o_.target_edge_length) || bad(o_.min_edge_length) || bad(o_.max_edge_length) ||
        bad(o_.curvature_tolerance) || bad(o_.gradation) || bad(o_.midline_tolerance) ||
        bad(o_.boundary_collapse_ratio) || bad(o_.sliver_angle_deg) || o_.sliver_angle_deg > 60.0f)
        return status::error(errc::invalid_argument,
                             "remesh lengths, tolerances and ratios must be finite and >= 0 (target %g, min %g, "
                             "max %g, curvature tolerance %g, gradation %g, midline tolerance %g, boundary collapse "
                             "ratio %g); the sliver angle must be in [0, 60] (%g)",
                             double(o_.target_edge_length), double(o_.min_edge_length), double(o_.max_edge_length),
                             double(o_.curvature_tolerance), double(o_.gradation), double(o_.midline_tolerance),
                             double(o_.boundary_collapse_ratio), double(o_.sliver_angle_deg));
    if (o_.iterations < 0 || o_.iterations > 1000)
        return status::error(errc::invalid_argument, "remesh iterations must be in [0, 1000], got %d", o_.iterations);
    if (!(o_.max_normal_deviation_deg > 0.0f && o_.max_normal_deviation_deg <= 180.0f))
        return status::error(errc::invalid_argument, "max_normal_deviation_deg must be in (0, 180], got %g",
                             double(o_.max_normal_deviation_deg));
    if (o_.mirror_symmetric && !o_.use_mirror_plane)
        return status::error(errc::invalid_argument, "mirror_symmetric remeshing needs use_mirror_plane");
    if (o_.mirror_region_count && !o_.mirror_regions)
        return status::error(errc::invalid_argument, "mirror_region_count is %zu but mirror_regions is null",
                             o_.mirror_region_count);
    if (o_.use_mirror_plane) {
        const float l = glm::length(o_.mirror_normal);
        if (!detail::finite3(o_.mirror_normal) || !std::isfinite(o_.mirror_offset) || !(l > 1e-20f))
            return status::error(errc::invalid_argument,
                                 "mirror plane normal (%g, %g, %g) offset %g must be finite with a non-zero normal",
                                 double(o_.mirror_normal.x), double(o_.mirror_normal.y), double(o_.mirror_normal.z),
                                 double(o_.mirror_offset));
        plane_ = true;
        pn_ = o_.mirror_normal / l;
        pd_ = o_.mirror_offset / l;
        half_ = o_.mirror_symmetric;
    }

    result<topology_report> topo = analyze_topology(view, nullptr, ctx_);
    if (!topo) return topo.error();
    if (topo->degenerate_faces)
        return status::error(errc::invalid_mesh, "mesh has %zu triangles that repeat a vertex", topo->degenerate_faces);
    if (topo->misoriented_edges)
        return status::error(errc::invalid_mesh, "mesh is not consistently oriented (%zu edges run the same way twice)",
                             topo->misoriented_edges);

    if (topo->nonmanifold_edges || topo->nonmanifold_vertices)
        return status::error(errc::invalid_mesh,
                             "mesh is not manifold (%zu edges with three or more triangles, %zu vertices whose "
                             "triangles do not form one fan)",
                             topo->nonmanifold_edges, topo->nonmanifold_vertices);
    has_uv_ = !m.uvs.empty();
    has_lab_ = !m.regions.empty();
    has_normals_ = !m.normals.empty();
    vector<edge> edges = ctx_.make_vector<edge>();
    PELT_TRY(extract_edges(edges, view, ctx_));
    double sum = 0.0;
    for (const edge& e : edges) sum += double(glm::length(m.positions[e.b] - m.positions[e.a]));
    const float mean = float(sum / double(edges.size()));
    target_ = o_.target_edge_length > 0.0f ? o_.target_edge_length : mean;
    if (!(target_ > 0.0f)) return status::error(errc::degenerate_input, "mesh edges have zero length");
    lo_ = o_.min_edge_length > 0.0f ? o_.min_edge_length : target_ / 8.0f;
    hi_ = o_.max_edge_length > 0.0f ? o_.max_edge_length : target_;
    if (lo_ > hi_)
        return status::error(errc::invalid_argument, "min_edge_length %g is larger than max_edge_length %g",
                             double(lo_), double(hi_));
    target_ = std::min(std::max(target_, lo_), hi_);
    report.target_edge_length = target_;
    cos_dev_ = float(std::cos(double(o_.max_normal_deviation_deg) * 0.017453292519943295));
    const aabb box = bounds(m);
    tol_ = o_.midline_tolerance > 0.0f ? o_.midline_tolerance : 1e-5f * glm::length(box.extent());

    // The input as reference: normals, curvature, BVH.
    adapt_ = o_.curvature_tolerance > 0.0f;
    in_normals_.resize(m.vertex_count());
    {
        auto outn = vec3_out_view::make(in_normals_.data(), in_normals_.size());
        if (!outn) return outn.error();
        PELT_TRY(compute_vertex_normals(*outn, view, ctx_));
    }
    if (adapt_) compute_curvature_targets(m, edges);
    if (!o_.projector.project || adapt_) {
        bvh_build_options bo;
        bo.closest_point_only = true;
        result<triangle_bvh> b = triangle_bvh::build(view, bo, ctx_);
        if (!b) return b.error();
        bvh_ = std::move(*b);
        have_bvh_ = true;
        in_tris_.resize(m.triangle_count());
        for (std::size_t t = 0; t < m.triangle_count(); ++t) in_tris_[t] = m.triangle(t);
    }

    // Faces to work on: all, or the positive half.
    const std::size_t nt = m.triangle_count();
    vector<std::uint32_t> faces = ctx_.make_vector<std::uint32_t>();
    faces.reserve(nt);
    if (half_) {
        std::size_t neg = 0;
        for (std::size_t t = 0; t < nt; ++t) {
            const glm::uvec3 f = m.triangle(t);
            float smin = std::numeric_limits<float>::max(), smax = -smin, ssum = 0.0f;
            for (int k = 0; k < 3; ++k) {
                const float d = sd(m.positions[f[k]]);
                smin = std::min(smin, d);
                smax = std::max(smax, d);
                ssum += d;
            }
            if (smin < -tol_ && smax > tol_)
                return status::error(errc::invalid_argument,
                                     "mirror_symmetric remeshing needs a mesh cut by the mirror plane along its edges: "
                                     "triangle %zu crosses the plane",
                                     t);
            if (smax <= tol_ && smin >= -tol_)
                return status::error(errc::invalid_argument,
                                     "mirror_symmetric remeshing: triangle %zu lies in the mirror plane", t);
            if (ssum > 0.0f) faces.push_back(std::uint32_t(t));
            else ++neg;
        }
        if (faces.empty() || neg == 0)
            return status::error(errc::invalid_argument,
                                 "mirror_symmetric remeshing: the mesh has %zu triangles on the positive side of the "
                                 "plane and %zu on the negative side; both must be present",
                                 faces.size(), neg);
    } else {
        for (std::size_t t = 0; t < nt; ++t) faces.push_back(std::uint32_t(t));
    }

    // Compact the vertices those faces use.
    vector<std::uint32_t> map = ctx_.make_vector<std::uint32_t>(m.vertex_count(), rm_none);
    std::uint32_t nv = 0;
    for (std::uint32_t t : faces)
        for (int k = 0; k < 3; ++k) map[m.indices[3 * t + k]] = 0;
    for (std::uint32_t v = 0; v < m.vertex_count(); ++v)
        if (map[v] != rm_none) map[v] = nv++;
    s_.pos.resize(nv);
    s_.ref.resize(nv);
    s_.src.resize(nv);
    s_.flag.assign(nv, 0);
    s_.curv.assign(nv, std::numeric_limits<float>::infinity());
    s_.len.resize(nv);
    if (has_uv_) s_.uv.resize(nv);
    if (has_lab_) s_.lab.resize(nv);
    for (std::uint32_t v = 0; v < m.vertex_count(); ++v) {
        const std::uint32_t w = map[v];
        if (w == rm_none) continue;
        s_.pos[w] = m.positions[v];
        s_.ref[w] = in_normals_[v];
        s_.src[w] = v;
        if (adapt_) s_.curv[w] = in_curv_[v];
        if (has_uv_) s_.uv[w] = m.uvs[v];
        if (has_lab_) s_.lab[w] = m.regions[v];
    }
    if (o_.projector.project) {
        // The caller's reference decides the normals.
        for (std::uint32_t v = 0; v < nv; ++v) {
            glm::vec3 p = s_.pos[v], n(0.0f);
            float c = s_.curv[v];
            if (project(p, n, c)) s_.ref[v] = n;
        }
    }
    for (std::uint32_t v = 0; v < nv; ++v) {
        if (!(glm::length(s_.ref[v]) > 0.5f)) s_.ref[v] = glm::vec3(0.0f);  // isolated normal: checks fail safe below
        s_.len[v] = target_at(s_.pos[v], s_.curv[v]);
    }

    // Corner table.
    const std::size_t nc = faces.size() * 3;
    s_.V.resize(nc);
    s_.O.assign(nc, rm_none);
    s_.cut.assign(nc, 0);
    s_.vc.assign(nv, rm_none);
    for (std::size_t f = 0; f < faces.size(); ++f)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = map[m.indices[3 * faces[f] + k]];
            s_.V[3 * f + k] = v;
            s_.vc[v] = std::uint32_t(3 * f + k);
        }
    vector<half_edge_key> keys = ctx_.make_vector<half_edge_key>();
    keys.reserve(nc);
    for (std::uint32_t c = 0; c < nc; ++c) {
        // the edge opposite corner c
        const std::uint32_t a = s_.V[rm_next(c)], b = s_.V[rm_prev(c)];
        keys.push_back({std::min(a, b), std::max(a, b), c});
    }
    std::sort(keys.begin(), keys.end());
    for (std::size_t i = 0; i < keys.size();) {
        std::size_t j = i;
        while (j < keys.size() && keys[j].lo == keys[i].lo && keys[j].hi == keys[i].hi) ++j;
        if (j - i == 2) {
            s_.O[keys[i].half_edge] = keys[i + 1].half_edge;
            s_.O[keys[i + 1].half_edge] = keys[i].half_edge;
        } else {
            // A boundary edge of the working mesh: the input's, or the cut.
            const std::uint32_t c = keys[i].half_edge;
            const std::uint32_t a = s_.V[rm_next(c)], b = s_.V[rm_prev(c)];
            bool is_cut = false;
            if (half_) {
                const std::uint32_t ia = std::min(s_.src[a], s_.src[b]), ib = std::max(s_.src[a], s_.src[b]);
                edge probe;
                probe.a = ia;
                probe.b = ib;
                const auto it = std::lower_bound(edges.begin(), edges.end(), probe, [](const edge& l, const edge& r) {
                    return l.a < r.a || (l.a == r.a && l.b < r.b);
                });
                is_cut = it != edges.end() && it->a == ia && it->b == ib && it->face_count == 2;
                if (is_cut && (std::abs(sd(s_.pos[a])) > tol_ || std::abs(sd(s_.pos[b])) > tol_))
                    return status::error(errc::invalid_argument,
                                         "mirror_symmetric remeshing: edge (%u, %u) joins the two halves but does not "
                                         "lie in the mirror plane",
                                         s_.src[a], s_.src[b]);
            }
            s_.cut[c] = is_cut ? 1 : 0;
            s_.flag[a] |= is_cut ? rm_cut : rm_boundary;
            s_.flag[b] |= is_cut ? rm_cut : rm_boundary;
        }
        i = j;
    }
    for (std::uint32_t v = 0; v < nv; ++v) {
        if (s_.flag[v] & rm_boundary) s_.flag[v] |= rm_locked;
        if (plane_ && std::abs(sd(s_.pos[v])) <= tol_) {
            s_.flag[v] |= rm_midline;
            if (!(s_.flag[v] & rm_locked)) s_.pos[v] = snap(s_.pos[v]);
        }
    }
    return status::success();
}

// ---- operations --------------------------------------------------------------

inline void remesher::split(std::uint32_t k, const glm::vec3& pm, const glm::vec3& nm, float curv) {
    const std::uint32_t n = rm_next(k), p = rm_prev(k), o = s_.O[k];
    const std::uint32_t x = s_.V[k], a = s_.V[n], b = s_.V[p];
    const std::uint32_t m = std::uint32_t(s_.pos.size());
    s_.pos.push_back(pm);
    s_.ref.push_back(nm);
    s_.src.push_back(rm_none);
    s_.curv.push_back(curv);
    s_.len.push_back(target_at(pm, curv));
    std::uint8_t fl = 0;
    const std::uint8_t both = s_.flag[a] & s_.flag[b];
    if (o == rm_none) fl |= s_.cut[k] ? rm_cut : rm_boundary;
    if (both & rm_midline) fl |= rm_midline;
    s_.flag.push_back(fl);
    if (has_uv_) s_.uv.push_back(0.5f * (s_.uv[a] + s_.uv[b]));
    if (has_lab_) s_.lab.push_back(std::min(s_.lab[a], s_.lab[b]));
    s_.vc.push_back(p);

    auto new_face = [&](std::uint32_t v0, std::uint32_t v1, std::uint32_t v2) {
        const std::uint32_t g = std::uint32_t(s_.V.size());
        s_.V.push_back(v0);
        s_.V.push_back(v1);
        s_.V.push_back(v2);
        for (int i = 0; i < 3; ++i) {
            s_.O.push_back(rm_none);
            s_.cut.push_back(0);
        }
        return g;
    };
    auto link = [&](std::uint32_t c, std::uint32_t d) {
        s_.O[c] = d;
        if (d != rm_none) s_.O[d] = c;
    };
    // f = (x, a, b) becomes (x, a, m); g = (x, m, b).
    s_.V[p] = m;
    const std::uint32_t g = new_face(x, m, b);
    link(g + 1, s_.O[n]);
    s_.cut[g + 1] = s_.cut[n];
    link(n, g + 2);
    s_.cut[n] = 0;
    if (o != rm_none) {
        // h = (y, b, a) becomes (y, b, m); q = (y, m, a).
        const std::uint32_t no = rm_next(o), po = rm_prev(o), y = s_.V[o];
        s_.V[po] = m;
        const std::uint32_t q = new_face(y, m, a);
        link(q + 1, s_.O[no]);
        s_.cut[q + 1] = s_.cut[no];
        link(no, q + 2);
        s_.cut[no] = 0;
        link(o, g);
        link(k, q);
    } else {
        s_.cut[g] = s_.cut[k];
    }
    s_.vc[a] = n;
    s_.vc[b] = g + 2;
    ++report.splits;
}

inline void remesher::flip(std::uint32_t k) {
    const std::uint32_t n = rm_next(k), p = rm_prev(k), o = s_.O[k], no = rm_next(o), po = rm_prev(o);
    const std::uint32_t x = s_.V[k], a = s_.V[n], b = s_.V[p], y = s_.V[o];
    const std::uint32_t On = s_.O[n], Ono = s_.O[no];
    const std::uint8_t cn = s_.cut[n], cno = s_.cut[no];
    s_.V[p] = y;   // f = (x, a, y)
    s_.V[po] = x;  // h = (y, b, x)
    s_.O[k] = Ono;
    s_.cut[k] = cno;
    if (Ono != rm_none) s_.O[Ono] = k;
    s_.O[o] = On;
    s_.cut[o] = cn;
    if (On != rm_none) s_.O[On] = o;
    s_.O[n] = no;
    s_.O[no] = n;
    s_.cut[n] = s_.cut[no] = 0;
    s_.vc[a] = n;
    s_.vc[b] = no;
    s_.vc[x] = k;
    s_.vc[y] = o;
    ++report.flips;
}

inline void remesher::glue(std::uint32_t c1, std::uint32_t c2) {
    const std::uint32_t u = s_.O[c1], w = s_.O[c2];
    if (u != rm_none) {
        s_.O[u] = w;
        if (w == rm_none) s_.cut[u] = s_.cut[c2];
    }
    if (w != rm_none) {
        s_.O[w] = u;
        if (u == rm_none) s_.cut[w] = s_.cut[c1];
    }
}

inline void remesher::fix_corner(std::uint32_t v, const vector<std::uint32_t>& candidates) {
    for (std::uint32_t c : candidates)
        if (face_alive(c) && s_.V[c] == v) {
            s_.vc[v] = c;
            return;
        }
}

// Smallest angle of the fan after collapsing a into b over the edge opposite
// corner k, or a negative value when the collapse is not allowed.
inline float remesher::collapse_quality(std::uint32_t k, std::uint32_t a, std::uint32_t b) {
    const std::uint8_t fa = s_.flag[a], fb = s_.flag[b];
    const std::uint32_t o = s_.O[k];
    if (fa & rm_locked) {
        // Only along its own loop, over a very short edge, never at a junction with the cut.
        if (o != rm_none || s_.cut[k] || (fa & rm_cut) || !(fb & rm_boundary)) return -1.0f;
        if (!(glm::length(s_.pos[a] - s_.pos[b]) < o_.boundary_collapse_ratio * edge_target(a, b))) return -1.0f;
    }
    if (is_bnd(a)) {
        if (o != rm_none) return -1.0f;
        if (s_.cut[k] != ((fa & rm_cut) ? 1 : 0)) return -1.0f;
    }
    if ((fa & rm_midline) && !(fb & rm_midline)) return -1.0f;
    if (has_lab_ && s_.lab[a] != s_.lab[b]) return -1.0f;
    const std::uint32_t x = s_.V[k], y = o != rm_none ? s_.V[o] : rm_none;
    // Ears: a removed face whose two other edges are both boundary.
    if (s_.O[rm_next(k)] == rm_none && s_.O[rm_prev(k)] == rm_none) return -1.0f;
    if (o != rm_none && s_.O[rm_next(o)] == rm_none && s_.O[rm_prev(o)] == rm_none) return -1.0f;
    neighbors(b, nb2_, ring2_);
    neighbors(a, nb_, ring_);
    if (has_lab_ && label_border(a, nb_) && !label_border(b, nb2_)) return -1.0f;
    // Link condition.
    std::size_t common = 0;
    for (std::uint32_t u : nb_)
        for (std::uint32_t w : nb2_)
            if (u == w) {
                if (u != x && u != y) return -1.0f;
                ++common;
            }
    if (common != (o != rm_none ? 2u : 1u)) return -1.0f;
    // Interior opposite vertices keep a valence of at least 3.
    {
        const std::uint32_t opp[2] = {x, y};
        for (std::uint32_t v : opp) {
            if (v == rm_none || is_bnd(v)) continue;
            neighbors(v, nb3_, ring3_);
            if (nb3_.size() <= 3) return -1.0f;
        }
    }
    // Geometry of the new fan of b; ring_ still holds a's corners.
    const glm::vec3 pb = s_.pos[b];
    const float reach = 4.0f / 3.0f;
    float q = 4.0f, old_min = 4.0f;
    for (std::uint32_t c : ring_)
        old_min = std::min(old_min, min_angle_of(s_.pos[a], s_.pos[s_.V[rm_next(c)]], s_.pos[s_.V[rm_prev(c)]]));
    for (std::uint32_t c : ring_) {
        const std::uint32_t v1 = s_.V[rm_next(c)], v2 = s_.V[rm_prev(c)];
        if (v1 == b || v2 == b) continue;  // a face that goes away
        const float l1 = glm::length(s_.pos[v1] - pb);
        if (l1 > reach * edge_target(b, v1)) return -1.0f;
        float ang = 0.0f;
        if (!triangle_ok(pb, s_.pos[v1], s_.pos[v2], s_.ref[b], s_.ref[v1], s_.ref[v2], &ang)) return -1.0f;
        q = std::min(q, ang);
    }
    // No collapse makes the neighbourhood's smallest angle worse than it was
    // or than collapse_floor, whichever is lower.
    if (q < std::min(old_min, collapse_floor)) return -1.0f;
    return q;
}

inline void remesher::collapse(std::uint32_t k, std::uint32_t a, std::uint32_t b) {
    const std::uint32_t o = s_.O[k];
    const std::uint32_t x = s_.V[k], y = o != rm_none ? s_.V[o] : rm_none;
    ring(a, ring_);
    ring(b, ring2_);
    glue(rm_next(k), rm_prev(k));
    if (o != rm_none) glue(rm_next(o), rm_prev(o));
    auto kill = [&](std::uint32_t c) {
        const std::uint32_t f = c - c % 3;
        for (int i = 0; i < 3; ++i) {
            s_.V[f + i] = rm_none;
            s_.O[f + i] = rm_none;
        }
    };
    // Remember corners at x and y for their new vc before the faces die.
    nb_.clear();
    auto collect = [&](std::uint32_t v) {
        if (v == rm_none) return;
        ring(v, nb2_);
        for (std::uint32_t c : nb2_) nb_.push_back(c);
    };
    collect(x);
    collect(y);
    kill(k);
    if (o != rm_none) kill(o);
    for (std::uint32_t c : ring_)
        if (face_alive(c)) s_.V[c] = b;
    s_.flag[a] |= rm_dead;
    s_.vc[a] = rm_none;
    for (std::uint32_t c : ring_) ring2_.push_back(c);
    fix_corner(b, ring2_);
    fix_corner(x, nb_);
    if (y != rm_none) fix_corner(y, nb_);
    ++report.collapses;
}

// ---- passes --------------------------------------------------------------------

inline std::size_t remesher::split_pass() {
    std::size_t total = 0;
    for (int sweep = 0; sweep < 16; ++sweep) {
        edges_.clear();
        const std::uint32_t nc = std::uint32_t(s_.V.size());
        for (std::uint32_t c = 0; c < nc; ++c) {
            if (s_.V[c - c % 3] == rm_none) continue;
            if (s_.O[c] != rm_none && s_.O[c] < c) continue;
            const std::uint32_t a = s_.V[rm_next(c)], b = s_.V[rm_prev(c)];
            const float l = glm::length(s_.pos[a] - s_.pos[b]) / edge_target(a, b);
            if (l > 4.0f / 3.0f) edges_.push_back({-l, std::min(a, b), std::max(a, b)});
        }
        if (edges_.empty()) break;
        std::sort(edges_.begin(), edges_.end());
        std::size_t done = 0;
        std::size_t faces = alive_faces();
        for (const rm_edge& e : edges_) {
            if (faces + 2 > o_.max_triangles) break;
            const std::uint32_t k = find_edge(e.a, e.b);
            if (k == rm_none) continue;
            const std::uint32_t a = s_.V[rm_next(k)], b = s_.V[rm_prev(k)];
            const std::uint32_t oo = s_.O[k];
            glm::vec3 pm = 0.5f * (s_.pos[a] + s_.pos[b]);
            glm::vec3 nm = s_.ref[a] + s_.ref[b];
            const float nl = glm::length(nm);
            nm = nl > 0.0f ? nm / nl : s_.ref[a];
            float curv = 0.5f * (s_.curv[a] + s_.curv[b]);
            const bool on_boundary = oo == rm_none && !s_.cut[k];
            if (!on_boundary) {
                // Project the midpoint; keep it flat if the projection would fold a triangle.
                glm::vec3 q = pm, qn = nm;
                float qc = curv;
                if (project(q, qn, qc)) {
                    if ((s_.flag[a] & s_.flag[b] & rm_midline) != 0) q = snap(q);
                    const std::uint32_t x = s_.V[k], y = oo != rm_none ? s_.V[oo] : rm_none;
                    bool ok = triangle_ok(s_.pos[x], s_.pos[a], q, s_.ref[x], s_.ref[a], qn, nullptr) &&
                              triangle_ok(s_.pos[x], q, s_.pos[b], s_.ref[x], qn, s_.ref[b], nullptr);
                    if (ok && y != rm_none)
                        ok = triangle_ok(s_.pos[y], s_.pos[b], q, s_.ref[y], s_.ref[b], qn, nullptr) &&
                             triangle_ok(s_.pos[y], q, s_.pos[a], s_.ref[y], qn, s_.ref[a], nullptr);
                    if (ok) {
                        pm = q;
                        nm = qn;
                        curv = qc;
                    }
                }
                if ((s_.flag[a] & s_.flag[b] & rm_midline) != 0) pm = snap(pm);
            }
            if (!place(pm, nm, (s_.flag[a] & s_.flag[b] & rm_midline) != 0)) continue;
            {
                // The new triangles must be valid and not much worse than the
                // old ones: splitting the long edge of a cap whose apex lies
                // near it makes a sliver (the flip pass mends such caps).
                const std::uint32_t x = s_.V[k], y = oo != rm_none ? s_.V[oo] : rm_none;
                float m1 = 0.0f, m2 = 0.0f, m3 = 4.0f, m4 = 4.0f;
                float old_min = min_angle_of(s_.pos[x], s_.pos[a], s_.pos[b]);
                bool ok = triangle_ok(s_.pos[x], s_.pos[a], pm, s_.ref[x], s_.ref[a], nm, &m1) &&
                          triangle_ok(s_.pos[x], pm, s_.pos[b], s_.ref[x], nm, s_.ref[b], &m2);
                if (ok && y != rm_none) {
                    old_min = std::min(old_min, min_angle_of(s_.pos[y], s_.pos[b], s_.pos[a]));
                    ok = triangle_ok(s_.pos[y], s_.pos[b], pm, s_.ref[y], s_.ref[b], nm, &m3) &&
                         triangle_ok(s_.pos[y], pm, s_.pos[a], s_.ref[y], nm, s_.ref[a], &m4);
                }
                if (!ok || std::min(std::min(m1, m2), std::min(m3, m4)) < std::min(0.5f * old_min, quality_floor))
                    continue;
            }
            split(k, pm, nm, curv);
            faces += oo != rm_none ? 2 : 1;
            ++done;
        }
        total += done;
        if (done == 0) break;
    }
    return total;
}

inline std::size_t remesher::collapse_pass() {
    edges_.clear();
    const std::uint32_t nc = std::uint32_t(s_.V.size());
    for (std::uint32_t c = 0; c < nc; ++c) {
        if (s_.V[c - c % 3] == rm_none) continue;
        if (s_.O[c] != rm_none && s_.O[c] < c) continue;
        const std::uint32_t a = s_.V[rm_next(c)], b = s_.V[rm_prev(c)];
        const float l = glm::length(s_.pos[a] - s_.pos[b]) / edge_target(a, b);
        if (l < 4.0f / 5.0f) edges_.push_back({l, std::min(a, b), std::max(a, b)});
    }
    std::sort(edges_.begin(), edges_.end());
    std::size_t done = 0;
    // edges_ is read while collapses run; they never touch it.
    for (std::size_t i = 0; i < edges_.size(); ++i) {
        const rm_edge e = edges_[i];
        if ((s_.flag[e.a] | s_.flag[e.b]) & rm_dead) continue;
        if (glm::length(s_.pos[e.a] - s_.pos[e.b]) >= 0.8f * edge_target(e.a, e.b)) continue;
        const std::uint32_t k = find_edge(e.a, e.b);
        if (k == rm_none) continue;
        const float qa = collapse_quality(k, e.a, e.b);  // remove a
        const float qb = collapse_quality(k, e.b, e.a);  // remove b
        if (qa < 0.0f && qb < 0.0f) continue;
        if (qa >= qb) collapse(k, e.a, e.b);
        else collapse(k, e.b, e.a);
        ++done;
    }
    return done;
}

inline std::size_t remesher::flip_pass() {
    // Valences from corner counts (a boundary vertex has one neighbour more
    // than corners), kept up to date as edges flip.
    const std::uint32_t nv = std::uint32_t(s_.pos.size());
    vector<std::uint32_t>& val = nb3_;
    val.assign(nv, 0);
    const std::uint32_t nc = std::uint32_t(s_.V.size());
    for (std::uint32_t c = 0; c < nc; ++c)
        if (s_.V[c] != rm_none) ++val[s_.V[c]];
    for (std::uint32_t v = 0; v < nv; ++v)
        if (is_bnd(v)) ++val[v];
    std::size_t done = 0;
    for (std::uint32_t k = 0; k < nc; ++k) {
        if (s_.V[k - k % 3] == rm_none) continue;
        const std::uint32_t o = s_.O[k];
        if (o == rm_none || o < k) continue;
        const std::uint32_t x = s_.V[k], a = s_.V[rm_next(k)], b = s_.V[rm_prev(k)], y = s_.V[o];
        if (x == y) continue;
        if (s_.flag[a] & s_.flag[b] & rm_midline) continue;  // keep the midline's edges
        const int va = int(val[a]), vb = int(val[b]), vx = int(val[x]), vy = int(val[y]);
        auto opt = [&](std::uint32_t v) { return is_bnd(v) ? 4 : 6; };
        if (va - 1 < (is_bnd(a) ? 2 : 3) || vb - 1 < (is_bnd(b) ? 2 : 3)) continue;
        const int before = std::abs(va - opt(a)) + std::abs(vb - opt(b)) + std::abs(vx - opt(x)) + std::abs(vy - opt(y));
        const int after = std::abs(va - 1 - opt(a)) + std::abs(vb - 1 - opt(b)) + std::abs(vx + 1 - opt(x)) +
                          std::abs(vy + 1 - opt(y));
        const glm::vec3 &px = s_.pos[x], &pa = s_.pos[a], &pb = s_.pos[b], &py = s_.pos[y];
        // Not locally Delaunay: the angles at x and y add up to more than pi
        // (cot x + cot y < 0), with a margin against flipping back and forth.
        const glm::vec3 xa = pa - px, xb = pb - px, ya = pa - py, yb = pb - py;
        const float sx = glm::length(glm::cross(xa, xb)), sy = glm::length(glm::cross(ya, yb));
        const bool delaunay_flip =
            after <= before + 1 && sx > 0.0f && sy > 0.0f && glm::dot(xa, xb) / sx + glm::dot(ya, yb) / sy < -0.05f;
        const bool valence_flip = after < before;
        if (!valence_flip && !delaunay_flip) continue;
        float m1 = 0.0f, m2 = 0.0f;
        if (!triangle_ok(px, pa, py, s_.ref[x], s_.ref[a], s_.ref[y], &m1)) continue;
        if (!triangle_ok(py, pb, px, s_.ref[y], s_.ref[b], s_.ref[x], &m2)) continue;
        // Valence first (Botsch & Kobbelt), but no flip makes a sliver out of
        // a good pair; a Delaunay flip always sharpens the pair's smallest angle.
        if (!delaunay_flip) {
            const float old_min = std::min(min_angle_of(px, pa, pb), min_angle_of(py, pb, pa));
            if (std::min(m1, m2) < std::min(old_min, quality_floor)) continue;
        }
        // Across a ridge the flip would change the shape: the new pair must
        // not fold more than the old one (or more than 30 degrees).
        const glm::vec3 n_old1 = glm::cross(xa, xb) / sx, n_old2 = glm::cross(yb, ya) / sy;
        const glm::vec3 n_new1 = glm::normalize(glm::cross(pa - px, py - px)),
                        n_new2 = glm::normalize(glm::cross(pb - py, px - py));
        if (glm::dot(n_new1, n_new2) < std::min(glm::dot(n_old1, n_old2), 0.866f)) continue;
        // x and y must not be joined already.
        ring(x, ring_);
        bool exists = false;
        for (std::uint32_t c : ring_) exists |= s_.V[rm_next(c)] == y || s_.V[rm_prev(c)] == y;
        if (exists) continue;
        flip(k);
        --val[a];
        --val[b];
        ++val[x];
        ++val[y];
        ++done;
    }
    return done;
}

// Whether flipping the edge opposite corner k is allowed and raises the
// pair's smallest angle above `current`.
inline bool remesher::flip_improves(std::uint32_t k, float current) {
    const std::uint32_t o = s_.O[k];
    if (o == rm_none) return false;
    const std::uint32_t x = s_.V[k], a = s_.V[rm_next(k)], b = s_.V[rm_prev(k)], y = s_.V[o];
    if (x == y || (s_.flag[a] & s_.flag[b] & rm_midline)) return false;
    neighbors(a, nb_, ring_);
    if (nb_.size() < (is_bnd(a) ? 3u : 4u)) return false;
    neighbors(b, nb_, ring_);
    if (nb_.size() < (is_bnd(b) ? 3u : 4u)) return false;
    const glm::vec3 &px = s_.pos[x], &pa = s_.pos[a], &pb = s_.pos[b], &py = s_.pos[y];
    float m1 = 0.0f, m2 = 0.0f;
    if (!triangle_ok(px, pa, py, s_.ref[x], s_.ref[a], s_.ref[y], &m1)) return false;
    if (!triangle_ok(py, pb, px, s_.ref[y], s_.ref[b], s_.ref[x], &m2)) return false;
    if (!(std::min(m1, m2) > current)) return false;
    const glm::vec3 n_old1 = glm::normalize(glm::cross(pa - px, pb - px)),
                    n_old2 = glm::normalize(glm::cross(pb - py, pa - py));
    const glm::vec3 n_new1 = glm::normalize(glm::cross(pa - px, py - px)),
                    n_new2 = glm::normalize(glm::cross(pb - py, px - py));
    if (glm::dot(n_new1, n_new2) < std::min(glm::dot(n_old1, n_old2), 0.866f)) return false;
    neighbors(x, nb_, ring_);
    for (std::uint32_t w : nb_)
        if (w == y) return false;
    return true;
}

// Quality-driven clean-up of the triangles still below sliver_angle: flip
// the longest edge of a cap, or collapse the shortest edge of a needle,
// whichever raises the smallest angle around it (no length test).
inline std::size_t remesher::sliver_pass() {
    const float limit = o_.sliver_angle_deg * 0.017453292f;
    std::size_t done = 0;
    const std::size_t nf = s_.V.size() / 3;
    for (std::uint32_t f = 0; f < nf; ++f) {
        const std::uint32_t c0 = 3 * f;
        if (s_.V[c0] == rm_none) continue;
        const glm::vec3 p[3] = {s_.pos[s_.V[c0]], s_.pos[s_.V[c0 + 1]], s_.pos[s_.V[c0 + 2]]};
        const float current = min_angle_of(p[0], p[1], p[2]);
        if (!(current < limit)) continue;
        // corner opposite the longest and the shortest edge
        std::uint32_t longest = c0, shortest = c0;
        float lmax = -1.0f, lmin = std::numeric_limits<float>::max();
        for (std::uint32_t i = 0; i < 3; ++i) {
            const float l = glm::length(p[(i + 1) % 3] - p[(i + 2) % 3]);
            if (l > lmax) {
                lmax = l;
                longest = c0 + i;
            }
            if (l < lmin) {
                lmin = l;
                shortest = c0 + i;
            }
        }
        if (flip_improves(longest, current)) {
            flip(longest);
            ++done;
            continue;
        }
        const std::uint32_t a = s_.V[rm_next(shortest)], b = s_.V[rm_prev(shortest)];
        const float qa = collapse_quality(shortest, a, b), qb = collapse_quality(shortest, b, a);
        if (std::max(qa, qb) > current) {
            if (qa >= qb) collapse(shortest, a, b);
            else collapse(shortest, b, a);
            ++done;
        }
    }
    return done;
}

// relax_only_: the vertices of the triangles still below the sliver angle.
inline void remesher::mark_sliver_vertices() {
    const float limit = o_.sliver_angle_deg * 0.017453292f;
    relax_only_.assign(s_.pos.size(), 0);
    const std::size_t nf = s_.V.size() / 3;
    for (std::uint32_t f = 0; f < nf; ++f) {
        const std::uint32_t c0 = 3 * f;
        if (s_.V[c0] == rm_none) continue;
        if (!(min_angle_of(s_.pos[s_.V[c0]], s_.pos[s_.V[c0 + 1]], s_.pos[s_.V[c0 + 2]]) < limit)) continue;
        for (std::uint32_t i = 0; i < 3; ++i) relax_only_[s_.V[c0 + i]] = 1;
    }
}

inline std::size_t remesher::relax_pass() {
    std::size_t moved = 0;
    const std::uint32_t nv = std::uint32_t(s_.pos.size());
    for (std::uint32_t v = 0; v < nv; ++v) {
        if (!relax_only_.empty() && !(v < relax_only_.size() && relax_only_[v])) continue;
        const std::uint8_t fl = s_.flag[v];
        if (fl & (rm_dead | rm_locked | rm_boundary)) continue;
        neighbors(v, nb_, ring_);
        if (nb_.empty()) continue;
        const glm::vec3 p = s_.pos[v];
        glm::vec3 c(0.0f);
        if (fl & rm_cut) {
            // Slide along the cut: the mean of its two cut neighbours.
            int count = 0;
            for (std::uint32_t r : ring_) {
                if (s_.O[rm_prev(r)] == rm_none && s_.cut[rm_prev(r)]) {
                    c += s_.pos[s_.V[rm_next(r)]];
                    ++count;
                }
                if (s_.O[rm_next(r)] == rm_none && s_.cut[rm_next(r)]) {
                    c += s_.pos[s_.V[rm_prev(r)]];
                    ++count;
                }
            }
            if (count != 2) continue;
            c *= 0.5f;
        } else {
            float wsum = 0.0f;
            for (std::uint32_t w : nb_) {
                // Neighbours with a smaller target pull harder, so the density follows the target.
                const float wt = 1.0f / s_.len[w];
                c += wt * s_.pos[w];
                wsum += wt;
            }
            c /= wsum;
        }
        glm::vec3 n(0.0f);
        for (std::uint32_t r : ring_)
            n += glm::cross(s_.pos[s_.V[rm_next(r)]] - p, s_.pos[s_.V[rm_prev(r)]] - p);
        const float nl = glm::length(n);
        if (!(nl > 0.0f)) continue;
        n /= nl;
        glm::vec3 d = c - p;
        if (!(fl & rm_cut)) d -= n * glm::dot(d, n);
        if (fl & rm_midline) d -= pn_ * glm::dot(d, pn_);
        bool done = false;
        for (int attempt = 0; attempt < 2 && !done; ++attempt) {
            glm::vec3 q = p + (attempt == 0 ? 1.0f : 0.5f) * d;
            glm::vec3 qn = s_.ref[v];
            float qc = s_.curv[v];
            if (!project(q, qn, qc)) qn = s_.ref[v];
            if (fl & rm_midline) q = snap(q);
            if (!place(q, qn, (fl & rm_midline) != 0)) continue;
            if (o_.placement.move && !o_.placement.move(o_.placement.user, p, q)) continue;
            bool ok = detail::finite3(q);
            float before = 4.0f, after = 4.0f;
            for (std::size_t i = 0; ok && i < ring_.size(); ++i) {
                const std::uint32_t r = ring_[i], v1 = s_.V[rm_next(r)], v2 = s_.V[rm_prev(r)];
                float ang = 0.0f;
                ok = triangle_ok(q, s_.pos[v1], s_.pos[v2], qn, s_.ref[v1], s_.ref[v2], &ang);
                after = std::min(after, ang);
                before = std::min(before, min_angle_of(p, s_.pos[v1], s_.pos[v2]));
            }
            // A move may not make the fan's smallest angle worse than it was
            // or than quality_floor, whichever is lower.
            if (!ok || after < std::min(before, quality_floor)) continue;
            if (has_uv_) {
                // Interpolate in the old fan at the new place.
                float best = -std::numeric_limits<float>::infinity();
                glm::vec2 uv = s_.uv[v];
                for (std::uint32_t r : ring_) {
                    const std::uint32_t v1 = s_.V[rm_next(r)], v2 = s_.V[rm_prev(r)];
                    const glm::vec3 e1 = s_.pos[v1] - p, e2 = s_.pos[v2] - p, w = q - p;
                    const float d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2);
                    const float det = d11 * d22 - d12 * d12;
                    if (!(det > 0.0f)) continue;
                    const float w1 = glm::dot(w, e1), w2 = glm::dot(w, e2);
                    const float b1 = (d22 * w1 - d12 * w2) / det, b2 = (d11 * w2 - d12 * w1) / det;
                    const float b0 = 1.0f - b1 - b2;
                    const float worst = std::min(b0, std::min(b1, b2));
                    if (worst > best) {
                        best = worst;
                        uv = b0 * s_.uv[v] + b1 * s_.uv[v1] + b2 * s_.uv[v2];
                    }
                }
                s_.uv[v] = uv;
            }
            s_.pos[v] = q;
            s_.ref[v] = qn;
            s_.curv[v] = qc;
            s_.len[v] = target_at(q, qc);
            done = true;
        }
        if (done) ++moved;
        else ++report.rejected_moves;
    }
    report.relaxed += moved;
    return moved;
}

template <class Pass>
std::size_t remesher::guarded(Pass&& pass) {
    if (!o_.guard.accept || guarding_) return pass();
    guarding_ = true;
    snapshot_ = s_;
    const remesh_report before = report;
    const std::size_t n = pass();
    guarding_ = false;
    if (n == 0) return 0;
    emit(out_, false);
    if (o_.guard.accept(o_.guard.user, view_of(out_))) return n;
    s_ = snapshot_;
    report = before;
    ++report.guard_rejections;
    return 0;
}

inline void remesher::emit(mesh& out, bool attributes) const {
    const std::uint32_t nv = std::uint32_t(s_.pos.size());
    vector<std::uint32_t> map = ctx_.make_vector<std::uint32_t>(nv, rm_none);
    vector<std::uint32_t> mirror = ctx_.make_vector<std::uint32_t>(half_ ? nv : 0, rm_none);
    out.positions.clear();
    out.indices.clear();
    out.uvs.clear();
    out.regions.clear();
    out.normals.clear();
    for (std::size_t c = 0; c < s_.V.size(); ++c)
        if (s_.V[c] != rm_none) map[s_.V[c]] = 0;
    for (std::uint32_t v = 0; v < nv; ++v) {
        if (map[v] == rm_none) continue;
        map[v] = std::uint32_t(out.positions.size());
        out.positions.push_back(s_.pos[v]);
        if (attributes && has_uv_) out.uvs.push_back(s_.uv[v]);
        if (attributes && has_lab_) out.regions.push_back(s_.lab[v]);
    }
    const std::size_t nf = s_.V.size() / 3;
    for (std::size_t f = 0; f < nf; ++f) {
        if (s_.V[3 * f] == rm_none) continue;
        for (int k = 0; k < 3; ++k) out.indices.push_back(map[s_.V[3 * f + k]]);
    }
    if (half_) {
        for (std::uint32_t v = 0; v < nv; ++v) {
            if (map[v] == rm_none) continue;
            if (s_.flag[v] & rm_cut) {
                mirror[v] = map[v];
                continue;
            }
            mirror[v] = std::uint32_t(out.positions.size());
            out.positions.push_back(s_.pos[v] - 2.0f * sd(s_.pos[v]) * pn_);
            if (attributes && has_uv_) out.uvs.push_back(s_.uv[v]);
            if (attributes && has_lab_) {
                const region_id l = s_.lab[v];
                out.regions.push_back(l < o_.mirror_region_count ? o_.mirror_regions[l] : l);
            }
        }
        for (std::size_t f = 0; f < nf; ++f) {
            if (s_.V[3 * f] == rm_none) continue;
            out.indices.push_back(mirror[s_.V[3 * f]]);
            out.indices.push_back(mirror[s_.V[3 * f + 2]]);
            out.indices.push_back(mirror[s_.V[3 * f + 1]]);
        }
    }
}

inline status remesher::run(mesh& m) {
    const auto t0 = std::chrono::steady_clock::now();
    PELT_TRY(setup(m));
    report.triangles_before = m.triangle_count();
    const mesh_quality q0 = measure_mesh_quality(m);
    report.min_angle_before_deg = q0.min_angle_deg;
    report.max_aspect_before = q0.max_aspect;
    // With guard_per_iteration the outer guarded() holds the guard and the
    // inner ones run their passes unguarded.
    const bool outer = o_.guard_per_iteration && o_.guard.accept;
    auto iteration = [&] {
        std::size_t n = guarded([&] { return split_pass(); });
        n += guarded([&] { return collapse_pass(); });
        n += guarded([&] { return flip_pass(); });
        n += guarded([&] { return relax_pass(); });
        return n;
    };
    auto slivers = [&] {
        std::size_t n = guarded([&] { return sliver_pass(); });
        if (!o_.sliver_relax_all) mark_sliver_vertices();
        n += guarded([&] { return relax_pass(); });
        relax_only_.clear();
        n += guarded([&] { return sliver_pass(); });
        return n;
    };
    for (int it = 0; it < o_.iterations; ++it) {
        if (outer) guarded(iteration);
        else iteration();
        ++report.iterations;
    }
    if (o_.sliver_angle_deg > 0.0f) {
        if (outer) guarded(slivers);
        else slivers();
    }
    mesh out(ctx_);
    emit(out, true);
    // Check what the operations promise before handing the mesh over.
    result<topology_report> topo = analyze_topology(view_of(out), nullptr, ctx_);
    if (!topo) return topo.error();
    if (!topo->manifold() || !topo->oriented())
        return status::error(errc::invalid_mesh,
                             "remeshing produced a mesh that is not manifold and oriented (%zu non-manifold edges, "
                             "%zu non-manifold vertices, %zu misoriented edges); the input is unchanged",
                             topo->nonmanifold_edges, topo->nonmanifold_vertices, topo->misoriented_edges);
    if (has_normals_) PELT_TRY(compute_vertex_normals(out, ctx_));
    m.positions.swap(out.positions);
    m.indices.swap(out.indices);
    m.uvs.swap(out.uvs);
    m.regions.swap(out.regions);
    m.normals.swap(out.normals);
    report.triangles_after = m.triangle_count();
    const mesh_quality q1 = measure_mesh_quality(m);
    report.min_angle_after_deg = q1.min_angle_deg;
    report.max_aspect_after = q1.max_aspect;
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return status::success();
}

}  // namespace detail

/// Remesh `m` in place (see the top of this file). On error the mesh is
/// unchanged. Normals, when the mesh has them, are recomputed.
inline result<remesh_report> remesh(mesh& m, const remesh_options& o = {}, const context& ctx = default_context()) {
    detail::remesher r(o, ctx);
    PELT_TRY(r.run(m));
    return r.report;
}

PELT_NAMESPACE_END

#endif  // PELT_GEOMETRY_REMESH_HPP
