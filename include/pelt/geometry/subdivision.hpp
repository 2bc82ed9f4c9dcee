// pelt/geometry/subdivision.hpp - Loop subdivision (C. Loop, "Smooth
// subdivision surfaces based on triangles", 1987) with the usual boundary and
// crease rules (Hoppe et al. 1994): interior edge points 3/8 3/8 1/8 1/8,
// boundary / crease edge points 1/2 1/2; interior vertices
// (1 - n*beta) v + beta * sum, beta = (5/8 - (3/8 + cos(2 pi / n) / 4)^2) / n;
// boundary / crease vertices 1/8 3/4 1/8; corners (more than two crease
// edges) stay where they are. Edges used by three or more triangles are
// creases.
//
// Topology is set up once (`loop_subdivider::build`): per level it keeps the
// stencils as the topology itself (vertex rings in CSR with a beta table by
// valence, crease neighbours; per edge its endpoints and opposite corners),
// and, for the finest level, the triangle indices. `evaluate` then maps any
// per-vertex attribute (positions, UVs, ...) of the coarse mesh to the finest
// level; it may be called many times (animated cages).
//
// Complexity: build O(4^L F) time and memory (edges are found with a bucket
// per smaller endpoint, no sort); evaluate O(4^L F) per attribute.
// Allocations: all through the context; evaluate allocates one scratch buffer
// of the second finest level when L >= 2.
//
// Vertex order per level: the previous level's vertices first (same
// indices), then one new vertex per edge, in the order the edges are first
// met walking the triangles. Each triangle (a, b, c) becomes
// (a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca), in that order, so
// orientation is kept and triangle t's children are 4t .. 4t+3.
#ifndef PELT_GEOMETRY_SUBDIVISION_HPP
#define PELT_GEOMETRY_SUBDIVISION_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>

PELT_NAMESPACE_BEGIN

struct loop_options {
    /// Extra sharp edges, as pairs (i, j) of coarse vertex indices; pairs that
    /// are not edges of the mesh are an error.
    const std::uint32_t* crease_edges = nullptr;
    std::size_t crease_edge_count = 0;
    /// Largest number of triangles the finest level may have.
    std::size_t max_triangles = std::size_t(1) << 28;
};

namespace detail {

constexpr std::uint32_t loop_none = 0xFFFFFFFFu;

/// Unique edges of one level and, per half-edge (3t + k, from corner k to
/// k+1), its edge id.
struct loop_edges {
    vector<std::uint32_t> v0, v1;     // endpoints (v0 < v1)
    vector<std::uint32_t> opp0, opp1; // opposite corners of the first two faces (loop_none if absent)
    vector<std::uint8_t> sharp;       // 0 smooth; 1 crease or non-manifold; 2 boundary (one half-edge)
    vector<std::uint32_t> of_half;    // per half-edge

