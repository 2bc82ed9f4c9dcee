// pelt/skin/towel_remesh.hpp - the warm towel with remeshing rounds: a fit
// whose triangles stay well shaped and that follows the anatomy closer.
//
// Technique: the deflation of the warm towel (skin/warm_towel.hpp) drags
// vertices toward where the skin touches the anatomy and leaves slivers
// where neighbours stop at different times (2-4 degrees on the built-in
// creature). Here the fitted skin is remeshed against itself
// (skin/remesh_skin.hpp: split, collapse, flip, tangential relaxation, every
// pass guarded against self-intersection, penetration and lost containment)
// with a target edge length that follows the distance to the anatomy
// (finer where the skin touches it, coarser over gaps), then fitted again
// from there (the remeshed skin is already outside the anatomy and close to
// it: one inflation round, a few dozen deflation iterations); `rounds`
// times. The new vertices the remesh puts into the triangles that webbed
// across concavities let the refit follow them. The last deflation leaves a
// few slivers again; a last remesh pass mends only those (flip or collapse,
// and relaxation of their own vertices only, so that the rest of the skin
// keeps its distances; a relaxation move that would end farther from the
// anatomy than the threshold and than the vertex was is refused on its own),
// and the report is measured on the result.
//
// Guarantees kept: every round starts from a skin that keeps the fit's
// guarantees (no penetration, no self-intersection, anatomy enclosed) and a
// round that breaks one or whose fit runs out of iterations is taken back
// whole, so the result is the last good round's (a first fit that broke one
// or ran out of iterations is returned as it is); boundary loops (eyes, mouth, neck) keep their vertices' order,
// region labels and UVs are carried (remesh.hpp); with a symmetric fit the
// remesh runs in mirror-symmetric mode (one half remeshed and mirrored, the
// region labels mirrored through the skin's own mirror pairs), so the
// result is mirror-symmetric too.
//
// Complexity: the first fit, then per round one remesh (O(I E log E) plus a
// guard check per iteration: a BVH over the skin and its capped copy, one
// anatomy query per vertex, one winding query per anatomy sample) and one
// fit; the final measure as one guard check. Allocation: copies of the skin
// and per-vertex scratch, through the context. Deterministic.
#ifndef PELT_SKIN_TOWEL_REMESH_HPP
#define PELT_SKIN_TOWEL_REMESH_HPP

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/anatomy/sampling.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"
#include "pelt/geometry/bvh.hpp"
#include "pelt/geometry/containment.hpp"
#include "pelt/geometry/remesh.hpp"
#include "pelt/skin/remesh_skin.hpp"
#include "pelt/skin/warm_towel.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>

PELT_NAMESPACE_BEGIN

struct towel_remesh_options {
    /// Remesh-and-refit rounds after the first fit (0: the plain fit, then
    /// only the final sliver pass when final_sliver_pass is set).
    int rounds = 2;
    /// Target edge length near a point = factor * (its distance to the
    /// anatomy + the threshold), within [min_edge_factor, max_edge_factor]
    /// times the fitted skin's mean edge length.
    float distance_factor = 0.8f;
    float min_edge_factor = 0.5f, max_edge_factor = 2.0f;
    int remesh_iterations = 2;  ///< split / collapse / flip / relax iterations per round
    float sliver_angle_deg = 20.0f;
    /// After the last fit: flip or collapse the triangles under
    /// sliver_angle_deg and relax their vertices (the rest stays).
    bool final_sliver_pass = true;
};

struct towel_remesh_report {
    /// The last fit's report, measured again on the final skin (distances,
    /// unreachable vertices, quality, guarantees, symmetry). Unreachable
    /// vertices of the final pass take the reason of the last fit's nearest
    /// unreachable vertex.
    warm_towel_report towel;
    /// The first fit (as warm_towel_fit reported it).
    float first_max_distance = 0.0f, first_p95_distance = 0.0f, first_min_angle_deg = 0.0f;
    std::size_t first_triangles = 0;
    int rounds = 0;  ///< rounds kept
    /// The round that was taken back (0: none) and why.
    int dropped_round = 0;
    char dropped_reason[160] = {};
    bool final_pass = false;  ///< the final sliver pass was kept
    double seconds = 0.0, first_fit_seconds = 0.0, remesh_seconds = 0.0, refit_seconds = 0.0, final_seconds = 0.0;

    explicit towel_remesh_report(const context& ctx = default_context()) : towel(ctx) {}
    bool ok() const noexcept { return towel.ok(); }
};

