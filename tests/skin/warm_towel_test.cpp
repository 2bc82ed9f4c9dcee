#include "pelt/skin/warm_towel.hpp"

#include "pelt/io/off_obj.hpp"
#include "pelt/geometry/subdivision.hpp"
#include "pelt/skin/initial_skin.hpp"

#include "support/engine_mesh.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <thread>
#include <vector>

namespace {

using pelt::capsule;
using pelt::sphere;

// ---- brute-force references, independent of the BVH

double solid_angle(const glm::dvec3& q, const glm::dvec3& a0, const glm::dvec3& b0, const glm::dvec3& c0) {
    const glm::dvec3 a = a0 - q, b = b0 - q, c = c0 - q;
    const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    const double num = glm::dot(a, glm::cross(b, c));
    const double den = la * lb * lc + glm::dot(a, b) * lc + glm::dot(b, c) * la + glm::dot(c, a) * lb;
    return 2.0 * std::atan2(num, den);
}

// Winding number of q with every boundary loop of the skin closed by a centroid fan.
struct capped {
    std::vector<glm::dvec3> p;
    std::vector<std::uint32_t> idx;
    std::size_t skin_triangles = 0;
    explicit capped(const pelt::mesh& m) {
        for (const glm::vec3& v : m.positions) p.emplace_back(v);
        idx.assign(m.indices.begin(), m.indices.end());
        skin_triangles = m.triangle_count();
        pelt::boundary_loops loops;
        auto topo = pelt::analyze_topology(pelt::view_of(m), &loops);
        EXPECT_TRUE(topo.has_value());
        for (std::size_t l = 0; l < loops.size(); ++l) {
            glm::dvec3 c(0);
            for (std::size_t i = 0; i < loops.loop_size(l); ++i) c += glm::dvec3(m.positions[loops.loop(l)[i]]);
            c /= double(loops.loop_size(l));
            const std::uint32_t ci = std::uint32_t(p.size());
            p.push_back(c);
            for (std::size_t i = 0; i < loops.loop_size(l); ++i)
                idx.insert(idx.end(), {loops.loop(l)[(i + 1) % loops.loop_size(l)], loops.loop(l)[i], ci});
        }
    }
    double winding(const glm::vec3& q) const {
        double s = 0;
        for (std::size_t t = 0; t < idx.size(); t += 3) s += solid_angle(glm::dvec3(q), p[idx[t]], p[idx[t + 1]], p[idx[t + 2]]);
        return s / (4.0 * 3.14159265358979323846);
    }
};

float capsule_signed(const glm::vec3& q, const capsule& c) {
    const glm::vec3 ab = c.b - c.a;
    const float d2 = glm::dot(ab, ab);
    const float t = d2 > 0 ? std::max(0.0f, std::min(1.0f, glm::dot(q - c.a, ab) / d2)) : 0.0f;
    return glm::length(q - (c.a + t * ab)) - c.radius;
}

// Analytic anatomy: spheres and capsules, exact signed distance.
struct analytic {
    std::vector<sphere> spheres;
    std::vector<capsule> capsules;
    float signed_distance(const glm::vec3& q) const {
        float d = std::numeric_limits<float>::max();
        for (const sphere& s : spheres) d = std::min(d, glm::length(q - s.center) - s.radius);
        for (const capsule& c : capsules) d = std::min(d, capsule_signed(q, c));
        return d;
    }
    pelt::compound_bvh bvh() const {
        pelt::compound_bvh c;
        if (!spheres.empty()) {
            auto b = pelt::sphere_bvh::build(spheres.data(), spheres.size());
            EXPECT_TRUE(b.has_value());
            c.add(std::move(*b));
        }
        if (!capsules.empty()) {
            auto b = pelt::capsule_bvh::build(capsules.data(), capsules.size());
            EXPECT_TRUE(b.has_value());
            c.add(std::move(*b));
        }
        return c;
    }
    pelt::anatomy as_anatomy() const {
        pelt::anatomy a;
        int k = 0;
        for (const sphere& s : spheres) {
            pelt::anatomy_part p;
            p.name = "organ.ball." + std::to_string(k++);
            p.kind = pelt::part_kind::organ;
            p.region = "skull";
            p.spheres.push_back(s);
            a.parts.push_back(std::move(p));
        }
        for (const capsule& c : capsules) {
            pelt::anatomy_part p;
            p.name = "muscle.bar." + std::to_string(k++);
            p.kind = pelt::part_kind::muscle;
            p.region = "jaw";
            p.capsules.push_back(c);
            a.parts.push_back(std::move(p));
        }
        return a;
    }
};

pelt::mesh sphere_skin(int level, const glm::vec3& c, float r) {
    auto m = pelt::make_icosphere(level);
    EXPECT_TRUE(m.has_value());
    for (glm::vec3& p : m->positions) p = c + r * p;
    return std::move(*m);
}

/// A skin of two overlapping balls: it crosses itself from the start.
pelt::mesh two_overlapping_balls() {
    pelt::mesh two = sphere_skin(2, {-0.03f, 0, 0}, 0.075f);
    const pelt::mesh b = sphere_skin(2, {0.03f, 0, 0}, 0.075f);
    const std::uint32_t base = std::uint32_t(two.positions.size());
    two.positions.insert(two.positions.end(), b.positions.begin(), b.positions.end());
    for (std::uint32_t i : b.indices) two.indices.push_back(base + i);
    return two;
}

struct expectations {
    float step = 0.002f;
    std::function<float(std::size_t)> threshold;  // per vertex
    std::size_t boundary_loops = 0;
    std::size_t max_unreachable = std::numeric_limits<std::size_t>::max();
    std::size_t winding_stride = 1;  // check every k-th anatomy point with the brute-force winding number
    float towel_threshold = 0.004f;  // warm_towel_options::threshold of the fit (the reach of a hole's rim)
};

// Every property the issue asks for, checked without trusting the fit's own report.
void check_fit(const pelt::mesh& skin, const std::vector<glm::vec3>& points,
               const std::function<float(const glm::vec3&)>& signed_distance, const pelt::warm_towel_report& rep,
               const expectations& e) {
    EXPECT_TRUE(rep.ok()) << "penetrations " << rep.penetrations << " self " << rep.self_intersections << " uncontained "
                          << rep.uncontained_points;
    EXPECT_EQ(rep.penetrations, 0u);
    EXPECT_EQ(rep.self_intersections, 0u);
    EXPECT_EQ(rep.uncontained_points, 0u);
    // topology: manifold, the expected boundary loops
    auto topo = pelt::analyze_topology(pelt::view_of(skin));
    ASSERT_TRUE(topo.has_value());
    EXPECT_TRUE(topo->manifold());
    EXPECT_TRUE(topo->oriented());
    EXPECT_EQ(topo->boundary_loop_count, e.boundary_loops);
    // zero self-intersections, measured again
    auto si = pelt::count_self_intersections(pelt::view_of(skin));
    ASSERT_TRUE(si.has_value());
    EXPECT_EQ(*si, 0u);
    // every anatomy point inside (brute-force winding number on the capped skin)
    const capped cs(skin);
    pelt::mesh cm;
    for (const glm::dvec3& p : cs.p) cm.positions.push_back(glm::vec3(p));
    cm.indices.assign(cs.idx.begin(), cs.idx.end());
    auto cbvh = pelt::triangle_bvh::build(pelt::view_of(cm));
    ASSERT_TRUE(cbvh.has_value());
    // the caps alone: a point outside the skin is exposed through a hole when
    // a cap is the closest part of the capped skin, or no farther than two
    // thresholds beyond the closest skin triangle (a rim leaning over it)
    pelt::mesh caps_only;
    caps_only.positions = cm.positions;
    caps_only.indices.assign(cs.idx.begin() + static_cast<std::ptrdiff_t>(3 * cs.skin_triangles), cs.idx.end());
    auto cap_bvh = caps_only.indices.empty() ? pelt::result<pelt::triangle_bvh>(pelt::triangle_bvh())
                                             : pelt::triangle_bvh::build(pelt::view_of(caps_only));
    ASSERT_TRUE(cap_bvh.has_value());
    std::size_t outside = 0, exposed = 0;
    for (std::size_t i = 0; i < points.size(); i += e.winding_stride)
        if (cs.winding(points[i]) < 0.5) {
            const pelt::closest_hit h = cbvh->closest_point(points[i]);
            const float reach = std::sqrt(h.distance_squared) + 2.0f * e.towel_threshold;
            if (h.primitive >= cs.skin_triangles ||
                (!caps_only.indices.empty() && cap_bvh->closest_point(points[i], reach).found()))
                ++exposed;
            else
                ++outside;
        }
    EXPECT_EQ(outside, 0u) << "anatomy points outside the skin";
    if (e.winding_stride == 1) {
        EXPECT_EQ(exposed, rep.exposed_points);
    }
    if (e.boundary_loops == 0) {
        EXPECT_EQ(exposed, 0u);
    }
    // every skin vertex outside the anatomy, within threshold + one step unless reported
    std::vector<unsigned char> reported(skin.vertex_count(), 0);
    for (const pelt::unreachable_vertex& u : rep.unreachable) {
        ASSERT_LT(u.vertex, skin.vertex_count());
        EXPECT_NE(u.reason, pelt::unreachable_reason::none);
        reported[u.vertex] = 1;
    }
    EXPECT_EQ(rep.unreachable.size(), rep.unreachable_vertices);
    EXPECT_EQ(rep.spans_gap + rep.iteration_cap + rep.blocked_by_self_intersection + rep.held_for_containment +
                  rep.too_coarse,
              rep.unreachable_vertices);
    EXPECT_LE(rep.unreachable_vertices, e.max_unreachable);
    std::size_t inside = 0, far = 0;
    float max_d = 0;
    ASSERT_EQ(rep.distances.size(), skin.vertex_count());
    for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
        const float d = signed_distance(skin.positions[v]);
        if (d <= 0.0f) ++inside;
        if (!reported[v] && d > e.threshold(v) + e.step + 1e-5f) ++far;
        max_d = std::max(max_d, std::fabs(d));
        EXPECT_NEAR(rep.distances[v], std::fabs(d), 2e-4f + 1e-3f * std::fabs(d));
    }
    EXPECT_EQ(inside, 0u) << "skin vertices inside the anatomy";
    EXPECT_EQ(far, 0u) << "vertices beyond threshold + step that the report does not list";
    EXPECT_NEAR(rep.max_distance, max_d, 2e-4f + 1e-3f * max_d);
    EXPECT_LE(rep.p95_distance, rep.max_distance);
    EXPECT_LE(rep.mean_distance, rep.max_distance);
    EXPECT_GT(rep.min_angle_deg, 0.0f);
    EXPECT_GE(rep.max_aspect, 1.0f);
}