    explicit loop_edges(const context& ctx)
        : v0(ctx.allocator_for<std::uint32_t>()), v1(ctx.allocator_for<std::uint32_t>()),
          opp0(ctx.allocator_for<std::uint32_t>()), opp1(ctx.allocator_for<std::uint32_t>()),
          sharp(ctx.allocator_for<std::uint8_t>()),
          of_half(ctx.allocator_for<std::uint32_t>()) {}
};

/// Find edges with one bucket per smaller endpoint: O(F) plus the square of
/// the valence within each bucket.
inline void loop_find_edges(loop_edges& e, const std::uint32_t* idx, std::size_t index_count, std::size_t vertex_count,
                            const context& ctx) {
    const std::size_t h = index_count;
    vector<std::uint32_t> start = ctx.make_vector<std::uint32_t>(vertex_count + 1, 0u);
    for (std::size_t i = 0; i < h; ++i) {
        const std::uint32_t a = idx[i], b = idx[(i / 3) * 3 + (i + 1) % 3];
        ++start[(a < b ? a : b) + 1];
    }
    for (std::size_t v = 0; v < vertex_count; ++v) start[v + 1] += start[v];
    vector<std::uint32_t> fill(start.begin(), start.end() - 1, ctx.allocator_for<std::uint32_t>());
    vector<std::uint32_t> bucket = ctx.make_vector<std::uint32_t>(h, 0u);
    for (std::size_t i = 0; i < h; ++i) {
        const std::uint32_t a = idx[i], b = idx[(i / 3) * 3 + (i + 1) % 3];
        bucket[fill[a < b ? a : b]++] = static_cast<std::uint32_t>(i);
    }
    e.of_half.assign(h, loop_none);
    const std::size_t edge_guess = h / 2 + h / 8 + 16;
    e.v0.reserve(edge_guess);
    e.v1.reserve(edge_guess);
    e.opp0.reserve(edge_guess);
    e.opp1.reserve(edge_guess);
    e.sharp.reserve(edge_guess);
    // Edge ids follow the first half-edge that meets them, so the numbering
    // depends only on the triangle order (walk half-edges in order; the
    // bucket finds the twins).
    for (std::size_t i = 0; i < h; ++i) {
        if (e.of_half[i] != loop_none) continue;
        const std::uint32_t a = idx[i], b = idx[(i / 3) * 3 + (i + 1) % 3];
        const std::uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
        const std::uint32_t id = static_cast<std::uint32_t>(e.v0.size());
        e.v0.push_back(lo);
        e.v1.push_back(hi);
        e.opp0.push_back(loop_none);
        e.opp1.push_back(loop_none);
        e.sharp.push_back(0);
        std::uint32_t uses = 0;
        for (std::uint32_t k = start[lo]; k < start[lo + 1]; ++k) {
            const std::uint32_t j = bucket[k];
            const std::uint32_t c = idx[j], d = idx[(j / 3) * 3 + (j + 1) % 3];
            if ((c < d ? d : c) != hi || (c < d ? c : d) != lo) continue;
            e.of_half[j] = id;
            const std::uint32_t opp = idx[(j / 3) * 3 + (j + 2) % 3];
            if (uses == 0)
                e.opp0[id] = opp;
            else if (uses == 1)
                e.opp1[id] = opp;
            ++uses;
        }
        if (uses != 2) e.sharp[id] = uses == 1 ? 2 : 1;
    }
}

inline double loop_beta(std::size_t n) {
    if (n == 0) return 0.0;
    const double pi = 3.14159265358979323846;
    const double t = 0.375 + 0.25 * std::cos(2.0 * pi / double(n));
    return (0.625 - t * t) / double(n);
}

/// Per vertex: sorted-free neighbor table from the edges, plus how many sharp
/// edges meet the vertex and which neighbors they reach.
struct loop_rings {
    vector<std::uint32_t> start, nbr;
    vector<std::uint32_t> sharp_count, sharp_a, sharp_b;
    explicit loop_rings(const context& ctx)
        : start(ctx.allocator_for<std::uint32_t>()), nbr(ctx.allocator_for<std::uint32_t>()),
          sharp_count(ctx.allocator_for<std::uint32_t>()), sharp_a(ctx.allocator_for<std::uint32_t>()),
          sharp_b(ctx.allocator_for<std::uint32_t>()) {}
};

inline void loop_build_rings(loop_rings& r, const loop_edges& e, std::size_t vertex_count, const context& ctx) {
    const std::size_t ne = e.v0.size();
    r.start.assign(vertex_count + 1, 0u);
    r.sharp_count.assign(vertex_count, 0u);
    r.sharp_a.assign(vertex_count, loop_none);
    r.sharp_b.assign(vertex_count, loop_none);
    for (std::size_t k = 0; k < ne; ++k) {
        ++r.start[e.v0[k] + 1];
        ++r.start[e.v1[k] + 1];
    }
    for (std::size_t v = 0; v < vertex_count; ++v) r.start[v + 1] += r.start[v];
    r.nbr.assign(r.start[vertex_count], 0u);
    vector<std::uint32_t> fill(r.start.begin(), r.start.end() - 1, ctx.allocator_for<std::uint32_t>());
    auto add_sharp = [&](std::uint32_t v, std::uint32_t to) {
        if (r.sharp_count[v] == 0) r.sharp_a[v] = to;
        else if (r.sharp_count[v] == 1) r.sharp_b[v] = to;
        ++r.sharp_count[v];
    };
    for (std::size_t k = 0; k < ne; ++k) {
        const std::uint32_t a = e.v0[k], b = e.v1[k];
        r.nbr[fill[a]++] = b;
        r.nbr[fill[b]++] = a;
        if (e.sharp[k]) {
            add_sharp(a, b);
            add_sharp(b, a);
        }
    }
}

}  // namespace detail

/// Loop subdivision with topology set up once and evaluated many times.
class loop_subdivider {
public:
    loop_subdivider() : loop_subdivider(default_context()) {}

