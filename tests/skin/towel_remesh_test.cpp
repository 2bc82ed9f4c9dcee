#include <gtest/gtest.h>

#include "pelt/skin/towel_remesh.hpp"

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

namespace {

// Two overlapping balls of bone along z (a waist between them the skin
// must follow), symmetric about the x = 0 plane.
pelt::anatomy two_balls() {
    pelt::anatomy a;
    pelt::anatomy_part p;
    p.name = "bone.balls";
    p.kind = pelt::part_kind::bone;
    p.region = "skull";
    p.spheres.push_back({{0.0f, 0.0f, -0.035f}, 0.04f});
    p.spheres.push_back({{0.0f, 0.0f, 0.035f}, 0.04f});
    a.parts.push_back(p);
    return a;
}

// A lat-long sphere of radius r around them (thin triangles at its poles),
// open at the top (one boundary loop, like a neck opening), with UVs and
// two region labels.
pelt::mesh open_skin(float r, int nu, int nv) {
    pelt::mesh m;
    auto at = [&](int i, int j) {
        const float phi = 6.2831853f * float(i) / float(nu), theta = 3.14159265f * float(j) / float(nv);
        return r * glm::vec3(std::sin(theta) * std::cos(phi), std::cos(theta), 1.2f * std::sin(theta) * std::sin(phi));
    };
    for (int j = 1; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            m.positions.push_back(at(i, j));
            m.uvs.push_back({float(i) / float(nu), float(j) / float(nv)});
            m.regions.push_back(j < nv / 2 ? 0 : 1);
        }
    const std::uint32_t bottom = std::uint32_t(m.positions.size());
    m.positions.push_back(at(0, nv));
    m.uvs.push_back({0.5f, 1.0f});
    m.regions.push_back(1);
    auto id = [&](int i, int j) { return j == nv ? bottom : std::uint32_t((j - 1) * nu + i % nu); };
    for (int j = 1; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const std::uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
            m.indices.insert(m.indices.end(), {a, b, c});
            if (j + 1 < nv) m.indices.insert(m.indices.end(), {a, c, d});
        }
    return m;
}

std::size_t boundary_loop_count(const pelt::mesh& m) {
    pelt::boundary_loops loops;
    auto t = pelt::analyze_topology(pelt::view_of(m), &loops);
    EXPECT_TRUE(t.has_value());
    EXPECT_TRUE(t && t->manifold() && t->oriented());
    return loops.size();
}

pelt::warm_towel_options options() {
    pelt::warm_towel_options o;
    o.threshold = 0.008f;
    o.step = 0.004f;
    return o;
}

TEST(towel_remesh, mends_the_fits_slivers_and_keeps_its_guarantees) {
    const pelt::anatomy a = two_balls();
    const pelt::warm_towel_options o = options();
    pelt::mesh plain = open_skin(0.1f, 48, 16);
    pelt::mesh skin = plain;
    auto first = pelt::warm_towel_fit(plain, a, o);
    ASSERT_TRUE(first.has_value()) << first.error().message();
    ASSERT_TRUE(first->ok());
    auto r = pelt::warm_towel_fit_remeshed(skin, a, o);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    const pelt::warm_towel_report& t = r->towel;
    EXPECT_TRUE(r->ok());
    EXPECT_TRUE(t.applied);
    EXPECT_GE(r->rounds, 1);
    EXPECT_EQ(r->dropped_round, 0) << r->dropped_reason;
    EXPECT_TRUE(r->final_pass);
    EXPECT_EQ(t.iteration_cap, 0u);
    // the first fit is the plain one, its poles are thin; the result is not
    EXPECT_FLOAT_EQ(r->first_min_angle_deg, first->min_angle_deg);
    EXPECT_LT(first->min_angle_deg, 10.0f);
    const pelt::mesh_quality q = pelt::measure_mesh_quality(skin);
    EXPECT_GE(q.min_angle_deg, 15.0f);
    EXPECT_FLOAT_EQ(t.min_angle_deg, q.min_angle_deg);
    // no closer than before to its threshold
    EXPECT_LE(t.p95_distance, std::max(first->p95_distance, o.threshold) + 1e-4f);
    // the guarantees, checked here by brute force
    auto in = pelt::prepare_anatomy_fit(a, o.threshold);
    ASSERT_TRUE(in.has_value());
    std::size_t inside_anatomy = 0;
    float worst = 0.0f;
    ASSERT_EQ(t.distances.size(), skin.vertex_count());
    for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
        const glm::vec3 p = skin.positions[v];
        // distance to the union of the two balls
        const float d = std::min(glm::length(p - a.parts[0].spheres[0].center) - 0.04f,
                                 glm::length(p - a.parts[0].spheres[1].center) - 0.04f);
        inside_anatomy += d < 0.0f;
        EXPECT_NEAR(t.distances[v], std::fabs(d), 2e-4f) << v;
        worst = std::max(worst, std::fabs(d));
    }
    EXPECT_EQ(inside_anatomy, 0u);
    EXPECT_NEAR(t.max_distance, worst, 2e-4f);
    auto si = pelt::count_self_intersections(pelt::view_of(skin));
    ASSERT_TRUE(si.has_value());
    EXPECT_EQ(*si, 0u);
    EXPECT_EQ(t.self_intersections, 0u);
    pelt::skin_fit_check c;
    ASSERT_TRUE(pelt::detail::check_skin_fit(c, pelt::view_of(skin), in->bvh, in->points_view(), false,
                                             pelt::default_context())
                    .ok());
    EXPECT_EQ(c.uncontained_points, 0u);
    // loops, labels and UVs carried
    EXPECT_EQ(boundary_loop_count(skin), 1u);
    ASSERT_EQ(skin.regions.size(), skin.vertex_count());
    ASSERT_EQ(skin.uvs.size(), skin.vertex_count());
    std::size_t labelled[2] = {0, 0};
    for (pelt::region_id l : skin.regions) {
        ASSERT_LT(l, 2u);
        ++labelled[l];
    }
    EXPECT_GT(labelled[0], 0u);
    EXPECT_GT(labelled[1], 0u);
    // every unreachable vertex is above its threshold and has a reason
    for (const pelt::unreachable_vertex& u : t.unreachable) {
        ASSERT_LT(u.vertex, skin.vertex_count());
        EXPECT_GT(t.distances[u.vertex], u.threshold);
        EXPECT_NE(u.reason, pelt::unreachable_reason::none);
    }
}

