#include "pelt/wrinkles/strain.hpp"

#include "pelt/core/mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

const glm::vec3 rest_tri[3] = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}};
const glm::vec2 uv_tri[3] = {{0, 0}, {1, 0}, {0, 1}};

pelt::triangle_strain deform(glm::vec3 (*f)(glm::vec3), const glm::vec3* rest = rest_tri, const glm::vec2* uv = uv_tri) {
    glm::vec3 cur[3];
    for (int i = 0; i < 3; ++i) cur[i] = f(rest[i]);
    return pelt::triangle_strain_of(rest, cur, uv);
}

// Rotation about an arbitrary axis (Rodrigues) plus a translation.
glm::vec3 rigid(glm::vec3 p) {
    const glm::vec3 k = glm::normalize(glm::vec3(0.3f, -0.7f, 0.5f));
    const float a = 1.1f;
    const glm::vec3 r = p * std::cos(a) + glm::cross(k, p) * std::sin(a) + k * glm::dot(k, p) * (1 - std::cos(a));
    return r + glm::vec3(5, -2, 7);
}

}  // namespace

TEST(strain, pure_stretch) {
    const auto s = deform([](glm::vec3 p) { return glm::vec3(1.5f * p.x, p.y, p.z); });
    ASSERT_TRUE(s.valid);
    EXPECT_NEAR(s.stretch_max, 1.5f, 1e-5f);
    EXPECT_NEAR(s.stretch_min, 1.0f, 1e-5f);
    EXPECT_NEAR(std::fabs(s.dir_max.x), 1.0f, 1e-5f);
    EXPECT_NEAR(std::fabs(s.dir_min.y), 1.0f, 1e-5f);
    EXPECT_NEAR(s.stretch_along({1, 0}), 1.5f, 1e-5f);
    EXPECT_NEAR(s.stretch_along({0, 3}), 1.0f, 1e-5f);
    EXPECT_FLOAT_EQ(s.compression_across({0, 1}), 0.0f);
}

TEST(strain, pure_compression_across_a_line) {
    const auto s = deform([](glm::vec3 p) { return glm::vec3(0.6f * p.x, p.y, p.z); });
    ASSERT_TRUE(s.valid);
    EXPECT_NEAR(s.stretch_max, 1.0f, 1e-5f);
    EXPECT_NEAR(s.stretch_min, 0.6f, 1e-5f);
    EXPECT_NEAR(std::fabs(s.dir_min.x), 1.0f, 1e-5f);
    // A furrow running along v is squeezed across; one along u is not.
    EXPECT_NEAR(s.compression_across({0, 1}), 0.4f, 1e-5f);
    EXPECT_NEAR(s.compression_across({1, 0}), 0.0f, 1e-5f);
    // Diagonal line: the perpendicular (1,-1)/sqrt2 has stretch sqrt((0.36+1)/2).
    EXPECT_NEAR(s.stretch_across({1, 1}), std::sqrt(0.68f), 1e-5f);
}

TEST(strain, rigid_motion_gives_no_strain) {
    const auto s = deform(rigid);
    ASSERT_TRUE(s.valid);
    EXPECT_NEAR(s.stretch_max, 1.0f, 1e-5f);
    EXPECT_NEAR(s.stretch_min, 1.0f, 1e-5f);
    for (float a = 0; a < 3.2f; a += 0.4f) EXPECT_NEAR(s.compression_across({std::cos(a), std::sin(a)}), 0.0f, 1e-5f);
}

TEST(strain, shear_preserves_area) {
    const float k = 0.5f;
    const auto s = deform([](glm::vec3 p) { return glm::vec3(p.x + 0.5f * p.y, p.y, p.z); });
    ASSERT_TRUE(s.valid);
    const float t = 2 + k * k, d = std::sqrt(t * t - 4);
    EXPECT_NEAR(s.stretch_max, std::sqrt((t + d) / 2), 1e-5f);
    EXPECT_NEAR(s.stretch_min, std::sqrt((t - d) / 2), 1e-5f);
    EXPECT_NEAR(s.stretch_max * s.stretch_min, 1.0f, 1e-5f);
    // Principal directions are orthogonal in the (here isotropic) rest metric
    // and the fibres along them stretch by the principal values.
    EXPECT_NEAR(glm::dot(s.dir_max, s.dir_min), 0.0f, 1e-5f);
    EXPECT_NEAR(s.stretch_along(s.dir_max), s.stretch_max, 1e-5f);
    EXPECT_NEAR(s.stretch_along(s.dir_min), s.stretch_min, 1e-5f);
    // u fibres are not stretched by a shear along u; v fibres are.
    EXPECT_NEAR(s.stretch_along({1, 0}), 1.0f, 1e-5f);
    EXPECT_NEAR(s.stretch_along({0, 1}), std::sqrt(1 + k * k), 1e-5f);
}