    /// Set up `levels` (0 to 8) levels of subdivision for the triangles of
    /// `m` (positions are only counted, not read).
    static result<loop_subdivider> build(const mesh_view& m, int levels, const loop_options& o = {},
                                         const context& ctx = default_context()) {
        PELT_TRY(validate(m));
        if (levels < 0 || levels > 8)
            return status::error(errc::invalid_argument, "Loop subdivision levels %d must be within 0..8", levels);
        if (o.crease_edge_count > 0 && o.crease_edges == nullptr)
            return status::error(errc::invalid_argument, "%zu crease edges given with a null pointer", o.crease_edge_count);
        const std::size_t f = m.triangle_count();
        std::size_t final_f = f;
        for (int l = 0; l < levels; ++l) {
            final_f *= 4;
            if (final_f > o.max_triangles || final_f > (std::size_t(0xFFFFFFFFu) / 3))
                return status::error(errc::out_of_memory,
                                     "%d Loop levels of %zu triangles make more than %zu triangles (max_triangles)", levels,
                                     f, o.max_triangles);
        }
        loop_subdivider s(ctx);
        s.levels_ = levels;
        s.coarse_vertices_ = m.vertex_count();
        vector<std::uint32_t> idx = ctx.make_vector<std::uint32_t>(m.indices.size(), 0u);
        for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = m.indices[i];
        vector<std::uint32_t> creases = ctx.make_vector<std::uint32_t>();
        if (o.crease_edge_count) creases.assign(o.crease_edges, o.crease_edges + 2 * o.crease_edge_count);
        for (std::size_t i = 0; i < creases.size(); ++i)
            if (creases[i] >= m.vertex_count())
                return status::error(errc::invalid_argument, "crease edge %zu names vertex %u, the mesh has %zu vertices",
                                     i / 2, creases[i], m.vertex_count());
        std::size_t vc = m.vertex_count();
        for (int l = 0; l < levels; ++l) {
            level lv(ctx);
            PELT_TRY(s.build_level(lv, idx, creases, vc, l == 0));
            vc = lv.vertex_out;
            s.levels_data_.push_back(std::move(lv));
        }
        if (levels == 0) s.final_creases_ = creases;
        s.indices_ = std::move(idx);
        s.final_vertices_ = vc;
        return s;
    }
    static result<loop_subdivider> build(const mesh& m, int levels, const loop_options& o = {},
                                         const context& ctx = default_context()) {
        return build(view_of(m), levels, o, ctx);
    }

    int levels() const noexcept { return levels_; }
    std::size_t coarse_vertex_count() const noexcept { return coarse_vertices_; }
    std::size_t vertex_count() const noexcept { return final_vertices_; }
    std::size_t triangle_count() const noexcept { return indices_.size() / 3; }
    /// Triangles of the finest level, three indices each.
    const vector<std::uint32_t>& indices() const noexcept { return indices_; }
    /// Vertex count after `l` levels (0 = the coarse mesh).
    std::size_t vertex_count_at(int l) const noexcept {
        if (l <= 0) return coarse_vertices_;
        if (l > levels_) l = levels_;
        return levels_data_[std::size_t(l - 1)].vertex_out;
    }

    /// Map a per-vertex attribute of the coarse mesh (coarse_vertex_count()
    /// values) to the finest level (vertex_count() values). T needs T + T and
    /// T * float (float, glm::vec2/3/4). `in` and `out` must not overlap.
    template <class T>
    status evaluate(T* out, const T* in) const {
        if ((!out || !in) && final_vertices_ > 0)
            return status::error(errc::invalid_argument, "loop_subdivider::evaluate needs non-null buffers");
        if (levels_ == 0) {
            for (std::size_t i = 0; i < coarse_vertices_; ++i) out[i] = in[i];
            return status::success();
        }
        vector<T> scratch = ctx_.make_vector<T>();
        if (levels_ >= 2) scratch.resize(levels_data_[std::size_t(levels_ - 2)].vertex_out);
        // Ping-pong so that the last level lands in `out`.
        const T* src = in;
        for (int l = 0; l < levels_; ++l) {
            T* dst = ((levels_ - 1 - l) % 2 == 0) ? out : scratch.data();
            apply_level(levels_data_[std::size_t(l)], dst, src);
            src = dst;
        }
        return status::success();
    }

