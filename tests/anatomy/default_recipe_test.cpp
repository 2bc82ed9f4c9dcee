#include <gtest/gtest.h>

#include "pelt/anatomy/builtin_creature.hpp"
#include "pelt/anatomy/default_recipe.hpp"
#include "pelt/geometry/bvh.hpp"
#include "pelt/skin/bottom_up.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace {

struct loop_info {
    std::size_t size;
    glm::vec3 centre;
};

std::vector<loop_info> loops_of(const pelt::mesh& m) {
    pelt::boundary_loops bl;
    auto t = pelt::analyze_topology(pelt::view_of(m), &bl);
    EXPECT_TRUE(t.has_value());
    std::vector<loop_info> out;
    for (std::size_t i = 0; i + 1 < bl.offsets.size(); ++i) {
        glm::vec3 c(0.0f);
        for (std::size_t k = 0; k < bl.loop_size(i); ++k) c += m.positions[bl.loop(i)[k]];
        out.push_back({bl.loop_size(i), c / float(bl.loop_size(i))});
    }
    return out;
}

// Distances from every vertex of `a` to the surface of `b`.
void distances(const pelt::mesh& a, const pelt::mesh& b, double& max_d, double& mean_d) {
    auto bv = pelt::triangle_bvh::build(pelt::view_of(b));
    ASSERT_TRUE(bv.has_value());
    max_d = 0.0;
    double sum = 0.0;
    for (const glm::vec3& p : a.positions) {
        const double d = std::sqrt(double(bv->closest_point(p).distance_squared));
        max_d = std::max(max_d, d);
        sum += d;
    }
    mean_d = sum / double(a.positions.size());
}

// The built-in dog head grows, from its part names alone, a skin that
// matches the one of its hand-written recipe: the same four boundary loops
// (eyes, mouth, neck; centres within 5 mm, same vertex counts), every region
// of the hand-written skin, and surfaces within 25 mm everywhere and 5 mm on
// average (the head is 240 mm long; measured at subdivision level 1: 13.6 mm
// and 2.9 mm from the derived skin to the written one, 19.1 mm and 2.4 mm back).
TEST(DefaultRecipe, BuiltinCreatureMatchesItsHandWrittenRecipe) {
    pelt::creature_params p;
    auto a = pelt::make_builtin_creature(p);
    ASSERT_TRUE(a.has_value());
    auto r = pelt::default_recipe(*a);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    pelt::skin_options o;
    o.subdivision_levels = 1;
    auto derived = pelt::build_skin(*a, *r, o);
    ASSERT_TRUE(derived.has_value()) << derived.error().message();
    auto written = pelt::build_skin(*a, pelt::builtin_creature_recipe(p), o);
    ASSERT_TRUE(written.has_value()) << written.error().message();

    const std::vector<loop_info> ld = loops_of(derived->mesh), lw = loops_of(written->mesh);
    ASSERT_EQ(ld.size(), 4u);
    ASSERT_EQ(ld.size(), lw.size());
    for (const loop_info& w : lw) {
        bool matched = false;
        for (const loop_info& d : ld)
            if (glm::length(d.centre - w.centre) < 0.005f && d.size == w.size) matched = true;
        EXPECT_TRUE(matched) << "no derived loop matches the loop of " << w.size << " vertices at " << w.centre.x << ", "
                             << w.centre.y << ", " << w.centre.z;
    }
    for (const pelt::name_string& name : written->region_names)
        EXPECT_NE(derived->find_region(name.c_str()), pelt::no_region) << "region " << name.c_str() << " is missing";
    double max_d = 0.0, mean_d = 0.0;
    distances(derived->mesh, written->mesh, max_d, mean_d);
    EXPECT_LT(max_d, 0.025);
    EXPECT_LT(mean_d, 0.005);
    distances(written->mesh, derived->mesh, max_d, mean_d);
    EXPECT_LT(max_d, 0.025);
    EXPECT_LT(mean_d, 0.005);
}

TEST(DefaultRecipe, OutlineIsFoundFromTheProjectedAnatomy) {
    pelt::creature_params p;
    p.snout_length = 1.4f;
    auto a = pelt::make_builtin_creature(p);
    ASSERT_TRUE(a.has_value());
    auto r = pelt::default_recipe(*a);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    // The lips and the neck rings take the place of the rays across the mouth and the neck, in loop order.
    auto at = [&](const char* e) { return std::find(r->outline.begin(), r->outline.end(), e) - r->outline.begin(); };
    const long n = long(r->outline.size());
    ASSERT_LT(at("mouth.upper"), n);
    EXPECT_EQ(at("-mouth.lower"), at("mouth.upper") + 1);
    ASSERT_LT(at("-neck.lower"), n);
    EXPECT_EQ(at("neck.1[-1]") + 1, at("-neck.lower"));
    EXPECT_EQ(at("-neck.lower") + 1, at("neck.1[0]"));
    // Every run of the sweep is a plane outline labelled with the part it leaves.
    bool nose = false;
    for (const pelt::feature_generator& g : r->generators)
        if (g.kind == pelt::generator_kind::plane_outline && g.region == "nose") nose = true;
    EXPECT_TRUE(nose);
    pelt::skin_options o;
    o.subdivision_levels = 1;
    auto skin = pelt::build_skin(*a, *r, o);
    EXPECT_TRUE(skin.has_value()) << skin.error().message();
}

TEST(DefaultRecipe, MirrorPlaneFromBilateralPairsOrAFit) {
    pelt::creature_params p;
    auto a = pelt::make_builtin_creature(p);
    ASSERT_TRUE(a.has_value());
    // Move the creature: the plane follows, normal toward the .L side.
    const glm::vec3 shift(0.3f, -0.1f, 0.2f);
    for (pelt::anatomy_part& part : a->parts) {
        for (glm::vec3& v : part.mesh.positions) v += shift;
        for (pelt::sphere& s : part.spheres) s.center += shift;
        for (pelt::capsule& c : part.capsules) c.a += shift, c.b += shift;
    }
    auto pl = pelt::fit_mirror_plane(*a);
    ASSERT_TRUE(pl.has_value());
    EXPECT_NEAR(pl->normal.x, 1.0f, 1e-4f);
    EXPECT_NEAR(pl->offset, 0.3f, 1e-4f);
    // Without side names: the best of the axis planes through the centroid.
    for (pelt::anatomy_part& part : a->parts) part.name += ".x";
    auto fit = pelt::fit_mirror_plane(*a);
    ASSERT_TRUE(fit.has_value());
    EXPECT_NEAR(std::fabs(fit->normal.x), 1.0f, 1e-6f);
    EXPECT_NEAR(fit->offset, 0.3f, 0.003f);
}

TEST(DefaultRecipe, BadInputIsAClearError) {
    pelt::anatomy empty;
    EXPECT_FALSE(pelt::default_recipe(empty).has_value());
    EXPECT_FALSE(pelt::fit_mirror_plane(empty).has_value());
    pelt::creature_params p;
    auto a = pelt::make_builtin_creature(p);
    ASSERT_TRUE(a.has_value());
    pelt::default_recipe_options o;
    o.outline_rays = 2;
    EXPECT_FALSE(pelt::default_recipe(*a, o).has_value());
    // Only markers: nothing to outline.
    pelt::anatomy m;
    for (const pelt::anatomy_part& part : a->parts)
        if (part.kind == pelt::part_kind::marker) m.parts.push_back(part);
    auto r = pelt::default_recipe(m);
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(std::string(r.error().message()).find("outline"), std::string::npos) << r.error().message();
}

}  // namespace
