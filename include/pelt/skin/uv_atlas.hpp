// pelt/skin/uv_atlas.hpp - a texture atlas for a welded skin: charts cut
// where the creature is least seen, each flattened with low distortion,
// split further where the distortion stays high, and packed with rotation
// into one square texture with padding between charts.
//
// Phases (each a function in detail::, run by build_uv_atlas):
//   1. segment: every connected part of the mesh starts as one chart. A chart
//      that is closed, has a handle, or flattens badly is cut in two. The cut
//      is the boundary of a two-seed Dijkstra partition of the triangles over
//      a metric that is long where the skin is hidden (facing away from the
//      viewer, under the jaw, behind the head, inside the openings named by
//      hidden_regions): the two fronts meet in the hidden parts, so the seam
//      lands there. Several seed pairs are tried (the farthest pair and the
//      extremes along the view axes); the cut with the least visible seam
//      length wins, among cuts that keep both parts a quarter of the chart.
//   2. flatten: least squares conformal maps (Levy, Petitjean, Ray, Maillot,
//      SIGGRAPH 2002) with two pinned vertices, then as-rigid-as-possible
//      local/global iterations (Liu, Zhang, Xu, Gotsman, Gortler, SGP 2008)
//      that even out the area scale. Both global steps are sparse symmetric
//      positive definite systems solved with Jacobi-preconditioned conjugate
//      gradients (no dense algebra, no third-party solver).
//   3. judge: per triangle, the area scale (UV area / surface area) relative
//      to the chart's; a chart whose 95th/5th percentile ratio exceeds
//      max_area_spread, or that has folded triangles, goes back to phase 1.
//   4. pack: one scale for all charts (equal texel density), each chart turned
//      to its smallest bounding box, then placed largest first by dropping
//      its texel mask (grown by `padding` texels) onto the skyline of the
//      charts already placed, in whichever of four quarter turns and columns
//      leaves it lowest. The scale is the largest that fits (bisection).
//   5. emit: a seam-split copy of the mesh. Output vertex i < V is welded
//      vertex i (with the UV of the first chart holding it); vertices on
//      seams get copies appended after, and welded_vertex maps every output
//      vertex back. Triangles keep their order and count, so per-triangle and
//      per-welded-vertex data (morph deltas, regions, normals) carry over.
//
// Complexity: segmentation O(K F log F) for K cuts; each flattening O(I F)
// for I solver iterations (bounded by the options); packing O(S C W M) for S
// bisection steps, C charts, texture width W and mask width M. Allocations:
// through the context (adjacency, per-chart systems, masks, the output).
// Deterministic: no randomness; ties break on the lower index.
#ifndef PELT_SKIN_UV_ATLAS_HPP
#define PELT_SKIN_UV_ATLAS_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

PELT_NAMESPACE_BEGIN

struct uv_atlas_options {
    std::uint32_t texture_size = 512;   ///< texels per side of the texture the layout is made for, 16..8192
    std::uint32_t padding = 4;          ///< texels kept free between charts (and from the border), 0..64
    /// Where the creature is seen from (need not be unit): seams avoid skin facing these.
    glm::vec3 view_forward{0.0f, 0.0f, 1.0f};
    glm::vec3 view_up{0.0f, 1.0f, 0.0f};
    /// Regions (per-vertex labels of the mesh) that are seldom seen: the
    /// inside of openings, under the jaw. Seams are drawn toward them.
    const region_id* hidden_regions = nullptr;
    std::size_t hidden_region_count = 0;
    float hidden_cost = 6.0f;           ///< how much longer hidden skin is to the cutting fronts, >= 0
    float max_area_spread = 1.6f;       ///< a chart is cut while its p95/p5 area scale exceeds this, > 1
    std::size_t min_chart_triangles = 32;  ///< charts this small are never cut
    std::size_t max_charts = 96;
    /// Charts may be scaled up by up to this factor into room left free by
    /// the packing (the density spread grows by at most its square), >= 1.
    float max_chart_grow = 1.15f;
    int arap_iterations = 6;            ///< 0: conformal maps only
    int max_solver_iterations = 1500;   ///< per conjugate-gradient solve
};

struct uv_chart_info {
    std::uint32_t first_triangle = 0;   ///< into uv_atlas::chart_triangles
    std::uint32_t triangle_count = 0;
    float area_spread = 1.0f;           ///< p95 / p5 of the area scale inside the chart
    float max_stretch = 1.0f;           ///< largest singular value ratio of a triangle
    std::uint32_t folded = 0;           ///< triangles mapped with reversed orientation
    std::uint32_t x = 0, y = 0, width = 0, height = 0;  ///< texel rectangle it was packed into (padding included)
    std::uint8_t quarter_turns = 0;
};

struct uv_atlas_report {
    std::size_t charts = 0, cuts = 0, seam_edges = 0, output_vertices = 0, welded_vertices = 0, triangles = 0;
    double coverage = 0.0;              ///< fraction of texel centres inside a chart triangle
    double area_spread = 1.0;           ///< p95 / p5 over all triangles of UV area / surface area
    double density_spread = 1.0;        ///< its square root: texels per unit length
    double worst_chart_spread = 1.0;
    double texels_per_unit = 0.0;       ///< texels per unit of surface length
    double visible_seam_length = 0.0, seam_length = 0.0;  ///< surface units; the first weighted by visibility
    std::size_t folded_triangles = 0;
    std::size_t solver_iterations = 0;
    double seconds_segment = 0, seconds_flatten = 0, seconds_pack = 0, seconds_total = 0;
};

struct uv_atlas {
    pelt::mesh mesh;                    ///< seam-split copy: positions, normals, regions as given, uvs
    vector<std::uint32_t> welded_vertex;  ///< per output vertex: the input (welded) vertex
    vector<std::uint32_t> chart_of_triangle;
    vector<std::uint32_t> chart_triangles;  ///< triangles grouped by chart (see uv_chart_info)
    vector<uv_chart_info> charts;
    uv_atlas_report report;

    explicit uv_atlas(const context& ctx = default_context())
        : mesh(ctx), welded_vertex(ctx.allocator_for<std::uint32_t>()),
          chart_of_triangle(ctx.allocator_for<std::uint32_t>()), chart_triangles(ctx.allocator_for<std::uint32_t>()),
          charts(ctx.allocator_for<uv_chart_info>()) {}
};

