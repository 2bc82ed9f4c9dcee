#include "pelt/skin/lips.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace {

// A skin with a mouth-like hole: a band of quads between an inner and an
// outer closed curve. The inner curve (the mouth) lies around the snout: it
// runs along z (front-back) and y (up-down), slightly bent in x.
pelt::mesh mouth_band(int n, float length = 0.08f, float height = 0.02f) {
    pelt::mesh m;
    for (int ring = 0; ring < 2; ++ring) {
        const float grow = ring == 0 ? 1.0f : 1.6f;
        for (int i = 0; i < n; ++i) {
            const float th = 6.2831853f * float(i) / float(n);
            const float z = 0.5f * length * grow * std::cos(th);
            const float y = 0.5f * height * grow * std::sin(th);
            const float x = 0.01f * std::cos(2.0f * th) + 0.005f * float(ring);
            m.positions.push_back({x, y, z});
        }
    }
    for (int i = 0; i < n; ++i) {
        const std::uint32_t a = std::uint32_t(i), b = std::uint32_t((i + 1) % n), c = std::uint32_t(n + (i + 1) % n),
                            d = std::uint32_t(n + i);
        m.indices.insert(m.indices.end(), {a, d, c, a, c, b});
    }
    return m;
}

float point_segment_distance(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b) {
    const glm::vec3 ab = b - a;
    const float t = std::max(0.0f, std::min(1.0f, glm::dot(p - a, ab) / glm::dot(ab, ab)));
    return glm::length(p - (a + t * ab));
}

float distance_to_polyline(const glm::vec3& p, const pelt::vector<glm::vec3>& poly) {
    float best = std::numeric_limits<float>::max();
    for (std::size_t i = 0; i < poly.size(); ++i)
        best = std::min(best, point_segment_distance(p, poly[i], poly[(i + 1) % poly.size()]));
    return best;
}

double signed_volume(const pelt::mesh& m) {
    double v = 0;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const glm::dvec3 a(m.positions[m.indices[3 * t]]), b(m.positions[m.indices[3 * t + 1]]),
            c(m.positions[m.indices[3 * t + 2]]);
        v += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    return v;
}

struct mouth {
    pelt::mesh skin;
    pelt::vector<std::uint32_t> loop;
};

mouth make_mouth(int n) {
    mouth mo;
    mo.skin = mouth_band(n);
    pelt::boundary_loops loops;
    auto topo = pelt::analyze_topology(pelt::view_of(mo.skin), &loops);
    EXPECT_TRUE(topo.has_value());
    EXPECT_EQ(loops.size(), 2u);
    for (std::size_t l = 0; l < loops.size(); ++l)
        if (loops.loop(l)[0] < std::uint32_t(n)) mo.loop.assign(loops.loop(l), loops.loop(l) + loops.loop_size(l));
    EXPECT_EQ(mo.loop.size(), std::size_t(n));
    return mo;
}

}  // namespace

TEST(lips, tube_is_a_closed_outward_manifold_torus) {
    mouth mo = make_mouth(48);
    auto lips = pelt::grow_lips(mo.skin, mo.loop.data(), mo.loop.size());
    ASSERT_TRUE(lips.has_value()) << lips.error().message();
    const pelt::mesh& tube = lips->tube;
    pelt::boundary_loops loops;
    auto topo = pelt::analyze_topology(pelt::view_of(tube), &loops);
    ASSERT_TRUE(topo.has_value());
    EXPECT_TRUE(topo->closed());
    EXPECT_TRUE(topo->manifold());
    EXPECT_TRUE(topo->oriented());
    EXPECT_EQ(topo->euler_characteristic, 0);  // a torus
    EXPECT_EQ(topo->unreferenced_vertices, 0u);
    EXPECT_GT(signed_volume(tube), 0.0);  // outward triangles
    ASSERT_EQ(tube.uvs.size(), tube.vertex_count());
    ASSERT_EQ(tube.normals.size(), tube.vertex_count());
    for (const glm::vec2& uv : tube.uvs) {
        EXPECT_GE(uv.x, 0.0f);
        EXPECT_LE(uv.x, 1.0f);
        EXPECT_GE(uv.y, 0.0f);
        EXPECT_LE(uv.y, 1.0f);
    }
    // Ping-pong UVs are continuous: neighbours along an edge differ by at most one step.
    const float du = 2.0f / float(lips->centerline.size()) + 1e-5f, dv = 2.0f / 12.0f + 1e-5f;
    for (std::size_t t = 0; t < tube.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            const glm::vec2 a = tube.uvs[tube.indices[3 * t + k]], b = tube.uvs[tube.indices[3 * t + (k + 1) % 3]];
            EXPECT_LE(std::fabs(a.x - b.x), du);
            EXPECT_LE(std::fabs(a.y - b.y), dv);
        }
}

