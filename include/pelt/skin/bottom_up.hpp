// pelt/skin/bottom_up.hpp - the bottom-up skin of "Anatomy-guided bottom-up
// creature skinning" (Navarro Newball, Herrera Botero, Loaiza Buitrago):
//   1. feature points from the anatomy (pelt/anatomy/feature_points.hpp);
//   2. half skin: the skin side's points are projected onto the mirror
//      plane and triangulated with pelt's constrained Delaunay (the recipe's
//      outline as the outer constraint loop; closed hole chains, e.g. eyelid
//      rings, as hole loops with a seed inside);
//   3. the triangles are filtered by the recipe's topology rules
//      (pelt/skin/topology_rules.hpp) and lifted back to 3D; the outline's
//      midline points lie on the plane so the halves meet;
//   4. mirror and stitch, sharing the midline vertices: the openings (eyes,
//      mouth, neck) are boundary loops, the rest is a manifold, outward
//      oriented surface (checked, with a clear error when a recipe breaks it);
//   5. Loop subdivision (pelt/geometry/subdivision.hpp), midline kept on the
//      plane; planar UV charts per half; region labels per vertex; a report.
//
// Complexity: O(P log P) for P feature points (Delaunay), then O(4^L F) for
// L subdivision levels. Allocations: through the context (the Delaunay
// working set, the coarse and final meshes, the report tables); names are
// pelt::name_string (in place).
#ifndef PELT_SKIN_BOTTOM_UP_HPP
#define PELT_SKIN_BOTTOM_UP_HPP

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/anatomy/feature_points.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"
#include "pelt/geometry/delaunay.hpp"
#include "pelt/geometry/subdivision.hpp"
#include "pelt/skin/mirror_stitch.hpp"
#include "pelt/skin/topology_rules.hpp"

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <cstdlib>
#include <string_view>

PELT_NAMESPACE_BEGIN

struct skin_options {
    int subdivision_levels = 2;
    /// Points closer than this to the mirror plane (meters x unit_scale^-1)
    /// count as on it; points further than this on the wrong side are an error.
    float midline_tolerance = 1e-5f;
    /// Projected points closer than this (in the plane) are merged.
    double duplicate_tolerance = 1e-7;
    /// Accept rules that name regions no point has (shared rule sets).
    bool allow_missing_rule_regions = false;
    float uv_margin = 0.01f;
    bool compute_normals = true;
};

struct skin_report {
    std::size_t feature_points = 0, projected_points = 0, duplicate_points = 0, unused_points = 0;
    vector<std::size_t> points_per_region;   ///< by region id (skin side, projected points)
    std::size_t delaunay_triangles = 0;      ///< kept by the triangulation (inside the outline, outside holes)
    std::size_t removed_as_hole = 0;         ///< removed by hole seeds
    vector<std::size_t> removed_per_rule;    ///< by recipe rule
    std::size_t half_vertices = 0, half_triangles = 0, midline_vertices = 0;
    std::size_t coarse_vertices = 0, coarse_triangles = 0;
    std::size_t vertices = 0, triangles = 0;
    topology_report topology;                ///< of the final mesh
    std::size_t boundary_loops = 0;
    std::ptrdiff_t euler_characteristic = 0;
    int genus = 0;                           ///< (2 - chi - boundary loops) / 2
    bool manifold = false, oriented = false;
    double seconds_points = 0, seconds_triangulate = 0, seconds_stitch = 0, seconds_subdivide = 0, seconds_uv = 0,
           seconds_total = 0;

    explicit skin_report(const context& ctx = default_context())
        : points_per_region(ctx.allocator_for<std::size_t>()), removed_per_rule(ctx.allocator_for<std::size_t>()) {}
};

struct skin_result {
    pelt::mesh mesh;                     ///< welded, subdivided skin: positions, normals, uvs, regions
    skin_report report;
    vector<name_string> region_names;    ///< mesh.regions index this (".L" regions get a ".R" twin)
    vector<skin_side> side;              ///< per vertex of `mesh`
    vector<glm::vec2> seam_uvs;          ///< per vertex: the mirrored chart's UV (differs on the midline)
    pelt::mesh half;                     ///< the lifted half skin before mirroring (preview, debugging)
    pelt::mesh coarse;                   ///< the stitched mesh before subdivision
    feature_set features;

