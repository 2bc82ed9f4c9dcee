#include <gtest/gtest.h>

#include <pelt/tissue/tissue_model.hpp>
#include <pelt/wrinkles/runtime.hpp>
#include <pelt/wrinkles/strain.hpp>

#include "tissue_fixture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace {

struct scene {
    pelt::mesh skin;
    tissue_test::muscle_grid muscle;
    pelt::tissue_setup setup;
    explicit scene(int n = 40) : skin(tissue_test::skin_sheet(n)) {
        setup.skin = pelt::view_of(skin);
        setup.muscles = &muscle.desc;
        setup.muscle_count = 1;
    }
};

float edge_length(const pelt::vec3_view& p, std::uint32_t a, std::uint32_t b) { return glm::length(p[a] - p[b]); }

}  // namespace

TEST(tissue_model, activation_zero_leaves_the_skin_exactly_at_rest) {
    scene s;
    auto t = pelt::tissue_model::create(s.setup);
    ASSERT_TRUE(t) << t.error().message();
    EXPECT_GT(t->binding_count(0), 100u);
    for (int f = 0; f < 30; ++f) ASSERT_TRUE(t->step(1.0f / 60.0f).ok());
    const pelt::vec3_view p = t->positions();
    ASSERT_EQ(p.size(), s.skin.positions.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        const glm::vec3 q = p[i];
        ASSERT_EQ(std::memcmp(&q, &s.skin.positions[i], sizeof(q)), 0) << i;
    }
}

TEST(tissue_model, contraction_shortens_fibre_edges_and_strain_is_compressive_across_furrows) {
    scene s;
    auto t = pelt::tissue_model::create(s.setup);
    ASSERT_TRUE(t) << t.error().message();
    ASSERT_TRUE(t->set_activation(0, 1.0f).ok());
    for (int f = 0; f < 40; ++f) ASSERT_TRUE(t->step(0.0f).ok());
    const pelt::vec3_view p = t->positions();
    const pelt::vec3_view r = pelt::view_of(s.skin).positions;
    const int n = 40;
    // Vertical (fibre) and horizontal edges over the muscle belly.
    double fibre = 0.0, fibre_rest = 0.0, across = 0.0, across_rest = 0.0;
    for (int j = 14; j <= 24; ++j)
        for (int i = 17; i <= 23; ++i) {
            const std::uint32_t a = j * (n + 1) + i;
            fibre += edge_length(p, a, a + n + 1);
            fibre_rest += edge_length(r, a, a + n + 1);
            across += edge_length(p, a, a + 1);
            across_rest += edge_length(r, a, a + 1);
        }
    EXPECT_LT(fibre / fibre_rest, 0.8);
    EXPECT_GT(across / across_rest, 0.95);
    EXPECT_LT(across / across_rest, 1.05);

    // strain.hpp sees the compression along the fibres (across horizontal
    // furrow lines) over the muscle, and almost none far from it.
    auto rest = pelt::strain_rest::build(pelt::view_of(s.skin));
    ASSERT_TRUE(rest);
    std::vector<pelt::triangle_strain> st(rest->triangle_count());
    ASSERT_TRUE(pelt::compute_strain(st.data(), *rest, p).ok());
    double inside = 0.0, outside = 0.0;
    int ni = 0, no = 0;
    for (std::size_t tri = 0; tri < st.size(); ++tri) {
        const glm::uvec3 f = rest->triangle(tri);
        const glm::vec2 c = (s.skin.uvs[f.x] + s.skin.uvs[f.y] + s.skin.uvs[f.z]) / 3.0f;
        const float comp = st[tri].compression_across(glm::vec2(1.0f, 0.0f));  // horizontal furrow
        if (c.x > 0.42f && c.x < 0.58f && c.y > 0.35f && c.y < 0.6f) {
            inside += comp;
            ++ni;
            EXPECT_LT(st[tri].stretch_min, 0.95f) << tri;
            EXPECT_GT(std::fabs(st[tri].dir_min.y), 0.9f) << tri;  // least stretch along the fibres (v)
            EXPECT_LT(st[tri].stretch_along(glm::vec2(0.0f, 1.0f)), 0.95f) << tri;
        } else if (c.x < 0.12f || c.x > 0.88f) {
            outside += comp;
            ++no;
        }
    }
    ASSERT_GT(ni, 0);
    ASSERT_GT(no, 0);
    EXPECT_GT(inside / ni, 0.2);
    EXPECT_LT(outside / no, 0.01);
}

