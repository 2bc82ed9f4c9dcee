#include <gtest/gtest.h>

#include <pelt/tissue/membrane.hpp>

#include "tissue_fixture.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace {
pelt::membrane_params with_model(pelt::membrane_model model) {
    pelt::membrane_params p;
    p.model = model;
    return p;
}
const pelt::membrane_model both_models[] = {pelt::membrane_model::biaxial, pelt::membrane_model::springs};
}  // namespace

TEST(membrane, stays_exactly_at_rest_without_load) {
    pelt::mesh skin = tissue_test::skin_sheet(30);
    for (pelt::membrane_model model : both_models) {
    auto m = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, with_model(model));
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
}

TEST(membrane, energy_decreases_monotonically_over_sweeps) {
    pelt::mesh skin = tissue_test::skin_sheet(30);
    for (pelt::membrane_model model : both_models)
    for (float dt : {0.0f, 1.0f / 60.0f}) {
        auto m = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, with_model(model));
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
            EXPECT_LE(en, e * (1.0 + 1e-6) + 1e-12) << "sweep " << k << " dt " << dt << " model " << int(model);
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

// Two-thread and reversed job hooks against none: the same bits. The sheet is
// large enough (14641 vertices) that every color spans several 1024-vertex chunks.
TEST(membrane, job_system_gives_the_same_bits) {
    pelt::mesh skin = tissue_test::skin_sheet(120);
    for (int hook = 0; hook < 2; ++hook)
    for (pelt::membrane_model model : both_models) {
    pelt::context jobs;
    jobs.jobs.parallel_for = hook ? &tissue_test::two_thread_jobs : &tissue_test::reverse_jobs;
    auto a = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, with_model(model));
    auto b = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, with_model(model), jobs);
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
    EXPECT_EQ(std::memcmp(a->positions().data(), b->positions().data(), skin.positions.size() * sizeof(glm::vec3)), 0)
        << (hook ? "two threads" : "reversed chunks") << ", model " << int(model);
    EXPECT_NE(std::memcmp(a->positions().data(), skin.positions.data(), skin.positions.size() * sizeof(glm::vec3)), 0);
    }
}

// Skipping settled vertices gives the same bits as relaxing every vertex, through
// a load on a small patch, a change of it, contact, zones, dynamic steps, a reset
// and the job system, while most of the sheet has nothing to do.
TEST(membrane, skipping_settled_vertices_gives_the_same_bits) {
    pelt::mesh skin = tissue_test::skin_sheet(40);
    pelt::context jobs;
    jobs.jobs.parallel_for = &tissue_test::reverse_jobs;
    for (pelt::membrane_model model : both_models) {
    pelt::membrane_params all = with_model(model);
    all.skip_settled = false;
    auto ref = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, all);
    auto a = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, with_model(model));
    auto b = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, with_model(model), jobs);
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

// ---------------------------------------------------------------------------
// The biaxial law (Wu et al. 1999): plane stress per triangle, two phases,
// Poisson, no compression stress.

namespace {

// A flat strip in the xy plane, nx x ny quads over [0, length] x [0, width].
struct strip {
    int nx, ny;
    float length, width;
    pelt::mesh mesh;
    strip(int nx_, int ny_, float length_, float width_) : nx(nx_), ny(ny_), length(length_), width(width_) {
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i) mesh.positions.push_back({length * float(i) / nx, width * float(j) / ny, 0.0f});
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const std::uint32_t a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
                // Alternate the diagonal so the strip has no preferred shear direction.
                if ((i + j) % 2) {
                    for (std::uint32_t x : {a, c, d, a, d, b}) mesh.indices.push_back(x);
                } else {
                    for (std::uint32_t x : {a, c, b, b, c, d}) mesh.indices.push_back(x);
                }
            }
    }
    std::size_t id(int i, int j) const { return std::size_t(j) * (nx + 1) + i; }
};

