// pelt/skin/warm_towel.hpp - the "warm towel" fit of a skin onto its anatomy.
//
// Technique (Navarro Newball, Herrera Botero, Loaiza Buitrago, anatomy-guided
// bottom-up creature skinning): inflate the subdivided skin along its vertex
// normals until every part of the anatomy is inside it, then deflate it step
// by step against the normals until every skin vertex lies within a threshold
// of the anatomy. warm_towel_fit is a short driver over warm_towel_solver,
// whose phases are named methods (setup, inflate, push_out, deflate, relax,
// fair, repair_containment, measure). pelt adds what makes the result safe
// to ship:
//   - containment is verified, not assumed (containment_oracle,
//     geometry/containment.hpp): every anatomy sample point must be inside
//     the skin with its holes capped, checked after every inflation step and
//     again at the end; points seen through a hole are counted as exposed,
//     not as escaped;
//   - a vertex never passes through the anatomy: after a distance query d at a
//     position, the open ball of radius d is free of anatomy, so every move is
//     clamped to that bound minus a clearance (a Lipschitz bound that also lets
//     a vertex take many steps between two queries). The clearance includes a
//     fraction of the vertex's largest triangle circumradius, so coarse
//     triangles do not cut into the anatomy between their vertices;
//   - the deflation direction is the inverted normal bent toward the closest
//     anatomy point (a pure inward normal offset forms swallowtails past the
//     curvature radius of convex parts);
//   - a membrane term (umbrella Laplacian, and deflation damped where the
//     concave mean curvature radius is below gap_radius) lets the towel span
//     gaps instead of being sucked into them; a vertex that stops moving is
//     reported with its reason (spans a gap, triangles too coarse);
//   - the skin never passes through itself (self_intersection_guard,
//     geometry/self_intersection.hpp): every few iterations the triangles
//     that moved are tested against their neighbourhood (BVH, exact triangle
//     test); vertices of a triangle that now intersects go back to the last
//     clean checkpoint and stop there (all moved vertices, when local
//     back-offs keep colliding), so every checkpoint is intersection-free.
//
// Complexity: one inflation step is O(V + F + P_out log F) (P_out: anatomy
// points still outside), one deflation step O(A + Q log N_anatomy) for A
// active vertices, Q of which ran out of distance bound (typically 2-4
// queries per vertex over the whole fit), plus O(F log F) per checkpoint.
// Allocates O(V + F + P) scratch through the context (positions, per-vertex
// state, adjacency, the capped skin and the BVHs over it).
// Deterministic: parallel loops write per-vertex results only; reductions run
// sequentially in index order.
#ifndef PELT_SKIN_WARM_TOWEL_HPP
#define PELT_SKIN_WARM_TOWEL_HPP

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/anatomy/sampling.hpp"
#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"
#include "pelt/geometry/bvh.hpp"
#include "pelt/geometry/containment.hpp"
#include "pelt/geometry/self_intersection.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

PELT_NAMESPACE_BEGIN

struct warm_towel_options {
    float step = 0.002f;       ///< largest deflation move per iteration (scene units, meters by default)
    float threshold = 0.004f;  ///< a vertex stops once its distance to the anatomy is <= this
    /// Optional per-region thresholds indexed by the skin's region labels
    /// (skin.regions); labels outside [0, region_threshold_count) use `threshold`.
    const float* region_thresholds = nullptr;
    std::size_t region_threshold_count = 0;
    int max_iterations = 500;          ///< deflation iteration cap
    int max_inflate_iterations = 200;  ///< inflation iteration cap
    float inflate_step = 0.0f;         ///< largest inflation move per round; 0: automatic (0.35 of the mean edge length)
    /// Largest total inflation before the anatomy is declared unenclosable;
    /// 0: half the diagonal of the anatomy points' bounding box (a skin that
    /// needs more than that does not surround the anatomy in the first place).
    float max_inflation = 0.0f;
    float smoothing = 0.5f;            ///< Laplacian (membrane) weight in [0, 1): fairness and triangle quality
    /// Gaps narrower than about twice this are spanned: a vertex whose
    /// concave mean-curvature radius falls below it stops deflating (the
    /// membrane holds it). Mesh-resolution independent. 0: follow every dent.
    float gap_radius = 0.01f;
    /// Deflation direction: 1 moves straight against the vertex normal (the
    /// paper), 0 straight toward the closest anatomy point; in between blends.
    float normal_weight = 0.25f;
    float clearance = 0.25f;           ///< fraction of the threshold always kept between a vertex and the anatomy
    /// Fraction of a vertex's largest triangle circumradius also kept as
    /// clearance, so that coarse triangles do not cut into sharp anatomy
    /// between their vertices (1: guaranteed for any anatomy; smooth anatomy
    /// needs far less).
    float fan_clearance = 0.25f;
    int stall_iterations = 24;  ///< a vertex that gains < 5% of a step for this long is held by the membrane
    int self_intersection_check_interval = 8;  ///< deflation iterations between two self-intersection checkpoints
    int relax_iterations = 0;  ///< tangential relaxation passes after deflation (experimental; costs n queries each)
    /// Fairing passes after deflation (experimental): umbrella smoothing kept
    /// only where the vertex stays in its distance band; passes that let an
    /// anatomy point out of the skin are taken back and end the fairing.
    /// n queries per pass (n / 2 with symmetry) and P per check.
    int fair_iterations = 8;
    /// Fairing passes between two checks (self-intersection checkpoint and
    /// anatomy containment); a check that fails takes back every pass since
    /// the last one around the failure.
    int fair_check_interval = 2;
    bool inflate_only = false;  ///< stop after inflation (previews, debugging); the report still measures the skin
    /// A fit whose report breaks a guarantee (report.ok() false) leaves the
    /// skin as given (report.applied false). true: the skin keeps such a fit
    /// anyway (callers that accept defects, previews, debugging).
    bool keep_defective_fit = false;
    /// Coarse to fine: when the skin is one Loop subdivision of a coarser mesh
    /// in loop_subdivider's vertex and triangle order (what build_skin gives),
    /// that coarser skin is fitted first (recursively, this many levels down)
    /// and its fit carried to the skin, which then starts close to the anatomy:
    /// the fine level needs few inflation and deflation rounds. A coarse fit
    /// that fails or breaks a guarantee is dropped (the skin is fitted as
    /// given). 0: fit the skin as given.
    int coarse_levels = 1;
    /// The mirror plane of the anatomy (the anatomy overload uses the
    /// anatomy's own when this is null). When the anatomy is mirror-symmetric
    /// about it (every anatomy point and its reflection equally far from the
    /// anatomy, within symmetry_tolerance times the points' bounding-box
    /// diagonal) and the skin's
    /// vertices pair up across it, the fit solves one half: every mirrored
    /// vertex is the reflection of its partner and midline vertices stay on
    /// the plane. Otherwise both halves are fitted on their own.
    const mirror_plane* mirror = nullptr;
    bool symmetric = true;             ///< false: never enforce symmetry
    float symmetry_tolerance = 1e-4f;  ///< relative to the anatomy points' bounding-box diagonal
    void (*progress)(void* user, int iteration, float max_distance) = nullptr;  ///< after every iteration
    void* progress_user = nullptr;
};

/// Why a vertex did not come within its threshold.
enum class unreachable_reason : std::uint8_t {
    none = 0,
    spans_gap,          ///< the membrane holds it over a gap or concavity (it stopped moving)
    iteration_cap,      ///< still moving when max_iterations ran out
    self_intersection,  ///< frozen because moving on made the skin intersect itself
    containment,        ///< pushed back out so that the anatomy stays inside the skin
    too_coarse,         ///< its triangles are too large to come that close without cutting into the anatomy
};

constexpr const char* unreachable_reason_name(unreachable_reason r) noexcept {
    switch (r) {
        case unreachable_reason::none: return "none";
        case unreachable_reason::spans_gap: return "spans_gap";
        case unreachable_reason::iteration_cap: return "iteration_cap";
        case unreachable_reason::self_intersection: return "self_intersection";
        case unreachable_reason::containment: return "containment";
        case unreachable_reason::too_coarse: return "too_coarse";
    }
    return "unknown";
}

struct unreachable_vertex {
    std::uint32_t vertex = 0;
    unreachable_reason reason = unreachable_reason::none;
    float distance = 0.0f;   ///< final distance to the anatomy
    float threshold = 0.0f;  ///< the threshold it was meant to reach
};

/// Wall time of each phase of the fit (seconds).
struct warm_towel_phase_seconds {
    double coarse = 0.0;  ///< the coarser levels' whole fits (coarse_levels), and a fine fit from them that was dropped
    double setup = 0.0, inflate = 0.0, push_out = 0.0, deflate = 0.0, relax = 0.0, fair = 0.0, repair = 0.0,
           measure = 0.0;
};

struct warm_towel_report {
    int inflate_iterations = 0;
    int deflate_iterations = 0;
    float inflate_offset = 0.0f;  ///< largest total inflation of a vertex
    float max_distance = 0.0f;    ///< over all skin vertices, to the anatomy surface
    float mean_distance = 0.0f;
    float p95_distance = 0.0f;
    std::size_t unreachable_vertices = 0;
    std::size_t spans_gap = 0, iteration_cap = 0, blocked_by_self_intersection = 0, held_for_containment = 0,
                too_coarse = 0;
    std::size_t penetrations = 0;        ///< skin vertices inside the anatomy (0 by construction)
    std::size_t self_intersections = 0;  ///< intersecting skin triangle pairs at the end
    std::size_t uncontained_points = 0;  ///< anatomy points outside the final skin (0 unless containment failed)
    std::size_t exposed_points = 0;      ///< anatomy points outside the skin but seen through one of its holes
    std::size_t backoffs = 0;            ///< checkpoint rounds that moved vertices back to end a self-intersection
    std::size_t inflated_self_intersections = 0;  ///< after inflation (non-zero when the input skin had some)
    float min_angle_deg = 0.0f;          ///< smallest triangle angle
    float max_aspect = 0.0f;             ///< largest L_max * perimeter / (4 sqrt(3) area); 1 for equilateral
    double seconds = 0.0;
    warm_towel_phase_seconds phases;
    /// The skin holds the fit this report describes. false: the fit broke a
    /// guarantee (ok() is false) and the skin was left as given
    /// (warm_towel_options::keep_defective_fit keeps it instead).
    bool applied = false;
    bool symmetric = false;         ///< the fit solved one half and mirrored it
    std::size_t coarse_vertices = 0;  ///< vertices of the coarser skin fitted first (0: none)
    std::size_t mirror_pairs = 0;   ///< skin vertex pairs across the mirror plane (0: the skin does not pair up)
    std::size_t midline_vertices = 0;
    /// Largest difference between the distances of an anatomy point and of its
    /// reflection to the anatomy, over the points' bounding-box diagonal (-1:
    /// no mirror plane given).
    float anatomy_asymmetry = -1.0f;
    /// Largest |reflect(p_v) - p_partner(v)| (and midline distance to the
    /// plane) at the end, over the diagonal; -1 when the skin does not pair up.
    float symmetry_error = -1.0f;
    pelt::vector<unreachable_vertex> unreachable;  ///< one entry per unreachable vertex, by vertex index
    pelt::vector<float> distances;                 ///< final distance of every skin vertex to the anatomy

    explicit warm_towel_report(const context& ctx = default_context())
        : unreachable(ctx.allocator_for<unreachable_vertex>()), distances(ctx.allocator_for<float>()) {}

    /// The guarantees: nothing penetrates, nothing self-intersects, everything is enclosed.
    bool ok() const noexcept { return penetrations == 0 && self_intersections == 0 && uncontained_points == 0; }
};

