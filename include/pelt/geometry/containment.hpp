// pelt/geometry/containment.hpp - which points are inside a skin with holes.
//
// Technique: the skin's boundary loops (mouth, eyes, neck) are closed by fans
// around their centroids, which makes a closed manifold whose signed distance
// (angle-weighted pseudonormals, bvh.hpp) decides inside in one closest-point
// query (whose closest point also serves the exposure test of a point found
// outside), several times cheaper than a winding number; when the capped skin is
// not closed the BVH's winding-number inside test is used. A point outside
// whose closest triangle is a cap, or that has a cap no more than
// `exposure_margin` farther than its closest skin triangle (a rim leaning over
// it), is exposed through a hole: no inflation can change that, so it is
// counted apart from points that poke through the skin.
//
// Depth snapshot: a point found inside at depth h below the capped skin stays
// inside while no point of the skin has moved by h (triangles interpolate
// their vertices, so no surface point moves farther than the farthest
// vertex); a full classification skips such points. Depths are kept relative
// to a snapshot of the capped skin, refreshed once it has moved more than
// `snapshot_tolerance`.
//
// Costs: reset O(F log F) (two BVH builds); update O(F) refit plus the caps'
// rebuild (small); a classification O(log F) per point. Allocates the capped
// copy of the skin, two BVHs and O(P) per-point state through the context.
// Deterministic: classifications run through the job hook and write only
// their own point's entries; lists are gathered in index order.
#ifndef PELT_GEOMETRY_CONTAINMENT_HPP
#define PELT_GEOMETRY_CONTAINMENT_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/jobs.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"
#include "pelt/geometry/bvh.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

PELT_NAMESPACE_BEGIN

enum class point_containment : std::uint8_t {
    inside = 0,
    outside = 1,  ///< pokes through the skin
    exposed = 2,  ///< outside, but seen through one of the skin's holes
};

namespace detail {
inline double signed_volume(const vector<glm::vec3>& p, const vector<std::uint32_t>& idx) {
    double v = 0.0;
    for (std::size_t t = 0; t + 2 < idx.size(); t += 3)
        v += glm::dot(glm::dvec3(p[idx[t]]), glm::cross(glm::dvec3(p[idx[t + 1]]), glm::dvec3(p[idx[t + 2]])));
    return v / 6.0;
}
}  // namespace detail

class containment_oracle {
public:
    explicit containment_oracle(const context& ctx = default_context())
        : ctx_(&ctx),
          positions_(ctx.allocator_for<glm::vec3>()),
          indices_(ctx.allocator_for<std::uint32_t>()),
          cap_indices_(ctx.allocator_for<std::uint32_t>()),
          loop_vertices_(ctx.allocator_for<std::uint32_t>()),
          loop_offsets_(ctx.allocator_for<std::size_t>()),
          skin_bvh_(ctx),
          cap_bvh_(ctx),
          flag_(ctx.allocator_for<unsigned char>()),
          depth_(ctx.allocator_for<float>()),
          snapshot_(ctx.allocator_for<glm::vec3>()),
          outside_(ctx.allocator_for<std::uint32_t>()) {}

    /// Caps the skin's boundary `loops` (as analyze_topology returns them) and
    /// builds both BVHs. `points` (kept as a view: they must outlive the
    /// oracle's use) are the points to classify by index. Every classification
    /// state is cleared.
    status reset(const mesh& skin, const boundary_loops& loops, const vec3_view& points, float exposure_margin,
                 float snapshot_tolerance) {
        skin_vertices_ = skin.vertex_count();
        skin_triangles_ = skin.triangle_count();
        loop_vertices_.assign(loops.vertices.begin(), loops.vertices.end());
        loop_offsets_.assign(loops.offsets.begin(), loops.offsets.end());
        positions_.resize(skin.vertex_count() + loops.size());
        indices_.assign(skin.indices.begin(), skin.indices.end());
        for (std::size_t l = 0; l < loops.size(); ++l) {
            const std::uint32_t* lp = loops.loop(l);
            const std::size_t k = loops.loop_size(l);
            const std::uint32_t center = static_cast<std::uint32_t>(skin.vertex_count() + l);
            for (std::size_t i = 0; i < k; ++i) {
                // The skin traverses lp[i] -> lp[i+1]; the cap runs the other way.
                indices_.push_back(lp[(i + 1) % k]);
                indices_.push_back(lp[i]);
                indices_.push_back(center);
            }
        }
        cap_indices_.assign(indices_.begin() + static_cast<std::ptrdiff_t>(3 * skin_triangles_), indices_.end());
        move_caps(skin.positions);
        auto b = triangle_bvh::build(capped_view(), bvh_build_options{}, *ctx_);
        if (!b) return b.error();
        skin_bvh_ = std::move(*b);
        closed_ = skin_bvh_.closed();
        update_band();
        points_ = points;
        exposure_margin_ = exposure_margin;
        snapshot_tolerance_ = snapshot_tolerance;
        flag_.assign(points.size(), 0);
        depth_.assign(points.size(), 0.0f);
        snapshot_.clear();
        outside_.clear();
        exposed_ = 0;
        return rebuild_caps();
    }