pelt::membrane_params pulled_params(pelt::membrane_model model) {
    pelt::membrane_params p;
    p.model = model;
    p.connective = 0.0f;      // nothing but the ends holds it
    p.normal_support = 0.0f;
    p.bending = 0.0f;
    p.attachment = 1.0e13f;   // the ends are clamped by stiff anchors
    p.iterations = 500;
    return p;
}

// The strip's ends held by sliding grips (stiff anchors along x; their y
// follows the strip from step to step, so the grips take no lateral load
// and the stress is uniaxial) and pulled apart by `strain` of its length:
// the reaction force (N) at the right end and the strip's axial and lateral
// strains in its middle third.
struct pull_result {
    double force = 0.0, strain_x = 0.0, strain_y = 0.0;
    double triangle_energy = 0.0;
};
pull_result pull(const strip& s, const pelt::membrane_params& p, float strain, int steps) {
    pull_result r;
    auto m = pelt::skin_membrane::build(pelt::view_of(s.mesh), nullptr, false, p);
    EXPECT_TRUE(m) << m.error().message();
    if (!m) return r;
    const std::size_t n = s.mesh.positions.size();
    std::vector<float> w(n, 0.0f);
    for (int j = 0; j <= s.ny; ++j) w[s.id(0, j)] = w[s.id(s.nx, j)] = 1.0f;
    EXPECT_TRUE(m->set_attachment_weights(w.data(), n).ok());
    // Start from the stretch without lateral contraction; the solve finds the rest.
    std::vector<glm::vec3> start(s.mesh.positions.begin(), s.mesh.positions.end());
    for (glm::vec3& x : start) x.x *= 1.0f + strain;
    EXPECT_TRUE(m->set_positions(start.data(), n).ok());
    for (int k = 0; k < steps; ++k) {
        for (int j = 0; j <= s.ny; ++j)
            for (int end = 0; end < 2; ++end) {
                const std::size_t i = s.id(end ? s.nx : 0, j);
                // The left grip's middle vertex holds the strip in place.
                const float y = end == 0 && j == s.ny / 2 ? s.mesh.positions[i].y : m->positions()[i].y;
                m->set_muscle_displacement(i, glm::vec3(end ? strain * s.length : 0.0f, y - s.mesh.positions[i].y, 0.0f));
            }
        EXPECT_TRUE(m->step(0.0f).ok());
    }
    const std::vector<glm::vec3> x(m->positions().begin(), m->positions().end());
    for (int j = 0; j <= s.ny; ++j) {
        const std::size_t i = s.id(s.nx, j);
        r.force += double(m->anchor_stiffness(i)) * double(m->targets()[i].x - x[i].x);
    }
    const int i0 = s.nx / 3, i1 = s.nx - s.nx / 3, jm = s.ny / 2;
    r.strain_x = double(x[s.id(i1, jm)].x - x[s.id(i0, jm)].x) / (double(i1 - i0) / s.nx * s.length) - 1.0;
    double wy = 0.0;
    for (int i = i0; i <= i1; ++i) wy += double(x[s.id(i, s.ny)].y - x[s.id(i, 0)].y);
    r.strain_y = wy / double(i1 - i0 + 1) / s.width - 1.0;
    r.triangle_energy = m->triangle_energy();
    return r;
}

// Wu's two-phase law, uniaxial: E1 e up to the threshold, slope E2 above.
double two_phase_stress(double e, const pelt::membrane_params& p) {
    return double(p.young_modulus) * e +
           (e > p.strain_threshold ? double(p.young_modulus_high - p.young_modulus) * (e - p.strain_threshold) : 0.0);
}

}  // namespace