TEST(lips, tube_follows_the_mouth_within_the_radii) {
    mouth mo = make_mouth(64);
    auto lips = pelt::grow_lips(mo.skin, mo.loop.data(), mo.loop.size());
    ASSERT_TRUE(lips.has_value()) << lips.error().message();
    pelt::vector<glm::vec3> loop;
    for (std::uint32_t v : mo.loop) loop.push_back(mo.skin.positions[v]);
    float r_max = 0;
    for (const pelt::sphere& s : lips->spheres) r_max = std::max(r_max, s.radius);
    // The B-spline centreline stays close to the loop (smooth loop: small deviation)...
    float edge = 0;
    for (std::size_t i = 0; i < loop.size(); ++i) edge = std::max(edge, glm::length(loop[(i + 1) % loop.size()] - loop[i]));
    for (const glm::vec3& c : lips->centerline) EXPECT_LE(distance_to_polyline(c, loop), 0.25f * edge);
    for (const glm::vec3& p : loop) EXPECT_LE(distance_to_polyline(p, lips->centerline), 0.25f * edge);
    // ...and every tube vertex is on its ring's circle, within the sphere radii of the mouth.
    const std::size_t k = lips->tube.vertex_count() / lips->centerline.size();
    ASSERT_EQ(k * lips->centerline.size(), lips->tube.vertex_count());
    for (std::size_t i = 0; i < lips->centerline.size(); ++i)
        for (std::size_t j = 0; j < k; ++j) {
            const glm::vec3 p = lips->tube.positions[i * k + j];
            EXPECT_NEAR(glm::length(p - lips->centerline[i]), lips->radii[i], 1e-5f);
            EXPECT_LE(distance_to_polyline(p, loop), r_max + 0.25f * edge);
        }
    // Every sphere centre is on the loop (the parametric line between two boundary vertices).
    for (const pelt::sphere& s : lips->spheres) EXPECT_LE(distance_to_polyline(s.center, loop), 1e-5f);
    EXPECT_EQ(lips->spheres.size(), loop.size() * 2);
    EXPECT_EQ(lips->sphere_meshes.triangle_count(), lips->spheres.size() * 80);
    for (std::size_t i = 0; i < lips->spheres.size(); ++i) {
        const pelt::sphere& s = lips->spheres[i];
        for (std::size_t v = 0; v < 42; ++v)
            EXPECT_NEAR(glm::length(lips->sphere_meshes.positions[i * 42 + v] - s.center), s.radius, 1e-5f);
    }
}

TEST(lips, radii_follow_the_profile) {
    mouth mo = make_mouth(64);
    pelt::lips_options o;
    auto lips = pelt::grow_lips(mo.skin, mo.loop.data(), mo.loop.size(), o);
    ASSERT_TRUE(lips.has_value()) << lips.error().message();
    const pelt::lips_profile& pr = lips->profile;
    double perimeter = 0;
    for (std::size_t i = 0; i < mo.loop.size(); ++i)
        perimeter += glm::length(mo.skin.positions[mo.loop[(i + 1) % mo.loop.size()]] - mo.skin.positions[mo.loop[i]]);
    EXPECT_NEAR(pr.lower_lateral, o.lower_lateral * perimeter, 1e-5);
    EXPECT_NEAR(pr.upper_frontal, o.upper_frontal * perimeter, 1e-5);
    float frontal_upper = std::numeric_limits<float>::max(), lateral_lower = 0;
    for (const pelt::sphere& s : lips->spheres) {
        EXPECT_FLOAT_EQ(s.radius, pr.radius(s.center));
        float f, b;
        pr.weights(f, b, s.center);
        EXPECT_GE(s.radius, std::min({pr.upper_frontal, pr.upper_lateral, pr.lower_frontal, pr.lower_lateral}) - 1e-6f);
        EXPECT_LE(s.radius, std::max({pr.upper_frontal, pr.upper_lateral, pr.lower_frontal, pr.lower_lateral}) + 1e-6f);
        if (f > 0.9f && b < 0.1f) frontal_upper = std::min(frontal_upper, s.radius);
        if (f < 0.35f && b > 0.9f) lateral_lower = std::max(lateral_lower, s.radius);
    }
    ASSERT_GT(lateral_lower, 0.0f);
    ASSERT_LT(frontal_upper, std::numeric_limits<float>::max());
    EXPECT_GT(lateral_lower, 1.5f * frontal_upper);  // flews are thick, the frontal upper lip thin
    // The tube rings use the same profile except where clamped (never thicker).
    for (std::size_t i = 0; i < lips->centerline.size(); ++i) EXPECT_LE(lips->radii[i], pr.radius(lips->centerline[i]) + 1e-6f);
    EXPECT_LT(lips->clamped_rings, lips->centerline.size() / 2);
    // Absolute radii are used as given.
    o.relative = false;
    o.upper_frontal = o.upper_lateral = o.lower_frontal = o.lower_lateral = 0.002f;
    auto flat = pelt::grow_lips(mo.skin, mo.loop.data(), mo.loop.size(), o);
    ASSERT_TRUE(flat.has_value());
    for (const pelt::sphere& s : flat->spheres) EXPECT_FLOAT_EQ(s.radius, 0.002f);
}

