#include <gtest/gtest.h>

#include <pelt/tissue/membrane.hpp>

#include "tissue_fixture.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

TEST(membrane, stays_exactly_at_rest_without_load) {
    pelt::mesh skin = tissue_test::skin_sheet(30);
    auto m = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true);
    ASSERT_TRUE(m) << m.error().message();
    EXPECT_GT(m->report().edge_springs, 0u);
    EXPECT_GT(m->report().bending_springs, 0u);
    EXPECT_EQ(m->report().fixed, 4u * 30u);
    std::vector<float> w(skin.positions.size(), 0.7f);
    ASSERT_TRUE(m->set_attachment_weights(w.data(), w.size()).ok());
    for (int f = 0; f < 20; ++f) ASSERT_TRUE(m->step(f % 2 ? 0.0f : 1.0f / 60.0f).ok());
    EXPECT_EQ(std::memcmp(m->positions().data(), skin.positions.data(), skin.positions.size() * sizeof(glm::vec3)), 0);
    EXPECT_EQ(m->energy(), 0.0);
}

TEST(membrane, energy_decreases_monotonically_over_sweeps) {
    pelt::mesh skin = tissue_test::skin_sheet(30);
    for (float dt : {0.0f, 1.0f / 60.0f}) {
        auto m = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true);
        ASSERT_TRUE(m);
        std::vector<float> w(skin.positions.size(), 0.0f);
        for (std::size_t i = 0; i < w.size(); ++i) w[i] = (skin.uvs[i].x > 0.3f && skin.uvs[i].x < 0.7f) ? 1.0f : 0.0f;
        ASSERT_TRUE(m->set_attachment_weights(w.data(), w.size()).ok());
        // Pull a band of the skin upward and outward.
        for (std::size_t i = 0; i < w.size(); ++i)
            if (w[i] > 0.0f) m->set_muscle_displacement(i, glm::vec3(0.0f, 0.004f * skin.uvs[i].y, 0.001f));
        m->begin_step(dt);
        double e = m->energy();
        const double e0 = e;
        EXPECT_GT(e0, 0.0);
        for (int k = 0; k < 60; ++k) {
            m->sweep();
            const double en = m->energy();
            EXPECT_LE(en, e * (1.0 + 1e-6) + 1e-12) << "sweep " << k << " dt " << dt;
            e = en;
        }
        EXPECT_LT(e, 0.5 * e0);
        m->end_step();
        for (std::size_t i = 0; i < w.size(); ++i) {
            if (!m->fixed(i)) continue;
            EXPECT_EQ(m->positions()[i], skin.positions[i]) << i;
        }
    }
}

TEST(membrane, job_system_gives_the_same_bits) {
    pelt::mesh skin = tissue_test::skin_sheet(40);
    pelt::context jobs;
    jobs.jobs.parallel_for = &tissue_test::reverse_jobs;
    auto a = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true);
    auto b = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, {}, jobs);
    ASSERT_TRUE(a && b);
    std::vector<float> w(skin.positions.size(), 1.0f);
    ASSERT_TRUE(a->set_attachment_weights(w.data(), w.size()).ok());
    ASSERT_TRUE(b->set_attachment_weights(w.data(), w.size()).ok());
    for (std::size_t i = 0; i < w.size(); ++i) {
        const glm::vec3 d(0.002f * std::sin(7.0f * skin.uvs[i].x), 0.0f, 0.001f * skin.uvs[i].y);
        a->set_muscle_displacement(i, d);
        b->set_muscle_displacement(i, d);
    }
    for (int f = 0; f < 5; ++f) {
        ASSERT_TRUE(a->step(1.0f / 60.0f).ok());
        ASSERT_TRUE(b->step(1.0f / 60.0f).ok());
    }
    EXPECT_EQ(std::memcmp(a->positions().data(), b->positions().data(), skin.positions.size() * sizeof(glm::vec3)), 0);
}

