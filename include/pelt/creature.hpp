// pelt/creature.hpp - one call grows a creature: grow_creature() composes the
// bottom-up skin, the warm-towel fit (with its accept / fall-back rule),
// the lips, the shell fur and the wrinkle runtime.
//
// Technique: the pipeline of "Anatomy-guided bottom-up creature skinning"
// (Navarro Newball, Herrera Botero, Loaiza Buitrago) - feature points,
// Delaunay, topology rules, mirror, subdivision, warm towel, lips, shell fur -
// followed by the real-time wrinkles of Wu, Kalra, Moccozet,
// Magnenat-Thalmann, "Simulating wrinkles and skin aging" (1999): furrows
// bound to FACS action units, embossed into the skin's color map.
//
// The whole built-in path is
//
//     auto a = pelt::make_builtin_creature(params, ctx);
//     auto c = pelt::grow_creature(*a, pelt::builtin_creature_recipe(params, ctx),
//                                  pelt::builtin_creature_options(params), ctx);
//
// and every stage is also a function of its own (grow_creature_skin,
// fit_creature_skin, grow_creature_lips, grow_creature_fur,
// grow_creature_wrinkles) that reads and writes a `creature`, so an engine
// can run, time or replace one stage. A stage that fails leaves the
// creature's earlier stages as they were and returns a status whose message
// starts with the stage's name.
//
// The fit rule (fit_rule): the warm towel reports penetrating vertices,
// self-intersections, anatomy points left outside the skin, and vertices
// still moving when its iteration cap ran out. By default a fit with any of
// these is rejected and the subdivided bottom-up skin is kept (the report
// says why: creature_report::fit and fit_message). `strict` makes a rejected
// fit an error instead; `allow_defects` keeps a fit that penetrates or
// intersects itself (the report still counts the defects). A fit stopped by
// the iteration cap is an error under either flag: the threshold was not
// reached and the caller asked not to fall back.
//
// Layer: above skin, fur, wrinkles and tissue, below io: it never writes
// files. Allocates: every stage's results through the context (the region
// names are pelt::name_string, held in place). The context's
// allocator and job system must outlive the creature (its wrinkle runtime
// keeps them). Deterministic for a seed, with or without a job system.
#ifndef PELT_CREATURE_HPP
#define PELT_CREATURE_HPP

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/anatomy/builtin_creature.hpp"
#include "pelt/anatomy/feature_points.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"
#include "pelt/fur/fins.hpp"
#include "pelt/fur/opacity.hpp"
#include "pelt/fur/regions.hpp"
#include "pelt/fur/shells.hpp"
#include "pelt/geometry/uv_raster.hpp"
#include "pelt/skin/bottom_up.hpp"
#include "pelt/skin/eyes.hpp"
#include "pelt/skin/lips.hpp"
#include "pelt/skin/mouth.hpp"
#include "pelt/skin/skin_color.hpp"
#include "pelt/skin/warm_towel.hpp"
#include "pelt/wrinkles/face_furrows.hpp"
#include "pelt/wrinkles/runtime.hpp"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>

PELT_NAMESPACE_BEGIN

/// Stages in enum order; grow_creature runs face right after lips.
enum class creature_stage : std::uint8_t { skin = 0, fit, lips, fur, wrinkles, face };
constexpr std::size_t creature_stage_count = 6;

constexpr const char* creature_stage_name(creature_stage s) noexcept {
    switch (s) {
        case creature_stage::skin: return "skin";
        case creature_stage::fit: return "warm towel";
        case creature_stage::lips: return "lips";
        case creature_stage::fur: return "fur";
        case creature_stage::wrinkles: return "wrinkles";
        case creature_stage::face: return "eyes and mouth";
    }
    return "unknown";
}

struct creature;

/// Whether a warm-towel fit is used (see the file comment).
struct fit_rule {
    bool enabled = true;         ///< false: no fit, the bottom-up skin is the creature's skin
    bool strict = false;         ///< a rejected fit is an error instead of falling back to the bottom-up skin
    bool allow_defects = false;  ///< keep a fit that penetrates the anatomy or intersects itself
};

