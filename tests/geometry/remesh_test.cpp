#include <gtest/gtest.h>

#include "pelt/geometry/remesh.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

namespace {

constexpr float pi = 3.14159265358979f;

// A lat-long grid over (u, v) in [0, 1]^2, closed in u when wrap_u, with
// poles collapsed to single vertices when poles; f maps (u, v) to a point.
template <class F>
pelt::mesh grid_surface(int nu, int nv, bool wrap_u, bool poles, F&& f, bool wrap_v = false) {
    pelt::mesh m;
    const int cols = wrap_u ? nu : nu + 1;
    const int row0 = poles ? 1 : 0, row1 = poles ? nv - 1 : nv;
    auto id = [&](int i, int j) -> std::uint32_t {
        if (poles && j == 0) return 0;
        if (poles && j == nv) return 1;
        if (wrap_v) j %= nv;
        return std::uint32_t((poles ? 2 : 0) + (j - row0) * cols + (wrap_u ? i % nu : i));
    };
    if (poles) {
        m.positions.push_back(f(0.0f, 0.0f));
        m.positions.push_back(f(0.0f, 1.0f));
    }
    for (int j = row0; j <= (wrap_v ? row1 - 1 : row1); ++j)
        for (int i = 0; i < cols; ++i) m.positions.push_back(f(float(i) / float(nu), float(j) / float(nv)));
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const std::uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
            if (a != b && b != c && a != c) m.indices.insert(m.indices.end(), {a, b, c});
            if (a != c && c != d && a != d) m.indices.insert(m.indices.end(), {a, c, d});
        }
    // Outward: positive enclosed volume (closed shapes).
    double vol = 0.0;
    for (std::size_t t = 0; t < m.indices.size(); t += 3)
        vol += double(glm::dot(m.positions[m.indices[t]],
                               glm::cross(m.positions[m.indices[t + 1]], m.positions[m.indices[t + 2]])));
    if (vol < 0.0)
        for (std::size_t t = 0; t < m.indices.size(); t += 3) std::swap(m.indices[t + 1], m.indices[t + 2]);
    return m;
}

// Unit sphere with meridians at x = 0 (nu a multiple of 4); outward, CCW.
pelt::mesh latlong_sphere(int nu, int nv) {
    return grid_surface(nu, nv, true, true, [](float u, float v) {
        const float phi = 2.0f * pi * u, theta = pi * v;
        return glm::vec3(std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi));
    });
}

// Torus (R = 1, r = 0.35) around y.
pelt::mesh torus(int nu, int nv) {
    return grid_surface(nu, nv, true, false, [](float u, float v) {
        const float a = 2.0f * pi * u, b = 2.0f * pi * (1.0f - v);
        const float R = 1.0f, r = 0.35f;
        return glm::vec3((R + r * std::cos(b)) * std::cos(a), r * std::sin(b), -(R + r * std::cos(b)) * std::sin(a));
    }, true);
}

// Capsule around y: a cylinder of radius 0.5, half length 1, with hemispherical caps.
pelt::mesh capsule(int nu, int nv) {
    return grid_surface(nu, nv, true, true, [](float u, float v) {
        const float phi = 2.0f * pi * u;
        // v in [0, 1]: top cap over [0, 0.25], cylinder over [0.25, 0.75], bottom cap over [0.75, 1].
        float y, r;
        if (v < 0.25f) {
            const float t = v / 0.25f * pi / 2;
            y = 1.0f + 0.5f * std::cos(t);
            r = 0.5f * std::sin(t);
        } else if (v > 0.75f) {
            const float t = (v - 0.75f) / 0.25f * pi / 2;
            y = -1.0f - 0.5f * std::sin(t);
            r = 0.5f * std::cos(t);
        } else {
            y = 1.0f - (v - 0.25f) / 0.5f * 2.0f;
            r = 0.5f;
        }
        return glm::vec3(r * std::cos(phi), y, -r * std::sin(phi));
    });
}

