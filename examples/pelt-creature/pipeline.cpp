// pelt-creature stages: the anatomy (built in or from a file), then
// pelt::grow_creature (skin, warm towel, lips, fur, wrinkles), the expression
// and age asked for, and the glTF file. Each stage is timed (progress on
// stderr) and reported.
#include "pipeline.hpp"

#include "anatomy_io.hpp"
#include "morph.hpp"

#include <pelt/creature.hpp>
#include <pelt/io/gltf.hpp>
#include <pelt/io/recipe_json.hpp>
#include <pelt/pelt.hpp>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <string>

namespace creature {

namespace {

struct failure {
    int code = exit_ok;
    std::string message;
};

int code_for(const pelt::status& s) {
    switch (s.code()) {
        case pelt::errc::io_error: return exit_input;
        case pelt::errc::parse_error: return exit_input;
        default: return exit_pipeline;
    }
}

std::string fmt(const char* f, double a) {
    char buf[128];
    std::snprintf(buf, sizeof(buf), f, a);
    return buf;
}

// The command's options over the library's defaults (the built-in
// creature's when no anatomy file is given).
pelt::creature_options creature_options_for(const options& o, const pelt::creature_params& cp) {
    pelt::creature_options co = o.anatomy_file.empty() ? pelt::builtin_creature_options(cp) : pelt::creature_options{};
    co.skin.subdivision_levels = o.subdiv;
    if (o.step_given) co.towel.step = o.step;
    if (o.threshold_given) co.towel.threshold = o.threshold;
    co.towel.max_iterations = o.max_iterations;
    co.fit.strict = o.strict;
    co.fit.allow_defects = o.allow_defects;
    co.lips = o.lips;
    co.fur = o.fur;
    co.shells.layers = static_cast<std::size_t>(o.fur_layers);
    co.shells.length = o.fur_length;
    co.shells.comb_direction = glm::vec3(o.fur_comb[0], o.fur_comb[1], o.fur_comb[2]);
    co.fur_textures.strands.width = co.fur_textures.strands.height = static_cast<std::uint32_t>(o.texture_size);
    co.fur_textures.strands.seed = o.seed;
    co.wrinkle.texture_size = static_cast<std::uint32_t>(o.texture_size);
    co.uv_atlas = !o.planar_uvs;
    co.atlas.texture_size = static_cast<std::uint32_t>(o.texture_size);
    co.atlas.padding = std::min<std::uint32_t>(co.atlas.padding, (co.atlas.texture_size - 1) / 4);
    co.wrinkle.seed = o.seed;
    return co;
}

// Progress and report rows as grow_creature finishes each stage.
struct stage_printer {
    const options* o;
    progress* prog;
    report* rep;
    double unit = 1.0;
    float threshold = 0.0f;
    pelt::creature_stage current = pelt::creature_stage::skin;
    bool running = false;
};

void report_fit(report& rep, const pelt::creature& c, double unit, float threshold) {
    const pelt::warm_towel_report& r = c.report.towel;
    rep.count("warm towel", "inflate_iterations", "inflate iterations", static_cast<unsigned long long>(r.inflate_iterations));
    rep.count("warm towel", "deflate_iterations", "deflate iterations", static_cast<unsigned long long>(r.deflate_iterations));
    rep.length_mm("warm towel", "max_distance_m", "max distance", r.max_distance * unit);
    rep.length_mm("warm towel", "mean_distance_m", "mean distance", r.mean_distance * unit);
    rep.length_mm("warm towel", "p95_distance_m", "95th percentile distance", r.p95_distance * unit);
    rep.length_mm("warm towel", "threshold_m", "threshold", threshold * unit);
    rep.count("warm towel", "unreachable_vertices", "vertices above threshold", r.unreachable_vertices);
    if (r.unreachable_vertices) {
        char buf[200];
        std::snprintf(buf, sizeof(buf), "%zu over gaps, %zu at the iteration cap, %zu held by self-contact, %zu held "
                      "for containment, %zu too coarse", r.spans_gap, r.iteration_cap,
                      r.blocked_by_self_intersection, r.held_for_containment, r.too_coarse);
        rep.text("warm towel", "unreachable_reasons", "  of which", buf);
    }
    rep.count("warm towel", "penetrations", "penetrations", r.penetrations);
    rep.count("warm towel", "self_intersections", "self-intersections", r.self_intersections);
    rep.count("warm towel", "uncontained_points", "anatomy points outside", r.uncontained_points);
    rep.number("warm towel", "min_angle_deg", "min triangle angle", r.min_angle_deg, "deg", 2);
    rep.number("warm towel", "max_aspect", "max aspect ratio", r.max_aspect, "", 2);
    // the skin the later stages grow on (the remeshed fit has its own triangles;
    // a rejected fit leaves the skin stage's)
    rep.count("warm towel", "fitted_triangles", "skin triangles after the fit", c.skin.triangle_count());
    const pelt::towel_remesh_report& m = c.report.towel_remesh;
    if (m.first_triangles) {
        rep.count("warm towel", "remesh_rounds", "remesh and refit rounds", static_cast<unsigned long long>(m.rounds));
        rep.number("warm towel", "first_fit_min_angle_deg", "first fit: min triangle angle", m.first_min_angle_deg,
                   "deg", 2);
        rep.length_mm("warm towel", "first_fit_max_distance_m", "first fit: max distance", m.first_max_distance * unit);
        if (m.dropped_round)
            rep.note("warm towel: remesh round " + std::to_string(m.dropped_round) + " taken back (" + m.dropped_reason + ")");
    }
    switch (c.report.fit) {
        case pelt::fit_verdict::accepted_with_defects:
            rep.note(std::string("DEFECTIVE SKIN written because of --allow-defects: ") + c.report.fit_message);
            break;
        case pelt::fit_verdict::rejected_defects:
        case pelt::fit_verdict::rejected_iteration_cap:
            rep.text("warm towel", "fit", "fit", "rejected, the unfitted bottom-up skin is written");
            rep.note(std::string("warm towel fit rejected: ") + c.report.fit_message +
                     "; the skin written is the subdivided bottom-up skin, not fitted to the anatomy "
                     "(--strict fails instead, --allow-defects writes the defective fit)");
            break;
        default: break;
    }
}

void on_stage(void* user, pelt::creature_stage stage, bool finished, const pelt::creature& c) {
    stage_printer& p = *static_cast<stage_printer*>(user);
    report& rep = *p.rep;
    if (!finished) {
        p.current = stage;
        p.running = true;
        p.prog->begin(pelt::creature_stage_name(stage));
        return;
    }
    p.running = false;
    switch (stage) {
        case pelt::creature_stage::skin:
            rep.count("skin", "feature_points", "feature points", c.report.skin.feature_points);
            rep.count("skin", "vertices", "skin vertices", c.skin.vertex_count());
            rep.count("skin", "triangles", "skin triangles", c.skin.triangle_count());
            rep.stage("skin", p.prog->end(format_count(c.skin.triangle_count()) + " triangles"),
                      "feature points, Delaunay, subdivision");
            break;
        case pelt::creature_stage::fit: {
            report_fit(rep, c, p.unit, p.threshold);
            const pelt::warm_towel_report& r = c.report.towel;
            const bool kept = c.report.fit == pelt::fit_verdict::accepted || c.report.fit == pelt::fit_verdict::accepted_with_defects;
            rep.stage("warm towel",
                      p.prog->end(kept ? std::to_string(r.inflate_iterations + r.deflate_iterations) + " iterations, max " +
                                             fmt("%.2f mm", r.max_distance * p.unit * 1000.0)
                                       : std::string("fit rejected, unfitted bottom-up skin kept")),
                      c.report.towel_remesh.first_triangles ? "inflate, deflate, remesh, refit" : "inflate, deflate");
            break;
        }
        case pelt::creature_stage::lips: {
            std::string note;
            if (!c.has_lips) {
                note = "no mouth opening";
                rep.note("the skin has no boundary loop labelled 'mouth': no lips grown");
            } else {
                rep.count("lips", "spheres", "lip spheres", c.report.lip_spheres);
                rep.count("lips", "triangles", "lip triangles", c.lips.tube.triangle_count());
                note = std::to_string(c.report.lip_spheres) + " spheres along " +
                       std::to_string(c.report.mouth_loop_vertices) + " mouth vertices";
            }
            rep.stage("lips", p.prog->end(note), "spheres on the mouth loop, tube envelope");
            break;
        }
        case pelt::creature_stage::face: {
            std::string note;
            if (c.has_eyes) {
                rep.length_mm("eyes", "radius_m", "eyeball radius", c.eye_l.ball.radius * p.unit);
                note = "eyeballs";
            } else {
                rep.note("the anatomy has no eye.L / eye.R spheres: no eyeballs written");
            }
            if (c.has_mouth) {
                rep.count("mouth", "triangles", "mouth interior triangles", c.mouth_cavity.triangle_count());
                note += std::string(note.empty() ? "" : ", ") + "mouth interior, teeth, tongue";
            }
            rep.stage("eyes and mouth", p.prog->end(note.empty() ? std::string("none") : note), "eyeballs, mouth cavity");
            break;
        }
        case pelt::creature_stage::atlas: {
            const pelt::uv_atlas_report& a = c.report.atlas;
            rep.count("atlas", "charts", "UV charts", a.charts);
            rep.number("atlas", "coverage", "texture coverage", 100.0 * a.coverage, "%", 1);
            rep.number("atlas", "density_spread", "texel density spread (p95/p5)", a.density_spread, "x", 2);
            rep.count("atlas", "seam_vertices", "vertices added on seams", a.output_vertices - a.welded_vertices);
            rep.stage("UV atlas", p.prog->end(std::to_string(a.charts) + " charts, " + fmt("%.0f%% covered", 100.0 * a.coverage)),
                      "seams where least seen, LSCM + ARAP, packing");
            break;
        }
        case pelt::creature_stage::fur:
            rep.count("fur", "fins", "fins", c.report.fins);
            rep.count("fur", "layers", "shells", c.shells.layer_count());
            rep.length_mm("fur", "length_m", "fur length", p.o->fur_length);
            rep.count("fur", "triangles", "shell triangles", c.shells.layer_count() * c.skin.triangle_count());
            rep.stage("fur", p.prog->end(std::to_string(c.shells.layer_count()) + " shells"), "shells, strand map, mask");
            break;
        case pelt::creature_stage::wrinkles: {
            std::string note = c.has_wrinkles ? std::to_string(c.report.furrows) + " furrows" : std::string("none");
            if (c.report.furrows_dropped) note += ", " + std::to_string(c.report.furrows_dropped) + " dropped";
            if (c.has_wrinkles) {
                rep.count("wrinkles", "furrows", "furrows drawn", c.report.furrows);
                rep.count("wrinkles", "furrows_dropped", "furrows dropped", c.report.furrows_dropped);
                rep.count("wrinkles", "furrows_crossing_seams", "furrows across a UV seam", c.report.furrows_crossing_seams);
            }
            rep.stage("wrinkles", p.prog->end(note), "furrow layout, microstructure, runtime");
            break;
        }
        case pelt::creature_stage::tissue:
            rep.count("tissue", "muscles", "patch muscles", c.report.muscles);
            rep.count("tissue", "pseudo_muscles", "pseudo-muscles", c.report.pseudo_muscles);
            rep.count("tissue", "bindings", "skin bindings", c.report.bound_vertices);
            rep.stage("tissue", p.prog->end(c.has_tissue ? std::to_string(c.report.muscles) + " muscles, " +
                                                               std::to_string(c.report.pseudo_muscles) + " pseudo-muscles"
                                                         : std::string("no patch muscles")),
                      "patch muscles, pseudo-muscles, skin membrane");
            break;
    }
}

// The expression and age asked for, held for a second so the plastic model
// sees them; returns the stage note.
bool express(pelt::creature& c, const options& o, std::string& note, std::string& error) {
    const bool asked = !o.expression.empty() || o.age >= 0.0f;
    if (c.skin.uvs.size() != c.skin.vertex_count()) {
        note = "the skin has no UVs: no color map";
        return true;
    }
    if (!c.has_wrinkles) {
        note = asked ? "no eye regions on the skin: wrinkles skipped" : "plain skin tone";
        return true;
    }
    std::string aus;
    for (const action_unit_setting& e : o.expression) {
        pelt::status s = c.set_action_unit(e.number, e.intensity);
        if (!s.ok()) {
            error = s.message();
            return false;
        }
        char buf[32];
        std::snprintf(buf, sizeof(buf), "%sAU%d=%.2g", aus.empty() ? "" : ",", e.number, double(e.intensity));
        aus += buf;
    }
    // Years to pelt's age in [0, 1]: no age wrinkles before 20, fully aged at 90.
    const float age01 = o.age < 0.0f ? 0.0f : std::min(1.0f, std::max(0.0f, (o.age - 20.0f) / 70.0f));
    // The age wrinkles, and the aged face shape when the creature has one.
    pelt::status s = c.set_age(age01);
    // The tissue settles into the expression (the skin moves), the units
    // ramping up over the first half of the steps as in the morph targets
    // (creature::action_units_displacement: a sudden full contraction can
    // snap buckled skin through to its inward side), then the expression is
    // held for a second for the wrinkles' plastic model.
    if (s.ok() && c.has_tissue && !o.expression.empty()) {
        const std::uint32_t steps = c.settle_steps, ramp = std::max<std::uint32_t>(1u, steps / 2);
        for (std::uint32_t k = 0; k < steps && s.ok(); ++k) {
            if (k < ramp)
                for (const action_unit_setting& e : o.expression)
                    if (s.ok()) s = c.set_action_unit(e.number, e.intensity * float(k + 1) / float(ramp));
            if (s.ok()) s = c.update(0.0f);
        }
    }
    if (s.ok()) s = c.wrinkles.update(1.0f);
    if (!s.ok()) {
        error = s.message();
        return false;
    }
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%zu furrows%s, %s, age %s", c.report.furrows,
                  c.report.furrows_dropped ? (", " + std::to_string(c.report.furrows_dropped) + " dropped").c_str() : "",
                  aus.empty() ? "neutral" : aus.c_str(), o.age < 0.0f ? "not set" : std::to_string(int(o.age)).c_str());
    note = buf;
    return true;
}

// The wrinkle runtime's set-up as data (examples/common/wrinkle_description.hpp),
// what pelt::grow_creature_wrinkles gave pelt::make_face_wrinkle_runtime: the
// base colour by region, the kept furrows' pieces drawn on the surface, their
// action units. False (and a note) when the creature has none to describe.
bool describe_wrinkles(wrinkle_setup& out, const pelt::creature& c, const pelt::creature_options& co, const options& o,
                       const pelt::context& ctx, std::string& note) {
    const pelt::face_furrow_layout& layout = c.furrows;
    if (!c.has_wrinkles || !layout.drawn() || co.wrinkle.drive != pelt::wrinkle_drive::action_units) {
        note = c.has_wrinkles ? "furrows drawn by UV points (planar UVs): the viewer shows the baked color map"
                              : "no wrinkles";
        return false;
    }
    const std::uint32_t size = co.wrinkle.texture_size;
    wrinkle_desc::description& d = out.description;
    d.size = size;
    d.tile = pelt::runtime_params{}.tile_size;
    d.micro_edge = std::max(8.0f, float(size) / 24.0f);  // as make_face_wrinkle_runtime
    d.micro_seed = co.wrinkle.seed;
    d.micro_scale = co.wrinkle.micro_scale;
    // The base colour by region, rasterized on the atlas as grow_creature_wrinkles does.
    {
        const pelt::mesh& welded = c.welded_skin();
        pelt::skin_color_options sco = co.skin_color;
        sco.raster.width = sco.raster.height = size;
        pelt::vector<glm::vec3> colors = ctx.make_vector<glm::vec3>();
        pelt::status s = pelt::skin_vertex_colors(colors, welded, c.region_names.data(), c.region_names.size(), sco, ctx);
        std::vector<glm::vec3> per_skin(c.skin.vertex_count());
        if (s.ok())
            for (std::size_t v = 0; v < per_skin.size(); ++v) per_skin[v] = colors[c.welded_index(v)];
        pelt::uv_raster_options ro = sco.raster;
        ro.background = sco.base;
        if (s.ok()) s = pelt::rasterize_vertex_colors(out.base, pelt::view_of(c.skin), per_skin.data(), ro, ctx);
        if (!s.ok()) {
            note = std::string("base colour: ") + s.message();
            return false;
        }
    }
    // Kept furrows in layout order (the runtime's furrow k), their pieces and action units.
    std::vector<std::size_t> plan_of;
    std::vector<wrinkle_desc::piece*> pieces;
    std::vector<const float*> values;
    for (std::size_t f = 0; f < layout.furrows.size(); ++f) {
        const pelt::face_furrow& p = layout.furrows[f];
        if (!p.kept) continue;
        wrinkle_desc::furrow fw;
        fw.name = p.name;
        fw.depth = p.depth;
        fw.rest = 0.0f;
        for (std::size_t k = 0; k < p.piece_count; ++k) {
            wrinkle_desc::piece pc;
            pc.rect = layout.pieces[p.first_piece + k].rect;
            fw.pieces.push_back(pc);
        }
        d.furrows.push_back(std::move(fw));
        plan_of.push_back(f);
    }
    for (std::size_t k = 0; k < d.furrows.size(); ++k) {
        const pelt::face_furrow& p = layout.furrows[plan_of[k]];
        for (std::size_t i = 0; i < d.furrows[k].pieces.size(); ++i) {
            pieces.push_back(&d.furrows[k].pieces[i]);
            values.push_back(layout.pieces[p.first_piece + i].values.data());
        }
    }
    pelt::status s = wrinkle_desc::pack_stamps(out.stamps, pieces, values, size);
    if (!s.ok()) {
        note = std::string("stamps: ") + s.message();
        return false;
    }
    std::vector<int> aus;
    for (std::size_t f : plan_of)
        for (std::size_t a = 0; a < layout.furrows[f].au_count; ++a) aus.push_back(layout.furrows[f].aus[a]);
    std::sort(aus.begin(), aus.end());
    aus.erase(std::unique(aus.begin(), aus.end()), aus.end());
    for (int au : aus)
        for (std::size_t k = 0; k < plan_of.size(); ++k) {
            const pelt::face_furrow& p = layout.furrows[plan_of[k]];
            for (std::size_t a = 0; a < p.au_count; ++a)
                if (p.aus[a] == au) d.bindings.push_back({au, static_cast<std::uint32_t>(k), p.au_weights[a]});
        }
    if (d.furrows.size() != c.wrinkles.furrow_count() || pieces.size() != c.wrinkles.piece_count()) {
        note = "the furrow layout does not match the runtime's furrows";
        return false;
    }
    for (const action_unit_setting& e : o.expression) d.baked_units.push_back({e.number, 0, e.intensity});
    d.baked_age_years = o.age;
    s = wrinkle_desc::bake_maps(out.maps, d, out.base, out.stamps, ctx);
    if (!s.ok()) {
        note = std::string("wrinkle maps: ") + s.message();
        return false;
    }
    char buf[200];
    std::snprintf(buf, sizeof(buf), "%zu furrows, %zu pieces in a %ux%u stamp texture; %zu height channels in %zu maps",
                  d.furrows.size(), pieces.size(), out.stamps.width, out.stamps.height, out.maps.channels.size(),
                  out.maps.heights.size());
    note = buf;
    return true;
}

}  // namespace