    /// For an attribute given at the finest level, push each vertex to its
    /// Loop limit position (interior: (1 - n chi) v + chi sum, chi = 1 / (n +
    /// 3 / (8 beta)); boundary/crease: 1/6 4/6 1/6; corners fixed).
    template <class T>
    status limit(T* out, const T* finest) const {
        if (!out || !finest) return status::error(errc::invalid_argument, "loop_subdivider::limit needs non-null buffers");
        detail::loop_edges e(ctx_);
        detail::loop_find_edges(e, indices_.data(), indices_.size(), final_vertices_, ctx_);
        mark_creases(e, final_creases_);
        detail::loop_rings r(ctx_);
        detail::loop_build_rings(r, e, final_vertices_, ctx_);
        for (std::size_t v = 0; v < final_vertices_; ++v) {
            const std::uint32_t n = r.start[v + 1] - r.start[v];
            if (r.sharp_count[v] == 2) {
                out[v] = finest[v] * (4.0f / 6.0f) + (finest[r.sharp_a[v]] + finest[r.sharp_b[v]]) * (1.0f / 6.0f);
            } else if (r.sharp_count[v] > 2 || n == 0) {
                out[v] = finest[v];
            } else {
                const double beta = detail::loop_beta(n);
                const double chi = 1.0 / (double(n) + 3.0 / (8.0 * beta));
                T acc = finest[v] * float(1.0 - double(n) * chi);
                for (std::uint32_t k = r.start[v]; k < r.start[v + 1]; ++k) acc = acc + finest[r.nbr[k]] * float(chi);
                out[v] = acc;
            }
        }
        return status::success();
    }

    /// Per vertex v of level l + 1, the vertices of level l it was made from
    /// (a == b for vertex points, the edge's endpoints for edge points). Used
    /// to carry discrete labels (regions) through the levels.
    void parents(int l, std::size_t v, std::uint32_t& a, std::uint32_t& b) const noexcept {
        const level& lv = levels_data_[std::size_t(l)];
        if (v < lv.vertex_in) {
            a = b = static_cast<std::uint32_t>(v);
        } else {
            a = lv.v0[v - lv.vertex_in];
            b = lv.v1[v - lv.vertex_in];
        }
    }

private:
    // One level's stencils, kept in the edge and ring tables themselves.
    struct level {
        std::size_t vertex_in = 0, vertex_out = 0;
        vector<std::uint32_t> ring_start, ring;            // vertex neighbours (CSR)
        vector<std::uint32_t> sharp_count, sharp_a, sharp_b;
        vector<float> beta;                                // by valence
        vector<std::uint32_t> v0, v1, opp0, opp1;          // per edge
        vector<std::uint8_t> sharp;
        explicit level(const context& ctx)
            : ring_start(ctx.allocator_for<std::uint32_t>()), ring(ctx.allocator_for<std::uint32_t>()),
              sharp_count(ctx.allocator_for<std::uint32_t>()), sharp_a(ctx.allocator_for<std::uint32_t>()),
              sharp_b(ctx.allocator_for<std::uint32_t>()), beta(ctx.allocator_for<float>()), v0(ctx.allocator_for<std::uint32_t>()),
              v1(ctx.allocator_for<std::uint32_t>()), opp0(ctx.allocator_for<std::uint32_t>()),
              opp1(ctx.allocator_for<std::uint32_t>()), sharp(ctx.allocator_for<std::uint8_t>()) {}
    };

    explicit loop_subdivider(const context& ctx)
        : ctx_(ctx), levels_data_(ctx.allocator_for<level>()), indices_(ctx.allocator_for<std::uint32_t>()),
          final_creases_(ctx.allocator_for<std::uint32_t>()) {}

    static void mark_creases(detail::loop_edges& e, const vector<std::uint32_t>& creases) {
        // Crease pairs are looked up through the half-edge table: find one
        // half-edge per pair by scanning the edge endpoints bucketed in
        // loop_find_edges order (edges are few; a linear map per vertex).
        if (creases.empty()) return;
        // Build a per-vertex first-edge list lazily: O(E + C * valence).
        std::size_t vmax = 0;
        for (std::size_t k = 0; k < e.v0.size(); ++k) vmax = std::max<std::size_t>(vmax, e.v1[k] + 1);
        vector<std::uint32_t> start(vmax + 1, 0u, e.v0.get_allocator());
        for (std::size_t k = 0; k < e.v0.size(); ++k) ++start[e.v0[k] + 1];
        for (std::size_t v = 0; v < vmax; ++v) start[v + 1] += start[v];
        vector<std::uint32_t> fill(start.begin(), start.end() - 1, e.v0.get_allocator());
        vector<std::uint32_t> by(e.v0.size(), 0u, e.v0.get_allocator());
        for (std::size_t k = 0; k < e.v0.size(); ++k) by[fill[e.v0[k]]++] = static_cast<std::uint32_t>(k);
        for (std::size_t c = 0; c + 1 < creases.size(); c += 2) {
            const std::uint32_t lo = std::min(creases[c], creases[c + 1]), hi = std::max(creases[c], creases[c + 1]);
            if (lo >= vmax) continue;
            for (std::uint32_t k = start[lo]; k < start[lo + 1]; ++k)
                if (e.v1[by[k]] == hi && e.sharp[by[k]] == 0) e.sharp[by[k]] = 1;
        }
    }