TEST(membrane_biaxial, uniaxial_stretch_gives_the_two_phase_stress) {
    const strip s(30, 6, 0.1f, 0.02f);
    const pelt::membrane_params p = pulled_params(pelt::membrane_model::biaxial);
    for (float strain : {0.05f, 0.2f, 0.6f}) {  // the first phase twice, then well into the second
        const pull_result r = pull(s, p, strain, 40);
        const double stress = r.force / (double(s.width) * double(p.thickness));
        const double want = two_phase_stress(r.strain_x, p);
        std::printf("uniaxial %.2f: middle strain %.4f, stress %.4f MPa, two-phase law %.4f MPa (%.2f%%), lateral %.4f\n",
                    double(strain), r.strain_x, stress * 1e-6, want * 1e-6, 100.0 * (stress / want - 1.0), r.strain_y);
        EXPECT_NEAR(stress, want, 0.02 * want) << strain;
        EXPECT_GT(r.strain_x, 0.9 * strain);
        if (strain > 0.5f) {
            EXPECT_GT(r.strain_x, double(p.strain_threshold));
        }
    }
}

// Tension-field theory leaves the lateral strain of a uniaxially stretched
// strip free below -nu e (contracting further wrinkles the skin at no
// cost), so the solve may land past -nu e but never short of it: on this
// strip it lands 0.01-0.05 past it (0.371 for nu = 0.333). Within
// [nu - 0.005, nu + 0.06]; a law without the Poisson coupling gives 0.
TEST(membrane_biaxial, poisson_contraction_matches_the_coefficient) {
    const strip s(30, 6, 0.1f, 0.02f);
    for (float nu : {0.333f, 0.1f, 0.45f}) {
        pelt::membrane_params p = pulled_params(pelt::membrane_model::biaxial);
        p.poisson = nu;
        const pull_result r = pull(s, p, 0.1f, 40);
        const double ratio = -r.strain_y / r.strain_x;
        std::printf("poisson %.3f: lateral / axial strain %.4f\n", double(nu), ratio);
        EXPECT_GE(ratio, double(nu) - 0.005) << nu;
        EXPECT_LE(ratio, double(nu) + 0.06) << nu;
    }
}

TEST(membrane_biaxial, compression_gives_no_stress) {
    const strip s(20, 6, 0.1f, 0.03f);
    const std::size_t n = s.mesh.positions.size();
    for (pelt::membrane_model model : {pelt::membrane_model::biaxial, pelt::membrane_model::springs}) {
        pelt::membrane_params p = pulled_params(model);
        p.iterations = 20;
        auto m = pelt::skin_membrane::build(pelt::view_of(s.mesh), nullptr, false, p);
        ASSERT_TRUE(m) << m.error().message();
        std::vector<float> w(n, 0.0f);  // no anchors: only the membrane acts
        ASSERT_TRUE(m->set_attachment_weights(w.data(), n).ok());
        // The skin compressed by 20% along x (and, second, by 10% along y too).
        for (int both = 0; both < 2; ++both) {
            std::vector<glm::vec3> squeezed(s.mesh.positions.begin(), s.mesh.positions.end());
            for (std::size_t i = 0; i < n; ++i) {
                squeezed[i].x *= 0.8f;
                if (both) squeezed[i].y *= 0.9f;
            }
            ASSERT_TRUE(m->set_positions(squeezed.data(), n).ok());
            for (std::size_t k = 0; k < m->triangle_count(); ++k) {
                const pelt::membrane_triangle_state st = m->triangle_state(k);
                EXPECT_EQ(st.stress[0], 0.0f);
                EXPECT_EQ(st.stress[1], 0.0f);
                EXPECT_TRUE(st.wrinkled);
                EXPECT_NEAR(st.strain_fibre, -0.2f, 1e-5f);  // the fallback frame: the fibre axis is x
            }
            if (model == pelt::membrane_model::biaxial) {
                EXPECT_EQ(m->triangle_energy(), 0.0);
                // No stress: relaxing moves no vertex by a single bit.
                ASSERT_TRUE(m->step(0.0f).ok());
                EXPECT_EQ(std::memcmp(m->positions().data(), squeezed.data(), n * sizeof(glm::vec3)), 0);
            } else {
                // The spring network pushes back: its springs store the compression.
                EXPECT_GT(m->energy(), 0.0);
            }
        }
    }
    // Compressed across, stretched along: the tension is uniaxial (the skin wrinkles across it).
    pelt::membrane_params p = pulled_params(pelt::membrane_model::biaxial);
    auto m = pelt::skin_membrane::build(pelt::view_of(s.mesh), nullptr, false, p);
    ASSERT_TRUE(m);
    std::vector<glm::vec3> sheared(s.mesh.positions.begin(), s.mesh.positions.end());
    for (glm::vec3& x : sheared) {
        x.x *= 0.8f;
        x.y *= 1.1f;
    }
    ASSERT_TRUE(m->set_positions(sheared.data(), n).ok());
    for (std::size_t k = 0; k < m->triangle_count(); ++k) {
        const pelt::membrane_triangle_state st = m->triangle_state(k);
        EXPECT_NEAR(st.stress_cross, 0.1 * double(p.young_modulus), 1e-3 * 0.1 * double(p.young_modulus));
        EXPECT_NEAR(st.stress_fibre, 0.0f, 1e-3f * 0.1f * p.young_modulus);
        EXPECT_TRUE(st.wrinkled);
    }
}

