// pelt/skin/mirror_stitch.hpp - the second half of the bottom-up skin
// (Navarro Newball, Herrera Botero, Loaiza Buitrago): mirror the half skin
// across the mirror plane and stitch the two halves along the midline,
// sharing the midline vertices; and the UV layout (each half's mirror-plane
// projection is a planar chart; the two charts sit side by side in [0,1]^2).
//
// UV seam choice: the skin mesh stays position-welded (one vertex per
// midline point, what the warm towel and any cloth-like stage need); a
// midline vertex carries the skin side's chart UV in mesh.uvs and the
// mirrored chart's UV in seam_uvs. split_uv_seam() makes the texturing copy
// where triangles of the mirrored half use duplicated midline vertices.
//
// Complexity: O(V + F). Allocations: the output mesh and tables (context).
#ifndef PELT_SKIN_MIRROR_STITCH_HPP
#define PELT_SKIN_MIRROR_STITCH_HPP

#include "pelt/anatomy/feature_points.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>

PELT_NAMESPACE_BEGIN

/// Per vertex: which side of the mirror plane it belongs to.
enum class skin_side : std::uint8_t { midline = 0, skin = 1, mirrored = 2 };

/// Mirror `half` (triangles counter-clockwise seen from the skin side) and
/// stitch: vertices flagged in `shared` are snapped onto the plane and used
/// by both halves; the others get a mirrored copy. Mirrored triangles are
/// reversed so the whole mesh stays outward oriented. Regions map through
/// `mirror_region` (per region id; empty: unchanged). `side` gets one entry
/// per output vertex.
inline status mirror_and_stitch(mesh& out, vector<skin_side>& side, const mesh& half, const std::uint8_t* shared,
                                const plane_frame& frame, const vector<region_id>& mirror_region,
                                const context& ctx = default_context()) {
    const std::size_t n = half.positions.size();
    if (n == 0 || half.indices.empty()) return status::error(errc::degenerate_input, "the half skin is empty");
    PELT_TRY(validate(view_of(half)));
    if (!shared) return status::error(errc::invalid_argument, "mirror_and_stitch needs the shared (midline) flags");
    out = mesh(ctx);
    vector<std::uint32_t> mirror_of = ctx.make_vector<std::uint32_t>(n, 0u);
    out.positions.reserve(2 * n);
    side.assign(n, skin_side::skin);
    for (std::size_t i = 0; i < n; ++i) {
        glm::vec3 p = half.positions[i];
        if (shared[i]) {
            p = frame.snap(p);
            side[i] = skin_side::midline;
        }
        out.positions.push_back(p);
    }
    const bool has_regions = half.regions.size() == n;
    if (has_regions) out.regions.assign(half.regions.begin(), half.regions.end());
    for (std::size_t i = 0; i < n; ++i) {
        if (shared[i]) {
            mirror_of[i] = static_cast<std::uint32_t>(i);
            continue;
        }
        const glm::vec3 p = out.positions[i];
        mirror_of[i] = static_cast<std::uint32_t>(out.positions.size());
        out.positions.push_back(p - 2.0f * frame.side_distance(p) * frame.n);
        side.push_back(skin_side::mirrored);
        if (has_regions) {
            const region_id r = half.regions[i];
            out.regions.push_back(r < mirror_region.size() ? mirror_region[r] : r);
        }
    }
    const std::size_t f = half.indices.size() / 3;
    out.indices.reserve(6 * f);
    out.indices.insert(out.indices.end(), half.indices.begin(), half.indices.end());
    for (std::size_t t = 0; t < f; ++t) {
        out.indices.push_back(mirror_of[half.indices[3 * t]]);
        out.indices.push_back(mirror_of[half.indices[3 * t + 2]]);
        out.indices.push_back(mirror_of[half.indices[3 * t + 1]]);
    }
    return status::success();
}

/// The two planar charts: the skin side in u in [0, 0.5], the mirrored side
/// in [0.5, 1] as its mirror image (back of the head at u = 0 and u = 1, the
/// snouts meeting near u = 0.5); v runs up.
struct skin_uv_layout {
    double up_min = 0, forward_min = 0, scale = 1;
    float margin = 0.01f;