TEST(lips, deterministic) {
    mouth mo = make_mouth(40);
    auto a = pelt::grow_lips(mo.skin, mo.loop.data(), mo.loop.size());
    auto b = pelt::grow_lips(mo.skin, mo.loop.data(), mo.loop.size());
    ASSERT_TRUE(a.has_value() && b.has_value());
    ASSERT_EQ(a->tube.positions.size(), b->tube.positions.size());
    for (std::size_t i = 0; i < a->tube.positions.size(); ++i) EXPECT_EQ(a->tube.positions[i], b->tube.positions[i]);
}

TEST(lips, bad_input_gives_clear_errors) {
    mouth mo = make_mouth(16);
    auto msg = [](const pelt::result<pelt::lips_result>& r) { return std::string(r.error().message()); };
    auto r = pelt::grow_lips(mo.skin, mo.loop.data(), 2);
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(msg(r).find("at least 3"), std::string::npos);
    r = pelt::grow_lips(mo.skin, nullptr, 5);
    EXPECT_FALSE(r.has_value());
    std::uint32_t bad[3] = {0, 1, 999};
    r = pelt::grow_lips(mo.skin, bad, 3);
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(msg(r).find("999"), std::string::npos);
    pelt::mesh nan = mo.skin;
    nan.positions[mo.loop[3]].x = std::numeric_limits<float>::quiet_NaN();
    r = pelt::grow_lips(nan, mo.loop.data(), mo.loop.size());
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(msg(r).find("non-finite"), std::string::npos);
    pelt::lips_options o;
    o.lower_lateral = 0;
    r = pelt::grow_lips(mo.skin, mo.loop.data(), mo.loop.size(), o);
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(msg(r).find("radii"), std::string::npos);
    o = {};
    o.up = o.forward;
    EXPECT_FALSE(pelt::grow_lips(mo.skin, mo.loop.data(), mo.loop.size(), o).has_value());
    o = {};
    o.tube_sides = 2;
    EXPECT_FALSE(pelt::grow_lips(mo.skin, mo.loop.data(), mo.loop.size(), o).has_value());
    pelt::mesh same = mo.skin;
    for (std::uint32_t v : mo.loop) same.positions[v] = glm::vec3(1.0f);
    r = pelt::grow_lips(same, mo.loop.data(), mo.loop.size());
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code(), pelt::errc::degenerate_input);
}

TEST(lips, tube_v_runs_from_the_skin_side_to_the_mouth_side) {
    mouth mo = make_mouth(48);
    auto lips = pelt::grow_lips(mo.skin, mo.loop.data(), mo.loop.size());
    ASSERT_TRUE(lips.has_value()) << lips.error().message();
    const pelt::mesh& tube = lips->tube;
    const glm::vec3 c = lips->profile.center;
    std::size_t outer = 0, inner = 0;
    for (std::size_t i = 0; i < tube.vertex_count(); ++i) {
        // radial direction of the vertex's ring centre from the mouth's centre
        // (across the centreline's tangent)
        const std::size_t m = lips->centerline.size(), ring = i / 12;  // tube_sides
        const glm::vec3 t = glm::normalize(lips->centerline[(ring + 1) % m] - lips->centerline[(ring + m - 1) % m]);
        glm::vec3 r = lips->centerline[ring] - c;
        r = glm::normalize(r - glm::dot(r, t) * t);
        const float along = glm::dot(tube.normals[i], r);
        if (tube.uvs[i].y == pelt::lip_v_margin) {
            ++outer;
            EXPECT_GT(along, 0.98f) << "vertex " << i << ": the lowest v must face away from the mouth";
        } else if (tube.uvs[i].y == 1.0f - pelt::lip_v_margin) {
            ++inner;
            EXPECT_LT(along, -0.98f) << "vertex " << i << ": the highest v must face into the mouth";
        }
    }
    EXPECT_EQ(outer, lips->centerline.size());
    EXPECT_EQ(inner, lips->centerline.size());
}

