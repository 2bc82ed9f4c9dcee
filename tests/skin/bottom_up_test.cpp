#include <gtest/gtest.h>

#include "pelt/anatomy/builtin_creature.hpp"
#include "pelt/skin/bottom_up.hpp"

#include <cmath>
#include <cstring>
#include <string>

namespace {

std::string loop_region(const pelt::skin_result& s, const pelt::boundary_loops& loops, std::size_t l) {
    return s.region_names[s.mesh.regions[loops.loop(l)[0]]];
}

void check_skin(const pelt::skin_result& s) {
    const pelt::mesh& m = s.mesh;
    auto t = pelt::analyze_topology(pelt::view_of(m));
    ASSERT_TRUE(t.has_value());
    EXPECT_TRUE(t->manifold());
    EXPECT_TRUE(t->oriented());
    EXPECT_EQ(t->unreferenced_vertices, 0u);
    EXPECT_TRUE(s.report.manifold);
    // Exactly the openings: one per eye, the mouth, the neck; each loop's
    // vertices all carry its region.
    pelt::boundary_loops loops;
    ASSERT_TRUE(pelt::analyze_topology(pelt::view_of(m), &loops).has_value());
    ASSERT_EQ(loops.size(), 4u);
    int eye_l = 0, eye_r = 0, mouth = 0, neck = 0;
    for (std::size_t l = 0; l < loops.size(); ++l) {
        const std::string r = loop_region(s, loops, l);
        eye_l += r == "eye.L", eye_r += r == "eye.R", mouth += r == "mouth", neck += r == "neck.lower";
        for (std::size_t k = 0; k < loops.loop_size(l); ++k) EXPECT_EQ(s.region_names[m.regions[loops.loop(l)[k]]], r);
    }
    EXPECT_EQ(eye_l, 1);
    EXPECT_EQ(eye_r, 1);
    EXPECT_EQ(mouth, 1);
    EXPECT_EQ(neck, 1);
    // Genus 0 with four holes: chi = 2 - 4.
    EXPECT_EQ(t->euler_characteristic, -2);
    // Midline on the plane; sides where they belong.
    ASSERT_EQ(s.side.size(), m.positions.size());
    std::size_t midline = 0;
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        if (s.side[v] == pelt::skin_side::midline) {
            EXPECT_EQ(m.positions[v].x, 0.0f);
            ++midline;
        } else {
            EXPECT_EQ(m.positions[v].x > 0.0f, s.side[v] == pelt::skin_side::skin) << v;
        }
    }
    EXPECT_GT(midline, 10u);
    // Mirror symmetric to rounding: every vertex's reflection is a vertex.
    const float tol = 1e-5f * glm::length(pelt::bounds(m).extent());
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        const glm::vec3 r(-m.positions[v].x, m.positions[v].y, m.positions[v].z);
        float best = 1e30f;
        for (const glm::vec3& q : m.positions) best = std::min(best, glm::length(q - r));
        ASSERT_LE(best, tol) << "vertex " << v;
    }
    // Outward: the skin's normals at the widest points of each side point away from the plane.
    ASSERT_EQ(m.normals.size(), m.positions.size());
    std::size_t far = 0;
    for (std::size_t v = 0; v < m.positions.size(); ++v)
        if (std::fabs(m.positions[v].x) > std::fabs(m.positions[far].x)) far = v;
    EXPECT_GT(m.normals[far].x * m.positions[far].x, 0.0f);
    // UVs in [0, 1]^2, charts side by side.
    ASSERT_EQ(m.uvs.size(), m.positions.size());
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        EXPECT_GE(m.uvs[v].x, 0.0f);
        EXPECT_LE(m.uvs[v].y, 1.0f);
        if (s.side[v] == pelt::skin_side::mirrored) {
            EXPECT_GE(m.uvs[v].x, 0.5f);
        } else {
            EXPECT_LE(m.uvs[v].x, 0.5f);
        }
    }
    ASSERT_EQ(m.regions.size(), m.positions.size());
    for (pelt::region_id r : m.regions) EXPECT_LT(r, s.region_names.size());
}