namespace detail {

constexpr std::uint32_t atlas_none = 0xFFFFFFFFu;

// Triangle adjacency across manifold edges (3 per triangle, atlas_none on
// boundary and non-manifold edges).
inline void atlas_adjacency(vector<std::uint32_t>& adj, const mesh_view& m, const context& ctx) {
    struct key {
        std::uint32_t lo, hi, h;
        bool operator<(const key& o) const noexcept {
            return lo != o.lo ? lo < o.lo : (hi != o.hi ? hi < o.hi : h < o.h);
        }
    };
    const std::size_t hc = m.indices.size();
    vector<key> keys = ctx.make_vector<key>();
    keys.reserve(hc);
    for (std::size_t h = 0; h < hc; ++h) {
        const std::uint32_t a = m.indices[h], b = m.indices[(h / 3) * 3 + (h + 1) % 3];
        keys.push_back({std::min(a, b), std::max(a, b), std::uint32_t(h)});
    }
    std::sort(keys.begin(), keys.end());
    adj.assign(hc, atlas_none);
    for (std::size_t i = 0; i < keys.size();) {
        std::size_t j = i;
        while (j < keys.size() && keys[j].lo == keys[i].lo && keys[j].hi == keys[i].hi) ++j;
        if (j - i == 2 && keys[i].lo != keys[i].hi) {
            adj[keys[i].h] = keys[i + 1].h / 3;
            adj[keys[i + 1].h] = keys[i].h / 3;
        }
        i = j;
    }
}

// A binary min-heap of (cost, id) on a context vector.
struct atlas_heap_item {
    double cost;
    std::uint32_t id;
    std::uint32_t label;
    bool operator<(const atlas_heap_item& o) const noexcept {  // std heap is a max-heap: invert
        return cost != o.cost ? cost > o.cost : (id != o.id ? id > o.id : label > o.label);
    }
};

// Everything about the mesh the phases share.
struct atlas_mesh {
    const mesh_view* m = nullptr;
    vector<std::uint32_t> adj;        // 3 per triangle
    vector<glm::dvec3> centroid;
    vector<double> area;              // surface area per triangle
    vector<double> hidden;            // 0 (well seen) .. 1 (hidden), per triangle
    explicit atlas_mesh(const context& ctx)
        : adj(ctx.allocator_for<std::uint32_t>()), centroid(ctx.allocator_for<glm::dvec3>()),
          area(ctx.allocator_for<double>()), hidden(ctx.allocator_for<double>()) {}
};

inline glm::dvec3 atlas_pos(const mesh_view& m, std::uint32_t v) { return glm::dvec3(m.positions[v]); }

inline double atlas_seconds(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// How seen a triangle is: facing the viewer, upward or sideways is seen;
// facing back, down or into a hidden region is not.
inline void atlas_visibility(atlas_mesh& am, const region_id* regions, std::size_t region_count,
                             const uv_atlas_options& o) {
    const mesh_view& m = *am.m;
    const std::size_t f = m.triangle_count();
    glm::dvec3 fw(o.view_forward), up(o.view_up);
    fw = glm::length(fw) > 0 ? glm::normalize(fw) : glm::dvec3(0, 0, 1);
    up = up - glm::dot(up, fw) * fw;
    up = glm::length(up) > 1e-9 ? glm::normalize(up) : glm::dvec3(0, 1, 0);
    const glm::dvec3 lat = glm::cross(up, fw);
    am.hidden.assign(f, 0.0);
    for (std::size_t t = 0; t < f; ++t) {
        const glm::uvec3 tri = m.triangle(t);
        const glm::dvec3 a = atlas_pos(m, tri.x), b = atlas_pos(m, tri.y), c = atlas_pos(m, tri.z);
        glm::dvec3 n = glm::cross(b - a, c - a);
        const double len = glm::length(n);
        n = len > 0 ? n / len : glm::dvec3(0.0);
        double seen = std::max(0.0, glm::dot(n, fw)) + 0.7 * std::max(0.0, glm::dot(n, up)) +
                      0.6 * std::fabs(glm::dot(n, lat));
        seen = std::min(1.0, seen);
        if (regions && region_count == m.vertex_count())
            for (int k = 0; k < 3; ++k)
                for (std::size_t h = 0; h < o.hidden_region_count; ++h)
                    if (regions[tri[k]] == o.hidden_regions[h]) seen *= 0.55;
        am.hidden[t] = 1.0 - seen;
    }
}

// Dijkstra over the triangles of one chart (label == chart) from several
// seeds at once; out_label gets the seed index of the nearest seed.
inline void atlas_fronts(vector<double>& dist, vector<std::uint32_t>& owner, const atlas_mesh& am,
                         const vector<std::uint32_t>& chart_of, std::uint32_t chart, const std::uint32_t* seeds,
                         std::size_t seed_count, double hidden_cost, const context& ctx) {
    const std::size_t f = am.area.size();
    dist.assign(f, std::numeric_limits<double>::infinity());
    owner.assign(f, atlas_none);
    vector<atlas_heap_item> heap = ctx.make_vector<atlas_heap_item>();
    for (std::size_t s = 0; s < seed_count; ++s) {
        dist[seeds[s]] = 0.0;
        owner[seeds[s]] = std::uint32_t(s);
        heap.push_back({0.0, seeds[s], std::uint32_t(s)});
        std::push_heap(heap.begin(), heap.end());
    }
    while (!heap.empty()) {
        std::pop_heap(heap.begin(), heap.end());
        const atlas_heap_item it = heap.back();
        heap.pop_back();
        if (it.cost > dist[it.id] || owner[it.id] != it.label) continue;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t nb = am.adj[3 * std::size_t(it.id) + std::size_t(k)];
            if (nb == atlas_none || chart_of[nb] != chart) continue;
            const double step = glm::length(am.centroid[nb] - am.centroid[it.id]) *
                                (1.0 + hidden_cost * 0.5 * (am.hidden[nb] + am.hidden[it.id]));
            const double d = it.cost + step;
            if (d < dist[nb] || (d == dist[nb] && it.label < owner[nb])) {
                dist[nb] = d;
                owner[nb] = it.label;
                heap.push_back({d, nb, it.label});
                std::push_heap(heap.begin(), heap.end());
            }
        }
    }
}

// Try to cut `chart` in two; the winning cut relabels one part `fresh`.
// Returns false when no acceptable cut exists.
inline bool atlas_cut_chart(vector<std::uint32_t>& chart_of, const atlas_mesh& am, std::uint32_t chart,
                            std::uint32_t fresh, const uv_atlas_options& o, const context& ctx) {
    const mesh_view& m = *am.m;
    vector<std::uint32_t> tris = ctx.make_vector<std::uint32_t>();
    for (std::uint32_t t = 0; t < chart_of.size(); ++t)
        if (chart_of[t] == chart) tris.push_back(t);
    if (tris.size() < 2) return false;
    vector<double> dist = ctx.make_vector<double>();
    vector<std::uint32_t> owner = ctx.make_vector<std::uint32_t>();
    // Candidate seed pairs: the farthest pair (two sweeps of plain geodesic
    // distance) and the extremes along each view axis.
    vector<std::uint32_t> pairs = ctx.make_vector<std::uint32_t>();
    {
        std::uint32_t s = tris[0];
        for (int sweep = 0; sweep < 2; ++sweep) {
            atlas_fronts(dist, owner, am, chart_of, chart, &s, 1, 0.0, ctx);
            std::uint32_t far = s;
            for (std::uint32_t t : tris)
                if (std::isfinite(dist[t]) && dist[t] > dist[far]) far = t;
            if (sweep == 1) {
                pairs.push_back(s);
                pairs.push_back(far);
            }
            s = far;
        }
        glm::dvec3 fw(o.view_forward), up(o.view_up);
        fw = glm::length(fw) > 0 ? glm::normalize(fw) : glm::dvec3(0, 0, 1);
        up = glm::length(up) > 0 ? glm::normalize(up) : glm::dvec3(0, 1, 0);
        const glm::dvec3 axes[3] = {fw, up, glm::length(glm::cross(up, fw)) > 0 ? glm::normalize(glm::cross(up, fw)) : fw};
        for (const glm::dvec3& ax : axes) {
            std::uint32_t lo = tris[0], hi = tris[0];
            for (std::uint32_t t : tris) {
                if (glm::dot(am.centroid[t], ax) < glm::dot(am.centroid[lo], ax)) lo = t;
                if (glm::dot(am.centroid[t], ax) > glm::dot(am.centroid[hi], ax)) hi = t;
            }
            if (lo != hi) {
                pairs.push_back(lo);
                pairs.push_back(hi);
            }
        }
    }
    double best_cost = std::numeric_limits<double>::infinity();
    vector<std::uint32_t> best = ctx.make_vector<std::uint32_t>();
    double chart_area = 0.0;
    for (std::uint32_t t : tris) chart_area += am.area[t];
    for (std::size_t p = 0; p + 1 < pairs.size(); p += 2) {
        std::uint32_t seeds[2] = {pairs[p], pairs[p + 1]};
        // Two rounds: the second restarts each front from the middle of its part.
        for (int round = 0; round < 2; ++round) {
            atlas_fronts(dist, owner, am, chart_of, chart, seeds, 2, double(o.hidden_cost), ctx);
            if (round == 1) break;
            vector<std::uint32_t> border = ctx.make_vector<std::uint32_t>();
            for (std::uint32_t t : tris)
                for (int k = 0; k < 3; ++k) {
                    const std::uint32_t nb = am.adj[3 * std::size_t(t) + std::size_t(k)];
                    if (nb == atlas_none || chart_of[nb] != chart || owner[nb] != owner[t]) {
                        border.push_back(t);
                        break;
                    }
                }
            if (border.empty()) break;
            vector<std::uint32_t> side = owner;
            vector<double> bd = ctx.make_vector<double>();
            atlas_fronts(bd, owner, am, chart_of, chart, border.data(), border.size(), 0.0, ctx);
            std::uint32_t centre[2] = {seeds[0], seeds[1]};
            double far[2] = {-1.0, -1.0};
            for (std::uint32_t t : tris) {
                const std::uint32_t s = side[t];
                if (s < 2 && std::isfinite(bd[t]) && bd[t] > far[s]) far[s] = bd[t], centre[s] = t;
            }
            seeds[0] = centre[0];
            seeds[1] = centre[1];
            if (seeds[0] == seeds[1]) break;
        }
        double part_area[2] = {0.0, 0.0};
        double seam = 0.0;
        bool reached = true;
        for (std::uint32_t t : tris) {
            if (owner[t] > 1) {
                reached = false;
                continue;
            }
            part_area[owner[t]] += am.area[t];
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t nb = am.adj[3 * std::size_t(t) + std::size_t(k)];
                if (nb == atlas_none || chart_of[nb] != chart || owner[nb] == owner[t] || nb < t) continue;
                const glm::uvec3 tri = m.triangle(t);
                const double len = glm::length(atlas_pos(m, tri[(k + 1) % 3]) - atlas_pos(m, tri[k]));
                seam += len * (0.05 + (1.0 - 0.5 * (am.hidden[t] + am.hidden[nb])));
            }
        }
        const double small = std::min(part_area[0], part_area[1]);
        if (!(small >= 0.2 * chart_area) && reached) seam *= 4.0;  // lopsided: acceptable only as a last resort
        if (seam < best_cost) {
            best_cost = seam;
            best.assign(tris.size(), 0);
            for (std::size_t i = 0; i < tris.size(); ++i) best[i] = owner[tris[i]];
        }
    }
    if (best.empty()) return false;
    // Smooth the cut: a triangle with two or three neighbours across it
    // changes side (spikes of the Dijkstra fronts), then each side keeps only
    // its largest connected piece.
    {
        vector<std::uint32_t> idx = ctx.make_vector<std::uint32_t>(chart_of.size(), atlas_none);
        for (std::size_t i = 0; i < tris.size(); ++i) idx[tris[i]] = std::uint32_t(i);
        for (int pass = 0; pass < 12; ++pass) {
            bool changed = false;
            for (std::size_t i = 0; i < tris.size(); ++i) {
                double other = 0.0, same = 0.0;
                const glm::uvec3 tri = m.triangle(tris[i]);
                for (int k = 0; k < 3; ++k) {
                    const std::uint32_t nb = am.adj[3 * std::size_t(tris[i]) + std::size_t(k)];
                    if (nb == atlas_none || idx[nb] == atlas_none) continue;
                    const double len = glm::length(atlas_pos(m, tri[(k + 1) % 3]) - atlas_pos(m, tri[k]));
                    (best[idx[nb]] == best[i] ? same : other) += len;
                }
                if (other > same) {  // changing side shortens the cut
                    best[i] = 1 - best[i];
                    changed = true;
                }
            }
            if (!changed) break;
        }
        vector<std::uint32_t> comp = ctx.make_vector<std::uint32_t>(tris.size(), atlas_none);
        vector<std::uint32_t> comp_size = ctx.make_vector<std::uint32_t>();
        vector<std::uint32_t> stack = ctx.make_vector<std::uint32_t>();
        for (std::size_t s = 0; s < tris.size(); ++s) {
            if (comp[s] != atlas_none) continue;
            const std::uint32_t id = std::uint32_t(comp_size.size());
            comp_size.push_back(0);
            comp[s] = id;
            stack.push_back(std::uint32_t(s));
            while (!stack.empty()) {
                const std::uint32_t i = stack.back();
                stack.pop_back();
                ++comp_size[id];
                for (int k = 0; k < 3; ++k) {
                    const std::uint32_t nb = am.adj[3 * std::size_t(tris[i]) + std::size_t(k)];
                    if (nb == atlas_none || idx[nb] == atlas_none || comp[idx[nb]] != atlas_none || best[idx[nb]] != best[i])
                        continue;
                    comp[idx[nb]] = id;
                    stack.push_back(idx[nb]);
                }
            }
        }
        std::uint32_t biggest[2] = {atlas_none, atlas_none};
        for (std::size_t i = 0; i < tris.size(); ++i) {
            std::uint32_t& b = biggest[best[i] & 1];
            if (b == atlas_none || comp_size[comp[i]] > comp_size[b]) b = comp[i];
        }
        for (std::size_t i = 0; i < tris.size(); ++i)
            if (comp[i] != biggest[best[i] & 1]) best[i] = 1 - best[i];
    }
    std::size_t moved = 0;
    for (std::size_t i = 0; i < tris.size(); ++i)
        if (best[i] != 0) {
            chart_of[tris[i]] = fresh;
            ++moved;
        }
    return moved > 0 && moved < tris.size();
}