// The unit square [-1, 1]^2 in z = 0 with the squares
// [-0.6, -0.2] x [-0.2, 0.2] and [0.2, 0.6] x [-0.2, 0.2] cut out, on an n x n grid (n a multiple of 10).
pelt::mesh disc_with_holes(int n) {
    pelt::mesh m;
    auto idx = [&](int i, int j) { return std::uint32_t(j * (n + 1) + i); };
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) m.positions.push_back({-1.0f + 2.0f * i / n, -1.0f + 2.0f * j / n, 0.0f});
    auto hole = [&](int i, int j) {
        const float x = -1.0f + 2.0f * (i + 0.5f) / n, y = -1.0f + 2.0f * (j + 0.5f) / n;
        return std::abs(y) < 0.2f && ((x > -0.6f && x < -0.2f) || (x > 0.2f && x < 0.6f));
    };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            if (hole(i, j)) continue;
            m.indices.insert(m.indices.end(), {idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)});
            m.indices.insert(m.indices.end(), {idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)});
        }
    // Compact (vertices inside the holes are unused).
    std::vector<std::uint32_t> map(m.positions.size(), 0xFFFFFFFFu);
    pelt::mesh c;
    for (std::uint32_t& v : m.indices) {
        if (map[v] == 0xFFFFFFFFu) {
            map[v] = std::uint32_t(c.positions.size());
            c.positions.push_back(m.positions[v]);
        }
        c.indices.push_back(map[v]);
    }
    return c;
}

struct edge_counts {
    std::size_t edges = 0, boundary = 0, nonmanifold = 0, misoriented = 0;
};

// Brute force: every directed edge counted, independent of pelt's own analysis.
edge_counts count_edges(const pelt::mesh& m) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) ++directed[{m.indices[3 * t + k], m.indices[3 * t + (k + 1) % 3]}];
    edge_counts c;
    std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
    for (const auto& d : directed) {
        const std::uint32_t a = d.first.first, b = d.first.second;
        const auto key = std::make_pair(std::min(a, b), std::max(a, b));
        if (!seen.insert(key).second) continue;
        ++c.edges;
        const auto rev = directed.find({b, a});
        const int fw = d.second, bw = rev == directed.end() ? 0 : rev->second;
        if (fw + bw == 1) ++c.boundary;
        else if (fw + bw > 2) ++c.nonmanifold;
        else if (fw != 1 || bw != 1) ++c.misoriented;
    }
    return c;
}

long euler(const pelt::mesh& m) {
    std::set<std::uint32_t> used(m.indices.begin(), m.indices.end());
    return long(used.size()) - long(count_edges(m).edges) + long(m.triangle_count());
}

void expect_manifold_oriented(const pelt::mesh& m) {
    const edge_counts c = count_edges(m);
    EXPECT_EQ(c.nonmanifold, 0u);
    EXPECT_EQ(c.misoriented, 0u);
    auto topo = pelt::analyze_topology(pelt::view_of(m));
    ASSERT_TRUE(topo.has_value());
    EXPECT_TRUE(topo->manifold());
    EXPECT_EQ(topo->degenerate_faces, 0u);
}

// Fraction of edges whose length is within [lo, hi] times the target.
double fraction_in_band(const pelt::mesh& m, float target, float lo, float hi) {
    std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = m.indices[3 * t + k], b = m.indices[3 * t + (k + 1) % 3];
            edges.insert({std::min(a, b), std::max(a, b)});
        }
    std::size_t in = 0;
    for (const auto& e : edges) {
        const float l = glm::length(m.positions[e.first] - m.positions[e.second]);
        in += l >= lo * target && l <= hi * target;
    }
    return double(in) / double(edges.size());
}

// Insert a vertex on every third edge, close to one end, and triangulate the
// two sides: a valid mesh full of slivers and needles.
// Largest distance of m's vertices to the surface of ref.
float distance_to(const pelt::mesh& m, const pelt::mesh& ref) {
    auto bvh = pelt::triangle_bvh::build(pelt::view_of(ref));
    float d = 0.0f;
    for (const glm::vec3& p : m.positions) d = std::max(d, std::sqrt(bvh->closest_point(p).distance_squared));
    return d;
}

