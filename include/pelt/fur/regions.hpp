// pelt/fur/regions.hpp - fur that follows the skin's regions: a length
// factor, a colour tint and a mask value per skin vertex, from a table of
// styles matched on region names (short dark velvet on the nose, short fur
// on the muzzle, long fur on the neck, ...), blended across region borders,
// and faded out toward the rims of the skin's openings (eyes, mouth), so the
// bare skin is a narrow rim where the eyelids and lips meet the coat rather
// than whole regions.
//
// Per vertex v with style s(v) (the first style whose prefix starts v's
// region name; no match: length 1, tint 1, mask 1):
//   1. length, tint and mask start at s(v)'s values and are averaged with
//      their edge neighbours `smoothing` times (uniform Laplacian), so a
//      region border becomes a gradient a few rings wide;
//   2. with d(v) the distance to the nearest vertex of an opening rim (a
//      boundary loop most of whose vertices lie in regions named by
//      `opening_prefixes`), r = smoothstep(rim_bare, rim_bare + rim_ramp, d)
//      multiplies both the length and the mask: no fur within rim_bare of a
//      rim, full fur past rim_bare + rim_ramp.
// The outputs feed shell_options::length_scale, fur_texture_options::
// vertex_mask, and (painted with rasterize_vertex_colors) a tint for the
// strand map. Nothing here reads UVs: any atlas works.
//
// Cost: O(V + F) per smoothing pass, O(V R) for the rim distances (R rim
// vertices). Allocates the three per-vertex outputs and O(V + F) scratch.
#ifndef PELT_FUR_REGIONS_HPP
#define PELT_FUR_REGIONS_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/image.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/name.hpp"
#include "pelt/core/status.hpp"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

PELT_NAMESPACE_BEGIN

struct fur_region_style {
    const char* prefix = "";       ///< region names starting with this
    float length = 1.0f;           ///< factor on the fur length, [0, 4]
    glm::vec3 tint{1.0f};          ///< factor on the strand colour, each in [0, 1]
    float mask = 1.0f;             ///< 0: bare, 1: full fur
};

/// The built-in dog's coat: a dark velvet nose, short muzzle and mouth fur,
/// shorter fur around the eyes, long fur on the neck, darker on the skull.
inline const fur_region_style* default_fur_region_styles(std::size_t& count) noexcept {
    static const fur_region_style styles[] = {
        {"nose", 0.12f, {0.22f, 0.18f, 0.17f}, 1.0f},
        {"muzzle", 0.45f, {0.92f, 0.86f, 0.78f}, 1.0f},
        {"mouth", 0.35f, {0.85f, 0.78f, 0.70f}, 1.0f},
        {"jaw", 0.7f, {1.0f, 0.95f, 0.88f}, 1.0f},
        {"eye", 0.45f, {0.70f, 0.62f, 0.55f}, 1.0f},
        {"ear", 0.8f, {0.85f, 0.75f, 0.68f}, 1.0f},
        {"neck", 1.45f, {1.0f, 0.97f, 0.92f}, 1.0f},
        {"skull", 1.0f, {0.82f, 0.76f, 0.72f}, 1.0f},
    };
    count = sizeof(styles) / sizeof(styles[0]);
    return styles;
}

struct fur_layout_options {
    const fur_region_style* styles = nullptr;  ///< null: default_fur_region_styles
    std::size_t style_count = 0;
    const char* const* opening_prefixes = nullptr;  ///< null: {"eye", "mouth", "lip"}
    std::size_t opening_prefix_count = 0;
    float rim_bare = 0.0015f;  ///< no fur this close to an opening rim (mesh units), >= 0
    float rim_ramp = 0.004f;   ///< then fur grows to full over this distance, > 0
    int smoothing = 3;         ///< neighbour-averaging passes over the style values, 0..64
};

struct fur_layout {
    vector<float> length_scale;  ///< per vertex, for shell_options::length_scale
    vector<float> mask;          ///< per vertex in [0, 1], for fur_texture_options::vertex_mask
    vector<glm::vec3> tint;      ///< per vertex in [0, 1]^3, painted onto the strand map
    std::size_t rim_vertices = 0;  ///< vertices on the openings' rims