    glm::vec2 chart(const glm::vec3& p, const plane_frame& f, bool mirrored) const noexcept {
        const glm::dvec2 q = f.to_2d(p);
        const float u = float(margin + (q.y - forward_min) * scale);
        const float v = float(margin + (q.x - up_min) * scale);
        return mirrored ? glm::vec2(1.0f - u, v) : glm::vec2(u, v);
    }
};

/// Fit the charts to the points' projection (aspect kept).
inline skin_uv_layout fit_uv_layout(const vector<glm::vec3>& positions, const plane_frame& f, float margin = 0.01f) {
    skin_uv_layout l;
    l.margin = margin;
    double amin = std::numeric_limits<double>::max(), amax = -amin, bmin = amin, bmax = -amin;
    for (const glm::vec3& p : positions) {
        const glm::dvec2 q = f.to_2d(p);
        amin = std::min(amin, q.x), amax = std::max(amax, q.x);
        bmin = std::min(bmin, q.y), bmax = std::max(bmax, q.y);
    }
    const double ra = std::max(amax - amin, 1e-12), rb = std::max(bmax - bmin, 1e-12);
    l.up_min = amin;
    l.forward_min = bmin;
    l.scale = std::min((0.5 - 2.0 * margin) / rb, (1.0 - 2.0 * margin) / ra);
    return l;
}

/// Fill m.uvs (skin side chart for skin and midline vertices, mirrored chart
/// for mirrored ones) and seam_uvs (the mirrored chart's UV for every vertex;
/// it differs from m.uvs on the midline only).
inline void compute_skin_uvs(mesh& m, vector<glm::vec2>& seam_uvs, const vector<skin_side>& side, const plane_frame& f,
                             const skin_uv_layout& l) {
    m.uvs.resize(m.positions.size());
    seam_uvs.resize(m.positions.size());
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const bool mir = side[i] == skin_side::mirrored;
        m.uvs[i] = l.chart(m.positions[i], f, mir);
        seam_uvs[i] = side[i] == skin_side::midline ? l.chart(m.positions[i], f, true) : m.uvs[i];
    }
}

/// The texturing copy of a welded skin: every midline vertex used by a
/// triangle of the mirrored half gets a duplicate carrying its seam UV.
/// A triangle belongs to the mirrored half when any of its vertices does.
/// `remap` (optional) receives, per output vertex, the welded vertex index.
inline status split_uv_seam(mesh& out, const mesh& welded, const vector<skin_side>& side, const vector<glm::vec2>& seam_uvs,
                            vector<std::uint32_t>* remap = nullptr, const context& ctx = default_context()) {
    const std::size_t n = welded.positions.size();
    if (side.size() != n || seam_uvs.size() != n || welded.uvs.size() != n)
        return status::error(errc::invalid_argument, "split_uv_seam needs side, seam_uvs and uvs per vertex (%zu vertices)", n);
    out = welded;
    vector<std::uint32_t> dup = ctx.make_vector<std::uint32_t>(n, 0xFFFFFFFFu);
    if (remap) {
        remap->resize(n);
        for (std::size_t i = 0; i < n; ++i) (*remap)[i] = static_cast<std::uint32_t>(i);
    }
    for (std::size_t t = 0; t + 2 < out.indices.size(); t += 3) {
        bool mir = false;
        for (int k = 0; k < 3; ++k) mir |= side[out.indices[t + k]] == skin_side::mirrored;
        if (!mir) continue;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = out.indices[t + k];
            if (side[v] != skin_side::midline) continue;
            if (dup[v] == 0xFFFFFFFFu) {
                dup[v] = static_cast<std::uint32_t>(out.positions.size());
                out.positions.push_back(welded.positions[v]);
                out.uvs.push_back(seam_uvs[v]);
                if (welded.normals.size() == n) out.normals.push_back(welded.normals[v]);
                if (welded.regions.size() == n) out.regions.push_back(welded.regions[v]);
                if (remap) remap->push_back(v);
            }
            out.indices[t + k] = dup[v];
        }
    }
    return status::success();
}

PELT_NAMESPACE_END

#endif  // PELT_SKIN_MIRROR_STITCH_HPP