pelt::mesh add_slivers(const pelt::mesh& in, float where) {
    pelt::mesh m = in;
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> made;
    std::vector<std::uint32_t> out;
    std::size_t counter = 0;
    for (std::size_t t = 0; t < in.triangle_count(); ++t) {
        std::uint32_t f[3] = {in.indices[3 * t], in.indices[3 * t + 1], in.indices[3 * t + 2]};
        // split the edge f0-f1 if it is selected
        const auto key = std::make_pair(std::min(f[0], f[1]), std::max(f[0], f[1]));
        auto it = made.find(key);
        std::uint32_t s = 0xFFFFFFFFu;
        if (it != made.end()) {
            s = it->second;
        } else if (counter++ % 3 == 0) {
            s = std::uint32_t(m.positions.size());
            const glm::vec3 p = glm::mix(in.positions[key.first], in.positions[key.second], where);
            m.positions.push_back(glm::normalize(p) * glm::length(in.positions[key.first]));
            made[key] = s;
        }
        if (s == 0xFFFFFFFFu) {
            out.insert(out.end(), {f[0], f[1], f[2]});
        } else {
            out.insert(out.end(), {f[0], s, f[2]});
            out.insert(out.end(), {s, f[1], f[2]});
        }
    }
    // A second pass for the neighbours of split edges that used them in the other direction.
    m.indices.clear();
    for (std::size_t t = 0; t < out.size() / 3; ++t) {
        std::uint32_t f[3] = {out[3 * t], out[3 * t + 1], out[3 * t + 2]};
        bool done = false;
        for (int k = 0; k < 3 && !done; ++k) {
            const std::uint32_t a = f[k], b = f[(k + 1) % 3], c = f[(k + 2) % 3];
            auto it = made.find({std::min(a, b), std::max(a, b)});
            if (it == made.end()) continue;
            const std::uint32_t s = it->second;
            if (s == a || s == b || s == c) continue;
            m.indices.insert(m.indices.end(), {a, s, c, s, b, c});
            done = true;
        }
        if (!done) m.indices.insert(m.indices.end(), {f[0], f[1], f[2]});
    }
    return m;
}

TEST(Remesh, SphereUniformKeepsTopologyAndHitsTheTargetBand) {
    pelt::mesh m = latlong_sphere(24, 12);
    const pelt::mesh input = m;
    const long chi = euler(m);
    pelt::remesh_options o;
    o.target_edge_length = 0.15f;
    o.iterations = 10;
    auto r = pelt::remesh(m, o);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    expect_manifold_oriented(m);
    EXPECT_EQ(count_edges(m).boundary, 0u);
    EXPECT_EQ(euler(m), chi);
    EXPECT_GT(r->splits, 0u);
    EXPECT_GT(r->collapses, 0u);
    EXPECT_GT(r->flips, 0u);
    EXPECT_GT(fraction_in_band(m, 0.15f, 0.6f, 1.4f), 0.95);
    EXPECT_GT(fraction_in_band(m, 0.15f, 4.0f / 15.0f, 1.5f), 0.999);  // split above 4/3, collapse below 4/5
    // On the input (the reference), outward (the input's normals).
    EXPECT_LT(distance_to(m, input), 1e-5f);
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const glm::vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                        c = m.positions[m.indices[3 * t + 2]];
        EXPECT_GT(glm::dot(glm::normalize(glm::cross(b - a, c - a)), glm::normalize(a + b + c)), 0.8f);
    }
    EXPECT_GE(r->min_angle_after_deg, 20.0f);
    const pelt::mesh_quality q = pelt::measure_mesh_quality(m);
    EXPECT_EQ(q.min_angle_deg, r->min_angle_after_deg);
}

TEST(Remesh, SliversGetAtLeastFifteenDegrees) {
    const pelt::mesh base = latlong_sphere(32, 16);
    pelt::mesh m = add_slivers(base, 0.03f);
    expect_manifold_oriented(m);
    const pelt::mesh_quality before = pelt::measure_mesh_quality(m);
    ASSERT_LT(before.min_angle_deg, 5.0f);  // the input really is sliver-ridden
    pelt::remesh_options o;
    o.target_edge_length = 0.2f;
    auto r = pelt::remesh(m, o);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    expect_manifold_oriented(m);
    EXPECT_EQ(euler(m), 2);
    EXPECT_NEAR(r->min_angle_before_deg, before.min_angle_deg, 1e-4f);
    EXPECT_GE(r->min_angle_after_deg, 15.0f);
    EXPECT_LT(r->max_aspect_after, 3.0f);
    EXPECT_GT(r->max_aspect_before, 10.0f);
}

