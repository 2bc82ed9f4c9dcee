// pelt/skin/remesh_skin.hpp - remesh a fitted skin against its anatomy and
// check the fit's guarantees again.
//
// A post-fit pass for the warm towel (skin/warm_towel.hpp; call it on the
// fitted skin): the skin is
// remeshed with pelt::remesh (geometry/remesh.hpp; Botsch & Kobbelt style
// split / collapse / flip / tangential relaxation) against itself as the
// reference surface, keeping its boundary loops (eyes, mouth, neck), region
// labels, UVs and the midline on the anatomy's mirror plane. Every pass is
// checked by a guard that refuses it when the skin
//   - intersects itself (exact triangle pairs, as count_self_intersections),
//   - has a vertex inside the anatomy (negative signed distance), or
//   - leaves more anatomy sample points outside than before (containment:
//     the skin with its holes capped by centroid fans, inside by winding
//     number);
// a refused pass is taken back whole, so the result keeps what the fit
// guaranteed. A split or moved vertex that would come closer to the anatomy
// than the clearance is pushed out along the skin's normal first. The target edge length may follow the anatomy: with
// `distance_factor` > 0 the target near a point is that factor times its
// distance to the anatomy (plus the threshold), so the skin is finer where it
// lies on detail and coarser where it spans gaps.
//
// Complexity: the remesh (O(I E log E)) plus, per guarded pass, a BVH build
// over the skin and its capped copy (O(F log F)), one anatomy distance query
// per skin vertex and one winding-number query per anatomy sample.
// Allocation: the skin's copies, the two BVHs and per-vertex / per-sample
// scratch, all through the context. Deterministic.
#ifndef PELT_SKIN_REMESH_SKIN_HPP
#define PELT_SKIN_REMESH_SKIN_HPP

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/anatomy/sampling.hpp"
#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"
#include "pelt/geometry/bvh.hpp"
#include "pelt/geometry/remesh.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

PELT_NAMESPACE_BEGIN

struct skin_remesh_options {
    /// The remesher's options; the mirror plane, projector, sizing and guard
    /// are set by remesh_skin (the plane from the anatomy when
    /// keep_midline is set). target_edge_length 0: the skin's mean edge length.
    remesh_options remesh;
    bool keep_midline = true;
    /// > 0: target edge length near a point = factor * (distance to the
    /// anatomy + threshold), within the remesh options' min / max.
    float distance_factor = 0.0f;
    float threshold = 0.004f;  ///< the fit's distance threshold (for distance_factor)
    /// New and moved vertices keep this fraction of the threshold from the
    /// anatomy (pushed out along the skin's normal; refused if that fails).
    float clearance = 0.25f;
    /// A relaxation move may not end farther from the anatomy than the
    /// threshold or the vertex's distance before the move, whichever is
    /// larger (refused one by one: a fitted skin keeps its fit).
    bool hold_distances = false;

    skin_remesh_options() {
        remesh.boundary_collapse_ratio = 0.25f;  // nearly coincident rim vertices merge along their rim
        remesh.guard_per_iteration = true;
    }
};

struct skin_fit_check {
    std::size_t penetrations = 0;        ///< skin vertices inside the anatomy
    std::size_t self_intersections = 0;  ///< intersecting skin triangle pairs
    std::size_t uncontained_points = 0;  ///< anatomy samples outside the skin with its holes capped
    float min_angle_deg = 0.0f, max_aspect = 0.0f;
    float max_distance = 0.0f, p95_distance = 0.0f;  ///< skin vertices to the anatomy
    std::size_t triangles = 0, boundary_loops = 0;
};

struct skin_remesh_report {
    remesh_report remesh;
    skin_fit_check before, after;
    /// Guard refusals by reason (a pass may fail more than one check).
    std::size_t refused_self_intersection = 0, refused_penetration = 0, refused_containment = 0;
    /// Relaxation moves refused by hold_distances.
    std::size_t held_moves = 0;
    /// The guarantees hold after as they did before: no new penetration,
    /// self-intersection or uncontained point, the same boundary loops.
    bool ok() const noexcept {
        return after.penetrations <= before.penetrations && after.self_intersections <= before.self_intersections &&
               after.uncontained_points <= before.uncontained_points && after.boundary_loops == before.boundary_loops;
    }
};

