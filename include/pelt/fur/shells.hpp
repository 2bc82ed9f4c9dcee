// pelt/fur/shells.hpp - shell fur geometry: a stack of N displaced copies of
// the skin (Lengyel, Praun, Finkelstein, Hoppe 2001, "Real-time fur over
// arbitrary surfaces"; stacked shells thresholded per layer after Papaioannou
// 2002, as used by the anatomy-guided skinning method).
//
// The shells share the skin's topology: every engine can draw all of them from
// the skin's index buffer. Two outputs:
//   * per-vertex offset and droop vectors plus per-layer parameters (height
//     fraction, opacity threshold, shadow factor) for a vertex shader, and
//   * per-layer positions written into engine buffers through vec3_out_view.
//
// Strand shape. For vertex v with unit normal n, comb direction c (the global
// comb direction, or the per-vertex direction field when given), comb
// strength s, fur length L (times an optional per-vertex length scale k):
//     t      = c - n (n.c)                 tangent part of the comb direction
//     d      = normalize(n + s t)          strand direction at the root
//     offset = k L d
//     g'     = g - n min(0, n.g)           gravity without its part into the skin
//     droop  = k L w g'                    w = gravity strength
//     p(h)   = x + h offset + h^2 droop    point at height fraction h in [0, 1]
// so without gravity shell i sits exactly at height L i / N along d, and
// gravity bends the strand as a parabola whose sag grows with h^2.
//
// Layers. Shell i (1-based, stored at index i - 1) has
//     height    h_i = i / N
//     threshold t_i = (i - 1/2) / N        a texel with strand height H shows iff H >= t_i
//     shadow    s_i = mix(root_shadow, 1, h_i) * mix(ao_root, 1, h_i^ao_exponent)
// (darkening of lower layers for hair-over-skin shadowing, times an ambient
// occlusion ramp).
//
// Level of detail: M < N layers chosen as i_k = ceil(k N / M), k = 1..M (the
// outermost shell N is always kept, so the silhouette keeps its length), each
// with threshold (i_(k-1) + 1/2) / N (i_0 = 0): a kept shell now stands for the
// whole slab above the previous kept one, so every strand that reaches half a
// full-detail slab above it shows there. The innermost kept shell keeps the
// full set's base coverage (threshold 1/2N) and the top coverage is unchanged.
// With M = N this is the full set.
//
// Cost: O(V) time for the vectors (O(V + F) when normals are computed), O(V)
// per written layer. Allocates the offset/droop vectors (2 V vec3) and the
// layer table through the context.
#ifndef PELT_FUR_SHELLS_HPP
#define PELT_FUR_SHELLS_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

PELT_NAMESPACE_BEGIN

/// Largest shell count pelt builds (the paper uses 8-32).
constexpr std::size_t max_fur_layers = 256;

struct shell_options {
    std::size_t layers = 16;          ///< N, 1..max_fur_layers
    float length = 0.01f;             ///< L, fur length in mesh units, > 0
    glm::vec3 comb_direction{0.0f};   ///< c, global comb direction (any length); zero: along the normal
    float comb_strength = 0.0f;       ///< s, >= 0; s = 1 tilts a strand 45 degrees for a tangent unit c
    vec3_view direction_field;        ///< optional per-vertex comb direction; replaces comb_direction
    glm::vec3 gravity{0.0f, -1.0f, 0.0f};  ///< g
    float gravity_strength = 0.0f;    ///< w, >= 0; droop at the tip in units of L
    const float* length_scale = nullptr;   ///< optional per-vertex length factor k (>= 0), e.g. 0 on bare regions
    float root_shadow = 0.55f;        ///< shadow factor of a layer at the root (0..1)
    float ao_root = 0.7f;             ///< ambient occlusion factor at the root (0..1)
    float ao_exponent = 1.5f;         ///< AO ramp exponent, > 0
};

/// Per-layer parameters for a renderer.
struct fur_layer {
    float height = 0.0f;     ///< h, fraction of the fur length
    float threshold = 0.0f;  ///< opacity threshold: strand heights >= threshold show
    float shadow = 1.0f;     ///< color factor (hair-over-skin shadow times AO)
};