    /// The skin moved (same triangles): move the caps, refit the capped skin's
    /// BVH and rebuild the caps' own.
    status update(const vector<glm::vec3>& skin_positions) {
        move_caps(skin_positions);
        PELT_TRY(skin_bvh_.refit(capped_view()));
        update_band();
        return rebuild_caps();
    }

    /// Classifies one point against the capped skin as it was last updated.
    /// `depth` (optional) receives how far inside it is (0 when not inside).
    point_containment classify(const glm::vec3& q, float* depth = nullptr) const {
        if (depth) *depth = 0.0f;
        closest_hit h;
        if (closed_) {
            // triangle_bvh::signed_distance's sign rule, keeping its closest
            // point for the exposure test below (one query instead of two)
            h = skin_bvh_.closest_point(q);
            if (h.found()) {
                const float d = std::sqrt(h.distance_squared);
                const bool in = skin_bvh_.oriented() && d > near_band_
                                    ? detail::dot3(q - h.point, skin_bvh_.pseudonormal(h.primitive, h.feature,
                                                                                       h.feature_index)) < 0.0f
                                    : skin_bvh_.winding_number(q) >= 0.5;
                if (in && d > 0.0f) {
                    if (depth) *depth = d;
                    return point_containment::inside;
                }
            }
        } else if (skin_bvh_.inside(q)) {
            return point_containment::inside;
        }
        if (!has_caps()) return point_containment::outside;
        if (!closed_) h = skin_bvh_.closest_point(q);
        if (!h.found()) return point_containment::outside;
        if (h.primitive >= skin_triangles_) return point_containment::exposed;
        const float reach_cap = std::sqrt(h.distance_squared) + exposure_margin_;
        return cap_bvh_.closest_point(q, reach_cap).found() ? point_containment::exposed : point_containment::outside;
    }

    /// Classifies the points given to reset. `all`: every point (points known
    /// inside deeper than the skin has moved since the snapshot are skipped);
    /// otherwise only the points that were outside (escaped) at the last call.
    void collect(bool all) {
        const std::size_t point_count = points_.size();
        if (all) {
            float moved_by = std::numeric_limits<float>::infinity();
            if (closed_ && snapshot_.size() == positions_.size()) {
                moved_by = 0.0f;
                for (std::size_t k = 0; k < snapshot_.size(); ++k)
                    moved_by = std::max(moved_by, glm::length(positions_[k] - snapshot_[k]));
            }
            if (!(moved_by <= snapshot_tolerance_)) {
                snapshot_.assign(positions_.begin(), positions_.end());
                std::fill(depth_.begin(), depth_.end(), 0.0f);
                moved_by = 0.0f;
            }
            parallel_for(*ctx_, point_count, 256, [&](std::size_t b, std::size_t e) {
                for (std::size_t i = b; i < e; ++i) {
                    if (flag_[i] == 0 && depth_[i] > moved_by) continue;
                    flag_[i] = classify_point(i, moved_by);
                }
            });
            outside_.clear();
            exposed_ = 0;
            for (std::size_t i = 0; i < point_count; ++i) {
                if (flag_[i] == 1) outside_.push_back(static_cast<std::uint32_t>(i));
                exposed_ += flag_[i] == 2;
            }
        } else {
            // (depths of these points are not kept: they are outside)
            parallel_for(*ctx_, outside_.size(), 256, [&](std::size_t b, std::size_t e) {
                for (std::size_t i = b; i < e; ++i) flag_[outside_[i]] = classify_point(outside_[i], 1e30f);
            });
            std::size_t k = 0;
            for (std::size_t i = 0; i < outside_.size(); ++i)
                if (flag_[outside_[i]] == 1) outside_[k++] = outside_[i];
            outside_.resize(k);
        }
    }

