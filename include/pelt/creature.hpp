// pelt/creature.hpp - one call grows a creature: grow_creature() composes the
// bottom-up skin, the warm-towel fit (with its accept / fall-back rule),
// the lips, the eyes and mouth, the skin's UV atlas, the shell fur, the
// wrinkle runtime and the tissue model.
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
// fit_creature_skin, grow_creature_lips, grow_creature_face,
// grow_creature_atlas, grow_creature_fur, grow_creature_wrinkles,
// grow_creature_tissue) that reads and writes a `creature`, so an engine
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
// The UV atlas (creature_options::uv_atlas, on by default): after the lips
// and the eyes and mouth, which need the welded skin's openings, the skin
// is laid out anew (pelt/skin/uv_atlas.hpp: seams where least seen, charts
// of even texel density) and split at the seams. `creature::skin` is then
// the seam-split skin: vertex i < welded_skin().vertex_count() is welded
// vertex i, the copies on seams come after, and `welded_vertex` maps every
// vertex back (triangles keep their order). The fur (shells, length, mask,
// tint), the base colour and the furrow layout are computed on the welded
// skin and carried to the copies, so both sides of a seam get the same
// values; the strand map, the colour, height and normal maps are painted at
// the atlas's UVs, the furrows on the surface (none is dropped at a seam).
// Indices into the welded skin (lip and mouth loops, fin edges) stay valid.
// With uv_atlas off the bottom-up skin's planar UVs are kept.
//
// The tissue model (Wu's skin over the patch muscles) runs on the welded
// skin: a seam-split membrane would tear open at the seams. Its own vertex
// space is welded_skin()'s (tissue.positions(), lip_anchor, eye_vertices);
// what the creature hands out is in the space of `skin`, the skin to export:
// skin_positions(), posed_skin() and action_unit_displacement() give one
// value per `skin` vertex, the seam copies their welded vertex's, and
// welded_index(v) is the tissue vertex of skin vertex v.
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
#include "pelt/anatomy/muscle_sheet.hpp"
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
#include "pelt/skin/uv_atlas.hpp"
#include "pelt/skin/towel_remesh.hpp"
#include "pelt/skin/warm_towel.hpp"
#include "pelt/tissue/aged_shape.hpp"
#include "pelt/tissue/muscle.hpp"
#include "pelt/tissue/tissue_model.hpp"
#include "pelt/wrinkles/face_furrows.hpp"
#include "pelt/wrinkles/runtime.hpp"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <utility>

PELT_NAMESPACE_BEGIN

/// Stages in enum order; grow_creature runs face right after lips, then atlas, fur, wrinkles, tissue.
enum class creature_stage : std::uint8_t { skin = 0, fit, lips, fur, wrinkles, face, tissue, atlas };
constexpr std::size_t creature_stage_count = 8;

constexpr const char* creature_stage_name(creature_stage s) noexcept {
    switch (s) {
        case creature_stage::skin: return "skin";
        case creature_stage::fit: return "warm towel";
        case creature_stage::lips: return "lips";
        case creature_stage::fur: return "fur";
        case creature_stage::wrinkles: return "wrinkles";
        case creature_stage::face: return "eyes and mouth";
        case creature_stage::tissue: return "tissue";
        case creature_stage::atlas: return "UV atlas";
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
    /// Remesh the fitted skin and fit it again (towel_remesh.hpp: well-shaped
    /// triangles, a tighter fit); false: the plain warm-towel fit.
    bool remesh_fit = true;
    towel_remesh_options towel_remesh;
    fit_rule fit;
    bool lips = true;
    lips_options lips_shape;
    lip_texture_options lip_texture;  ///< painted on the lip tube's uvs (creature::lip_texture)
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
    /// The fur stage leaves out the fins of the edges along the skin's
    /// midline (fin.skip_plane = creature::mirror, the anatomy's mirror
    /// plane; edges within 30 degrees of it): seen from the front, those
    /// chains of fins stack into a parting line down the head.
    bool fins_skip_midline = true;
    float midline_fin_band = 1.6f;  ///< mean edge lengths each side of the midline (fin_options::plane_band)
    fin_texture_options fin_texture;
    /// Eyeballs in the eye openings, the closed mouth's cavity, teeth and tongue.
    bool face = true;
    eye_options eyes;
    mouth_options mouth;
    /// The skin's UV atlas (see the file comment); false keeps the planar UVs.
    bool uv_atlas = true;
    uv_atlas_options atlas;
    /// Regions (exact names) the atlas draws its seams toward (null: eye.L,
    /// eye.R, mouth, neck.lower).
    const char* const* atlas_hidden_regions = nullptr;
    std::size_t atlas_hidden_region_count = 0;
    bool wrinkles = true;
    face_wrinkle_options wrinkle;
    /// The base colour under the wrinkles, by region (its raster size follows wrinkle.texture_size).
    skin_color_options skin_color;
    /// The tissue model (needs patch muscles, anatomy::muscles): Wu's skin
    /// over the muscles and the region pseudo-muscles (jaw, eyelids, nose
    /// wings, lower lip).
    bool tissue = true;
    membrane_params membrane;
    float jaw_open_angle = 0.30f;      ///< radians at AU27 (AU26 opens 0.6 of it)
    /// Influence zones (tissue_setup::zone_radius, anatomy units): a frame
    /// solves only the skin this close to active muscles. 0 (the default):
    /// the whole skin. With the paper's connective tissue (8000 N/m^3) the
    /// membrane carries deformation far past any zone, so zones trade
    /// accuracy for time (see pelt_creature_bench).
    float tissue_zone_radius = 0.0f;
    std::uint32_t settle_steps = 40;   ///< quasi-static steps of action_unit_displacement()
    /// The aged face shape (Wu et al. 1999, section 4.3; tissue/aged_shape.hpp):
    /// made by the tissue stage from the skin's regions, applied by
    /// creature::set_age(). false: aging only draws wrinkles.
    bool aged_shape = true;
    aged_face_options aging;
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
        fur_textures.surface_strands = true;       // roots on the skin: no parting at the atlas's seams
        fur_layout.rim_bare = 0.0012f;
        fur_layout.rim_ramp = 0.008f;  // 0.004: the combed-down lid fur hangs over half of each pupil
        fin.min_length_fraction = 0.2f;
        fin.extend = 0.35f;  // fin borders scattered: the midline's row of vertices draws no line
        // Lips about half the library's default radii (fractions of the mouth
        // loop's perimeter): thin lips, the lateral lower ones (the flews) the
        // thickest, the frontal upper one the thinnest.
        lips_shape.upper_frontal = 0.0045f;
        lips_shape.upper_lateral = 0.007f;
        lips_shape.lower_frontal = 0.011f;
        lips_shape.lower_lateral = 0.013f;
        skin_color.raster.padding = 8;
        // Charts cut until each one's area scale spreads at most 1.25x: about 29
        // charts on the built-in creature's symmetric fit, which pack to cover
        // 65.5% of the texture (1.3: 61%; the library's 1.6 gives fewer, larger
        // charts covering less).
        atlas.max_area_spread = 1.25f;
    }
};

/// Options for the built-in creature: the towel's step and threshold follow
/// its size (a small head has narrower gaps), its skin is fitted without a
/// coarse start and the fur fades out over 8 mm at the openings; everything
/// else the defaults.
inline creature_options builtin_creature_options(const creature_params& p) {
    creature_options o;
    o.towel.step = 0.002f * p.size;
    o.towel.threshold = 0.004f * p.size;
    // Fitted as given: from its coarse-to-fine start the skin creases under the
    // eyelid rings and the pupils end up behind the lids and the rim's fins.
    o.towel.coarse_levels = 0;
    o.fur_textures.strands.seed = p.seed;
    o.wrinkle.seed = p.seed;
    o.eyes.seed = p.seed;
    o.lip_texture.seed = p.seed;
    o.fin.seed = o.fin_texture.seed = p.seed;
    return o;
}

struct creature_report {
    skin_report skin;
    warm_towel_report towel;  ///< of the fit, also when it was rejected (with remesh_fit: of the final skin)
    /// With creature_options::remesh_fit: the first fit's numbers, the rounds
    /// kept and their cost (towel.seconds is the whole stage's).
    towel_remesh_report towel_remesh;
    fit_verdict fit = fit_verdict::not_run;
    char fit_message[320] = {};  ///< why a fit was rejected or kept with defects; empty when accepted
    bool mouth_found = false;
    std::size_t mouth_loop_vertices = 0, lip_spheres = 0, lip_clamped_rings = 0;
    std::size_t fur_layers = 0, fins = 0;
    bool eyes_found = false;
    uv_atlas_report atlas;  ///< when the atlas stage ran
    /// Furrows drawn, dropped, and (of those drawn) crossing a UV seam.
    std::size_t furrows = 0, furrows_dropped = 0, furrows_crossing_seams = 0;
    std::size_t muscles = 0, pseudo_muscles = 0, bound_vertices = 0;
    std::size_t aged_features = 0;  ///< features of the aged face shape (tissue stage)
    bool ran[creature_stage_count] = {};
    double seconds[creature_stage_count] = {};
    double total_seconds = 0.0;

