// pelt/geometry/uv_raster.hpp - per-vertex colours painted into texture
// space: every triangle of a mesh rasterized at its UVs with its vertex
// colours interpolated (barycentric, texel centres), then dilated across
// UV seams so bilinear and mipmapped lookups near a chart's edge read the
// chart's own colours. Used for region-coloured skin and fur tints; the UVs
// are taken from the mesh as given, whatever atlas made them.
//
// UV convention (glTF): texel (x, y), top row first, covers
// u in [x/W, (x+1)/W), v in [y/H, (y+1)/H). Overlapping triangles: the
// later one wins. Texels no triangle covers and dilation does not reach
// keep `background`.
//
// Cost: O(W H + sum of the triangles' UV bounding boxes) plus O(padding W H)
// for the dilation. Allocates the image (4 W H bytes) and a W H coverage
// mask through the context.
#ifndef PELT_GEOMETRY_UV_RASTER_HPP
#define PELT_GEOMETRY_UV_RASTER_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/image.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

PELT_NAMESPACE_BEGIN

struct uv_raster_options {
    std::uint32_t width = 1024, height = 1024;
    std::uint32_t padding = 4;               ///< texels of dilation past the charts' edges, <= 64
    glm::vec3 background{0.0f};              ///< colour of texels outside every chart
    std::uint32_t max_size = default_max_image_size;
};