namespace detail {

struct skin_guard_state {
    const compound_bvh* anatomy = nullptr;
    vec3_view points;
    std::size_t allowed_uncontained = 0;
    std::size_t allowed_penetrations = 0;
    const context* ctx = nullptr;
    status failure;  // an error met inside the guard (reported after the remesh)
    std::size_t refused_self = 0, refused_penetration = 0, refused_containment = 0;
};

// The skin with each boundary loop closed by a fan around its centroid.
inline status cap_holes(mesh& capped, const mesh_view& skin, const context& ctx) {
    boundary_loops loops(ctx);
    auto topo = analyze_topology(skin, &loops, ctx);
    if (!topo) return topo.error();
    capped.positions.assign(skin.positions.size(), glm::vec3(0.0f));
    for (std::size_t i = 0; i < skin.positions.size(); ++i) capped.positions[i] = skin.positions[i];
    capped.indices.assign(skin.indices.size(), 0u);
    for (std::size_t i = 0; i < skin.indices.size(); ++i) capped.indices[i] = skin.indices[i];
    for (std::size_t l = 0; l < loops.size(); ++l) {
        const std::uint32_t* v = loops.loop(l);
        const std::size_t n = loops.loop_size(l);
        glm::vec3 c(0.0f);
        for (std::size_t i = 0; i < n; ++i) c += capped.positions[v[i]];
        const std::uint32_t ci = std::uint32_t(capped.positions.size());
        capped.positions.push_back(c / float(n));
        // loops run along their triangles' edges: the cap runs against them
        for (std::size_t i = 0; i < n; ++i) {
            capped.indices.push_back(v[(i + 1) % n]);
            capped.indices.push_back(v[i]);
            capped.indices.push_back(ci);
        }
    }
    return status::success();
}

inline status check_skin_fit(skin_fit_check& out, const mesh_view& skin, const compound_bvh& anatomy,
                        const vec3_view& points, bool full, const context& ctx) {
    out = skin_fit_check{};
    const std::size_t nv = skin.vertex_count();
    vector<float> d = ctx.make_vector<float>(nv, 0.0f);
    vector<glm::vec3> p = ctx.make_vector<glm::vec3>(nv);
    for (std::size_t i = 0; i < nv; ++i) p[i] = skin.positions[i];
    signed_distances(d.data(), anatomy, p.data(), nv, ctx);
    for (float x : d) out.penetrations += x < 0.0f;
    auto si = count_self_intersections(skin, ctx);
    if (!si) return si.error();
    out.self_intersections = *si;
    mesh capped(ctx);
    PELT_TRY(cap_holes(capped, skin, ctx));
    auto cb = triangle_bvh::build(view_of(capped), {}, ctx);
    if (!cb) return cb.error();
    for (std::size_t i = 0; i < points.size(); ++i) out.uncontained_points += !cb->inside(points[i]);
    if (!full) return status::success();
    const mesh_quality q = measure_mesh_quality(skin.positions, skin.indices);
    out.min_angle_deg = q.min_angle_deg;
    out.max_aspect = q.max_aspect;
    for (float& x : d) x = std::fabs(x);
    std::sort(d.begin(), d.end());
    out.max_distance = nv ? d.back() : 0.0f;
    out.p95_distance = nv ? d[std::min(nv - 1, std::size_t(0.95 * double(nv)))] : 0.0f;
    out.triangles = skin.triangle_count();
    boundary_loops loops(ctx);
    auto topo = analyze_topology(skin, &loops, ctx);
    if (!topo) return topo.error();
    out.boundary_loops = loops.size();
    return status::success();
}

inline bool skin_guard(void* user, const mesh_view& m) {
    skin_guard_state& g = *static_cast<skin_guard_state*>(user);
    skin_fit_check c;
    const status s = check_skin_fit(c, m, *g.anatomy, g.points, false, *g.ctx);
    if (!s.ok()) {
        if (g.failure.ok()) g.failure = s;
        return false;
    }
    g.refused_self += c.self_intersections != 0;
    g.refused_penetration += c.penetrations > g.allowed_penetrations;
    g.refused_containment += c.uncontained_points > g.allowed_uncontained;
    return c.self_intersections == 0 && c.penetrations <= g.allowed_penetrations &&
           c.uncontained_points <= g.allowed_uncontained;
}

struct skin_sizing_state {
    const compound_bvh* anatomy = nullptr;
    float factor = 0.0f, threshold = 0.0f, clearance = 0.0f;
    std::size_t held = 0;  // moves refused by skin_hold
};

// hold_distances: a move may end no farther than max(threshold, the old distance).
inline bool skin_hold(void* user, const glm::vec3& from, const glm::vec3& to) {
    skin_sizing_state& s = *static_cast<skin_sizing_state*>(user);
    const float after = std::fabs(s.anatomy->signed_distance(to));
    if (after <= s.threshold) return true;
    const bool ok = std::isfinite(after) && after <= std::fabs(s.anatomy->signed_distance(from));
    s.held += !ok;
    return ok;
}

// A vertex closer to the anatomy than the clearance goes out along the
// skin's normal until it is that far (refused when that does not get it out).
inline bool skin_place(void* user, glm::vec3& p, const glm::vec3& n) {
    const skin_sizing_state& s = *static_cast<const skin_sizing_state*>(user);
    const float d = s.anatomy->signed_distance(p);
    if (d >= s.clearance) return true;
    if (!std::isfinite(d)) return false;
    const glm::vec3 q = p + (s.clearance - d) * n;
    if (!(s.anatomy->signed_distance(q) >= 0.5f * s.clearance)) return false;
    p = q;
    return true;
}

inline float skin_sizing(void* user, const glm::vec3& p) {
    const skin_sizing_state& s = *static_cast<const skin_sizing_state*>(user);
    const closest_hit h = s.anatomy->closest_point(p);
    if (!h.found()) return 0.0f;
    return s.factor * (std::sqrt(h.distance_squared) + s.threshold);
}

}  // namespace detail

