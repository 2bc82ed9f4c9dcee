#include <gtest/gtest.h>

#include "pelt/anatomy/feature_points.hpp"

#include <glm/geometric.hpp>

#include <cmath>
#include <cstring>

namespace {

pelt::anatomy make_anatomy() {
    pelt::anatomy a;
    pelt::anatomy_part eye;
    eye.name = "organ.eye.L";
    eye.kind = pelt::part_kind::organ;
    eye.region = "eye.L";
    eye.spheres.push_back({glm::vec3(0.03f, 0.02f, 0.05f), 0.012f});
    a.parts.push_back(eye);
    pelt::anatomy_part m;
    m.name = "muscle.test.L";
    m.kind = pelt::part_kind::muscle;
    m.region = "jaw";
    m.capsules.push_back({glm::vec3(0.02f, 0.0f, 0.0f), glm::vec3(0.02f, 0.0f, 0.1f), 0.005f});
    m.capsules.push_back({glm::vec3(0.02f, 0.0f, 0.1f), glm::vec3(0.02f, 0.1f, 0.1f), 0.005f});
    a.parts.push_back(m);
    for (int k = 0; k < 3; ++k) {
        pelt::anatomy_part mk;
        mk.name = "marker.neck." + std::to_string(k);
        mk.kind = pelt::part_kind::marker;
        mk.region = "neck";
        mk.spheres.push_back({glm::vec3(0.0f, -0.02f * float(k), -0.05f - 0.03f * float(k)), 0.01f});
        a.parts.push_back(mk);
    }
    pelt::anatomy_part box;
    box.name = "bone.box";
    box.region = "skull";
    box.mesh.positions = {{0.0f, -0.05f, -0.05f}, {0.04f, 0.06f, 0.02f}, {0.01f, 0.0f, 0.08f}, {0.02f, 0.01f, 0.0f}};
    box.mesh.indices = {0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2};
    a.parts.push_back(box);
    return a;
}

pelt::feature_generator gen(const char* name, pelt::generator_kind k, const char* part) {
    pelt::feature_generator g;
    g.name = name;
    g.kind = k;
    if (part) g.parts.push_back(part);
    return g;
}

TEST(FeaturePoints, EyelidRingAtRPlusDAndAlpha) {
    const pelt::anatomy a = make_anatomy();
    pelt::skin_recipe r;
    auto g = gen("eyelid", pelt::generator_kind::eyelid_ring, "organ.eye.L");
    g.count = 16;
    g.distance = 0.003f;
    g.inclination_deg = 50.0f;
    g.direction = glm::vec3(1.0f, 0.0f, 0.5f);
    g.hole = true;
    g.closed = true;
    r.generators.push_back(g);
    pelt::feature_set fs;
    ASSERT_TRUE(pelt::generate_feature_points(fs, a, r).ok());
    ASSERT_EQ(fs.points.size(), 16u);
    const glm::vec3 c = a.parts[0].spheres[0].center;
    const glm::vec3 gaze = glm::normalize(g.direction);
    for (const pelt::feature_point& p : fs.points) {
        EXPECT_NEAR(glm::length(p.position - c), 0.012f + 0.003f, 1e-6f);
        const float ang = std::acos(glm::dot(glm::normalize(p.position - c), gaze)) * 57.29578f;
        EXPECT_NEAR(ang, 50.0f, 1e-2f);
        EXPECT_EQ(fs.region_names[p.region], "eye.L");
        EXPECT_TRUE(p.flags & pelt::feature_hole);
    }
}

TEST(FeaturePoints, MarkerRingsAtD0D1D2) {
    const pelt::anatomy a = make_anatomy();
    pelt::skin_recipe r;
    auto g = gen("neck", pelt::generator_kind::marker_axis, "marker.neck.0");
    g.parts.push_back("marker.neck.1");
    g.parts.push_back("marker.neck.2");
    g.radii = {0.04f, 0.05f, 0.06f};
    g.ring_regions = {"neck", "neck", "neck.lower"};
    g.count = 7;
    g.projected_rings = 2;
    r.generators.push_back(g);
    pelt::feature_set fs;
    ASSERT_TRUE(pelt::generate_feature_points(fs, a, r).ok());
    ASSERT_EQ(fs.points.size(), 21u);
    for (int k = 0; k < 3; ++k) {
        const glm::vec3 c = a.parts[2 + k].spheres[0].center;
        const glm::vec3 prev = a.parts[2 + (k == 0 ? 0 : k - 1)].spheres[0].center;
        const glm::vec3 next = a.parts[2 + (k == 2 ? 2 : k + 1)].spheres[0].center;
        const glm::vec3 axis = glm::normalize(next - prev);
        for (int j = 0; j < 7; ++j) {
            const pelt::feature_point& p = fs.points[std::size_t(7 * k + j)];
            const glm::vec3 d = p.position - c;
            EXPECT_NEAR(std::fabs(glm::dot(d, axis)), 0.0f, 1e-6f);       // in the ring plane
            EXPECT_NEAR(glm::length(d), g.radii[std::size_t(k)], 1e-6f);  // at D_k from the axis
            EXPECT_GE(p.position.x, -1e-6f);                              // on the skin side
            EXPECT_EQ(bool(p.flags & pelt::feature_projected), k < 2);
            EXPECT_EQ(fs.region_names[p.region], k == 2 ? "neck.lower" : "neck");
        }
        EXPECT_TRUE(fs.points[std::size_t(7 * k)].flags & pelt::feature_midline);
        EXPECT_TRUE(fs.points[std::size_t(7 * k + 6)].flags & pelt::feature_midline);
        EXPECT_FALSE(fs.points[std::size_t(7 * k + 3)].flags & pelt::feature_midline);
        EXPECT_NEAR(fs.points[std::size_t(7 * k + 3)].position.x, g.radii[std::size_t(k)], 1e-6f);
    }
}

TEST(FeaturePoints, MusclePathExtremesOutlineDisplacedMirrored) {
    const pelt::anatomy a = make_anatomy();
    pelt::skin_recipe r;
    auto mp = gen("path", pelt::generator_kind::muscle_path, "muscle.test.L");
    mp.count = 5;
    mp.threshold = 0.002f;
    r.generators.push_back(mp);
    auto ex = gen("ext", pelt::generator_kind::extremes, "bone.box");
    ex.which = pelt::extreme_up | pelt::extreme_front | pelt::extreme_left;
    ex.threshold = 0.001f;
    r.generators.push_back(ex);
    auto ol = gen("outline", pelt::generator_kind::plane_outline, "bone.box");
    ol.angle_begin_deg = 0.0f;
    ol.angle_end_deg = 180.0f;
    ol.count = 5;
    r.generators.push_back(ol);
    auto dp = gen("disp", pelt::generator_kind::displaced, nullptr);
    dp.source = "ext";
    dp.direction = glm::vec3(0.0f, 0.0f, 0.01f);
    r.generators.push_back(dp);
    auto mi = gen("mirr", pelt::generator_kind::mirrored, nullptr);
    mi.source = "path";
    r.generators.push_back(mi);
    pelt::feature_set fs;
    pelt::status s = pelt::generate_feature_points(fs, a, r);
    ASSERT_TRUE(s.ok()) << s.message();
    ASSERT_EQ(fs.generator_begin.size(), 6u);
    // Muscle path: arc length 0.2 in 5 steps; outward (+x) offset r + threshold.
    const float want_z[5] = {0.0f, 0.05f, 0.1f, 0.1f, 0.1f};
    const float want_y[5] = {0.0f, 0.0f, 0.0f, 0.05f, 0.1f};
    for (int k = 0; k < 5; ++k) {
        const glm::vec3 p = fs.points[std::size_t(k)].position;
        EXPECT_NEAR(p.x, 0.02f + 0.007f, 1e-6f);
        EXPECT_NEAR(p.z, want_z[k], 1e-6f);
        EXPECT_NEAR(p.y, want_y[k], 1e-6f);
        EXPECT_EQ(fs.region_names[fs.points[std::size_t(k)].region], "jaw");
    }
    // Extremes in bit order: left (+x), up (+y), front (+z).
    EXPECT_NEAR(glm::length(fs.points[5].position - glm::vec3(0.041f, 0.06f, 0.02f)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(fs.points[6].position - glm::vec3(0.04f, 0.061f, 0.02f)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(fs.points[7].position - glm::vec3(0.01f, 0.0f, 0.081f)), 0.0f, 1e-6f);
    // Outline: on the plane; front (0 deg) is the most forward vertex, up (90) the highest.
    for (std::uint32_t k = fs.generator_begin[2]; k < fs.generator_begin[3]; ++k) {
        EXPECT_EQ(fs.points[k].position.x, 0.0f);
        EXPECT_TRUE(fs.points[k].flags & pelt::feature_midline);
    }
    // Rays from the box centre (y 0.005, z 0.015) leave the projected
    // silhouette; at angle 0 (forward) through the edge from (y 0, z 0.08)
    // to (y 0.06, z 0.02), at z = 0.075.
    EXPECT_NEAR(fs.points[fs.generator_begin[2]].position.y, 0.005f, 1e-6f);
    EXPECT_NEAR(fs.points[fs.generator_begin[2]].position.z, 0.075f, 1e-5f);
    for (std::uint32_t k = fs.generator_begin[2] + 1; k < fs.generator_begin[3]; ++k) {
        // Each point is on the silhouette: no vertex lies further along its ray.
        const glm::vec3 c(0.0f, 0.005f, 0.015f);
        const glm::vec3 d = glm::normalize(fs.points[k].position - c);
        const float far = glm::dot(fs.points[k].position - c, d);
        for (const glm::vec3& q : a.parts[5].mesh.positions) {
            const glm::vec3 qq(0.0f, q.y, q.z);
            const glm::vec3 w = qq - c;
            if (glm::length(w - glm::dot(w, d) * d) < 1e-6f) {
                EXPECT_LE(glm::dot(w, d), far + 1e-6f);
            }
        }
    }
    // Displaced and mirrored.
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(glm::length(fs.points[fs.generator_begin[3] + k].position - fs.points[5 + k].position -
                                glm::vec3(0, 0, 0.01f)), 0.0f, 1e-6f);
    for (int k = 0; k < 5; ++k) {
        const glm::vec3 p = fs.points[fs.generator_begin[4] + k].position, q = fs.points[std::size_t(k)].position;
        EXPECT_EQ(p.x, -q.x);
        EXPECT_EQ(p.y, q.y);
        EXPECT_EQ(fs.points[fs.generator_begin[4] + k].region, fs.points[std::size_t(k)].region);
    }
}

TEST(FeaturePoints, ErrorsNameTheGeneratorAndPart) {
    const pelt::anatomy a = make_anatomy();
    pelt::skin_recipe r;
    pelt::feature_set fs;
    EXPECT_FALSE(pelt::generate_feature_points(fs, a, r).ok());
    r.generators.push_back(gen("eyes", pelt::generator_kind::eyelid_ring, "organ.eye.X"));
    pelt::status s = pelt::generate_feature_points(fs, a, r);
    EXPECT_NE(std::strstr(s.message(), "'eyes'"), nullptr) << s.message();
    EXPECT_NE(std::strstr(s.message(), "organ.eye.X"), nullptr) << s.message();
    r.generators[0].parts[0] = "muscle.test.L";
    s = pelt::generate_feature_points(fs, a, r);
    EXPECT_NE(std::strstr(s.message(), "no eyeball sphere"), nullptr) << s.message();
    r.generators[0] = gen("d", pelt::generator_kind::displaced, nullptr);
    r.generators[0].source = "nothing";
    s = pelt::generate_feature_points(fs, a, r);
    EXPECT_NE(std::strstr(s.message(), "'nothing'"), nullptr) << s.message();
    r.generators[0] = gen("m", pelt::generator_kind::marker_axis, "marker.neck.0");
    s = pelt::generate_feature_points(fs, a, r);
    EXPECT_NE(std::strstr(s.message(), "two marker"), nullptr) << s.message();
    r.generators[0] = gen("p", pelt::generator_kind::muscle_path, "muscle.test.L");
    r.generators[0].threshold = NAN;
    s = pelt::generate_feature_points(fs, a, r);
    EXPECT_NE(std::strstr(s.message(), "NaN"), nullptr) << s.message();
}

}  // namespace