std::vector<glm::vec3> samples_of(const pelt::anatomy& a, float spacing) {
    pelt::vector<glm::vec3> pts;
    pelt::anatomy_sampling_options so;
    so.spacing = spacing;
    EXPECT_TRUE(pelt::sample_anatomy(pts, a, so).ok());
    return std::vector<glm::vec3>(pts.begin(), pts.end());
}

pelt::vec3_view view(const std::vector<glm::vec3>& v) { return *pelt::vec3_view::make(v.data(), v.size()); }

}  // namespace

TEST(warm_towel, inflates_a_skin_that_starts_inside_and_deflates_onto_the_anatomy) {
    analytic an;
    an.spheres.push_back({{0, 0, 0}, 0.05f});
    an.capsules.push_back({{0.0f, 0, 0}, {0.085f, 0.01f, 0}, 0.012f});
    const std::vector<glm::vec3> pts = samples_of(an.as_anatomy(), 0.004f);
    pelt::mesh skin = sphere_skin(3, {0.005f, 0, 0}, 0.03f);  // entirely inside the ball
    const pelt::compound_bvh bvh = an.bvh();
    pelt::warm_towel_options o;
    auto rep = pelt::warm_towel_fit(skin, bvh, view(pts), o);
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    EXPECT_GT(rep->inflate_iterations, 0);
    EXPECT_GT(rep->inflate_offset, 0.02f);
    EXPECT_GT(rep->deflate_iterations, 0);
    expectations e;
    e.threshold = [](std::size_t) { return 0.004f; };
    e.winding_stride = 3;
    e.max_unreachable = skin.vertex_count() / 4;
    check_fit(skin, pts, [&](const glm::vec3& q) { return an.signed_distance(q); }, *rep, e);
    // most of the towel hugs the ball
    EXPECT_LE(rep->p95_distance, 0.004f + 0.002f);
}

TEST(warm_towel, fairing_keeps_the_guarantees) {
    analytic an;
    an.spheres.push_back({{0, 0, 0}, 0.05f});
    an.capsules.push_back({{0.0f, 0, 0}, {0.085f, 0.01f, 0}, 0.012f});
    const std::vector<glm::vec3> pts = samples_of(an.as_anatomy(), 0.004f);
    const pelt::compound_bvh bvh = an.bvh();
    pelt::mesh plain = sphere_skin(3, {0.005f, 0, 0}, 0.03f);
    pelt::mesh faired = plain;
    pelt::warm_towel_options o;
    auto rp = pelt::warm_towel_fit(plain, bvh, view(pts), o);
    o.fair_iterations = 4;
    auto rf = pelt::warm_towel_fit(faired, bvh, view(pts), o);
    ASSERT_TRUE(rp.has_value() && rf.has_value());
    expectations e;
    e.threshold = [](std::size_t) { return 0.004f; };
    e.winding_stride = 3;
    e.max_unreachable = faired.vertex_count() / 4;
    check_fit(faired, pts, [&](const glm::vec3& q) { return an.signed_distance(q); }, *rf, e);
    // fairing moved the skin, and no vertex got farther than its threshold or its unfaired distance
    std::size_t changed = 0;
    for (std::size_t v = 0; v < plain.vertex_count(); ++v) changed += plain.positions[v] != faired.positions[v];
    EXPECT_GT(changed, 0u);
    EXPECT_LE(rf->max_distance, std::max(rp->max_distance, 0.004f) + 1e-5f);
}