TEST(tissue_model, contraction_deepens_the_furrow_over_the_muscle_in_the_runtime) {
    for (pelt::membrane_model model : {pelt::membrane_model::biaxial, pelt::membrane_model::springs}) {
    scene s;
    s.setup.membrane.model = model;
    auto t = pelt::tissue_model::create(s.setup);
    ASSERT_TRUE(t) << t.error().message();
    pelt::image_rgba8 base;
    ASSERT_TRUE(pelt::resize_image(base, 128, 128, 4, std::uint8_t(200)).ok());
    const glm::vec2 over[] = {{0.40f, 0.48f}, {0.5f, 0.48f}, {0.60f, 0.48f}};   // across the muscle belly
    const glm::vec2 away[] = {{0.05f, 0.48f}, {0.1f, 0.48f}, {0.15f, 0.48f}};  // far to the side
    pelt::runtime_furrow fr[2];
    fr[0].points = over;
    fr[0].point_count = 3;
    fr[1].points = away;
    fr[1].point_count = 3;
    for (auto& f : fr) {
        f.params.band = 0.03f;
        f.params.depth = 2.0f;
    }
    pelt::runtime_setup rs;
    rs.base_color = &base;
    rs.furrows = fr;
    rs.furrow_count = 2;
    rs.rest_mesh = pelt::view_of(s.skin);
    rs.params.drive = pelt::wrinkle_drive::strain;
    auto rt = pelt::wrinkle_runtime::create(rs);
    ASSERT_TRUE(rt) << rt.error().message();
    float last = -1.0f;
    for (float a : {0.0f, 0.3f, 0.6f, 1.0f}) {
        ASSERT_TRUE(t->set_activation(0, a).ok());
        for (int f = 0; f < 30; ++f) ASSERT_TRUE(t->step(0.0f).ok());
        ASSERT_TRUE(rt->update(0.0f, t->positions()).ok());
        const float depth = rt->furrow_depth(0);
        if (a == 0.0f) {
            EXPECT_EQ(depth, 0.0f);
        } else {
            EXPECT_GT(depth, last + 0.05f) << a;
        }
        last = depth;
        std::printf("model %d, activation %.1f: furrow over the muscle %.3f, 2 cm to its side %.3f\n", int(model),
                    double(a), double(depth), double(rt->furrow_depth(1)));
        // The spring network resists compression, so the furrow beside the
        // muscle stays flat; the biaxial skin does not, and the muscle drags
        // the skin beside it along, compressed (about a tenth of the depth
        // over the muscle, 2 cm away).
        if (model == pelt::membrane_model::springs) {
            EXPECT_LT(rt->furrow_depth(1), 0.05f) << a;
        } else {
            EXPECT_LT(rt->furrow_depth(1), 0.15f * depth + 1e-6f) << a;
        }
    }
    EXPECT_GT(last, 0.5f);
    }
}

