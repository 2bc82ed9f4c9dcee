#include <gtest/gtest.h>

#include <pelt/tissue/muscle.hpp>

#include "tissue_fixture.hpp"

#include <cmath>
#include <cstring>
#include <vector>

namespace {

// A bumpy, non-uniformly spaced grid: its parameterization is far from arc
// length, so formulas that assume uniform speed would fail.
std::vector<glm::dvec3> bumpy_grid(int cu, int cv) {
    std::vector<glm::dvec3> g;
    for (int j = 0; j < cv; ++j)
        for (int i = 0; i < cu; ++i) {
            const double s = double(i) / (cu - 1), t = double(j) / (cv - 1);
            const double x = 0.08 * s * s + 0.02 * s, y = (0.02 + 0.06 * s) * t + 0.01 * std::sin(3.0 * s);  // fan-shaped
            g.push_back({x, y, 0.01 * std::sin(5.0 * s + 2.0 * t) + 0.004 * ((i + j) % 2)});
        }
    return g;
}

double max_abs(const glm::dvec3& a) { return std::max({std::fabs(a.x), std::fabs(a.y), std::fabs(a.z)}); }

}  // namespace

TEST(muscle_patch, derivatives_match_finite_differences) {
    const auto g = bumpy_grid(7, 5);
    for (auto ends : {pelt::spline_ends::clamped, pelt::spline_ends::open, pelt::spline_ends::closed}) {
        auto p = pelt::bspline_patch<glm::dvec3>::make(g.data(), 7, 5, ends, pelt::spline_ends::clamped);
        ASSERT_TRUE(p) << p.error().message();
        const double h = 1e-5;
        for (double u : {0.13, 0.37, 0.61, 0.88})
            for (double v : {0.21, 0.5, 0.77}) {
                glm::dvec3 d[6];
                p->derivatives(d, u, v);
                EXPECT_LT(max_abs(d[0] - p->point(u, v)), 1e-14);
                EXPECT_LT(max_abs(d[1] - p->derivative_u(u, v)), 1e-12);
                EXPECT_LT(max_abs(d[2] - p->derivative_v(u, v)), 1e-12);
                const glm::dvec3 fu = (p->point(u + h, v) - p->point(u - h, v)) / (2 * h);
                const glm::dvec3 fv = (p->point(u, v + h) - p->point(u, v - h)) / (2 * h);
                const glm::dvec3 fuu = (p->derivative_u(u + h, v) - p->derivative_u(u - h, v)) / (2 * h);
                const glm::dvec3 fuv = (p->derivative_u(u, v + h) - p->derivative_u(u, v - h)) / (2 * h);
                const glm::dvec3 fvv = (p->derivative_v(u, v + h) - p->derivative_v(u, v - h)) / (2 * h);
                const double scale = 1.0 + max_abs(d[3]) + max_abs(d[5]);
                EXPECT_LT(max_abs(d[1] - fu), 1e-6) << u << " " << v;
                EXPECT_LT(max_abs(d[2] - fv), 1e-6) << u << " " << v;
                EXPECT_LT(max_abs(d[3] - fuu), 1e-5 * scale) << u << " " << v;
                EXPECT_LT(max_abs(d[4] - fuv), 1e-5 * scale) << u << " " << v;
                EXPECT_LT(max_abs(d[5] - fvv), 1e-5 * scale) << u << " " << v;
            }
    }
}