namespace {
double mean_row(const pelt::image_rgba8& img, std::uint32_t y, int channel) {
    double s = 0;
    for (std::uint32_t x = 0; x < img.width; ++x) s += img.at(x, y)[channel];
    return s / img.width;
}
}  // namespace

TEST(lips, texture_is_pigmented_and_creased_outside_and_wet_inside) {
    pelt::lip_texture_options o;
    auto img = pelt::make_lip_texture(o);
    ASSERT_TRUE(img.has_value()) << img.error().message();
    ASSERT_EQ(img->width, o.width);
    ASSERT_EQ(img->height, o.height);
    const std::uint32_t mid = o.height * 2 / 5, in = o.height - 1;
    // The inner side is pink and much lighter than the pigmented outside.
    EXPECT_GT(mean_row(*img, in, 0), mean_row(*img, mid, 0) + 80.0);
    EXPECT_GT(mean_row(*img, in, 0) - mean_row(*img, in, 1), 30.0);
    // Creases: along the outer surface some columns are much darker than the
    // row's brightest; the inner side has no creases (little variation).
    int lo = 255, hi = 0, lo_in = 255, hi_in = 0;
    for (std::uint32_t x = 0; x < img->width; ++x) {
        lo = std::min<int>(lo, img->at(x, mid)[0]);
        hi = std::max<int>(hi, img->at(x, mid)[0]);
        lo_in = std::min<int>(lo_in, img->at(x, in)[0]);
        hi_in = std::max<int>(hi_in, img->at(x, in)[0]);
    }
    EXPECT_LT(lo, 0.7 * hi);
    EXPECT_GT(lo_in, 0.8 * hi_in);
    // Count the creases as dark runs along the middle row.
    int runs = 0;
    bool dark = false;
    for (std::uint32_t x = 0; x < img->width; ++x) {
        const bool d = img->at(x, mid)[0] < 0.8 * hi;
        if (d && !dark) ++runs;
        dark = d;
    }
    EXPECT_GE(runs, o.creases * 3 / 4);
    EXPECT_LE(runs, o.creases + 1);
    for (std::size_t i = 3; i < img->pixels.size(); i += 4) ASSERT_EQ(img->pixels[i], 255);
    // No creases: a smooth lip.
    o.creases = 0;
    o.mottling = 0.0f;
    auto flat = pelt::make_lip_texture(o);
    ASSERT_TRUE(flat.has_value());
    for (std::uint32_t x = 1; x < flat->width; ++x) EXPECT_EQ(flat->at(x, mid)[0], flat->at(0, mid)[0]);
}

TEST(lips, texture_is_deterministic_for_a_seed) {
    pelt::lip_texture_options o;
    auto a = pelt::make_lip_texture(o), b = pelt::make_lip_texture(o);
    ASSERT_TRUE(a.has_value() && b.has_value());
    EXPECT_TRUE(a->pixels == b->pixels);
    o.seed = 2;
    auto c = pelt::make_lip_texture(o);
    ASSERT_TRUE(c.has_value());
    EXPECT_FALSE(a->pixels == c->pixels);
}

TEST(lips, texture_bad_options_give_clear_errors) {
    auto expect_error = [](const pelt::lip_texture_options& o, const char* what) {
        pelt::image_rgba8 img;
        const pelt::status s = pelt::make_lip_texture(img, o);
        EXPECT_FALSE(s.ok());
        EXPECT_NE(std::string(s.message()).find(what), std::string::npos) << s.message();
        EXPECT_TRUE(img.empty());
    };
    pelt::lip_texture_options o;
    o.width = 8;
    expect_error(o, "texels");
    o = {};
    o.height = 5000;
    expect_error(o, "texels");
    o = {};
    o.creases = -1;
    expect_error(o, "creases");
    o = {};
    o.crease_depth = std::numeric_limits<float>::quiet_NaN();
    expect_error(o, "crease_depth");
    o = {};
    o.mottling = 0.9f;
    expect_error(o, "mottling");
    o = {};
    o.inner_color.y = 1.5f;
    expect_error(o, "colours");
}