/// Paint `colors` (one linear-ish RGB in [0, 1] per vertex of `m`) into `out`
/// (RGBA8, alpha 255) at the mesh's UVs.
inline status rasterize_vertex_colors(image_rgba8& out, const mesh_view& m, const glm::vec3* colors,
                                      const uv_raster_options& o = {}, const context& ctx = default_context()) {
    PELT_TRY(validate(m));
    if (m.uvs.size() != m.vertex_count())
        return status::error(errc::invalid_mesh, "the mesh has %zu UVs for %zu vertices: colours are painted at the UVs",
                             m.uvs.size(), m.vertex_count());
    if (!colors && m.vertex_count() > 0) return status::error(errc::invalid_argument, "vertex colours are null");
    if (o.padding > 64) return status::error(errc::invalid_argument, "padding %u exceeds 64 texels", o.padding);
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        const glm::vec3 c = colors[v];
        if (!(c.x >= 0.0f && c.x <= 1.0f && c.y >= 0.0f && c.y <= 1.0f && c.z >= 0.0f && c.z <= 1.0f))
            return status::error(errc::invalid_argument, "colour of vertex %zu is outside [0, 1] (or NaN)", v);
        const glm::vec2 t = m.uvs[v];
        if (!std::isfinite(t.x) || !std::isfinite(t.y) || std::fabs(t.x) > 1e6f || std::fabs(t.y) > 1e6f)
            return status::error(errc::invalid_mesh, "UV %zu is not finite or is beyond +-1e6", v);
    }
    const glm::vec3 bg = o.background;
    if (!(bg.x >= 0.0f && bg.x <= 1.0f && bg.y >= 0.0f && bg.y <= 1.0f && bg.z >= 0.0f && bg.z <= 1.0f))
        return status::error(errc::invalid_argument, "background colour is outside [0, 1]");
    PELT_TRY(resize_image(out, o.width, o.height, 4, std::uint8_t(255), o.max_size));
    const std::uint32_t w = o.width, h = o.height;
    auto byte = [](float v) { return std::uint8_t(std::min(255.0f, std::max(0.0f, v * 255.0f + 0.5f))); };
    vector<std::uint8_t> covered = ctx.make_vector<std::uint8_t>(std::size_t(w) * h, std::uint8_t(0));
    for (std::size_t tri = 0; tri < m.triangle_count(); ++tri) {
        const std::uint32_t f[3] = {m.indices[3 * tri], m.indices[3 * tri + 1], m.indices[3 * tri + 2]};
        glm::vec2 p[3];
        for (int k = 0; k < 3; ++k) p[k] = glm::vec2(m.uvs[f[k]].x * float(w) - 0.5f, m.uvs[f[k]].y * float(h) - 0.5f);
        const float area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[1].y - p[0].y) * (p[2].x - p[0].x);
        if (!(std::fabs(area) > 1e-12f)) continue;
        const float inv = 1.0f / area;
        const float minx = std::max(0.0f, std::min({p[0].x, p[1].x, p[2].x}));
        const float maxx = std::min(float(w - 1), std::max({p[0].x, p[1].x, p[2].x}));
        const float miny = std::max(0.0f, std::min({p[0].y, p[1].y, p[2].y}));
        const float maxy = std::min(float(h - 1), std::max({p[0].y, p[1].y, p[2].y}));
        if (!(minx <= maxx && miny <= maxy)) continue;
        const glm::vec3 c0 = colors[f[0]], c1 = colors[f[1]], c2 = colors[f[2]];
        for (std::int64_t y = std::int64_t(std::ceil(miny)); y <= std::int64_t(std::floor(maxy)); ++y)
            for (std::int64_t x = std::int64_t(std::ceil(minx)); x <= std::int64_t(std::floor(maxx)); ++x) {
                const glm::vec2 q{static_cast<float>(x), static_cast<float>(y)};
                const float b1 = ((q.x - p[0].x) * (p[2].y - p[0].y) - (q.y - p[0].y) * (p[2].x - p[0].x)) * inv;
                const float b2 = ((p[1].x - p[0].x) * (q.y - p[0].y) - (p[1].y - p[0].y) * (q.x - p[0].x)) * inv;
                const float b0 = 1.0f - b1 - b2;
                const float eps = -1e-4f;
                if (b0 < eps || b1 < eps || b2 < eps) continue;
                const glm::vec3 c = b0 * c0 + b1 * c1 + b2 * c2;
                std::uint8_t* px = out.at(std::uint32_t(x), std::uint32_t(y));
                px[0] = byte(c.x);
                px[1] = byte(c.y);
                px[2] = byte(c.z);
                covered[std::size_t(y) * w + std::size_t(x)] = 1;
            }
    }
    // Dilation: an uncovered texel takes the mean of its covered 4-neighbours.
    vector<std::uint8_t> next = ctx.make_vector<std::uint8_t>();
    for (std::uint32_t pass = 0; pass < o.padding; ++pass) {
        next.assign(covered.begin(), covered.end());
        bool changed = false;
        for (std::uint32_t y = 0; y < h; ++y)
            for (std::uint32_t x = 0; x < w; ++x) {
                if (covered[std::size_t(y) * w + x]) continue;
                unsigned sum[3] = {0, 0, 0}, n = 0;
                const std::int64_t nb[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
                for (const auto& d : nb) {
                    const std::int64_t nx = std::int64_t(x) + d[0], ny = std::int64_t(y) + d[1];
                    if (nx < 0 || ny < 0 || nx >= std::int64_t(w) || ny >= std::int64_t(h)) continue;
                    if (covered[std::size_t(ny) * w + std::size_t(nx)] != 1) continue;
                    const std::uint8_t* q = out.at(std::uint32_t(nx), std::uint32_t(ny));
                    for (int k = 0; k < 3; ++k) sum[k] += q[k];
                    ++n;
                }
                if (!n) continue;
                std::uint8_t* px = out.at(x, y);
                for (int k = 0; k < 3; ++k) px[k] = std::uint8_t((sum[k] + n / 2) / n);
                next[std::size_t(y) * w + x] = 2;  // covered from this pass on
                changed = true;
            }
        for (std::uint8_t& c : next)
            if (c == 2) c = 1;
        covered.swap(next);
        if (!changed) break;
    }
    const std::uint8_t b[3] = {byte(bg.x), byte(bg.y), byte(bg.z)};
    for (std::size_t i = 0; i < covered.size(); ++i)
        if (!covered[i])
            for (int k = 0; k < 3; ++k) out.pixels[4 * i + std::size_t(k)] = b[k];
    return status::success();
}

PELT_NAMESPACE_END

#endif  // PELT_GEOMETRY_UV_RASTER_HPP