    explicit creature_report(const context& ctx = default_context()) : skin(ctx), towel(ctx), towel_remesh(ctx) {}
    double stage_seconds(creature_stage s) const noexcept { return seconds[std::size_t(s)]; }
};

inline status grow_creature_tissue(creature& c, const anatomy& a, const creature_options& o,
                                   const context& ctx = default_context());

/// The jaw's hinge (set by the tissue stage): the jaw pseudo-muscle turns the
/// skin below the mouth's line by up to `angle` x its activation about `axis`
/// through `pivot`; the lower teeth and the tongue turn with it rigidly.
struct jaw_hinge {
    glm::vec3 pivot{0.0f};
    glm::vec3 axis{1.0f, 0.0f, 0.0f};  ///< unit; +angle drops the jaw
    glm::vec3 down{0.0f, -1.0f, 0.0f}; ///< unit, across the mouth's line toward the lower jaw
    float angle = 0.0f;                ///< radians at activation 1 (0: no jaw)
    std::uint32_t actuator = 0;        ///< the jaw's index among the tissue's actuators

    /// Whether p lies on the lower jaw's side of the mouth's line.
    bool below(const glm::vec3& p) const noexcept { return glm::dot(p - pivot, down) > 0.0f; }
    /// Where a point rigid with the lower jaw moves when it turns by `a` radians.
    glm::vec3 displacement(const glm::vec3& p, float a) const noexcept {
        const glm::dvec3 r = glm::dvec3(p - pivot), k = glm::dvec3(axis);
        const double c = std::cos(double(a)), sn = std::sin(double(a));
        const glm::dvec3 rr = r * c + glm::cross(k, r) * sn + k * (glm::dot(k, r) * (1.0 - c));
        return glm::vec3(rr - r);
    }
};

/// Everything grow_creature makes. The skin carries positions, normals,
/// UVs and one region label per vertex (region_names index them). With the
/// UV atlas `skin` is the seam-split skin (the one to export and texture)
/// and welded_skin() the welded one the tissue model runs on; welded_index()
/// maps the first to the second (see the file comment).
struct creature {
    mesh skin;
    vector<name_string> region_names;
    bool has_lips = false;
    lips_result lips;  ///< lips.tube is the lip mesh
    image_rgba8 lip_texture;  ///< for lips.tube's uvs (make_lip_texture)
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
    bool has_atlas = false;
    mirror_plane mirror;  ///< the anatomy's mirror plane (the skin's midline lies in it)
    mesh welded;                          ///< the skin before the atlas split it (empty without an atlas)
    vector<std::uint32_t> welded_vertex;  ///< per skin vertex: its welded vertex (empty without an atlas)
    vector<std::uint32_t> mouth_loop;     ///< the mouth opening's welded skin vertices in order (the cavity's rim)
    face_furrow_layout furrows;
    wrinkle_runtime wrinkles;  ///< set action units and age, update(), read color()
    bool has_tissue = false;
    tissue_model tissue;       ///< muscles + pseudo-muscles under Wu's skin
    vector<std::uint32_t> lip_anchor;  ///< per lip tube vertex: the welded skin vertex it follows
    vector<glm::vec3> lip_positions;   ///< the lip tube, deformed (after update())
    sphere eyes[2] = {};               ///< the eyeballs the lids slide over (radius 0: none)
    vector<std::uint32_t> eye_vertices[2];  ///< welded skin vertices that may touch them
    std::uint32_t settle_steps = 40;
    jaw_hinge jaw;                     ///< the jaw's hinge (jaw.angle 0: none)
    /// The aged face shape: per welded skin vertex, its displacement at full
    /// age (empty: none; set by the tissue stage). set_age(a) adds a times it.
    vector<glm::vec3> aged_offset;
    creature_report report;

    explicit creature(const context& ctx = default_context())
        : skin(ctx), region_names(ctx.allocator_for<name_string>()), lips(ctx), lip_texture(ctx), shells(ctx), fur(ctx), fins(ctx),
          fin_texture(ctx), eye_l(ctx), eye_r(ctx), eye_texture(ctx), mouth_cavity(ctx), teeth(ctx), tongue(ctx),
          welded(ctx), welded_vertex(ctx.allocator_for<std::uint32_t>()),
          mouth_loop(ctx.allocator_for<std::uint32_t>()), furrows(ctx), wrinkles(ctx), tissue(ctx),
          lip_anchor(ctx.allocator_for<std::uint32_t>()), lip_positions(ctx.allocator_for<glm::vec3>()),
          eye_vertices{vector<std::uint32_t>(ctx.allocator_for<std::uint32_t>()),
                       vector<std::uint32_t>(ctx.allocator_for<std::uint32_t>())},
          aged_offset(ctx.allocator_for<glm::vec3>()), report(ctx), skin_pose_(ctx.allocator_for<glm::vec3>()) {}

    /// The welded skin (one vertex per surface point): `welded` after the
    /// atlas, else `skin`. The tissue model, the lips' anchors, the eyelid
    /// and eyeball vertex lists and the fins index it.
    const mesh& welded_skin() const noexcept { return has_atlas ? welded : skin; }

    /// The welded (tissue) vertex of skin vertex `v`: welded_vertex[v] after
    /// the atlas, else v itself. Skin vertex v < welded_skin().vertex_count()
    /// is welded vertex v; the seam copies come after.
    std::uint32_t welded_index(std::size_t v) const noexcept {
        return has_atlas ? welded_vertex[v] : static_cast<std::uint32_t>(v);
    }

    region_id find_region(const char* name) const noexcept {
        return find_region_name(region_names.data(), region_names.size(), name);
    }

    /// Set a FACS action unit's intensity in [0, 1] on the tissue model and
    /// the wrinkle runtime. An unknown action unit or an intensity outside
    /// [0, 1] is an error and changes nothing. The face moves at update().
    status set_action_unit(int au, float intensity) noexcept {
        if (!action_unit_name(au))
            return status::error(errc::invalid_argument, "unknown action unit AU%d: see pelt::facs_action_units()", au);
        if (!(intensity >= 0.0f && intensity <= 1.0f))
            return status::error(errc::invalid_argument, "AU%d intensity %g must be in [0, 1]", au, double(intensity));
        if (has_tissue) PELT_TRY(tissue.set_action_unit(au, intensity));
        if (has_wrinkles) PELT_TRY(wrinkles.set_action_unit(au, intensity));
        return status::success();
    }

    /// The creature's age in [0, 1] (pelt's age: 0 young, 1 old): the wrinkle
    /// runtime's age wrinkles, and the aged face shape (the skin moves by
    /// age * aged_offset on top of what the tissue model does). Outside [0, 1]
    /// or NaN is an error and changes nothing. Allocation-free; the skin and
    /// lips show it after this call, the wrinkles at the next update().
    status set_age(float age) noexcept {
        if (!(age >= 0.0f && age <= 1.0f))
            return status::error(errc::invalid_argument, "age %g must be in [0, 1] (0 young, 1 old)", double(age));
        if (has_wrinkles) PELT_TRY(wrinkles.set_age(age));
        age_ = age;
        pose_skin();
        follow_lips();
        return status::success();
    }
    float age() const noexcept { return age_; }

    /// One frame of dt seconds (0: quasi-static): the tissue model steps, the
    /// lips follow the skin, the wrinkle runtime redraws (by strain when its
    /// drive is wrinkle_drive::strain). A bad dt is an error and changes nothing.
    status update(float dt) noexcept {
        if (!std::isfinite(dt) || dt < 0.0f || dt > 10.0f || (dt > 0.0f && dt < 1e-6f))
            return status::error(errc::invalid_argument, "frame time %g s must be 0 (quasi-static) or in [1e-6, 10]",
                                 double(dt));
        if (has_tissue) {
            PELT_TRY(tissue.step(dt));
            for (int e = 0; e < 2; ++e)
                if (eyes[e].radius > 0.0f)
                    tissue.membrane().keep_outside_sphere(eyes[e].center, eyes[e].radius * 1.0005f, eye_vertices[e].data(),
                                                          eye_vertices[e].size());
            pose_skin();
            follow_lips();
        }
        if (has_wrinkles) {
            if (has_tissue)
                PELT_TRY(wrinkles.update(dt, skin_positions()));  // the runtime's rest mesh is `skin`
            else
                PELT_TRY(wrinkles.update(dt));
        }
        return status::success();
    }