// Jacobi-preconditioned conjugate gradients on a symmetric positive
// (semi)definite operator; `fixed` entries keep their value.
template <class Apply>
std::size_t atlas_cg(vector<double>& x, const vector<double>& b, const vector<double>& diag,
                     const vector<std::uint8_t>& fixed, Apply&& apply, int max_iter, double tol, const context& ctx) {
    const std::size_t n = x.size();
    vector<double> r = ctx.make_vector<double>(n, 0.0), z = ctx.make_vector<double>(n, 0.0),
                   p = ctx.make_vector<double>(n, 0.0), q = ctx.make_vector<double>(n, 0.0);
    apply(q, x);
    double bn = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        r[i] = fixed[i] ? 0.0 : b[i] - q[i];
        bn += fixed[i] ? 0.0 : b[i] * b[i];
    }
    bn = std::sqrt(bn);
    if (!(bn > 0.0)) bn = 1.0;
    double rz = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        z[i] = fixed[i] || !(diag[i] > 0.0) ? 0.0 : r[i] / diag[i];
        p[i] = z[i];
        rz += r[i] * z[i];
    }
    std::size_t it = 0;
    for (; it < std::size_t(max_iter); ++it) {
        double rn = 0.0;
        for (std::size_t i = 0; i < n; ++i) rn += r[i] * r[i];
        if (std::sqrt(rn) <= tol * bn) break;
        apply(q, p);
        double pq = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            if (fixed[i]) q[i] = 0.0;
            pq += p[i] * q[i];
        }
        if (!(pq > 0.0)) break;
        const double alpha = rz / pq;
        double rz2 = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            x[i] += alpha * p[i];
            r[i] -= alpha * q[i];
            z[i] = fixed[i] || !(diag[i] > 0.0) ? 0.0 : r[i] / diag[i];
            rz2 += r[i] * z[i];
        }
        const double beta = rz2 / rz;
        rz = rz2;
        for (std::size_t i = 0; i < n; ++i) p[i] = z[i] + beta * p[i];
    }
    return it;
}

// One chart's local mesh and its flattening.
struct atlas_chart {
    vector<std::uint32_t> tris;       // mesh triangles
    vector<std::uint32_t> verts;      // welded vertex per local vertex
    vector<std::uint32_t> corner;     // 3 local vertices per chart triangle
    vector<glm::dvec2> uv;            // per local vertex
    double area_spread = 1.0, max_stretch = 1.0;
    std::uint32_t folded = 0;
    bool disk = true;
    explicit atlas_chart(const context& ctx)
        : tris(ctx.allocator_for<std::uint32_t>()), verts(ctx.allocator_for<std::uint32_t>()),
          corner(ctx.allocator_for<std::uint32_t>()), uv(ctx.allocator_for<glm::dvec2>()) {}
};

// Local 2D coordinates of a triangle in its own plane (z0 = origin, z1 on +x).
inline void atlas_local(glm::dvec2 z[3], const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    const glm::dvec3 e1 = b - a, e2 = c - a;
    const double l1 = glm::length(e1);
    const glm::dvec3 x = l1 > 0 ? e1 / l1 : glm::dvec3(1, 0, 0);
    glm::dvec3 n = glm::cross(e1, e2);
    const double ln = glm::length(n);
    n = ln > 0 ? n / ln : glm::dvec3(0, 0, 1);
    const glm::dvec3 y = glm::cross(n, x);
    z[0] = glm::dvec2(0.0);
    z[1] = glm::dvec2(l1, 0.0);
    z[2] = glm::dvec2(glm::dot(e2, x), glm::dot(e2, y));
}

// Gather the chart's local mesh; `local` is a V-sized scratch of atlas_none.
inline void atlas_gather(atlas_chart& c, const mesh_view& m, const vector<std::uint32_t>& chart_of, std::uint32_t chart,
                         vector<std::uint32_t>& local) {
    c.tris.clear();
    c.verts.clear();
    c.corner.clear();
    for (std::uint32_t t = 0; t < chart_of.size(); ++t) {
        if (chart_of[t] != chart) continue;
        c.tris.push_back(t);
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = m.indices[3 * std::size_t(t) + std::size_t(k)];
            if (local[v] == atlas_none) {
                local[v] = std::uint32_t(c.verts.size());
                c.verts.push_back(v);
            }
            c.corner.push_back(local[v]);
        }
    }
    for (std::uint32_t v : c.verts) local[v] = atlas_none;
}