namespace detail {

// Label l of one half -> the label most of its vertices' mirror partners
// carry (identity where the skin does not say otherwise). A label border
// need not be exactly symmetric (an eye.L vertex whose partner is a cheek
// vertex): taking any one pair's word would label a whole eye opening cheek.
inline void towel_mirror_regions(vector<region_id>& out, const mesh& skin, const vector<std::uint32_t>& partner,
                                 const context& ctx) {
    region_id top = 0;
    for (region_id r : skin.regions) top = std::max(top, r);
    const std::size_t labels = skin.regions.empty() ? 0 : std::size_t(top) + 1;
    out.assign(labels, 0);
    for (std::size_t l = 0; l < labels; ++l) out[l] = region_id(l);
    if (partner.size() != skin.vertex_count() || skin.regions.size() != skin.vertex_count()) return;
    // (l << 16 | m) per vertex labelled l whose partner is labelled m, sorted: runs are votes
    vector<std::uint32_t> pairs = ctx.make_vector<std::uint32_t>();
    pairs.reserve(partner.size());
    for (std::size_t v = 0; v < partner.size(); ++v)
        if (partner[v] < partner.size())
            pairs.push_back(std::uint32_t(skin.regions[v]) << 16 | std::uint32_t(skin.regions[partner[v]]));
    std::sort(pairs.begin(), pairs.end());
    std::size_t best = 0;  // votes of out[l] for the current l
    for (std::size_t i = 0; i < pairs.size();) {
        std::size_t j = i;
        while (j < pairs.size() && pairs[j] == pairs[i]) ++j;
        const std::size_t l = pairs[i] >> 16;
        if (i == 0 || (pairs[i - 1] >> 16) != l) best = 0;
        if (j - i > best) {  // ties: the smaller label
            best = j - i;
            out[l] = region_id(pairs[i] & 0xffffu);
        }
        i = j;
    }
}

// The report of `towel` measured on `skin` (its final shape): distances,
// quality, penetrations, self-intersections, anatomy points outside and
// exposed (as the towel counts them), symmetry, unreachable vertices.
inline status towel_measure(warm_towel_report& rep, const mesh& skin, const compound_bvh& anatomy,
                            const vec3_view& points, const warm_towel_options& o, const warm_towel_report& last,
                            const vector<glm::vec3>& last_positions, const context& ctx) {
    const std::size_t n = skin.vertex_count();
    vector<float> d = ctx.make_vector<float>(n, 0.0f);
    signed_distances(d.data(), anatomy, skin.positions.data(), n, ctx);
    rep.distances.assign(n, 0.0f);
    rep.penetrations = 0;
    rep.max_distance = 0.0f;
    double sum = 0.0;
    for (std::size_t v = 0; v < n; ++v) {
        rep.penetrations += d[v] < 0.0f;
        rep.distances[v] = std::fabs(d[v]);
        sum += rep.distances[v];
        rep.max_distance = std::max(rep.max_distance, rep.distances[v]);
    }
    rep.mean_distance = n ? float(sum / double(n)) : 0.0f;
    if (n) {
        vector<float> sorted = rep.distances;
        const std::size_t k = std::min(n - 1, static_cast<std::size_t>(std::ceil(0.95 * double(n))) - 1);
        std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
        rep.p95_distance = sorted[k];
    }
    const mesh_quality q = measure_mesh_quality(skin);
    rep.min_angle_deg = q.min_angle_deg;
    rep.max_aspect = q.max_aspect;
    auto si = count_self_intersections(view_of(skin), ctx);
    if (!si) return si.error();
    rep.self_intersections = *si;
    boundary_loops loops(ctx);
    auto topo = analyze_topology(view_of(skin), &loops, ctx);
    if (!topo) return topo.error();
    containment_oracle oracle(ctx);
    PELT_TRY(oracle.reset(skin, loops, points, 2.0f * o.threshold, o.threshold));
    oracle.collect(true);
    rep.uncontained_points = oracle.outside().size();
    rep.exposed_points = oracle.exposed();
    // symmetry, as the towel measures it
    rep.symmetry_error = -1.0f;
    rep.mirror_pairs = rep.midline_vertices = 0;
    if (o.mirror) {
        const float diag = glm::length(bounds(points).extent());
        vector<std::uint32_t> partner = ctx.make_vector<std::uint32_t>();
        if (find_mirror_pairs(partner, skin.positions, skin.indices, *o.mirror, 1e-4f * diag, ctx)) {
            float worst = 0.0f;
            for (std::size_t v = 0; v < n; ++v) {
                rep.midline_vertices += partner[v] == v;
                rep.mirror_pairs += partner[v] > v;
                worst = std::max(worst, partner[v] == v
                                            ? std::fabs(o.mirror->signed_distance(skin.positions[v]))
                                            : glm::length(o.mirror->reflect(skin.positions[v]) - skin.positions[partner[v]]));
            }
            rep.symmetry_error = diag > 0.0f ? worst / diag : 0.0f;
        }
    }
    // unreachable vertices: above their threshold, with the reason of the
    // last fit's nearest unreachable vertex (none near: iteration_cap)
    const float mean_edge = measure_mesh_quality(skin).mean_edge_length;
    const float reach2 = mean_edge * mean_edge;
    rep.unreachable.clear();
    rep.spans_gap = rep.iteration_cap = rep.blocked_by_self_intersection = rep.held_for_containment =
        rep.too_coarse = 0;
    for (std::size_t v = 0; v < n; ++v) {
        float target = o.threshold;
        if (o.region_threshold_count && skin.regions.size() == n && skin.regions[v] < o.region_threshold_count)
            target = o.region_thresholds[skin.regions[v]];
        if (!(rep.distances[v] > target)) continue;
        unreachable_vertex u;
        u.vertex = std::uint32_t(v);
        u.distance = rep.distances[v];
        u.threshold = target;
        u.reason = unreachable_reason::iteration_cap;
        // within two edge lengths (the final pass moves a vertex within its fan)
        float best = 4.0f * reach2;
        for (const unreachable_vertex& w : last.unreachable) {
            if (w.vertex >= last_positions.size()) continue;
            const glm::vec3 e = last_positions[w.vertex] - skin.positions[v];
            const float d2 = glm::dot(e, e);
            if (d2 <= best) {
                best = d2;
                u.reason = w.reason;
            }
        }
        switch (u.reason) {
            case unreachable_reason::spans_gap: ++rep.spans_gap; break;
            case unreachable_reason::self_intersection: ++rep.blocked_by_self_intersection; break;
            case unreachable_reason::containment: ++rep.held_for_containment; break;
            case unreachable_reason::too_coarse: ++rep.too_coarse; break;
            default:
                u.reason = unreachable_reason::iteration_cap;
                ++rep.iteration_cap;
                break;
        }
        rep.unreachable.push_back(u);
    }
    rep.unreachable_vertices = rep.unreachable.size();
    return status::success();
}

}  // namespace detail