    /// The skin as the tissue model has it now, one position per `skin`
    /// vertex (the exported, seam-split skin when there is an atlas: the
    /// copies on a seam get their welded vertex's position, so the seam
    /// stays closed); the rest skin without a tissue model. Fur shells
    /// follow it: shell k of vertex i sits at
    /// skin_positions()[i] + h offsets[i] + h^2 droops[i]. The tissue model
    /// itself runs on the welded skin: tissue.positions()[welded_index(i)]
    /// is the same point. The aged face shape (set_age) is included.
    vec3_view skin_positions() const noexcept {
        if (skin_pose_.size() == skin.vertex_count() && !skin_pose_.empty())
            return *vec3_view::make(skin_pose_.data(), skin_pose_.size());
        if (has_tissue && !has_atlas) return tissue.positions();
        return skin.positions.empty() ? vec3_view() : *vec3_view::make(skin.positions.data(), skin.positions.size());
    }

    /// The skin as skin_positions() has it, with normals computed on the
    /// welded skin at those positions and carried to the seam copies (so a
    /// posed skin shows no seam in its shading); UVs and regions as `skin`.
    status posed_skin(mesh& out, const context& ctx = default_context()) const {
        const vec3_view x = skin_positions();
        mesh w = welded_skin();
        for (std::size_t i = 0; i < w.positions.size(); ++i) w.positions[i] = x[i];  // welded vertex i is skin vertex i
        PELT_TRY(compute_vertex_normals(w, ctx));
        out = skin;
        out.normals.resize(out.positions.size());
        for (std::size_t i = 0; i < out.positions.size(); ++i) {
            out.positions[i] = x[i];
            out.normals[i] = w.normals[welded_index(i)];
        }
        return status::success();
    }

    /// Whether action unit `au` moves the face: the tissue model's table ties
    /// it to a muscle or pseudo-muscle with a positive weight.
    bool supports_action_unit(int au) const noexcept {
        if (!has_tissue) return false;
        for (const au_muscle& r : tissue.action_units().rows())
            if (r.au == au && r.weight > 0.0f) return true;
        return false;
    }

    /// The jaw's rotation (radians about jaw.axis) with the action units
    /// `aus` at `intensities` (the tissue's activation of the jaw, times
    /// jaw.angle); 0 without a jaw.
    float jaw_angle(const int* aus, const float* intensities, std::size_t count) const noexcept {
        if (!has_tissue || jaw.angle == 0.0f) return 0.0f;
        float a = 0.0f;
        for (const au_muscle& r : tissue.action_units().rows())
            if (r.muscle == jaw.actuator)
                for (std::size_t k = 0; k < count; ++k)
                    if (aus[k] == r.au) a += r.weight * intensities[k];
        return jaw.angle * (a < 0.0f ? 0.0f : (a > 1.0f ? 1.0f : a));
    }

    /// For morph targets: the tissue model's skin displacement (deformed
    /// minus rest) for action unit `au` alone at full intensity, after
    /// settle_steps quasi-static steps from rest (the intensity ramping up
    /// over the first half of them), one per `skin` vertex (as
    /// skin_positions(): the seam copies of the atlas get their welded
    /// vertex's displacement, the same index space as the exported skin).
    /// Call it after grow_creature, once per action unit:
    ///
    ///     pelt::vector<glm::vec3> d = ctx.make_vector<glm::vec3>();
    ///     status s = c.action_unit_displacement(d, 12);  // AU12, lip corner puller
    ///
    /// The creature's own action units are kept; its tissue is left at rest
    /// (call update() to move it again). Unknown action units are an error.
    /// The displacement is the tissue's alone: the aged face shape is not in it.
    status action_unit_displacement(vector<glm::vec3>& out, int au) {
        const float one = 1.0f;
        return action_units_displacement(out, &au, &one, 1);
    }

    /// The same for a combination: action units `aus` at `intensities`
    /// (count of each) together, settled from rest. A sum of single-unit
    /// displacements (what morph targets play) approximates it; the
    /// difference is the tissue's non-linearity.
    status action_units_displacement(vector<glm::vec3>& out, const int* aus, const float* intensities,
                                     std::size_t count) {
        if (count > 0 && (!aus || !intensities))
            return status::error(errc::invalid_argument, "%zu action units announced, list is null", count);
        for (std::size_t k = 0; k < count; ++k) {
            if (!action_unit_name(aus[k]))
                return status::error(errc::invalid_argument, "unknown action unit AU%d: see pelt::facs_action_units()",
                                     aus[k]);
            if (!(intensities[k] >= 0.0f && intensities[k] <= 1.0f))
                return status::error(errc::invalid_argument, "AU%d intensity %g must be in [0, 1]", aus[k],
                                     double(intensities[k]));
        }
        if (!has_tissue) return status::error(errc::unsupported, "the creature has no tissue model (no patch muscles)");
        const std::size_t n = tissue.actuator_count();
        vector<float> saved = vector<float>(n, 0.0f, lip_anchor.get_allocator());
        for (std::size_t m = 0; m < n; ++m) saved[m] = tissue.activation(m);
        vector<float> saved_aus = vector<float>(lip_anchor.get_allocator());
        std::size_t known = 0;
        const action_unit_info* info = facs_action_units(&known);
        for (std::size_t k = 0; k < known; ++k) saved_aus.push_back(tissue.action_units().intensity(info[k].number));
        for (std::size_t m = 0; m < n; ++m) (void)tissue.set_activation(m, 0.0f);
        for (std::size_t k = 0; k < known; ++k) (void)tissue.set_action_unit(info[k].number, 0.0f);
        tissue.reset();
        status s = status::success();
        // The load ramps up over the first half of the steps: a sudden full
        // contraction can snap compressed skin that no muscle holds (the crown
        // between the frontalis bellies) through to the inward side of its
        // buckle, a branch the skin never reaches as the muscles tighten.
        const std::uint32_t ramp = std::max<std::uint32_t>(1u, settle_steps / 2);
        for (std::uint32_t k = 0; k < settle_steps && s.ok(); ++k) {
            if (k < ramp) {
                const float f = float(k + 1) / float(ramp);
                for (std::size_t u = 0; u < count; ++u) (void)tissue.set_action_unit(aus[u], f * intensities[u]);
            }
            s = tissue.step(0.0f);
            for (int e = 0; e < 2; ++e)
                if (eyes[e].radius > 0.0f)
                    tissue.membrane().keep_outside_sphere(eyes[e].center, eyes[e].radius * 1.0005f, eye_vertices[e].data(),
                                                          eye_vertices[e].size());
        }
        const vector<glm::vec3>& x = tissue.membrane().positions();
        const vector<glm::vec3>& r = tissue.membrane().rest_positions();
        if (s.ok()) {
            const std::size_t nv = has_atlas ? welded_vertex.size() : x.size();
            out.resize(nv);
            for (std::size_t i = 0; i < nv; ++i) {
                const std::uint32_t w = welded_index(i);
                out[i] = x[w] - r[w];
            }
        }
        for (std::size_t k = 0; k < known; ++k) (void)tissue.set_action_unit(info[k].number, saved_aus[k]);
        for (std::size_t m = 0; m < n; ++m) (void)tissue.set_activation(m, saved[m]);
        tissue.reset();
        pose_skin();
        follow_lips();
        return s;
    }

    /// Settle the tissue at the current action units: `steps` quasi-static
    /// updates (0: settle_steps).
    status settle(std::uint32_t steps = 0) noexcept {
        if (steps == 0) steps = settle_steps;
        for (std::uint32_t k = 0; k < steps; ++k) PELT_TRY(update(0.0f));
        return status::success();
    }

private:
    vector<glm::vec3> skin_pose_;  // skin_positions(), one per skin vertex (sized by grow_creature_tissue)
    float age_ = 0.0f;
    friend status grow_creature_tissue(creature&, const anatomy&, const creature_options&, const context&);

    bool aged() const noexcept { return age_ > 0.0f && aged_offset.size() == welded_skin().vertex_count(); }

    // The tissue's positions (or the rest skin's) and the aged shape carried
    // to the skin's vertices (the atlas's seam copies included).
    void pose_skin() noexcept {
        if (skin_pose_.size() != skin.vertex_count()) return;
        const glm::vec3* x = has_tissue ? tissue.membrane().positions().data() : welded_skin().positions.data();
        const bool old = aged();
        for (std::size_t i = 0; i < skin_pose_.size(); ++i) {
            const std::uint32_t w = welded_index(i);
            skin_pose_[i] = old ? x[w] + age_ * aged_offset[w] : x[w];
        }
    }