// Skipping settled vertices gives the same bits as relaxing every vertex, through
// a load on a small patch, a change of it, contact, zones, dynamic steps, a reset
// and the job system, while most of the sheet has nothing to do.
TEST(membrane, skipping_settled_vertices_gives_the_same_bits) {
    pelt::mesh skin = tissue_test::skin_sheet(40);
    pelt::context jobs;
    jobs.jobs.parallel_for = &tissue_test::reverse_jobs;
    pelt::membrane_params all;
    all.skip_settled = false;
    auto ref = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, all);
    auto a = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true);
    auto b = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, {}, jobs);
    ASSERT_TRUE(ref && a && b);
    ASSERT_FALSE(ref->params().skip_settled);
    ASSERT_TRUE(a->params().skip_settled);
    pelt::skin_membrane* ms[3] = {&*ref, &*a, &*b};
    const std::size_t n = skin.positions.size();
    std::vector<float> w(n, 0.0f);
    for (std::size_t i = 0; i < n; ++i)
        w[i] = glm::length(skin.uvs[i] - glm::vec2(0.3f, 0.4f)) < 0.12f ? 1.0f : 0.0f;
    for (pelt::skin_membrane* m : ms) ASSERT_TRUE(m->set_attachment_weights(w.data(), n).ok());
    auto load = [&](float s) {
        for (pelt::skin_membrane* m : ms)
            for (std::size_t i = 0; i < n; ++i)
                m->set_muscle_displacement(i, w[i] > 0.0f ? glm::vec3(0.003f * s, 0.001f, 0.002f * s * skin.uvs[i].y)
                                                          : glm::vec3(0.0f));
    };
    int checks = 0;
    auto same = [&](const char* what) {
        ++checks;
        for (int k = 1; k < 3; ++k)
            ASSERT_EQ(std::memcmp(ms[k]->positions().data(), ref->positions().data(), n * sizeof(glm::vec3)), 0)
                << what << (k == 1 ? " (sequential)" : " (job system)");
    };
    std::size_t moved = 0;
    load(1.0f);
    for (int f = 0; f < 8; ++f)
        for (pelt::skin_membrane* m : ms) ASSERT_TRUE(m->step(0.0f).ok());
    same("quasi-static steps");
    for (std::size_t i = 0; i < n; ++i) moved += ref->positions()[i] != skin.positions[i];
    EXPECT_GT(moved, 0u);
    load(0.5f);
    for (int f = 0; f < 4; ++f)
        for (pelt::skin_membrane* m : ms) ASSERT_TRUE(m->step(0.0f).ok());
    same("after the load changed");
    // Contact: a sphere pushing into the loaded patch.
    std::vector<std::uint32_t> near;
    for (std::uint32_t i = 0; i < n; ++i)
        if (w[i] > 0.0f) near.push_back(i);
    const glm::vec3 centre = skin.positions[near[near.size() / 2]] + glm::vec3(0.0f, 0.0f, -0.004f);
    for (pelt::skin_membrane* m : ms) {
        m->keep_outside_sphere(centre, 0.006f, near.data(), near.size());
        ASSERT_TRUE(m->step(0.0f).ok());
    }
    same("contact");
    // A zone: only the left half solves; then the whole sheet again.
    std::vector<std::uint8_t> mask(n);
    for (std::size_t i = 0; i < n; ++i) mask[i] = skin.uvs[i].x < 0.5f;
    for (pelt::skin_membrane* m : ms) {
        m->solve_only(mask.data());
        ASSERT_TRUE(m->step(0.0f).ok());
        ASSERT_TRUE(m->step(1.0f / 60.0f).ok());
        m->solve_only(nullptr);
    }
    same("zones");
    for (int f = 0; f < 6; ++f)
        for (pelt::skin_membrane* m : ms) ASSERT_TRUE(m->step(f % 3 ? 1.0f / 60.0f : 0.0f).ok());
    same("dynamic and quasi-static steps");
    for (pelt::skin_membrane* m : ms) {
        m->clear_muscle_displacements();
        ASSERT_TRUE(m->step(0.0f).ok());
    }
    same("released");
    for (pelt::skin_membrane* m : ms) {
        m->reset();
        m->put_at_rest(near[0]);
    }
    load(1.0f);
    for (pelt::skin_membrane* m : ms) ASSERT_TRUE(m->step(0.0f).ok());
    same("after a reset");
    EXPECT_EQ(checks, 7);
}