TEST(muscle_patch, newton_closest_point_matches_dense_sampling) {
    const auto g = bumpy_grid(7, 5);
    auto p = pelt::bspline_patch<glm::dvec3>::make(g.data(), 7, 5);
    ASSERT_TRUE(p);
    // Dense samples of the patch.
    const int n = 700;
    std::vector<glm::dvec3> dense;
    dense.reserve(std::size_t(n + 1) * (n + 1));
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) dense.push_back(p->point(double(i) / n, double(j) / n));
    std::vector<glm::vec3> gf(g.begin(), g.end());
    pelt::muscle_desc d;
    d.control = gf.data();
    d.count_u = 7;
    d.count_v = 5;
    auto m = pelt::muscle::make(d);
    ASSERT_TRUE(m) << m.error().message();
    std::uint64_t s = 12345;
    auto rnd = [&]() {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        return double(s >> 11) / double(1ull << 53);
    };
    int interior = 0;
    for (int q = 0; q < 60; ++q) {
        // Points above and below the patch, some beyond its edges.
        const double u = -0.15 + 1.3 * rnd(), v = -0.15 + 1.3 * rnd();
        const glm::dvec3 base = p->point(u, v);
        const glm::dvec3 nrm = glm::normalize(glm::cross(p->derivative_u(u, v), p->derivative_v(u, v)));
        const glm::dvec3 x = base + nrm * (0.012 * (rnd() - 0.5)) + glm::dvec3(0.004 * (rnd() - 0.5));
        double best = 1e300;
        std::size_t bi = 0;
        for (std::size_t k = 0; k < dense.size(); ++k) {
            const double dd = glm::length(dense[k] - x);
            if (dd < best) {
                best = dd;
                bi = k;
            }
        }
        const pelt::patch_closest c = m->closest_point(x);
        EXPECT_LE(c.distance, best + 1e-12) << q;
        EXPECT_GT(c.distance, best - 2e-5) << q;  // dense sampling resolution
        EXPECT_NEAR(glm::length(c.point - x), c.distance, 1e-15);
        const double bu = double(bi % (n + 1)) / n, bv = double(bi / (n + 1)) / n;
        if (bu > 0.02 && bu < 0.98 && bv > 0.02 && bv < 0.98) {
            ++interior;
            EXPECT_NEAR(c.u, bu, 0.01) << q;
            EXPECT_NEAR(c.v, bv, 0.01) << q;
            // First-order optimality: the offset is normal to the patch.
            const glm::dvec3 r = x - c.point;
            EXPECT_LT(std::fabs(glm::dot(r, glm::normalize(p->derivative_u(c.u, c.v)))), 1e-9) << q;
            EXPECT_LT(std::fabs(glm::dot(r, glm::normalize(p->derivative_v(c.u, c.v)))), 1e-9) << q;
        }
    }
    EXPECT_GT(interior, 20);
}

TEST(muscle_patch, contraction_shortens_fibres_and_keeps_volume) {
    const auto g = bumpy_grid(7, 5);
    std::vector<glm::vec3> gf(g.begin(), g.end());
    pelt::muscle_desc d;
    d.control = gf.data();
    d.count_u = 7;
    d.count_v = 5;
    d.max_contraction = 0.3f;
    d.anchor = 0.25f;
    auto m = pelt::muscle::make(d);
    ASSERT_TRUE(m) << m.error().message();
    const int n = 240;
    auto volume_and_length = [&](float a, double& volume, double& fibre) {
        std::vector<glm::dvec3> pts(std::size_t(n + 1) * (n + 1));
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) pts[std::size_t(j) * (n + 1) + i] = m->sheet_point(double(i) / n, double(j) / n, a);
        volume = 0.0;
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const glm::dvec3& p00 = pts[std::size_t(j) * (n + 1) + i];
                const glm::dvec3& p10 = pts[std::size_t(j) * (n + 1) + i + 1];
                const glm::dvec3& p01 = pts[std::size_t(j + 1) * (n + 1) + i];
                const glm::dvec3& p11 = pts[std::size_t(j + 1) * (n + 1) + i + 1];
                const double area = 0.5 * glm::length(glm::cross(p11 - p00, p01 - p10));
                volume += area * m->thickness((i + 0.5) / n, (j + 0.5) / n, a);
            }
        fibre = 0.0;
        for (int i = 0; i < n; ++i) fibre += glm::length(pts[std::size_t(n / 2) * (n + 1) + i + 1] - pts[std::size_t(n / 2) * (n + 1) + i]);
    };
    double v0, f0;
    volume_and_length(0.0f, v0, f0);
    EXPECT_GT(v0, 0.0);
    for (float a : {0.25f, 0.5f, 1.0f}) {
        double v, f;
        volume_and_length(a, v, f);
        const double s = 1.0 - 0.3 * a;
        EXPECT_NEAR(v / v0, 1.0, 0.01) << a;
        EXPECT_NEAR(f / f0, s, 0.01) << a;
        // The belly thickens where the sheet shrinks (about 1/s).
        EXPECT_GT(m->thickness(0.5, 0.5, a), m->thickness(0.5, 0.5, 0.0) * (1.0 + 0.5 * (1.0 / s - 1.0))) << a;
    }
    // The anchor does not move.
    EXPECT_LT(glm::length(m->sheet_point(0.25, 0.6, 1.0f) - m->patch().point(0.25, 0.6)), 1e-12);
}