// Euler characteristic and boundary loops of the chart: is it a disk with holes?
inline bool atlas_is_disk(const atlas_chart& c, const context& ctx) {
    struct e {
        std::uint32_t a, b;
        bool operator<(const e& o) const noexcept { return a != o.a ? a < o.a : b < o.b; }
        bool operator==(const e& o) const noexcept { return a == o.a && b == o.b; }
    };
    vector<e> edges = ctx.make_vector<e>();
    for (std::size_t t = 0; t < c.corner.size(); t += 3)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = c.corner[t + std::size_t(k)], b = c.corner[t + std::size_t((k + 1) % 3)];
            edges.push_back({std::min(a, b), std::max(a, b)});
        }
    std::sort(edges.begin(), edges.end());
    std::size_t unique = 0, boundary_edges = 0;
    vector<std::uint32_t> parent = ctx.make_vector<std::uint32_t>(c.verts.size(), 0u);
    for (std::uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
    auto find = [&](std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    vector<std::uint8_t> on_boundary = ctx.make_vector<std::uint8_t>(c.verts.size(), 0);
    for (std::size_t i = 0; i < edges.size();) {
        std::size_t j = i;
        while (j < edges.size() && edges[j] == edges[i]) ++j;
        ++unique;
        if (j - i == 1) {
            ++boundary_edges;
            on_boundary[edges[i].a] = on_boundary[edges[i].b] = 1;
            parent[find(edges[i].a)] = find(edges[i].b);
        }
        i = j;
    }
    if (boundary_edges == 0) return false;
    std::size_t loops = 0;
    for (std::uint32_t v = 0; v < c.verts.size(); ++v)
        if (on_boundary[v] && find(v) == v) ++loops;
    const std::ptrdiff_t chi = std::ptrdiff_t(c.verts.size()) - std::ptrdiff_t(unique) + std::ptrdiff_t(c.corner.size() / 3);
    return chi + std::ptrdiff_t(loops) == 2;  // genus 0
}

// Least squares conformal map, then ARAP iterations. Returns solver iterations.
inline std::size_t atlas_flatten(atlas_chart& c, const mesh_view& m, const uv_atlas_options& o, const context& ctx) {
    const std::size_t n = c.verts.size(), f = c.corner.size() / 3;
    c.uv.assign(n, glm::dvec2(0.0));
    if (n < 3 || f == 0) return 0;
    // Initial guess: projection onto the plane of the area-weighted normal.
    glm::dvec3 nsum(0.0), centre(0.0);
    for (std::size_t t = 0; t < f; ++t) {
        const glm::dvec3 a = atlas_pos(m, c.verts[c.corner[3 * t]]), b = atlas_pos(m, c.verts[c.corner[3 * t + 1]]),
                         cc = atlas_pos(m, c.verts[c.corner[3 * t + 2]]);
        nsum += glm::cross(b - a, cc - a);
    }
    for (std::uint32_t v : c.verts) centre += atlas_pos(m, v);
    centre /= double(n);
    glm::dvec3 nn = glm::length(nsum) > 1e-30 ? glm::normalize(nsum) : glm::dvec3(0, 0, 1);
    const glm::dvec3 hint = std::fabs(nn.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    const glm::dvec3 ax = glm::normalize(glm::cross(hint, nn)), ay = glm::cross(nn, ax);
    for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec3 d = atlas_pos(m, c.verts[i]) - centre;
        c.uv[i] = glm::dvec2(glm::dot(d, ax), glm::dot(d, ay));
    }
    // Per-triangle local frames.
    vector<glm::dvec2> z = ctx.make_vector<glm::dvec2>(3 * f);
    vector<double> tarea = ctx.make_vector<double>(f, 0.0);
    double total_area = 0.0;
    for (std::size_t t = 0; t < f; ++t) {
        atlas_local(&z[3 * t], atlas_pos(m, c.verts[c.corner[3 * t]]), atlas_pos(m, c.verts[c.corner[3 * t + 1]]),
                    atlas_pos(m, c.verts[c.corner[3 * t + 2]]));
        tarea[t] = 0.5 * std::fabs(z[3 * t + 1].x * z[3 * t + 2].y);
        total_area += tarea[t];
    }
    const double min_area = 1e-14 * std::max(total_area, 1e-300);
    // Vertex adjacency (CSR, self included, sorted) for the sparse systems.
    vector<std::uint32_t> start = ctx.make_vector<std::uint32_t>(n + 1, 0u), nbr = ctx.make_vector<std::uint32_t>();
    {
        struct pr {
            std::uint32_t a, b;
            bool operator<(const pr& o) const noexcept { return a != o.a ? a < o.a : b < o.b; }
            bool operator==(const pr& o) const noexcept { return a == o.a && b == o.b; }
        };
        vector<pr> ps = ctx.make_vector<pr>();
        ps.reserve(9 * f + n);
        for (std::uint32_t i = 0; i < n; ++i) ps.push_back({i, i});
        for (std::size_t t = 0; t < f; ++t)
            for (int j = 0; j < 3; ++j)
                for (int k = 0; k < 3; ++k) ps.push_back({c.corner[3 * t + std::size_t(j)], c.corner[3 * t + std::size_t(k)]});
        std::sort(ps.begin(), ps.end());
        ps.erase(std::unique(ps.begin(), ps.end()), ps.end());
        nbr.resize(ps.size());
        for (std::size_t i = 0; i < ps.size(); ++i) {
            nbr[i] = ps[i].b;
            ++start[ps[i].a + 1];
        }
        for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
    }
    auto slot = [&](std::uint32_t a, std::uint32_t b) {
        const std::uint32_t* lo = nbr.data() + start[a];
        const std::uint32_t* hi = nbr.data() + start[a + 1];
        return std::size_t(std::lower_bound(lo, hi, b) - nbr.data());
    };
    std::size_t iterations = 0;
    // ---- LSCM: blocks [[cc, d], [-d, cc]] per vertex pair on unknowns (u, v).
    {
        vector<double> bc = ctx.make_vector<double>(nbr.size(), 0.0), bd = ctx.make_vector<double>(nbr.size(), 0.0);
        for (std::size_t t = 0; t < f; ++t) {
            if (!(tarea[t] > min_area)) continue;
            const glm::dvec2* zt = &z[3 * t];
            const glm::dvec2 w[3] = {zt[2] - zt[1], zt[0] - zt[2], zt[1] - zt[0]};
            const double inv = 1.0 / tarea[t];
            for (int j = 0; j < 3; ++j)
                for (int k = 0; k < 3; ++k) {
                    const std::size_t s = slot(c.corner[3 * t + std::size_t(j)], c.corner[3 * t + std::size_t(k)]);
                    bc[s] += (w[j].x * w[k].x + w[j].y * w[k].y) * inv;
                    bd[s] += (w[j].y * w[k].x - w[j].x * w[k].y) * inv;
                }
        }
        // Pins: the two vertices farthest apart along the guess's longer axis.
        std::uint32_t p0 = 0, p1 = 0;
        {
            glm::dvec2 lo(1e300), hi(-1e300);
            for (const glm::dvec2& q : c.uv) lo = glm::min(lo, q), hi = glm::max(hi, q);
            const int axis = (hi.x - lo.x) >= (hi.y - lo.y) ? 0 : 1;
            for (std::uint32_t i = 0; i < n; ++i) {
                if (c.uv[i][axis] < c.uv[p0][axis]) p0 = i;
                if (c.uv[i][axis] > c.uv[p1][axis]) p1 = i;
            }
        }
        vector<double> x = ctx.make_vector<double>(2 * n), b = ctx.make_vector<double>(2 * n, 0.0),
                       diag = ctx.make_vector<double>(2 * n, 0.0);
        vector<std::uint8_t> fixed = ctx.make_vector<std::uint8_t>(2 * n, 0);
        for (std::size_t i = 0; i < n; ++i) {
            x[2 * i] = c.uv[i].x;
            x[2 * i + 1] = c.uv[i].y;
            const double dd = bc[slot(std::uint32_t(i), std::uint32_t(i))];
            diag[2 * i] = diag[2 * i + 1] = dd;
        }
        fixed[2 * p0] = fixed[2 * p0 + 1] = fixed[2 * p1] = fixed[2 * p1 + 1] = 1;
        auto apply = [&](vector<double>& out, const vector<double>& in) {
            for (std::size_t i = 0; i < n; ++i) {
                double su = 0.0, sv = 0.0;
                for (std::uint32_t s = start[i]; s < start[i + 1]; ++s) {
                    const std::uint32_t j = nbr[s];
                    su += bc[s] * in[2 * j] + bd[s] * in[2 * j + 1];
                    sv += -bd[s] * in[2 * j] + bc[s] * in[2 * j + 1];
                }
                out[2 * i] = su;
                out[2 * i + 1] = sv;
            }
        };
        iterations += atlas_cg(x, b, diag, fixed, apply, o.max_solver_iterations, 1e-5, ctx);
        bool finite = true;
        for (double v : x) finite = finite && std::isfinite(v);
        if (finite)
            for (std::size_t i = 0; i < n; ++i) c.uv[i] = glm::dvec2(x[2 * i], x[2 * i + 1]);
    }
    // Orientation and scale: counter-clockwise and the chart's surface area.
    auto signed_area = [&](std::size_t t) {
        const glm::dvec2 a = c.uv[c.corner[3 * t]], b = c.uv[c.corner[3 * t + 1]], cc = c.uv[c.corner[3 * t + 2]];
        return 0.5 * ((b.x - a.x) * (cc.y - a.y) - (b.y - a.y) * (cc.x - a.x));
    };
    {
        double s = 0.0;
        for (std::size_t t = 0; t < f; ++t) s += signed_area(t);
        if (s < 0.0)
            for (glm::dvec2& q : c.uv) q.x = -q.x;
        const double k = std::fabs(s) > 0.0 ? std::sqrt(total_area / std::fabs(s)) : 1.0;
        for (glm::dvec2& q : c.uv) q *= k;
    }
    // ---- ARAP: cotangent Laplacian, one pinned vertex.
    if (o.arap_iterations > 0) {
        vector<double> lw = ctx.make_vector<double>(nbr.size(), 0.0);
        vector<double> cot = ctx.make_vector<double>(3 * f, 0.0);  // cot of the angle opposite edge (k, k+1)
        for (std::size_t t = 0; t < f; ++t) {
            if (!(tarea[t] > min_area)) continue;
            for (int k = 0; k < 3; ++k) {
                const glm::dvec2 p = z[3 * t + std::size_t((k + 2) % 3)], a = z[3 * t + std::size_t(k)],
                                 bb = z[3 * t + std::size_t((k + 1) % 3)];
                const glm::dvec2 u = a - p, v = bb - p;
                const double cr = std::fabs(u.x * v.y - u.y * v.x);
                double ct = cr > 0.0 ? (u.x * v.x + u.y * v.y) / cr : 0.0;
                ct = std::max(-50.0, std::min(50.0, ct));
                cot[3 * t + std::size_t(k)] = ct;
                const std::uint32_t i = c.corner[3 * t + std::size_t(k)], j = c.corner[3 * t + std::size_t((k + 1) % 3)];
                lw[slot(i, j)] -= 0.5 * ct;
                lw[slot(j, i)] -= 0.5 * ct;
                lw[slot(i, i)] += 0.5 * ct;
                lw[slot(j, j)] += 0.5 * ct;
            }
        }
        vector<double> diag = ctx.make_vector<double>(2 * n, 0.0);
        for (std::size_t i = 0; i < n; ++i) diag[2 * i] = diag[2 * i + 1] = lw[slot(std::uint32_t(i), std::uint32_t(i))];
        vector<std::uint8_t> fixed = ctx.make_vector<std::uint8_t>(2 * n, 0);
        fixed[0] = fixed[1] = 1;
        auto apply = [&](vector<double>& out, const vector<double>& in) {
            for (std::size_t i = 0; i < n; ++i) {
                double su = 0.0, sv = 0.0;
                for (std::uint32_t s = start[i]; s < start[i + 1]; ++s) {
                    su += lw[s] * in[2 * nbr[s]];
                    sv += lw[s] * in[2 * nbr[s] + 1];
                }
                out[2 * i] = su;
                out[2 * i + 1] = sv;
            }
        };
        vector<double> x = ctx.make_vector<double>(2 * n), b = ctx.make_vector<double>(2 * n, 0.0);
        vector<glm::dvec2> keep = c.uv;
        auto folds = [&]() {
            std::size_t k = 0;
            for (std::size_t t = 0; t < f; ++t) k += tarea[t] > min_area && signed_area(t) <= 0.0;
            return k;
        };
        const std::size_t folds_before = folds();
        for (int iter = 0; iter < o.arap_iterations; ++iter) {
            std::fill(b.begin(), b.end(), 0.0);
            for (std::size_t t = 0; t < f; ++t) {
                if (!(tarea[t] > min_area)) continue;
                // Local step: the rotation closest to the cotangent-weighted edge covariance.
                double s00 = 0, s01 = 0, s10 = 0, s11 = 0;
                for (int k = 0; k < 3; ++k) {
                    const std::uint32_t i = c.corner[3 * t + std::size_t(k)], j = c.corner[3 * t + std::size_t((k + 1) % 3)];
                    const glm::dvec2 du = c.uv[i] - c.uv[j];
                    const glm::dvec2 dx = z[3 * t + std::size_t(k)] - z[3 * t + std::size_t((k + 1) % 3)];
                    const double w = cot[3 * t + std::size_t(k)];
                    s00 += w * du.x * dx.x, s01 += w * du.x * dx.y, s10 += w * du.y * dx.x, s11 += w * du.y * dx.y;
                }
                const double ang = std::atan2(s10 - s01, s00 + s11);
                const double cs = std::cos(ang), sn = std::sin(ang);
                for (int k = 0; k < 3; ++k) {
                    const std::uint32_t i = c.corner[3 * t + std::size_t(k)], j = c.corner[3 * t + std::size_t((k + 1) % 3)];
                    const glm::dvec2 dx = z[3 * t + std::size_t(k)] - z[3 * t + std::size_t((k + 1) % 3)];
                    const glm::dvec2 r(cs * dx.x - sn * dx.y, sn * dx.x + cs * dx.y);
                    const double w = 0.5 * cot[3 * t + std::size_t(k)];
                    b[2 * i] += w * r.x, b[2 * i + 1] += w * r.y;
                    b[2 * j] -= w * r.x, b[2 * j + 1] -= w * r.y;
                }
            }
            for (std::size_t i = 0; i < n; ++i) x[2 * i] = c.uv[i].x, x[2 * i + 1] = c.uv[i].y;
            iterations += atlas_cg(x, b, diag, fixed, apply, o.max_solver_iterations / 10 + 1, 1e-4, ctx);
            bool finite = true;
            for (double v : x) finite = finite && std::isfinite(v);
            if (!finite) break;
            for (std::size_t i = 0; i < n; ++i) c.uv[i] = glm::dvec2(x[2 * i], x[2 * i + 1]);
        }
        if (folds() > folds_before) c.uv = keep;  // ARAP folded what the conformal map did not: keep the latter
    }
    // Distortion: area scale relative to the chart, anisotropy, folds.
    {
        double uv_total = 0.0;
        for (std::size_t t = 0; t < f; ++t) uv_total += std::fabs(signed_area(t));
        const double norm = uv_total > 0.0 ? total_area / uv_total : 1.0;
        vector<double> ratio = ctx.make_vector<double>();
        c.folded = 0;
        c.max_stretch = 1.0;
        for (std::size_t t = 0; t < f; ++t) {
            if (!(tarea[t] > min_area)) continue;
            const double sa = signed_area(t);
            if (sa <= 0.0) ++c.folded;
            ratio.push_back(std::fabs(sa) * norm / tarea[t]);
            // Singular values of the 2x2 Jacobian from the local frame to UV.
            const glm::dvec2* zt = &z[3 * t];
            const glm::dvec2 q0 = c.uv[c.corner[3 * t]], q1 = c.uv[c.corner[3 * t + 1]], q2 = c.uv[c.corner[3 * t + 2]];
            const double x1 = zt[1].x, x2 = zt[2].x, y2 = zt[2].y;
            const glm::dvec2 du1 = q1 - q0, du2 = q2 - q0;
            const glm::dvec2 jx = du1 / x1, jy = (du2 - jx * x2) / y2;
            const double e = 0.5 * (glm::dot(jx, jx) + glm::dot(jy, jy));
            const double d = std::fabs(jx.x * jy.y - jx.y * jy.x);
            const double disc = std::sqrt(std::max(0.0, e * e - d * d));
            const double s1 = std::sqrt(e + disc), s2 = std::sqrt(std::max(0.0, e - disc));
            if (s2 > 0.0 && std::isfinite(s1 / s2)) c.max_stretch = std::max(c.max_stretch, s1 / s2);
        }
        std::sort(ratio.begin(), ratio.end());
        if (!ratio.empty()) {
            const double lo = ratio[std::size_t(0.05 * double(ratio.size() - 1) + 0.5)];
            const double hi = ratio[std::size_t(0.95 * double(ratio.size() - 1) + 0.5)];
            c.area_spread = lo > 0.0 ? hi / lo : std::numeric_limits<double>::infinity();
        }
    }
    return iterations;
}

// A chart's texel mask at a given scale and quarter turn: per row, the span
// of texels its triangles touch (raw) and that span grown by the padding.
struct atlas_mask {
    std::uint32_t w = 0, h = 0;
    vector<std::int32_t> raw_lo, raw_hi;    // per row; lo > hi: empty
    vector<std::int32_t> grow_lo, grow_hi;  // per row, padding included
    vector<std::uint32_t> rows;             // non-empty grown rows, widest first
    explicit atlas_mask(const context& ctx)
        : raw_lo(ctx.allocator_for<std::int32_t>()), raw_hi(ctx.allocator_for<std::int32_t>()),
          grow_lo(ctx.allocator_for<std::int32_t>()), grow_hi(ctx.allocator_for<std::int32_t>()),
          rows(ctx.allocator_for<std::uint32_t>()) {}
};

// Sixteen orientations: eight turns by 45 degrees, each also mirrored (a
// mirrored chart is as good a texture domain; tangent frames follow the UVs).
constexpr int atlas_turns = 16;
inline glm::dvec2 atlas_turn(const glm::dvec2& p, int turn) {
    const double a = double(turn & 7) * 0.78539816339744830962;
    const double cs = std::cos(a), sn = std::sin(a);
    const double x = turn >= 8 ? -p.x : p.x;
    return glm::dvec2(cs * x - sn * p.y, sn * x + cs * p.y);
}

// Texel coordinates of the chart's vertices for a scale and turn, with the
// bounding box's corner at (pad + 1, pad + 1).
inline void atlas_place_local(vector<glm::dvec2>& out, const atlas_chart& c, double scale, int quarter,
                              std::uint32_t pad) {
    out.resize(c.uv.size());
    glm::dvec2 lo(1e300);
    for (std::size_t i = 0; i < c.uv.size(); ++i) {
        out[i] = atlas_turn(c.uv[i], quarter) * scale;
        lo = glm::min(lo, out[i]);
    }
    for (glm::dvec2& q : out) q = q - lo + glm::dvec2(double(pad) + 1.0);
}

inline bool atlas_rasterize_mask(atlas_mask& mk, const atlas_chart& c, const vector<glm::dvec2>& q, std::uint32_t pad,
                                 std::uint32_t limit) {
    glm::dvec2 hi(0.0);
    for (const glm::dvec2& p : q) hi = glm::max(hi, p);
    const double wd = std::ceil(hi.x) + double(pad) + 2.0, hd = std::ceil(hi.y) + double(pad) + 2.0;
    if (!(wd <= double(limit)) || !(hd <= double(limit))) return false;
    mk.w = std::uint32_t(wd);
    mk.h = std::uint32_t(hd);
    mk.raw_lo.assign(mk.h, std::numeric_limits<std::int32_t>::max());
    mk.raw_hi.assign(mk.h, -1);
    // Conservative: every texel square a triangle touches.
    for (std::size_t t = 0; t < c.corner.size(); t += 3) {
        const glm::dvec2 a = q[c.corner[t]], b = q[c.corner[t + 1]], d = q[c.corner[t + 2]];
        const double area = (b.x - a.x) * (d.y - a.y) - (b.y - a.y) * (d.x - a.x);
        const int x0 = std::max(0, int(std::floor(std::min({a.x, b.x, d.x}))));
        const int x1 = std::min(int(mk.w) - 1, int(std::floor(std::max({a.x, b.x, d.x}))));
        const int y0 = std::max(0, int(std::floor(std::min({a.y, b.y, d.y}))));
        const int y1 = std::min(int(mk.h) - 1, int(std::floor(std::max({a.y, b.y, d.y}))));
        const glm::dvec2 e[3] = {b - a, d - b, a - d};
        const glm::dvec2 o[3] = {a, b, d};
        const double sgn = area >= 0.0 ? 1.0 : -1.0;
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                if (x >= mk.raw_lo[std::size_t(y)] && x <= mk.raw_hi[std::size_t(y)]) continue;
                bool outside = false;
                for (int k = 0; k < 3 && !outside; ++k) {
                    const glm::dvec2 nrm(e[k].y * sgn, -e[k].x * sgn);  // outward normal (scaled)
                    const double reach = 0.5 * (std::fabs(nrm.x) + std::fabs(nrm.y));
                    const glm::dvec2 ctr(double(x) + 0.5 - o[k].x, double(y) + 0.5 - o[k].y);
                    if (glm::dot(ctr, nrm) > reach + 1e-9) outside = true;
                }
                if (outside) continue;
                mk.raw_lo[std::size_t(y)] = std::min(mk.raw_lo[std::size_t(y)], std::int32_t(x));
                mk.raw_hi[std::size_t(y)] = std::max(mk.raw_hi[std::size_t(y)], std::int32_t(x));
            }
    }
    mk.grow_lo.assign(mk.h, std::numeric_limits<std::int32_t>::max());
    mk.grow_hi.assign(mk.h, -1);
    mk.rows.clear();
    for (std::uint32_t y = 0; y < mk.h; ++y) {
        const std::uint32_t ya = y >= pad ? y - pad : 0, yb = std::min(mk.h - 1, y + pad);
        std::int32_t lo = std::numeric_limits<std::int32_t>::max(), hi2 = -1;
        for (std::uint32_t k = ya; k <= yb; ++k)
            if (mk.raw_hi[k] >= 0) lo = std::min(lo, mk.raw_lo[k]), hi2 = std::max(hi2, mk.raw_hi[k]);
        if (hi2 < 0) continue;
        mk.grow_lo[y] = std::max(0, lo - std::int32_t(pad));
        mk.grow_hi[y] = std::min(std::int32_t(mk.w) - 1, hi2 + std::int32_t(pad));
        mk.rows.push_back(y);
    }
    // Widest first, ties by row (std::stable_sort would take a buffer from the global heap).
    std::sort(mk.rows.begin(), mk.rows.end(), [&](std::uint32_t a, std::uint32_t b) {
        const std::int32_t wa = mk.grow_hi[a] - mk.grow_lo[a], wb = mk.grow_hi[b] - mk.grow_lo[b];
        return wa != wb ? wa > wb : a < b;
    });
    return !mk.rows.empty();
}