// sliver_relax_all = false: the sliver passes relax only the vertices of the
// triangles still below the sliver angle, the rest keeps its place.
TEST(Remesh, SliverRelaxationCanStayLocal) {
    const pelt::mesh base = latlong_sphere(32, 16);  // needles at its poles only
    const float before = pelt::measure_mesh_quality(base).min_angle_deg;
    ASSERT_LT(before, 15.0f);
    // the input's vertices, and those whose triangles are all well shaped
    std::set<std::tuple<float, float, float>> given, calm;
    std::vector<float> fan_angle(base.vertex_count(), 180.0f);
    for (std::size_t t = 0; t < base.triangle_count(); ++t) {
        const std::uint32_t* f = &base.indices[3 * t];
        const pelt::mesh_quality q = pelt::measure_mesh_quality(
            *pelt::vec3_view::make(base.positions.data(), base.positions.size()), *pelt::index_view::make(f, 3));
        for (int k = 0; k < 3; ++k) fan_angle[f[k]] = std::min(fan_angle[f[k]], q.min_angle_deg);
    }
    for (std::size_t v = 0; v < base.vertex_count(); ++v) {
        const glm::vec3 p = base.positions[v];
        given.insert({p.x, p.y, p.z});
        if (fan_angle[v] >= 20.0f) calm.insert({p.x, p.y, p.z});
    }
    std::size_t calm_moved = 0;
    auto run = [&](bool all, float& min_angle) {
        pelt::mesh m = base;
        pelt::remesh_options o;
        o.target_edge_length = 0.2f;
        o.iterations = 0;  // the sliver passes only
        o.sliver_relax_all = all;
        auto r = pelt::remesh(m, o);
        EXPECT_TRUE(r.has_value());
        expect_manifold_oriented(m);
        min_angle = r ? r->min_angle_after_deg : 0.0f;
        std::size_t moved = 0, kept_calm = 0;
        for (const glm::vec3& p : m.positions) {
            moved += !given.count({p.x, p.y, p.z});
            kept_calm += calm.count({p.x, p.y, p.z});
        }
        if (!all) calm_moved = calm.size() - kept_calm;
        return moved;
    };
    float angle_all = 0.0f, angle_local = 0.0f;
    const std::size_t all = run(true, angle_all), local = run(false, angle_local);
    EXPECT_GT(all, base.vertex_count() / 2);
    EXPECT_GT(local, 0u);
    EXPECT_LT(local, all);
    EXPECT_GT(calm.size(), 20u);
    EXPECT_EQ(calm_moved, 0u);  // a vertex whose triangles were all above the sliver angle stays
    EXPECT_GT(angle_local, before + 2.0f);
}

TEST(Remesh, TorusKeepsGenusAndCapsuleAdaptsToCurvature) {
    pelt::mesh t = torus(48, 16);
    ASSERT_EQ(euler(t), 0);
    pelt::remesh_options o;
    o.target_edge_length = 0.12f;
    auto r = pelt::remesh(t, o);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    expect_manifold_oriented(t);
    EXPECT_EQ(euler(t), 0);
    EXPECT_EQ(count_edges(t).boundary, 0u);
    EXPECT_GE(r->min_angle_after_deg, 15.0f);

    // Capsule: long thin rows of the grid become well shaped triangles.
    pelt::mesh c = capsule(48, 32);
    const pelt::mesh input = c;
    pelt::remesh_options a;
    a.target_edge_length = 0.1f;
    auto rc = pelt::remesh(c, a);
    ASSERT_TRUE(rc.has_value()) << rc.error().message();
    expect_manifold_oriented(c);
    EXPECT_EQ(euler(c), 2);
    EXPECT_GE(rc->min_angle_after_deg, 15.0f);
    EXPECT_LT(distance_to(c, input), 1e-5f);
    EXPECT_GT(fraction_in_band(c, 0.1f, 0.6f, 1.4f), 0.95);
}

// A height field with a groove (concave) on one side and a flat part on the
// other: with a curvature tolerance the groove gets the finer triangles.
TEST(Remesh, ConcavityGetsMoreResolutionThanAFlatPart) {
    pelt::mesh m = grid_surface(40, 40, false, false, [](float u, float v) {
        const float x = -1.0f + 2.0f * u, y = -1.0f + 2.0f * v;
        const float z = x < 0.0f ? 0.0f : -0.25f * std::exp(-((x - 0.5f) * (x - 0.5f)) / 0.02f);
        return glm::vec3(x, y, z);
    });
    pelt::remesh_options o;
    o.target_edge_length = 0.12f;
    o.min_edge_length = 0.01f;
    o.curvature_tolerance = 0.001f;
    auto r = pelt::remesh(m, o);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    expect_manifold_oriented(m);
    double flat = 0, groove = 0;
    std::size_t nf = 0, ng = 0;
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            const glm::vec3 a = m.positions[m.indices[3 * t + k]], b = m.positions[m.indices[3 * t + (k + 1) % 3]];
            const glm::vec3 mid = 0.5f * (a + b);
            if (std::abs(mid.y) > 0.8f) continue;  // away from the boundary rows
            if (mid.x < -0.3f && mid.x > -0.8f) {
                flat += glm::length(a - b);
                ++nf;
            } else if (std::abs(mid.x - 0.5f) < 0.1f) {
                groove += glm::length(a - b);
                ++ng;
            }
        }
    ASSERT_GT(nf, 0u);
    ASSERT_GT(ng, 0u);
    EXPECT_LT(groove / double(ng), 0.6 * flat / double(nf));
}