    status build_level(level& lv, vector<std::uint32_t>& idx, vector<std::uint32_t>& creases, std::size_t vc,
                       bool check_creases) {
        detail::loop_edges e(ctx_);
        detail::loop_find_edges(e, idx.data(), idx.size(), vc, ctx_);
        if (check_creases && !creases.empty()) {
            // Every crease pair must be an edge.
            vector<std::uint8_t> before(e.sharp.begin(), e.sharp.end(), ctx_.allocator_for<std::uint8_t>());
            std::fill(e.sharp.begin(), e.sharp.end(), std::uint8_t(0));
            mark_creases(e, creases);
            std::size_t marked = 0;
            for (std::uint8_t s : e.sharp) marked += s;
            // Count distinct pairs asked for.
            std::size_t asked = creases.size() / 2;
            if (marked < asked) {
                for (std::size_t c = 0; c + 1 < creases.size(); c += 2) {
                    bool found = false;
                    const std::uint32_t lo = std::min(creases[c], creases[c + 1]), hi = std::max(creases[c], creases[c + 1]);
                    for (std::size_t k = 0; k < e.v0.size() && !found; ++k) found = e.v0[k] == lo && e.v1[k] == hi;
                    if (!found)
                        return status::error(errc::invalid_argument, "crease edge %zu (%u, %u) is not an edge of the mesh",
                                             c / 2, creases[c], creases[c + 1]);
                }
            }
            for (std::size_t k = 0; k < e.sharp.size(); ++k) e.sharp[k] = std::uint8_t(e.sharp[k] | before[k]);
        } else {
            mark_creases(e, creases);
        }
        detail::loop_rings r(ctx_);
        detail::loop_build_rings(r, e, vc, ctx_);
        const std::size_t ne = e.v0.size();
        lv.vertex_in = vc;
        lv.vertex_out = vc + ne;
        if (lv.vertex_out >= detail::loop_none)
            return status::error(errc::out_of_memory, "Loop subdivision would make %zu vertices, more than 32-bit indices hold",
                                 lv.vertex_out);
        std::uint32_t max_valence = 0;
        for (std::size_t v = 0; v < vc; ++v) max_valence = std::max(max_valence, r.start[v + 1] - r.start[v]);
        lv.beta.resize(std::size_t(max_valence) + 1);
        for (std::uint32_t n = 0; n <= max_valence; ++n) lv.beta[n] = float(detail::loop_beta(n));
        // Next level's creases: both halves of every crease edge (boundary
        // and non-manifold edges are found again from the topology).
        vector<std::uint32_t> next_creases = ctx_.make_vector<std::uint32_t>();
        for (std::size_t k = 0; k < ne; ++k) {
            if (e.sharp[k] != 1) continue;
            const std::uint32_t m = static_cast<std::uint32_t>(vc + k);
            next_creases.push_back(e.v0[k]);
            next_creases.push_back(m);
            next_creases.push_back(m);
            next_creases.push_back(e.v1[k]);
        }
        // Next level's triangles.
        const std::size_t f = idx.size() / 3;
        vector<std::uint32_t> out = ctx_.make_vector<std::uint32_t>(12 * f, 0u);
        for (std::size_t t = 0; t < f; ++t) {
            const std::uint32_t a = idx[3 * t], b = idx[3 * t + 1], c = idx[3 * t + 2];
            const std::uint32_t ab = static_cast<std::uint32_t>(vc + e.of_half[3 * t]);
            const std::uint32_t bc = static_cast<std::uint32_t>(vc + e.of_half[3 * t + 1]);
            const std::uint32_t ca = static_cast<std::uint32_t>(vc + e.of_half[3 * t + 2]);
            std::uint32_t* o = out.data() + 12 * t;
            o[0] = a, o[1] = ab, o[2] = ca;
            o[3] = ab, o[4] = b, o[5] = bc;
            o[6] = ca, o[7] = bc, o[8] = c;
            o[9] = ab, o[10] = bc, o[11] = ca;
        }
        idx = std::move(out);
        creases = next_creases;
        final_creases_ = std::move(next_creases);
        lv.ring_start = std::move(r.start);
        lv.ring = std::move(r.nbr);
        lv.sharp_count = std::move(r.sharp_count);
        lv.sharp_a = std::move(r.sharp_a);
        lv.sharp_b = std::move(r.sharp_b);
        lv.v0 = std::move(e.v0);
        lv.v1 = std::move(e.v1);
        lv.opp0 = std::move(e.opp0);
        lv.opp1 = std::move(e.opp1);
        lv.sharp = std::move(e.sharp);
        return status::success();
    }