    void follow_lips() noexcept {
        if (!has_lips || !has_tissue || lip_anchor.size() != lips.tube.positions.size()) return;
        const vector<glm::vec3>& x = tissue.membrane().positions();
        const vector<glm::vec3>& r = tissue.membrane().rest_positions();
        const bool old = aged();
        lip_positions.resize(lips.tube.positions.size());
        for (std::size_t i = 0; i < lip_anchor.size(); ++i) {
            const std::uint32_t a = lip_anchor[i];
            lip_positions[i] = lips.tube.positions[i] + (x[a] - r[a]) + (old ? age_ * aged_offset[a] : glm::vec3(0.0f));
        }
    }
};

namespace detail {

inline status creature_stage_error(creature_stage s, status e) noexcept {
    char prefix[32];
    std::snprintf(prefix, sizeof(prefix), "%s: ", creature_stage_name(s));
    return e.prepend(prefix);
}

// Per-welded-vertex values carried to the skin's vertices (in place when there is no atlas).
template <class T>
inline const T* creature_per_skin_vertex(vector<T>& scratch, const creature& c, const vector<T>& welded_values) {
    if (!c.has_atlas) return welded_values.data();
    scratch.resize(c.welded_vertex.size());
    for (std::size_t v = 0; v < c.welded_vertex.size(); ++v) scratch[v] = welded_values[c.welded_vertex[v]];
    return scratch.data();
}

}  // namespace detail

/// Stage 1: the bottom-up skin (feature points, Delaunay, topology rules,
/// lift, mirror, subdivision, UVs).
inline status grow_creature_skin(creature& c, const anatomy& a, const skin_recipe& recipe, const creature_options& o,
                                 const context& ctx = default_context()) {
    auto s = build_skin(a, recipe, o.skin, ctx);
    if (!s) return detail::creature_stage_error(creature_stage::skin, s.error());
    c.skin = std::move(s->mesh);
    c.has_atlas = false;
    c.welded = mesh(ctx);
    c.welded_vertex.clear();
    c.region_names = std::move(s->region_names);
    c.report.skin = std::move(s->report);
    c.mirror = a.plane;
    return status::success();
}

/// Stage 2: the warm-towel fit and its accept / fall-back rule. It fits the
/// welded skin: an atlas made earlier is undone (run grow_creature_atlas again).
inline status fit_creature_skin(creature& c, const anatomy& a, const creature_options& o,
                                const context& ctx = default_context()) {
    if (c.has_atlas) {
        c.skin = std::move(c.welded);
        c.welded = mesh(ctx);
        c.welded_vertex.clear();
        c.has_atlas = false;
    }
    creature_report& rep = c.report;
    rep.fit_message[0] = '\0';
    if (!o.fit.enabled) {
        rep.fit = fit_verdict::not_run;
        return status::success();
    }
    // the accept / fall-back rule below decides on the fit, defects included
    mesh fitted = c.skin;
    warm_towel_options towel = o.towel;
    towel.keep_defective_fit = true;
    if (o.remesh_fit) {
        auto r = warm_towel_fit_remeshed(fitted, a, towel, o.towel_remesh, ctx);
        if (!r) return detail::creature_stage_error(creature_stage::fit, r.error());
        rep.towel = r->towel;
        rep.towel_remesh = std::move(*r);
    } else {
        auto r = warm_towel_fit(fitted, a, towel, ctx);
        if (!r) return detail::creature_stage_error(creature_stage::fit, r.error());
        rep.towel = std::move(*r);
        rep.towel_remesh = towel_remesh_report(ctx);
    }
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
    rep.towel.applied = rep.fit == fit_verdict::accepted || rep.fit == fit_verdict::accepted_with_defects;
    if (rep.towel.applied) c.skin = std::move(fitted);
    return status::success();
}