/// The shells: base mesh (the engine keeps it) + per-vertex vectors + layers.
struct shell_set {
    vector<glm::vec3> offsets;  ///< per vertex: k L d
    vector<glm::vec3> droops;   ///< per vertex: k L w g'
    vector<fur_layer> layers;   ///< N entries, innermost first
    float length = 0.0f;

    explicit shell_set(const context& ctx = default_context())
        : offsets(ctx.allocator_for<glm::vec3>()), droops(ctx.allocator_for<glm::vec3>()),
          layers(ctx.allocator_for<fur_layer>()) {}

    std::size_t vertex_count() const noexcept { return offsets.size(); }
    std::size_t layer_count() const noexcept { return layers.size(); }
    /// p(h) = x + h offset + h^2 droop.
    glm::vec3 position(const glm::vec3& base, std::size_t vertex, float h) const noexcept {
        return base + h * offsets[vertex] + (h * h) * droops[vertex];
    }
    /// Strand tangent dp/dh (not normalized).
    glm::vec3 tangent(std::size_t vertex, float h) const noexcept {
        return offsets[vertex] + (2.0f * h) * droops[vertex];
    }
};

namespace detail {
inline bool fur_finite(const glm::vec3& v) noexcept {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
inline bool fur_finite01(float v) noexcept { return std::isfinite(v) && v >= 0.0f && v <= 1.0f; }
}  // namespace detail

/// The layer table alone (heights, thresholds, shadows) for N layers.
inline status make_fur_layers(vector<fur_layer>& out, const shell_options& o) {
    if (o.layers == 0)
        return status::error(errc::invalid_argument, "fur needs at least one shell layer (layers = 0)");
    if (o.layers > max_fur_layers)
        return status::error(errc::invalid_argument, "fur has %zu shell layers, more than the limit of %zu", o.layers,
                             max_fur_layers);
    if (!detail::fur_finite01(o.root_shadow) || !detail::fur_finite01(o.ao_root))
        return status::error(errc::invalid_argument, "root_shadow (%g) and ao_root (%g) must lie in [0, 1]",
                             double(o.root_shadow), double(o.ao_root));
    if (!(o.ao_exponent > 0.0f) || !std::isfinite(o.ao_exponent))
        return status::error(errc::invalid_argument, "ao_exponent must be finite and > 0, got %g", double(o.ao_exponent));
    out.resize(o.layers);
    const float n = float(o.layers);
    for (std::size_t i = 1; i <= o.layers; ++i) {
        fur_layer& l = out[i - 1];
        l.height = float(i) / n;
        l.threshold = (float(i) - 0.5f) / n;
        const float shadow = o.root_shadow + (1.0f - o.root_shadow) * l.height;
        const float ao = o.ao_root + (1.0f - o.ao_root) * std::pow(l.height, o.ao_exponent);
        l.shadow = shadow * ao;
    }
    return status::success();
}

/// Per-vertex length factors from region labels: `bare_value` (default 0: no
/// fur) on the listed bare regions, 1 elsewhere; for shell_options::length_scale.
inline status fur_length_scale_from_regions(vector<float>& out, const region_id* regions, std::size_t count,
                                            const region_id* bare, std::size_t bare_count, float bare_value = 0.0f) {
    if (count > 0 && !regions) return status::error(errc::invalid_argument, "region labels are null");
    if (bare_count > 0 && !bare) return status::error(errc::invalid_argument, "bare region list is null");
    if (!std::isfinite(bare_value) || bare_value < 0.0f)
        return status::error(errc::invalid_argument, "bare_value must be finite and >= 0, got %g", double(bare_value));
    out.assign(count, 1.0f);
    for (std::size_t v = 0; v < count; ++v)
        for (std::size_t k = 0; k < bare_count; ++k)
            if (regions[v] == bare[k]) {
                out[v] = bare_value;
                break;
            }
    return status::success();
}

/// Build the shell vectors and layers for a skin given through a view. Normals
/// are computed (area weighted) when the view has none.
inline result<shell_set> build_shells(const mesh_view& skin, const shell_options& o,
                                      const context& ctx = default_context()) {
    PELT_TRY(validate(skin));
    if (!std::isfinite(o.length) || !(o.length > 0.0f))
        return status::error(errc::invalid_argument, "fur length must be finite and > 0, got %g", double(o.length));
    if (!std::isfinite(o.comb_strength) || o.comb_strength < 0.0f)
        return status::error(errc::invalid_argument, "comb_strength must be finite and >= 0, got %g",
                             double(o.comb_strength));
    if (!std::isfinite(o.gravity_strength) || o.gravity_strength < 0.0f)
        return status::error(errc::invalid_argument, "gravity_strength must be finite and >= 0, got %g",
                             double(o.gravity_strength));
    if (!detail::fur_finite(o.comb_direction) || !detail::fur_finite(o.gravity))
        return status::error(errc::invalid_argument, "comb_direction and gravity must be finite");
    const std::size_t nv = skin.vertex_count();
    if (!o.direction_field.empty() && o.direction_field.size() != nv)
        return status::error(errc::invalid_argument, "direction field has %zu vectors for %zu skin vertices",
                             o.direction_field.size(), nv);

    shell_set s(ctx);
    s.length = o.length;
    PELT_TRY(make_fur_layers(s.layers, o));

    vector<glm::vec3> computed = ctx.make_vector<glm::vec3>();
    if (skin.normals.empty()) {
        computed.resize(nv);
        auto out = vec3_out_view::make(computed.data(), nv);
        if (!out) return out.error();
        PELT_TRY(compute_vertex_normals(*out, skin, ctx));
    }
    const float g_len = glm::length(o.gravity);
    const glm::vec3 g = g_len > 0.0f ? o.gravity / g_len : glm::vec3(0.0f);

    s.offsets.resize(nv);
    s.droops.resize(nv);
    for (std::size_t v = 0; v < nv; ++v) {
        glm::vec3 n = skin.normals.empty() ? computed[v] : skin.normals[v];
        if (!detail::fur_finite(n))
            return status::error(errc::invalid_mesh, "skin normal %zu is not finite (NaN or Inf)", v);
        const float nl = glm::length(n);
        float k = 1.0f;
        if (o.length_scale) {
            k = o.length_scale[v];
            if (!std::isfinite(k) || k < 0.0f)
                return status::error(errc::invalid_argument, "length_scale[%zu] = %g; it must be finite and >= 0", v,
                                     double(k));
        }
        if (!(nl > 1e-12f)) {  // unreferenced or degenerate vertex: no fur
            s.offsets[v] = glm::vec3(0.0f);
            s.droops[v] = glm::vec3(0.0f);
            continue;
        }
        n /= nl;
        glm::vec3 c = o.comb_direction;
        if (!o.direction_field.empty()) {
            c = o.direction_field[v];
            if (!detail::fur_finite(c))
                return status::error(errc::invalid_argument, "direction field vector %zu is not finite", v);
        }
        const glm::vec3 t = c - n * glm::dot(n, c);
        const glm::vec3 d = glm::normalize(n + o.comb_strength * t);  // |n + s t| >= 1: t is orthogonal to n
        s.offsets[v] = (k * o.length) * d;
        const glm::vec3 gp = g - n * std::min(0.0f, glm::dot(n, g));
        s.droops[v] = (k * o.length * o.gravity_strength) * gp;
    }
    return s;
}

/// pelt::mesh overload (uses its normals when present).
inline result<shell_set> build_shells(const mesh& skin, const shell_options& o, const context& ctx = default_context()) {
    return build_shells(view_of(skin), o, ctx);
}

/// Positions at any height fraction h in [0, 1] (e.g. for LOD or animation).
inline status write_shell_positions_at(const vec3_out_view& out, const mesh_view& skin, const shell_set& s, float h) {
    if (skin.vertex_count() != s.vertex_count())
        return status::error(errc::invalid_argument, "skin has %zu vertices, the shell set was built for %zu",
                             skin.vertex_count(), s.vertex_count());
    if (out.size() < s.vertex_count())
        return status::error(errc::invalid_argument, "output view holds %zu positions, %zu are needed", out.size(),
                             s.vertex_count());
    if (!detail::fur_finite01(h))
        return status::error(errc::invalid_argument, "shell height fraction %g is outside [0, 1]", double(h));
    for (std::size_t v = 0; v < s.vertex_count(); ++v) out.set(v, s.position(skin.positions[v], v, h));
    return status::success();
}

/// Write the positions of layer `layer` (0-based, height layers[layer].height)
/// into an engine buffer of at least V elements.
inline status write_shell_positions(const vec3_out_view& out, const mesh_view& skin, const shell_set& s,
                                    std::size_t layer) {
    if (layer >= s.layer_count())
        return status::error(errc::invalid_argument, "layer %zu requested, the shell set has %zu layers", layer,
                             s.layer_count());
    return write_shell_positions_at(out, skin, s, s.layers[layer].height);
}

/// All N layers into one engine buffer of N * V positions (layer-major:
/// layer i's vertex v at i * V + v), e.g. one vertex buffer for all shells
/// with a base-vertex offset per draw.
inline status write_all_shell_positions(const vec3_out_view& out, const mesh_view& skin, const shell_set& s) {
    if (skin.vertex_count() != s.vertex_count())
        return status::error(errc::invalid_argument, "skin has %zu vertices, the shell set was built for %zu",
                             skin.vertex_count(), s.vertex_count());
    const std::size_t nv = s.vertex_count();
    if (out.size() < nv * s.layer_count())
        return status::error(errc::invalid_argument, "output view holds %zu positions, %zu layers x %zu are needed",
                             out.size(), s.layer_count(), nv);
    for (std::size_t i = 0; i < s.layer_count(); ++i) {
        const float h = s.layers[i].height;
        for (std::size_t v = 0; v < nv; ++v) out.set(i * nv + v, s.position(skin.positions[v], v, h));
    }
    return status::success();
}

/// Layer `layer` as a pelt::mesh: shell positions, the skin's normals (or the
/// computed ones), UVs and indices (the same topology).
inline status make_shell_mesh(mesh& out, const mesh_view& skin, const shell_set& s, std::size_t layer,
                              const context& ctx = default_context()) {
    PELT_TRY(assign(out, skin));
    auto pv = vec3_out_view::make(out.positions.data(), out.positions.size());
    if (!pv) return pv.error();
    PELT_TRY(write_shell_positions(*pv, skin, s, layer));
    if (out.normals.empty()) {
        out.normals.resize(out.positions.size());
        auto nv = vec3_out_view::make(out.normals.data(), out.normals.size());
        if (!nv) return nv.error();
        PELT_TRY(compute_vertex_normals(*nv, skin, ctx));
    }
    return status::success();
}

/// A subset of layers for level of detail (see the top of this file).
struct fur_lod {
    vector<std::uint32_t> layers;  ///< 0-based indices into shell_set::layers, innermost first
    vector<fur_layer> params;      ///< same height and shadow, widened threshold