namespace detail {

struct towel_adjacency {
    vector<std::uint32_t> offsets;    // V + 1
    vector<std::uint32_t> neighbors;  // for boundary vertices: only their boundary neighbors
};

inline status build_towel_adjacency(towel_adjacency& adj, const mesh& skin, const context& ctx) {
    vector<edge> edges = ctx.make_vector<edge>();
    PELT_TRY(extract_edges(edges, view_of(skin), ctx));
    const std::size_t n = skin.vertex_count();
    vector<unsigned char> on_boundary = ctx.make_vector<unsigned char>(n, 0);
    for (const edge& e : edges)
        if (e.face_count == 1) on_boundary[e.a] = on_boundary[e.b] = 1;
    auto keep = [&](const edge& e, std::uint32_t from) {
        // A boundary vertex is smoothed along its boundary curve only, so the
        // holes (mouth, eyes, neck) keep their shape instead of collapsing.
        return !on_boundary[from] || e.face_count == 1;
    };
    adj.offsets.assign(n + 1, 0);
    for (const edge& e : edges) {
        if (keep(e, e.a)) ++adj.offsets[e.a + 1];
        if (keep(e, e.b)) ++adj.offsets[e.b + 1];
    }
    for (std::size_t i = 0; i < n; ++i) adj.offsets[i + 1] += adj.offsets[i];
    adj.neighbors.assign(adj.offsets[n], 0);
    vector<std::uint32_t> fill(adj.offsets.begin(), adj.offsets.end() - 1, ctx.allocator_for<std::uint32_t>());
    for (const edge& e : edges) {
        if (keep(e, e.a)) adj.neighbors[fill[e.a]++] = e.b;
        if (keep(e, e.b)) adj.neighbors[fill[e.b]++] = e.a;
    }
    return status::success();
}

// Area-weighted vertex normals without validation or double accumulation (hot loop).
inline void towel_normals(vector<glm::vec3>& normals, const vector<glm::vec3>& p, const vector<std::uint32_t>& idx) {
    std::fill(normals.begin(), normals.end(), glm::vec3(0.0f));
    for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
        const std::uint32_t a = idx[t], b = idx[t + 1], c = idx[t + 2];
        const glm::vec3 n = glm::cross(p[b] - p[a], p[c] - p[a]);
        normals[a] += n;
        normals[b] += n;
        normals[c] += n;
    }
    for (glm::vec3& n : normals) {
        const float len = glm::length(n);
        n = len > 0.0f ? n / len : glm::vec3(0.0f);
    }
}

inline void triangle_quality(float& min_angle_deg, float& max_aspect, const vector<glm::vec3>& p,
                             const vector<std::uint32_t>& idx) {
    double min_cos_max = 1.0;  // smallest angle: largest cosine
    double worst = 1.0;
    bool degenerate = false;
    for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
        const glm::dvec3 a(p[idx[t]]), b(p[idx[t + 1]]), c(p[idx[t + 2]]);
        const glm::dvec3 e[3] = {b - a, c - b, a - c};
        const double l[3] = {glm::length(e[0]), glm::length(e[1]), glm::length(e[2])};
        const double area2 = glm::length(glm::cross(e[0], -e[2]));
        if (l[0] <= 0 || l[1] <= 0 || l[2] <= 0 || area2 <= 0) {
            degenerate = true;
            continue;
        }
        for (int k = 0; k < 3; ++k) {
            // angle at the vertex between edge k and edge k-1 (reversed)
            const double cs = glm::dot(e[k], -e[(k + 2) % 3]) / (l[k] * l[(k + 2) % 3]);
            min_cos_max = std::min(min_cos_max, 1.0 - std::max(-1.0, std::min(1.0, cs)));
        }
        const double lmax = std::max(l[0], std::max(l[1], l[2]));
        const double aspect = lmax * (l[0] + l[1] + l[2]) / (2.0 * std::sqrt(3.0) * area2);
        worst = std::max(worst, aspect);
    }
    // min_cos_max holds min(1 - cos): the smallest angle has the largest cosine.
    const double cs = 1.0 - min_cos_max;
    min_angle_deg = degenerate ? 0.0f : static_cast<float>(std::acos(std::max(-1.0, std::min(1.0, cs))) * 57.29577951308232);
    max_aspect = degenerate ? std::numeric_limits<float>::infinity() : static_cast<float>(worst);
}


// Grows a per-vertex mark (non-zero) by `rings` rings of triangle neighbours.
inline void grow_marks(vector<unsigned char>& mark, const vector<std::uint32_t>& indices, int rings) {
    for (int ring = 0; ring < rings; ++ring) {
        for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
            const std::uint32_t* f = &indices[t];
            if ((mark[f[0]] | mark[f[1]] | mark[f[2]]) & 1)
                for (int k = 0; k < 3; ++k) mark[f[k]] |= 2;
        }
        for (unsigned char& m : mark) m = m ? 1 : 0;
    }
}

// partner[v]: the vertex at the reflection of v across the plane (v itself
// on the midline), found within `tolerance`; false unless the map is an
// involution that maps every triangle onto a triangle (the skin is
// mirror-symmetric as a mesh). O(V log V + F).
inline bool find_mirror_pairs(vector<std::uint32_t>& partner, const vector<glm::vec3>& p,
                              const vector<std::uint32_t>& idx, const mirror_plane& plane, float tolerance,
                              const context& ctx) {
    const std::size_t n = p.size();
    partner.assign(n, 0xFFFFFFFFu);
    if (n == 0 || !(tolerance > 0.0f)) return false;
    // sort vertices along a direction in the plane's complement-free axis: the
    // reflection keeps in-plane coordinates, so pairs share them
    const glm::vec3 nn = plane.unit_normal();
    const glm::vec3 ref = std::fabs(nn.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    const glm::vec3 u = glm::normalize(glm::cross(nn, ref)), w = glm::cross(nn, u);
    vector<std::uint32_t> order = ctx.make_vector<std::uint32_t>(n);
    vector<float> key = ctx.make_vector<float>(n);
    for (std::size_t v = 0; v < n; ++v) {
        order[v] = static_cast<std::uint32_t>(v);
        key[v] = glm::dot(p[v], u);
    }
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return key[a] < key[b] || (key[a] == key[b] && a < b);
    });
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t v = order[i];
        const glm::vec3 r = plane.reflect(p[v]);
        if (std::fabs(plane.signed_distance(p[v])) <= tolerance) {
            partner[v] = v;
            continue;
        }
        float best = tolerance * tolerance;
        std::uint32_t found = 0xFFFFFFFFu;
        const float kr = glm::dot(r, u);
        std::size_t lo = static_cast<std::size_t>(
            std::lower_bound(order.begin(), order.end(), kr - tolerance,
                             [&](std::uint32_t a, float k) { return key[a] < k; }) -
            order.begin());
        for (; lo < n && key[order[lo]] <= kr + tolerance; ++lo) {
            const std::uint32_t c = order[lo];
            if (c == v) continue;
            const glm::vec3 d = p[c] - r;
            if (std::fabs(glm::dot(d, w)) > tolerance) continue;
            const float d2 = glm::dot(d, d);
            if (d2 < best) {
                best = d2;
                found = c;
            }
        }
        if (found == 0xFFFFFFFFu) return false;
        partner[v] = found;
    }
    for (std::size_t v = 0; v < n; ++v)
        if (partner[partner[v]] != v) return false;
    // every triangle (a, b, c) has its mirror (m(a), m(c), m(b)): compare sorted triples
    const std::size_t f = idx.size() / 3;
    vector<glm::uvec3> tris = ctx.make_vector<glm::uvec3>(f), mirrored = ctx.make_vector<glm::uvec3>(f);
    auto sorted3 = [](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        if (a > b) std::swap(a, b);
        if (b > c) std::swap(b, c);
        if (a > b) std::swap(a, b);
        return glm::uvec3(a, b, c);
    };
    auto less3 = [](const glm::uvec3& a, const glm::uvec3& b) {
        return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z;
    };
    for (std::size_t t = 0; t < f; ++t) {
        tris[t] = sorted3(idx[3 * t], idx[3 * t + 1], idx[3 * t + 2]);
        mirrored[t] = sorted3(partner[idx[3 * t]], partner[idx[3 * t + 1]], partner[idx[3 * t + 2]]);
    }
    std::sort(tris.begin(), tris.end(), less3);
    std::sort(mirrored.begin(), mirrored.end(), less3);
    return tris == mirrored;
}

// The coarser mesh a skin is one Loop subdivision of, when its vertices and
// triangles are in loop_subdivider's order (previous level's vertices first;
// triangle t's children 4t .. 4t+3 are (a, ab, ca), (ab, b, bc), (ca, bc, c),
// (ab, bc, ca)): coarse gets the triangles (a, b, c), the first vertices'
// positions and regions, and edge_parents the two ends of every edge vertex.
// False when the skin is not such a refinement. O(V + F).
inline bool loop_parent(mesh& coarse, vector<glm::uvec2>& edge_parents, const mesh& fine, const context& ctx) {
    const std::size_t nf = fine.triangle_count(), nv = fine.vertex_count();
    if (nf == 0 || nf % 4 != 0) return false;
    const std::uint32_t* f = fine.indices.data();
    std::uint32_t vc = 0;
    for (std::size_t t = 0; t < nf; t += 4) vc = std::max(vc, std::max(f[3 * t], std::max(f[3 * t + 4], f[3 * t + 8])) + 1);
    if (vc >= nv) return false;
    edge_parents.assign(nv, glm::uvec2(0xFFFFFFFFu));
    vector<unsigned char> used = ctx.make_vector<unsigned char>(vc, 0);
    coarse.indices.resize(3 * (nf / 4));
    auto set_parent = [&](std::uint32_t e, std::uint32_t a, std::uint32_t b) {
        if (e < vc) return false;
        const glm::uvec2 p(std::min(a, b), std::max(a, b));
        if (edge_parents[e].x == 0xFFFFFFFFu) edge_parents[e] = p;
        return edge_parents[e] == p;
    };
    for (std::size_t t = 0; t < nf; t += 4) {
        const std::uint32_t* c = f + 3 * t;
        const std::uint32_t a = c[0], ab = c[1], ca = c[2], b = c[4], bc = c[5], cc = c[8];
        if (!(c[3] == ab && c[6] == ca && c[7] == bc && c[9] == ab && c[10] == bc && c[11] == ca)) return false;
        if (a >= vc || b >= vc || cc >= vc || a == b || b == cc || cc == a) return false;
        if (!set_parent(ab, a, b) || !set_parent(bc, b, cc) || !set_parent(ca, cc, a)) return false;
        used[a] = used[b] = used[cc] = 1;
        std::uint32_t* o = &coarse.indices[3 * (t / 4)];
        o[0] = a;
        o[1] = b;
        o[2] = cc;
    }
    for (std::size_t v = 0; v < nv; ++v)
        if ((v < vc) != (edge_parents[v].x == 0xFFFFFFFFu) || (v < vc && !used[v])) return false;
    coarse.positions.assign(fine.positions.begin(), fine.positions.begin() + vc);
    coarse.regions.clear();
    if (fine.regions.size() == nv) coarse.regions.assign(fine.regions.begin(), fine.regions.begin() + vc);
    coarse.normals.clear();
    coarse.uvs.clear();
    return true;
}

}  // namespace detail

/// The warm towel as a solver object: one method per phase, each leaving the
/// skin in a state the next one (or a test) can check. warm_towel_fit runs
/// them in order: setup, inflate, push_out, deflate, relax, fair,
/// repair_containment, measure. Per-vertex arrays are sized from the skin's
/// current vertex count at the start of every phase that needs them; a phase
/// that changes the skin's triangles (remeshing between deflation rounds)
/// calls refresh_topology() afterwards.
///
/// Per-vertex state is one unreachable_reason: `none` once a vertex is within
/// its threshold, `iteration_cap` while it is still moving (what it is
/// reported as when the iterations run out), the other reasons once a vertex
/// has stopped for them.
class warm_towel_solver {
public:
    static constexpr unreachable_reason converged = unreachable_reason::none;
    static constexpr unreachable_reason moving = unreachable_reason::iteration_cap;