TEST(Remesh, DiscWithHolesKeepsLoopsLabelsAndLinearUvs) {
    pelt::mesh m = disc_with_holes(20);
    for (const glm::vec3& p : m.positions) {
        m.uvs.push_back({0.25f * p.x + 0.5f, 0.5f - 0.125f * p.y});
        m.regions.push_back(p.x < 0.0f ? 3 : 7);
    }
    pelt::boundary_loops loops0;
    auto t0 = pelt::analyze_topology(pelt::view_of(m), &loops0);
    ASSERT_TRUE(t0.has_value());
    ASSERT_EQ(loops0.size(), 3u);
    std::vector<std::vector<glm::vec3>> loop_points;
    for (std::size_t l = 0; l < loops0.size(); ++l) {
        std::vector<glm::vec3> pts;
        for (std::size_t i = 0; i < loops0.loop_size(l); ++i) pts.push_back(m.positions[loops0.loop(l)[i]]);
        loop_points.push_back(pts);
    }
    pelt::remesh_options o;
    o.target_edge_length = 0.05f;  // finer than the input (0.1)
    auto r = pelt::remesh(m, o);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    expect_manifold_oriented(m);
    ASSERT_EQ(m.uvs.size(), m.positions.size());
    ASSERT_EQ(m.regions.size(), m.positions.size());
    EXPECT_GT(m.triangle_count(), 3 * r->triangles_before);
    pelt::boundary_loops loops1;
    auto t1 = pelt::analyze_topology(pelt::view_of(m), &loops1);
    ASSERT_TRUE(t1.has_value());
    EXPECT_EQ(loops1.size(), 3u);
    EXPECT_EQ(t1->euler_characteristic, t0->euler_characteristic);
    // Every input boundary vertex is still on a loop, in the same cyclic
    // order, and every new loop vertex lies on the old loop's polyline.
    for (const auto& pts : loop_points) {
        bool found = false;
        for (std::size_t l = 0; l < loops1.size() && !found; ++l) {
            std::vector<glm::vec3> now;
            for (std::size_t i = 0; i < loops1.loop_size(l); ++i) now.push_back(m.positions[loops1.loop(l)[i]]);
            auto at = std::find(now.begin(), now.end(), pts[0]);
            if (at == now.end()) continue;
            found = true;
            std::size_t pos = std::size_t(at - now.begin());
            std::size_t next = 1;
            for (std::size_t step = 1; step < now.size(); ++step) {
                const glm::vec3 q = now[(pos + step) % now.size()];
                if (next < pts.size() && q == pts[next]) {
                    ++next;
                    continue;
                }
                // between pts[next-1] and pts[next]: on that segment
                const glm::vec3 a = pts[(next - 1) % pts.size()], b = pts[next % pts.size()];
                const float d = glm::length(glm::cross(b - a, q - a)) / glm::length(b - a);
                EXPECT_LT(d, 1e-5f);
            }
            EXPECT_EQ(next, pts.size()) << "a boundary vertex went missing or moved";
        }
        EXPECT_TRUE(found);
    }
    // A linear UV field stays linear; labels stay on their side.
    std::set<pelt::region_id> labels;
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        const glm::vec3 p = m.positions[v];
        EXPECT_NEAR(p.z, 0.0f, 1e-6f);
        EXPECT_NEAR(m.uvs[v].x, 0.25f * p.x + 0.5f, 1e-5f);
        EXPECT_NEAR(m.uvs[v].y, 0.5f - 0.125f * p.y, 1e-5f);
        labels.insert(m.regions[v]);
        if (p.x < -0.15f) {
            EXPECT_EQ(m.regions[v], 3);
        }
        if (p.x > 0.15f) {
            EXPECT_EQ(m.regions[v], 7);
        }
    }
    EXPECT_EQ(labels, (std::set<pelt::region_id>{3, 7}));
    // Coarser than the input: collapses must respect the label border (no
    // edge may join a 3 to a 7 far from x = 0).
    pelt::mesh c = disc_with_holes(20);
    for (const glm::vec3& p : c.positions) c.regions.push_back(p.x < 0.0f ? 3 : 7);
    pelt::remesh_options oc;
    oc.target_edge_length = 0.2f;
    auto rc = pelt::remesh(c, oc);
    ASSERT_TRUE(rc.has_value()) << rc.error().message();
    expect_manifold_oriented(c);
    EXPECT_GT(rc->collapses, 0u);
    pelt::boundary_loops loops2;
    auto t2 = pelt::analyze_topology(pelt::view_of(c), &loops2);
    ASSERT_TRUE(t2.has_value());
    EXPECT_EQ(loops2.size(), 3u);
    for (std::size_t v = 0; v < c.vertex_count(); ++v) {
        if (c.positions[v].x < -0.35f) {
            EXPECT_EQ(c.regions[v], 3);
        }
        if (c.positions[v].x > 0.35f) {
            EXPECT_EQ(c.regions[v], 7);
        }
    }
}