enum class fit_verdict : std::uint8_t {
    not_run,                ///< fit_rule::enabled was false
    accepted,               ///< no defects, every moving vertex reached its threshold
    accepted_with_defects,  ///< kept because of fit_rule::allow_defects (see the towel report's counts)
    rejected_defects,       ///< penetrations, self-intersections or uncontained points: bottom-up skin kept
    rejected_iteration_cap, ///< vertices still moving at the iteration cap: bottom-up skin kept
};

constexpr const char* fit_verdict_name(fit_verdict v) noexcept {
    switch (v) {
        case fit_verdict::not_run: return "not run";
        case fit_verdict::accepted: return "accepted";
        case fit_verdict::accepted_with_defects: return "accepted with defects";
        case fit_verdict::rejected_defects: return "rejected (defects)";
        case fit_verdict::rejected_iteration_cap: return "rejected (iteration cap)";
    }
    return "unknown";
}

struct creature_options {
    skin_options skin;
    warm_towel_options towel;  ///< step and threshold in anatomy units
    fit_rule fit;
    bool lips = true;
    lips_options lips_shape;
    bool fur = true;
    /// Shell fur; `length` is in meters (divided by the anatomy's unit_scale).
    /// length_scale is set by the fur stage (0 on bare regions).
    shell_options shells;
    /// Region name prefixes that grow no fur (null: eye, lip, nose, nostril, mouth).
    const char* const* bare_prefixes = nullptr;
    std::size_t bare_prefix_count = 0;
    /// The strand map (bare_regions are set by the fur stage).
    fur_texture_options fur_textures;
    /// Fur by region (length, tint, mask) fading out toward the eye and mouth
    /// rims; rim_bare and rim_ramp are in meters (divided by unit_scale).
    fur_layout_options fur_layout;
    bool fins = true;  ///< fins on the skin's edges (written visible by pelt-creature)
    fin_options fin;
    fin_texture_options fin_texture;
    /// Eyeballs in the eye openings, the closed mouth's cavity, teeth and tongue.
    bool face = true;
    eye_options eyes;
    mouth_options mouth;
    bool wrinkles = true;
    face_wrinkle_options wrinkle;
    /// The base colour under the wrinkles, by region (its raster size follows wrinkle.texture_size).
    skin_color_options skin_color;
    /// Called before (finished false) and after (finished true) every stage
    /// grow_creature runs; not called for stages switched off or on failure.
    void (*on_stage)(void* user, creature_stage stage, bool finished, const creature& c) = nullptr;
    void* on_stage_user = nullptr;

    creature_options() {
        shells.layers = 16;
        shells.length = 0.012f;
        shells.comb_direction = glm::vec3(0.0f, -0.6f, -1.0f);
        shells.comb_strength = 0.7f;
        shells.gravity_strength = 0.15f;
        fur_textures.strands.width = fur_textures.strands.height = 512;
        fur_textures.layer_textures = false;  // one strand map; each shell cuts it at its threshold
        fur_textures.strands.base_height = 0.06f;  // opaque underfur below the second shell
        fur_textures.mask_padding = 8;             // strands continue past the charts' edges (mipmaps)
        fur_layout.rim_bare = 0.0012f;
        fur_layout.rim_ramp = 0.004f;
        fin.min_length_fraction = 0.2f;
        skin_color.raster.padding = 8;
    }
};

/// Options for the built-in creature: the towel's step and threshold follow
/// its size (a small head has narrower gaps); everything else the defaults.
inline creature_options builtin_creature_options(const creature_params& p) {
    creature_options o;
    o.towel.step = 0.002f * p.size;
    o.towel.threshold = 0.004f * p.size;
    o.fur_textures.strands.seed = p.seed;
    o.wrinkle.seed = p.seed;
    o.eyes.seed = p.seed;
    o.fin.seed = o.fin_texture.seed = p.seed;
    return o;
}