TEST(BottomUpSkin, BuiltinCreatureVariations) {
    const float snout[3] = {1.0f, 0.7f, 1.4f}, ears[3] = {1.0f, 0.6f, 1.8f}, eyes[3] = {1.0f, 0.85f, 1.2f};
    for (int k = 0; k < 3; ++k) {
        pelt::creature_params p;
        p.seed = std::uint64_t(k + 1);
        p.snout_length = snout[k];
        p.ear_size = ears[k];
        p.eye_spacing = eyes[k];
        p.size = k == 2 ? 2.0f : 1.0f;
        auto a = pelt::make_builtin_creature(p);
        ASSERT_TRUE(a.has_value()) << a.error().message();
        pelt::skin_options o;
        o.subdivision_levels = 1;
        auto s = pelt::build_skin(*a, pelt::builtin_creature_recipe(p), o);
        ASSERT_TRUE(s.has_value()) << "variation " << k << ": " << s.error().message();
        SCOPED_TRACE(k);
        check_skin(*s);
        EXPECT_EQ(s->report.triangles, 4 * s->report.coarse_triangles);
        EXPECT_EQ(s->report.coarse_triangles, 2 * s->report.half_triangles);
    }
}

TEST(BottomUpSkin, LevelTwoAndDeterminism) {
    pelt::creature_params p;
    auto a = pelt::make_builtin_creature(p);
    ASSERT_TRUE(a.has_value());
    auto s1 = pelt::build_skin(*a, pelt::builtin_creature_recipe(p), pelt::skin_options{});
    auto s2 = pelt::build_skin(*a, pelt::builtin_creature_recipe(p), pelt::skin_options{});
    ASSERT_TRUE(s1.has_value()) << s1.error().message();
    ASSERT_TRUE(s2.has_value());
    EXPECT_EQ(s1->mesh.positions, s2->mesh.positions);
    EXPECT_EQ(s1->mesh.indices, s2->mesh.indices);
    EXPECT_EQ(s1->report.triangles, 16 * s1->report.coarse_triangles);
    // Real units: a dog head of about a quarter meter.
    const glm::vec3 e = pelt::bounds(s1->mesh).extent();
    EXPECT_GT(e.z, 0.2f);
    EXPECT_LT(e.z, 0.45f);
    // The mouth loop for the lips.
    pelt::boundary_loops mouth;
    ASSERT_TRUE(pelt::find_region_loops(mouth, s1->mesh, s1->find_region("mouth")).ok());
    ASSERT_EQ(mouth.size(), 1u);
    EXPECT_GT(mouth.loop_size(0), 20u);
    // Report: points per region add up; the eye is a hole.
    std::size_t sum = 0;
    for (std::size_t n : s1->report.points_per_region) sum += n;
    EXPECT_EQ(sum, s1->report.projected_points);
    EXPECT_GT(s1->report.removed_as_hole, 0u);
}

TEST(BottomUpSkin, HoleRuleMakesTheEyeWithoutConstraints) {
    // Without the eyelid ring's hole constraint, only the topology rule opens
    // the eye; without the rule as well, the eye is closed over.
    pelt::creature_params p;
    auto a = pelt::make_builtin_creature(p);
    ASSERT_TRUE(a.has_value());
    pelt::skin_recipe r = pelt::builtin_creature_recipe(p);
    for (pelt::feature_generator& g : r.generators)
        if (g.name == "eye.L") g.closed = false;
    // One rounding point of the cranium projects inside the eyelid ring (the
    // hole constraint drops it); without the constraint it would join every
    // triangle there, so take it out for this test.
    for (std::size_t k = 0; k < r.generators.size(); ++k)
        if (r.generators[k].name == "cranium.dome") r.generators.erase(r.generators.begin() + std::ptrdiff_t(k));
    pelt::skin_options o;
    o.subdivision_levels = 0;
    auto s = pelt::build_skin(*a, r, o);
    ASSERT_TRUE(s.has_value()) << s.error().message();
    EXPECT_GT(s->report.removed_per_rule[0], 0u);
    EXPECT_EQ(s->report.boundary_loops, 4u);
    r.rules[0].regions = {"nose", "mouth"};
    auto closed = pelt::build_skin(*a, r, o);
    ASSERT_TRUE(closed.has_value()) << closed.error().message();
    EXPECT_EQ(closed->report.removed_per_rule[0], 0u);
    EXPECT_EQ(closed->report.boundary_loops, 2u);  // mouth and neck only
}

TEST(BottomUpSkin, LowerNeckRuleCutsAStrayPoint) {
    // A lower-neck point among the jaw points: every triangle around it joins
    // non-neck points, so the rule removes its whole star and opens a hole.
    pelt::creature_params p;
    auto a = pelt::make_builtin_creature(p);
    ASSERT_TRUE(a.has_value());
    pelt::skin_recipe r = pelt::builtin_creature_recipe(p);
    pelt::feature_generator g;
    g.name = "stray";
    g.kind = pelt::generator_kind::points;
    g.region = "neck.lower";
    g.points = {glm::vec3(0.045f, -0.005f, -0.005f)};
    r.generators.push_back(g);
    pelt::skin_options o;
    o.subdivision_levels = 0;
    auto s = pelt::build_skin(*a, r, o);
    ASSERT_TRUE(s.has_value()) << s.error().message();
    EXPECT_GE(s->report.removed_per_rule[1], 3u);
    EXPECT_GT(s->report.boundary_loops, 4u);  // a new opening (one per side, or one across the midline)
    EXPECT_TRUE(s->report.manifold);
    r.rules.pop_back();
    auto kept = pelt::build_skin(*a, r, o);
    ASSERT_TRUE(kept.has_value());
    EXPECT_EQ(kept->report.boundary_loops, 4u);
}