TEST(Remesh, NearlyCoincidentRimVerticesMergeOnlyWhenAllowed) {
    // A rim vertex of the outer loop moved to 3% of the spacing from its
    // neighbour along the loop: a sliver no interior operation can mend.
    pelt::mesh m = disc_with_holes(20);
    std::uint32_t moved = 0;
    for (std::uint32_t v = 0; v < m.vertex_count(); ++v)
        if (m.positions[v].x == -1.0f && std::abs(m.positions[v].y - 0.5f) < 1e-4f) moved = v;
    m.positions[moved].y = 0.5f - 0.097f;  // its neighbour is at 0.4
    const glm::vec3 moved_at = m.positions[moved];
    pelt::remesh_options o;
    o.target_edge_length = 0.1f;
    pelt::mesh kept = m;
    auto r0 = pelt::remesh(kept, o);
    ASSERT_TRUE(r0.has_value()) << r0.error().message();
    EXPECT_NE(std::find(kept.positions.begin(), kept.positions.end(), moved_at), kept.positions.end());
    EXPECT_LT(r0->min_angle_after_deg, 10.0f);
    o.boundary_collapse_ratio = 0.25f;
    auto r1 = pelt::remesh(m, o);
    ASSERT_TRUE(r1.has_value()) << r1.error().message();
    expect_manifold_oriented(m);
    // one of the two went (either may stay)
    glm::vec3 neighbour(0.0f);
    for (const glm::vec3& p : kept.positions)
        if (p.x == -1.0f && std::abs(p.y - 0.4f) < 1e-4f) neighbour = p;
    const int present = int(std::find(m.positions.begin(), m.positions.end(), moved_at) != m.positions.end()) +
                        int(std::find(m.positions.begin(), m.positions.end(), neighbour) != m.positions.end());
    EXPECT_EQ(present, 1);
    pelt::boundary_loops loops;
    auto t = pelt::analyze_topology(pelt::view_of(m), &loops);
    ASSERT_TRUE(t.has_value());
    EXPECT_EQ(loops.size(), 3u);
    EXPECT_GE(r1->min_angle_after_deg, 15.0f);
    // every other rim vertex of the input is still there
    std::size_t rim = 0, found = 0;
    const pelt::mesh input = disc_with_holes(20);
    for (const glm::vec3& p : input.positions) {
        const bool on_rim = std::abs(std::abs(p.x) - 1.0f) < 1e-6f || std::abs(std::abs(p.y) - 1.0f) < 1e-6f;
        if (!on_rim || (p.x == -1.0f && std::abs(p.y - 0.5f) < 1e-4f) || p == neighbour) continue;
        ++rim;
        const bool here = std::find(m.positions.begin(), m.positions.end(), p) != m.positions.end();
        EXPECT_TRUE(here) << "rim vertex (" << p.x << ", " << p.y << ") is gone";
        found += here;
    }
    EXPECT_EQ(found, rim);
}

// Midline chain: vertices on x = 0, each with two midline neighbours along
// edges in the plane, forming one closed loop.
std::size_t midline_loop_vertices(const pelt::mesh& m, float tol) {
    std::map<std::uint32_t, std::set<std::uint32_t>> nb;
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = m.indices[3 * t + k], b = m.indices[3 * t + (k + 1) % 3];
            if (std::abs(m.positions[a].x) <= tol && std::abs(m.positions[b].x) <= tol) {
                nb[a].insert(b);
                nb[b].insert(a);
            }
        }
    for (const auto& e : nb)
        if (e.second.size() != 2) return 0;
    // connected?
    if (nb.empty()) return 0;
    std::set<std::uint32_t> seen;
    std::vector<std::uint32_t> stack{nb.begin()->first};
    while (!stack.empty()) {
        const std::uint32_t v = stack.back();
        stack.pop_back();
        if (!seen.insert(v).second) continue;
        for (std::uint32_t w : nb[v]) stack.push_back(w);
    }
    return seen.size() == nb.size() ? nb.size() : 0;
}