TEST(warm_towel, membrane_spans_the_gap_between_two_balls) {
    analytic an;
    an.spheres.push_back({{-0.05f, 0, 0}, 0.03f});
    an.spheres.push_back({{0.05f, 0, 0}, 0.03f});
    const std::vector<glm::vec3> pts = samples_of(an.as_anatomy(), 0.004f);
    auto start = pelt::initial_skin_from_bounds(view(pts), {3, 0.1f, true});
    ASSERT_TRUE(start.has_value());
    pelt::mesh skin = std::move(*start);
    auto rep = pelt::warm_towel_fit(skin, an.bvh(), view(pts));
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    EXPECT_EQ(rep->inflate_iterations, 0);  // the bounding ellipsoid already encloses both balls
    expectations e;
    e.threshold = [](std::size_t) { return 0.004f; };
    e.winding_stride = 2;
    check_fit(skin, pts, [&](const glm::vec3& q) { return an.signed_distance(q); }, *rep, e);
    // The towel is not sucked into the gap: near x = 0 it stays well off the axis...
    float neck = std::numeric_limits<float>::max();
    for (const glm::vec3& p : skin.positions)
        if (std::fabs(p.x) < 0.006f) neck = std::min(neck, std::sqrt(p.y * p.y + p.z * p.z));
    EXPECT_GT(neck, 0.006f);
    // ...and the vertices held there are reported as spanning a gap.
    EXPECT_GT(rep->spans_gap, 0u);
    for (const pelt::unreachable_vertex& u : rep->unreachable) EXPECT_GT(u.distance, u.threshold);
}

TEST(warm_towel, keeps_boundary_loops_and_per_region_thresholds) {
    analytic an;
    an.spheres.push_back({{0, 0, 0}, 0.05f});
    const std::vector<glm::vec3> pts = samples_of(an.as_anatomy(), 0.005f);
    pelt::mesh skin = sphere_skin(3, {0, 0, 0}, 0.065f);
    // open a hole (a "neck") around -y: drop the triangles whose centroid is low
    pelt::mesh open;
    open.positions = skin.positions;
    for (std::size_t t = 0; t < skin.triangle_count(); ++t) {
        const glm::vec3 c = (skin.positions[skin.indices[3 * t]] + skin.positions[skin.indices[3 * t + 1]] +
                             skin.positions[skin.indices[3 * t + 2]]) / 3.0f;
        if (c.y > -0.055f) open.indices.insert(open.indices.end(), &skin.indices[3 * t], &skin.indices[3 * t] + 3);
    }
    // drop the vertices left unreferenced
    std::vector<std::uint32_t> remap(open.positions.size(), 0xFFFFFFFFu);
    pelt::mesh m;
    for (std::uint32_t& i : open.indices) {
        if (remap[i] == 0xFFFFFFFFu) {
            remap[i] = std::uint32_t(m.positions.size());
            m.positions.push_back(open.positions[i]);
        }
        m.indices.push_back(remap[i]);
    }
    // two regions: thin above the equator, thicker below
    const float thin = 0.003f, thick = 0.007f;
    for (const glm::vec3& p : m.positions) m.regions.push_back(p.y > 0 ? 0 : 1);
    const float th[2] = {thin, thick};
    pelt::warm_towel_options o;
    o.region_thresholds = th;
    o.region_threshold_count = 2;
    o.step = 0.0015f;
    auto rep = pelt::warm_towel_fit(m, an.bvh(), view(pts), o);
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    expectations e;
    e.step = o.step;
    e.threshold = [&](std::size_t v) { return th[m.regions[v]]; };
    e.boundary_loops = 1;
    e.winding_stride = 2;
    check_fit(m, pts, [&](const glm::vec3& q) { return an.signed_distance(q); }, *rep, e);
    std::size_t thick_far = 0, thick_count = 0;
    for (std::size_t v = 0; v < m.vertex_count(); ++v)
        if (m.regions[v] == 1) {
            ++thick_count;
            thick_far += rep->distances[v] > thin + o.step;
        }
    // thicker region stopped further out (it did not deflate down to the thin threshold)
    EXPECT_GT(thick_far, thick_count / 2);
}

TEST(warm_towel, deterministic_and_reports_progress) {
    analytic an;
    an.spheres.push_back({{0, 0, 0}, 0.04f});
    an.capsules.push_back({{-0.05f, -0.02f, 0}, {0.05f, -0.02f, 0.01f}, 0.01f});
    const std::vector<glm::vec3> pts = samples_of(an.as_anatomy(), 0.005f);
    pelt::mesh a = sphere_skin(3, {0, 0, 0}, 0.03f), b = a;
    struct log {
        int calls = 0, last = 0;
        bool monotonic = true;
    } la;
    pelt::warm_towel_options o;
    o.progress = [](void* u, int it, float d) {
        auto* l = static_cast<log*>(u);
        l->monotonic = l->monotonic && it > l->last && std::isfinite(d);
        l->last = it;
        ++l->calls;
    };
    o.progress_user = &la;
    const pelt::compound_bvh bvh = an.bvh();
    auto ra = pelt::warm_towel_fit(a, bvh, view(pts), o);
    o.progress = nullptr;
    auto rb = pelt::warm_towel_fit(b, bvh, view(pts), o);
    ASSERT_TRUE(ra.has_value() && rb.has_value());
    for (std::size_t i = 0; i < a.positions.size(); ++i) ASSERT_EQ(a.positions[i], b.positions[i]);
    EXPECT_EQ(ra->unreachable_vertices, rb->unreachable_vertices);
    EXPECT_EQ(la.calls, ra->inflate_iterations + ra->deflate_iterations + (ra->deflate_iterations < o.max_iterations));
    EXPECT_TRUE(la.monotonic);
}

TEST(warm_towel, anatomy_overload_validates_and_fits) {
    analytic an;
    an.spheres.push_back({{0, 0.01f, 0}, 0.04f});
    an.capsules.push_back({{-0.03f, -0.02f, 0.02f}, {0.03f, -0.02f, 0.02f}, 0.012f});
    pelt::anatomy a = an.as_anatomy();
    pelt::mesh skin = sphere_skin(3, {0, 0, 0}, 0.07f);
    auto rep = pelt::warm_towel_fit(skin, a);
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    expectations e;
    e.threshold = [](std::size_t) { return 0.004f; };
    e.winding_stride = 3;
    check_fit(skin, samples_of(a, 0.004f), [&](const glm::vec3& q) { return an.signed_distance(q); }, *rep, e);
    // a part crossing the mirror plane is refused with the anatomy's own message
    pelt::anatomy bad = an.as_anatomy();
    bad.parts[0].name = "organ.eye.L";
    bad.parts[0].spheres[0].center.x = -0.05f;
    pelt::mesh s2 = sphere_skin(2, {0, 0, 0}, 0.07f);
    auto r2 = pelt::warm_towel_fit(s2, bad);
    EXPECT_FALSE(r2.has_value());
}