struct creature_report {
    skin_report skin;
    warm_towel_report towel;  ///< of the fit, also when it was rejected
    fit_verdict fit = fit_verdict::not_run;
    char fit_message[320] = {};  ///< why a fit was rejected or kept with defects; empty when accepted
    bool mouth_found = false;
    std::size_t mouth_loop_vertices = 0, lip_spheres = 0, lip_clamped_rings = 0;
    std::size_t fur_layers = 0, fins = 0;
    bool eyes_found = false;
    std::size_t furrows = 0, furrows_dropped = 0;
    bool ran[creature_stage_count] = {};
    double seconds[creature_stage_count] = {};
    double total_seconds = 0.0;

    explicit creature_report(const context& ctx = default_context()) : skin(ctx), towel(ctx) {}
    double stage_seconds(creature_stage s) const noexcept { return seconds[std::size_t(s)]; }
};

/// Everything grow_creature makes. The skin carries positions, normals,
/// UVs and one region label per vertex (region_names index them).
struct creature {
    mesh skin;
    vector<name_string> region_names;
    bool has_lips = false;
    lips_result lips;  ///< lips.tube is the lip mesh
    bool has_fur = false;
    shell_set shells;
    fur_textures fur;
    bool has_wrinkles = false;
    fin_set fins;               ///< empty when creature_options::fins is off
    image_rgba8 fin_texture;
    bool has_eyes = false;
    eye_part eye_l, eye_r;      ///< rigid balls: eye_part::ball is the pivot
    image_rgba8 eye_texture;
    bool has_mouth = false;
    mesh mouth_cavity, teeth, tongue;
    face_furrow_layout furrows;
    wrinkle_runtime wrinkles;  ///< set action units and age, update(), read color()
    creature_report report;

    explicit creature(const context& ctx = default_context())
        : skin(ctx), region_names(ctx.allocator_for<name_string>()), lips(ctx), shells(ctx), fur(ctx), fins(ctx),
          fin_texture(ctx), eye_l(ctx), eye_r(ctx), eye_texture(ctx), mouth_cavity(ctx), teeth(ctx), tongue(ctx),
          furrows(ctx), wrinkles(ctx), report(ctx) {}

    region_id find_region(const char* name) const noexcept {
        return find_region_name(region_names.data(), region_names.size(), name);
    }
};

namespace detail {

inline status creature_stage_error(creature_stage s, status e) noexcept {
    char prefix[32];
    std::snprintf(prefix, sizeof(prefix), "%s: ", creature_stage_name(s));
    return e.prepend(prefix);
}

}  // namespace detail

/// Stage 1: the bottom-up skin (feature points, Delaunay, topology rules,
/// lift, mirror, subdivision, UVs).
inline status grow_creature_skin(creature& c, const anatomy& a, const skin_recipe& recipe, const creature_options& o,
                                 const context& ctx = default_context()) {
    auto s = build_skin(a, recipe, o.skin, ctx);
    if (!s) return detail::creature_stage_error(creature_stage::skin, s.error());
    c.skin = std::move(s->mesh);
    c.region_names = std::move(s->region_names);
    c.report.skin = std::move(s->report);
    return status::success();
}