TEST(towel_remesh, mirror_labels_follow_most_pairs_not_the_last) {
    // Labels: 1 and 2 an eye's two sides, 3 the cheek around both. The eye's
    // border is not exactly symmetric: the last eye vertex (v4) pairs with a
    // cheek vertex. The eye's mirror label is still the other eye.
    pelt::mesh m;
    m.positions.assign(8, glm::vec3(0.0f));
    m.regions = {1, 2, 1, 2, 1, 3, 3, 3};
    pelt::vector<std::uint32_t> partner = {1, 0, 3, 2, 5, 4, 7, 6};
    pelt::vector<pelt::region_id> out;
    pelt::detail::towel_mirror_regions(out, m, partner, pelt::default_context());
    ASSERT_EQ(out.size(), 4u);
    EXPECT_EQ(out[0], 0u);  // no vertex: itself
    EXPECT_EQ(out[1], 2u);
    EXPECT_EQ(out[2], 1u);
    EXPECT_EQ(out[3], 3u);
    // no partners (the skin does not pair up): every label is its own
    partner.clear();
    pelt::detail::towel_mirror_regions(out, m, partner, pelt::default_context());
    ASSERT_EQ(out.size(), 4u);
    for (std::size_t l = 0; l < out.size(); ++l) EXPECT_EQ(out[l], l);
}

TEST(towel_remesh, without_rounds_or_final_pass_is_the_plain_fit) {
    const pelt::anatomy a = two_balls();
    const pelt::warm_towel_options o = options();
    pelt::mesh plain = open_skin(0.1f, 48, 16), skin = plain;
    auto first = pelt::warm_towel_fit(plain, a, o);
    ASSERT_TRUE(first.has_value());
    pelt::towel_remesh_options ro;
    ro.rounds = 0;
    ro.final_sliver_pass = false;
    auto r = pelt::warm_towel_fit_remeshed(skin, a, o, ro);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->rounds, 0);
    EXPECT_FALSE(r->final_pass);
    ASSERT_EQ(skin.positions.size(), plain.positions.size());
    for (std::size_t v = 0; v < skin.positions.size(); ++v) EXPECT_EQ(skin.positions[v], plain.positions[v]);
    EXPECT_EQ(skin.indices, plain.indices);
}

TEST(towel_remesh, bad_options_are_errors_and_leave_the_skin) {
    const pelt::anatomy a = two_balls();
    pelt::mesh skin = open_skin(0.1f, 24, 8);
    const pelt::mesh given = skin;
    pelt::towel_remesh_options ro;
    ro.rounds = -1;
    EXPECT_FALSE(pelt::warm_towel_fit_remeshed(skin, a, options(), ro).has_value());
    ro = {};
    ro.distance_factor = std::nanf("");
    EXPECT_FALSE(pelt::warm_towel_fit_remeshed(skin, a, options(), ro).has_value());
    ro = {};
    ro.min_edge_factor = 2.0f;
    ro.max_edge_factor = 1.0f;
    EXPECT_FALSE(pelt::warm_towel_fit_remeshed(skin, a, options(), ro).has_value());
    EXPECT_EQ(skin.positions.size(), given.positions.size());
    EXPECT_EQ(skin.indices, given.indices);
}

}  // namespace