int pipeline_stage_count(const options& o) {
    int n = 4;  // anatomy, skin, warm towel, write
    if (o.lips) ++n;
    ++n;  // eyes and mouth
    if (!o.planar_uvs) ++n;  // UV atlas
    if (o.fur) ++n;
    ++n;  // wrinkles / color
    ++n;  // tissue
    ++n;  // expression (color map, posed skin)
    if (o.morph_targets) ++n;
    return n;
}

pipeline_outcome run_pipeline(const std::string& glb_path, const options& o, const pelt::context& ctx, progress& prog,
                              report& rep) {
    pipeline_outcome out;
    auto stop = [&](const failure& f) {
        prog.end("failed");
        out.exit_code = f.code;
        out.message = f.message;
        return out;
    };

    // ---------------------------------------------------------------- anatomy
    prog.begin("anatomy");
    pelt::creature_params cp;
    cp.seed = o.seed;
    cp.size = o.size;
    cp.snout_length = o.snout_length;
    cp.ear_size = o.ear_size;
    cp.eye_spacing = o.eye_spacing;
    pelt::anatomy anatomy(ctx);
    pelt::skin_recipe recipe(ctx);
    std::string anatomy_source;
    if (!o.recipe_file.empty()) {
        auto r = pelt::read_skin_recipe_file(o.recipe_file.c_str(), ctx);
        if (!r) return stop({exit_input, std::string("--recipe: ") + r.error().message()});
        recipe = std::move(*r);
    }
    if (o.anatomy_file.empty()) {
        auto a = pelt::make_builtin_creature(cp, ctx);
        if (!a) return stop({exit_pipeline, std::string("built-in creature: ") + a.error().message()});
        anatomy = std::move(*a);
        anatomy_source = "built-in creature (seed " + std::to_string(o.seed) + ")";
    } else {
        std::string error;
        std::string note;
        if (!load_anatomy(anatomy, o.anatomy_file, o.units, ctx, error, note)) return stop({exit_input, error});
        anatomy_source = o.anatomy_file;
        if (!note.empty()) rep.text("anatomy", "units", "units", note);
    }
    pelt::status v = pelt::validate(anatomy);
    if (!v.ok()) return stop({o.anatomy_file.empty() ? exit_pipeline : exit_input, "anatomy: " + std::string(v.message())});
    if (o.recipe_file.empty()) {
        if (o.anatomy_file.empty()) {
            recipe = pelt::builtin_creature_recipe(cp, ctx);
        } else {
            // No recipe: derive one from the part names and kinds. Files other than
            // pelt's anatomy JSON carry no mirror plane: it is fitted (bilateral .L/.R
            // pairs, else the best axis plane).
            const std::string& f = o.anatomy_file;
            if (f.size() < 5 || f.compare(f.size() - 5, 5, ".json") != 0) {
                auto plane = pelt::fit_mirror_plane(anatomy);
                if (!plane) return stop({exit_input, "--anatomy " + o.anatomy_file + ": " + plane.error().message()});
                anatomy.plane = *plane;
            }
            auto r = pelt::default_recipe(anatomy, {}, ctx);
            if (!r)
                return stop({exit_input, "--anatomy " + o.anatomy_file +
                                             ": no --recipe given and none could be derived from its part names: " +
                                             r.error().message()});
            recipe = std::move(*r);
            rep.text("anatomy", "recipe", "recipe", "derived from the part names");
        }
    }
    if (!o.write_recipe.empty()) out.recipe_json = pelt::write_skin_recipe_json(recipe);
    std::size_t anatomy_triangles = 0;
    for (const pelt::anatomy_part& p : anatomy.parts) anatomy_triangles += p.mesh.triangle_count();
    rep.text("anatomy", "source", "source", anatomy_source);
    rep.count("anatomy", "parts", "parts", anatomy.parts.size());
    rep.stage("anatomy", prog.end(std::to_string(anatomy.parts.size()) + " parts"), anatomy_source);

    // ------------------------------------- skin, warm towel, lips, fur, wrinkles
    pelt::creature_options co = creature_options_for(o, cp);
    // Command-line lengths are meters; the library's step and threshold are anatomy units.
    co.towel.step /= anatomy.unit_scale;
    co.towel.threshold /= anatomy.unit_scale;
    stage_printer printer{&o, &prog, &rep, anatomy.unit_scale, co.towel.threshold};
    co.on_stage = &on_stage;
    co.on_stage_user = &printer;
    co.towel.progress = [](void* user, int iteration, float max_distance) {
        char buf[96];
        std::snprintf(buf, sizeof(buf), "iteration %d, max distance %.3f", iteration, double(max_distance));
        static_cast<progress*>(user)->update(buf);
    };
    co.towel.progress_user = &prog;
    auto grown = pelt::grow_creature(anatomy, recipe, co, ctx);
    if (!grown) {
        const pelt::status& e = grown.error();
        const int code = printer.current == pelt::creature_stage::skin ? code_for(e) : exit_pipeline;
        return stop({code, e.message()});
    }
    pelt::creature& c = *grown;
    {
        std::string note, error;
        prog.begin("expression");
        if (!express(c, o, note, error)) return stop({exit_pipeline, "expression: " + error});
        rep.stage("expression", prog.end(note), note);
    }
    // The skin's displacement for every supported action unit (the morph targets).
    action_unit_displacements aud;
    morph_options mo;
    const bool posed = c.has_tissue && !o.expression.empty();
    // --age moves the skin toward its aged shape: the file's rest face is the
    // aged one, and the morph targets (deltas) play on it.
    const bool aged = c.age() > 0.0f && !c.aged_offset.empty();
    const bool morph = o.morph_targets && c.has_tissue && !posed;
    if (o.morph_targets) {
        prog.begin("morph targets");
        std::string error, note;
        if (morph) {
            if (!compute_action_unit_displacements(aud, c, mo, anatomy.unit_scale, error))
                return stop({exit_pipeline, "morph targets: " + error});
            note = std::to_string(aud.aus.size()) + " action units";
            std::string unused;
            for (int au : aud.unsupported_moving_nothing) unused += (unused.empty() ? "AU" : ", AU") + std::to_string(au);
            if (!unused.empty())
                rep.note("action units tied to muscles that move no skin vertex (no morph target): " + unused);
            if (o.morph_error) {
                std::vector<expression_error> errors;
                if (!linear_combination_errors(errors, c, aud, mo, anatomy.unit_scale, error))
                    return stop({exit_pipeline, "morph targets: " + error});
                for (const expression_error& e : errors) {
                    char text[160], js[200];
                    std::snprintf(text, sizeof(text), "max %.2f mm, mean %.3f mm over %zu vertices (largest displacement %.2f mm)",
                                  e.max_m * anatomy.unit_scale * 1e3, e.mean_m * anatomy.unit_scale * 1e3, e.vertices,
                                  e.largest_m * anatomy.unit_scale * 1e3);
                    std::snprintf(js, sizeof(js), "{\"max_m\": %.6g, \"mean_m\": %.6g, \"vertices\": %zu, \"largest_m\": %.6g}",
                                  e.max_m * anatomy.unit_scale, e.mean_m * anatomy.unit_scale, e.vertices,
                                  e.largest_m * anatomy.unit_scale);
                    rep.add("morph error", e.name.c_str(), e.name.c_str(), text, js);
                }
                note += ", linear error of " + std::to_string(errors.size()) + " expressions";
            }
        } else if (posed) {
            note = "none: --expression poses the skin";
            rep.note("--expression writes the posed face without morph targets (they are deltas from the rest face)");
        } else {
            note = "none: no tissue model";
        }
        rep.stage("morph targets", prog.end(note), "tissue model, one action unit at a time");
    }
    char hash[24];
    std::snprintf(hash, sizeof(hash), "%016" PRIx64, pelt::creature_skin_hash(c.skin));
    rep.add("skin", "hash", "skin hash", hash, std::string("\"") + hash + "\"");

    // ---------------------------------------------------------------- glTF
    prog.begin("write glTF");
    {
        pelt::scene sc(ctx);
        std::string error;
        const bool color = c.has_wrinkles && !c.wrinkles.color().empty();
        // The skin and lips as the tissue model posed them (the rest skin without an expression).
        pelt::mesh posed_skin(ctx), posed_lips(ctx);
        if (posed || aged) {
            // Normals from the welded skin, so the atlas's seams do not show in the shading.
            pelt::status s = c.posed_skin(posed_skin, ctx);
            if (!s.ok()) return stop({exit_pipeline, std::string("posed skin: ") + s.message()});
            if (c.has_lips && c.lip_positions.size() == c.lips.tube.positions.size()) {
                posed_lips = c.lips.tube;
                posed_lips.positions.assign(c.lip_positions.begin(), c.lip_positions.end());
                s = pelt::compute_vertex_normals(posed_lips, ctx);
                if (!s.ok()) return stop({exit_pipeline, std::string("posed lips: ") + s.message()});
            }
        }
        const bool moved_lips = (posed || aged) && !posed_lips.positions.empty();
        scene_inputs in{anatomy, posed || aged ? posed_skin : c.skin,
                        c.has_lips ? (moved_lips ? &posed_lips : &c.lips.tube) : nullptr, c.has_fur ? &c.shells : nullptr,
                        c.has_fur ? &c.fur : nullptr, color ? &c.wrinkles.color() : nullptr, o,
                        c.has_eyes ? &c.eye_l : nullptr, c.has_eyes ? &c.eye_r : nullptr,
                        c.has_eyes ? &c.eye_texture : nullptr, c.has_mouth ? &c.mouth_cavity : nullptr,
                        c.has_mouth ? &c.teeth : nullptr, c.has_mouth ? &c.tongue : nullptr,
                        c.has_fur && c.fins.fin_count() ? &c.fins : nullptr, &c.fin_texture};
        if (c.has_lips && !c.lip_texture.empty()) in.lip_texture = &c.lip_texture;
        wrinkle_setup ws;
        std::string wrinkle_note;
        if (color && describe_wrinkles(ws, c, co, o, ctx, wrinkle_note)) in.wrinkles = &ws;
        if (!wrinkle_note.empty()) rep.text("output", "wrinkle_setup", "wrinkle set-up (viewer)", wrinkle_note);
        if (!assemble_scene(sc, in, ctx, error)) return stop({exit_pipeline, "glTF: " + error});
        morph_summary ms;
        if (morph) {
            if (!add_morph_targets(sc, c, aud, co, mo, anatomy.unit_scale, ms, ctx, error) ||
                !add_expression_animations(sc, aud, mo, ms, ctx, error))
                return stop({exit_pipeline, "morph targets: " + error});
        }
        pelt::write_options wo;
        wo.draco = o.draco;
        wo.position_bits = o.position_bits;
        wo.normal_bits = o.normal_bits;
        wo.uv_bits = o.uv_bits;
        wo.color_bits = o.color_bits;
        auto w = pelt::write_gltf(glb_path.c_str(), sc, wo, ctx);
        if (!w) return stop({w.error().code() == pelt::errc::io_error ? exit_write : exit_pipeline,
                             std::string("writing ") + o.out + ": " + w.error().message()});
        out.triangles = w->triangles;
        rep.count("output", "meshes", "meshes", sc.meshes.size());
        rep.count("output", "vertices", "vertices (decoded)", w->vertices);
        rep.count("output", "triangles", "triangles (decoded)", w->triangles);
        if (o.include_anatomy) rep.count("output", "anatomy_triangles", "anatomy triangles", anatomy_triangles);
        rep.text("output", "compression", "compression", o.draco ? "KHR_draco_mesh_compression" : "none");
        if (morph) {
            std::string names;
            for (int au : aud.aus) names += (names.empty() ? "AU" : ",AU") + std::to_string(au);
            rep.count("morph", "targets", "morph targets per mesh", ms.targets);
            rep.add("morph", "names", "target names", names, "\"" + names + "\"");
            rep.count("morph", "meshes", "meshes with targets", ms.meshes);
            rep.count("morph", "skin_deltas", "skin position deltas", ms.skin_deltas);
            rep.count("morph", "deltas", "position deltas, all meshes", ms.all_deltas);
            rep.count("morph", "lower_jaw_teeth_vertices", "teeth vertices on the jaw", ms.lower_jaw_teeth);
            rep.count("morph", "animations", "expression animations", ms.animations);
            rep.count("morph", "bytes", "morph target bytes", w->morph_bytes);
        }
        rep.stage("write glTF", prog.end(format_bytes(w->bytes)), o.draco ? "Draco" : "plain");
    }
    return out;
}

}  // namespace creature