/// Stage 2: the warm-towel fit and its accept / fall-back rule.
inline status fit_creature_skin(creature& c, const anatomy& a, const creature_options& o,
                                const context& ctx = default_context()) {
    creature_report& rep = c.report;
    rep.fit_message[0] = '\0';
    if (!o.fit.enabled) {
        rep.fit = fit_verdict::not_run;
        return status::success();
    }
    mesh fitted = c.skin;
    auto r = warm_towel_fit(fitted, a, o.towel, ctx);
    if (!r) return detail::creature_stage_error(creature_stage::fit, r.error());
    rep.towel = std::move(*r);
    const warm_towel_report& t = rep.towel;
    const double unit = a.unit_scale;
    if (t.iteration_cap > 0 && (o.fit.strict || o.fit.allow_defects))
        return status::error(errc::not_converged,
                             "warm towel: %zu skin vertices were still farther than the threshold %g m from the anatomy "
                             "after %d iterations (max distance %.4f m); raise the threshold or the iteration cap, or "
                             "lower the step",
                             t.iteration_cap, double(o.towel.threshold) * unit, o.towel.max_iterations,
                             double(t.max_distance) * unit);
    const bool defects = t.penetrations > 0 || t.self_intersections > 0 || t.uncontained_points > 0;
    if (defects) {
        char what[200];
        std::snprintf(what, sizeof(what),
                      "the fitted skin has %zu penetrating vertices, %zu self-intersections and %zu anatomy points "
                      "outside it",
                      t.penetrations, t.self_intersections, t.uncontained_points);
        if (o.fit.allow_defects) {
            rep.fit = fit_verdict::accepted_with_defects;
            std::snprintf(rep.fit_message, sizeof(rep.fit_message), "%s", what);
        } else if (o.fit.strict) {
            return status::error(errc::not_converged, "warm towel: %s (fit_rule::allow_defects keeps it anyway)", what);
        } else {
            rep.fit = fit_verdict::rejected_defects;
            std::snprintf(rep.fit_message, sizeof(rep.fit_message), "%s", what);
        }
    } else if (t.iteration_cap > 0) {
        rep.fit = fit_verdict::rejected_iteration_cap;
        std::snprintf(rep.fit_message, sizeof(rep.fit_message),
                      "%zu skin vertices were still farther than the threshold %g m from the anatomy after %d "
                      "iterations",
                      t.iteration_cap, double(o.towel.threshold) * unit, o.towel.max_iterations);
    } else {
        rep.fit = fit_verdict::accepted;
    }
    if (rep.fit == fit_verdict::accepted || rep.fit == fit_verdict::accepted_with_defects) c.skin = std::move(fitted);
    return status::success();
}

/// Stage 3: lips along the mouth opening (the boundary loop mostly labelled
/// "mouth"; the one with the most such vertices when there are several). A
/// skin without one grows no lips (report.mouth_found is false).
inline status grow_creature_lips(creature& c, const creature_options& o, const context& ctx = default_context()) {
    c.has_lips = false;
    c.report.mouth_found = false;
    const region_id mouth = c.find_region("mouth");
    if (mouth == no_region || c.skin.regions.size() != c.skin.vertex_count()) return status::success();
    boundary_loops loops(ctx);
    status s = find_region_loops(loops, c.skin, mouth, ctx);
    if (!s.ok()) return detail::creature_stage_error(creature_stage::lips, s);
    std::size_t best = loops.size(), best_count = 0;
    for (std::size_t l = 0; l < loops.size(); ++l) {
        std::size_t in_mouth = 0;
        for (std::size_t k = 0; k < loops.loop_size(l); ++k) in_mouth += c.skin.regions[loops.loop(l)[k]] == mouth;
        if (in_mouth > best_count) {
            best = l;
            best_count = in_mouth;
        }
    }
    if (best == loops.size()) return status::success();
    auto lr = grow_lips(c.skin, loops.loop(best), loops.loop_size(best), o.lips_shape, ctx);
    if (!lr) return detail::creature_stage_error(creature_stage::lips, lr.error());
    c.lips = std::move(*lr);
    c.has_lips = true;
    c.report.mouth_found = true;
    c.report.mouth_loop_vertices = loops.loop_size(best);
    c.report.lip_spheres = c.lips.spheres.size();
    c.report.lip_clamped_rings = c.lips.clamped_rings;
    return status::success();
}