struct atlas_placement {
    std::uint32_t x = 0, y = 0;
    int quarter = 0;
    std::uint32_t w = 0, h = 0;
    double grow = 1.0;  // the chart's own scale factor on top of the common one
};

// Bottom-left fill of all charts at `scale` into a size x size grid: each
// chart goes to the first row (then column) where its grown mask meets no
// texel of the charts placed before, in the quarter turn that ends lowest.
// `run[y][x]` counts the free texels from x to the right and `busy[y][x]`
// the occupied ones, so a row that does not fit skips the occupied span
// after its free run in one step. False when a chart finds no place.
inline bool atlas_pack_at(vector<atlas_placement>& place, const vector<atlas_chart>& charts,
                          const vector<std::uint32_t>& order, double scale, std::uint32_t size, std::uint32_t pad,
                          const context& ctx) {
    vector<std::int32_t> run = ctx.make_vector<std::int32_t>(std::size_t(size) * size, 0);
    vector<std::int32_t> busy = ctx.make_vector<std::int32_t>(std::size_t(size) * size, 0);
    vector<std::uint8_t> occ = ctx.make_vector<std::uint8_t>(std::size_t(size) * size, 0);
    for (std::uint32_t y = 0; y < size; ++y)
        for (std::uint32_t x = 0; x < size; ++x) run[std::size_t(y) * size + x] = std::int32_t(size - x);
    place.assign(charts.size(), atlas_placement{});
    atlas_mask mk(ctx);
    vector<glm::dvec2> q = ctx.make_vector<glm::dvec2>();
    for (std::uint32_t ci : order) {
        const atlas_chart& c = charts[ci];
        bool found = false;
        atlas_placement best;
        std::int64_t best_bottom = std::numeric_limits<std::int64_t>::max();
        for (int quarter = 0; quarter < atlas_turns; ++quarter) {
            atlas_place_local(q, c, scale, quarter, pad);
            if (!atlas_rasterize_mask(mk, c, q, pad, size)) continue;
            bool hit = false;
            for (std::uint32_t y = 0; !hit && y + mk.h <= size; ++y) {
                if (std::int64_t(y) + std::int64_t(mk.h) >= best_bottom) break;
                for (std::uint32_t x = 0; x + mk.w <= size; ++x) {
                    bool ok = true;
                    for (std::uint32_t r : mk.rows) {
                        const std::int32_t need = mk.grow_hi[r] - mk.grow_lo[r] + 1;
                        const std::uint32_t at = x + std::uint32_t(mk.grow_lo[r]);
                        const std::size_t row = std::size_t(y + r) * size;
                        const std::int32_t have = run[row + at];
                        if (have < need) {
                            // The run ends at an occupied span (or the row's end): no start
                            // that puts this row's span on it fits.
                            const std::uint32_t end = at + std::uint32_t(have);
                            x += std::uint32_t(have) + (end < size ? std::uint32_t(busy[row + end]) - 1u : 0u);
                            ok = false;
                            break;
                        }
                    }
                    if (!ok) continue;
                    hit = true;
                    best_bottom = std::int64_t(y) + std::int64_t(mk.h);
                    best.x = x, best.y = y, best.quarter = quarter, best.w = mk.w, best.h = mk.h;
                    found = true;
                    break;
                }
            }
        }
        if (!found) return false;
        atlas_place_local(q, c, scale, best.quarter, pad);
        if (!atlas_rasterize_mask(mk, c, q, pad, size)) return false;
        for (std::uint32_t r = 0; r < mk.h; ++r) {
            if (mk.raw_hi[r] < 0) continue;
            const std::size_t row = std::size_t(best.y + r) * size;
            for (std::int32_t x = mk.raw_lo[r]; x <= mk.raw_hi[r]; ++x) occ[row + best.x + std::uint32_t(x)] = 1;
            std::int32_t n = 0, b = 0;
            for (std::uint32_t x = size; x-- > 0;) {
                n = occ[row + x] ? 0 : n + 1;
                b = occ[row + x] ? b + 1 : 0;
                run[row + x] = n;
                busy[row + x] = b;
            }
        }
        place[ci] = best;
    }
    return true;
}