TEST(tissue_model, action_units_drive_named_muscles) {
    scene s;
    auto t = pelt::tissue_model::create(s.setup);
    ASSERT_TRUE(t) << t.error().message();
    ASSERT_TRUE(t->set_action_unit(1, 0.6f).ok());  // inner brow raiser -> frontalis.medial.L
    EXPECT_FLOAT_EQ(t->activation(0), 0.6f);
    ASSERT_TRUE(t->set_action_unit(12, 1.0f).ok());
    EXPECT_FLOAT_EQ(t->activation(0), 0.6f);
    EXPECT_FALSE(t->set_action_unit(99, 1.0f).ok());
    EXPECT_FALSE(t->set_action_unit(1, 2.0f).ok());
    // An explicit table.
    const pelt::au_muscle rows[] = {{12, 0, 0.5f}};
    s.setup.action_units = rows;
    s.setup.action_unit_count = 1;
    auto u = pelt::tissue_model::create(s.setup);
    ASSERT_TRUE(u) << u.error().message();
    ASSERT_TRUE(u->set_action_unit(12, 1.0f).ok());
    EXPECT_FLOAT_EQ(u->activation(0), 0.5f);
    ASSERT_TRUE(u->set_action_unit(1, 1.0f).ok());
    EXPECT_FLOAT_EQ(u->activation(0), 0.5f);
}

TEST(tissue_model, no_allocation_per_frame_and_deterministic) {
    tissue_test::counting_heap heap;
    pelt::allocator table{&tissue_test::counting_heap::allocate, &tissue_test::counting_heap::deallocate, &heap};
    pelt::context ctx;
    ctx.alloc = &table;
    scene s;
    auto t = pelt::tissue_model::create(s.setup, ctx);
    ASSERT_TRUE(t) << t.error().message();
    EXPECT_GT(heap.allocations, 0u);
    pelt::context jobs;
    jobs.jobs.parallel_for = &tissue_test::reverse_jobs;
    auto u = pelt::tissue_model::create(s.setup, jobs);
    ASSERT_TRUE(u);
    const std::size_t before = heap.allocations;
    for (int f = 0; f < 40; ++f) {
        const float a = 0.5f + 0.5f * std::sin(0.3f * f);
        ASSERT_TRUE(t->set_action_unit(1, a).ok());
        ASSERT_TRUE(u->set_action_unit(1, a).ok());
        ASSERT_TRUE(t->step(1.0f / 60.0f).ok());
        ASSERT_TRUE(u->step(1.0f / 60.0f).ok());
    }
    EXPECT_EQ(heap.allocations, before);
    const pelt::vec3_view a = t->positions(), b = u->positions();
    for (std::size_t i = 0; i < a.size(); ++i) {
        const glm::vec3 x = a[i], y = b[i];
        ASSERT_EQ(std::memcmp(&x, &y, sizeof(x)), 0) << i;
    }
}

TEST(tissue_model, bad_input_is_reported) {
    {
        scene s;
        pelt::mesh empty;
        s.setup.skin = pelt::view_of(empty);
        auto t = pelt::tissue_model::create(s.setup);
        ASSERT_FALSE(t);
        EXPECT_EQ(t.error().code(), pelt::errc::invalid_mesh);
        EXPECT_NE(std::strstr(t.error().message(), "tissue skin"), nullptr) << t.error().message();
    }
    {
        scene s;
        s.muscle.control[7].z = std::nanf("");
        auto t = pelt::tissue_model::create(s.setup);
        ASSERT_FALSE(t);
        EXPECT_NE(std::strstr(t.error().message(), "frontalis.medial.L"), nullptr) << t.error().message();
        EXPECT_NE(std::strstr(t.error().message(), "NaN"), nullptr) << t.error().message();
    }
    {
        scene s;
        for (auto& c : s.muscle.control) c.z += 1.0f;  // a metre away from the skin
        auto t = pelt::tissue_model::create(s.setup);
        ASSERT_FALSE(t);
        EXPECT_NE(std::strstr(t.error().message(), "binds no skin vertex"), nullptr) << t.error().message();
    }
    {
        scene s;
        s.setup.muscles = nullptr;
        EXPECT_FALSE(pelt::tissue_model::create(s.setup));
    }
    {
        scene s;
        auto t = pelt::tissue_model::create(s.setup);
        ASSERT_TRUE(t);
        EXPECT_FALSE(t->set_activation(0, 1.5f).ok());
        EXPECT_FALSE(t->set_activation(0, -0.5f).ok());
        EXPECT_FALSE(t->set_activation(0, std::nanf("")).ok());
        EXPECT_FALSE(t->set_activation(3, 0.5f).ok());
        EXPECT_FALSE(t->step(-1.0f).ok());
        EXPECT_FALSE(t->step(1e-9f).ok());  // would make the inertia term overflow
        EXPECT_TRUE(t->step(0.0f).ok());
    }
    {
        scene s;
        s.skin.positions[5].x = 3e7f;  // far beyond any face: units are wrong
        auto t = pelt::tissue_model::create(s.setup);
        ASSERT_FALSE(t);
        EXPECT_EQ(t.error().code(), pelt::errc::invalid_mesh);
        EXPECT_NE(std::strstr(t.error().message(), "rescale"), nullptr) << t.error().message();
    }
}

