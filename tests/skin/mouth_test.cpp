#include "pelt/skin/mouth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <utility>

namespace {

// A skin band around a slit-like mouth hole lying along z (front-back) and y (up-down) in front of the origin.
pelt::mesh mouth_band(int n) {
    pelt::mesh m;
    for (int ring = 0; ring < 2; ++ring) {
        const float grow = ring == 0 ? 1.0f : 1.6f;
        for (int i = 0; i < n; ++i) {
            const float th = 6.2831853f * float(i) / float(n);
            m.positions.push_back({0.03f * grow * std::cos(th), 0.006f * grow * std::sin(th), 0.08f + 0.01f * std::cos(2 * th)});
        }
    }
    for (int i = 0; i < n; ++i) {
        const std::uint32_t a = std::uint32_t(i), b = std::uint32_t((i + 1) % n), c = std::uint32_t(n + (i + 1) % n),
                            d = std::uint32_t(n + i);
        m.indices.insert(m.indices.end(), {a, d, c, a, c, b});
    }
    return m;
}

TEST(mouth, cavity_closes_the_opening_behind_it) {
    const int n = 48;
    const pelt::mesh skin = mouth_band(n);
    std::vector<std::uint32_t> loop;
    for (int i = 0; i < n; ++i) loop.push_back(std::uint32_t(i));
    pelt::mouth_options o;
    auto cav = pelt::make_mouth_cavity(skin, loop.data(), loop.size(), o);
    ASSERT_TRUE(cav.has_value()) << cav.error().message();
    // The rim is the loop itself.
    for (int i = 0; i < n; ++i) EXPECT_EQ(cav->positions[std::size_t(i)], skin.positions[std::size_t(i)]);
    // Closed except for the rim: every edge has a twin except the n rim edges.
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
    for (std::size_t k = 0; k < cav->indices.size(); k += 3)
        for (int j = 0; j < 3; ++j) ++edges[{cav->indices[k + std::size_t(j)], cav->indices[k + std::size_t((j + 1) % 3)]}];
    int open = 0;
    for (const auto& e : edges) {
        EXPECT_EQ(e.second, 1);
        if (!edges.count({e.first.second, e.first.first})) {
            ++open;
            EXPECT_LT(e.first.first, std::uint32_t(n));
            EXPECT_LT(e.first.second, std::uint32_t(n));
        }
    }
    EXPECT_EQ(open, n);
    // Everything lies behind the front of the opening, the apex deepest.
    float front = -1e9f;
    for (int i = 0; i < n; ++i) front = std::max(front, skin.positions[std::size_t(i)].z);
    for (const glm::vec3& p : cav->positions) EXPECT_LE(p.z, front + 1e-6f);
    EXPECT_LT(cav->positions.back().z, 0.08f - 0.5f * 0.02f);
    // Taller inside than the slit (palate and floor), and normals face the cavity's axis.
    float top = 0.0f;
    for (const glm::vec3& p : cav->positions) top = std::max(top, p.y);
    EXPECT_GT(top, 0.006f * 1.5f);
    // Seen from in front of the opening, the cavity shows its inner side: its
    // triangles face a viewpoint out in front of the mouth.
    glm::vec3 c(0.0f);
    for (int i = 0; i < n; ++i) c += skin.positions[std::size_t(i)];
    c /= float(n);
    const glm::vec3 eye = c + glm::vec3(0.0f, 0.0f, 0.2f);
    int facing = 0, total = 0;
    for (std::size_t k = 0; k < cav->indices.size(); k += 3) {
        const glm::vec3 a = cav->positions[cav->indices[k]], b = cav->positions[cav->indices[k + 1]],
                        q = cav->positions[cav->indices[k + 2]];
        ++total;
        facing += glm::dot(glm::cross(b - a, q - a), eye - (a + b + q) / 3.0f) > 0.0f;
    }
    EXPECT_GT(facing, total * 6 / 10);  // the walls along the slit are seen edge-on
}

TEST(mouth, teeth_and_tongue_from_the_anatomy) {
    pelt::anatomy a;
    pelt::anatomy_part tongue;
    tongue.name = "organ.tongue";
    tongue.kind = pelt::part_kind::organ;
    tongue.capsules.push_back({{0, -0.02f, 0.0f}, {0, -0.02f, 0.05f}, 0.008f});
    a.parts.push_back(tongue);
    pelt::anatomy_part teeth;
    teeth.name = "bone.teeth";
    teeth.mesh.positions = {{0, 0, 0}, {0.01f, 0, 0}, {0, 0.01f, 0}};
    teeth.mesh.indices = {0, 1, 2};
    a.parts.push_back(teeth);
    auto t = pelt::anatomy_parts_mesh(a, "tongue");
    ASSERT_TRUE(t.has_value());
    ASSERT_FALSE(t->indices.empty());
    glm::vec3 lo(1e9f), hi(-1e9f);
    for (const glm::vec3& p : t->positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
        const float dz = std::max(0.0f, std::max(-p.z, p.z - 0.05f));
        EXPECT_NEAR(std::sqrt(p.x * p.x + (p.y + 0.02f) * (p.y + 0.02f) + dz * dz), 0.008f, 1e-5f);
    }
    EXPECT_NEAR(lo.z, -0.008f, 1e-5f);
    EXPECT_NEAR(hi.z, 0.058f, 1e-5f);
    auto th = pelt::anatomy_parts_mesh(a, "teeth");
    ASSERT_TRUE(th.has_value());
    EXPECT_EQ(th->indices.size(), 3u);
    EXPECT_EQ(th->normals.size(), 3u);
    auto none = pelt::anatomy_parts_mesh(a, "tusk");
    ASSERT_TRUE(none.has_value());
    EXPECT_TRUE(none->indices.empty());
}

TEST(mouth, bad_input_is_an_error) {
    const pelt::mesh skin = mouth_band(16);
    const std::uint32_t loop[3] = {0, 1, 2};
    const std::uint32_t out_of_range[3] = {0, 1, 999};
    EXPECT_FALSE(pelt::make_mouth_cavity(skin, loop, 2).has_value());
    EXPECT_FALSE(pelt::make_mouth_cavity(skin, nullptr, 3).has_value());
    EXPECT_FALSE(pelt::make_mouth_cavity(skin, out_of_range, 3).has_value());
    pelt::mouth_options o;
    o.depth = 0.0f;
    EXPECT_FALSE(pelt::make_mouth_cavity(skin, loop, 3, o).has_value());
    o = {};
    o.up = o.forward;
    EXPECT_FALSE(pelt::make_mouth_cavity(skin, loop, 3, o).has_value());
    const std::uint32_t same[3] = {0, 0, 0};
    EXPECT_FALSE(pelt::make_mouth_cavity(skin, same, 3).has_value());
    EXPECT_FALSE(pelt::anatomy_parts_mesh(pelt::anatomy{}, "").has_value());
}

}  // namespace