TEST(muscle_patch, bound_vertex_follows_at_rest_and_moves_when_contracted) {
    tissue_test::muscle_grid mg;
    auto m = pelt::muscle::make(mg.desc);
    ASSERT_TRUE(m) << m.error().message();
    pelt::mesh skin = tissue_test::skin_sheet(40);
    pelt::vector<pelt::muscle_binding> b;
    ASSERT_TRUE(m->bind_skin(b, pelt::view_of(skin).positions).ok());
    ASSERT_GT(b.size(), 100u);
    double worst = 0.0;
    for (const auto& x : b) {
        worst = std::max(worst, glm::length(m->follow(x, 0.0f) - glm::dvec3(skin.positions[x.vertex])));
        EXPECT_GT(x.weight, 0.0f);
        EXPECT_LE(x.weight, 1.0f);
        EXPECT_GT(x.offset.z, 0.0);  // the skin is on the normal side
    }
    EXPECT_LT(worst, 1e-9);
    // Contracted: the insertion (skin below the muscle's middle) moves up (+y) toward the origin.
    std::size_t moved_up = 0, checked = 0;
    for (const auto& x : b) {
        if (x.u < 0.4 || x.u > 0.9 || x.v < 0.3 || x.v > 0.7) continue;
        ++checked;
        const glm::dvec3 dlt = m->follow(x, 1.0f) - glm::dvec3(skin.positions[x.vertex]);
        if (dlt.y > 0.1 * 0.3 * 0.05 * x.u) ++moved_up;
        EXPECT_GT(dlt.z, 0.0);  // bulge pushes the skin out
    }
    EXPECT_GT(checked, 20u);
    EXPECT_EQ(moved_up, checked);
}

TEST(muscle_patch, bad_input_is_reported) {
    tissue_test::muscle_grid mg;
    {
        auto d = mg.desc;
        std::vector<glm::vec3> c = mg.control;
        c[5].y = std::nanf("");
        d.control = c.data();
        auto m = pelt::muscle::make(d);
        ASSERT_FALSE(m);
        EXPECT_EQ(m.error().code(), pelt::errc::invalid_argument);
        EXPECT_NE(std::strstr(m.error().message(), "NaN"), nullptr) << m.error().message();
    }
    {
        auto d = mg.desc;
        std::vector<glm::vec3> c(mg.control.size(), glm::vec3(0.1f, 0.2f, 0.3f));
        d.control = c.data();
        auto m = pelt::muscle::make(d);
        ASSERT_FALSE(m);
        EXPECT_EQ(m.error().code(), pelt::errc::degenerate_input) << m.error().message();
    }
    {
        // Every row the same: the patch collapses to a curve.
        auto d = mg.desc;
        std::vector<glm::vec3> c = mg.control;
        for (std::size_t j = 1; j < d.count_v; ++j)
            for (std::size_t i = 0; i < d.count_u; ++i) c[j * d.count_u + i] = c[i];
        d.control = c.data();
        auto m = pelt::muscle::make(d);
        ASSERT_FALSE(m);
        EXPECT_EQ(m.error().code(), pelt::errc::degenerate_input) << m.error().message();
    }
    {
        auto d = mg.desc;
        d.ends_u = pelt::spline_ends::closed;  // fibres along a closed direction
        auto m = pelt::muscle::make(d);
        ASSERT_FALSE(m);
        EXPECT_NE(std::strstr(m.error().message(), "closed"), nullptr) << m.error().message();
    }
    for (float bad : {-0.1f, 1.5f, std::nanf("")}) {
        auto d = mg.desc;
        d.anchor = bad;
        EXPECT_FALSE(pelt::muscle::make(d));
    }
    for (float bad : {0.0f, 0.95f, std::nanf("")}) {
        auto d = mg.desc;
        d.max_contraction = bad;
        EXPECT_FALSE(pelt::muscle::make(d));
    }
    {
        auto d = mg.desc;
        d.thickness = 0.0f;
        EXPECT_FALSE(pelt::muscle::make(d));
        d = mg.desc;
        d.count_u = 2;  // clamped needs >= 2: fine; open needs 4
        d.ends_u = pelt::spline_ends::open;
        EXPECT_FALSE(pelt::muscle::make(d));
        d = mg.desc;
        d.control = nullptr;
        EXPECT_FALSE(pelt::muscle::make(d));
    }
}