    warm_towel_solver(mesh& skin, const compound_bvh& anatomy, const vec3_view& anatomy_points,
                      const warm_towel_options& o, const context& ctx = default_context())
        : skin_(skin),
          anatomy_(anatomy),
          points_(anatomy_points),
          o_(o),
          ctx_(ctx),
          rep_(ctx),
          partner_(ctx.make_vector<std::uint32_t>()),
          loops_(ctx),
          adj_{ctx.make_vector<std::uint32_t>(), ctx.make_vector<std::uint32_t>()},
          oracle_(ctx),
          inflate_guard_(ctx),
          checkpoint_guard_(ctx),
          target_(ctx.make_vector<float>()),
          normals_(ctx.make_vector<glm::vec3>()),
          delta_(ctx.make_vector<glm::vec3>()),
          need_(ctx.make_vector<float>()),
          sd_skin_(ctx.make_vector<float>()),
          exit_dir_(ctx.make_vector<glm::vec3>()),
          inflated_by_(ctx.make_vector<float>()),
          round_moved_(ctx.make_vector<unsigned char>()),
          near_fold_(ctx.make_vector<unsigned char>()),
          tri_hit_(ctx.make_vector<unsigned char>()),
          tri_tested_(ctx.make_vector<unsigned char>()),
          tri_partner_(ctx.make_vector<std::uint32_t>()),
          dist_(ctx.make_vector<float>()),
          moved_(ctx.make_vector<float>()),
          state_(ctx.make_vector<unreachable_reason>()),
          queue_(ctx.make_vector<std::uint32_t>()),
          closest_(ctx.make_vector<glm::vec3>()),
          pinned_(ctx.make_vector<unsigned char>()),
          before_push_(ctx.make_vector<glm::vec3>()),
          cp_pos_(ctx.make_vector<glm::vec3>()),
          moved_since_(ctx.make_vector<unsigned char>()),
          fan_off_(ctx.make_vector<std::uint32_t>()),
          fan_(ctx.make_vector<std::uint32_t>()),
          reach_(ctx.make_vector<float>()),
          active_(ctx.make_vector<std::uint32_t>()),
          anchor_(ctx.make_vector<glm::vec3>()),
          since_(ctx.make_vector<std::uint16_t>()),
          fair_prev_(ctx.make_vector<glm::vec3>()),
          fair_frozen_(ctx.make_vector<unsigned char>()),
          query_mark_(ctx.make_vector<unsigned char>()),
          query_ids_(ctx.make_vector<std::uint32_t>()),
          fair_dist_(ctx.make_vector<float>()),
          fair_closest_(ctx.make_vector<glm::vec3>()) {}

    warm_towel_solver(const warm_towel_solver&) = delete;
    warm_towel_solver& operator=(const warm_towel_solver&) = delete;

    /// Validates options, skin and anatomy; builds the adjacency, the
    /// containment oracle and the self-intersection guards.
    status setup() {
        PELT_TRY(validate_inputs());
        rep_.self_intersections = 0;
        PELT_TRY(refresh_topology());
        if (oracle_.enclosed_volume() <= 0.0)
            return status::error(errc::invalid_mesh,
                                 "the skin encloses a non-positive volume: its triangles face inward (reverse their "
                                 "winding) or it is flat");
        setup_symmetry();
        if (symmetric_) PELT_TRY(oracle_.update(skin_.positions));
        return status::success();
    }

    /// Checks whether the anatomy is mirror-symmetric about options.mirror and
    /// whether the skin's vertices pair up across it; if both, from here on
    /// every phase keeps the skin exactly symmetric (enforce_symmetry).
    void setup_symmetry() {
        symmetric_ = false;
        partner_.clear();
        rep_.symmetric = false;
        rep_.mirror_pairs = rep_.midline_vertices = 0;
        if (!o_.mirror) return;
        plane_ = *o_.mirror;
        const float diag = glm::length(bounds(points_).extent());
        rep_.anatomy_asymmetry = known_asymmetry_ >= 0.0f ? known_asymmetry_ : anatomy_asymmetry(diag);
        if (!detail::find_mirror_pairs(partner_, skin_.positions, skin_.indices, plane_, 1e-4f * diag, ctx_)) {
            partner_.clear();
            return;
        }
        for (std::size_t v = 0; v < partner_.size(); ++v) {
            rep_.midline_vertices += partner_[v] == v;
            rep_.mirror_pairs += partner_[v] > v;
        }
        symmetric_ = o_.symmetric && rep_.anatomy_asymmetry <= o_.symmetry_tolerance;
        rep_.symmetric = symmetric_;
        enforce_symmetry();
    }

    /// The anatomy's asymmetry about options.mirror (report.anatomy_asymmetry),
    /// already measured for the same anatomy, points and plane (by a coarser
    /// level's fit): setup then does not measure it again (2 queries per point).
    void assume_anatomy_asymmetry(float a) noexcept { known_asymmetry_ = a; }