    explicit fur_layout(const context& ctx = default_context())
        : length_scale(ctx.allocator_for<float>()), mask(ctx.allocator_for<float>()),
          tint(ctx.allocator_for<glm::vec3>()) {}
};

namespace detail {
inline bool fur_name_starts(const name_string& name, const char* prefix) noexcept {
    return prefix && std::strncmp(name.c_str(), prefix, std::strlen(prefix)) == 0;
}
}  // namespace detail

/// The per-vertex fur layout of `skin` (positions, indices, one region label
/// per vertex naming `region_names`).
inline result<fur_layout> layout_fur(const mesh& skin, const name_string* region_names, std::size_t name_count,
                                     const fur_layout_options& o = {}, const context& ctx = default_context()) {
    const mesh_view view = view_of(skin);
    PELT_TRY(validate(view));
    const std::size_t nv = skin.vertex_count();
    if (skin.regions.size() != nv)
        return status::error(errc::invalid_argument, "the skin has %zu region labels for %zu vertices",
                             skin.regions.size(), nv);
    if (name_count > 0 && !region_names) return status::error(errc::invalid_argument, "region names are null");
    if (!(o.rim_bare >= 0.0f) || !std::isfinite(o.rim_bare) || !(o.rim_ramp > 0.0f) || !std::isfinite(o.rim_ramp))
        return status::error(errc::invalid_argument, "rim_bare (%g) must be >= 0 and rim_ramp (%g) > 0, both finite",
                             double(o.rim_bare), double(o.rim_ramp));
    if (o.smoothing < 0 || o.smoothing > 64)
        return status::error(errc::invalid_argument, "smoothing must lie in [0, 64], got %d", o.smoothing);
    std::size_t style_count = o.style_count;
    const fur_region_style* styles = o.styles ? o.styles : default_fur_region_styles(style_count);
    if (style_count > 0 && !styles) return status::error(errc::invalid_argument, "styles are null");
    for (std::size_t i = 0; i < style_count; ++i) {
        const fur_region_style& s = styles[i];
        const bool tint_ok = s.tint.x >= 0.0f && s.tint.x <= 1.0f && s.tint.y >= 0.0f && s.tint.y <= 1.0f &&
                             s.tint.z >= 0.0f && s.tint.z <= 1.0f;
        if (!(s.length >= 0.0f && s.length <= 4.0f) || !(s.mask >= 0.0f && s.mask <= 1.0f) || !tint_ok)
            return status::error(errc::invalid_argument,
                                 "fur style %zu ('%s'): length must lie in [0, 4], mask and tint in [0, 1]", i,
                                 s.prefix ? s.prefix : "");
    }
    static const char* const default_openings[] = {"eye", "mouth", "lip"};
    const char* const* openings = o.opening_prefixes ? o.opening_prefixes : default_openings;
    const std::size_t opening_count = o.opening_prefixes ? o.opening_prefix_count : 3;

    // Style per region label.
    vector<int> style_of = ctx.make_vector<int>(name_count, -1);
    vector<std::uint8_t> opening_label = ctx.make_vector<std::uint8_t>(name_count, std::uint8_t(0));
    for (std::size_t r = 0; r < name_count; ++r) {
        for (std::size_t i = 0; i < style_count && style_of[r] < 0; ++i)
            if (detail::fur_name_starts(region_names[r], styles[i].prefix)) style_of[r] = int(i);
        for (std::size_t i = 0; i < opening_count; ++i)
            if (detail::fur_name_starts(region_names[r], openings[i])) opening_label[r] = 1;
    }
    fur_layout out(ctx);
    out.length_scale.assign(nv, 1.0f);
    out.mask.assign(nv, 1.0f);
    out.tint.assign(nv, glm::vec3(1.0f));
    for (std::size_t v = 0; v < nv; ++v) {
        const region_id r = skin.regions[v];
        if (r >= name_count || style_of[r] < 0) continue;
        const fur_region_style& s = styles[style_of[r]];
        out.length_scale[v] = s.length;
        out.mask[v] = s.mask;
        out.tint[v] = s.tint;
    }
    // Smoothing over edges (each triangle edge once per side; uniform weights).
    if (o.smoothing > 0) {
        vector<float> acc = ctx.make_vector<float>(nv * 5, 0.0f);
        for (int pass = 0; pass < o.smoothing; ++pass) {
            std::fill(acc.begin(), acc.end(), 0.0f);
            vector<float> weight = ctx.make_vector<float>(nv, 0.0f);
            for (std::size_t k = 0; k + 2 < skin.indices.size(); k += 3)
                for (int j = 0; j < 3; ++j) {
                    const std::uint32_t a = skin.indices[k + std::size_t(j)], b = skin.indices[k + std::size_t((j + 1) % 3)];
                    const std::uint32_t ends[2][2] = {{a, b}, {b, a}};
                    for (const auto& e : ends) {
                        float* t = acc.data() + std::size_t(e[0]) * 5;
                        t[0] += out.length_scale[e[1]];
                        t[1] += out.mask[e[1]];
                        t[2] += out.tint[e[1]].x;
                        t[3] += out.tint[e[1]].y;
                        t[4] += out.tint[e[1]].z;
                        weight[e[0]] += 1.0f;
                    }
                }
            for (std::size_t v = 0; v < nv; ++v) {
                if (!(weight[v] > 0.0f)) continue;
                const float* t = acc.data() + v * 5;
                const float w = 1.0f / weight[v];
                out.length_scale[v] = 0.5f * out.length_scale[v] + 0.5f * t[0] * w;
                out.mask[v] = 0.5f * out.mask[v] + 0.5f * t[1] * w;
                out.tint[v] = 0.5f * out.tint[v] + 0.5f * glm::vec3(t[2], t[3], t[4]) * w;
            }
        }
    }
    // Openings: boundary loops most of whose vertices carry an opening label.
    boundary_loops loops(ctx);
    auto topo = analyze_topology(view, &loops, ctx);
    if (!topo) return topo.error();
    vector<glm::vec3> rim = ctx.make_vector<glm::vec3>();
    for (std::size_t l = 0; l < loops.size(); ++l) {
        std::size_t hits = 0;
        for (std::size_t k = 0; k < loops.loop_size(l); ++k) {
            const region_id r = skin.regions[loops.loop(l)[k]];
            hits += r < name_count && opening_label[r];
        }
        if (hits * 2 <= loops.loop_size(l)) continue;
        for (std::size_t k = 0; k < loops.loop_size(l); ++k) rim.push_back(skin.positions[loops.loop(l)[k]]);
    }
    out.rim_vertices = rim.size();
    if (!rim.empty()) {
        const float e0 = o.rim_bare, e1 = o.rim_bare + o.rim_ramp;
        for (std::size_t v = 0; v < nv; ++v) {
            float d2 = 3.4e38f;
            for (const glm::vec3& q : rim) {
                const glm::vec3 d = skin.positions[v] - q;
                d2 = std::min(d2, glm::dot(d, d));
            }
            const float t = std::min(1.0f, std::max(0.0f, (std::sqrt(d2) - e0) / (e1 - e0)));
            const float r = t * t * (3.0f - 2.0f * t);
            out.length_scale[v] *= r;
            out.mask[v] *= r;
        }
    }
    for (std::size_t v = 0; v < nv; ++v) {
        out.mask[v] = std::min(1.0f, std::max(0.0f, out.mask[v]));
        out.tint[v] = glm::clamp(out.tint[v], glm::vec3(0.0f), glm::vec3(1.0f));
    }
    return out;
}

/// Multiply the RGB of `target` by `tint` (same size; e.g. a strand map by a
/// tint painted with rasterize_vertex_colors). Alpha is kept.
inline status tint_rgb(image_rgba8& target, const image_rgba8& tint) {
    if (target.width != tint.width || target.height != tint.height || target.pixels.size() != tint.pixels.size())
        return status::error(errc::invalid_argument, "tint is %ux%u, the image %ux%u", tint.width, tint.height,
                             target.width, target.height);
    for (std::size_t i = 0; i + 3 < target.pixels.size(); i += 4)
        for (std::size_t k = 0; k < 3; ++k)
            target.pixels[i + k] = std::uint8_t((unsigned(target.pixels[i + k]) * unsigned(tint.pixels[i + k]) + 127u) / 255u);
    return status::success();
}

PELT_NAMESPACE_END

#endif  // PELT_FUR_REGIONS_HPP