TEST(Remesh, MidlineStaysOnThePlane) {
    pelt::mesh m = add_slivers(latlong_sphere(24, 12), 0.1f);
    const pelt::mesh input = m;
    ASSERT_GT(midline_loop_vertices(m, 1e-6f), 0u);
    pelt::remesh_options o;
    o.target_edge_length = 0.12f;
    o.use_mirror_plane = true;
    auto r = pelt::remesh(m, o);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    expect_manifold_oriented(m);
    const std::size_t n = midline_loop_vertices(m, 1e-6f);
    EXPECT_GT(n, std::size_t(2 * pi / 0.12f / 1.5f));  // a closed great circle sampled near the target
    EXPECT_LT(distance_to(m, input), 1e-4f);
}

TEST(Remesh, MirrorSymmetricModeIsExactlySymmetric) {
    pelt::mesh m = latlong_sphere(24, 12);
    for (const glm::vec3& p : m.positions) m.regions.push_back(p.x < -1e-6f ? 2 : 1);
    // Break the input's symmetry on the negative side: it is replaced.
    for (glm::vec3& p : m.positions)
        if (p.x < -1e-3f) p *= 1.01f;
    pelt::remesh_options o;
    o.target_edge_length = 0.1f;
    o.use_mirror_plane = true;
    o.mirror_symmetric = true;
    const pelt::region_id swap[3] = {0, 2, 1};  // the midline keeps its label
    o.mirror_regions = swap;
    o.mirror_region_count = 3;
    auto r = pelt::remesh(m, o);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    expect_manifold_oriented(m);
    EXPECT_EQ(count_edges(m).boundary, 0u);
    EXPECT_EQ(euler(m), 2);
    EXPECT_GT(midline_loop_vertices(m, 0.0f), 20u);  // exactly on the plane
    using key = std::tuple<float, float, float>;
    std::map<key, std::uint32_t> at;
    for (std::uint32_t v = 0; v < m.vertex_count(); ++v) at[{m.positions[v].x, m.positions[v].y, m.positions[v].z}] = v;
    ASSERT_EQ(at.size(), m.vertex_count());
    std::vector<std::uint32_t> mirror(m.vertex_count());
    for (std::uint32_t v = 0; v < m.vertex_count(); ++v) {
        const glm::vec3 p = m.positions[v];
        auto it = at.find({-p.x, p.y, p.z});
        ASSERT_NE(it, at.end()) << "vertex " << v << " has no mirror image";
        mirror[v] = it->second;
        EXPECT_EQ(m.regions[v], p.x < 0.0f ? 2 : 1);
    }
    std::set<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>> tris;
    auto canon = [](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        while (a > b || a > c) std::tie(a, b, c) = std::make_tuple(b, c, a);
        return std::make_tuple(a, b, c);
    };
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        tris.insert(canon(m.indices[3 * t], m.indices[3 * t + 1], m.indices[3 * t + 2]));
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const auto f = canon(mirror[m.indices[3 * t]], mirror[m.indices[3 * t + 2]], mirror[m.indices[3 * t + 1]]);
        EXPECT_TRUE(tris.count(f)) << "triangle " << t << " has no mirror image";
    }
    EXPECT_GE(r->min_angle_after_deg, 15.0f);
}

bool reject_all(void* calls, const pelt::mesh_view&) {
    ++*static_cast<int*>(calls);
    return false;
}

bool no_self_intersection(void* calls, const pelt::mesh_view& m) {
    ++*static_cast<int*>(calls);
    auto n = pelt::count_self_intersections(m);
    return n.has_value() && *n == 0;
}