    // Largest difference between the distances of an anatomy point and of its
    // reflection to the anatomy, over `diag`.
    float anatomy_asymmetry(float diag) {
        vector<float> off = ctx_.make_vector<float>(points_.size(), 0.0f);
        parallel_for(ctx_, points_.size(), 256, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                // (samples need not lie on the surface: capsule end spheres reach
                // inside, so the two distances are compared, not one taken as 0)
                const closest_hit h = anatomy_.closest_point(points_[i]);
                const closest_hit r = anatomy_.closest_point(plane_.reflect(points_[i]));
                off[i] = h.found() && r.found() ? std::fabs(std::sqrt(r.distance_squared) - std::sqrt(h.distance_squared))
                                                : std::numeric_limits<float>::infinity();
            }
        });
        float worst = 0.0f;
        for (float d : off) worst = std::max(worst, d);
        return diag > 0.0f ? worst / diag : 0.0f;
    }

    /// With symmetry on: every vertex of the mirrored half becomes the
    /// reflection of its partner (position and per-vertex state), midline
    /// vertices are projected onto the plane, and per-vertex marks are shared
    /// by both partners. O(V).
    void enforce_symmetry() {
        if (!symmetric_) return;
        vector<glm::vec3>& pos = skin_.positions;
        const std::size_t n = vertex_count();
        for (std::size_t v = 0; v < n; ++v) {
            const std::uint32_t m = partner_[v];
            if (m == v) {
                pos[v] = plane_.project(pos[v]);
                continue;
            }
            if (m < v) continue;
            pos[m] = plane_.reflect(pos[v]);
            dist_[m] = dist_[v];
            moved_[m] = moved_[v];
            state_[m] = state_[v];
            closest_[m] = plane_.reflect(closest_[v]);
            anchor_[m] = plane_.reflect(anchor_[v]);
            since_[m] = since_[v];
            inflated_by_[m] = inflated_by_[v];
            const unsigned char ms = moved_since_[v] | moved_since_[m];
            moved_since_[v] = moved_since_[m] = ms;
            const unsigned char rm = round_moved_[v] | round_moved_[m];
            round_moved_[v] = round_moved_[m] = rm;
        }
    }

    /// Everything derived from the skin's triangles: boundary loops, adjacency,
    /// triangle fans, thresholds, the capped skin, the BVHs, and the size of
    /// every per-vertex array (new vertices start moving, with a fresh query).
    status refresh_topology() {
        const std::size_t n = vertex_count();
        auto topo = analyze_topology(view_of(skin_), &loops_, ctx_);
        if (!topo) return topo.error();
        if (!topo->manifold() || !topo->oriented())
            return status::error(errc::invalid_mesh,
                                 "the skin must be a consistently oriented manifold (%zu non-manifold edges, %zu "
                                 "non-manifold vertices, %zu degenerate faces, %zu misoriented edges)",
                                 topo->nonmanifold_edges, topo->nonmanifold_vertices, topo->degenerate_faces,
                                 topo->misoriented_edges);
        if (topo->unreferenced_vertices)
            return status::error(errc::invalid_mesh, "the skin has %zu vertices on no triangle; remove them first",
                                 topo->unreferenced_vertices);
        target_.assign(n, o_.threshold);
        if (o_.region_threshold_count && !skin_.regions.empty())
            for (std::size_t v = 0; v < n; ++v)
                if (skin_.regions[v] < o_.region_threshold_count) target_[v] = o_.region_thresholds[skin_.regions[v]];
        PELT_TRY(detail::build_towel_adjacency(adj_, skin_, ctx_));
        build_fans();
        PELT_TRY(oracle_.reset(skin_, loops_, points_, 2.0f * o_.threshold, o_.threshold));
        PELT_TRY(inflate_guard_.reset(view_of(skin_), ctx_));
        PELT_TRY(checkpoint_guard_.reset(view_of(skin_), ctx_));
        const std::size_t old = state_.size();
        normals_.resize(n, glm::vec3(0.0f));
        delta_.resize(n, glm::vec3(0.0f));
        need_.resize(n, 0.0f);
        sd_skin_.resize(n, 0.0f);
        exit_dir_.resize(n, glm::vec3(0.0f));
        inflated_by_.resize(n, 0.0f);
        round_moved_.resize(n, 0);
        near_fold_.resize(n, 0);
        dist_.resize(n, 0.0f);
        moved_.resize(n, 0.0f);
        state_.resize(n, moving);
        closest_.resize(n, glm::vec3(0.0f));
        pinned_.resize(n, 0);
        moved_since_.resize(n, 0);
        reach_.resize(n, 0.0f);
        since_.resize(n, 0);
        anchor_.resize(n);
        for (std::size_t v = old; v < n; ++v) anchor_[v] = skin_.positions[v];
        cp_pos_ = skin_.positions;
        std::fill(moved_since_.begin(), moved_since_.end(), 0);
        if (deflating_) {
            // the remeshed skin pairs up again (or the fit goes on without symmetry)
            if (symmetric_) setup_symmetry();
            // the remeshed skin is the new clean checkpoint; every vertex is queried again
            queue_.clear();
            for (std::size_t v = 0; v < n; ++v) queue_.push_back(static_cast<std::uint32_t>(v));
            query(queue_);
            active_.clear();
            for (std::size_t v = 0; v < n; ++v) {
                local_geometry(v);
                if (state_[v] == moving) active_.push_back(static_cast<std::uint32_t>(v));
            }
        }
        return status::success();
    }

    // ---- inflate until every anatomy point is inside and every vertex is off the anatomy
    //
    // Each round, every vertex moves out along its normal by what its
    // neighbourhood still needs ("demand"): the gap to an anatomy point still
    // outside the triangle in front of it (plus a threshold), or the depth of
    // the vertex inside the anatomy (plus its threshold). The demand field is
    // dilated with a slope cap (a cone around each demand, so the skin bulges
    // smoothly: the displacement never changes by more than `slope` times an
    // edge length between neighbours); the per-round move is capped at about a
    // third of the mean edge length. The membrane smooths the moved region
    // without its inward part, and where a round still made the skin cross
    // itself (near-folds) the crossing neighbourhood is smoothed until clean.
    // Uniform inflation by the largest gap (the paper) folds concave regions
    // such as the jaw line as soon as the gap exceeds their curvature radius;
    // the demand field inflates only where needed.
    status inflate() {
        const std::size_t n = vertex_count();
        vector<glm::vec3>& pos = skin_.positions;
        const vector<std::uint32_t>& idx = skin_.indices;
        const std::size_t skin_triangles = skin_.triangle_count();
        const float scene = glm::length(bounds(points_).extent());
        const float offset_limit = (o_.max_inflation > 0.0f ? o_.max_inflation : 0.5f * scene) + 4.0f * o_.threshold;
        oracle_.collect(true);
        std::size_t best_left = static_cast<std::size_t>(-1);
        int no_progress = 0;
        double edge_sum = 0.0;
        for (std::size_t t = 0; t + 2 < idx.size(); t += 3)
            for (int k = 0; k < 3; ++k) edge_sum += double(glm::length(pos[idx[t + k]] - pos[idx[t + (k + 1) % 3]]));
        const float mean_edge = idx.empty() ? o_.step : float(edge_sum / double(idx.size()));
        const float round_cap = o_.inflate_step > 0.0f ? o_.inflate_step : std::max(0.25f * o_.step, 0.35f * mean_edge);
        const float slope = 0.5f;
        float most = 0.0f;
        std::fill(inflated_by_.begin(), inflated_by_.end(), 0.0f);
        std::fill(round_moved_.begin(), round_moved_.end(), 0);
        for (;;) {
            std::fill(need_.begin(), need_.end(), 0.0f);
            float gap = 0.0f;
            for (std::uint32_t i : oracle_.outside()) {
                const glm::vec3 q = points_[i];
                const closest_hit h = oracle_.closest_point(q);
                if (!h.found() || h.primitive >= skin_triangles) continue;
                const float d = std::sqrt(h.distance_squared) + o_.threshold;
                gap = std::max(gap, d);
                for (int k = 0; k < 3; ++k) {
                    const std::uint32_t v = idx[3 * h.primitive + k];
                    need_[v] = std::max(need_[v], d);
                }
            }
            // distances of the vertices that moved in the last round (all in the first)
            // (with symmetry on, a mirrored vertex takes its partner's answer)
            const bool first_round = rep_.inflate_iterations == 0;
            parallel_for(ctx_, n, 128, [&](std::size_t b, std::size_t e) {
                for (std::size_t v = b; v < e; ++v) {
                    if (!first_round && !round_moved_[v]) continue;
                    if (symmetric_ && partner_[v] < v) continue;
                    const closest_hit hv = anatomy_.closest_point(pos[v]);
                    const float dv = hv.found() ? std::sqrt(hv.distance_squared) : std::numeric_limits<float>::max();
                    const bool in = anatomy_.signed_distance(pos[v]) < 0.0f;
                    sd_skin_[v] = in ? -dv : dv;
                    // the way off the anatomy: away from its closest point
                    exit_dir_[v] =
                        hv.found() && dv > 0.0f ? (pos[v] - hv.point) / (in ? -dv : dv) : glm::vec3(0.0f);
                }
            });
            if (symmetric_) {
                const glm::vec3 nn = plane_.unit_normal();
                for (std::size_t v = 0; v < n; ++v) {
                    const std::uint32_t m = partner_[v];
                    if (m <= v || (!first_round && !round_moved_[v] && !round_moved_[m])) continue;
                    sd_skin_[m] = sd_skin_[v];
                    exit_dir_[m] = exit_dir_[v] - 2.0f * glm::dot(exit_dir_[v], nn) * nn;
                }
            }
            std::size_t against = 0, penetrating = 0;
            for (std::size_t v = 0; v < n; ++v) {
                // the margin: a vertex ends at least its threshold off the anatomy
                // (half of it is enough to stop, so rounding does not loop forever)
                if (sd_skin_[v] < 0.5f * target_[v]) {
                    need_[v] = std::max(need_[v], target_[v] - sd_skin_[v]);
                    gap = std::max(gap, target_[v] - sd_skin_[v]);
                    ++against;
                    penetrating += sd_skin_[v] < 0.0f;
                }
            }
            const std::size_t outside = oracle_.outside().size();
            if (outside == 0 && against == 0) break;
            // A handful of points and vertices that stop responding (a crease, a
            // hole's rim) do not stall the fit: the push-out below and the final
            // containment repair take them on, and the report counts what is left.
            if (outside + against < best_left) {
                best_left = outside + against;
                no_progress = 0;
            } else if (++no_progress >= 16 && outside * 500 <= points_.size() &&
                       (against * 200 <= n || penetrating * 500 <= n)) {
                // (vertices outside the anatomy but nearer than the margin are fine to leave)
                break;
            }
            if (rep_.inflate_iterations >= o_.max_inflate_iterations || most > offset_limit)
                return status::error(errc::not_converged,
                                     "the skin could not enclose the anatomy: %zu of %zu anatomy points are still "
                                     "outside and %zu skin vertices inside or against it after %d inflation rounds "
                                     "(largest inflation %g, limit %g, anatomy size %g); the skin may not surround the "
                                     "anatomy at all (seeds far away, parts crossing the mirror plane)",
                                     outside, points_.size(), against, rep_.inflate_iterations, double(most),
                                     double(offset_limit), double(scene));
            if (gap == 0.0f)  // every point left is closest to a cap: nothing to push, yet not exposed
                return status::error(errc::not_converged,
                                     "the skin could not enclose the anatomy: %zu anatomy points are outside but behind "
                                     "no skin triangle (they face a hole)",
                                     outside);
            share_demand();
            dilate_demand(slope);
            detail::towel_normals(normals_, pos, idx);
            for (std::size_t v = 0; v < n; ++v) {
                const float h = std::min(need_[v], round_cap);
                round_moved_[v] = h > 0.0f ? 1 : 0;
                if (!(h > 0.0f)) continue;
                // A vertex against the anatomy leaves it along the skin normal bent
                // toward the anatomy's own way out (consistent between neighbours
                // even where the skin is creased), unless that way is behind the skin.
                glm::vec3 dir = normals_[v];
                if (sd_skin_[v] < 0.5f * target_[v] && glm::dot(exit_dir_[v], normals_[v]) > -0.25f) {
                    const glm::vec3 mix = normals_[v] + 2.0f * exit_dir_[v];
                    const float ml = glm::length(mix);
                    if (ml > 1e-6f) dir = mix / ml;
                }
                pos[v] += h * dir;
                inflated_by_[v] += h;
                most = std::max(most, inflated_by_[v]);
            }
            enforce_symmetry();
            // the membrane: umbrella smoothing where the skin moved, so that a
            // bulge stays a fair surface instead of folding in concave regions;
            // its inward part is dropped (it would undo the inflation on convex
            // parts and never let those vertices off the anatomy)
            for (int pass = 0; pass < 2; ++pass) {
                for (std::size_t v = 0; v < n; ++v) {
                    if (!(need_[v] > 0.0f)) {
                        delta_[v] = glm::vec3(0.0f);
                        continue;
                    }
                    glm::vec3 l = laplacian(v);
                    const float inward = glm::dot(l, normals_[v]);
                    if (inward < 0.0f) l -= inward * normals_[v];
                    delta_[v] = 0.5f * l;
                }
                for (std::size_t v = 0; v < n; ++v) pos[v] += delta_[v];
                enforce_symmetry();
            }
            PELT_TRY(untangle());
            rep_.inflate_offset = most;
            ++rep_.inflate_iterations;
            ++iteration_;
            PELT_TRY(oracle_.update(pos));
            oracle_.collect(false);
            if (oracle_.outside().empty()) oracle_.collect(true);
            report_progress(gap);
        }
        return status::success();
    }

    /// Per-vertex signed distances; vertices the inflation left inside or
    /// against the anatomy move out along their normals. A push that makes the
    /// skin cross itself is taken back and the vertex stays where it was
    /// (counted as a penetration if it is inside).
    status push_out() {
        const std::size_t n = vertex_count();
        vector<glm::vec3>& pos = skin_.positions;
        outside_known_ = false;
        queue_.resize(n);
        for (std::size_t v = 0; v < n; ++v) queue_[v] = static_cast<std::uint32_t>(v);
        query(queue_);
        std::fill(pinned_.begin(), pinned_.end(), 0);
        for (int round = 0; round < 64; ++round) {
            queue_.clear();
            for (std::size_t v = 0; v < n; ++v)
                if (!pinned_[v] && !(dist_[v] >= o_.clearance * target_[v] * 1.5f))
                    queue_.push_back(static_cast<std::uint32_t>(v));
            if (queue_.empty()) break;
            detail::towel_normals(normals_, pos, skin_.indices);
            before_push_.resize(queue_.size());
            for (std::size_t i = 0; i < queue_.size(); ++i) {
                const std::uint32_t v = queue_[i];
                before_push_[i] = pos[v];
                const float need_v = 2.0f * o_.clearance * target_[v] - std::min(dist_[v], 0.0f);
                pos[v] += std::max(need_v, o_.step) * normals_[v];
            }
            std::fill(round_moved_.begin(), round_moved_.end(), 0);
            for (std::uint32_t v : queue_) round_moved_[v] = 1;
            enforce_symmetry();
            auto crossing = mark_crossings(inflate_guard_);
            if (!crossing) return crossing.error();
            if (*crossing) {
                std::fill(near_fold_.begin(), near_fold_.end(), 0);
                mark_hit_vertices();
                close_marks(near_fold_);
                for (std::size_t i = 0; i < queue_.size(); ++i)
                    if (near_fold_[queue_[i]]) {
                        pos[queue_[i]] = before_push_[i];
                        pinned_[queue_[i]] = 1;
                    }
                close_marks(pinned_);
                enforce_symmetry();
            }
            query(queue_);
            if (round == 63)
                return status::error(errc::not_converged,
                                     "%zu skin vertices stay inside or against the anatomy after 64 push-out rounds",
                                     queue_.size());
        }
        return status::success();
    }

    /// Deflation: begin_deflation, then deflate_iteration until no vertex
    /// moves or max_iterations, a self-intersection checkpoint every
    /// `self_intersection_check_interval` iterations and one at the end.
    status deflate() {
        PELT_TRY(begin_deflation());
        const int interval = std::max(1, o_.self_intersection_check_interval);
        int it = 0;
        for (; it < o_.max_iterations && !o_.inflate_only; ++it) {
            bool more = false;
            PELT_TRY(deflate_iteration(more));
            if (!more) break;
            if ((it + 1) % interval == 0) PELT_TRY(checkpoint());
        }
        if (!o_.inflate_only) PELT_TRY(checkpoint());
        rep_.deflate_iterations = it;
        return status::success();
    }

    /// From here on every vertex is outside the anatomy and stays so: each
    /// move is clamped by its distance bound. Sets up the checkpoints, the
    /// triangle fans and the active list.
    status begin_deflation() {
        const std::size_t n = vertex_count();
        outside_known_ = true;
        deflating_ = true;
        PELT_TRY(checkpoint_guard_.refit(view_of(skin_), ctx_));
        rep_.inflated_self_intersections = checkpoint_guard_.count_pairs(ctx_);
        PELT_TRY(checkpoint_guard_.reset(view_of(skin_), ctx_));
        cp_pos_ = skin_.positions;
        std::fill(moved_since_.begin(), moved_since_.end(), 0);
        active_.clear();
        active_.reserve(n);
        for (std::size_t v = 0; v < n; ++v) {
            local_geometry(v);
            if (state_[v] == moving) active_.push_back(static_cast<std::uint32_t>(v));
        }
        // stall detection: a vertex that stays within one step of its anchor for
        // stall_iterations iterations is held (by the membrane, or its fan size)
        anchor_ = skin_.positions;
        std::fill(since_.begin(), since_.end(), 0);
        return status::success();
    }

    /// One deflation iteration over the active vertices; `more` is false once
    /// none is left.
    status deflate_iteration(bool& more) {
        vector<glm::vec3>& pos = skin_.positions;
        const float step = o_.step, lambda = o_.smoothing;
        // drop vertices frozen by the last checkpoint
        {
            std::size_t k = 0;
            for (std::uint32_t v : active_)
                if (state_[v] == moving) active_[k++] = v;
            active_.resize(k);
        }
        // requery vertices whose bound no longer keeps them off their threshold
        queue_.clear();
        for (std::uint32_t v : active_)
            if (dist_[v] - moved_[v] < std::max(target_[v], o_.fan_clearance * reach_[v]) + step) queue_.push_back(v);
        query(queue_);
        float worst = 0.0f;
        {
            std::size_t k = 0;
            for (std::uint32_t v : active_) {
                if (moved_[v] == 0.0f && dist_[v] <= target_[v]) {
                    state_[v] = converged;
                    continue;
                }
                active_[k++] = v;
                worst = std::max(worst, dist_[v] + moved_[v]);
            }
            active_.resize(k);
        }
        ++iteration_;
        report_progress(worst);
        more = !active_.empty();
        if (!more) return status::success();
        const std::size_t na = active_.size();
        parallel_for(ctx_, na, 512, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) local_geometry(active_[i]);
        });
        parallel_for(ctx_, na, 512, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                const std::uint32_t v = active_[i];
                // The floor keeps the whole triangle fan off the anatomy: every
                // point of a triangle is within its circumradius of a vertex.
                const float clear = std::max(o_.clearance * target_[v], o_.fan_clearance * reach_[v]);
                const float lb = dist_[v] - moved_[v];
                const float aim = clear < target_[v] ? 0.5f * (target_[v] + clear) : clear;
                float a = std::min(step, std::max(0.0f, lb - aim));
                const glm::vec3 lap = laplacian(v);
                if (o_.gap_radius > 0.0f) {
                    // mean curvature from the umbrella operator: lap ~ (h^2 / 2) H n
                    const float h2 = mean_edge2(v);
                    const float concave = h2 > 0.0f ? 2.0f * glm::dot(lap, normals_[v]) / h2 : 0.0f;
                    a *= std::min(1.0f, std::max(0.0f, 1.0f - concave * o_.gap_radius));
                }
                // Against the normal, bent toward the anatomy: a pure normal
                // offset inward forms swallowtails past the curvature radius of
                // convex parts; the distance gradient never does.
                glm::vec3 dir = -normals_[v];
                const glm::vec3 to = closest_[v] - pos[v];
                const float tl = glm::length(to);
                if (tl > 0.0f) {
                    const glm::vec3 mix = o_.normal_weight * dir + (1.0f - o_.normal_weight) * (to / tl);
                    const float ml = glm::length(mix);
                    if (ml > 1e-6f) dir = mix / ml;
                }
                glm::vec3 d = a * dir + lambda * lap;
                const float len = glm::length(d);
                const float room = std::min(lb - clear, 2.0f * step);
                if (!(room > 0.0f))
                    d = glm::vec3(0.0f);
                else if (len > room)
                    d *= room / len;
                delta_[v] = d;
            }
        });
        for (std::uint32_t v : active_) {
            const float len = glm::length(delta_[v]);
            if (len > 0.0f) {
                pos[v] += delta_[v];
                moved_[v] += len;
                moved_since_[v] = 1;
            }
            const glm::vec3 off = pos[v] - anchor_[v];
            if (glm::dot(off, off) > step * step) {
                anchor_[v] = pos[v];
                since_[v] = 0;
            } else if (++since_[v] >= o_.stall_iterations) {
                state_[v] = o_.fan_clearance * reach_[v] >= target_[v] ? unreachable_reason::too_coarse
                                                                       : unreachable_reason::spans_gap;
            }
        }
        enforce_symmetry();
        return status::success();
    }

    /// Self-intersection checkpoint: every triangle that moved since the last
    /// checkpoint is tested against its neighbourhood; the moved vertices of a
    /// triangle that now crosses another (and did not at the checkpoint) go
    /// back to their checkpoint positions and stop there. After four rounds
    /// that keep colliding, every vertex that moved goes back. Leaves the skin
    /// as clean as the last checkpoint, which it becomes.
    status checkpoint() {
        const std::size_t n = vertex_count();
        vector<glm::vec3>& pos = skin_.positions;
        if (!mark_triangles_touching(tri_tested_, skin_.indices, moved_since_.data())) return status::success();
        bool clean = false;
        for (int round = 0; round < 4 && !clean; ++round) {
            PELT_TRY(checkpoint_guard_.refit(view_of(skin_), ctx_));
            checkpoint_guard_.find_crossings(tri_hit_, tri_partner_, tri_tested_.data(), cp_pos_.data(), ctx_);
            queue_.clear();
            for (std::size_t t = 0; t < tri_hit_.size(); ++t)
                if (tri_hit_[t])
                    for (int k = 0; k < 3; ++k) {
                        const std::uint32_t v = skin_.indices[3 * t + k];
                        if (moved_since_[v]) queue_.push_back(v);
                    }
            if (queue_.empty()) {  // clean, or only intersections the inflated skin had already
                clean = true;
                break;
            }
            close_list(queue_);
            for (std::uint32_t v : queue_) {
                pos[v] = cp_pos_[v];
                moved_since_[v] = 0;
                state_[v] = unreachable_reason::self_intersection;
            }
            query(queue_);
            ++rep_.backoffs;
        }
        if (!clean) {
            // Local back-offs keep colliding: return every vertex that moved
            // since the last (clean) checkpoint and stop it there.
            queue_.clear();
            for (std::size_t v = 0; v < n; ++v)
                if (moved_since_[v]) {
                    pos[v] = cp_pos_[v];
                    moved_since_[v] = 0;
                    state_[v] = unreachable_reason::self_intersection;
                    queue_.push_back(static_cast<std::uint32_t>(v));
                }
            query(queue_);
            ++rep_.backoffs;
        }
        for (std::size_t v = 0; v < n; ++v)
            if (moved_since_[v]) {
                cp_pos_[v] = pos[v];
                moved_since_[v] = 0;
            }
        return status::success();
    }

    /// Tangential relaxation of every vertex (triangle quality), relax_iterations
    /// passes: slide toward the neighbours' centroid within the tangent plane,
    /// each move clamped by the vertex's distance bound; then a checkpoint and
    /// exact distances again.
    status relax() {
        vector<glm::vec3>& pos = skin_.positions;
        for (int pass = 0; pass < o_.relax_iterations && !o_.inflate_only; ++pass) {
            const std::size_t n = vertex_count();
            for (std::size_t v = 0; v < n; ++v) local_geometry(v);
            parallel_for(ctx_, n, 512, [&](std::size_t b, std::size_t e) {
                for (std::size_t v = b; v < e; ++v) {
                    glm::vec3 lap = laplacian(v);
                    lap -= glm::dot(lap, normals_[v]) * normals_[v];
                    glm::vec3 d = 0.5f * lap;
                    const float clear = std::max(o_.clearance * target_[v], o_.fan_clearance * reach_[v]);
                    const float room = std::min(dist_[v] - moved_[v] - clear, 0.5f * o_.step);
                    const float len = glm::length(d);
                    if (!(room > 0.0f))
                        d = glm::vec3(0.0f);
                    else if (len > room)
                        d *= room / len;
                    delta_[v] = d;
                }
            });
            for (std::size_t v = 0; v < n; ++v) {
                const float len = glm::length(delta_[v]);
                if (!(len > 0.0f)) continue;
                pos[v] += delta_[v];
                moved_[v] += len;
                moved_since_[v] = 1;
            }
            enforce_symmetry();
            PELT_TRY(checkpoint());
            // exact distances again, so that converged vertices stay within reach
            queue_.clear();
            for (std::size_t v = 0; v < n; ++v)
                if (moved_[v] != 0.0f) queue_.push_back(static_cast<std::uint32_t>(v));
            query(queue_);
            for (std::uint32_t v : queue_)
                if (state_[v] == converged && dist_[v] > target_[v] + o_.step) state_[v] = unreachable_reason::iteration_cap;
        }
        return status::success();
    }

    /// Fairing: creases left where the skin follows single muscles or was
    /// untangled are smoothed out. Each pass moves every vertex toward its
    /// neighbours' centroid and keeps the move only where the vertex stays off
    /// the anatomy (its clearance) and gets no farther from it than its
    /// threshold (or than it was); every fair_check_interval passes a
    /// self-intersection checkpoint and a containment check. Passes that let
    /// an anatomy point out of the skin (a face sweeping over it between its
    /// vertices) are taken back, locally first (those vertices are not faired
    /// again), then whole, and fairing stops there.
    status fair() {
        vector<glm::vec3>& pos = skin_.positions;
        std::size_t outside_before = 0;
        if (o_.fair_iterations > 0 && !o_.inflate_only) {
            PELT_TRY(oracle_.update(pos));
            oracle_.collect(true);
            outside_before = oracle_.outside().size() + oracle_.exposed();  // a hole's rim must not slide off anatomy
        }
        fair_frozen_.assign(vertex_count(), 0);
        const int interval = std::max(1, o_.fair_check_interval);
        for (int pass = 0; pass < o_.fair_iterations && !o_.inflate_only;) {
            const std::size_t n = vertex_count();
            fair_prev_ = pos;  // the last checked state: what a take-back returns to
            bool any = false;
            for (int k = 0; k < interval && pass < o_.fair_iterations; ++k, ++pass) {
                if (fair_pass() == 0) {
                    pass = o_.fair_iterations;  // nothing moves any more: this is the last check
                    break;
                }
                any = true;
            }
            if (!any) break;
            PELT_TRY(checkpoint());
            PELT_TRY(oracle_.update(pos));
            oracle_.collect(true);
            // first take back only the moves around each escaped point (the
            // triangle in front of it and two rings around), then the whole
            // round; a vertex taken back is not faired again (the same opening
            // would let the same points out at every round)
            std::fill(round_moved_.begin(), round_moved_.end(), 0);
            for (int local = 0; local < 3 && oracle_.outside().size() + oracle_.exposed() > outside_before; ++local) {
                std::fill(near_fold_.begin(), near_fold_.end(), 0);
                for (std::size_t i = 0; i < points_.size(); ++i) {
                    if (oracle_.flag(i) == point_containment::inside) continue;
                    const closest_hit h = oracle_.closest_point(points_[i]);
                    if (!h.found()) continue;
                    // a skin triangle, or a cap triangle: its two rim vertices
                    for (int k = 0; k < 3; ++k) {
                        const std::uint32_t v = oracle_.capped_indices()[3 * h.primitive + k];
                        if (v < n) near_fold_[v] = 1;
                    }
                }
                detail::grow_marks(near_fold_, skin_.indices, 2);
                close_marks(near_fold_);
                for (std::size_t v = 0; v < n; ++v) {
                    if (!near_fold_[v]) continue;
                    fair_frozen_[v] = 1;
                    if (pos[v] != fair_prev_[v]) {
                        pos[v] = fair_prev_[v];
                        cp_pos_[v] = pos[v];
                        moved_[v] += 1.0f;
                        round_moved_[v] = 1;
                    }
                }
                PELT_TRY(oracle_.update(pos));
                oracle_.collect(true);
            }
            bool escaped = oracle_.outside().size() + oracle_.exposed() > outside_before;
            if (!escaped && std::find(round_moved_.begin(), round_moved_.end(), 1) != round_moved_.end()) {
                // the vertices taken back must not cross their faired neighbours
                auto crossing = mark_crossings(inflate_guard_);
                if (!crossing) return crossing.error();
                escaped = *crossing > 0;
            }
            queue_.clear();
            for (std::size_t v = 0; v < n; ++v) {
                if (escaped && pos[v] != fair_prev_[v]) {
                    pos[v] = fair_prev_[v];
                    cp_pos_[v] = pos[v];
                    moved_[v] += 1.0f;  // forces the requery below
                }
                if (moved_[v] != 0.0f) queue_.push_back(static_cast<std::uint32_t>(v));
            }
            query(queue_);
            if (escaped) {
                PELT_TRY(oracle_.update(pos));
                oracle_.collect(true);
                break;
            }
        }
        return status::success();
    }

    /// Containment: every anatomy point inside; the triangles in front of an
    /// escaped point are pushed past it (up to 7 rounds), then the repaired
    /// vertices that made the skin cross itself are backed off. Sets the
    /// report's uncontained and exposed point counts and its self-intersections.
    status repair_containment() {
        // A back-off after the pushes can let a point out again: repair again
        // (at most three times); the last time without symmetry, so that a
        // symmetric fit never buys its symmetry with an escaped point.
        for (int attempt = 0; attempt < 3; ++attempt) {
            if (attempt == 2 && symmetric_ && !oracle_.outside().empty()) {
                symmetric_ = false;
                rep_.symmetric = false;
            }
            PELT_TRY(repair_round());
            if (oracle_.outside().empty()) break;
        }
        rep_.uncontained_points = oracle_.outside().size();
        rep_.exposed_points = oracle_.exposed();
        PELT_TRY(checkpoint_guard_.refit(view_of(skin_), ctx_));
        rep_.self_intersections = checkpoint_guard_.count_pairs(ctx_);
        return status::success();
    }