TEST(strain, independent_of_the_uv_parameterization) {
    // Same rest and deformation, a skewed anisotropic UV map: stretches do not change,
    // and compression across a line uses the surface perpendicular.
    const glm::vec2 skew[3] = {{0.1f, 0.2f}, {0.5f, 0.3f}, {0.2f, 0.9f}};
    auto squash = [](glm::vec3 p) { return rigid(glm::vec3(0.6f * p.x, p.y, p.z)); };
    const auto a = deform(squash);
    const auto b = deform(squash, rest_tri, skew);
    ASSERT_TRUE(b.valid);
    EXPECT_NEAR(b.stretch_max, a.stretch_max, 1e-5f);
    EXPECT_NEAR(b.stretch_min, a.stretch_min, 1e-5f);
    // The space y axis maps to UV direction (uv2 - uv0); across it the surface is squeezed by 0.6.
    EXPECT_NEAR(b.stretch_across(skew[2] - skew[0]), 0.6f, 1e-5f);
    EXPECT_NEAR(b.stretch_along(skew[1] - skew[0]), 0.6f, 1e-5f);
    EXPECT_NEAR(b.stretch_along(b.dir_min), b.stretch_min, 1e-5f);
}

TEST(strain, degenerate_uv_is_reported_unstrained) {
    const glm::vec2 flat[3] = {{0, 0}, {1, 0}, {2, 0}};
    const auto s = deform([](glm::vec3 p) { return 0.5f * p; }, rest_tri, flat);
    EXPECT_FALSE(s.valid);
    EXPECT_EQ(s.stretch_max, 1.0f);
    EXPECT_EQ(s.compression_across({0, 1}), 0.0f);
}

namespace {
pelt::mesh grid(int n) {
    pelt::mesh m;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const float u = float(i) / n, v = float(j) / n;
            m.positions.push_back({u, v, 0.2f * std::sin(3 * u)});
            m.uvs.push_back({u, v});
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            for (std::uint32_t x : {a, b, d, a, d, c}) m.indices.push_back(x);
        }
    return m;
}
struct reverse_jobs {
    static void run(void*, std::size_t chunks, void (*task)(void*, std::size_t), void* data) {
        for (std::size_t c = chunks; c-- > 0;) task(data, c);
    }
};
}  // namespace

TEST(strain, batch_matches_single_and_job_system) {
    pelt::mesh m = grid(60);
    auto rest = pelt::strain_rest::build(pelt::view_of(m));
    ASSERT_TRUE(rest) << rest.error().message();
    EXPECT_EQ(rest->degenerate_count(), 0u);
    pelt::vector<glm::vec3> cur(m.positions);
    for (auto& p : cur) p = glm::vec3(p.x * (0.7f + 0.3f * p.y), p.y, p.z);
    auto view = *pelt::vec3_view::make(cur.data(), cur.size());
    std::vector<pelt::triangle_strain> a(rest->triangle_count()), b(rest->triangle_count());
    ASSERT_TRUE(pelt::compute_strain(a.data(), *rest, view).ok());
    pelt::context ctx;
    ctx.jobs.parallel_for = &reverse_jobs::run;
    ASSERT_TRUE(pelt::compute_strain(b.data(), *rest, view, ctx).ok());
    for (std::size_t t = 0; t < a.size(); ++t) {
        const glm::uvec3 f = m.triangle(t);
        const glm::vec3 rp[3] = {m.positions[f.x], m.positions[f.y], m.positions[f.z]};
        const glm::vec3 cp[3] = {cur[f.x], cur[f.y], cur[f.z]};
        const glm::vec2 uv[3] = {m.uvs[f.x], m.uvs[f.y], m.uvs[f.z]};
        const auto s = pelt::triangle_strain_of(rp, cp, uv);
        ASSERT_EQ(std::memcmp(&a[t].stretch_max, &b[t].stretch_max, sizeof(float)), 0);
        EXPECT_NEAR(a[t].stretch_min, s.stretch_min, 1e-5f);
        EXPECT_LE(a[t].stretch_min, 1.0f + 1e-6f);
    }
    // The fast path used by the runtime agrees with the full decomposition.
    for (std::size_t t = 0; t < a.size(); t += 37)
        for (float ang = 0; ang < 3.2f; ang += 0.7f) {
            const glm::vec2 d(std::cos(ang), std::sin(ang));
            EXPECT_NEAR(rest->compression_across(t, view, d), a[t].compression_across(d), 1e-5f);
        }
    const std::uint32_t subset[] = {7, 3, 1000};
    pelt::triangle_strain c[3];
    ASSERT_TRUE(pelt::compute_strain(c, *rest, view, subset, 3).ok());
    EXPECT_EQ(c[2].stretch_min, a[1000].stretch_min);
    const std::uint32_t bad[] = {100000};
    EXPECT_EQ(pelt::compute_strain(c, *rest, view, bad, 1).code(), pelt::errc::invalid_argument);
    auto short_view = *pelt::vec3_view::make(cur.data(), 5);
    EXPECT_EQ(pelt::compute_strain(a.data(), *rest, short_view).code(), pelt::errc::invalid_argument);
}

TEST(strain, bad_input) {
    pelt::mesh m = grid(2);
    m.uvs.clear();
    auto r = pelt::strain_rest::build(pelt::view_of(m));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code(), pelt::errc::invalid_mesh);
    EXPECT_NE(std::strstr(r.error().message(), "UV"), nullptr);
    pelt::mesh flat = grid(2);
    for (auto& uv : flat.uvs) uv = {0.5f, 0.5f};
    auto f = pelt::strain_rest::build(pelt::view_of(flat));
    ASSERT_FALSE(f);
    EXPECT_EQ(f.error().code(), pelt::errc::degenerate_input);
    pelt::mesh empty;
    EXPECT_FALSE(pelt::strain_rest::build(pelt::view_of(empty)));
}