pelt::feature_generator points_gen(const char* name, std::initializer_list<glm::vec3> pts) {
    pelt::feature_generator g;
    g.name = name;
    g.kind = pelt::generator_kind::points;
    g.region = "skull";
    g.points = pts;
    return g;
}

TEST(BottomUpSkin, BadInput) {
    pelt::creature_params p;
    auto a = pelt::make_builtin_creature(p);
    ASSERT_TRUE(a.has_value());
    const pelt::skin_recipe good = pelt::builtin_creature_recipe(p);
    auto msg = [](const pelt::result<pelt::skin_result>& r) { return std::string(r.has_value() ? "" : r.error().message()); };

    pelt::anatomy empty;
    EXPECT_NE(msg(pelt::build_skin(empty, good, {})).find("no parts"), std::string::npos);

    pelt::skin_recipe missing = good;
    missing.generators[0].parts[0] = "bone.skul";
    EXPECT_NE(msg(pelt::build_skin(*a, missing, {})).find("'bone.skul'"), std::string::npos);

    pelt::skin_recipe line;
    line.generators.push_back(points_gen("line", {{0.01f, 0, 0}, {0.01f, 0.1f, 0}, {0.01f, 0.2f, 0}, {0.02f, 0.3f, 0}}));
    line.outline = {"line"};
    EXPECT_NE(msg(pelt::build_skin(*a, line, {})).find("one line"), std::string::npos);

    pelt::skin_recipe same;
    same.generators.push_back(points_gen("same", {{0.01f, 0.1f, 0.1f}, {0.01f, 0.1f, 0.1f}, {0.01f, 0.1f, 0.1f}}));
    same.outline = {"same"};
    EXPECT_FALSE(pelt::build_skin(*a, same, {}).has_value());

    pelt::skin_recipe wrong = good;
    wrong.generators.push_back(points_gen("wrong", {{-0.02f, 0.0f, 0.0f}}));
    const std::string w = msg(pelt::build_skin(*a, wrong, {}));
    EXPECT_NE(w.find("wrong side"), std::string::npos) << w;
    EXPECT_NE(w.find("'wrong'"), std::string::npos) << w;

    pelt::skin_recipe inside = good;
    inside.generators.push_back(points_gen("inside", {{0.0f, 0.0f, 0.0f}}));
    inside.generators.back().midline = true;
    EXPECT_NE(msg(pelt::build_skin(*a, inside, {})).find("inside the skin outline"), std::string::npos);

    pelt::skin_recipe no_gen = good;
    no_gen.outline.push_back("profile.side");
    EXPECT_NE(msg(pelt::build_skin(*a, no_gen, {})).find("'profile.side'"), std::string::npos);

    pelt::skin_recipe crossed = good;
    crossed.outline[0] = "-profile.top";
    EXPECT_NE(msg(pelt::build_skin(*a, crossed, {})).find("cross"), std::string::npos);

    pelt::skin_recipe no_outline = good;
    no_outline.outline.clear();
    EXPECT_NE(msg(pelt::build_skin(*a, no_outline, {})).find("outline"), std::string::npos);

    pelt::skin_recipe bad_index = good;
    bad_index.outline[5] = "neck.0[99]";
    EXPECT_NE(msg(pelt::build_skin(*a, bad_index, {})).find("neck.0[99]"), std::string::npos);

    pelt::skin_recipe bad_rule = good;
    bad_rule.rules[0].regions.push_back("eye.X");
    EXPECT_NE(msg(pelt::build_skin(*a, bad_rule, {})).find("eye.X"), std::string::npos);

    pelt::skin_options o;
    o.subdivision_levels = 9;
    EXPECT_FALSE(pelt::build_skin(*a, good, o).has_value());

    pelt::creature_params bad;
    bad.snout_length = NAN;
    EXPECT_FALSE(pelt::make_builtin_creature(bad).has_value());
    bad.snout_length = 5.0f;
    EXPECT_NE(std::strstr(pelt::make_builtin_creature(bad).error().message(), "snout_length"), nullptr);
}

}  // namespace