/// Stage 3: lips along the mouth opening (the boundary loop mostly labelled
/// "mouth"; the one with the most such vertices when there are several). A
/// skin without one grows no lips (report.mouth_found is false).
inline status grow_creature_lips(creature& c, const creature_options& o, const context& ctx = default_context()) {
    c.has_lips = false;
    c.report.mouth_found = false;
    const mesh& skin = c.welded_skin();
    const region_id mouth = c.find_region("mouth");
    if (mouth == no_region || skin.regions.size() != skin.vertex_count()) return status::success();
    boundary_loops loops(ctx);
    status s = find_region_loops(loops, skin, mouth, ctx);
    if (!s.ok()) return detail::creature_stage_error(creature_stage::lips, s);
    std::size_t best = loops.size(), best_count = 0;
    for (std::size_t l = 0; l < loops.size(); ++l) {
        std::size_t in_mouth = 0;
        for (std::size_t k = 0; k < loops.loop_size(l); ++k) in_mouth += skin.regions[loops.loop(l)[k]] == mouth;
        if (in_mouth > best_count) {
            best = l;
            best_count = in_mouth;
        }
    }
    if (best == loops.size()) return status::success();
    auto lr = grow_lips(skin, loops.loop(best), loops.loop_size(best), o.lips_shape, ctx);
    if (!lr) return detail::creature_stage_error(creature_stage::lips, lr.error());
    s = make_lip_texture(c.lip_texture, o.lip_texture, ctx);
    if (!s.ok()) return detail::creature_stage_error(creature_stage::lips, s);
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
/// Computed on the welded skin and carried to the atlas's seam copies; the
/// strand map is painted at the skin's UVs. `unit_scale` is the anatomy's
/// (meters per unit).
inline status grow_creature_fur(creature& c, const creature_options& o, float unit_scale = 1.0f,
                                const context& ctx = default_context()) {
    c.has_fur = false;
    auto fail = [](const status& e) { return detail::creature_stage_error(creature_stage::fur, e); };
    if (!(unit_scale > 0.0f) || !std::isfinite(unit_scale))
        return fail(status::error(errc::invalid_argument, "unit_scale %g must be positive and finite", double(unit_scale)));
    if (c.skin.uvs.size() != c.skin.vertex_count())
        return fail(status::error(errc::invalid_mesh, "the skin has no texture coordinates"));
    if (c.skin.normals.size() != c.skin.vertex_count()) {
        if (c.has_atlas) return fail(status::error(errc::invalid_mesh, "the atlas's skin has no normals"));
        status s = compute_vertex_normals(c.skin, ctx);
        if (!s.ok()) return fail(s);
    }
    const mesh& welded = c.welded_skin();
    fin_options fo = o.fin;
    if (o.fins_skip_midline) {
        const float len = glm::length(c.mirror.normal);
        fo.skip_plane = glm::vec4(c.mirror.unit_normal(), len > 0.0f ? -c.mirror.offset / len : 0.0f);
        fo.plane_band = o.midline_fin_band;
        fo.plane_max_sine = 0.5f;
    }
    shell_options so = o.shells;
    so.length = o.shells.length / unit_scale;
    fur_texture_options to = o.fur_textures;
    if (!c.has_atlas) to.surface_strands = false;  // the planar charts overlap (the two halves share texels)
    const bool labelled = welded.regions.size() == welded.vertex_count();
    fur_layout layout(ctx);
    vector<float> skin_mask = ctx.make_vector<float>();
    vector<glm::vec3> skin_tint = ctx.make_vector<glm::vec3>();
    if (labelled) {
        fur_layout_options lo = o.fur_layout;
        lo.rim_bare = o.fur_layout.rim_bare / unit_scale;
        lo.rim_ramp = o.fur_layout.rim_ramp / unit_scale;
        if (o.bare_prefixes) {
            lo.opening_prefixes = o.bare_prefixes;
            lo.opening_prefix_count = o.bare_prefix_count;
        }
        auto l = layout_fur(welded, c.region_names.data(), c.region_names.size(), lo, ctx);
        if (!l) return fail(l.error());
        layout = std::move(*l);
        so.length_scale = layout.length_scale.data();
        to.vertex_mask = detail::creature_per_skin_vertex(skin_mask, c, layout.mask);
    }
    auto shells = build_shells(welded, so, ctx);
    if (!shells) return fail(shells.error());
    // The fins stand on the welded skin's edges (their vertex ids are the skin's too).
    c.fins = fin_set(ctx);
    c.fin_texture = image_rgba8(ctx);
    if (o.fins) {
        auto fins = build_fins(welded, *shells, fo, ctx);
        if (!fins) return fail(fins.error());
        auto ft = make_fin_texture(o.fin_texture, ctx);
        if (!ft) return fail(ft.error());
        c.fins = std::move(*fins);
        c.fin_texture = std::move(*ft);
    }
    if (c.has_atlas) {  // the seam copies grow the fur of their welded vertex
        vector<glm::vec3> offsets = ctx.make_vector<glm::vec3>(), droops = ctx.make_vector<glm::vec3>();
        shells->offsets.swap(offsets);
        shells->droops.swap(droops);
        shells->offsets.resize(c.welded_vertex.size());
        shells->droops.resize(c.welded_vertex.size());
        for (std::size_t v = 0; v < c.welded_vertex.size(); ++v) {
            shells->offsets[v] = offsets[c.welded_vertex[v]];
            shells->droops[v] = droops[c.welded_vertex[v]];
        }
    }
    auto tex = make_fur_textures(c.skin, shells->layers, to, ctx);
    if (!tex) return fail(tex.error());
    if (labelled) {
        uv_raster_options ro;
        ro.width = tex->strand_map.width;
        ro.height = tex->strand_map.height;
        ro.padding = to.mask_padding;
        ro.background = glm::vec3(1.0f);
        image_rgba8 tint(ctx);
        status s = rasterize_vertex_colors(tint, view_of(c.skin), detail::creature_per_skin_vertex(skin_tint, c, layout.tint),
                                           ro, ctx);
        if (s.ok()) s = tint_rgb(tex->strand_map, tint);
        if (!s.ok()) return fail(s);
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
    c.mouth_loop.clear();
    c.report.eyes_found = false;
    const mesh& skin = c.welded_skin();
    const bool labelled = skin.regions.size() == skin.vertex_count();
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
            status s = find_region_loops(loops, skin, id, ctx);
            if (!s.ok()) return fail(s);
            const std::size_t l = detail::creature_loop_near(loops, skin, part->spheres[0].center);
            if (l < loops.size())
                for (std::size_t i = 0; i < loops.loop_size(l); ++i) rim.push_back(skin.positions[loops.loop(l)[i]]);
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
    status s = find_region_loops(loops, skin, mouth, ctx);
    if (!s.ok()) return fail(s);
    std::size_t best = loops.size(), best_count = 0;
    for (std::size_t l = 0; l < loops.size(); ++l) {
        std::size_t in_mouth = 0;
        for (std::size_t k = 0; k < loops.loop_size(l); ++k) in_mouth += skin.regions[loops.loop(l)[k]] == mouth;
        if (in_mouth > best_count) {
            best = l;
            best_count = in_mouth;
        }
    }
    if (best == loops.size()) return status::success();
    auto cav = make_mouth_cavity(skin, loops.loop(best), loops.loop_size(best), o.mouth, ctx);
    if (!cav) return fail(cav.error());
    auto teeth = anatomy_parts_mesh(a, "teeth", ctx);
    if (!teeth) return fail(teeth.error());
    auto tongue = anatomy_parts_mesh(a, "tongue", ctx);
    if (!tongue) return fail(tongue.error());
    c.mouth_cavity = std::move(*cav);
    c.mouth_loop.assign(loops.loop(best), loops.loop(best) + loops.loop_size(best));
    c.teeth = std::move(*teeth);
    c.tongue = std::move(*tongue);
    c.has_mouth = true;
    return status::success();
}

namespace detail {

// Wu's potential wrinkle lines: every linear patch muscle that an action
// unit drives gets furrows along two u-lines (across its fibres, where its
// contraction folds the skin), bound to those action units. The region
// layout already draws the lines of the eyes, nose and mouth corners; the
// muscle lines add the cheeks, muzzle, lips and brow.
// Their points are in 3D: the caller maps the layout to the skin's UVs. The
// band on the surface is a fraction of the skin's extent, as the region layout's.
inline status creature_muscle_furrows(face_furrow_layout& layout, const mesh& skin, const anatomy& a,
                                      const context& ctx) {
    glm::vec3 lo(3.4e38f), hi(-3.4e38f);
    for (const glm::vec3& p : skin.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const float extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    std::size_t rows = 0;
    const facs_muscle_row* t = facs_muscle_table(&rows);
    vector<glm::vec3> line = ctx.make_vector<glm::vec3>();
    for (const muscle_sheet& m : a.muscles) {
        if (m.closed_v) continue;  // ring muscles: their u-lines are rings around the opening (the region layout's)
        face_furrow f;
        for (std::size_t k = 0; k < rows && f.au_count < max_furrow_action_units; ++k)
            if (detail::muscle_name_matches(m.name.c_str(), t[k].muscle)) {
                f.aus[f.au_count] = t[k].au;
                f.au_weights[f.au_count] = t[k].weight;
                ++f.au_count;
            }
        if (f.au_count == 0) continue;
        PELT_TRY(potential_wrinkle_lines(line, m, 2, 5, 0.35f, 0.65f, ctx));
        for (std::uint32_t l = 0; l < 2; ++l) {
            face_furrow g = f;
            std::snprintf(g.name, sizeof(g.name), "%.26s.%u", m.name.c_str(), l);
            g.first = layout.points.size();
            g.count = 5;
            for (std::uint32_t k = 0; k < 5; ++k) layout.points.push_back(line[l * 5 + k]);
            g.depth = 0.7f;
            g.band = 0.014f;
            g.width = g.band * extent;
            layout.furrows.push_back(g);
        }
    }
    return status::success();
}

}  // namespace detail

/// Stage 3c (after the eyes and mouth): the skin's UV atlas (see the file
/// comment). Normals are computed on the welded skin first when missing, so
/// the copies on seams share them. Running it again lays out the welded skin anew.
inline status grow_creature_atlas(creature& c, const creature_options& o, const context& ctx = default_context()) {
    auto fail = [](const status& e) { return detail::creature_stage_error(creature_stage::atlas, e); };
    if (c.has_atlas) {
        c.skin = std::move(c.welded);
        c.welded = mesh(ctx);
        c.welded_vertex.clear();
        c.has_atlas = false;
    }
    if (c.skin.normals.size() != c.skin.vertex_count()) {
        status s = compute_vertex_normals(c.skin, ctx);
        if (!s.ok()) return fail(s);
    }
    static const char* const default_hidden[] = {"eye.L", "eye.R", "mouth", "neck.lower"};
    const char* const* names = o.atlas_hidden_regions ? o.atlas_hidden_regions : default_hidden;
    const std::size_t count = o.atlas_hidden_regions ? o.atlas_hidden_region_count : 4;
    vector<region_id> hidden = ctx.make_vector<region_id>();
    for (std::size_t i = 0; i < count; ++i) {
        if (!names[i]) return fail(status::error(errc::invalid_argument, "hidden region name %zu is null", i));
        const region_id id = c.find_region(names[i]);
        if (id != no_region) hidden.push_back(id);
    }
    uv_atlas_options ao = o.atlas;
    ao.hidden_regions = hidden.data();
    ao.hidden_region_count = hidden.size();
    auto at = build_uv_atlas(c.skin, ao, ctx);
    if (!at) return fail(at.error());
    c.welded = std::move(c.skin);
    c.skin = std::move(at->mesh);
    c.welded_vertex = std::move(at->welded_vertex);
    c.report.atlas = at->report;
    c.has_atlas = true;
    return status::success();
}

/// Stage 5: the furrow layout and the wrinkle runtime (neutral, not aged)
/// over the base colour by region. On the atlas the furrows are drawn on the
/// surface (draw_face_furrows: none dropped at a UV seam); on planar UVs and
/// under the strain drive by their UV points, as before (a furrow that jumps
/// the seam is dropped). A skin without UVs or without both eye
/// regions gets none (has_wrinkles false, not an error).
inline status grow_creature_wrinkles(creature& c, const anatomy& a, const creature_options& o,
                                     const context& ctx = default_context()) {
    c.has_wrinkles = false;
    c.report.furrows = c.report.furrows_dropped = c.report.furrows_crossing_seams = 0;
    if (c.skin.uvs.size() != c.skin.vertex_count()) return status::success();
    auto fail = [](const status& e) { return detail::creature_stage_error(creature_stage::wrinkles, e); };
    const mesh& welded = c.welded_skin();
    face_furrow_layout layout(ctx);
    // Planned on the welded skin (region centres count each surface point once)
    // with the muscles' lines, then mapped to the skin's UVs (the atlas's
    // seam-split skin when there is one).
    status s = layout_face_furrows_from_regions(layout, welded, c.region_names.data(), c.region_names.size());
    if (s.ok() && !layout.furrows.empty()) s = detail::creature_muscle_furrows(layout, welded, a, ctx);
    if (!s.ok()) return fail(s);
    if (layout.furrows.empty()) return status::success();
    if (c.has_atlas && o.wrinkle.drive != wrinkle_drive::strain) {
        s = map_face_furrows(layout, c.skin);  // marks the seam crossers, for the report
        if (s.ok()) s = draw_face_furrows(layout, c.skin, o.wrinkle.texture_size, 4, ctx);
    } else {
        // Drawn by UV points: the planar charts overlap (both halves share the
        // texture), so a furrow drawn there shows on both sides; seam crossers are dropped.
        s = map_face_furrows(layout, c.skin, 0.12f, 0.004f, true);
    }
    if (!s.ok()) return fail(s);
    // The base colour by region (on the welded skin, so both sides of a seam match), for the emboss to act on.
    image_rgba8 base(ctx);
    skin_color_options co = o.skin_color;
    co.raster.width = co.raster.height = o.wrinkle.texture_size;
    {
        vector<glm::vec3> colors = ctx.make_vector<glm::vec3>(), skin_colors = ctx.make_vector<glm::vec3>();
        s = skin_vertex_colors(colors, welded, c.region_names.data(), c.region_names.size(), co, ctx);
        uv_raster_options ro = co.raster;
        ro.background = co.base;
        if (s.ok())
            s = rasterize_vertex_colors(base, view_of(c.skin), detail::creature_per_skin_vertex(skin_colors, c, colors), ro, ctx);
        if (!s.ok()) return fail(s);
    }
    face_wrinkle_options wo = o.wrinkle;
    wo.base_color = &base;
    auto rt = make_face_wrinkle_runtime(layout, c.skin, wo, ctx);
    if (!rt) return detail::creature_stage_error(creature_stage::wrinkles, rt.error());
    c.furrows = std::move(layout);
    c.wrinkles = std::move(*rt);
    c.has_wrinkles = true;
    c.report.furrows = c.furrows.kept_count();
    c.report.furrows_dropped = c.furrows.dropped;
    c.report.furrows_crossing_seams = c.furrows.crossing_seams;
    return status::success();
}


namespace detail {

inline double creature_smoothstep(double e0, double e1, double x) noexcept {
    double t = (x - e0) / (e1 - e0);
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    return t * t * (3.0 - 2.0 * t);
}

// The pseudo-muscles' vertex lists, kept until the tissue model copied them.
struct creature_pseudo {
    vector<std::uint32_t> vertices;
    vector<float> weights;
    pseudo_muscle_desc desc;
    explicit creature_pseudo(const context& ctx)
        : vertices(ctx.allocator_for<std::uint32_t>()), weights(ctx.allocator_for<float>()) {}
    void add(std::uint32_t v, double w) {
        if (w < 1e-3) return;
        vertices.push_back(v);
        weights.push_back(static_cast<float>(w > 1.0 ? 1.0 : w));
    }
};

// The boundary loop of a region with the most of its vertices (empty: none).
inline status creature_region_loop(vector<std::uint32_t>& out, const creature& c, const char* region, const context& ctx) {
    const mesh& skin = c.welded_skin();  // the tissue runs on the welded skin
    out.clear();
    const region_id id = c.find_region(region);
    if (id == no_region || skin.regions.size() != skin.vertex_count()) return status::success();
    boundary_loops loops(ctx);
    PELT_TRY(find_region_loops(loops, skin, id, ctx));
    std::size_t best = loops.size(), best_count = 0;
    for (std::size_t l = 0; l < loops.size(); ++l) {
        std::size_t hits = 0;
        for (std::size_t k = 0; k < loops.loop_size(l); ++k) hits += skin.regions[loops.loop(l)[k]] == id;
        if (hits > best_count) {
            best = l;
            best_count = hits;
        }
    }
    if (best < loops.size()) out.assign(loops.loop(best), loops.loop(best) + loops.loop_size(best));
    return status::success();
}

// Eyelids: the skin above (below) the eye opening turns about the eyeball's
// centre, each meridian by the angle that brings its rim to the closing line.
inline status creature_eyelids(vector<creature_pseudo>& out, const creature& c, const anatomy& a, int side,
                               const context& ctx) {
    const mesh& skin = c.welded_skin();  // the tissue runs on the welded skin
    const char* region = side > 0 ? "eye.L" : "eye.R";
    const std::size_t part = find_part(a, side > 0 ? "organ.eye.L" : "organ.eye.R");
    if (part == no_part || a.parts[part].spheres.empty()) return status::success();
    const sphere eye = a.parts[part].spheres[0];
    vector<std::uint32_t> loop = ctx.make_vector<std::uint32_t>();
    PELT_TRY(creature_region_loop(loop, c, region, ctx));
    if (loop.size() < 6) return status::success();
    const glm::dvec3 ctr(eye.center);
    glm::dvec3 mid(0.0);
    for (std::uint32_t v : loop) mid += glm::dvec3(skin.positions[v]);
    mid /= double(loop.size());
    const glm::dvec3 g = glm::normalize(mid - ctr);
    const glm::dvec3 up0(0, 1, 0);
    const glm::dvec3 e_up = glm::normalize(up0 - g * glm::dot(up0, g));
    const glm::dvec3 axis = glm::normalize(glm::cross(e_up, g));  // +angle turns e_up toward g: the upper lid closes
    auto coords = [&](const glm::dvec3& x, double& elev, double& lat) {
        const glm::dvec3 r = x - ctr;
        elev = std::atan2(glm::dot(r, e_up), glm::dot(r, g));
        lat = std::atan2(glm::dot(r, axis), glm::dot(r, g));
    };
    // The rim's elevation by lateral angle, upper and lower.
    constexpr int bins = 24;
    double up_rim[bins], low_rim[bins];
    bool has_up[bins] = {}, has_low[bins] = {};
    double lat_min = 1e9, lat_max = -1e9;
    for (std::uint32_t v : loop) {
        double el, la;
        coords(glm::dvec3(skin.positions[v]), el, la);
        lat_min = std::min(lat_min, la);
        lat_max = std::max(lat_max, la);
    }
    if (!(lat_max > lat_min)) return status::success();
    auto bin_of = [&](double la) {
        int b = int((la - lat_min) / (lat_max - lat_min) * bins);
        return b < 0 ? 0 : (b >= bins ? bins - 1 : b);
    };
    double el_sum = 0.0;
    for (std::uint32_t v : loop) {
        double el, la;
        coords(glm::dvec3(skin.positions[v]), el, la);
        el_sum += el;
    }
    const double meet = el_sum / double(loop.size()) - 0.1;  // the closing line, a little below the middle
    for (std::uint32_t v : loop) {
        double el, la;
        coords(glm::dvec3(skin.positions[v]), el, la);
        const int b = bin_of(la);
        if (el >= meet) {
            if (!has_up[b] || el > up_rim[b]) up_rim[b] = el;
            has_up[b] = true;
        } else {
            if (!has_low[b] || el < low_rim[b]) low_rim[b] = el;
            has_low[b] = true;
        }
    }
    for (int pass = 0; pass < bins; ++pass)  // fill empty bins from their neighbours
        for (int b = 0; b < bins; ++b) {
            if (!has_up[b]) {
                if (b > 0 && has_up[b - 1]) { up_rim[b] = up_rim[b - 1]; has_up[b] = true; }
                else if (b + 1 < bins && has_up[b + 1]) { up_rim[b] = up_rim[b + 1]; has_up[b] = true; }
            }
            if (!has_low[b]) {
                if (b > 0 && has_low[b - 1]) { low_rim[b] = low_rim[b - 1]; has_low[b] = true; }
                else if (b + 1 < bins && has_low[b + 1]) { low_rim[b] = low_rim[b + 1]; has_low[b] = true; }
            }
        }
    double up_max = 0.0, low_max = 0.0;
    for (int b = 0; b < bins; ++b) {
        if (has_up[b]) up_max = std::max(up_max, up_rim[b] - meet);
        if (has_low[b]) low_max = std::max(low_max, meet - low_rim[b]);
    }
    if (!(up_max > 0.0) || !(low_max > 0.0)) return status::success();
    creature_pseudo upper(ctx), lower(ctx);
    const double reach = 2.4 * double(eye.radius), fade = 0.5;  // radians above the rim over which the turn fades
    const double lat_pad = 0.25 * (lat_max - lat_min);
    for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
        const glm::dvec3 x(skin.positions[v]);
        if (glm::length(x - ctr) > reach || glm::dot(x - ctr, g) <= 0.0) continue;
        double el, la;
        coords(x, el, la);
        const double lat_w = creature_smoothstep(lat_min - lat_pad, lat_min, la) *
                             (1.0 - creature_smoothstep(lat_max, lat_max + lat_pad, la));
        if (lat_w <= 0.0) continue;
        const int b = bin_of(la);
        if (el >= meet && has_up[b]) {
            const double over = el - up_rim[b];
            const double w = (up_rim[b] - meet) / up_max * (1.0 - creature_smoothstep(0.0, fade, over)) * lat_w;
            upper.add(std::uint32_t(v), w);
        } else if (el < meet && has_low[b]) {
            const double under = low_rim[b] - el;
            const double w = (meet - low_rim[b]) / low_max * (1.0 - creature_smoothstep(0.0, fade, under)) * lat_w;
            lower.add(std::uint32_t(v), w);
        }
    }
    upper.desc.name = side > 0 ? "eyelid.upper.L" : "eyelid.upper.R";
    lower.desc.name = side > 0 ? "eyelid.lower.L" : "eyelid.lower.R";
    upper.desc.pivot = lower.desc.pivot = glm::vec3(ctr);
    upper.desc.axis = lower.desc.axis = glm::vec3(axis);
    upper.desc.angle = static_cast<float>(up_max);
    lower.desc.angle = -static_cast<float>(low_max);
    if (!upper.vertices.empty()) out.push_back(std::move(upper));
    if (!lower.vertices.empty()) out.push_back(std::move(lower));
    return status::success();
}

// The jaw: skin below the mouth's line and in front of the joint turns
// about the joint axis (the mirror plane's normal through the joint).
inline status creature_jaw(vector<creature_pseudo>& out, jaw_hinge& hinge, const creature& c, const anatomy& a,
                           float angle, const context& ctx) {
    hinge = jaw_hinge{};
    const mesh& skin = c.welded_skin();  // the tissue runs on the welded skin
    vector<std::uint32_t> loop = ctx.make_vector<std::uint32_t>();
    PELT_TRY(creature_region_loop(loop, c, "mouth", ctx));
    const std::size_t jaw = find_part(a, "bone.mandible");
    if (loop.size() < 6 || jaw == no_part || a.parts[jaw].mesh.positions.empty()) return status::success();
    // The joint: the back end of the mandible, at the mouth's height.
    glm::dvec3 mid(0.0), front(0.0);
    double zmax = -1e30;
    for (std::uint32_t v : loop) {
        const glm::dvec3 p(skin.positions[v]);
        mid += p;
        if (p.z > zmax) { zmax = p.z; front = p; }
    }
    mid /= double(loop.size());
    double zmin = 1e30;
    for (const glm::vec3& p : a.parts[jaw].mesh.positions) zmin = std::min(zmin, double(p.z));
    const glm::dvec3 lateral = glm::dvec3(a.plane.unit_normal());
    const glm::dvec3 pivot(0.0, mid.y, zmin);
    glm::dvec3 fwd = mid - pivot;  // the mouth's line: from the joint through the rim's centre
    fwd -= lateral * glm::dot(fwd, lateral);
    fwd = glm::normalize(fwd);
    const glm::dvec3 down = glm::normalize(glm::cross(lateral, fwd));  // below the mouth's line
    double gap = 0.0;  // how far the lower lip lies below it
    for (std::uint32_t v : loop) gap = std::max(gap, glm::dot(glm::dvec3(skin.positions[v]) - pivot, down));
    gap = std::max(gap, 1e-4);
    creature_pseudo p(ctx);
    const double len = glm::length(front - pivot);
    for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
        const glm::dvec3 r = glm::dvec3(skin.positions[v]) - pivot;
        const double h = glm::dot(r, down), f = glm::dot(r, fwd);
        const double w = creature_smoothstep(0.1 * gap, 0.8 * gap, h) * creature_smoothstep(0.05 * len, 0.35 * len, f);
        p.add(std::uint32_t(v), w);
    }
    p.desc.name = "jaw";
    p.desc.pivot = glm::vec3(pivot);
    p.desc.axis = glm::vec3(glm::cross(fwd, down));  // +angle turns fwd toward down: the jaw drops
    p.desc.angle = angle;
    if (!p.vertices.empty()) {
        hinge.pivot = p.desc.pivot;
        hinge.axis = glm::normalize(p.desc.axis);
        hinge.down = glm::vec3(down);
        hinge.angle = angle;
        out.push_back(std::move(p));
    }
    return status::success();
}

// Nose wings: the skin around the nose opening, each side outward and up.
inline status creature_nose_wings(vector<creature_pseudo>& out, const creature& c, const anatomy& a, const context& ctx) {
    const mesh& skin = c.welded_skin();  // the tissue runs on the welded skin
    vector<std::uint32_t> loop = ctx.make_vector<std::uint32_t>();
    PELT_TRY(creature_region_loop(loop, c, "nose", ctx));
    if (loop.size() < 4) return status::success();
    glm::dvec3 mid(0.0);
    double r = 0.0;
    for (std::uint32_t v : loop) mid += glm::dvec3(skin.positions[v]);
    mid /= double(loop.size());
    for (std::uint32_t v : loop) r = std::max(r, glm::length(glm::dvec3(skin.positions[v]) - mid));
    const glm::vec3 lateral = a.plane.unit_normal();
    for (int side = -1; side <= 1; side += 2) {
        creature_pseudo p(ctx);
        for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
            const glm::dvec3 d = glm::dvec3(skin.positions[v]) - mid;
            const double across = glm::dot(d, glm::dvec3(lateral)) * side;
            if (across <= 0.0) continue;
            p.add(std::uint32_t(v), (1.0 - creature_smoothstep(0.6 * r, 1.8 * r, glm::length(d))) *
                                        creature_smoothstep(0.0, 0.5 * r, across));
        }
        p.desc.name = side > 0 ? "nose_wing.L" : "nose_wing.R";
        p.desc.translation = glm::vec3(lateral * (0.12f * float(r) * float(side)) + glm::vec3(0, 0.05f * float(r), 0));
        if (!p.vertices.empty()) out.push_back(std::move(p));
    }
    return status::success();
}

}  // namespace detail