private:
    status repair_round() {
        const std::size_t n = vertex_count();
        vector<glm::vec3>& pos = skin_.positions;
        outside_known_ = false;  // repairs move vertices without a distance bound: measure signs again
        bool repaired = false;
        for (int round = 0; round < 8; ++round) {
            PELT_TRY(oracle_.update(pos));
            oracle_.collect(true);
            if (oracle_.outside().empty() || round == 7) break;
            repaired = true;
            queue_.clear();
            // each vertex takes the largest push asked of it (pushes of several
            // points behind one triangle must not add up)
            std::fill(delta_.begin(), delta_.end(), glm::vec3(0.0f));
            for (std::uint32_t i : oracle_.outside()) {
                const glm::vec3 q = points_[i];
                const closest_hit h = oracle_.closest_point(q);
                if (!h.found() || h.primitive >= oracle_.skin_triangles()) continue;
                // move the triangle past the point, along the way out
                const glm::vec3 dir = q - h.point;
                const float len = glm::length(dir);
                if (!(len > 0.0f)) continue;
                const glm::vec3 push = dir * ((len + o_.clearance * o_.threshold + 0.5f * o_.step) / len);
                for (int k = 0; k < 3; ++k) {
                    const std::uint32_t v = skin_.indices[3 * h.primitive + k];
                    if (glm::dot(push, push) > glm::dot(delta_[v], delta_[v])) delta_[v] = push;
                    queue_.push_back(v);
                }
            }
            close_list(queue_);
            share_between_partners(queue_);
            for (std::uint32_t v : queue_) {
                pos[v] += delta_[v];
                state_[v] = unreachable_reason::containment;
            }
            enforce_symmetry();
            query(queue_);
        }
        if (repaired) {
            // repairs must not buy containment with a self-intersection: back off
            // the repaired vertices that collide, then measure containment again
            for (std::uint32_t v = 0; v < n; ++v)
                if (state_[v] == unreachable_reason::containment) moved_since_[v] = 1;
            PELT_TRY(checkpoint());
            PELT_TRY(oracle_.update(pos));
            oracle_.collect(true);
        }
        return status::success();
    }