TEST(warm_towel, bad_input_gives_clear_errors_and_no_hang) {
    analytic an;
    an.spheres.push_back({{0, 0, 0}, 0.05f});
    const std::vector<glm::vec3> pts = samples_of(an.as_anatomy(), 0.01f);
    const pelt::compound_bvh bvh = an.bvh();
    auto fit = [&](pelt::mesh skin, const pelt::warm_towel_options& o, const std::vector<glm::vec3>& p) {
        return pelt::warm_towel_fit(skin, bvh, view(p), o);
    };
    const pelt::mesh good = sphere_skin(2, {0, 0, 0}, 0.06f);
    auto msg = [](const pelt::result<pelt::warm_towel_report>& r) { return std::string(r.error().message()); };
    pelt::warm_towel_options o;
    o.threshold = 0;
    auto r = fit(good, o, pts);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code(), pelt::errc::invalid_argument);
    EXPECT_NE(msg(r).find("threshold"), std::string::npos);
    o.threshold = -0.01f;
    EXPECT_FALSE(fit(good, o, pts).has_value());
    o = {};
    o.step = std::numeric_limits<float>::quiet_NaN();
    r = fit(good, o, pts);
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(msg(r).find("step"), std::string::npos);
    o = {};
    o.smoothing = 1.5f;
    EXPECT_FALSE(fit(good, o, pts).has_value());
    o = {};
    o.fair_check_interval = 0;
    r = fit(good, o, pts);
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(msg(r).find("fair_check_interval"), std::string::npos);
    o = {};
    float bad_region[1] = {0.0f};
    o.region_thresholds = bad_region;
    o.region_threshold_count = 1;
    EXPECT_FALSE(fit(good, o, pts).has_value());
    // NaN in the skin or in the anatomy points
    pelt::mesh nan = good;
    nan.positions[5].y = std::numeric_limits<float>::quiet_NaN();
    r = fit(nan, {}, pts);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code(), pelt::errc::invalid_mesh);
    std::vector<glm::vec3> nan_pts = pts;
    nan_pts[3].z = std::numeric_limits<float>::infinity();
    r = fit(good, {}, nan_pts);
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(msg(r).find("anatomy point 3"), std::string::npos);
    EXPECT_FALSE(fit(good, {}, {}).has_value());
    // an empty anatomy
    pelt::compound_bvh empty;
    pelt::mesh s = good;
    EXPECT_FALSE(pelt::warm_towel_fit(s, empty, view(pts)).has_value());
    // inside-out skin
    pelt::mesh flipped = good;
    for (std::size_t t = 0; t < flipped.triangle_count(); ++t) std::swap(flipped.indices[3 * t + 1], flipped.indices[3 * t + 2]);
    r = fit(flipped, {}, pts);
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(msg(r).find("inward"), std::string::npos);
    // a skin seeded far away from the anatomy cannot enclose it: not_converged, quickly
    r = fit(sphere_skin(2, {3.0f, 0, 0}, 0.05f), {}, pts);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code(), pelt::errc::not_converged);
    EXPECT_NE(msg(r).find("could not enclose"), std::string::npos);
    // the inflation cap
    o = {};
    o.max_inflate_iterations = 1;
    o.inflate_step = 0.0001f;
    r = fit(sphere_skin(2, {0, 0, 0}, 0.02f), o, pts);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code(), pelt::errc::not_converged);
    // a non-manifold skin
    pelt::mesh nm = good;
    nm.indices.insert(nm.indices.end(), {nm.indices[0], nm.indices[1], nm.indices[5]});
    r = fit(nm, {}, pts);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code(), pelt::errc::invalid_mesh);
}

TEST(warm_towel, a_fit_that_fails_or_breaks_a_guarantee_leaves_the_skin_as_given) {
    analytic an;
    an.spheres.push_back({{0, 0, 0}, 0.05f});
    const std::vector<glm::vec3> pts = samples_of(an.as_anatomy(), 0.01f);
    const pelt::compound_bvh bvh = an.bvh();
    auto same = [](const pelt::mesh& a, const pelt::mesh& b) {
        return a.positions.size() == b.positions.size() && a.normals.size() == b.normals.size() &&
               std::equal(a.positions.begin(), a.positions.end(), b.positions.begin()) &&
               std::equal(a.normals.begin(), a.normals.end(), b.normals.begin());
    };
    // an error after the inflation moved the skin: seeded far away, it cannot enclose the anatomy
    pelt::mesh far = sphere_skin(2, {3.0f, 0, 0}, 0.05f);
    ASSERT_TRUE(pelt::compute_vertex_normals(far).ok());
    const pelt::mesh far_given = far;
    auto r = pelt::warm_towel_fit(far, bvh, view(pts));
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code(), pelt::errc::not_converged);
    EXPECT_TRUE(same(far, far_given));
    // a fit that breaks a guarantee: a skin of two overlapping balls crosses itself from the start
    pelt::mesh two = two_overlapping_balls();
    ASSERT_TRUE(pelt::compute_vertex_normals(two).ok());
    ASSERT_GT(*pelt::count_self_intersections(pelt::view_of(two)), 0u);
    const pelt::mesh two_given = two;
    auto rep = pelt::warm_towel_fit(two, bvh, view(pts));
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    EXPECT_FALSE(rep->ok());
    EXPECT_GT(rep->self_intersections, 0u);
    EXPECT_FALSE(rep->applied);
    EXPECT_TRUE(same(two, two_given));
    // asked to keep it: the skin holds the fit the report describes
    pelt::warm_towel_options keep;
    keep.keep_defective_fit = true;
    auto kept = pelt::warm_towel_fit(two, bvh, view(pts), keep);
    ASSERT_TRUE(kept.has_value());
    EXPECT_FALSE(kept->ok());
    EXPECT_TRUE(kept->applied);
    EXPECT_FALSE(same(two, two_given));
    ASSERT_EQ(kept->distances.size(), two.vertex_count());
    for (std::size_t v = 0; v < two.vertex_count(); v += 37)
        EXPECT_NEAR(kept->distances[v], std::fabs(an.signed_distance(two.positions[v])), 2e-4f);
    // a clean fit is applied
    pelt::mesh one = sphere_skin(2, {0, 0, 0}, 0.07f);
    auto good = pelt::warm_towel_fit(one, bvh, view(pts));
    ASSERT_TRUE(good.has_value());
    EXPECT_TRUE(good->ok());
    EXPECT_TRUE(good->applied);
}

namespace {
// An engine's own skin: interleaved vertices with a colour, 16-bit indices.
using pelt_test::engine_vertex;
using engine_skin = pelt_test::engine_mesh;

engine_skin to_engine(const pelt::mesh& m) {
    engine_skin e;
    for (std::size_t i = 0; i < m.vertex_count(); ++i) {
        engine_vertex v{};
        for (int k = 0; k < 3; ++k) v.pos[k] = m.positions[i][k];
        if (!m.normals.empty())
            for (int k = 0; k < 3; ++k) v.normal[k] = m.normals[i][k];
        v.uv[0] = float(i % 7) / 7.0f;
        v.uv[1] = float(i % 11) / 11.0f;
        for (int k = 0; k < 4; ++k) v.rgba[k] = std::uint8_t(i * 3 + std::size_t(k));
        e.vertices.push_back(v);
    }
    for (std::uint32_t i : m.indices) e.indices.push_back(std::uint16_t(i));
    return e;
}
bool same_bytes(const engine_skin& a, const engine_skin& b) {
    return a.vertices.size() == b.vertices.size() && a.indices == b.indices &&
           std::memcmp(a.vertices.data(), b.vertices.data(), a.vertices.size() * sizeof(engine_vertex)) == 0;
}
}  // namespace