// Fill the room left around packed charts: each chart in turn is scaled up
// about its centre by the largest factor in (1, max_grow] at which its grown
// mask still meets no other chart (density stays within max_grow^2).
inline void atlas_grow(vector<atlas_placement>& place, const vector<atlas_chart>& charts, double scale,
                       std::uint32_t size, std::uint32_t pad, double max_grow, const context& ctx) {
    vector<std::int32_t> owner = ctx.make_vector<std::int32_t>(std::size_t(size) * size, -1);
    atlas_mask mk(ctx);
    vector<glm::dvec2> q = ctx.make_vector<glm::dvec2>();
    auto paint = [&](std::uint32_t ci, std::int32_t value) {
        const atlas_placement& pl = place[ci];
        atlas_place_local(q, charts[ci], scale * pl.grow, pl.quarter, pad);
        if (!atlas_rasterize_mask(mk, charts[ci], q, pad, size)) return;
        for (std::uint32_t r = 0; r < mk.h; ++r)
            if (mk.raw_hi[r] >= 0)
                for (std::int32_t x = mk.raw_lo[r]; x <= mk.raw_hi[r]; ++x)
                    owner[std::size_t(pl.y + r) * size + pl.x + std::uint32_t(x)] = value;
    };
    for (std::uint32_t ci = 0; ci < charts.size(); ++ci) paint(ci, std::int32_t(ci));
    const int steps = 6;
    for (std::uint32_t ci = 0; ci < charts.size(); ++ci) {
        paint(ci, -1);
        atlas_placement& pl = place[ci];
        for (int k = steps; k >= 1; --k) {
            const double f = 1.0 + (max_grow - 1.0) * double(k) / double(steps);
            atlas_place_local(q, charts[ci], scale * f, pl.quarter, pad);
            if (!atlas_rasterize_mask(mk, charts[ci], q, pad, size)) continue;
            // Anchored at a corner, an edge's middle or the centre of where it was.
            const std::int64_t gx = std::int64_t(mk.w) - std::int64_t(pl.w), gy = std::int64_t(mk.h) - std::int64_t(pl.h);
            bool placed = false;
            for (int anchor = 0; anchor < 9 && !placed; ++anchor) {
                const std::int64_t x0 = std::int64_t(pl.x) - (gx * std::int64_t((anchor + 1) % 3)) / 2;
                const std::int64_t y0 = std::int64_t(pl.y) - (gy * std::int64_t(((anchor / 3) + 1) % 3)) / 2;
                if (x0 < 0 || y0 < 0 || x0 + mk.w > size || y0 + mk.h > size) continue;
                bool ok = true;
                for (std::uint32_t r = 0; r < mk.h && ok; ++r) {
                    if (mk.grow_hi[r] < 0) continue;
                    const std::size_t row = std::size_t(y0 + r) * size + std::size_t(x0);
                    for (std::int32_t x = mk.grow_lo[r]; x <= mk.grow_hi[r] && ok; ++x) ok = owner[row + std::size_t(x)] < 0;
                }
                if (!ok) continue;
                pl.x = std::uint32_t(x0), pl.y = std::uint32_t(y0), pl.w = mk.w, pl.h = mk.h, pl.grow = f;
                placed = true;
            }
            if (placed) break;
        }
        paint(ci, std::int32_t(ci));
    }
}

// Turn a chart to its smallest bounding box (angles in 1 degree steps over 90).
inline void atlas_min_box(atlas_chart& c) {
    if (c.uv.size() < 3) return;
    double best = std::numeric_limits<double>::infinity(), best_a = 0.0;
    for (int s = 0; s < 90; ++s) {
        const double a = double(s) * 3.14159265358979323846 / 180.0, cs = std::cos(a), sn = std::sin(a);
        glm::dvec2 lo(1e300), hi(-1e300);
        for (const glm::dvec2& p : c.uv) {
            const glm::dvec2 r(cs * p.x - sn * p.y, sn * p.x + cs * p.y);
            lo = glm::min(lo, r), hi = glm::max(hi, r);
        }
        const double area = (hi.x - lo.x) * (hi.y - lo.y);
        if (area < best) best = area, best_a = a;
    }
    const double cs = std::cos(best_a), sn = std::sin(best_a);
    glm::dvec2 lo(1e300), hi(-1e300);
    for (glm::dvec2& p : c.uv) {
        p = glm::dvec2(cs * p.x - sn * p.y, sn * p.x + cs * p.y);
        lo = glm::min(lo, p), hi = glm::max(hi, p);
    }
    if (hi.x - lo.x < hi.y - lo.y)  // tall charts lie down: the skyline fills rows
        for (glm::dvec2& p : c.uv) p = glm::dvec2(p.y, -p.x);
}

}  // namespace detail