    explicit fur_lod(const context& ctx = default_context())
        : layers(ctx.allocator_for<std::uint32_t>()), params(ctx.allocator_for<fur_layer>()) {}
};

inline result<fur_lod> select_lod_layers(const vector<fur_layer>& all, std::size_t count,
                                         const context& ctx = default_context()) {
    const std::size_t n = all.size();
    if (n == 0) return status::error(errc::invalid_argument, "cannot select LOD layers from an empty layer table");
    if (count == 0 || count > n)
        return status::error(errc::invalid_argument, "LOD layer count %zu must lie in [1, %zu]", count, n);
    fur_lod lod(ctx);
    std::size_t previous = 0;
    for (std::size_t k = 1; k <= count; ++k) {
        const std::size_t i = (k * n + count - 1) / count;  // ceil(k N / M), 1-based
        const fur_layer& src = all[i - 1];
        fur_layer p = src;
        p.threshold = (float(previous) + 0.5f) / float(n);
        previous = i;
        lod.layers.push_back(std::uint32_t(i - 1));
        lod.params.push_back(p);
    }
    return lod;
}

/// A suggested layer count for a viewing distance: N at or inside
/// `full_detail_distance`, falling as full_detail_distance / distance, never
/// below `min_layers` (clamped to [1, N]).
inline std::size_t lod_layer_count(std::size_t layers, float distance, float full_detail_distance,
                                   std::size_t min_layers = 4) noexcept {
    if (layers == 0) return 0;
    min_layers = std::max<std::size_t>(1, std::min(min_layers, layers));
    if (!(distance > full_detail_distance) || !(full_detail_distance > 0.0f)) return layers;
    const double m = std::ceil(double(layers) * double(full_detail_distance) / double(distance));
    return std::max(min_layers, std::min(layers, std::size_t(m)));
}

PELT_NAMESPACE_END

#endif  // PELT_FUR_SHELLS_HPP