TEST(warm_towel, an_engine_skin_is_fitted_in_place_like_a_pelt_mesh) {
    analytic an;
    an.spheres.push_back({{0, 0.01f, 0}, 0.04f});
    an.capsules.push_back({{-0.03f, -0.02f, 0.02f}, {0.03f, -0.02f, 0.02f}, 0.012f});
    const pelt::anatomy a = an.as_anatomy();
    pelt::mesh skin = sphere_skin(3, {0, 0, 0}, 0.07f);
    ASSERT_TRUE(pelt::compute_vertex_normals(skin).ok());
    engine_skin engine = to_engine(skin);
    const engine_skin given = engine;
    auto ref = pelt::warm_towel_fit(skin, a);
    ASSERT_TRUE(ref.has_value()) << ref.error().message();
    ASSERT_TRUE(ref->applied);
    auto rep = pelt::warm_towel_fit(engine, a);
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    EXPECT_TRUE(rep->applied);
    EXPECT_EQ(rep->inflate_iterations, ref->inflate_iterations);
    EXPECT_EQ(rep->deflate_iterations, ref->deflate_iterations);
    ASSERT_EQ(engine.vertices.size(), skin.vertex_count());
    std::size_t moved = 0;
    for (std::size_t i = 0; i < skin.vertex_count(); ++i) {
        const engine_vertex& v = engine.vertices[i];
        // the same fit as on the pelt mesh, bit for bit
        for (int k = 0; k < 3; ++k) {
            ASSERT_EQ(v.pos[k], skin.positions[i][k]) << "vertex " << i;
        }
        if (skin.normals.size() == skin.vertex_count()) {
            for (int k = 0; k < 3; ++k) ASSERT_EQ(v.normal[k], skin.normals[i][k]) << "vertex " << i;
        }
        // the engine's own attributes are not touched
        EXPECT_EQ(std::memcmp(v.uv, given.vertices[i].uv, sizeof(v.uv)), 0);
        EXPECT_EQ(std::memcmp(v.rgba, given.vertices[i].rgba, sizeof(v.rgba)), 0);
        moved += std::memcmp(v.pos, given.vertices[i].pos, sizeof(v.pos)) != 0;
    }
    EXPECT_GT(moved, skin.vertex_count() / 2);
    EXPECT_EQ(engine.indices, given.indices);
}

TEST(warm_towel, an_engine_skin_is_left_as_given_when_the_fit_fails_or_is_not_applied) {
    analytic an;
    an.spheres.push_back({{0, 0, 0}, 0.05f});
    const std::vector<glm::vec3> pts = samples_of(an.as_anatomy(), 0.01f);
    const pelt::compound_bvh bvh = an.bvh();
    // an error after the inflation moved the working copy: seeded far away
    pelt::mesh far = sphere_skin(2, {3.0f, 0, 0}, 0.05f);
    ASSERT_TRUE(pelt::compute_vertex_normals(far).ok());
    engine_skin e_far = to_engine(far);
    const engine_skin far_given = e_far;
    auto r = pelt::warm_towel_fit(e_far, bvh, view(pts));
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code(), pelt::errc::not_converged);
    EXPECT_TRUE(same_bytes(e_far, far_given));
    // a fit that breaks a guarantee (two overlapping balls cross each other) is not applied
    pelt::mesh two = two_overlapping_balls();
    ASSERT_TRUE(pelt::compute_vertex_normals(two).ok());
    engine_skin e_two = to_engine(two);
    const engine_skin two_given = e_two;
    auto rep = pelt::warm_towel_fit(e_two, bvh, view(pts));
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    EXPECT_FALSE(rep->applied);
    EXPECT_TRUE(same_bytes(e_two, two_given));
    // a bad engine layout is the view's error, with the engine mesh untouched
    engine_skin broken = to_engine(sphere_skin(1, {0, 0, 0}, 0.07f));
    broken.indices.push_back(9999);
    broken.indices.push_back(0);
    broken.indices.push_back(1);
    const engine_skin broken_given = broken;
    auto bad = pelt::warm_towel_fit(broken, bvh, view(pts));
    ASSERT_FALSE(bad.has_value());
    EXPECT_TRUE(same_bytes(broken, broken_given));
}

TEST(warm_towel, iteration_cap_is_reported_per_vertex) {
    analytic an;
    an.spheres.push_back({{0, 0, 0}, 0.03f});
    const std::vector<glm::vec3> pts = samples_of(an.as_anatomy(), 0.005f);
    pelt::mesh skin = sphere_skin(2, {0, 0, 0}, 0.09f);
    pelt::warm_towel_options o;
    o.max_iterations = 3;
    auto rep = pelt::warm_towel_fit(skin, an.bvh(), view(pts), o);
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    EXPECT_EQ(rep->deflate_iterations, 3);
    EXPECT_EQ(rep->iteration_cap, skin.vertex_count());
    expectations e;
    e.threshold = [](std::size_t) { return 0.004f; };
    check_fit(skin, pts, [&](const glm::vec3& q) { return an.signed_distance(q); }, *rep, e);
}

// ---- real bone meshes (libcgal-demo), starting from an enclosing ellipsoid

namespace {
void fit_real_bones(const char* file, float threshold, float step, int level, std::size_t stride) {
    const std::string path = std::string(PELT_TEST_DATA_DIR) + "/data/meshes/" + file;
    auto read = pelt::read_off(path.c_str());
    if (!read && read.error().code() == pelt::errc::io_error) GTEST_SKIP() << read.error().message();
    ASSERT_TRUE(read.has_value()) << read.error().message();
    const pelt::mesh bone = std::move(*read);
    pelt::anatomy a;
    pelt::anatomy_part part;
    part.name = std::string("bone.") + file;
    part.kind = pelt::part_kind::bone;
    part.region = "skull";
    part.mesh = bone;
    a.parts.push_back(std::move(part));
    auto bvh = pelt::build_anatomy_bvh(a);
    ASSERT_TRUE(bvh.has_value()) << bvh.error().message();
    std::vector<glm::vec3> pts(bone.positions.begin(), bone.positions.end());
    auto start = pelt::initial_skin_from_bounds(view(pts), {level, 0.05f, true});
    ASSERT_TRUE(start.has_value());
    pelt::mesh skin = std::move(*start);
    pelt::warm_towel_options o;
    o.threshold = threshold;
    o.step = step;
    auto rep = pelt::warm_towel_fit(skin, *bvh, view(pts), o);
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    auto tb = pelt::triangle_bvh::build(pelt::view_of(bone));
    ASSERT_TRUE(tb.has_value());
    expectations e;
    e.step = step;
    e.threshold = [&](std::size_t) { return threshold; };
    e.towel_threshold = threshold;
    e.winding_stride = stride;
    // signed distance to the bone: closest point from the BVH, sign from the brute-force winding number
    const capped bone_cap(bone);
    check_fit(skin, pts,
              [&](const glm::vec3& q) {
                  const float d = std::sqrt(tb->closest_point(q).distance_squared);
                  return bone_cap.winding(q) >= 0.5 ? -d : d;
              },
              *rep, e);
    std::printf("%s: %zu skin vertices, inflate %d, deflate %d, max %.4g mean %.4g p95 %.4g, unreachable %zu "
                "(gap %zu, cap %zu, self %zu, contain %zu, coarse %zu), backoffs %zu, uncontained %zu exposed %zu, self-x %zu, min angle %.1f, %.3f s\n",
                file, skin.vertex_count(), rep->inflate_iterations, rep->deflate_iterations, rep->max_distance,
                rep->mean_distance, rep->p95_distance, rep->unreachable_vertices, rep->spans_gap, rep->iteration_cap,
                rep->blocked_by_self_intersection, rep->held_for_containment, rep->too_coarse, rep->backoffs, rep->uncontained_points,
                rep->exposed_points, rep->self_intersections, rep->min_angle_deg, rep->seconds);
}
}  // namespace

TEST(warm_towel, real_femur) { fit_real_bones("femur.off", 0.01f, 0.005f, 4, 13); }
TEST(warm_towel, real_bones) { fit_real_bones("bones.off", 0.1f, 0.05f, 4, 7); }

// ---- the built-in creature: its own bottom-up skin, and an enclosing ellipsoid

#include "pelt/anatomy/builtin_creature.hpp"
#include "pelt/skin/bottom_up.hpp"

