#include "pelt/creature.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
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
    return o;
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
        ASSERT_TRUE(pelt::find_region_loops(loops, c->skin, id).ok());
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
    // skin, (no fit), lips, face, fur, wrinkles, tissue
    const std::vector<int> expected = {0, 1, 4, 5, 10, 11, 6, 7, 8, 9, 12, 13};
    EXPECT_EQ(l.events, expected);
}

}  // namespace
