#include "pelt/creature.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace {

// An engine's own vertex and mesh types (position only, 16-bit indices).
struct engine_vertex {
    float pos[3];
    std::uint32_t color;
};

struct engine_mesh {
    std::vector<engine_vertex> vertices;
    std::vector<std::uint16_t> indices;
};

}  // namespace

template <>
struct pelt::mesh_traits<engine_mesh> {
    static mesh_view view(const engine_mesh& m) {
        return *make_interleaved_view(m.vertices.data(), m.vertices.size(), m.indices.data(), m.indices.size(),
                                      offsetof(engine_vertex, pos), -1, -1);
    }
    static status resize(engine_mesh& m, std::size_t vertices, std::size_t triangles) {
        m.vertices.assign(vertices, engine_vertex{});
        m.indices.assign(3 * triangles, 0);
        return status::success();
    }
    static mesh_out_view out_view(engine_mesh& m) {
        mesh_out_view o;
        auto* base = reinterpret_cast<unsigned char*>(m.vertices.data());
        o.positions = *vec3_out_view::make(base + offsetof(engine_vertex, pos), m.vertices.size(), sizeof(engine_vertex));
        o.indices = m.indices.data();
        o.index_count = m.indices.size();
        o.index_width = 2;
        return o;
    }
};

namespace {

// Options that keep a test short: no fit, small textures.
pelt::creature_options quick_options(const pelt::creature_params& p) {
    pelt::creature_options o = pelt::builtin_creature_options(p);
    o.fit.enabled = false;
    o.skin.subdivision_levels = 1;
    o.fur_textures.strands.width = o.fur_textures.strands.height = 128;
    o.wrinkle.texture_size = 128;
    o.atlas.texture_size = 128;
    return o;
}

// The colour of an RGBA8 image at a UV (bilinear, texel centres at (i + 0.5) / size).
glm::vec3 sample(const pelt::image_rgba8& im, glm::vec2 uv) {
    const float x = uv.x * float(im.width) - 0.5f, y = uv.y * float(im.height) - 0.5f;
    const int x0 = std::max(0, std::min(int(im.width) - 2, int(std::floor(x))));
    const int y0 = std::max(0, std::min(int(im.height) - 2, int(std::floor(y))));
    const float fx = std::min(1.0f, std::max(0.0f, x - float(x0))), fy = std::min(1.0f, std::max(0.0f, y - float(y0)));
    auto at = [&](int xx, int yy) {
        const std::uint8_t* p = &im.pixels[(std::size_t(yy) * im.width + std::size_t(xx)) * 4];
        return glm::vec3(p[0], p[1], p[2]);
    };
    return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) + fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

TEST(creature, builtin_path_grows_every_part) {
    const pelt::creature_params p;
    auto a = pelt::make_builtin_creature(p);
    ASSERT_TRUE(a) << a.error().message();
    auto c = pelt::grow_creature(*a, pelt::builtin_creature_recipe(p), quick_options(p));
    ASSERT_TRUE(c) << c.error().message();
    EXPECT_GT(c->skin.triangle_count(), 1000u);
    EXPECT_EQ(c->skin.uvs.size(), c->skin.vertex_count());
    EXPECT_EQ(c->skin.regions.size(), c->skin.vertex_count());
    ASSERT_TRUE(c->has_lips);
    EXPECT_GT(c->lips.tube.triangle_count(), 0u);
    EXPECT_TRUE(c->report.mouth_found);
    ASSERT_TRUE(c->has_fur);
    EXPECT_EQ(c->shells.layer_count(), 16u);
    EXPECT_EQ(c->shells.vertex_count(), c->skin.vertex_count());
    // No fur on the rims of the eye and mouth openings; fur on most of the eye region around them.
    for (const char* region : {"eye.L", "mouth"}) {
        const pelt::region_id id = c->find_region(region);
        ASSERT_NE(id, pelt::no_region);
        pelt::boundary_loops loops;
        ASSERT_TRUE(pelt::find_region_loops(loops, c->welded_skin(), id).ok());
        ASSERT_GT(loops.size(), 0u) << region;
        for (std::size_t l = 0; l < loops.size(); ++l)
            for (std::size_t k = 0; k < loops.loop_size(l); ++k)
                EXPECT_EQ(glm::length(c->shells.offsets[loops.loop(l)[k]]), 0.0f) << region;
    }
    EXPECT_GT(c->report.fins, 0u);
    // Eyes in the openings and the closed mouth.
    ASSERT_TRUE(c->has_eyes);
    EXPECT_GT(c->eye_l.ball_mesh.triangle_count(), 0u);
    EXPECT_GT(c->eye_l.ball.center.x * c->eye_r.ball.center.x, -1.0f);
    EXPECT_LT(c->eye_l.ball.center.x * c->eye_r.ball.center.x, 0.0f);  // one on each side
    ASSERT_TRUE(c->has_mouth);
    EXPECT_GT(c->mouth_cavity.triangle_count(), 0u);
    EXPECT_GT(c->teeth.triangle_count(), 0u);
    EXPECT_GT(c->tongue.triangle_count(), 0u);
    ASSERT_TRUE(c->has_wrinkles);
    EXPECT_GT(c->report.furrows, 0u);
    EXPECT_EQ(c->wrinkles.color().width, 128u);
    EXPECT_EQ(c->wrinkles.furrow_count(), c->report.furrows);
    EXPECT_EQ(c->report.fit, pelt::fit_verdict::not_run);
    EXPECT_TRUE(c->report.ran[std::size_t(pelt::creature_stage::skin)]);
    EXPECT_FALSE(c->report.ran[std::size_t(pelt::creature_stage::fit)]);
    EXPECT_GE(c->report.total_seconds, c->report.stage_seconds(pelt::creature_stage::skin));
}

// The same creature with the atlas (texture 256) and without it (planar UVs),
// grown once for the tests below.
struct atlas_pair {
    pelt::anatomy anatomy;
    pelt::creature atlas, planar;
    std::string error;
};

atlas_pair& atlas_and_planar() {
    static atlas_pair pair = [] {
        atlas_pair r;
        const pelt::creature_params p;
        auto a = pelt::make_builtin_creature(p);
        if (!a) return r.error = a.error().message(), r;
        r.anatomy = std::move(*a);
        pelt::creature_options o = quick_options(p);
        o.wrinkle.texture_size = o.atlas.texture_size = 256;
        auto c = pelt::grow_creature(r.anatomy, pelt::builtin_creature_recipe(p), o);
        if (!c) return r.error = c.error().message(), r;
        r.atlas = std::move(*c);
        o = quick_options(p);
        o.uv_atlas = false;
        c = pelt::grow_creature(r.anatomy, pelt::builtin_creature_recipe(p), o);
        if (!c) return r.error = c.error().message(), r;
        r.planar = std::move(*c);
        return r;
    }();
    return pair;
}

// The atlas splits the skin at its seams; everything per vertex follows the
// welded vertex, no furrow is dropped, and the seams do not show in the maps.
TEST(creature, atlas_skin_is_consistent_across_its_seams) {
    atlas_pair& pair = atlas_and_planar();
    ASSERT_TRUE(pair.error.empty()) << pair.error;
    pelt::creature* c = &pair.atlas;
    ASSERT_TRUE(c->has_atlas);
    const pelt::mesh& w = c->welded_skin();
    const std::size_t nv = c->skin.vertex_count();
    ASSERT_GT(nv, w.vertex_count());  // seams were cut
    ASSERT_EQ(c->welded_vertex.size(), nv);
    ASSERT_EQ(c->skin.triangle_count(), w.triangle_count());
    EXPECT_GE(c->report.atlas.coverage, 0.5);
    EXPECT_LE(c->report.atlas.density_spread, 2.0);
    for (std::size_t v = 0; v < nv; ++v) {
        const std::uint32_t wv = c->welded_vertex[v];
        ASSERT_LT(wv, w.vertex_count());
        if (v < w.vertex_count()) {
            ASSERT_EQ(wv, v);
        }
        ASSERT_EQ(c->skin.positions[v], w.positions[wv]);
        ASSERT_EQ(c->skin.normals[v], w.normals[wv]);
        ASSERT_EQ(c->skin.regions[v], w.regions[wv]);
        ASSERT_EQ(c->shells.offsets[v], c->shells.offsets[wv]);  // no crack in the shells along a seam
        ASSERT_EQ(c->shells.droops[v], c->shells.droops[wv]);
    }
    for (std::size_t i = 0; i < c->skin.indices.size(); ++i)
        ASSERT_EQ(c->welded_vertex[c->skin.indices[i]], w.indices[i]);
    // Lip and fin vertex ids are welded ids, valid in the split skin.
    for (std::uint32_t e : c->fins.edges) ASSERT_LT(e, w.vertex_count());
    // No fin stands on the midline (a chain of them reads as a parting from
    // the front), though the skin has edges there.
    {
        float mean_edge = 0.0f;
        for (std::size_t t = 0; t < w.triangle_count(); ++t)
            mean_edge += glm::length(w.positions[w.indices[3 * t + 1]] - w.positions[w.indices[3 * t]]);
        mean_edge /= float(w.triangle_count());
        auto on_midline = [&](std::uint32_t v) {
            return std::fabs(c->mirror.signed_distance(w.positions[v])) <= 0.01f * mean_edge;
        };
        std::size_t midline_edges = 0;
        for (std::size_t t = 0; t < w.triangle_count(); ++t)
            for (int k = 0; k < 3; ++k)
                midline_edges += on_midline(w.indices[3 * t + k]) && on_midline(w.indices[3 * t + (k + 1) % 3]);
        EXPECT_GT(midline_edges, 10u);
        for (std::size_t f = 0; f < c->fins.fin_count(); ++f)
            EXPECT_FALSE(on_midline(c->fins.edges[2 * f]) && on_midline(c->fins.edges[2 * f + 1])) << f;
    }
    // Every planned furrow is drawn; some cross a seam of the atlas.
    EXPECT_EQ(c->report.furrows_dropped, 0u);
    EXPECT_EQ(c->report.furrows, c->furrows.furrows.size());
    EXPECT_GT(c->report.furrows_crossing_seams, 0u);
    // Seams do not show: both copies of a seam vertex read about the same
    // colour (furrows deepened so they are in the map).
    for (int au : {1, 2, 4, 6, 9, 12}) ASSERT_TRUE(c->wrinkles.set_action_unit(au, 1.0f).ok());
    ASSERT_TRUE(c->wrinkles.update(1.0f).ok());
    double worst = 0.0, sum = 0.0;
    std::size_t pairs = 0;
    for (std::size_t v = w.vertex_count(); v < nv; ++v) {
        const glm::vec3 d = sample(c->wrinkles.color(), c->skin.uvs[v]) - sample(c->wrinkles.color(), c->skin.uvs[c->welded_vertex[v]]);
        const double m = std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
        worst = std::max(worst, m);
        sum += m;
        ++pairs;
    }
    ASSERT_GT(pairs, 0u);
    EXPECT_LT(sum / double(pairs), 6.0) << "mean colour step across the seams (of 255)";
    EXPECT_LT(worst, 60.0) << "largest colour step across the seams (of 255)";
}

TEST(creature, planar_uvs_are_kept_without_the_atlas) {
    atlas_pair& pair = atlas_and_planar();
    ASSERT_TRUE(pair.error.empty()) << pair.error;
    const pelt::creature_params p;
    const pelt::creature_options o = quick_options(p);
    const pelt::anatomy* a = &pair.anatomy;
    const pelt::creature* c = &pair.planar;
    EXPECT_FALSE(c->has_atlas);
    EXPECT_TRUE(c->welded_vertex.empty());
    EXPECT_FALSE(c->report.ran[std::size_t(pelt::creature_stage::atlas)]);
    pelt::creature bottom_up;
    ASSERT_TRUE(pelt::grow_creature_skin(bottom_up, *a, pelt::builtin_creature_recipe(p), o).ok());
    EXPECT_EQ(pelt::creature_skin_hash(c->skin), pelt::creature_skin_hash(bottom_up.skin));
    EXPECT_TRUE(c->skin.uvs == bottom_up.skin.uvs);
    // Drawn by UV points as before: the furrows that jump the planar charts' seam are dropped.
    EXPECT_GT(c->report.furrows_crossing_seams, 0u);
    EXPECT_EQ(c->report.furrows_dropped, c->report.furrows_crossing_seams);
    EXPECT_EQ(c->report.furrows + c->report.furrows_dropped, c->furrows.furrows.size());
}

// The tissue model runs on the welded skin: with the atlas it moves exactly
// as without it, and what the creature hands out is per vertex of the
// seam-split skin, each seam copy with its welded vertex's value.
TEST(creature, tissue_runs_on_the_welded_skin_under_the_atlas) {
    atlas_pair& pair = atlas_and_planar();
    ASSERT_TRUE(pair.error.empty()) << pair.error;
    pelt::creature& at = pair.atlas;
    pelt::creature& pl = pair.planar;
    ASSERT_TRUE(at.has_tissue && pl.has_tissue);
    const pelt::mesh& w = at.welded_skin();
    const std::size_t nv = at.skin.vertex_count(), nw = w.vertex_count();
    ASSERT_EQ(nw, pl.skin.vertex_count());
    ASSERT_EQ(at.tissue.positions().size(), nw);
    ASSERT_TRUE(w.positions == pl.skin.positions);
    ASSERT_TRUE(w.indices == pl.skin.indices);
    EXPECT_EQ(at.welded_index(nv - 1), at.welded_vertex[nv - 1]);
    EXPECT_EQ(pl.welded_index(nw - 1), nw - 1);
    pelt::vector<glm::vec3> da, dp;
    ASSERT_TRUE(at.action_unit_displacement(da, 12).ok());
    ASSERT_TRUE(pl.action_unit_displacement(dp, 12).ok());
    ASSERT_EQ(da.size(), nv);
    ASSERT_EQ(dp.size(), nw);
    float largest = 0.0f, worst = 0.0f;
    for (std::size_t v = 0; v < nv; ++v) {
        largest = std::max(largest, glm::length(da[v]));
        worst = std::max(worst, glm::length(da[v] - dp[at.welded_vertex[v]]));
    }
    EXPECT_GT(largest, 1e-3f);
    EXPECT_LE(worst, 1e-6f) << "the atlas changed the tissue's motion";
    // Posed: skin_positions() and posed_skin() follow the tissue on every skin
    // vertex, and the normals do not break along the seams.
    for (pelt::creature* c : {&at, &pl}) {
        ASSERT_TRUE(c->set_action_unit(26, 1.0f).ok());
        ASSERT_TRUE(c->settle(4).ok());
    }
    const pelt::vec3_view x = at.skin_positions(), t = at.tissue.positions();
    ASSERT_EQ(x.size(), nv);
    pelt::mesh posed, posed_planar;
    ASSERT_TRUE(at.posed_skin(posed).ok());
    ASSERT_TRUE(pl.posed_skin(posed_planar).ok());
    ASSERT_EQ(posed.vertex_count(), nv);
    ASSERT_EQ(posed.normals.size(), nv);
    ASSERT_TRUE(posed.uvs == at.skin.uvs);
    float moved = 0.0f, normal_gap = 0.0f;
    for (std::size_t v = 0; v < nv; ++v) {
        const std::uint32_t wv = at.welded_vertex[v];
        ASSERT_EQ(x[v], t[wv]) << v;
        ASSERT_EQ(posed.positions[v], x[v]) << v;
        ASSERT_EQ(posed.normals[v], posed.normals[wv]) << v;
        moved = std::max(moved, glm::length(x[v] - at.skin.positions[v]));
        normal_gap = std::max(normal_gap, glm::length(posed.normals[v] - posed_planar.normals[wv]));
        ASSERT_LE(glm::length(posed.positions[v] - posed_planar.positions[wv]), 1e-6f) << v;
    }
    EXPECT_GT(moved, 2e-3f) << "AU26 opens the jaw";
    EXPECT_LE(normal_gap, 1e-4f);
    for (pelt::creature* c : {&at, &pl}) {
        ASSERT_TRUE(c->set_action_unit(26, 0.0f).ok());
        ASSERT_TRUE(c->settle(1).ok());
    }
}

TEST(creature, stages_alone_give_what_grow_creature_gives) {
    const pelt::creature_params p;
    auto a = pelt::make_builtin_creature(p);
    ASSERT_TRUE(a);
    const pelt::skin_recipe r = pelt::builtin_creature_recipe(p);
    const pelt::creature_options o = quick_options(p);
    auto whole = pelt::grow_creature(*a, r, o);
    ASSERT_TRUE(whole);
    pelt::creature c;
    ASSERT_TRUE(pelt::grow_creature_skin(c, *a, r, o).ok());
    ASSERT_TRUE(pelt::grow_creature_lips(c, o).ok());
    ASSERT_TRUE(pelt::grow_creature_atlas(c, o).ok());
    ASSERT_TRUE(pelt::grow_creature_fur(c, o, a->unit_scale).ok());
    ASSERT_TRUE(pelt::grow_creature_wrinkles(c, *a, o).ok());
    EXPECT_EQ(pelt::creature_skin_hash(c.skin), pelt::creature_skin_hash(whole->skin));
    EXPECT_EQ(pelt::creature_skin_hash(c.lips.tube), pelt::creature_skin_hash(whole->lips.tube));
    ASSERT_EQ(c.fur.strand_map.pixels.size(), whole->fur.strand_map.pixels.size());
    EXPECT_TRUE(c.fur.strand_map.pixels == whole->fur.strand_map.pixels);
    EXPECT_TRUE(c.wrinkles.color().pixels == whole->wrinkles.color().pixels);
}

TEST(creature, custom_anatomy_in_engine_meshes_goes_through_the_adapters) {
    const pelt::creature_params p;
    auto builtin = pelt::make_builtin_creature(p);
    ASSERT_TRUE(builtin);
    // The engine holds every part mesh in its own buffers; pelt reads them
    // through mesh_traits<engine_mesh> and writes the skin back the same way.
    std::vector<engine_mesh> engine(builtin->parts.size());
    pelt::anatomy custom;
    custom.plane = builtin->plane;
    custom.unit_scale = builtin->unit_scale;
    std::size_t meshes = 0;
    for (std::size_t i = 0; i < builtin->parts.size(); ++i) {
        const pelt::anatomy_part& src = builtin->parts[i];
        pelt::anatomy_part part;
        part.name = src.name;
        part.kind = src.kind;
        part.region = src.region;
        part.fit = src.fit;
        part.spheres.assign(src.spheres.begin(), src.spheres.end());
        part.capsules.assign(src.capsules.begin(), src.capsules.end());
        if (!src.mesh.positions.empty()) {
            pelt::mesh plain;  // positions and indices only, as the engine keeps them
            plain.positions = src.mesh.positions;
            plain.indices = src.mesh.indices;
            ASSERT_TRUE(pelt::assign(engine[i], plain).ok());
            const auto view = pelt::view_of(engine[i]);
            ASSERT_TRUE(view.has_value()) << view.error().message();
            ASSERT_TRUE(pelt::assign(part.mesh, *view).ok());
            ++meshes;
        }
        custom.parts.push_back(std::move(part));
    }
    ASSERT_GT(meshes, 0u);
    ASSERT_TRUE(pelt::validate(custom).ok());
    pelt::creature_options o = quick_options(p);
    o.fur = o.wrinkles = false;
    auto from_engine = pelt::grow_creature(custom, pelt::builtin_creature_recipe(p), o);
    ASSERT_TRUE(from_engine) << from_engine.error().message();
    auto reference = pelt::grow_creature(*builtin, pelt::builtin_creature_recipe(p), o);
    ASSERT_TRUE(reference);
    EXPECT_EQ(pelt::creature_skin_hash(from_engine->skin), pelt::creature_skin_hash(reference->skin));

    engine_mesh skin;
    ASSERT_TRUE(pelt::assign(skin, from_engine->skin).ok());
    ASSERT_EQ(skin.vertices.size(), from_engine->skin.vertex_count());
    for (std::size_t v = 0; v < skin.vertices.size(); v += 97)
        EXPECT_EQ(std::memcmp(skin.vertices[v].pos, &from_engine->skin.positions[v], sizeof(float) * 3), 0) << v;
    ASSERT_EQ(skin.indices.size(), from_engine->skin.indices.size());
    for (std::size_t i = 0; i < skin.indices.size(); ++i) ASSERT_EQ(skin.indices[i], from_engine->skin.indices[i]);
}

// The fit rule: a towel stopped by its iteration cap is rejected (the
// bottom-up skin is kept), strict makes it an error.
TEST(creature, fit_rule_falls_back_or_fails_as_documented) {
    const pelt::creature_params p;
    auto a = pelt::make_builtin_creature(p);
    ASSERT_TRUE(a);
    const pelt::skin_recipe r = pelt::builtin_creature_recipe(p);
    pelt::creature_options o = quick_options(p);
    pelt::creature c;
    ASSERT_TRUE(pelt::grow_creature_skin(c, *a, r, o).ok());
    const std::uint64_t bottom_up = pelt::creature_skin_hash(c.skin);

    o.fit.enabled = true;
    o.towel.max_iterations = 1;
    ASSERT_TRUE(pelt::fit_creature_skin(c, *a, o).ok());
    ASSERT_GT(c.report.towel.iteration_cap, 0u);
    EXPECT_EQ(c.report.fit, pelt::fit_verdict::rejected_iteration_cap);
    EXPECT_NE(std::strstr(c.report.fit_message, "iterations"), nullptr) << c.report.fit_message;
    EXPECT_EQ(pelt::creature_skin_hash(c.skin), bottom_up);

    o.fit.strict = true;
    pelt::status s = pelt::fit_creature_skin(c, *a, o);
    EXPECT_FALSE(s.ok());
    EXPECT_EQ(s.code(), pelt::errc::not_converged);
    EXPECT_EQ(pelt::creature_skin_hash(c.skin), bottom_up);

}

TEST(creature, bad_input_names_the_stage) {
    pelt::anatomy empty;
    pelt::skin_recipe r;
    auto c = pelt::grow_creature(empty, r, {});
    ASSERT_FALSE(c);
    EXPECT_EQ(std::strncmp(c.error().message(), "skin: ", 6), 0) << c.error().message();

    // A fur stage on a skin without UVs says so and leaves the creature as it was.
    pelt::creature bare;
    bare.skin.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    bare.skin.indices = {0, 1, 2};
    pelt::status s = pelt::grow_creature_fur(bare, pelt::creature_options{});
    EXPECT_FALSE(s.ok());
    EXPECT_NE(std::strstr(s.message(), "fur: "), nullptr);
    EXPECT_FALSE(bare.has_fur);
    s = pelt::grow_creature_fur(bare, pelt::creature_options{}, -1.0f);
    EXPECT_FALSE(s.ok());
    // No mouth region: no lips, not an error; no UVs: no wrinkles.
    EXPECT_TRUE(pelt::grow_creature_lips(bare, pelt::creature_options{}).ok());
    EXPECT_FALSE(bare.has_lips);
    EXPECT_TRUE(pelt::grow_creature_wrinkles(bare, pelt::anatomy{}, pelt::creature_options{}).ok());
    EXPECT_FALSE(bare.has_wrinkles);
}

TEST(creature, stage_hook_sees_every_stage_in_order) {
    const pelt::creature_params p;
    auto a = pelt::make_builtin_creature(p);
    ASSERT_TRUE(a);
    pelt::creature_options o = quick_options(p);
    struct log {
        std::vector<int> events;
    } l;
    o.on_stage_user = &l;
    o.on_stage = [](void* user, pelt::creature_stage s, bool finished, const pelt::creature&) {
        static_cast<log*>(user)->events.push_back(int(s) * 2 + (finished ? 1 : 0));
    };
    auto c = pelt::grow_creature(*a, pelt::builtin_creature_recipe(p), o);
    ASSERT_TRUE(c);
    // skin, (no fit), lips, face, atlas, fur, wrinkles, tissue
    const std::vector<int> expected = {0, 1, 4, 5, 10, 11, 14, 15, 6, 7, 8, 9, 12, 13};
    EXPECT_EQ(l.events, expected);
}

}  // namespace