TEST(Remesh, GuardRejectsPassesAndSeesTheMesh) {
    pelt::mesh m = latlong_sphere(16, 8);
    const pelt::mesh before = m;
    int calls = 0;
    pelt::remesh_options o;
    o.target_edge_length = 0.2f;
    o.iterations = 2;
    o.guard.accept = &reject_all;
    o.guard.user = &calls;
    auto r = pelt::remesh(m, o);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    EXPECT_GT(calls, 0);
    EXPECT_EQ(std::size_t(calls), r->guard_rejections);
    EXPECT_EQ(r->splits + r->collapses + r->flips + r->relaxed, 0u);
    EXPECT_EQ(m.indices, before.indices);
    EXPECT_EQ(m.positions, before.positions);

    // A self-intersection guard sees every pass and the result stays clean.
    pelt::mesh s = latlong_sphere(32, 16);
    int calls2 = 0;
    o.guard.accept = &no_self_intersection;
    o.guard.user = &calls2;
    o.iterations = 4;
    auto r2 = pelt::remesh(s, o);
    ASSERT_TRUE(r2.has_value());
    EXPECT_GT(calls2, 0);
    auto n = pelt::count_self_intersections(pelt::view_of(s));
    ASSERT_TRUE(n.has_value());
    EXPECT_EQ(*n, 0u);
}

TEST(Remesh, ProjectorAndSizingCallbacks) {
    // The reference is the exact sphere; the sizing asks for fine edges near +y.
    pelt::mesh m = latlong_sphere(16, 8);
    pelt::remesh_options o;
    o.target_edge_length = 0.3f;
    o.min_edge_length = 0.05f;
    o.projector.project = [](void*, glm::vec3& p, glm::vec3& n) {
        p = glm::normalize(p);
        n = p;
        return true;
    };
    o.sizing.target = [](void*, const glm::vec3& p) { return p.y > 0.5f ? 0.08f : 1.0f; };
    auto r = pelt::remesh(m, o);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    expect_manifold_oriented(m);
    for (const glm::vec3& p : m.positions) EXPECT_NEAR(glm::length(p), 1.0f, 1e-5f);
    double top = 0, bottom = 0;
    std::size_t nt = 0, nb = 0;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const glm::vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]];
        if (a.y > 0.7f && b.y > 0.7f) {
            top += glm::length(a - b);
            ++nt;
        } else if (a.y < -0.3f && b.y < -0.3f) {
            bottom += glm::length(a - b);
            ++nb;
        }
    }
    ASSERT_GT(nt, 0u);
    ASSERT_GT(nb, 0u);
    EXPECT_LT(top / double(nt), 0.12);
    EXPECT_GT(bottom / double(nb), 0.2);
}

TEST(Remesh, BadInputGivesAStatus) {
    pelt::remesh_options o;
    {
        pelt::mesh m = latlong_sphere(8, 4);
        m.positions[3].y = std::nanf("");
        const auto copy = m.indices;
        auto r = pelt::remesh(m, o);
        ASSERT_FALSE(r.has_value());
        EXPECT_EQ(r.error().code(), pelt::errc::invalid_mesh);
        EXPECT_EQ(m.indices, copy);
    }
    {
        pelt::mesh m = latlong_sphere(8, 4);
        m.indices[4] = 999;
        EXPECT_FALSE(pelt::remesh(m, o).has_value());
    }
    {
        // Three triangles on one edge.
        pelt::mesh m;
        m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
        m.indices = {0, 1, 2, 1, 0, 3, 0, 1, 4};
        auto r = pelt::remesh(m, o);
        ASSERT_FALSE(r.has_value());
        EXPECT_NE(std::string(r.error().message()).find("manifold"), std::string::npos);
    }
    {
        // Two triangles running their shared edge the same way.
        pelt::mesh m;
        m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
        m.indices = {0, 1, 2, 0, 1, 3};
        auto r = pelt::remesh(m, o);
        ASSERT_FALSE(r.has_value());
        EXPECT_NE(std::string(r.error().message()).find("oriented"), std::string::npos);
    }
    {
        pelt::mesh m = latlong_sphere(8, 4);
        pelt::remesh_options b;
        b.target_edge_length = -1.0f;
        EXPECT_FALSE(pelt::remesh(m, b).has_value());
        b = {};
        b.min_edge_length = 2.0f;
        b.max_edge_length = 1.0f;
        EXPECT_FALSE(pelt::remesh(m, b).has_value());
        b = {};
        b.mirror_symmetric = true;
        EXPECT_FALSE(pelt::remesh(m, b).has_value());
        b.use_mirror_plane = true;
        b.mirror_normal = {0.3f, 0.0f, 1.0f};  // cuts triangles
        auto r = pelt::remesh(m, b);
        ASSERT_FALSE(r.has_value());
        EXPECT_NE(std::string(r.error().message()).find("crosses"), std::string::npos);
    }
    {
        pelt::mesh m;
        EXPECT_FALSE(pelt::remesh(m, o).has_value());
    }
}

}  // namespace