public:

    /// Final distances (exact for every vertex that moved since its last
    /// query), the unreachable list with reasons, distance statistics,
    /// triangle quality; recomputes the skin's normals when it has them.
    status measure() {
        const std::size_t n = vertex_count();
        vector<glm::vec3>& pos = skin_.positions;
        queue_.clear();
        for (std::size_t v = 0; v < n; ++v)
            if (moved_[v] != 0.0f || state_[v] != converged) queue_.push_back(static_cast<std::uint32_t>(v));
        query(queue_);
        rep_.distances.resize(n);
        rep_.unreachable.clear();
        rep_.penetrations = rep_.spans_gap = rep_.iteration_cap = rep_.blocked_by_self_intersection =
            rep_.held_for_containment = rep_.too_coarse = 0;
        rep_.max_distance = 0.0f;
        double sum = 0.0;
        for (std::size_t v = 0; v < n; ++v) {
            const float d = dist_[v];
            if (d < 0.0f) ++rep_.penetrations;
            rep_.distances[v] = std::fabs(d);
            sum += std::fabs(d);
            rep_.max_distance = std::max(rep_.max_distance, std::fabs(d));
            if (state_[v] == converged && d > target_[v]) state_[v] = unreachable_reason::iteration_cap;
            if (state_[v] == converged || std::fabs(d) <= target_[v]) continue;  // within reach anyway
            unreachable_vertex u;
            u.vertex = static_cast<std::uint32_t>(v);
            u.distance = std::fabs(d);
            u.threshold = target_[v];
            u.reason = state_[v];
            switch (u.reason) {
                case unreachable_reason::spans_gap: ++rep_.spans_gap; break;
                case unreachable_reason::self_intersection: ++rep_.blocked_by_self_intersection; break;
                case unreachable_reason::containment: ++rep_.held_for_containment; break;
                case unreachable_reason::too_coarse: ++rep_.too_coarse; break;
                default:
                    u.reason = unreachable_reason::iteration_cap;
                    ++rep_.iteration_cap;
                    break;
            }
            rep_.unreachable.push_back(u);
        }
        rep_.unreachable_vertices = rep_.unreachable.size();
        rep_.mean_distance = static_cast<float>(sum / double(n));
        {
            vector<float> sorted = rep_.distances;
            const std::size_t k = std::min(n - 1, static_cast<std::size_t>(std::ceil(0.95 * double(n))) - 1);
            std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
            rep_.p95_distance = sorted[k];
        }
        detail::triangle_quality(rep_.min_angle_deg, rep_.max_aspect, pos, skin_.indices);
        rep_.symmetry_error = -1.0f;
        if (!partner_.empty() && partner_.size() == n) {
            const float diag = glm::length(bounds(points_).extent());
            float worst = 0.0f;
            for (std::size_t v = 0; v < n; ++v)
                worst = std::max(worst, partner_[v] == v ? std::fabs(plane_.signed_distance(pos[v]))
                                                         : glm::length(plane_.reflect(pos[v]) - pos[partner_[v]]));
            rep_.symmetry_error = diag > 0.0f ? worst / diag : 0.0f;
        }
        if (!skin_.normals.empty()) {
            detail::towel_normals(normals_, pos, skin_.indices);
            skin_.normals = normals_;
        }
        return status::success();
    }

    std::size_t vertex_count() const noexcept { return skin_.vertex_count(); }
    const warm_towel_report& report() const noexcept { return rep_; }
    warm_towel_report& report() noexcept { return rep_; }
    /// Per vertex: converged (none), moving (iteration_cap) or why it stopped.
    const vector<unreachable_reason>& states() const noexcept { return state_; }
    /// Signed distance to the anatomy at each vertex's last query.
    const vector<float>& distances() const noexcept { return dist_; }
    const containment_oracle& oracle() const noexcept { return oracle_; }
    containment_oracle& oracle() noexcept { return oracle_; }
    const mesh& skin() const noexcept { return skin_; }