/// Fit `skin` onto the anatomy with the warm towel and remesh it between
/// fits (see the top of this file). `anatomy_points` are the points that
/// must end inside the skin (the towel's). The skin's triangles change
/// (vertex count, indices; regions and UVs are carried). On an error of the
/// first fit the skin is left as given; a later round that fails, breaks a
/// guarantee or runs out of iterations is taken back and the result is the
/// last good round's (the report says which round and why). The report's `towel.applied` is the
/// first fit's verdict (warm_towel_fit's rule and options.keep_defective_fit).
inline result<towel_remesh_report> warm_towel_fit_remeshed(mesh& skin, const compound_bvh& anatomy,
                                                           const vec3_view& anatomy_points,
                                                           const warm_towel_options& o,
                                                           const towel_remesh_options& r = {},
                                                           const context& ctx = default_context()) {
    using clock = std::chrono::steady_clock;
    const clock::time_point start = clock::now();
    auto since = [](clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); };
    if (r.rounds < 0 || r.rounds > 64 || r.remesh_iterations < 0 || r.remesh_iterations > 1000 ||
        !(r.distance_factor >= 0.0f) || !std::isfinite(r.distance_factor) || !(r.min_edge_factor > 0.0f) ||
        !(r.max_edge_factor >= r.min_edge_factor) || !std::isfinite(r.max_edge_factor) ||
        !(r.sliver_angle_deg >= 0.0f && r.sliver_angle_deg < 60.0f))
        return status::error(errc::invalid_argument,
                             "towel remesh options: rounds must be in [0, 64] (got %d), iterations in [0, 1000] (got "
                             "%d), the distance factor >= 0 (got %g), 0 < min <= max edge factor (got %g, %g), the "
                             "sliver angle in [0, 60) degrees (got %g)",
                             r.rounds, r.remesh_iterations, double(r.distance_factor), double(r.min_edge_factor),
                             double(r.max_edge_factor), double(r.sliver_angle_deg));
    towel_remesh_report out(ctx);
    auto first = warm_towel_fit(skin, anatomy, anatomy_points, o, ctx);
    if (!first) return first.error();
    out.first_fit_seconds = since(start);
    out.first_max_distance = first->max_distance;
    out.first_p95_distance = first->p95_distance;
    out.first_min_angle_deg = first->min_angle_deg;
    out.first_triangles = skin.triangle_count();
    out.towel = std::move(*first);
    const bool applied = out.towel.applied;
    // a fit that broke a guarantee or ran out of iterations is returned as it is
    if (!applied || !out.towel.ok() || out.towel.iteration_cap > 0 || !(r.rounds > 0 || r.final_sliver_pass)) {
        out.seconds = since(start);
        return out;
    }

    skin_remesh_options ro;
    ro.threshold = o.threshold;
    ro.keep_midline = o.mirror != nullptr;
    ro.distance_factor = r.distance_factor;
    ro.remesh.iterations = r.remesh_iterations;
    ro.remesh.sliver_angle_deg = r.sliver_angle_deg;
    vector<region_id> mirror_regions = ctx.make_vector<region_id>();
    const mirror_plane plane = o.mirror ? *o.mirror : mirror_plane{};
    auto setup_remesh = [&](const mesh& m) {
        const float mean = measure_mesh_quality(m).mean_edge_length;
        ro.remesh.target_edge_length = mean;
        ro.remesh.min_edge_length = r.min_edge_factor * mean;
        ro.remesh.max_edge_length = r.max_edge_factor * mean;
        ro.remesh.mirror_symmetric = false;
        ro.remesh.mirror_regions = nullptr;
        ro.remesh.mirror_region_count = 0;
        if (out.towel.symmetric && o.mirror) {
            const float diag = glm::length(bounds(anatomy_points).extent());
            vector<std::uint32_t> partner = ctx.make_vector<std::uint32_t>();
            if (detail::find_mirror_pairs(partner, m.positions, m.indices, plane, 1e-4f * diag, ctx)) {
                detail::towel_mirror_regions(mirror_regions, m, partner, ctx);
                ro.remesh.mirror_symmetric = true;
                ro.remesh.mirror_regions = mirror_regions.data();
                ro.remesh.mirror_region_count = mirror_regions.size();
            }
        }
    };
    warm_towel_options refit = o;
    refit.coarse_levels = 0;  // the remeshed skin is no Loop subdivision
    refit.keep_defective_fit = false;
    refit.progress = nullptr;
    for (int round = 1; round <= r.rounds; ++round) {
        mesh kept = skin;
        setup_remesh(skin);
        const clock::time_point t0 = clock::now();
        auto rm = remesh_skin(skin, anatomy, anatomy_points, plane, ro, ctx);
        out.remesh_seconds += since(t0);
        const clock::time_point t1 = clock::now();
        result<warm_towel_report> fit = status::error(errc::invalid_argument, "not run");
        if (rm) fit = warm_towel_fit(skin, anatomy, anatomy_points, refit, ctx);
        out.refit_seconds += since(t1);
        if (!rm || !fit || !fit->ok() || !fit->applied || fit->iteration_cap > 0) {
            out.dropped_round = round;
            std::snprintf(out.dropped_reason, sizeof(out.dropped_reason), "%.150s",
                          !rm    ? rm.error().message()
                          : !fit ? fit.error().message()
                          : fit->iteration_cap > 0 ? "the fit of the remeshed skin ran out of iterations"
                                                   : "the fit of the remeshed skin broke a guarantee");
            skin = std::move(kept);
            break;
        }
        out.towel = std::move(*fit);
        out.rounds = round;
    }
    if (r.final_sliver_pass) {
        const clock::time_point t0 = clock::now();
        setup_remesh(skin);
        skin_remesh_options fo = ro;
        fo.remesh.iterations = 0;
        fo.remesh.sliver_relax_all = false;
        fo.hold_distances = true;  // a relaxed vertex keeps its fit, one move at a time
        mesh before = skin;
        auto rm = remesh_skin(skin, anatomy, anatomy_points, plane, fo, ctx);
        if (rm) {
            warm_towel_report measured = out.towel;
            const status s = detail::towel_measure(measured, skin, anatomy, anatomy_points, o, out.towel,
                                                   before.positions, ctx);
            // kept when it keeps the guarantees and every vertex it left above
            // its threshold has a reason (an unreachable vertex of the fit nearby)
            if (s.ok() && measured.ok() && measured.iteration_cap == 0) {
                out.towel = std::move(measured);
                out.final_pass = true;
            } else {
                skin = std::move(before);
            }
        }
        out.final_seconds = since(t0);
    }
    out.towel.applied = applied;
    out.seconds = since(start);
    out.towel.seconds = out.seconds;
    return out;
}

/// The same from an anatomy description: its BVH and samples as the warm
/// towel builds them (spacing: the threshold), its mirror plane when the
/// options give none.
inline result<towel_remesh_report> warm_towel_fit_remeshed(mesh& skin, const anatomy& a,
                                                           const warm_towel_options& o,
                                                           const towel_remesh_options& r = {},
                                                           const context& ctx = default_context()) {
    auto in = prepare_anatomy_fit(a, o.threshold, ctx);
    if (!in) return in.error();
    warm_towel_options with_plane = o;
    if (!with_plane.mirror) with_plane.mirror = &a.plane;
    return warm_towel_fit_remeshed(skin, in->bvh, in->points_view(), with_plane, r, ctx);
}

PELT_NAMESPACE_END

#endif  // PELT_SKIN_TOWEL_REMESH_HPP