    /// Points outside (escaped, not exposed) at the last collect, by index.
    const vector<std::uint32_t>& outside() const noexcept { return outside_; }
    /// Points exposed through a hole at the last full collect.
    std::size_t exposed() const noexcept { return exposed_; }
    point_containment flag(std::size_t point) const noexcept { return static_cast<point_containment>(flag_[point]); }
    std::size_t point_count() const noexcept { return points_.size(); }
    glm::vec3 point(std::size_t i) const noexcept { return points_[i]; }

    /// The closest point of the capped skin; primitives >= skin_triangles() are caps.
    closest_hit closest_point(const glm::vec3& q) const { return skin_bvh_.closest_point(q); }
    std::size_t skin_triangles() const noexcept { return skin_triangles_; }
    const vector<std::uint32_t>& capped_indices() const noexcept { return indices_; }
    const vector<glm::vec3>& capped_positions() const noexcept { return positions_; }
    bool has_caps() const noexcept { return !cap_indices_.empty(); }
    bool closed() const noexcept { return closed_; }
    /// Signed volume of the capped skin (positive when it faces outward).
    double enclosed_volume() const { return detail::signed_volume(positions_, indices_); }
    mesh_view capped_view() const {
        mesh_view v;
        v.positions = *vec3_view::make(positions_.data(), positions_.size());
        v.indices = *index_view::make(indices_.data(), indices_.size());
        return v;
    }

private:
    // The skin BVH's band around its surface where the pseudonormal sign is
    // not trusted (1e-4 of its box diagonal, as triangle_bvh computes it).
    void update_band() {
        const aabb box = skin_bvh_.bounds();
        const float dx = box.max.x - box.min.x, dy = box.max.y - box.min.y, dz = box.max.z - box.min.z;
        near_band_ = skin_bvh_.empty() ? 0.0f : 1e-4f * std::sqrt(dx * dx + dy * dy + dz * dz);
    }
    void move_caps(const vector<glm::vec3>& skin) {
        std::copy(skin.begin(), skin.begin() + static_cast<std::ptrdiff_t>(skin_vertices_), positions_.begin());
        for (std::size_t l = 0; l + 1 < loop_offsets_.size(); ++l) {
            glm::dvec3 c(0.0);
            for (std::size_t i = loop_offsets_[l]; i < loop_offsets_[l + 1]; ++i)
                c += glm::dvec3(skin[loop_vertices_[i]]);
            c /= double(loop_offsets_[l + 1] - loop_offsets_[l]);
            positions_[skin_vertices_ + l] = glm::vec3(c);
        }
    }
    status rebuild_caps() {
        if (!has_caps()) return status::success();
        mesh_view cv;
        cv.positions = *vec3_view::make(positions_.data(), positions_.size());
        cv.indices = *index_view::make(cap_indices_.data(), cap_indices_.size());
        auto b = triangle_bvh::build(cv, bvh_build_options{}, *ctx_);
        if (!b) return b.error();
        cap_bvh_ = std::move(*b);
        return status::success();
    }
    unsigned char classify_point(std::size_t i, float slack) {
        float d = 0.0f;
        const point_containment c = classify(points_[i], &d);
        depth_[i] = c == point_containment::inside && closed_ ? d - slack : 0.0f;
        return static_cast<unsigned char>(c);
    }

    const context* ctx_;
    vector<glm::vec3> positions_;  // skin vertices, then one centre per loop
    vector<std::uint32_t> indices_;  // skin triangles, then the caps
    vector<std::uint32_t> cap_indices_;
    vector<std::uint32_t> loop_vertices_;
    vector<std::size_t> loop_offsets_;
    std::size_t skin_vertices_ = 0, skin_triangles_ = 0;
    triangle_bvh skin_bvh_;  // the capped skin
    triangle_bvh cap_bvh_;   // the caps alone
    bool closed_ = false;
    vec3_view points_;
    float exposure_margin_ = 0.0f, snapshot_tolerance_ = 0.0f;
    float near_band_ = 0.0f;
    vector<unsigned char> flag_;
    vector<float> depth_;
    vector<glm::vec3> snapshot_;
    vector<std::uint32_t> outside_;
    std::size_t exposed_ = 0;
};

PELT_NAMESPACE_END

#endif  // PELT_GEOMETRY_CONTAINMENT_HPP