/// Stage 4: shell fur and its strand map. Length, colour and mask follow the
/// regions (fur_layout: a dark velvet nose, short muzzle fur, long neck fur)
/// and fade out toward the eye and mouth rims (the openings named by
/// bare_prefixes when given); an opaque underfur closes the roots; fins.
/// `unit_scale` is the anatomy's (meters per unit).
inline status grow_creature_fur(creature& c, const creature_options& o, float unit_scale = 1.0f,
                                const context& ctx = default_context()) {
    c.has_fur = false;
    auto fail = [](const status& e) { return detail::creature_stage_error(creature_stage::fur, e); };
    if (!(unit_scale > 0.0f) || !std::isfinite(unit_scale))
        return fail(status::error(errc::invalid_argument, "unit_scale %g must be positive and finite", double(unit_scale)));
    if (c.skin.uvs.size() != c.skin.vertex_count())
        return fail(status::error(errc::invalid_mesh, "the skin has no texture coordinates"));
    if (c.skin.normals.size() != c.skin.vertex_count()) {
        status s = compute_vertex_normals(c.skin, ctx);
        if (!s.ok()) return fail(s);
    }
    shell_options so = o.shells;
    so.length = o.shells.length / unit_scale;
    fur_texture_options to = o.fur_textures;
    const bool labelled = c.skin.regions.size() == c.skin.vertex_count();
    fur_layout layout(ctx);
    if (labelled) {
        fur_layout_options lo = o.fur_layout;
        lo.rim_bare = o.fur_layout.rim_bare / unit_scale;
        lo.rim_ramp = o.fur_layout.rim_ramp / unit_scale;
        if (o.bare_prefixes) {
            lo.opening_prefixes = o.bare_prefixes;
            lo.opening_prefix_count = o.bare_prefix_count;
        }
        auto l = layout_fur(c.skin, c.region_names.data(), c.region_names.size(), lo, ctx);
        if (!l) return fail(l.error());
        layout = std::move(*l);
        so.length_scale = layout.length_scale.data();
        to.vertex_mask = layout.mask.data();
    }
    auto shells = build_shells(c.skin, so, ctx);
    if (!shells) return fail(shells.error());
    auto tex = make_fur_textures(c.skin, shells->layers, to, ctx);
    if (!tex) return fail(tex.error());
    if (labelled) {
        uv_raster_options ro;
        ro.width = tex->strand_map.width;
        ro.height = tex->strand_map.height;
        ro.padding = to.mask_padding;
        ro.background = glm::vec3(1.0f);
        image_rgba8 tint(ctx);
        status s = rasterize_vertex_colors(tint, view_of(c.skin), layout.tint.data(), ro, ctx);
        if (s.ok()) s = tint_rgb(tex->strand_map, tint);
        if (!s.ok()) return fail(s);
    }
    c.fins = fin_set(ctx);
    c.fin_texture = image_rgba8(ctx);
    if (o.fins) {
        auto fins = build_fins(c.skin, *shells, o.fin, ctx);
        if (!fins) return fail(fins.error());
        auto ft = make_fin_texture(o.fin_texture, ctx);
        if (!ft) return fail(ft.error());
        c.fins = std::move(*fins);
        c.fin_texture = std::move(*ft);
    }
    c.shells = std::move(*shells);
    c.fur = std::move(*tex);
    c.has_fur = true;
    c.report.fur_layers = c.shells.layer_count();
    c.report.fins = c.fins.fin_count();
    return status::success();
}

namespace detail {
// The boundary loop mostly labelled `region` whose centroid is nearest `near` (none: loops.size()).
inline std::size_t creature_loop_near(const boundary_loops& loops, const mesh& skin, const glm::vec3& near) {
    std::size_t best = loops.size();
    float best_d = 3.4e38f;
    for (std::size_t l = 0; l < loops.size(); ++l) {
        glm::vec3 centre(0.0f);
        for (std::size_t k = 0; k < loops.loop_size(l); ++k) centre += skin.positions[loops.loop(l)[k]];
        centre /= float(loops.loop_size(l));
        const float d = glm::length(centre - near);
        if (d < best_d) {
            best_d = d;
            best = l;
        }
    }
    return best;
}
}  // namespace detail