    template <class T>
    void apply_level(const level& lv, T* dst, const T* src) const {
        const std::size_t vc = lv.vertex_in;
        parallel_for(ctx_, vc, 8192, [&](std::size_t b, std::size_t en) {
            for (std::size_t v = b; v < en; ++v) {
                const std::uint32_t sc = lv.sharp_count[v];
                if (sc == 2) {
                    dst[v] = src[v] * 0.75f + (src[lv.sharp_a[v]] + src[lv.sharp_b[v]]) * 0.125f;
                    continue;
                }
                const std::uint32_t s0 = lv.ring_start[v], s1 = lv.ring_start[v + 1];
                if (sc > 2 || s0 == s1) {
                    dst[v] = src[v];
                    continue;
                }
                T sum = src[lv.ring[s0]];
                for (std::uint32_t k = s0 + 1; k < s1; ++k) sum = sum + src[lv.ring[k]];
                const float beta = lv.beta[s1 - s0];
                dst[v] = src[v] * (1.0f - float(s1 - s0) * beta) + sum * beta;
            }
        });
        const std::size_t ne = lv.v0.size();
        parallel_for(ctx_, ne, 8192, [&](std::size_t b, std::size_t en) {
            for (std::size_t k = b; k < en; ++k) {
                const T ab = src[lv.v0[k]] + src[lv.v1[k]];
                dst[vc + k] = lv.sharp[k] ? ab * 0.5f : ab * 0.375f + (src[lv.opp0[k]] + src[lv.opp1[k]]) * 0.125f;
            }
        });
    }

    context ctx_;
    int levels_ = 0;
    std::size_t coarse_vertices_ = 0, final_vertices_ = 0;
    vector<level> levels_data_;
    vector<std::uint32_t> indices_;
    vector<std::uint32_t> final_creases_;
};

/// One-shot Loop subdivision of a pelt mesh: positions, UVs (interpolated
/// with the same stencils, so a UV seam needs position-welded topology) and
/// region labels (a vertex point keeps its label; an edge point takes the
/// label its endpoints share, else the smaller of the two). Normals are
/// recomputed when the input had them.
inline result<mesh> loop_subdivide(const mesh& m, int levels, const loop_options& o = {},
                                   const context& ctx = default_context()) {
    auto sub = loop_subdivider::build(m, levels, o, ctx);
    if (!sub) return sub.error();
    mesh out(ctx);
    out.positions.resize(sub->vertex_count());
    PELT_TRY(sub->evaluate(out.positions.data(), m.positions.data()));
    if (m.uvs.size() == m.positions.size() && !m.uvs.empty()) {
        out.uvs.resize(sub->vertex_count());
        PELT_TRY(sub->evaluate(out.uvs.data(), m.uvs.data()));
    }
    if (m.regions.size() == m.positions.size() && !m.regions.empty()) {
        vector<region_id> cur(m.regions.begin(), m.regions.end(), ctx.allocator_for<region_id>());
        for (int l = 0; l < levels; ++l) {
            vector<region_id> nxt = ctx.make_vector<region_id>(sub->vertex_count_at(l + 1), no_region);
            for (std::size_t v = 0; v < nxt.size(); ++v) {
                std::uint32_t a = 0, b = 0;
                sub->parents(l, v, a, b);
                nxt[v] = cur[a] == cur[b] ? cur[a] : std::min(cur[a], cur[b]);
            }
            cur = std::move(nxt);
        }
        out.regions = std::move(cur);
    }
    out.indices = sub->indices();
    if (!m.normals.empty()) PELT_TRY(compute_vertex_normals(out, ctx));
    return out;
}

PELT_NAMESPACE_END

#endif  // PELT_GEOMETRY_SUBDIVISION_HPP