namespace {
void fit_builtin_bottom_up(int levels, std::uint64_t seed, float snout, bool coarse_kept) {
    pelt::creature_params cp;
    cp.seed = seed;
    cp.snout_length = snout;
    auto a = pelt::make_builtin_creature(cp);
    ASSERT_TRUE(a.has_value()) << a.error().message();
    pelt::skin_options so;
    so.subdivision_levels = levels;
    auto built = pelt::build_skin(*a, pelt::builtin_creature_recipe(cp), so);
    ASSERT_TRUE(built.has_value()) << built.error().message();
    pelt::mesh skin = std::move(built->mesh);
    auto bvh = pelt::build_anatomy_bvh(*a);
    ASSERT_TRUE(bvh.has_value()) << bvh.error().message();
    // the towel's own sampling: fit parts only (the ear markers stay outside)
    pelt::vector<glm::vec3> sampled;
    pelt::anatomy_sampling_options ao;
    ao.spacing = 0.004f;
    ASSERT_TRUE(pelt::sample_anatomy(sampled, *a, ao).ok());
    const std::vector<glm::vec3> pts(sampled.begin(), sampled.end());
    for (const pelt::anatomy_part& p : a->parts)
        if (!p.fit) {
            ASSERT_FALSE(p.spheres.empty());
            for (const glm::vec3& q : pts) ASSERT_GT(glm::length(q - p.spheres[0].center), 0.0f);
        }
    // the bottom-up skin starts partly inside the anatomy: the towel must inflate
    std::size_t inside_before = 0;
    for (const glm::vec3& v : skin.positions) inside_before += bvh->signed_distance(v) < 0.0f;
    EXPECT_GT(inside_before, 0u);
    pelt::warm_towel_options o;
    auto rep = pelt::warm_towel_fit(skin, *a, o);
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    EXPECT_GT(rep->inflate_iterations, 0);
    // coarse to fine: build_skin's skin is one Loop level above a coarser one,
    // fitted first (the fit says when it dropped that start)
    if (coarse_kept) {
        EXPECT_GT(rep->coarse_vertices, 0u);
        EXPECT_LT(rep->coarse_vertices * 3, skin.vertex_count());
    }
    // the anatomy is mirror-symmetric: the fit solves one half and keeps
    // symmetry to the end (it would give it up only to keep a point inside)
    EXPECT_TRUE(rep->symmetric);
    EXPECT_GE(rep->symmetry_error, 0.0f);
    EXPECT_LE(rep->symmetry_error, 1e-5f);
    expectations e;
    e.threshold = [](std::size_t) { return 0.004f; };
    e.boundary_loops = 4;  // eyes, mouth, neck
    e.winding_stride = 7;
    check_fit(skin, pts, [&](const glm::vec3& q) { return bvh->signed_distance(q); }, *rep, e);
    // the fit is close where it can be: most vertices within their threshold
    EXPECT_LT(rep->unreachable_vertices * 5, skin.vertex_count());
    std::printf("creature bottom-up L%d seed %llu: %zu vertices, inflate %d (offset %.4g), deflate %d, max %.4g mean %.4g "
                "p95 %.4g, unreachable %zu (gap %zu, cap %zu, self %zu, contain %zu, coarse %zu), exposed %zu, %.3f s\n",
                levels, static_cast<unsigned long long>(seed), skin.vertex_count(), rep->inflate_iterations,
                rep->inflate_offset, rep->deflate_iterations, rep->max_distance, rep->mean_distance, rep->p95_distance,
                rep->unreachable_vertices, rep->spans_gap, rep->iteration_cap, rep->blocked_by_self_intersection,
                rep->held_for_containment, rep->too_coarse, rep->exposed_points, rep->seconds);
}
}  // namespace

TEST(warm_towel, builtin_creature_bottom_up_skin) { fit_builtin_bottom_up(2, 1, 1.0f, true); }
TEST(warm_towel, builtin_creature_bottom_up_variation) { fit_builtin_bottom_up(2, 7, 1.3f, false); }

namespace {
// A job system that runs the chunks on two threads, each walking its share backwards.
void two_threads_backwards(void*, std::size_t chunks, void (*task)(void*, std::size_t), void* data) {
    auto run = [&](std::size_t parity) {
        for (std::size_t c = chunks; c-- > 0;)
            if (c % 2 == parity) task(data, c);
    };
    std::thread other(run, std::size_t(1));
    run(0);
    other.join();
}
}  // namespace

// Coarse to fine, symmetry and every phase under a job system give the
// single-threaded fit bit for bit.
TEST(warm_towel, builtin_creature_fit_does_not_depend_on_the_job_system) {
    pelt::creature_params cp;
    auto a = pelt::make_builtin_creature(cp);
    ASSERT_TRUE(a.has_value()) << a.error().message();
    pelt::skin_options so;
    so.subdivision_levels = 1;
    auto built = pelt::build_skin(*a, pelt::builtin_creature_recipe(cp), so);
    ASSERT_TRUE(built.has_value()) << built.error().message();
    pelt::mesh alone = built->mesh, pooled = built->mesh;
    pelt::context jobs;
    jobs.jobs.parallel_for = &two_threads_backwards;
    auto ra = pelt::warm_towel_fit(alone, *a);
    auto rb = pelt::warm_towel_fit(pooled, *a, {}, jobs);
    ASSERT_TRUE(ra.has_value()) << ra.error().message();
    ASSERT_TRUE(rb.has_value()) << rb.error().message();
    EXPECT_GT(ra->coarse_vertices, 0u);
    EXPECT_EQ(ra->coarse_vertices, rb->coarse_vertices);
    EXPECT_EQ(ra->symmetric, rb->symmetric);
    ASSERT_EQ(alone.positions.size(), pooled.positions.size());
    std::size_t differ = 0;
    for (std::size_t v = 0; v < alone.positions.size(); ++v) differ += !(alone.positions[v] == pooled.positions[v]);
    EXPECT_EQ(differ, 0u);
    EXPECT_EQ(ra->inflate_iterations, rb->inflate_iterations);
    EXPECT_EQ(ra->deflate_iterations, rb->deflate_iterations);
    EXPECT_EQ(ra->unreachable_vertices, rb->unreachable_vertices);
    EXPECT_EQ(ra->max_distance, rb->max_distance);
    EXPECT_EQ(ra->backoffs, rb->backoffs);
}

TEST(warm_towel, builtin_creature_from_bounds) {
    auto a = pelt::make_builtin_creature(pelt::creature_params{});
    ASSERT_TRUE(a.has_value()) << a.error().message();
    auto bvh = pelt::build_anatomy_bvh(*a);
    ASSERT_TRUE(bvh.has_value()) << bvh.error().message();
    const std::vector<glm::vec3> pts = samples_of(*a, 0.004f);
    auto start = pelt::initial_skin_from_bounds(view(pts), {4, 0.05f, true});
    ASSERT_TRUE(start.has_value());
    pelt::mesh skin = std::move(*start);
    auto rep = pelt::warm_towel_fit(skin, *bvh, view(pts));
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    expectations e;
    e.threshold = [](std::size_t) { return 0.004f; };
    e.winding_stride = 23;
    check_fit(skin, pts, [&](const glm::vec3& q) { return bvh->signed_distance(q); }, *rep, e);
    std::printf("creature: %zu skin vertices, deflate %d, max %.4g mean %.4g p95 %.4g, unreachable %zu, %.3f s\n",
                skin.vertex_count(), rep->deflate_iterations, rep->max_distance, rep->mean_distance, rep->p95_distance,
                rep->unreachable_vertices, rep->seconds);
}