/// Stage 3b (after the lips): an eyeball in each eye opening (anatomy parts
/// with spheres in regions eye.L / eye.R, sized to the opening's rim), the
/// cavity behind the mouth opening, and the teeth and tongue of the anatomy.
/// A creature without eye parts or a mouth opening gets none of that part.
inline status grow_creature_face(creature& c, const anatomy& a, const creature_options& o,
                                 const context& ctx = default_context()) {
    auto fail = [](const status& e) { return detail::creature_stage_error(creature_stage::face, e); };
    c.has_eyes = c.has_mouth = false;
    c.report.eyes_found = false;
    const bool labelled = c.skin.regions.size() == c.skin.vertex_count();
    const char* sides[2] = {"eye.L", "eye.R"};
    eye_part* balls[2] = {&c.eye_l, &c.eye_r};
    int grown = 0;
    for (int k = 0; k < 2; ++k) {
        const anatomy_part* part = nullptr;
        for (const anatomy_part& p : a.parts)
            if (std::strcmp(p.region.c_str(), sides[k]) == 0 && !p.spheres.empty() && !part) part = &p;
        if (!part) continue;
        vector<glm::vec3> rim = ctx.make_vector<glm::vec3>();
        const region_id id = c.find_region(sides[k]);
        if (labelled && id != no_region) {
            boundary_loops loops(ctx);
            status s = find_region_loops(loops, c.skin, id, ctx);
            if (!s.ok()) return fail(s);
            const std::size_t l = detail::creature_loop_near(loops, c.skin, part->spheres[0].center);
            if (l < loops.size())
                for (std::size_t i = 0; i < loops.loop_size(l); ++i) rim.push_back(c.skin.positions[loops.loop(l)[i]]);
        }
        auto e = make_eye(part->spheres[0], rim.data(), rim.size(), o.eyes, ctx);
        if (!e) return fail(e.error());
        *balls[k] = std::move(*e);
        ++grown;
    }
    if (grown == 2) {
        status s = make_eye_texture(c.eye_texture, o.eyes, ctx);
        if (!s.ok()) return fail(s);
        c.has_eyes = c.report.eyes_found = true;
    }
    const region_id mouth = c.find_region("mouth");
    if (!labelled || mouth == no_region) return status::success();
    boundary_loops loops(ctx);
    status s = find_region_loops(loops, c.skin, mouth, ctx);
    if (!s.ok()) return fail(s);
    std::size_t best = loops.size(), best_count = 0;
    for (std::size_t l = 0; l < loops.size(); ++l) {
        std::size_t in_mouth = 0;
        for (std::size_t k = 0; k < loops.loop_size(l); ++k) in_mouth += c.skin.regions[loops.loop(l)[k]] == mouth;
        if (in_mouth > best_count) {
            best = l;
            best_count = in_mouth;
        }
    }
    if (best == loops.size()) return status::success();
    auto cav = make_mouth_cavity(c.skin, loops.loop(best), loops.loop_size(best), o.mouth, ctx);
    if (!cav) return fail(cav.error());
    auto teeth = anatomy_parts_mesh(a, "teeth", ctx);
    if (!teeth) return fail(teeth.error());
    auto tongue = anatomy_parts_mesh(a, "tongue", ctx);
    if (!tongue) return fail(tongue.error());
    c.mouth_cavity = std::move(*cav);
    c.teeth = std::move(*teeth);
    c.tongue = std::move(*tongue);
    c.has_mouth = true;
    return status::success();
}