// A sphincter: a ring patch closed around (u), fibres running across the
// ring (v); contracting shrinks it toward its centre, so every material ring
// shrinks by the fibre factor, the inner edge with it.
TEST(muscle_patch, closed_ring_binds_across_the_seam_and_gathers_inward) {
    const int cu = 8, cv = 4;
    std::vector<glm::vec3> c;
    for (int j = 0; j < cv; ++j)
        for (int i = 0; i < cu; ++i) {
            const float a = 6.2831853f * float(i) / cu, r = 0.01f + 0.01f * float(j) / (cv - 1);
            c.push_back({r * std::cos(a), r * std::sin(a), 0.002f * std::sin(2.0f * a)});
        }
    pelt::muscle_desc d;
    d.name = "orbicularis_oris";
    d.control = c.data();
    d.count_u = cu;
    d.count_v = cv;
    d.ends_u = pelt::spline_ends::closed;
    d.fibers = pelt::muscle_axis::v;
    d.anchor = 0.0f;
    auto m = pelt::muscle::make(d);
    ASSERT_TRUE(m) << m.error().message();
    const auto& p = m->patch();
    const int n = 600;
    std::vector<glm::dvec3> dense;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i < n; ++i) dense.push_back(p.point(double(i) / n, double(j) / n));
    for (int q = 0; q < 24; ++q) {
        // Queries around the ring, several right at the seam u = 0.
        const double u = q < 8 ? (q % 2 ? 0.998 : 0.002) : q / 24.0, v = 0.2 + 0.6 * ((q * 7) % 10) / 10.0;
        const glm::dvec3 x = p.point(u, v) + glm::dvec3(0.0, 0.0, 0.003);
        double best = 1e300;
        for (const auto& s : dense) best = std::min(best, glm::length(s - x));
        const pelt::patch_closest cp = m->closest_point(x);
        EXPECT_LE(cp.distance, best + 1e-12) << q;
        EXPECT_GT(cp.distance, best - 2e-6) << q;
        EXPECT_GE(cp.u, 0.0);
        EXPECT_LT(cp.u, 1.0);
    }
    auto ring_length = [&](double v, float a) {
        double len = 0.0;
        for (int i = 0; i < 400; ++i)
            len += glm::length(m->sheet_point((i + 1) / 400.0, v, a) - m->sheet_point(i / 400.0, v, a));
        return len;
    };
    ASSERT_TRUE(m->ring());
    EXPECT_LT(std::fabs(std::fabs(m->axis().z) - 1.0), 1e-6);  // the ring lies around z
    EXPECT_LT(glm::length(glm::dvec2(m->centre().x, m->centre().y)), 1e-6);
    const double s = m->shortening(1.0f);
    for (double v : {0.0, 0.3, 0.6, 0.9}) {
        EXPECT_LT(ring_length(v, 1.0f), 0.95 * ring_length(v, 0.0f)) << v;
        // Seen along the axis, every material ring shrinks by s exactly.
        double l0 = 0.0, l1 = 0.0;
        for (int i = 0; i < 400; ++i) {
            l0 += glm::length(glm::dvec2(p.point((i + 1) / 400.0, v) - p.point(i / 400.0, v)));
            l1 += glm::length(glm::dvec2(m->sheet_point((i + 1) / 400.0, v, 1.0f) - m->sheet_point(i / 400.0, v, 1.0f)));
        }
        EXPECT_NEAR(l1, s * l0, 1e-6 * l0) << v;
    }
    // Every point moves straight toward the axis, by the factor s, at its height.
    for (double u : {0.0, 0.3, 0.77})
        for (double v : {0.0, 0.5, 1.0}) {
            const glm::dvec3 x0 = p.point(u, v), x1 = m->sheet_point(u, v, 1.0f);
            EXPECT_NEAR(x1.z, x0.z, 1e-8);
            EXPECT_NEAR(x1.x, s * x0.x, 1e-8);
            EXPECT_NEAR(x1.y, s * x0.y, 1e-8);
        }
    EXPECT_NEAR(m->thickness(0.3, 0.5, 1.0f), m->rest_thickness(0.3, 0.5) / s, 1e-12);
}