// ---- the solver's phases, one at a time

namespace {

struct ball_and_bar {
    analytic an;
    std::vector<glm::vec3> pts;
    pelt::compound_bvh bvh;
    ball_and_bar() {
        an.spheres.push_back({{0, 0, 0}, 0.05f});
        an.capsules.push_back({{0.0f, 0, 0}, {0.085f, 0.01f, 0}, 0.012f});
        pts = samples_of(an.as_anatomy(), 0.004f);
        bvh = an.bvh();
    }
    std::size_t points_outside(const pelt::mesh& skin) const {
        const capped cs(skin);
        std::size_t n = 0;
        for (std::size_t i = 0; i < pts.size(); i += 3) n += cs.winding(pts[i]) < 0.5;
        return n;
    }
};

}  // namespace

TEST(warm_towel_solver, each_phase_leaves_its_own_guarantee) {
    const ball_and_bar sc;
    pelt::mesh skin = sphere_skin(3, {0.005f, 0, 0}, 0.03f);  // inside the ball
    const pelt::warm_towel_options o;
    pelt::warm_towel_solver s(skin, sc.bvh, view(sc.pts), o);
    ASSERT_TRUE(s.setup().ok());
    EXPECT_GT(sc.points_outside(skin), 0u);
    // inflate: the anatomy is enclosed (brute-force winding number)
    ASSERT_TRUE(s.inflate().ok());
    EXPECT_GT(s.report().inflate_iterations, 0);
    EXPECT_EQ(sc.points_outside(skin), 0u);
    // push out: every vertex off the anatomy by at least its clearance
    ASSERT_TRUE(s.push_out().ok());
    float after_push = 0.0f;
    for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
        const float d = sc.an.signed_distance(skin.positions[v]);
        EXPECT_GE(d, 1.5f * o.clearance * o.threshold - 1e-5f) << "vertex " << v;
        EXPECT_NEAR(s.distances()[v], d, 1e-4f);
        after_push = std::max(after_push, d);
    }
    // deflate: closer, still outside, still clean
    ASSERT_TRUE(s.deflate().ok());
    EXPECT_GT(s.report().deflate_iterations, 0);
    float after_deflate = 0.0f;
    std::size_t converged = 0;
    for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
        const float d = sc.an.signed_distance(skin.positions[v]);
        EXPECT_GT(d, 0.0f);
        after_deflate = std::max(after_deflate, d);
        converged += s.states()[v] == pelt::warm_towel_solver::converged;
    }
    EXPECT_LT(after_deflate, 0.5f * after_push);
    EXPECT_GT(converged, skin.vertex_count() / 2);
    EXPECT_EQ(*pelt::count_self_intersections(pelt::view_of(skin)), 0u);
    // fair, repair, measure: the whole guarantee
    ASSERT_TRUE(s.fair().ok());
    EXPECT_EQ(*pelt::count_self_intersections(pelt::view_of(skin)), 0u);
    ASSERT_TRUE(s.repair_containment().ok());
    EXPECT_EQ(s.report().uncontained_points, 0u);
    ASSERT_TRUE(s.measure().ok());
    expectations e;
    e.threshold = [](std::size_t) { return 0.004f; };
    e.winding_stride = 3;
    e.max_unreachable = skin.vertex_count() / 4;
    check_fit(skin, sc.pts, [&](const glm::vec3& q) { return sc.an.signed_distance(q); }, s.report(), e);
}

TEST(warm_towel_solver, the_phases_run_by_hand_give_what_warm_towel_fit_gives) {
    const ball_and_bar sc;
    pelt::mesh a = sphere_skin(3, {0.005f, 0, 0}, 0.03f), b = a;
    const pelt::warm_towel_options o;
    auto ra = pelt::warm_towel_fit(a, sc.bvh, view(sc.pts), o);
    ASSERT_TRUE(ra.has_value()) << ra.error().message();
    pelt::warm_towel_solver s(b, sc.bvh, view(sc.pts), o);
    ASSERT_TRUE(s.setup().ok());
    ASSERT_TRUE(s.inflate().ok());
    ASSERT_TRUE(s.push_out().ok());
    ASSERT_TRUE(s.deflate().ok());
    ASSERT_TRUE(s.relax().ok());
    ASSERT_TRUE(s.fair().ok());
    ASSERT_TRUE(s.repair_containment().ok());
    ASSERT_TRUE(s.measure().ok());
    ASSERT_EQ(a.positions.size(), b.positions.size());
    for (std::size_t v = 0; v < a.positions.size(); ++v) ASSERT_EQ(a.positions[v], b.positions[v]) << v;
    EXPECT_EQ(ra->unreachable_vertices, s.report().unreachable_vertices);
    EXPECT_EQ(ra->deflate_iterations, s.report().deflate_iterations);
    const pelt::warm_towel_phase_seconds& ph = ra->phases;
    EXPECT_GT(ph.inflate + ph.deflate, 0.0);
    EXPECT_LE(ph.setup + ph.inflate + ph.push_out + ph.deflate + ph.relax + ph.fair + ph.repair + ph.measure,
              ra->seconds + 1e-6);
}

TEST(warm_towel_solver, refresh_topology_between_deflation_rounds_keeps_the_guarantees) {
    // what a remeshing phase does between two deflation rounds: the arrays are
    // re-derived from the skin, and the fit goes on from there
    const ball_and_bar sc;
    pelt::mesh skin = sphere_skin(3, {0.005f, 0, 0}, 0.03f);
    const pelt::warm_towel_options o;
    pelt::warm_towel_solver s(skin, sc.bvh, view(sc.pts), o);
    ASSERT_TRUE(s.setup().ok());
    ASSERT_TRUE(s.inflate().ok());
    ASSERT_TRUE(s.push_out().ok());
    ASSERT_TRUE(s.begin_deflation().ok());
    bool more = true;
    for (int round = 0; round < 3 && more; ++round) {
        for (int it = 0; it < 8 && more; ++it) ASSERT_TRUE(s.deflate_iteration(more).ok());
        ASSERT_TRUE(s.checkpoint().ok());
        ASSERT_TRUE(s.refresh_topology().ok());
        EXPECT_EQ(s.states().size(), skin.vertex_count());
    }
    for (int it = 0; it < o.max_iterations && more; ++it) {
        ASSERT_TRUE(s.deflate_iteration(more).ok());
        if ((it + 1) % 8 == 0) {
            ASSERT_TRUE(s.checkpoint().ok());
        }
    }
    ASSERT_TRUE(s.checkpoint().ok());
    ASSERT_TRUE(s.fair().ok());
    ASSERT_TRUE(s.repair_containment().ok());
    ASSERT_TRUE(s.measure().ok());
    expectations e;
    e.threshold = [](std::size_t) { return 0.004f; };
    e.winding_stride = 3;
    e.max_unreachable = skin.vertex_count() / 4;
    check_fit(skin, sc.pts, [&](const glm::vec3& q) { return sc.an.signed_distance(q); }, s.report(), e);
}

// ---- mirror symmetry