// Influence zones: a muscle in one corner of the sheet and one in the
// other; with only the first active, a zone solve moves only its zone and
// gives the full solve's positions within 1% of the largest displacement.
// The full solve carries deformation past the zone's edge, where the zone
// solve holds the skin at rest; it fades over about sqrt(E t / connective),
// 5.5 mm with the skin bound to the flesh at 1e9 N/m^3 as here (with the
// paper's 8000 N/m^3 it is metres: the whole face moves a little and zones
// are an approximation). A far smaller zone misses by more, which the test
// checks too, so the comparison can fail.
namespace {
struct two_muscles {
    pelt::mesh skin = tissue_test::skin_sheet(60);
    tissue_test::muscle_grid a{"frontalis.medial.L", 0.10f, 0.30f, 0.10f, 0.40f};
    tissue_test::muscle_grid b{"zygomaticus_major.L", 0.65f, 0.90f, 0.55f, 0.90f};
    pelt::muscle_desc descs[2];
    pelt::tissue_setup setup;
    two_muscles() {
        descs[0] = a.desc;
        descs[1] = b.desc;
        setup.skin = pelt::view_of(skin);
        setup.muscles = descs;
        setup.muscle_count = 2;
        setup.membrane.connective = 1e9f;
    }
};

std::vector<glm::vec3> settle_first(const pelt::tissue_setup& setup, float radius, std::size_t* solved,
                                    const pelt::context& ctx = pelt::default_context()) {
    pelt::tissue_setup s = setup;
    s.zone_radius = radius;
    auto t = pelt::tissue_model::create(s, ctx);
    EXPECT_TRUE(t) << t.error().message();
    if (!t) return {};
    EXPECT_TRUE(t->set_activation(0, 1.0f).ok());
    for (int f = 0; f < 60; ++f) EXPECT_TRUE(t->step(0.0f).ok());
    if (solved) *solved = t->solved_vertex_count();
    const pelt::vec3_view p = t->positions();
    std::vector<glm::vec3> out(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) out[i] = p[i];
    return out;
}
}  // namespace