/// Stage 5: the furrow layout and the wrinkle runtime (neutral, not aged).
/// A skin without UVs or without both eye regions gets none (has_wrinkles
/// false, not an error).
inline status grow_creature_wrinkles(creature& c, const creature_options& o, const context& ctx = default_context()) {
    c.has_wrinkles = false;
    c.report.furrows = c.report.furrows_dropped = 0;
    if (c.skin.uvs.size() != c.skin.vertex_count()) return status::success();
    face_furrow_layout layout(ctx);
    status s = layout_face_furrows_from_regions(layout, c.skin, c.region_names.data(), c.region_names.size());
    if (!s.ok()) return detail::creature_stage_error(creature_stage::wrinkles, s);
    if (layout.furrows.empty()) return status::success();
    // The base colour by region, for the emboss to act on.
    image_rgba8 base(ctx);
    skin_color_options co = o.skin_color;
    co.raster.width = co.raster.height = o.wrinkle.texture_size;
    s = paint_skin_base_color(base, c.skin, c.region_names.data(), c.region_names.size(), co, ctx);
    if (!s.ok()) return detail::creature_stage_error(creature_stage::wrinkles, s);
    face_wrinkle_options wo = o.wrinkle;
    wo.base_color = &base;
    auto rt = make_face_wrinkle_runtime(layout, c.skin, wo, ctx);
    if (!rt) return detail::creature_stage_error(creature_stage::wrinkles, rt.error());
    c.furrows = std::move(layout);
    c.wrinkles = std::move(*rt);
    c.has_wrinkles = true;
    c.report.furrows = c.furrows.kept_count();
    c.report.furrows_dropped = c.furrows.dropped;
    return status::success();
}

/// The whole pipeline (see the file comment).
inline result<creature> grow_creature(const anatomy& a, const skin_recipe& recipe, const creature_options& o = {},
                                      const context& ctx = default_context()) {
    using clock = std::chrono::steady_clock;
    const clock::time_point t_all = clock::now();
    creature c(ctx);
    auto run = [&](creature_stage st, auto&& body) -> status {
        if (o.on_stage) o.on_stage(o.on_stage_user, st, false, c);
        const clock::time_point t0 = clock::now();
        status s = body();
        c.report.seconds[std::size_t(st)] = std::chrono::duration<double>(clock::now() - t0).count();
        if (!s.ok()) return s;
        c.report.ran[std::size_t(st)] = true;
        if (o.on_stage) o.on_stage(o.on_stage_user, st, true, c);
        return status::success();
    };
    PELT_TRY(run(creature_stage::skin, [&] { return grow_creature_skin(c, a, recipe, o, ctx); }));
    if (o.fit.enabled) PELT_TRY(run(creature_stage::fit, [&] { return fit_creature_skin(c, a, o, ctx); }));
    if (o.lips) PELT_TRY(run(creature_stage::lips, [&] { return grow_creature_lips(c, o, ctx); }));
    if (o.face) PELT_TRY(run(creature_stage::face, [&] { return grow_creature_face(c, a, o, ctx); }));
    if (o.fur) PELT_TRY(run(creature_stage::fur, [&] { return grow_creature_fur(c, o, a.unit_scale, ctx); }));
    if (o.wrinkles) PELT_TRY(run(creature_stage::wrinkles, [&] { return grow_creature_wrinkles(c, o, ctx); }));
    c.report.total_seconds = std::chrono::duration<double>(clock::now() - t_all).count();
    return c;
}

/// FNV-1a over the skin's positions and indices: a quick identity for tests
/// and reports (the same creature gives the same hash on the same machine).
inline std::uint64_t creature_skin_hash(const mesh& skin) noexcept {
    std::uint64_t h = 1469598103934665603ull;
    auto mix = [&h](const void* d, std::size_t n) {
        const unsigned char* b = static_cast<const unsigned char*>(d);
        for (std::size_t i = 0; i < n; ++i) {
            h ^= b[i];
            h *= 1099511628211ull;
        }
    };
    if (!skin.positions.empty()) mix(skin.positions.data(), skin.positions.size() * sizeof(glm::vec3));
    if (!skin.indices.empty()) mix(skin.indices.data(), skin.indices.size() * sizeof(std::uint32_t));
    return h;
}

PELT_NAMESPACE_END

#endif  // PELT_CREATURE_HPP