/// Remesh a fitted skin against its anatomy (see the top of this file).
/// `points` are the anatomy samples that must stay inside (the towel's).
/// The skin is changed only when the remesh succeeds; the report tells what
/// the guarantees were before and are after.
inline result<skin_remesh_report> remesh_skin(mesh& skin, const compound_bvh& anatomy, const vec3_view& points,
                                              const mirror_plane& plane, const skin_remesh_options& o = {},
                                              const context& ctx = default_context()) {
    PELT_TRY(validate(view_of(skin)));
    if (!(o.distance_factor >= 0.0f) || !std::isfinite(o.distance_factor) || !(o.threshold > 0.0f) ||
        !std::isfinite(o.threshold) || !(o.clearance >= 0.0f && o.clearance <= 1.0f))
        return status::error(errc::invalid_argument,
                             "skin remesh distance factor must be >= 0, the threshold > 0, both finite, and the "
                             "clearance in [0, 1] (got %g, %g, %g)",
                             double(o.distance_factor), double(o.threshold), double(o.clearance));
    skin_remesh_report rep;
    PELT_TRY(detail::check_skin_fit(rep.before, view_of(skin), anatomy, points, true, ctx));
    if (rep.before.self_intersections)
        return status::error(errc::invalid_argument,
                             "the skin intersects itself (%zu triangle pairs) before remeshing; fit it first",
                             rep.before.self_intersections);

    detail::skin_guard_state g;
    g.anatomy = &anatomy;
    g.points = points;
    g.allowed_uncontained = rep.before.uncontained_points;
    g.allowed_penetrations = rep.before.penetrations;
    g.ctx = &ctx;
    detail::skin_sizing_state sz;
    sz.anatomy = &anatomy;
    sz.factor = o.distance_factor;
    sz.threshold = o.threshold;
    sz.clearance = o.clearance * o.threshold;

    remesh_options ro = o.remesh;
    if (o.keep_midline) {
        ro.use_mirror_plane = true;
        ro.mirror_normal = plane.normal;
        ro.mirror_offset = plane.offset;
    }
    ro.projector = {};
    ro.placement.place = &detail::skin_place;
    ro.placement.user = &sz;
    ro.placement.move = o.hold_distances ? &detail::skin_hold : nullptr;
    ro.guard.accept = &detail::skin_guard;
    ro.guard.user = &g;
    if (o.distance_factor > 0.0f) {
        ro.sizing.target = &detail::skin_sizing;
        ro.sizing.user = &sz;
    } else {
        ro.sizing = {};
    }
    mesh work = skin;
    auto r = remesh(work, ro, ctx);
    if (!r) return r.error();
    if (!g.failure.ok()) return g.failure;
    rep.remesh = *r;
    rep.refused_self_intersection = g.refused_self;
    rep.refused_penetration = g.refused_penetration;
    rep.refused_containment = g.refused_containment;
    rep.held_moves = sz.held;
    PELT_TRY(detail::check_skin_fit(rep.after, view_of(work), anatomy, points, true, ctx));
    if (!rep.ok())
        return status::error(errc::not_converged,
                             "remeshing the skin broke a guarantee (penetrations %zu -> %zu, self-intersections %zu "
                             "-> %zu, uncontained points %zu -> %zu, boundary loops %zu -> %zu); the skin is unchanged",
                             rep.before.penetrations, rep.after.penetrations, rep.before.self_intersections,
                             rep.after.self_intersections, rep.before.uncontained_points, rep.after.uncontained_points,
                             rep.before.boundary_loops, rep.after.boundary_loops);
    skin = std::move(work);
    return rep;
}

/// The same from an anatomy description: its BVH and samples as the warm
/// towel builds them (spacing: the threshold), its mirror plane.
inline result<skin_remesh_report> remesh_skin(mesh& skin, const anatomy& a, const skin_remesh_options& o = {},
                                              const context& ctx = default_context()) {
    auto in = prepare_anatomy_fit(a, o.threshold, ctx);
    if (!in) return in.error();
    return remesh_skin(skin, in->bvh, in->points_view(), a.plane, o, ctx);
}

PELT_NAMESPACE_END

#endif  // PELT_SKIN_REMESH_SKIN_HPP