    explicit skin_result(const context& ctx = default_context())
        : mesh(ctx), report(ctx), region_names(ctx.allocator_for<name_string>()), side(ctx.allocator_for<skin_side>()),
          seam_uvs(ctx.allocator_for<glm::vec2>()), half(ctx), coarse(ctx), features(ctx) {}

    /// The id of a region name in region_names, or no_region.
    region_id find_region(const char* name) const noexcept {
        for (std::size_t i = 0; i < region_names.size(); ++i)
            if (region_names[i] == name) return static_cast<region_id>(i);
        return no_region;
    }
};

namespace detail {

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

inline name_string mirrored_region_name(const name_string& n) {
    const std::size_t s = n.size();
    if (s >= 2 && n[s - 2] == '.' && (n[s - 1] == 'L' || n[s - 1] == 'R')) {
        name_string m(n.view().substr(0, s - 1));
        m.push_back(n[s - 1] == 'L' ? 'R' : 'L');
        return m;
    }
    return n;
}

}  // namespace detail

/// The whole bottom-up skin. See the file comment for the stages.
inline result<skin_result> build_skin(const anatomy& a, const skin_recipe& recipe, const skin_options& o = {},
                                      const context& ctx = default_context()) {
    using clock = std::chrono::steady_clock;
    const clock::time_point t_start = clock::now();
    PELT_TRY(validate(a));
    if (o.subdivision_levels < 0 || o.subdivision_levels > 6)
        return status::error(errc::invalid_argument, "subdivision_levels %d must be within 0..6", o.subdivision_levels);
    if (!(o.midline_tolerance >= 0.0f) || !std::isfinite(o.midline_tolerance) || !(o.duplicate_tolerance >= 0.0) ||
        !std::isfinite(o.duplicate_tolerance))
        return status::error(errc::invalid_argument, "skin tolerances must be finite and non-negative");
    skin_result res(ctx);
    skin_report& rep = res.report;
    const plane_frame fr = plane_frame::of(a.plane);

    // 1. Feature points.
    clock::time_point t0 = clock::now();
    PELT_TRY(generate_feature_points(res.features, a, recipe));
    const feature_set& fs = res.features;
    rep.feature_points = fs.points.size();
    auto gen_name = [&](std::uint32_t i) { return recipe.generators[fs.points[i].generator].name.c_str(); };
    vector<std::uint32_t> proj = ctx.make_vector<std::uint32_t>();  // feature index per projected point
    vector<std::uint32_t> local = ctx.make_vector<std::uint32_t>(fs.points.size(), 0xFFFFFFFFu);
    for (std::uint32_t i = 0; i < fs.points.size(); ++i) {
        const feature_point& p = fs.points[i];
        if (!(p.flags & feature_projected)) continue;
        if (!detail::finite3(p.position))
            return status::error(errc::invalid_argument, "feature point %u of generator '%s' is NaN or infinite", i, gen_name(i));
        const float d = fr.side_distance(p.position);
        if (d < -o.midline_tolerance)
            return status::error(errc::invalid_argument,
                                 "feature point %u of generator '%s' is %g units on the wrong side of the mirror plane: the "
                                 "half skin is built from the side the plane normal points to (mirror the generator or its parts)",
                                 i, gen_name(i), double(-d));
        local[i] = static_cast<std::uint32_t>(proj.size());
        proj.push_back(i);
    }
    rep.projected_points = proj.size();
    if (proj.size() < 3)
        return status::error(errc::degenerate_input, "only %zu projected feature points: a skin needs at least three", proj.size());
    rep.points_per_region.assign(fs.region_names.size(), 0);
    for (std::uint32_t i : proj) ++rep.points_per_region[fs.points[i].region];
    auto compiled = compiled_rules::compile(recipe.rules, fs.region_names, o.allow_missing_rule_regions, ctx);
    if (!compiled) return compiled.error();
    rep.seconds_points = detail::seconds_since(t0);

    // 2. Project and triangulate.
    t0 = clock::now();
    vector<glm::dvec2> pts = ctx.make_vector<glm::dvec2>(proj.size());
    for (std::size_t k = 0; k < proj.size(); ++k) pts[k] = fr.to_2d(fs.points[proj[k]].position);
    {
        // All on one line? Largest triangle from the two furthest points.
        std::size_t i0 = 0, i1 = 0;
        double best = -1.0;
        for (std::size_t k = 1; k < pts.size(); ++k) {
            const double d = glm::length(pts[k] - pts[0]);
            if (d > best) best = d, i1 = k;
        }
        const glm::dvec2 e = pts[i1] - pts[i0];
        double area = 0.0;
        for (const glm::dvec2& q : pts) area = std::max(area, std::fabs(e.x * (q.y - pts[i0].y) - e.y * (q.x - pts[i0].x)));
        if (!(best > 0.0) || area <= 1e-12 * best * best)
            return status::error(errc::degenerate_input,
                                 "the %zu projected feature points are all on one line (or one point) in the mirror plane",
                                 pts.size());
    }
    if (recipe.outline.empty())
        return status::error(errc::invalid_argument,
                             "skin recipe has no 'outline': list the generators whose chains form the half skin's boundary");
    vector<std::uint32_t> outline = ctx.make_vector<std::uint32_t>();  // local indices, in loop order
    for (const name_string& entry : recipe.outline) {
        // "name", "-name" (backwards) or "name[k]" (one point; k < 0 counts from the end).
        const bool rev = !entry.empty() && entry[0] == '-';
        std::string_view nm = rev ? entry.view().substr(1) : entry.view();
        bool single = false;
        long pick = 0;
        if (!nm.empty() && nm.back() == ']') {
            const std::size_t lb = nm.rfind('[');
            char* end = nullptr;
            const name_string num = lb == std::string_view::npos ? name_string() : name_string(nm.substr(lb + 1, nm.size() - lb - 2));
            pick = std::strtol(num.c_str(), &end, 10);
            if (lb == std::string_view::npos || num.empty() || !end || *end != '\0')
                return status::error(errc::invalid_argument, "skin recipe outline entry '%s': expected name[index]", entry.c_str());
            single = true;
            nm = nm.substr(0, lb);
        }
        std::size_t gi = recipe.generators.size();
        for (std::size_t g = 0; g < recipe.generators.size(); ++g)
            if (recipe.generators[g].name == nm) gi = g;
        if (gi == recipe.generators.size())
            return status::error(errc::invalid_argument, "skin recipe outline names generator '%.*s', which the recipe does not have",
                                 static_cast<int>(nm.size()), nm.data());
        std::uint32_t b = fs.generator_begin[gi], e = fs.generator_begin[gi + 1];
        if (single) {
            const long cnt = long(e - b);
            const long at = pick < 0 ? cnt + pick : pick;
            if (at < 0 || at >= cnt)
                return status::error(errc::invalid_argument, "skin recipe outline entry '%s': generator '%.*s' has %ld points",
                                     entry.c_str(), static_cast<int>(nm.size()), nm.data(), cnt);
            b = b + std::uint32_t(at);
            e = b + 1;
        }
        for (std::uint32_t k = 0; k < e - b; ++k) {
            const std::uint32_t fi = rev ? e - 1 - k : b + k;
            if (local[fi] == 0xFFFFFFFFu) continue;
            if (!outline.empty() && glm::length(pts[outline.back()] - pts[local[fi]]) <= o.duplicate_tolerance) continue;
            outline.push_back(local[fi]);
        }
    }
    while (outline.size() > 1 && glm::length(pts[outline.back()] - pts[outline.front()]) <= o.duplicate_tolerance) outline.pop_back();
    if (outline.size() < 3)
        return status::error(errc::degenerate_input, "the skin outline has %zu distinct points: at least three are needed", outline.size());
    vector<std::uint8_t> on_outline = ctx.make_vector<std::uint8_t>(proj.size(), 0);
    vector<std::uint32_t> cons = ctx.make_vector<std::uint32_t>();
    for (std::size_t k = 0; k < outline.size(); ++k) {
        if (on_outline[outline[k]])
            return status::error(errc::invalid_argument, "feature point %u of generator '%s' appears twice on the skin outline",
                                 proj[outline[k]], gen_name(proj[outline[k]]));
        on_outline[outline[k]] = 1;
        cons.push_back(outline[k]);
        cons.push_back(outline[(k + 1) % outline.size()]);
    }
    vector<glm::dvec2> seeds = ctx.make_vector<glm::dvec2>();
    for (std::size_t g = 0; g < recipe.generators.size(); ++g) {
        const feature_generator& gen = recipe.generators[g];
        if (!gen.closed || !gen.hole) continue;
        vector<std::uint32_t> ring = ctx.make_vector<std::uint32_t>();
        for (std::uint32_t fi = fs.generator_begin[g]; fi < fs.generator_begin[g + 1]; ++fi)
            if (local[fi] != 0xFFFFFFFFu) ring.push_back(local[fi]);
        if (ring.size() < 3) continue;
        glm::dvec2 c(0.0);
        for (std::size_t k = 0; k < ring.size(); ++k) {
            c += pts[ring[k]];
            cons.push_back(ring[k]);
            cons.push_back(ring[(k + 1) % ring.size()]);
        }
        seeds.push_back(c / double(ring.size()));
    }
    delaunay_options dopt;
    dopt.constraints = cons.data();
    dopt.constraint_count = cons.size() / 2;
    dopt.on_intersection = delaunay_options::intersection_policy::reject;
    dopt.hole_seeds = seeds.data();
    dopt.hole_seed_count = seeds.size();
    dopt.remove_outside_constraints = true;
    dopt.duplicate_tolerance = o.duplicate_tolerance;
    auto tri = delaunay_2d_with([&](std::size_t i) { return pts[i]; }, pts.size(), dopt, ctx);
    if (!tri) {
        // The triangulator's advice to split crossings does not apply here:
        // a split adds a vertex that is no feature point, which the lift back
        // to 3D cannot place. Say what the recipe can change instead.
        const status& e = tri.error();
        const char* advice = std::strstr(e.message(), "; remove one or set on_intersection = split");
        const int keep = advice ? static_cast<int>(advice - e.message()) : static_cast<int>(std::strlen(e.message()));
        return status::error(e.code(),
                             "half skin triangulation: %.*s; the outline and hole rings of the recipe cross in the "
                             "mirror plane (a short snout or large eye rings can make them meet): move or shrink the "
                             "generators named in the constraint's points (build_skin cannot split crossings: every "
                             "skin vertex must be a feature point)",
                             keep, e.message());
    }
    rep.duplicate_points = tri->duplicate_count;
    rep.removed_as_hole = tri->removed_as_hole;
    rep.delaunay_triangles = tri->triangles.size() / 3;
    if (!tri->steiner_points.empty())
        return status::error(errc::invalid_argument, "half skin triangulation added %zu Steiner points", tri->steiner_points.size());

    // 3. Topology rules, lift back.
    rep.removed_per_rule.assign(compiled->size(), 0);
    vector<std::uint32_t> kept = ctx.make_vector<std::uint32_t>();
    for (std::size_t t = 0; t + 2 < tri->triangles.size(); t += 3) {
        std::uint32_t id[3];
        region_id lab[3];
        for (int k = 0; k < 3; ++k) {
            id[k] = tri->triangles[t + k];
            if (id[k] >= pts.size())
                return status::error(errc::invalid_argument, "half skin triangulation returned an out-of-range point");
            lab[k] = fs.points[proj[id[k]]].region;
        }
        const int r = compiled->violated(lab);
        if (r >= 0) {
            ++rep.removed_per_rule[std::size_t(r)];
            continue;
        }
        kept.insert(kept.end(), id, id + 3);
    }
    if (kept.empty()) return status::error(errc::degenerate_input, "no triangle of the half skin is left after the topology rules");
    vector<std::uint32_t> vmap = ctx.make_vector<std::uint32_t>(pts.size(), 0xFFFFFFFFu);
    mesh& half = res.half;
    for (std::uint32_t& v : kept) {
        if (vmap[v] == 0xFFFFFFFFu) {
            vmap[v] = static_cast<std::uint32_t>(half.positions.size());
            half.positions.push_back(fs.points[proj[v]].position);
            half.regions.push_back(fs.points[proj[v]].region);
        }
        v = vmap[v];
    }
    half.indices = std::move(kept);
    rep.unused_points = pts.size() - half.positions.size();
    rep.half_vertices = half.positions.size();
    rep.half_triangles = half.indices.size() / 3;
    rep.seconds_triangulate = detail::seconds_since(t0);

    // 4. Mirror and stitch.
    t0 = clock::now();
    boundary_loops half_loops(ctx);
    auto htopo = analyze_topology(view_of(half), &half_loops, ctx);
    if (!htopo) return htopo.error();
    if (!htopo->manifold())
        return status::error(errc::degenerate_input,
                             "the half skin is not manifold after the topology rules (%zu non-manifold vertices, %zu edges): "
                             "a rule removed triangles that pinch the surface; add feature points or relax the rule",
                             htopo->nonmanifold_vertices, htopo->nonmanifold_edges);
    vector<std::uint8_t> boundary = ctx.make_vector<std::uint8_t>(half.positions.size(), 0);
    for (std::uint32_t v : half_loops.vertices) boundary[v] = 1;
    vector<std::uint32_t> feature_of = ctx.make_vector<std::uint32_t>(half.positions.size(), 0u);
    for (std::size_t k = 0; k < pts.size(); ++k)
        if (vmap[k] != 0xFFFFFFFFu) feature_of[vmap[k]] = proj[k];
    vector<std::uint8_t> shared = ctx.make_vector<std::uint8_t>(half.positions.size(), 0);
    for (std::size_t v = 0; v < half.positions.size(); ++v) {
        const std::uint32_t fi = feature_of[v];
        const bool near = std::fabs(fr.side_distance(half.positions[v])) <= o.midline_tolerance;
        const bool mid = (fs.points[fi].flags & feature_midline) || near;
        if (mid && !boundary[v])
            return status::error(errc::invalid_argument,
                                 "feature point %u of generator '%s' lies on the mirror plane inside the skin outline: move it "
                                 "off the plane or put its generator on the outline",
                                 fi, gen_name(fi));
        if (!mid && near)
            return status::error(errc::invalid_argument, "feature point %u of generator '%s' is on the mirror plane", fi, gen_name(fi));
        shared[v] = mid ? 1 : 0;
        if (mid) ++rep.midline_vertices;
    }
    // An edge between two midline vertices must be an outline edge, else the
    // two halves would both own it (a triangle spanning the head's width).
    for (std::size_t t = 0; t < half.indices.size(); t += 3)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t p = half.indices[t + std::size_t(k)], q = half.indices[t + std::size_t((k + 1) % 3)];
            if (!shared[p] || !shared[q]) continue;
            bool on_boundary = false;
            for (std::size_t l = 0; l < half_loops.size() && !on_boundary; ++l) {
                const std::uint32_t* lp = half_loops.loop(l);
                const std::size_t ls = half_loops.loop_size(l);
                for (std::size_t j = 0; j < ls; ++j)
                    if ((lp[j] == p && lp[(j + 1) % ls] == q) || (lp[j] == q && lp[(j + 1) % ls] == p)) on_boundary = true;
            }
            if (!on_boundary)
                return status::error(errc::degenerate_input,
                                     "the half skin joins midline points %u ('%s') and %u ('%s') across its inside: add feature "
                                     "points off the plane between them",
                                     feature_of[p], gen_name(feature_of[p]), feature_of[q], gen_name(feature_of[q]));
        }
    // Region names: every ".L" region gets its ".R" twin for the mirrored half.
    res.region_names.assign(fs.region_names.begin(), fs.region_names.end());
    vector<region_id> mirror_region = ctx.make_vector<region_id>(fs.region_names.size(), no_region);
    for (std::size_t r = 0; r < fs.region_names.size(); ++r) {
        const name_string m = detail::mirrored_region_name(fs.region_names[r]);
        region_id id = no_region;
        for (std::size_t j = 0; j < res.region_names.size(); ++j)
            if (res.region_names[j] == m) id = static_cast<region_id>(j);
        if (id == no_region) {
            res.region_names.push_back(m);
            id = static_cast<region_id>(res.region_names.size() - 1);
        }
        mirror_region[r] = id;
    }
    vector<skin_side> coarse_side = ctx.make_vector<skin_side>();
    PELT_TRY(mirror_and_stitch(res.coarse, coarse_side, half, shared.data(), fr, mirror_region, ctx));
    rep.coarse_vertices = res.coarse.positions.size();
    rep.coarse_triangles = res.coarse.indices.size() / 3;
    auto ctopo = analyze_topology(view_of(res.coarse), nullptr, ctx);
    if (!ctopo) return ctopo.error();
    if (!ctopo->manifold() || !ctopo->oriented())
        return status::error(errc::degenerate_input,
                             "the stitched skin is not a manifold, oriented surface (%zu non-manifold edges, %zu non-manifold "
                             "vertices, %zu misoriented edges): check the outline's midline points",
                             ctopo->nonmanifold_edges, ctopo->nonmanifold_vertices, ctopo->misoriented_edges);
    rep.seconds_stitch = detail::seconds_since(t0);

    // 5. Loop subdivision; the midline stays on the plane.
    t0 = clock::now();
    auto sub = loop_subdivider::build(res.coarse, o.subdivision_levels, {}, ctx);
    if (!sub) return sub.error();
    mesh& m = res.mesh;
    m.positions.resize(sub->vertex_count());
    PELT_TRY(sub->evaluate(m.positions.data(), res.coarse.positions.data()));
    m.indices = sub->indices();
    vector<region_id> reg(res.coarse.regions.begin(), res.coarse.regions.end(), ctx.allocator_for<region_id>());
    vector<skin_side> sd(coarse_side.begin(), coarse_side.end(), ctx.allocator_for<skin_side>());
    for (int l = 0; l < o.subdivision_levels; ++l) {
        const std::size_t nv = sub->vertex_count_at(l + 1);
        vector<region_id> nreg = ctx.make_vector<region_id>(nv, no_region);
        vector<skin_side> nsd = ctx.make_vector<skin_side>(nv, skin_side::midline);
        for (std::size_t v = 0; v < nv; ++v) {
            std::uint32_t pa = 0, pb = 0;
            sub->parents(l, v, pa, pb);
            nreg[v] = reg[pa] == reg[pb] ? reg[pa] : std::min(reg[pa], reg[pb]);
            nsd[v] = sd[pa] == skin_side::midline ? sd[pb] : sd[pa];
        }
        reg = std::move(nreg);
        sd = std::move(nsd);
    }
    m.regions = std::move(reg);
    res.side = std::move(sd);
    for (std::size_t v = 0; v < m.positions.size(); ++v)
        if (res.side[v] == skin_side::midline) m.positions[v] = fr.snap(m.positions[v]);
    rep.seconds_subdivide = detail::seconds_since(t0);

    // UVs, normals, report.
    t0 = clock::now();
    const skin_uv_layout layout = fit_uv_layout(m.positions, fr, o.uv_margin);
    compute_skin_uvs(m, res.seam_uvs, res.side, fr, layout);
    if (o.compute_normals) PELT_TRY(compute_vertex_normals(m, ctx));
    rep.seconds_uv = detail::seconds_since(t0);
    boundary_loops floops(ctx);
    auto ftopo = analyze_topology(view_of(m), &floops, ctx);
    if (!ftopo) return ftopo.error();
    // An opening's loop carries one region: the one most of its vertices
    // have (the mouth loop passes through two midline profile points).
    for (std::size_t l = 0; l < floops.size(); ++l) {
        vector<std::size_t> count = ctx.make_vector<std::size_t>(res.region_names.size(), 0);
        for (std::size_t k = 0; k < floops.loop_size(l); ++k)
            if (m.regions[floops.loop(l)[k]] < count.size()) ++count[m.regions[floops.loop(l)[k]]];
        const std::size_t best = std::size_t(std::max_element(count.begin(), count.end()) - count.begin());
        for (std::size_t k = 0; k < floops.loop_size(l); ++k) m.regions[floops.loop(l)[k]] = static_cast<region_id>(best);
    }
    rep.topology = *ftopo;
    rep.vertices = m.positions.size();
    rep.triangles = m.indices.size() / 3;
    rep.boundary_loops = ftopo->boundary_loop_count;
    rep.euler_characteristic = ftopo->euler_characteristic;
    rep.genus = int((2 - rep.euler_characteristic - std::ptrdiff_t(rep.boundary_loops)) / 2);
    rep.manifold = ftopo->manifold();
    rep.oriented = ftopo->oriented();
    rep.seconds_total = detail::seconds_since(t_start);
    return res;
}

/// Boundary loops of a skin whose vertices all carry `region` (e.g. the
/// mouth opening for the lips). Loops are as analyze_topology gives them.
inline status find_region_loops(boundary_loops& out, const mesh& skin, region_id region, const context& ctx = default_context()) {
    boundary_loops all(ctx);
    auto t = analyze_topology(view_of(skin), &all, ctx);
    if (!t) return t.error();
    if (skin.regions.size() != skin.positions.size())
        return status::error(errc::invalid_argument, "the skin has no region per vertex");
    out.vertices.clear();
    out.offsets.assign(1, 0);
    for (std::size_t l = 0; l < all.size(); ++l) {
        std::size_t hits = 0;
        for (std::size_t k = 0; k < all.loop_size(l); ++k) hits += skin.regions[all.loop(l)[k]] == region;
        if (hits * 2 <= all.loop_size(l)) continue;  // a loop mostly of this region
        out.vertices.insert(out.vertices.end(), all.loop(l), all.loop(l) + all.loop_size(l));
        out.offsets.push_back(out.vertices.size());
    }
    return status::success();
}

PELT_NAMESPACE_END

#endif  // PELT_SKIN_BOTTOM_UP_HPP