/// Build the atlas of a welded mesh (positions and triangles; normals and
/// regions are copied when present; `regions` may name hidden regions).
inline result<uv_atlas> build_uv_atlas(const mesh& welded, const uv_atlas_options& o = {},
                                       const context& ctx = default_context()) {
    using clock = std::chrono::steady_clock;
    const clock::time_point t_start = clock::now();
    const mesh_view m = view_of(welded);
    PELT_TRY(validate(m));
    if (o.texture_size < 16 || o.texture_size > 8192)
        return status::error(errc::invalid_argument, "atlas texture size %u must be within 16..8192", o.texture_size);
    if (o.padding > 64 || o.padding * 4 >= o.texture_size)
        return status::error(errc::invalid_argument, "atlas padding %u must be at most 64 and under a quarter of the %u texture",
                             o.padding, o.texture_size);
    if (!(o.max_area_spread > 1.0f) || !std::isfinite(o.max_area_spread))
        return status::error(errc::invalid_argument, "max_area_spread %g must be a finite number above 1", double(o.max_area_spread));
    if (!(o.max_chart_grow >= 1.0f && o.max_chart_grow <= 2.0f))
        return status::error(errc::invalid_argument, "max_chart_grow %g must be within 1..2", double(o.max_chart_grow));
    if (!(o.hidden_cost >= 0.0f) || !std::isfinite(o.hidden_cost))
        return status::error(errc::invalid_argument, "hidden_cost %g must be finite and >= 0", double(o.hidden_cost));
    if (!std::isfinite(o.view_forward.x + o.view_forward.y + o.view_forward.z + o.view_up.x + o.view_up.y + o.view_up.z))
        return status::error(errc::invalid_argument, "the view directions must be finite");
    if (o.hidden_region_count > 0 && !o.hidden_regions)
        return status::error(errc::invalid_argument, "hidden_region_count is %zu but hidden_regions is null", o.hidden_region_count);
    if (o.max_charts < 1 || o.max_solver_iterations < 1 || o.arap_iterations < 0 || o.arap_iterations > 1000)
        return status::error(errc::invalid_argument, "max_charts and max_solver_iterations must be >= 1, arap_iterations 0..1000");
    if (welded.regions.size() && welded.regions.size() != welded.vertex_count())
        return status::error(errc::invalid_mesh, "mesh has %zu region labels for %zu vertices", welded.regions.size(),
                             welded.vertex_count());
    const std::size_t nv = m.vertex_count(), nf = m.triangle_count();
    if (nf >= (std::size_t(1) << 30)) return status::error(errc::out_of_memory, "%zu triangles are too many for the atlas", nf);

    uv_atlas out(ctx);
    uv_atlas_report& rep = out.report;
    detail::atlas_mesh am(ctx);
    am.m = &m;
    detail::atlas_adjacency(am.adj, m, ctx);
    am.centroid.resize(nf);
    am.area.resize(nf);
    double total_area = 0.0;
    for (std::size_t t = 0; t < nf; ++t) {
        const glm::uvec3 tri = m.triangle(t);
        const glm::dvec3 a = detail::atlas_pos(m, tri.x), b = detail::atlas_pos(m, tri.y), c = detail::atlas_pos(m, tri.z);
        am.centroid[t] = (a + b + c) / 3.0;
        am.area[t] = 0.5 * glm::length(glm::cross(b - a, c - a));
        total_area += am.area[t];
    }
    if (!(total_area > 0.0) || !std::isfinite(total_area))
        return status::error(errc::degenerate_input, "the mesh has no surface area to lay out");
    detail::atlas_visibility(am, welded.regions.empty() ? nullptr : welded.regions.data(), welded.regions.size(), o);

    // 1-3. Segment and flatten until every chart is good or cannot be cut.
    clock::time_point t0 = clock::now();
    vector<std::uint32_t> chart_of = ctx.make_vector<std::uint32_t>(nf, detail::atlas_none);
    std::uint32_t chart_count = 0;
    {
        vector<std::uint32_t> stack = ctx.make_vector<std::uint32_t>();
        for (std::uint32_t s = 0; s < nf; ++s) {
            if (chart_of[s] != detail::atlas_none) continue;
            chart_of[s] = chart_count;
            stack.push_back(s);
            while (!stack.empty()) {
                const std::uint32_t t = stack.back();
                stack.pop_back();
                for (int k = 0; k < 3; ++k) {
                    const std::uint32_t nb = am.adj[3 * std::size_t(t) + std::size_t(k)];
                    if (nb != detail::atlas_none && chart_of[nb] == detail::atlas_none) {
                        chart_of[nb] = chart_count;
                        stack.push_back(nb);
                    }
                }
            }
            ++chart_count;
        }
    }
    vector<detail::atlas_chart> charts = ctx.make_vector<detail::atlas_chart>();
    vector<std::uint8_t> done = ctx.make_vector<std::uint8_t>();
    vector<std::uint32_t> local = ctx.make_vector<std::uint32_t>(nv, detail::atlas_none);
    for (std::uint32_t c = 0; c < chart_count; ++c) {
        charts.emplace_back(ctx);
        done.push_back(0);
    }
    double flatten_seconds = 0.0;
    for (bool again = true; again;) {
        again = false;
        for (std::uint32_t c = 0; c < charts.size(); ++c) {
            if (done[c]) continue;
            detail::atlas_chart& ch = charts[c];
            detail::atlas_gather(ch, m, chart_of, c, local);
            ch.disk = detail::atlas_is_disk(ch, ctx);
            bool good = false;
            // A chart whose normals spread over much more than a hemisphere
            // cannot flatten well: cut it without trying.
            double flat = 0.0;
            {
                glm::dvec3 nsum(0.0);
                double asum = 0.0;
                for (std::uint32_t t : ch.tris) {
                    const glm::uvec3 tri = m.triangle(t);
                    const glm::dvec3 a = detail::atlas_pos(m, tri.x);
                    nsum += 0.5 * glm::cross(detail::atlas_pos(m, tri.y) - a, detail::atlas_pos(m, tri.z) - a);
                    asum += am.area[t];
                }
                flat = asum > 0.0 ? glm::length(nsum) / asum : 0.0;
            }
            const bool worth = flat >= 0.45 || ch.tris.size() < 2 * o.min_chart_triangles;
            if (ch.disk && worth) {
                const clock::time_point tf = clock::now();
                rep.solver_iterations += detail::atlas_flatten(ch, m, o, ctx);
                flatten_seconds += detail::atlas_seconds(tf);
                good = ch.folded == 0 && ch.area_spread <= double(o.max_area_spread);
            }
            const bool can_cut = ch.tris.size() >= 2 * o.min_chart_triangles && charts.size() < o.max_charts;
            if (!good && !worth && !can_cut && ch.disk) {
                rep.solver_iterations += detail::atlas_flatten(ch, m, o, ctx);
                good = true;
            }
            if (good || (!can_cut && ch.disk)) {
                done[c] = 1;
                continue;
            }
            if (!can_cut || !detail::atlas_cut_chart(chart_of, am, c, std::uint32_t(charts.size()), o, ctx)) {
                if (!ch.disk)
                    return status::error(errc::degenerate_input,
                                         "chart %u (%zu triangles) is closed or has a handle and cannot be cut further "
                                         "(max_charts %zu): raise max_charts or lower min_chart_triangles",
                                         c, ch.tris.size(), o.max_charts);
                done[c] = 1;
                continue;
            }
            ++rep.cuts;
            charts.emplace_back(ctx);
            done.push_back(0);
            again = true;
        }
    }
    rep.seconds_flatten = flatten_seconds;
    rep.seconds_segment = detail::atlas_seconds(t0) - flatten_seconds;

    // 4. Pack: one scale, the largest that fits.
    t0 = clock::now();
    for (detail::atlas_chart& c : charts) detail::atlas_min_box(c);
    // Four orders (shortest side, box area, longest side, triangle count, each largest first);
    // per order the scale is bisected; the largest scale found wins.
    const std::uint32_t size = o.texture_size, pad = o.padding;
    vector<std::uint32_t> order = ctx.make_vector<std::uint32_t>(charts.size(), 0u);
    vector<double> key = ctx.make_vector<double>(charts.size(), 0.0);
    vector<detail::atlas_placement> place = ctx.make_vector<detail::atlas_placement>();
    vector<detail::atlas_placement> best_place = ctx.make_vector<detail::atlas_placement>();
    const double upper = std::sqrt(double(size) * double(size) / total_area);  // every texel covered
    double lo = 0.0;
    for (int variant = 0; variant < 4; ++variant) {
        for (std::uint32_t i = 0; i < charts.size(); ++i) {
            order[i] = i;
            glm::dvec2 bl(1e300), bh(-1e300);
            for (const glm::dvec2& p : charts[i].uv) bl = glm::min(bl, p), bh = glm::max(bh, p);
            const glm::dvec2 ext = charts[i].uv.empty() ? glm::dvec2(0.0) : bh - bl;
            key[i] = variant == 0 ? std::min(ext.x, ext.y)
                     : variant == 1 ? ext.x * ext.y
                     : variant == 2 ? std::max(ext.x, ext.y)
                                    : double(charts[i].tris.size());
        }
        std::sort(order.begin(), order.end(),
                  [&](std::uint32_t x, std::uint32_t y) { return key[x] != key[y] ? key[x] > key[y] : x < y; });
        // The first order brackets the scale; the others only look above it.
        // Coverage is the squared scale over `upper` squared: between 49% and 85% here.
        double vlo = variant == 0 ? 0.7 * upper : lo, vhi = variant == 0 ? 0.92 * upper : std::min(upper, 1.06 * lo);
        if (variant > 0 && !(lo > 0.0)) vlo = 0.0, vhi = 0.92 * upper;
        for (int step = 0; step < (variant == 0 ? 7 : 4); ++step) {
            const double mid = 0.5 * (vlo + vhi);
            if (detail::atlas_pack_at(place, charts, order, mid, size, pad, ctx)) {
                vlo = mid;
                if (mid > lo) {
                    lo = mid;
                    best_place = place;
                }
            } else {
                vhi = mid;
            }
            if (vhi - vlo < 4e-3 * vhi) break;
        }
    }
    if (best_place.empty()) {
        // Not even at three quarters of the bound: shrink until it fits.
        double s = 0.5 * upper;
        for (int k = 0; k < 40 && best_place.empty(); ++k, s *= 0.8)
            if (detail::atlas_pack_at(place, charts, order, s, size, pad, ctx)) best_place = place, lo = s;
        if (best_place.empty())
            return status::error(errc::degenerate_input,
                                 "the %zu charts do not fit a %u texture with %u texels of padding: raise texture_size",
                                 charts.size(), size, pad);
    }
    const double scale = lo;
    detail::atlas_grow(best_place, charts, scale, size, pad, double(o.max_chart_grow), ctx);
    rep.texels_per_unit = scale;
    rep.seconds_pack = detail::atlas_seconds(t0);

    // 5. Emit the seam-split mesh.
    out.mesh.positions.assign(welded.positions.begin(), welded.positions.end());
    const bool has_n = welded.normals.size() == nv, has_r = welded.regions.size() == nv;
    if (has_n) out.mesh.normals.assign(welded.normals.begin(), welded.normals.end());
    if (has_r) out.mesh.regions.assign(welded.regions.begin(), welded.regions.end());
    out.mesh.uvs.assign(nv, glm::vec2(0.0f));
    out.mesh.indices.assign(welded.indices.begin(), welded.indices.end());
    out.welded_vertex.resize(nv);
    for (std::uint32_t v = 0; v < nv; ++v) out.welded_vertex[v] = v;
    vector<std::uint8_t> claimed = ctx.make_vector<std::uint8_t>(nv, 0);
    out.chart_of_triangle.assign(nf, 0);
    vector<glm::dvec2> q = ctx.make_vector<glm::dvec2>();
    vector<std::uint32_t> out_index = ctx.make_vector<std::uint32_t>();
    for (std::uint32_t ci = 0; ci < charts.size(); ++ci) {
        const detail::atlas_chart& c = charts[ci];
        const detail::atlas_placement& pl = best_place[ci];
        detail::atlas_place_local(q, c, scale * pl.grow, pl.quarter, pad);
        uv_chart_info info;
        info.first_triangle = std::uint32_t(out.chart_triangles.size());
        info.triangle_count = std::uint32_t(c.tris.size());
        info.area_spread = float(c.area_spread);
        info.max_stretch = float(c.max_stretch);
        info.folded = c.folded;
        info.x = pl.x, info.y = pl.y, info.width = pl.w, info.height = pl.h;
        info.quarter_turns = std::uint8_t(pl.quarter);
        out.charts.push_back(info);
        out_index.assign(c.verts.size(), 0u);
        for (std::size_t l = 0; l < c.verts.size(); ++l) {
            const std::uint32_t w = c.verts[l];
            const glm::vec2 uv(float((q[l].x + double(pl.x)) / double(size)), float((q[l].y + double(pl.y)) / double(size)));
            const glm::vec2 uvc = glm::clamp(uv, glm::vec2(0.0f), glm::vec2(1.0f));
            if (!claimed[w]) {
                claimed[w] = 1;
                out.mesh.uvs[w] = uvc;
                out_index[l] = w;
            } else {
                out_index[l] = std::uint32_t(out.mesh.positions.size());
                out.mesh.positions.push_back(welded.positions[w]);
                if (has_n) out.mesh.normals.push_back(welded.normals[w]);
                if (has_r) out.mesh.regions.push_back(welded.regions[w]);
                out.mesh.uvs.push_back(uvc);
                out.welded_vertex.push_back(w);
            }
        }
        for (std::size_t k = 0; k < c.tris.size(); ++k) {
            const std::uint32_t t = c.tris[k];
            out.chart_of_triangle[t] = ci;
            out.chart_triangles.push_back(t);
            for (int j = 0; j < 3; ++j) out.mesh.indices[3 * std::size_t(t) + std::size_t(j)] = out_index[c.corner[3 * k + std::size_t(j)]];
        }
    }

    // Report: density over all triangles, coverage, seams.
    {
        vector<double> ratio = ctx.make_vector<double>();
        ratio.reserve(nf);
        for (std::size_t t = 0; t < nf; ++t) {
            if (!(am.area[t] > 0.0)) continue;
            const glm::vec2 a = out.mesh.uvs[out.mesh.indices[3 * t]], b = out.mesh.uvs[out.mesh.indices[3 * t + 1]],
                            c = out.mesh.uvs[out.mesh.indices[3 * t + 2]];
            const double uva = 0.5 * std::fabs(double(b.x - a.x) * double(c.y - a.y) - double(b.y - a.y) * double(c.x - a.x));
            ratio.push_back(uva / am.area[t]);
            const double sa = double(b.x - a.x) * double(c.y - a.y) - double(b.y - a.y) * double(c.x - a.x);
            const bool mirrored = best_place[out.chart_of_triangle[t]].quarter >= 8;
            rep.folded_triangles += (mirrored ? -sa : sa) <= 0.0;
        }
        std::sort(ratio.begin(), ratio.end());
        if (!ratio.empty()) {
            const double p5 = ratio[std::size_t(0.05 * double(ratio.size() - 1) + 0.5)];
            const double p95 = ratio[std::size_t(0.95 * double(ratio.size() - 1) + 0.5)];
            rep.area_spread = p5 > 0.0 ? p95 / p5 : std::numeric_limits<double>::infinity();
            rep.density_spread = std::sqrt(rep.area_spread);
        }
        for (const detail::atlas_chart& c : charts) rep.worst_chart_spread = std::max(rep.worst_chart_spread, c.area_spread);
        // Coverage: texel centres inside a triangle's UV image.
        vector<std::uint8_t> hit = ctx.make_vector<std::uint8_t>(std::size_t(size) * size, 0);
        for (std::size_t t = 0; t < nf; ++t) {
            glm::dvec2 p[3];
            for (int k = 0; k < 3; ++k) p[k] = glm::dvec2(out.mesh.uvs[out.mesh.indices[3 * t + std::size_t(k)]]) * double(size);
            const double area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[1].y - p[0].y) * (p[2].x - p[0].x);
            if (!(std::fabs(area) > 1e-12)) continue;
            const int x0 = std::max(0, int(std::ceil(std::min({p[0].x, p[1].x, p[2].x}) - 0.5)));
            const int x1 = std::min(int(size) - 1, int(std::floor(std::max({p[0].x, p[1].x, p[2].x}) - 0.5)));
            const int y0 = std::max(0, int(std::ceil(std::min({p[0].y, p[1].y, p[2].y}) - 0.5)));
            const int y1 = std::min(int(size) - 1, int(std::floor(std::max({p[0].y, p[1].y, p[2].y}) - 0.5)));
            const double s = area > 0 ? 1.0 : -1.0;
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) {
                    const glm::dvec2 c(double(x) + 0.5, double(y) + 0.5);
                    bool in = true;
                    for (int k = 0; k < 3 && in; ++k) {
                        const glm::dvec2 a = p[k], b = p[(k + 1) % 3];
                        in = s * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)) >= 0.0;
                    }
                    if (in) hit[std::size_t(y) * size + std::size_t(x)] = 1;
                }
        }
        std::size_t covered = 0;
        for (std::uint8_t h : hit) covered += h;
        rep.coverage = double(covered) / (double(size) * double(size));
        for (std::size_t t = 0; t < nf; ++t)
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t nb = am.adj[3 * t + std::size_t(k)];
                if (nb == detail::atlas_none || nb < t || chart_of[nb] == chart_of[t]) continue;
                ++rep.seam_edges;
                const glm::uvec3 tri = m.triangle(t);
                const double len = glm::length(detail::atlas_pos(m, tri[(k + 1) % 3]) - detail::atlas_pos(m, tri[k]));
                rep.seam_length += len;
                rep.visible_seam_length += len * (1.0 - 0.5 * (am.hidden[t] + am.hidden[nb]));
            }
    }
    rep.charts = charts.size();
    rep.output_vertices = out.mesh.positions.size();
    rep.welded_vertices = nv;
    rep.triangles = nf;
    rep.seconds_total = detail::atlas_seconds(t_start);
    return out;
}

PELT_NAMESPACE_END

#endif  // PELT_SKIN_UV_ATLAS_HPP