// Loaded, then released: the skin goes back to its rest shape (the
// connective tissue holds every vertex), and without forcing its energy
// (elastic + anchors + kinetic) never grows from frame to frame.
TEST(membrane_biaxial, released_membrane_returns_to_rest_and_its_energy_decreases) {
    pelt::mesh skin = tissue_test::skin_sheet(30);
    const std::size_t n = skin.positions.size();
    for (pelt::membrane_model model : both_models) {
        // Flesh 10^4 x stiffer than the paper's 8000 N/m^3 (its smoothing
        // length sqrt(E t / connective) 2 cm instead of 2 m, on a 10 cm sheet),
        // so the unbound skin settles in a few hundred frames, not tens of thousands.
        pelt::membrane_params p = with_model(model);
        p.connective = 8.0e7f;
        auto m = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, p);
        ASSERT_TRUE(m);
        std::vector<float> w(n, 0.0f);
        for (std::size_t i = 0; i < n; ++i) w[i] = glm::length(skin.uvs[i] - glm::vec2(0.5f)) < 0.2f ? 1.0f : 0.0f;
        ASSERT_TRUE(m->set_attachment_weights(w.data(), n).ok());
        for (std::size_t i = 0; i < n; ++i)
            if (w[i] > 0.0f) m->set_muscle_displacement(i, glm::vec3(0.0f, 0.006f * (skin.uvs[i].y - 0.3f), 0.002f));
        for (int f = 0; f < 30; ++f) ASSERT_TRUE(m->step(1.0f / 60.0f).ok());
        double moved = 0.0;
        for (std::size_t i = 0; i < n; ++i) moved = std::max(moved, double(glm::length(m->positions()[i] - skin.positions[i])));
        EXPECT_GT(moved, 1e-3);
        m->clear_muscle_displacements();
        double e = m->potential_energy() + m->kinetic_energy();
        const double e0 = e;
        int frames = 0;
        double off = moved;
        for (; frames < 2000 && off > 1e-6; ++frames) {
            ASSERT_TRUE(m->step(1.0f / 60.0f).ok());
            const double en = m->potential_energy() + m->kinetic_energy();
            EXPECT_LE(en, e * (1.0 + 1e-6) + 1e-15) << "frame " << frames << " model " << int(model);
            e = en;
            off = 0.0;
            for (std::size_t i = 0; i < n; ++i) off = std::max(off, double(glm::length(m->positions()[i] - skin.positions[i])));
        }
        std::printf("model %d: released from %.3f mm, back within 1 um of rest after %d frames (energy %.3g -> %.3g J)\n",
                    int(model), moved * 1e3, frames, e0, e);
        EXPECT_LE(off, 1e-6) << "model " << int(model);
        EXPECT_LT(e, 1e-6 * e0);
    }
}