/// Stage 6: the tissue model over the (fitted) welded skin: one muscle per patch
/// muscle of the anatomy, the pseudo-muscles, and the action-unit table
/// (FACS by muscle names, plus AU26/27 on the jaw, AU43/45/46 on the
/// eyelids, AU9 also on the nose wings). An anatomy without patch muscles gets
/// none (has_tissue false, not an error). The skin's longest boundary (the
/// neck rim) is fixed; the openings move.
inline status grow_creature_tissue(creature& c, const anatomy& a, const creature_options& o, const context& ctx) {
    const mesh& skin = c.welded_skin();  // the tissue runs on the welded skin
    c.has_tissue = false;
    c.jaw = jaw_hinge{};
    c.settle_steps = o.settle_steps;
    c.age_ = 0.0f;
    c.aged_offset.clear();
    c.skin_pose_.clear();
    c.report.aged_features = 0;
    auto fail = [](const status& e) { return detail::creature_stage_error(creature_stage::tissue, e); };
    // The aged face shape (kept when the stage succeeds).
    vector<glm::vec3> aged = ctx.make_vector<glm::vec3>();
    std::size_t aged_features = 0;
    if (o.aged_shape) {
        vector<aged_shape_feature> features = ctx.make_vector<aged_shape_feature>();
        status s = aged_face_features(features, skin, c.region_names.data(), c.region_names.size(), a.plane, o.aging);
        if (s.ok() && !features.empty()) {
            mesh with_normals = skin;
            if (with_normals.normals.size() != with_normals.vertex_count()) s = compute_vertex_normals(with_normals, ctx);
            // the sunken cheeks stay out of the eyeballs
            sphere eyes[2];
            std::size_t eye_count = 0;
            for (const char* name : {"organ.eye.L", "organ.eye.R"}) {
                const std::size_t part = find_part(a, name);
                if (part != no_part && !a.parts[part].spheres.empty() && a.parts[part].spheres[0].radius > 0.0f)
                    eyes[eye_count++] = a.parts[part].spheres[0];
            }
            if (s.ok())
                s = aged_shape_displacement(aged, with_normals, features.data(), features.size(), eyes, eye_count);
        }
        if (!s.ok()) return fail(s);
        aged_features = features.size();
    }
    if (a.muscles.empty()) {
        if (!aged.empty()) c.skin_pose_.assign(c.skin.positions.begin(), c.skin.positions.end());
        c.aged_offset = std::move(aged);
        c.report.aged_features = aged_features;
        return status::success();
    }
    vector<muscle_desc> descs = ctx.make_vector<muscle_desc>();
    for (const muscle_sheet& m : a.muscles) {
        status s = validate(m);
        if (!s.ok()) return fail(s);
        muscle_desc d;
        d.name = m.name.c_str();
        d.control = m.control.data();
        d.count_u = m.count_u;
        d.count_v = m.count_v;
        d.ends_u = spline_ends::clamped;
        d.ends_v = m.closed_v ? spline_ends::closed : spline_ends::clamped;
        d.fibers = muscle_axis::u;
        d.anchor = m.anchor;
        d.max_contraction = m.max_contraction;
        d.thickness = m.thickness;
        d.influence_radius = m.influence_radius;
        d.influence_depth = m.influence_depth;
        descs.push_back(d);
    }
    vector<detail::creature_pseudo> pseudo(ctx.allocator_for<detail::creature_pseudo>());
    jaw_hinge hinge;
    status s = detail::creature_jaw(pseudo, hinge, c, a, o.jaw_open_angle, ctx);
    if (s.ok()) s = detail::creature_eyelids(pseudo, c, a, 1, ctx);
    if (s.ok()) s = detail::creature_eyelids(pseudo, c, a, -1, ctx);
    if (s.ok()) s = detail::creature_nose_wings(pseudo, c, a, ctx);
    if (!s.ok()) return fail(s);
    vector<pseudo_muscle_desc> pd = ctx.make_vector<pseudo_muscle_desc>();
    for (detail::creature_pseudo& p : pseudo) {
        p.desc.vertices = p.vertices.data();
        p.desc.weights = p.weights.data();
        p.desc.count = p.vertices.size();
        pd.push_back(p.desc);
    }
    // The action-unit table: FACS by name for the muscles, then the pseudo-muscles.
    vector<au_muscle> rows = ctx.make_vector<au_muscle>();
    {
        std::size_t n = 0;
        const facs_muscle_row* t = facs_muscle_table(&n);
        for (std::size_t k = 0; k < n; ++k) {
            if (t[k].au == 43 || t[k].au == 45 || t[k].au == 46) continue;  // the lids are pseudo-muscles here
            for (std::size_t m = 0; m < descs.size(); ++m)
                if (detail::muscle_name_matches(descs[m].name, t[k].muscle))
                    rows.push_back({t[k].au, static_cast<std::uint32_t>(m), t[k].weight});
        }
        for (std::size_t k = 0; k < pd.size(); ++k) {
            const std::uint32_t id = static_cast<std::uint32_t>(descs.size() + k);
            const char* nm = pd[k].name;
            if (std::strcmp(nm, "jaw") == 0) {
                hinge.actuator = id;
                rows.push_back({26, id, 0.6f});
                rows.push_back({27, id, 1.0f});
                rows.push_back({25, id, 0.15f});
            } else if (std::strncmp(nm, "eyelid.", 7) == 0) {
                rows.push_back({45, id, 1.0f});
                rows.push_back({46, id, std::strstr(nm, ".L") ? 1.0f : 0.0f});
                rows.push_back({43, id, 0.85f});
            } else if (std::strncmp(nm, "nose_wing.", 10) == 0) {
                rows.push_back({9, id, 0.5f});  // the nose wrinkler lifts and flares the wings
            }
        }
    }
    // Fixed: the longest boundary loop (the neck rim).
    vector<std::uint8_t> fixed = ctx.make_vector<std::uint8_t>(skin.vertex_count(), std::uint8_t(0));
    {
        boundary_loops loops(ctx);
        auto topo = analyze_topology(view_of(skin), &loops, ctx);
        if (!topo) return fail(topo.error());
        // The neck rim: the loop furthest back (the mouth's loop may be longer).
        std::size_t best = loops.size();
        double back = std::numeric_limits<double>::infinity();
        for (std::size_t l = 0; l < loops.size(); ++l) {
            double z = 0.0;
            for (std::size_t k = 0; k < loops.loop_size(l); ++k) z += double(skin.positions[loops.loop(l)[k]].z);
            z /= double(std::max<std::size_t>(1, loops.loop_size(l)));
            if (z < back) {
                back = z;
                best = l;
            }
        }
        if (best < loops.size())
            for (std::size_t k = 0; k < loops.loop_size(best); ++k) fixed[loops.loop(best)[k]] = 1;
    }
    tissue_setup ts;
    ts.skin = view_of(skin);
    ts.muscles = descs.data();
    ts.muscle_count = descs.size();
    ts.fixed = fixed.data();
    ts.fix_boundary = false;
    ts.membrane = o.membrane;
    ts.action_units = rows.data();
    ts.action_unit_count = rows.size();
    ts.pseudo_muscles = pd.data();
    ts.pseudo_muscle_count = pd.size();
    ts.allow_unbound_muscles = true;  // deep muscles (temporalis, digastricus) may lie beyond the skin's reach
    ts.zone_radius = o.tissue_zone_radius;
    auto t = tissue_model::create(ts, ctx);
    if (!t) return fail(t.error());
    // The lips follow the mouth's rim ring by ring: every tube vertex moves
    // with the rim vertex nearest to its ring's centre, so a ring's cross
    // section moves as a whole and the tube does not crumple.
    vector<std::uint32_t> anchor = ctx.make_vector<std::uint32_t>();
    if (c.has_lips) {
        vector<std::uint32_t> loop = ctx.make_vector<std::uint32_t>();
        s = detail::creature_region_loop(loop, c, "mouth", ctx);
        if (!s.ok()) return fail(s);
        if (loop.empty())
            for (std::size_t v = 0; v < skin.vertex_count(); ++v) loop.push_back(std::uint32_t(v));
        auto nearest = [](const glm::vec3* pts, const std::uint32_t* ids, std::size_t n, const glm::vec3& q) {
            std::size_t best_k = 0;
            float best = std::numeric_limits<float>::infinity();
            for (std::size_t k = 0; k < n; ++k) {
                const glm::vec3 d = pts[ids ? ids[k] : k] - q;
                const float dd = glm::dot(d, d);
                if (dd < best) {
                    best = dd;
                    best_k = k;
                }
            }
            return best_k;
        };
        const vector<glm::vec3>& centre = c.lips.centerline;
        vector<std::uint32_t> ring_anchor = ctx.make_vector<std::uint32_t>(centre.size(), 0u);
        for (std::size_t r = 0; r < centre.size(); ++r)
            ring_anchor[r] = loop[nearest(skin.positions.data(), loop.data(), loop.size(), centre[r])];
        anchor.resize(c.lips.tube.positions.size());
        for (std::size_t i = 0; i < anchor.size(); ++i) {
            const glm::vec3& q = c.lips.tube.positions[i];
            anchor[i] = centre.empty() ? loop[nearest(skin.positions.data(), loop.data(), loop.size(), q)]
                                       : ring_anchor[nearest(centre.data(), nullptr, centre.size(), q)];
        }
    }
    c.tissue = std::move(*t);
    c.jaw = hinge;
    c.lip_anchor = std::move(anchor);
    // The eyeballs: skin within 2.5 radii of one never enters it.
    for (int e = 0; e < 2; ++e) {
        c.eyes[e] = sphere{};
        c.eye_vertices[e].clear();
        const std::size_t part = find_part(a, e == 0 ? "organ.eye.L" : "organ.eye.R");
        if (part == no_part || a.parts[part].spheres.empty()) continue;
        c.eyes[e] = a.parts[part].spheres[0];
        for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
            const float l = glm::length(skin.positions[v] - c.eyes[e].center);
            if (l < 2.5f * c.eyes[e].radius && l >= c.eyes[e].radius) c.eye_vertices[e].push_back(std::uint32_t(v));
        }
    }
    c.lip_positions.assign(c.lips.tube.positions.begin(), c.lips.tube.positions.end());
    c.skin_pose_.assign(c.skin.positions.begin(), c.skin.positions.end());
    c.aged_offset = std::move(aged);
    c.report.aged_features = aged_features;
    c.has_tissue = true;
    c.report.muscles = c.tissue.muscle_count();
    c.report.pseudo_muscles = c.tissue.pseudo_muscle_count();
    std::size_t bound = 0;
    for (std::size_t m = 0; m < c.tissue.muscle_count(); ++m) bound += c.tissue.binding_count(m);
    c.report.bound_vertices = bound;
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
    if (o.uv_atlas) PELT_TRY(run(creature_stage::atlas, [&] { return grow_creature_atlas(c, o, ctx); }));
    if (o.fur) PELT_TRY(run(creature_stage::fur, [&] { return grow_creature_fur(c, o, a.unit_scale, ctx); }));
    if (o.wrinkles) PELT_TRY(run(creature_stage::wrinkles, [&] { return grow_creature_wrinkles(c, a, o, ctx); }));
    if (o.tissue) PELT_TRY(run(creature_stage::tissue, [&] { return grow_creature_tissue(c, a, o, ctx); }));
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