TEST(membrane, bad_input_is_reported) {
    pelt::mesh empty;
    auto e = pelt::skin_membrane::build(pelt::view_of(empty), nullptr, true);
    ASSERT_FALSE(e);
    EXPECT_EQ(e.error().code(), pelt::errc::invalid_mesh);
    pelt::mesh flat;
    flat.positions = {glm::vec3(0), glm::vec3(1, 0, 0), glm::vec3(2, 0, 0)};
    flat.indices = {0, 1, 2};
    auto f = pelt::skin_membrane::build(pelt::view_of(flat), nullptr, true);
    ASSERT_FALSE(f);
    EXPECT_EQ(f.error().code(), pelt::errc::degenerate_input);
    pelt::mesh skin = tissue_test::skin_sheet(4);
    skin.positions[3].x = std::nanf("");
    auto n = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true);
    ASSERT_FALSE(n);
    EXPECT_EQ(n.error().code(), pelt::errc::invalid_mesh);
    skin = tissue_test::skin_sheet(4);
    pelt::membrane_params p;
    p.iterations = 0;
    EXPECT_FALSE(pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, p));
    p = {};
    p.young_modulus = -1.0f;
    EXPECT_FALSE(pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, p));
    p = {};
    p.damping = 2.0f;
    EXPECT_FALSE(pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, p));
    p = {};
    p.bending = 4e37f;  // finite, but its springs would overflow
    EXPECT_FALSE(pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, p));
    p = {};
    p.young_modulus = 1e-30f;  // the high-strain ratio would overflow
    EXPECT_FALSE(pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, p));
    auto ok = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true);
    ASSERT_TRUE(ok);
    EXPECT_FALSE(ok->step(-1.0f).ok());
    EXPECT_FALSE(ok->step(std::nanf("")).ok());
    std::vector<float> w(skin.positions.size(), 1.5f);
    EXPECT_FALSE(ok->set_attachment_weights(w.data(), w.size()).ok());
    EXPECT_FALSE(ok->set_attachment_weights(w.data(), 3).ok());
}

TEST(membrane, bone_attached_vertices_stay_put) {
    pelt::mesh skin = tissue_test::skin_sheet(20);
    std::vector<std::uint8_t> fixed(skin.positions.size(), 0);
    for (std::size_t i = 0; i < fixed.size(); ++i) fixed[i] = skin.uvs[i].x > 0.45f && skin.uvs[i].x < 0.55f;  // a bony ridge
    auto m = pelt::skin_membrane::build(pelt::view_of(skin), fixed.data(), false);
    ASSERT_TRUE(m);
    std::vector<float> w(skin.positions.size(), 1.0f);
    ASSERT_TRUE(m->set_attachment_weights(w.data(), w.size()).ok());
    for (std::size_t i = 0; i < w.size(); ++i) m->set_muscle_displacement(i, glm::vec3(0.003f, 0.002f, 0.0f));
    for (int f = 0; f < 10; ++f) ASSERT_TRUE(m->step(1.0f / 60.0f).ok());
    std::size_t moved = 0;
    for (std::size_t i = 0; i < w.size(); ++i) {
        if (fixed[i]) {
            EXPECT_EQ(m->positions()[i], skin.positions[i]) << i;
        } else if (glm::length(m->positions()[i] - skin.positions[i]) > 1e-3f) {
            ++moved;
        }
    }
    EXPECT_GT(moved, w.size() / 2);  // the boundary is free: fix_boundary = false
    EXPECT_EQ(m->report().fixed, std::size_t(std::count(fixed.begin(), fixed.end(), std::uint8_t(1))));
}