namespace {

// Brute force: the partner of every vertex across the plane (itself within
// `tol` of the plane), or an empty vector when some vertex has none.
std::vector<std::uint32_t> brute_mirror_partners(const pelt::mesh& m, const pelt::mirror_plane& pl, float tol) {
    std::vector<std::uint32_t> partner(m.vertex_count());
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        if (std::fabs(pl.signed_distance(m.positions[v])) <= tol) {
            partner[v] = std::uint32_t(v);
            continue;
        }
        const glm::vec3 r = pl.reflect(m.positions[v]);
        float best = tol;
        std::size_t found = m.vertex_count();
        for (std::size_t c = 0; c < m.vertex_count(); ++c) {
            const float d = glm::length(m.positions[c] - r);
            if (c != v && d <= best) {
                best = d;
                found = c;
            }
        }
        if (found == m.vertex_count()) return {};
        partner[v] = std::uint32_t(found);
    }
    return partner;
}

struct creature_case {
    pelt::anatomy anatomy;
    pelt::mesh skin;
    float diag = 0.0f;
};

creature_case creature_with_skin(std::uint64_t seed) {
    creature_case c;
    pelt::creature_params cp;
    cp.seed = seed;
    auto a = pelt::make_builtin_creature(cp);
    EXPECT_TRUE(a.has_value());
    c.anatomy = std::move(*a);
    pelt::skin_options so;
    so.subdivision_levels = 2;
    auto built = pelt::build_skin(c.anatomy, pelt::builtin_creature_recipe(cp), so);
    EXPECT_TRUE(built.has_value());
    c.skin = std::move(built->mesh);
    const std::vector<glm::vec3> pts = samples_of(c.anatomy, 0.004f);
    pelt::aabb box = pelt::bounds(view(pts));
    c.diag = glm::length(box.extent());
    return c;
}

}  // namespace

TEST(warm_towel, symmetric_anatomy_gives_a_mirror_symmetric_skin) {
    creature_case c = creature_with_skin(1);
    const std::vector<std::uint32_t> partner = brute_mirror_partners(c.skin, c.anatomy.plane, 1e-4f * c.diag);
    ASSERT_EQ(partner.size(), c.skin.vertex_count()) << "the bottom-up skin pairs up across the plane";
    std::size_t midline = 0;
    for (std::size_t v = 0; v < partner.size(); ++v) midline += partner[v] == v;
    ASSERT_GT(midline, 10u);
    auto rep = pelt::warm_towel_fit(c.skin, c.anatomy);
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    EXPECT_TRUE(rep->ok());
    EXPECT_TRUE(rep->symmetric);
    EXPECT_LE(rep->anatomy_asymmetry, 1e-4f);
    EXPECT_EQ(rep->midline_vertices, midline);
    EXPECT_EQ(rep->mirror_pairs * 2 + midline, c.skin.vertex_count());
    float worst = 0.0f, worst_mid = 0.0f;
    for (std::size_t v = 0; v < partner.size(); ++v) {
        if (partner[v] == v)
            worst_mid = std::max(worst_mid, std::fabs(c.anatomy.plane.signed_distance(c.skin.positions[v])));
        else
            worst = std::max(worst, glm::length(c.anatomy.plane.reflect(c.skin.positions[v]) - c.skin.positions[partner[v]]));
    }
    EXPECT_LE(worst, 1e-5f * c.diag) << "mirrored vertices apart";
    EXPECT_LE(worst_mid, 1e-5f * c.diag) << "midline vertices off the plane";
    EXPECT_LE(rep->symmetry_error, 1e-5f);
    EXPECT_EQ(*pelt::count_self_intersections(pelt::view_of(c.skin)), 0u);
}

TEST(warm_towel, asymmetric_anatomy_is_fitted_on_both_sides_alone) {
    creature_case c = creature_with_skin(1);
    // one eye 3 mm higher than the other: the anatomy is no longer symmetric
    bool moved = false;
    for (pelt::anatomy_part& p : c.anatomy.parts)
        if (p.name == "organ.eye.R") {
            for (pelt::sphere& s : p.spheres) s.center.y += 0.003f;
            for (glm::vec3& q : p.mesh.positions) q.y += 0.003f;
            moved = true;
        }
    ASSERT_TRUE(moved);
    auto rep = pelt::warm_towel_fit(c.skin, c.anatomy);
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    EXPECT_FALSE(rep->symmetric);
    EXPECT_GT(rep->anatomy_asymmetry, 1e-4f);
    EXPECT_GT(rep->mirror_pairs, 0u);  // the skin itself still pairs up
    EXPECT_GT(rep->symmetry_error, 1e-5f);
    auto bvh = pelt::build_anatomy_bvh(c.anatomy);
    ASSERT_TRUE(bvh.has_value());
    const std::vector<glm::vec3> pts = samples_of(c.anatomy, 0.004f);
    expectations e;
    e.threshold = [](std::size_t) { return 0.004f; };
    e.boundary_loops = 4;
    e.winding_stride = 7;
    check_fit(c.skin, pts, [&](const glm::vec3& q) { return bvh->signed_distance(q); }, *rep, e);
}

TEST(warm_towel, loop_parent_recovers_the_coarser_skin) {
    // two Loop levels over an icosphere: each level's parent is the one below
    const pelt::mesh base = *pelt::make_icosphere(1);
    auto sub = pelt::loop_subdivider::build(base, 2);
    ASSERT_TRUE(sub.has_value());
    pelt::mesh fine;
    fine.positions.resize(sub->vertex_count());
    ASSERT_TRUE(sub->evaluate(fine.positions.data(), base.positions.data()).ok());
    fine.indices = sub->indices();
    fine.regions.resize(fine.vertex_count());
    for (std::size_t v = 0; v < fine.vertex_count(); ++v) fine.regions[v] = pelt::region_id(v % 5);
    pelt::mesh mid, low;
    pelt::vector<glm::uvec2> parents, low_parents;
    ASSERT_TRUE(pelt::detail::loop_parent(mid, parents, fine, pelt::default_context()));
    EXPECT_EQ(mid.vertex_count(), sub->vertex_count_at(1));
    EXPECT_EQ(mid.triangle_count() * 4, fine.triangle_count());
    for (std::size_t v = 0; v < mid.vertex_count(); ++v) {
        ASSERT_EQ(mid.positions[v], fine.positions[v]);
        ASSERT_EQ(mid.regions[v], fine.regions[v]);
    }
    for (std::size_t v = mid.vertex_count(); v < fine.vertex_count(); ++v) {
        std::uint32_t a = 0, b = 0;
        sub->parents(1, v, a, b);
        EXPECT_EQ(parents[v], glm::uvec2(std::min(a, b), std::max(a, b))) << v;
    }
    ASSERT_TRUE(pelt::detail::loop_parent(low, low_parents, mid, pelt::default_context()));
    EXPECT_EQ(low.indices, base.indices);  // the very triangles the subdivider started from
    EXPECT_TRUE(pelt::analyze_topology(pelt::view_of(mid))->manifold());
    // not a refinement in that order: the icosphere's own midpoint split, a shuffled skin
    pelt::mesh other;
    EXPECT_FALSE(pelt::detail::loop_parent(other, parents, *pelt::make_icosphere(2), pelt::default_context()));
    pelt::mesh shuffled = fine;
    std::swap(shuffled.indices[0], shuffled.indices[12 * 7]);
    std::swap(shuffled.indices[1], shuffled.indices[12 * 7 + 1]);
    std::swap(shuffled.indices[2], shuffled.indices[12 * 7 + 2]);
    EXPECT_FALSE(pelt::detail::loop_parent(other, parents, shuffled, pelt::default_context()));
}