TEST(tissue_model, zones_solve_only_active_muscles_and_match_the_full_solve) {
    for (pelt::membrane_model model : {pelt::membrane_model::biaxial, pelt::membrane_model::springs}) {
    two_muscles m;
    m.setup.membrane.model = model;
    const std::size_t n = m.skin.positions.size();
    std::size_t solved_full = 0, solved_zone = 0, solved_small = 0;
    const std::vector<glm::vec3> full = settle_first(m.setup, 0.0f, &solved_full);
    const std::vector<glm::vec3> zone = settle_first(m.setup, 0.03f, &solved_zone);
    const std::vector<glm::vec3> small = settle_first(m.setup, 0.002f, &solved_small);
    ASSERT_EQ(full.size(), n);
    ASSERT_EQ(zone.size(), n);
    float largest = 0.0f, diff = 0.0f, diff_small = 0.0f;
    for (std::size_t i = 0; i < n; ++i) {
        largest = std::max(largest, glm::length(full[i] - m.skin.positions[i]));
        diff = std::max(diff, glm::length(zone[i] - full[i]));
        diff_small = std::max(diff_small, glm::length(small[i] - full[i]));
    }
    EXPECT_GT(largest, 1e-3f);
    EXPECT_LT(solved_zone, solved_full / 2) << solved_zone << " of " << solved_full;
    std::printf("model %d zones: %zu of %zu vertices solved, largest displacement %.3f mm, zone solve differs by %.4f mm "
                "(%.2f%%); a 2 mm zone by %.4f mm\n",
                int(model), solved_zone, solved_full, largest * 1e3, diff * 1e3, 100.0 * diff / largest, diff_small * 1e3);
    EXPECT_LT(diff, 0.01f * largest) << diff << " vs largest displacement " << largest;
    EXPECT_GT(diff_small, 0.01f * largest) << "a 2 mm zone should miss the full solve";
    // The second muscle's corner never moves in the zone solve.
    for (std::size_t i = 0; i < n; ++i)
        if (m.skin.uvs[i].x > 0.75f && m.skin.uvs[i].y > 0.75f) {
            ASSERT_EQ(zone[i], m.skin.positions[i]) << i;
        }

    // Through a job system (chunks run in reverse): bit-identical.
    pelt::context jobs;
    jobs.jobs.parallel_for = &tissue_test::reverse_jobs;
    const std::vector<glm::vec3> zone_jobs = settle_first(m.setup, 0.03f, nullptr, jobs);
    ASSERT_EQ(zone_jobs.size(), n);
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(std::memcmp(&zone[i], &zone_jobs[i], sizeof(glm::vec3)), 0) << i;
    }
}

TEST(tissue_model, a_released_zone_settles_back_exactly_to_rest) {
    two_muscles m;
    pelt::tissue_setup s = m.setup;
    s.zone_radius = 0.03f;
    auto t = pelt::tissue_model::create(s);
    ASSERT_TRUE(t) << t.error().message();
    ASSERT_TRUE(t->has_zones());
    EXPECT_GT(t->zone_size(0), t->binding_count(0));
    EXPECT_EQ(t->solved_vertex_count(), 0u);  // nothing active: nothing solved
    ASSERT_TRUE(t->set_activation(0, 1.0f).ok());
    for (int f = 0; f < 20; ++f) ASSERT_TRUE(t->step(1.0f / 60.0f).ok());
    EXPECT_TRUE(t->zone_live(0));
    EXPECT_FALSE(t->zone_live(1));
    ASSERT_TRUE(t->set_activation(0, 0.0f).ok());
    int frames = 0;
    while (t->zone_live(0) && frames < 2000) {
        ASSERT_TRUE(t->step(1.0f / 60.0f).ok());
        ++frames;
    }
    EXPECT_FALSE(t->zone_live(0)) << "still live after " << frames << " frames";
    EXPECT_GT(frames, 1);
    EXPECT_EQ(t->solved_vertex_count(), 0u);
    const pelt::vec3_view p = t->positions();
    for (std::size_t i = 0; i < p.size(); ++i) {
        const glm::vec3 q = p[i];
        ASSERT_EQ(std::memcmp(&q, &m.skin.positions[i], sizeof(q)), 0) << i;
    }
}

TEST(tissue_model, bad_zone_parameters_are_reported) {
    two_muscles m;
    for (float r : {-0.01f, std::nanf(""), std::numeric_limits<float>::infinity()}) {
        pelt::tissue_setup s = m.setup;
        s.zone_radius = r;
        auto t = pelt::tissue_model::create(s);
        ASSERT_FALSE(t) << r;
        EXPECT_NE(std::string(t.error().message()).find("zone radius"), std::string::npos) << t.error().message();
    }
    pelt::tissue_setup s = m.setup;
    s.zone_radius = 0.03f;
    s.zone_rest_tolerance = 0.0f;
    EXPECT_FALSE(pelt::tissue_model::create(s));
}