TEST(membrane_biaxial, bad_time_steps_change_nothing) {
    pelt::mesh skin = tissue_test::skin_sheet(10);
    const std::size_t n = skin.positions.size();
    pelt::membrane_params p;
    p.max_substeps = 8;
    auto m = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, p);
    ASSERT_TRUE(m);
    std::vector<float> w(n, 1.0f);
    ASSERT_TRUE(m->set_attachment_weights(w.data(), n).ok());
    for (std::size_t i = 0; i < n; ++i) m->set_muscle_displacement(i, glm::vec3(0.001f * skin.uvs[i].x, 0.0f, 0.0f));
    ASSERT_TRUE(m->step(1.0f / 60.0f).ok());
    const std::vector<glm::vec3> before(m->positions().begin(), m->positions().end());
    const double e = m->energy();
    for (float dt : {-1.0f, std::nanf(""), INFINITY, 1e-8f, 11.0f}) {
        const pelt::status s = m->step(dt);
        EXPECT_FALSE(s.ok()) << dt;
        EXPECT_EQ(s.code(), pelt::errc::invalid_argument);
        EXPECT_NE(std::strstr(s.message(), "time step"), nullptr) << s.message();
        EXPECT_EQ(std::memcmp(m->positions().data(), before.data(), n * sizeof(glm::vec3)), 0) << dt;
        EXPECT_EQ(m->energy(), e);
    }
    pelt::membrane_params q;
    q.poisson = 0.5f;
    EXPECT_FALSE(pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, q));
    q = {};
    q.max_substeps = 0;
    EXPECT_FALSE(pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, q));
    q = {};
    q.max_substep_dt = 0.0f;
    EXPECT_FALSE(pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, q));
    q = {};
    q.model = static_cast<pelt::membrane_model>(7);
    EXPECT_FALSE(pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, q));
    EXPECT_FALSE(m->set_positions(before.data(), 3).ok());
    std::vector<glm::vec3> bad = before;
    bad[5].y = std::nanf("");
    EXPECT_FALSE(m->set_positions(bad.data(), n).ok());
    EXPECT_EQ(std::memcmp(m->positions().data(), before.data(), n * sizeof(glm::vec3)), 0);
}

// The adaptive time step: a sudden load is split into substeps (bounded), a
// still one is not, and the substeps bring the quasi-static solve closer to
// its equilibrium than one step of as many sweeps.
TEST(membrane_biaxial, adaptive_time_step_splits_sudden_loads) {
    pelt::mesh skin = tissue_test::skin_sheet(30);
    const std::size_t n = skin.positions.size();
    pelt::membrane_params p;
    p.max_substeps = 8;
    auto m = pelt::skin_membrane::build(pelt::view_of(skin), nullptr, true, p);
    ASSERT_TRUE(m);
    std::vector<float> w(n, 0.0f);
    for (std::size_t i = 0; i < n; ++i) w[i] = glm::length(skin.uvs[i] - glm::vec2(0.5f)) < 0.2f ? 1.0f : 0.0f;
    ASSERT_TRUE(m->set_attachment_weights(w.data(), n).ok());
    ASSERT_TRUE(m->step(0.0f).ok());
    EXPECT_EQ(m->last_substeps(), 1u);
    EXPECT_EQ(m->substeps_for(1.0f / 30.0f), 2u);  // two substeps of at most 1/60 s
    EXPECT_EQ(m->substeps_for(1.0f), 8u);          // capped
    // The shortest edges are 3.3 mm: a 0.4 mm pull is 12% strain, 3 substeps of at most 5%.
    for (std::size_t i = 0; i < n; ++i)
        if (w[i] > 0.0f) m->set_muscle_displacement(i, glm::vec3(0.0f, 0.0004f, 0.0f));
    EXPECT_EQ(m->substeps_for(0.0f), 3u);
    ASSERT_TRUE(m->step(0.0f).ok());
    EXPECT_EQ(m->last_substeps(), 3u);
    ASSERT_TRUE(m->step(0.0f).ok());
    EXPECT_EQ(m->last_substeps(), 1u);  // the load has not changed since
}