// A sphincter on a rotationally symmetric ring under rotationally symmetric
// skin: every bound vertex moves as its rotated copy does, toward the centre.
TEST(muscle_patch, sphincter_contracts_rotationally_symmetrically) {
    const int cu = 8, cv = 4, sym = 8;
    std::vector<glm::vec3> c;
    for (int j = 0; j < cv; ++j)
        for (int i = 0; i < cu; ++i) {
            const float a = 6.2831853f * float(i) / cu, r = 0.01f + 0.01f * float(j) / (cv - 1);
            c.push_back({r * std::cos(a), r * std::sin(a), 0.001f * float(j)});  // a shallow cone
        }
    pelt::muscle_desc d;
    d.name = "orbicularis_oris";
    d.control = c.data();
    d.count_u = cu;
    d.count_v = cv;
    d.ends_u = pelt::spline_ends::closed;
    d.fibers = pelt::muscle_axis::v;
    d.influence_radius = 0.004f;
    auto m = pelt::muscle::make(d);
    ASSERT_TRUE(m) << m.error().message();
    // Skin: rings of vertices above the muscle, 8 copies of one sector.
    std::vector<glm::vec3> skin;
    const int per = 5;
    for (int k = 0; k < sym; ++k)
        for (int q = 0; q < per; ++q) {
            const double a = 6.283185307179586 * (double(k) / sym + 0.02 * q), r = 0.011 + 0.002 * q;
            skin.push_back(glm::vec3(float(r * std::cos(a)), float(r * std::sin(a)), float(0.003 + 0.0005 * q)));
        }
    pelt::vector<pelt::muscle_binding> b;
    ASSERT_TRUE(m->bind_skin(b, *pelt::vec3_view::make(skin.data(), skin.size())).ok());
    ASSERT_EQ(b.size(), skin.size());
    std::vector<glm::dvec3> moved(skin.size());
    for (const pelt::muscle_binding& x : b) moved[x.vertex] = m->follow(x, 1.0f) - glm::dvec3(skin[x.vertex]);
    double worst = 0.0, scale = 0.0;
    for (int k = 0; k < sym; ++k)
        for (int q = 0; q < per; ++q) {
            const double a = 6.283185307179586 * double(k) / sym, ca = std::cos(a), sa = std::sin(a);
            const glm::dvec3 m0 = moved[q];
            const glm::dvec3 rot(ca * m0.x - sa * m0.y, sa * m0.x + ca * m0.y, m0.z);
            worst = std::max(worst, glm::length(moved[k * per + q] - rot));
            scale = std::max(scale, glm::length(m0));
            // Inward: toward the axis.
            const glm::dvec3 x(skin[k * per + q]);
            EXPECT_LT(glm::dot(glm::dvec2(moved[k * per + q]), glm::dvec2(x)), 0.0) << k << " " << q;
        }
    EXPECT_GT(scale, 1e-3);
    EXPECT_LT(worst, 1e-6 * scale) << worst << " of " << scale;
}