private:
    status validate_inputs() const {
        auto finite_positive = [](float x) { return std::isfinite(x) && x > 0.0f; };
        const warm_towel_options& o = o_;
        if (!finite_positive(o.step))
            return status::error(errc::invalid_argument, "warm towel step must be a positive finite length, got %g",
                                 double(o.step));
        if (!finite_positive(o.threshold))
            return status::error(errc::invalid_argument,
                                 "warm towel threshold must be a positive finite length, got %g", double(o.threshold));
        if (o.region_threshold_count > 0 && !o.region_thresholds)
            return status::error(errc::invalid_argument, "region_threshold_count is %zu but region_thresholds is null",
                                 o.region_threshold_count);
        for (std::size_t i = 0; i < o.region_threshold_count; ++i)
            if (!finite_positive(o.region_thresholds[i]))
                return status::error(errc::invalid_argument,
                                     "threshold of region %zu must be positive and finite, got %g", i,
                                     double(o.region_thresholds[i]));
        if (!(o.smoothing >= 0.0f && o.smoothing < 1.0f))
            return status::error(errc::invalid_argument, "warm towel smoothing must be in [0, 1), got %g",
                                 double(o.smoothing));
        if (!(o.gap_radius >= 0.0f) || !std::isfinite(o.gap_radius))
            return status::error(errc::invalid_argument, "gap_radius must be a finite non-negative length, got %g",
                                 double(o.gap_radius));
        if (!(o.normal_weight >= 0.0f && o.normal_weight <= 1.0f))
            return status::error(errc::invalid_argument, "normal_weight must be in [0, 1], got %g",
                                 double(o.normal_weight));
        if (!(o.fan_clearance >= 0.0f && o.fan_clearance <= 2.0f))
            return status::error(errc::invalid_argument, "fan_clearance must be in [0, 2], got %g",
                                 double(o.fan_clearance));
        if (!(o.clearance > 0.0f && o.clearance < 1.0f))
            return status::error(errc::invalid_argument, "warm towel clearance must be in (0, 1), got %g",
                                 double(o.clearance));
        if (!(o.max_inflation >= 0.0f) || !std::isfinite(o.max_inflation))
            return status::error(errc::invalid_argument,
                                 "max_inflation must be 0 (automatic) or a positive length, got %g",
                                 double(o.max_inflation));
        if (!(o.inflate_step >= 0.0f) || !std::isfinite(o.inflate_step))
            return status::error(errc::invalid_argument,
                                 "inflate_step must be 0 (automatic) or a positive length, got %g",
                                 double(o.inflate_step));
        if (o.max_iterations < 1 || o.max_iterations > 1000000 || o.max_inflate_iterations < 0 ||
            o.max_inflate_iterations > 1000000)
            return status::error(errc::invalid_argument,
                                 "iteration caps must be in [1, 1000000] (deflation) and [0, 1000000] (inflation), got "
                                 "%d and %d",
                                 o.max_iterations, o.max_inflate_iterations);
        if (o.fair_check_interval < 1 || o.fair_check_interval > 1000000)
            return status::error(errc::invalid_argument, "fair_check_interval must be in [1, 1000000], got %d",
                                 o.fair_check_interval);
        if (o.stall_iterations < 1)
            return status::error(errc::invalid_argument, "stall_iterations must be at least 1, got %d",
                                 o.stall_iterations);
        if (anatomy_.part_count() == 0)
            return status::error(errc::invalid_argument,
                                 "the anatomy BVH has no parts: there is nothing to fit the skin to");
        if (points_.empty())
            return status::error(errc::invalid_argument,
                                 "no anatomy points given: the fit needs the points that must end inside the skin");
        for (std::size_t i = 0; i < points_.size(); ++i) {
            const glm::vec3 q = points_[i];
            if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
                return status::error(errc::invalid_argument,
                                     "anatomy point %zu has a non-finite coordinate (NaN or Inf)", i);
        }
        PELT_TRY(validate(view_of(skin_)));
        if (skin_.vertex_count() >= 0xFFFFFFFFu)
            return status::error(errc::out_of_memory, "skin has %zu vertices, more than 32-bit ids address",
                                 skin_.vertex_count());
        if (!skin_.regions.empty() && skin_.regions.size() != skin_.vertex_count())
            return status::error(errc::invalid_mesh, "skin has %zu region labels for %zu vertices",
                                 skin_.regions.size(), skin_.vertex_count());
        return status::success();
    }

    void report_progress(float d) const {
        if (o_.progress) o_.progress(o_.progress_user, iteration_, d);
    }

    // One fairing move of every vertex that is not frozen (fair): toward its
    // neighbours' centroid, kept where the vertex stays in its distance band.
    // An accepted move was queried at its destination, which becomes the
    // vertex's exact distance. With symmetry on only one vertex of each pair
    // is computed (its partner is its reflection). Returns the moved count.
    std::size_t fair_pass() {
        vector<glm::vec3>& pos = skin_.positions;
        const std::size_t n = vertex_count();
        fair_dist_.resize(n);
        fair_closest_.resize(n);
        for (std::size_t v = 0; v < n; ++v) local_geometry(v);
        for (std::size_t v = 0; v < n; ++v)
            delta_[v] = fair_frozen_[v] || (symmetric_ && partner_[v] < v) ? glm::vec3(0.0f) : 0.5f * laplacian(v);
        parallel_for(ctx_, n, 256, [&](std::size_t b, std::size_t e) {
            for (std::size_t v = b; v < e; ++v) {
                if (!(glm::dot(delta_[v], delta_[v]) > 0.0f)) continue;
                const glm::vec3 to = pos[v] + delta_[v];
                const float len = glm::length(delta_[v]);
                const float clear = std::max(o_.clearance * target_[v], o_.fan_clearance * reach_[v]);
                // the ball of radius dist - moved around the vertex is free of anatomy
                const float known = dist_[v] - moved_[v];
                const closest_hit h = anatomy_.closest_point(to, known - len + 4.0f * target_[v] + o_.step);
                const float d = h.found() ? std::sqrt(h.distance_squared) : std::numeric_limits<float>::infinity();
                const float limit = std::max(target_[v], known);
                // and no closer than a step inside its threshold (or than it already is)
                const float floor_d = std::max(clear, std::min(known, target_[v] - o_.step));
                if (!(known - len > 0.0f) || d < floor_d || d > limit) {
                    delta_[v] = glm::vec3(0.0f);
                    continue;
                }
                fair_dist_[v] = d;
                fair_closest_[v] = h.point;
            }
        });
        std::size_t count = 0;
        for (std::size_t v = 0; v < n; ++v) {
            const float len = glm::length(delta_[v]);
            if (!(len > 0.0f)) continue;
            pos[v] += delta_[v];
            dist_[v] = fair_dist_[v];
            closest_[v] = fair_closest_[v];
            moved_[v] = 0.0f;
            moved_since_[v] = 1;
            ++count;
        }
        enforce_symmetry();
        return count;
    }

    // Exact distance to the anatomy at every listed vertex: signed while some
    // vertex may be inside, else the cheaper closest-point query (which also
    // gives the direction to the anatomy).
    // With symmetry on, a vertex whose partner is listed too is not queried:
    // enforce_symmetry gives it its partner's (reflected) answer.
    void query(const vector<std::uint32_t>& ids) {
        const vector<glm::vec3>& pos = skin_.positions;
        const vector<std::uint32_t>* list = &ids;
        if (symmetric_) {
            query_mark_.assign(vertex_count(), 0);
            for (std::uint32_t v : ids) query_mark_[v] = 1;
            query_ids_.clear();
            for (std::uint32_t v : ids)
                if (!(partner_[v] < v && query_mark_[partner_[v]])) query_ids_.push_back(v);
            list = &query_ids_;
        }
        const vector<std::uint32_t>& todo = *list;
        parallel_for(ctx_, todo.size(), 128, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                const std::uint32_t v = todo[i];
                const closest_hit h = anatomy_.closest_point(pos[v]);
                const float d = h.found() ? std::sqrt(h.distance_squared) : std::numeric_limits<float>::max();
                closest_[v] = h.found() ? h.point : pos[v];
                dist_[v] = outside_known_ ? d : (anatomy_.signed_distance(pos[v]) < 0.0f ? -d : d);
                moved_[v] = 0.0f;
            }
        });
        enforce_symmetry();
    }

    // Umbrella Laplacian of vertex v.
    glm::vec3 laplacian(std::size_t v) const {
        const std::uint32_t b = adj_.offsets[v], e = adj_.offsets[v + 1];
        if (b == e) return glm::vec3(0.0f);
        glm::vec3 s(0.0f);
        for (std::uint32_t k = b; k < e; ++k) s += skin_.positions[adj_.neighbors[k]];
        return s / float(e - b) - skin_.positions[v];
    }

    float mean_edge2(std::size_t v) const {
        const std::uint32_t b = adj_.offsets[v], e = adj_.offsets[v + 1];
        if (b == e) return 0.0f;
        float s2 = 0.0f;
        for (std::uint32_t k = b; k < e; ++k) {
            const glm::vec3 d = skin_.positions[adj_.neighbors[k]] - skin_.positions[v];
            s2 += glm::dot(d, d);
        }
        return s2 / float(e - b);
    }

    // vertex -> triangle fans, so that normals and reach are updated for the
    // active vertices only (late iterations touch few of them)
    void build_fans() {
        const std::size_t n = vertex_count();
        fan_off_.assign(n + 1, 0u);
        fan_.resize(skin_.indices.size());
        for (std::uint32_t i : skin_.indices) ++fan_off_[i + 1];
        for (std::size_t v = 0; v < n; ++v) fan_off_[v + 1] += fan_off_[v];
        vector<std::uint32_t> fill(fan_off_.begin(), fan_off_.end() - 1, ctx_.allocator_for<std::uint32_t>());
        for (std::size_t c = 0; c < skin_.indices.size(); ++c)
            fan_[fill[skin_.indices[c]]++] = static_cast<std::uint32_t>(c / 3);
    }

    // Normal and reach (largest circumradius of its triangles, capped at their
    // longest edge: how far a point of its fan can be from the nearest vertex)
    // of vertex v.
    void local_geometry(std::size_t v) {
        const vector<glm::vec3>& pos = skin_.positions;
        glm::vec3 nsum(0.0f);
        float r = 0.0f;
        for (std::uint32_t k = fan_off_[v]; k < fan_off_[v + 1]; ++k) {
            const std::uint32_t* f = &skin_.indices[3 * fan_[k]];
            const glm::vec3 pa = pos[f[0]], pb = pos[f[1]], pc = pos[f[2]];
            const glm::vec3 cr = glm::cross(pb - pa, pc - pa);
            nsum += cr;
            const float la = glm::length(pb - pc), lb2 = glm::length(pc - pa), lc = glm::length(pa - pb);
            const float area2 = glm::length(cr);
            const float longest = std::max(la, std::max(lb2, lc));
            r = std::max(r, area2 > 0.0f ? std::min(longest, la * lb2 * lc / (2.0f * area2)) : longest);
        }
        const float len = glm::length(nsum);
        normals_[v] = len > 0.0f ? nsum / len : glm::vec3(0.0f);
        reach_[v] = r;
    }

    // Inflation demand, dilated with the slope cap until stable (each pass
    // carries demand one ring further).
    void dilate_demand(float slope) {
        const vector<glm::vec3>& pos = skin_.positions;
        const vector<std::uint32_t>& idx = skin_.indices;
        for (int pass = 0; pass < 256; ++pass) {
            bool changed = false;
            for (std::size_t t = 0; t + 2 < idx.size(); t += 3)
                for (int k = 0; k < 3; ++k) {
                    const std::uint32_t u = idx[t + k], v = idx[t + (k + 1) % 3];
                    const float drop = slope * glm::length(pos[u] - pos[v]);
                    if (need_[u] - drop > need_[v]) {
                        need_[v] = need_[u] - drop;
                        changed = true;
                    }
                    if (need_[v] - drop > need_[u]) {
                        need_[u] = need_[v] - drop;
                        changed = true;
                    }
                }
            if (!changed) break;
        }
    }

    // The triangles touching a vertex flagged in round_moved_ that cross
    // another triangle (flag 1), and the first triangle each crosses (flag 2),
    // in tri_hit_; returns how many are flagged.
    result<std::size_t> mark_crossings(self_intersection_guard& guard) {
        PELT_TRY(guard.refit(view_of(skin_), ctx_));
        mark_triangles_touching(tri_tested_, skin_.indices, round_moved_.data());
        guard.find_crossings(tri_hit_, tri_partner_, tri_tested_.data(), nullptr, ctx_);
        for (std::size_t t = 0; t < tri_hit_.size(); ++t)
            if (tri_hit_[t] == 1 && !tri_hit_[tri_partner_[t]]) tri_hit_[tri_partner_[t]] = 2;
        std::size_t count = 0;
        for (unsigned char h : tri_hit_) count += h != 0;
        return count;
    }

    // Both partners of every listed vertex take the larger of their two
    // pushes (delta_), mirrored (symmetry on; `ids` must hold both partners).
    // The anatomy points need not be symmetric, and enforce_symmetry keeps
    // only the lower-indexed partner's position: a push asked of the other
    // one alone would be lost.
    void share_between_partners(const vector<std::uint32_t>& ids) {
        if (!symmetric_) return;
        const glm::vec3 nn = plane_.unit_normal();
        for (std::uint32_t v : ids) {
            const std::uint32_t m = partner_[v];
            if (m <= v) continue;
            const glm::vec3 mirrored = delta_[m] - 2.0f * glm::dot(delta_[m], nn) * nn;
            if (glm::dot(mirrored, mirrored) > glm::dot(delta_[v], delta_[v])) delta_[v] = mirrored;
            delta_[m] = delta_[v] - 2.0f * glm::dot(delta_[v], nn) * nn;
        }
    }
    // Both partners take the larger inflation demand (symmetry on).
    void share_demand() {
        if (!symmetric_) return;
        for (std::size_t v = 0; v < need_.size(); ++v) {
            const std::uint32_t m = partner_[v];
            if (m > v) need_[v] = need_[m] = std::max(need_[v], need_[m]);
        }
    }
    // A mark on one partner marks both (symmetry on).
    void close_marks(vector<unsigned char>& mark) const {
        if (!symmetric_) return;
        for (std::size_t v = 0; v < mark.size(); ++v) {
            const std::uint32_t m = partner_[v];
            if (m > v) mark[v] = mark[m] = static_cast<unsigned char>(mark[v] | mark[m]);
        }
    }
    // Adds every listed vertex's partner (symmetry on); sorted, unique.
    void close_list(vector<std::uint32_t>& ids) const {
        if (symmetric_) {
            const std::size_t k = ids.size();
            for (std::size_t i = 0; i < k; ++i) ids.push_back(partner_[ids[i]]);
        }
        std::sort(ids.begin(), ids.end());
        ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    }

    void mark_hit_vertices() {
        for (std::size_t t = 0; t < tri_hit_.size(); ++t)
            if (tri_hit_[t])
                for (int k = 0; k < 3; ++k) near_fold_[skin_.indices[3 * t + k]] = 1;
    }

    // Where an inflation round made the skin cross itself (near-folds such as
    // a steep eyelid): full umbrella smoothing of the crossing triangles and
    // two rings around them until it is clean again (at most 8 times).
    status untangle() {
        const std::size_t n = vertex_count();
        for (int fix = 0; fix < 8; ++fix) {
            auto crossing = mark_crossings(inflate_guard_);
            if (!crossing) return crossing.error();
            if (*crossing == 0) break;
            std::fill(near_fold_.begin(), near_fold_.end(), 0);
            mark_hit_vertices();
            detail::grow_marks(near_fold_, skin_.indices, 2);
            close_marks(near_fold_);
            for (int pass = 0; pass < 4; ++pass) {
                for (std::size_t v = 0; v < n; ++v) delta_[v] = near_fold_[v] ? 0.5f * laplacian(v) : glm::vec3(0.0f);
                for (std::size_t v = 0; v < n; ++v) skin_.positions[v] += delta_[v];
                enforce_symmetry();
            }
            for (std::size_t v = 0; v < n; ++v) round_moved_[v] |= near_fold_[v];
        }
        return status::success();
    }

    mesh& skin_;
    const compound_bvh& anatomy_;
    vec3_view points_;
    warm_towel_options o_;
    const context& ctx_;
    warm_towel_report rep_;
    int iteration_ = 0;  // for the progress callback: inflation then deflation
    bool outside_known_ = false;
    bool deflating_ = false;
    bool symmetric_ = false;        // solving one half (setup_symmetry)
    float known_asymmetry_ = -1.0f;  // assume_anatomy_asymmetry; < 0: measure it
    mirror_plane plane_;
    vector<std::uint32_t> partner_;  // per vertex, its mirror partner (itself on the midline); empty: no pairs
    boundary_loops loops_;
    detail::towel_adjacency adj_;
    containment_oracle oracle_;
    self_intersection_guard inflate_guard_;     // inflation, push-out and fairing take-backs
    self_intersection_guard checkpoint_guard_;  // deflation checkpoints
    vector<float> target_;                      // per vertex, its threshold
    vector<glm::vec3> normals_, delta_;
    vector<float> need_, sd_skin_;  // inflation demand; signed distance at the last inflation query
    vector<glm::vec3> exit_dir_;    // the way off the anatomy at the last inflation query
    vector<float> inflated_by_;
    vector<unsigned char> round_moved_, near_fold_;
    vector<unsigned char> tri_hit_, tri_tested_;
    vector<std::uint32_t> tri_partner_;
    vector<float> dist_;   // exact signed distance at the last query
    vector<float> moved_;  // path length since that query
    vector<unreachable_reason> state_;
    vector<std::uint32_t> queue_;
    vector<glm::vec3> closest_;  // anatomy point at the last query
    vector<unsigned char> pinned_;
    vector<glm::vec3> before_push_;
    vector<glm::vec3> cp_pos_;  // positions at the last clean checkpoint
    vector<unsigned char> moved_since_;
    vector<std::uint32_t> fan_off_, fan_;
    vector<float> reach_;
    vector<std::uint32_t> active_;
    vector<glm::vec3> anchor_;
    vector<std::uint16_t> since_;
    vector<glm::vec3> fair_prev_;
    vector<unsigned char> fair_frozen_;  // taken back once by the fairing: not faired again
    vector<unsigned char> query_mark_;   // query(): listed vertices
    vector<std::uint32_t> query_ids_;    // query(): the ones that need a query of their own
    vector<float> fair_dist_;         // distance at an accepted fairing move's destination
    vector<glm::vec3> fair_closest_;  // and the anatomy point closest to it
};

