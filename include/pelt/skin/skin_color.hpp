// pelt/skin/skin_color.hpp - the skin's base colour by region: a colour per
// region (matched on region-name prefixes: a darker muzzle, darker skin
// around the eyes, a pinker ear root, a dark nose), blended across region
// borders by neighbour averaging, and painted into texture space at the
// skin's UVs (rasterize_vertex_colors). The wrinkle runtime embosses its
// furrows into this map, so the furrows have tone to darken and lighten.
//
// Cost: O(V + F) per smoothing pass plus the rasterization (see
// pelt/geometry/uv_raster.hpp). Allocates the per-vertex colours, O(V)
// scratch and the image through the context.
#ifndef PELT_SKIN_SKIN_COLOR_HPP
#define PELT_SKIN_SKIN_COLOR_HPP

#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/image.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/name.hpp"
#include "pelt/core/status.hpp"
#include "pelt/geometry/uv_raster.hpp"

#include <glm/vec3.hpp>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <string>

PELT_NAMESPACE_BEGIN

struct skin_region_color {
    const char* prefix = "";
    glm::vec3 color{0.8f, 0.63f, 0.54f};
};

struct skin_color_options {
    glm::vec3 base{0.80f, 0.63f, 0.54f};        ///< regions no entry names
    const skin_region_color* regions = nullptr;  ///< null: the built-in dog's table
    std::size_t region_count = 0;
    int smoothing = 4;                           ///< neighbour-averaging passes, 0..64
    uv_raster_options raster{};                  ///< size and padding of the map
};

inline const skin_region_color* default_skin_region_colors(std::size_t& count) noexcept {
    static const skin_region_color table[] = {
        {"nose", {0.22f, 0.17f, 0.16f}},   {"muzzle", {0.70f, 0.52f, 0.47f}}, {"mouth", {0.62f, 0.42f, 0.40f}},
        {"lip", {0.45f, 0.30f, 0.30f}},    {"jaw", {0.74f, 0.57f, 0.50f}},    {"eye", {0.52f, 0.38f, 0.35f}},
        {"ear", {0.90f, 0.60f, 0.57f}},    {"neck", {0.83f, 0.67f, 0.58f}},
    };
    count = sizeof(table) / sizeof(table[0]);
    return table;
}

/// One colour per skin vertex from its region label.
inline status skin_vertex_colors(vector<glm::vec3>& out, const mesh& skin, const name_string* region_names,
                                 std::size_t name_count, const skin_color_options& o = {},
                                 const context& ctx = default_context()) {
    const std::size_t nv = skin.vertex_count();
    if (!skin.regions.empty() && skin.regions.size() != nv)
        return status::error(errc::invalid_argument, "the skin has %zu region labels for %zu vertices",
                             skin.regions.size(), nv);
    if (name_count > 0 && !region_names) return status::error(errc::invalid_argument, "region names are null");
    if (o.smoothing < 0 || o.smoothing > 64)
        return status::error(errc::invalid_argument, "smoothing must lie in [0, 64], got %d", o.smoothing);
    std::size_t count = o.region_count;
    const skin_region_color* table = o.regions ? o.regions : default_skin_region_colors(count);
    auto in01 = [](const glm::vec3& c) {
        return c.x >= 0.0f && c.x <= 1.0f && c.y >= 0.0f && c.y <= 1.0f && c.z >= 0.0f && c.z <= 1.0f;
    };
    if (!in01(o.base)) return status::error(errc::invalid_argument, "base skin colour is outside [0, 1]");
    for (std::size_t i = 0; i < count; ++i)
        if (!in01(table[i].color))
            return status::error(errc::invalid_argument, "skin colour %zu ('%s') is outside [0, 1]", i,
                                 table[i].prefix ? table[i].prefix : "");
    vector<glm::vec3> by_label = ctx.make_vector<glm::vec3>(name_count, o.base);
    for (std::size_t r = 0; r < name_count; ++r)
        for (std::size_t i = 0; i < count; ++i)
            if (table[i].prefix && std::strncmp(region_names[r].c_str(), table[i].prefix, std::strlen(table[i].prefix)) == 0) {
                by_label[r] = table[i].color;
                break;
            }
    out.assign(nv, o.base);
    for (std::size_t v = 0; v < nv && !skin.regions.empty(); ++v)
        if (skin.regions[v] < name_count) out[v] = by_label[skin.regions[v]];
    vector<glm::vec3> sum = ctx.make_vector<glm::vec3>(nv);
    vector<float> weight = ctx.make_vector<float>(nv);
    for (int pass = 0; pass < o.smoothing; ++pass) {
        std::fill(sum.begin(), sum.end(), glm::vec3(0.0f));
        std::fill(weight.begin(), weight.end(), 0.0f);
        for (std::size_t k = 0; k + 2 < skin.indices.size(); k += 3)
            for (int j = 0; j < 3; ++j) {
                const std::uint32_t a = skin.indices[k + std::size_t(j)], b = skin.indices[k + std::size_t((j + 1) % 3)];
                if (a >= nv || b >= nv) return status::error(errc::invalid_mesh, "skin index out of range");
                sum[a] += out[b];
                sum[b] += out[a];
                weight[a] += 1.0f;
                weight[b] += 1.0f;
            }
        for (std::size_t v = 0; v < nv; ++v)
            if (weight[v] > 0.0f) out[v] = 0.5f * out[v] + 0.5f * sum[v] / weight[v];
    }
    return status::success();
}

/// The base colour map (RGBA8) of `skin` by region, painted at its UVs.
inline status paint_skin_base_color(image_rgba8& out, const mesh& skin, const name_string* region_names,
                                    std::size_t name_count, const skin_color_options& o = {},
                                    const context& ctx = default_context()) {
    vector<glm::vec3> colors = ctx.make_vector<glm::vec3>();
    PELT_TRY(skin_vertex_colors(colors, skin, region_names, name_count, o, ctx));
    uv_raster_options ro = o.raster;
    ro.background = o.base;
    return rasterize_vertex_colors(out, view_of(skin), colors.data(), ro, ctx);
}

PELT_NAMESPACE_END

#endif  // PELT_SKIN_SKIN_COLOR_HPP