namespace detail {

// The solver's phases in order, timed into `phases`.
inline result<warm_towel_report> run_towel_phases(mesh& skin, const compound_bvh& anatomy,
                                                  const vec3_view& anatomy_points, const warm_towel_options& o,
                                                  float known_asymmetry, warm_towel_phase_seconds& phases,
                                                  const context& ctx) {
    using clock = std::chrono::steady_clock;
    clock::time_point last = clock::now();
    auto lap = [&](double& slot) {
        const clock::time_point now = clock::now();
        slot = std::chrono::duration<double>(now - last).count();
        last = now;
    };
    warm_towel_solver solver(skin, anatomy, anatomy_points, o, ctx);
    if (known_asymmetry >= 0.0f) solver.assume_anatomy_asymmetry(known_asymmetry);
    PELT_TRY(solver.setup());
    lap(phases.setup);
    PELT_TRY(solver.inflate());
    lap(phases.inflate);
    PELT_TRY(solver.push_out());
    lap(phases.push_out);
    PELT_TRY(solver.deflate());
    lap(phases.deflate);
    PELT_TRY(solver.relax());
    lap(phases.relax);
    PELT_TRY(solver.fair());
    lap(phases.fair);
    PELT_TRY(solver.repair_containment());
    lap(phases.repair);
    PELT_TRY(solver.measure());
    lap(phases.measure);
    return std::move(solver.report());
}

}  // namespace detail

/// Fit `skin` (positions updated in place, normals recomputed when present)
/// onto the anatomy. `anatomy_points` are the points that must end inside the
/// skin (all anatomy vertices, or samples of its spheres and capsules).
///
/// On an error, and when the fit breaks a guarantee (report.ok() false:
/// penetrations, self-intersections or anatomy points outside), the skin is
/// left exactly as given: the report then describes the fit that was
/// rejected and says so (report.applied false), unless
/// options.keep_defective_fit asks to keep it.
///
/// The skin must be a manifold, outward-oriented triangle mesh; boundary loops
/// (mouth, eyes, neck) are allowed and are capped for the inside tests.
/// Errors: invalid options (non-positive or non-finite step/threshold,
/// smoothing outside [0, 1)), an invalid or non-manifold skin, an inside-out
/// skin, NaN anatomy points, an empty anatomy, and anatomy the inflation
/// cannot enclose within its iteration cap (`errc::not_converged`).
///
/// Coarse to fine (options.coarse_levels): a skin that is one Loop
/// subdivision of a coarser one is fitted from the coarser skin's fit (every
/// vertex moved by its coarse vertex's displacement, edge vertices by the
/// mean of their two ends'). The coarse fit is used only when it keeps every
/// guarantee and, for a skin that pairs up across the mirror plane, solved it
/// symmetrically; when the fit from its start does not keep the guarantees,
/// the skin is fitted again as given.
inline result<warm_towel_report> warm_towel_fit(mesh& skin, const compound_bvh& anatomy,
                                                const vec3_view& anatomy_points,
                                                const warm_towel_options& o = {},
                                                const context& ctx = default_context()) {
    using clock = std::chrono::steady_clock;
    const clock::time_point start = clock::now();
    warm_towel_phase_seconds phases;
    std::size_t coarse_vertices = 0;
    float known_asymmetry = -1.0f;
    // the skin as given: restored on an error or a fit that breaks a guarantee
    const vector<glm::vec3> original = skin.positions;
    const vector<glm::vec3> original_normals = skin.normals;
    auto restore = [&] {
        skin.positions = original;
        skin.normals = original_normals;
    };
    if (o.coarse_levels > 0 && !o.inflate_only) {
        mesh coarse(ctx);
        vector<glm::uvec2> parents = ctx.make_vector<glm::uvec2>();
        if (detail::loop_parent(coarse, parents, skin, ctx)) {
            warm_towel_options oc = o;
            oc.coarse_levels = o.coarse_levels - 1;
            oc.progress = nullptr;
            const vector<glm::vec3> before = coarse.positions;
            auto rc = warm_towel_fit(coarse, anatomy, anatomy_points, oc, ctx);
            // a skin that pairs up across the mirror plane takes a coarse start
            // only from a symmetric coarse fit: an asymmetric one would leave
            // the skin's vertices unpaired (and the fine fit unable to keep or
            // report its symmetry)
            if (rc && rc->ok() && (rc->symmetric || rc->mirror_pairs == 0)) {
                coarse_vertices = coarse.vertex_count();
                known_asymmetry = rc->anatomy_asymmetry;
                const std::size_t vc = coarse.vertex_count();
                for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
                    if (v < vc) {
                        skin.positions[v] = coarse.positions[v];
                        continue;
                    }
                    const glm::uvec2 p = parents[v];
                    skin.positions[v] +=
                        0.5f * ((coarse.positions[p.x] - before[p.x]) + (coarse.positions[p.y] - before[p.y]));
                }
            }
        }
        phases.coarse = std::chrono::duration<double>(clock::now() - start).count();
    }
    auto rep = detail::run_towel_phases(skin, anatomy, anatomy_points, o, known_asymmetry, phases, ctx);
    if (coarse_vertices > 0 && !(rep && rep->ok())) {
        // the start from the coarse fit did not keep the guarantees: fit the skin as given
        restore();
        coarse_vertices = 0;
        const clock::time_point again = clock::now();
        rep = detail::run_towel_phases(skin, anatomy, anatomy_points, o, known_asymmetry, phases, ctx);
        phases.coarse = std::chrono::duration<double>(again - start).count();
    }
    if (!rep) {
        restore();
        return rep.error();
    }
    rep->applied = rep->ok() || o.keep_defective_fit;
    if (!rep->applied) restore();
    rep->phases = phases;
    rep->coarse_vertices = coarse_vertices;
    rep->seconds = std::chrono::duration<double>(clock::now() - start).count();
    return rep;
}

/// Fit `skin` onto an anatomy description: validates the anatomy, builds its
/// BVH, samples it (spacing: the threshold) and runs warm_towel_fit.
inline result<warm_towel_report> warm_towel_fit(mesh& skin, const anatomy& a, const warm_towel_options& o = {},
                                                const context& ctx = default_context()) {
    auto in = prepare_anatomy_fit(a, o.threshold, ctx);
    if (!in) return in.error();
    warm_towel_options with_plane = o;
    if (!with_plane.mirror) with_plane.mirror = &a.plane;
    return warm_towel_fit(skin, in->bvh, in->points_view(), with_plane, ctx);
}

namespace detail {
template <class M>
using if_engine_mesh = std::enable_if_t<!std::is_same<std::decay_t<M>, mesh>::value && has_mesh_traits_view<M>::value>;

/// A stage that moves an engine skin's vertices (and keeps its triangles):
/// `fit` runs on one working copy of the skin made through the context's
/// allocator (the fit needs the skin's adjacency and revisits every vertex
/// many times, which an engine's interleaved buffers would make slow); when
/// the report says the fit was applied, the positions, and the normals where
/// the engine's out_view has them, are written back in place through
/// mesh_traits<EngineMesh>::out_view (no resize: the engine's UVs, colours
/// and indices are not touched). On an error, or a fit that is not applied,
/// the engine mesh is left exactly as given.
template <class EngineMesh, class Fit>
result<warm_towel_report> fit_engine_skin(EngineMesh& skin, const context& ctx, Fit&& fit) {
    auto v = view_of(skin);
    if (!v) return v.error();
    mesh work(ctx);
    PELT_TRY(assign(work, *v));
    const std::size_t vertices = work.vertex_count(), indices = work.indices.size();
    result<warm_towel_report> rep = fit(work);
    if (!rep || !rep->applied) return rep;
    if (work.vertex_count() != vertices || work.indices.size() != indices)
        return status::error(errc::unsupported, "the fit changed the skin's topology (%zu -> %zu vertices): it cannot be written back in place",
                             vertices, work.vertex_count());
    const mesh_out_view o = mesh_traits<EngineMesh>::out_view(skin);
    if (o.positions.size() < vertices)
        return status::error(errc::invalid_argument,
                             "the engine's out_view holds %zu positions, its view has %zu vertices", o.positions.size(),
                             vertices);
    for (std::size_t i = 0; i < vertices; ++i) o.positions.set(i, work.positions[i]);
    if (o.normals.size() >= vertices && work.normals.size() == vertices)
        for (std::size_t i = 0; i < vertices; ++i) o.normals.set(i, work.normals[i]);
    return rep;
}
}  // namespace detail

/// warm_towel_fit on an engine's own skin mesh: any type with a
/// pelt::mesh_traits specialization (view and out_view; see core/adapter.hpp).
/// The skin is read through its view and fitted on one working copy made
/// through the context's allocator; when the fit is applied, the positions and
/// (where the engine has them) the normals are written back in place; the
/// engine's UVs, colours and indices are not touched. On an error, or a fit
/// that is not applied (report.applied false), the engine mesh is left exactly
/// as given. Engine views carry no region labels, so
/// options.region_thresholds do not apply: every vertex uses
/// options.threshold (fit a pelt::mesh with regions for per-region
/// thresholds).
template <class EngineMesh, class = detail::if_engine_mesh<EngineMesh>>
result<warm_towel_report> warm_towel_fit(EngineMesh& skin, const compound_bvh& anatomy, const vec3_view& anatomy_points,
                                         const warm_towel_options& o = {}, const context& ctx = default_context()) {
    return detail::fit_engine_skin(skin, ctx, [&](mesh& work) { return warm_towel_fit(work, anatomy, anatomy_points, o, ctx); });
}

/// The anatomy form of warm_towel_fit on an engine's own skin mesh (see the
/// overload above for what is read, written back and left alone).
template <class EngineMesh, class = detail::if_engine_mesh<EngineMesh>>
result<warm_towel_report> warm_towel_fit(EngineMesh& skin, const anatomy& a, const warm_towel_options& o = {},
                                         const context& ctx = default_context()) {
    return detail::fit_engine_skin(skin, ctx, [&](mesh& work) { return warm_towel_fit(work, a, o, ctx); });
}

PELT_NAMESPACE_END

#endif  // PELT_SKIN_WARM_TOWEL_HPP
