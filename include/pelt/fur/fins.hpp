// pelt/fur/fins.hpp - fins for shell fur silhouettes (Lengyel, Praun,
// Finkelstein, Hoppe 2001): one textured quad per skin edge, standing from
// the edge's root to the strand tips, faded in only near silhouettes where
// shells look thin.
//
// Geometry. Edge (a, b) with strand tips a' = p_a(1), b' = p_b(1) (shells.hpp)
// gives the quad a, b, b', a' (two triangles; draw double sided); with
// fin_options::extend, the quad reaches a seeded way past a and b along the
// edge (its tips extrapolated the same way). UV: u runs
// along the edge, u = u0 + |b - a| / texture_length (u0 a seeded offset per
// fin so neighbours differ), v = 0 at the root and 1 at the tip.
//
// Fade. Each fin vertex carries the unit normals n0, n1 of the two skin
// triangles sharing the edge (n1 = n0 on a boundary). With the unit vector v
// from the fin toward the eye and the edge normal e = normalize(n0 + n1):
//     silhouette = dot(n0, v) * dot(n1, v) <= 0
//     fade       = silhouette ? 1 : clamp(1 - |dot(e, v)| / fade_width, 0, 1)
// and the engine multiplies the fin's alpha by fade (fin_fade below is the
// reference). Fins of edges whose strands are shorter than
// min_length_fraction of the fur length at both ends (bare regions) are left
// out, and so are those of edges along fin_options::skip_plane.
//
// Fin texture (RGBA8, top row = root): seeded strands that taper from root to
// tip and slant a little, drawn over transparent texels.
//
// Cost: O(F log F) to pair edges with their triangles, O(E) fins; fin texture
// O(W H + S H r). Allocates the fin mesh (4 vertices and 6 indices per fin), the
// normal pairs, and sort scratch of 3 F keys.
#ifndef PELT_FUR_FINS_HPP
#define PELT_FUR_FINS_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/image.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/random.hpp"
#include "pelt/core/status.hpp"
#include "pelt/fur/opacity.hpp"
#include "pelt/fur/shells.hpp"

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

PELT_NAMESPACE_BEGIN

struct fin_options {
    float texture_length = 0.0f;     ///< edge length that spans u in [0, 1]; 0: the mean edge length
    float min_length_fraction = 0.05f;  ///< skip fins shorter than this fraction of the fur length at both ends
    bool boundary_edges = true;      ///< also grow fins on boundary edges
    std::uint64_t seed = 1;          ///< u offsets
    /// Fins of edges along this plane (dot(xyz, p) + w = 0; a zero xyz turns
    /// it off) are left out: both ends within plane_band times the mean edge
    /// length of it, and the edge's direction at most plane_max_sine off the
    /// plane (|dot(unit edge, unit normal)| <= plane_max_sine). Chains of fins
    /// along a plane curve, seen along the plane, stack into an opaque line;
    /// the midline of a mirrored skin and the rows of edges beside it are
    /// such chains.
    glm::vec4 skip_plane{0.0f};
    /// Each end of a fin reaches past its vertex by a seeded fraction in
    /// [0, extend] of the edge (root and tip alike), so the fins around a
    /// vertex overlap and their borders do not line up: a row of vertices in a
    /// plane seen along it (a mirrored skin's midline) would otherwise show
    /// as a line of fin borders. 0: fins end at their vertices.
    float extend = 0.0f;
    float plane_band = 0.05f;
    float plane_max_sine = 1.0f;
};

struct fin_set {
    mesh fins;                      ///< 4 vertices, 2 triangles per fin (normals: skin normals)
    vector<glm::vec3> normal0;      ///< per fin vertex: first face normal of the edge
    vector<glm::vec3> normal1;      ///< per fin vertex: second face normal (= normal0 on boundaries)
    vector<std::uint32_t> edges;    ///< 2 skin vertex ids per fin

    explicit fin_set(const context& ctx = default_context())
        : fins(ctx), normal0(ctx.allocator_for<glm::vec3>()), normal1(ctx.allocator_for<glm::vec3>()),
          edges(ctx.allocator_for<std::uint32_t>()) {}
    std::size_t fin_count() const noexcept { return edges.size() / 2; }
};

/// The fade factor of the top of this file; view_dir points from the fin to the eye.
inline float fin_fade(const glm::vec3& n0, const glm::vec3& n1, const glm::vec3& view_dir, float fade_width) noexcept {
    const float d0 = glm::dot(n0, view_dir), d1 = glm::dot(n1, view_dir);
    if (d0 * d1 <= 0.0f) return 1.0f;
    const glm::vec3 s = n0 + n1;
    const float len = glm::length(s);
    if (!(len > 0.0f) || !(fade_width > 0.0f)) return 0.0f;
    const float f = 1.0f - std::fabs(glm::dot(s / len, view_dir)) / fade_width;
    return std::min(1.0f, std::max(0.0f, f));
}

namespace detail {
struct fin_edge_key {
    std::uint32_t lo, hi, face;
    bool operator<(const fin_edge_key& o) const noexcept {
        if (lo != o.lo) return lo < o.lo;
        if (hi != o.hi) return hi < o.hi;
        return face < o.face;
    }
};
}  // namespace detail

inline result<fin_set> build_fins(const mesh_view& skin, const shell_set& shells, const fin_options& o = {},
                                  const context& ctx = default_context()) {
    PELT_TRY(validate(skin));
    if (shells.vertex_count() != skin.vertex_count())
        return status::error(errc::invalid_argument, "shell set has %zu vertices, the skin %zu", shells.vertex_count(),
                             skin.vertex_count());
    if (!std::isfinite(o.texture_length) || o.texture_length < 0.0f)
        return status::error(errc::invalid_argument, "fin texture_length must be finite and >= 0, got %g",
                             double(o.texture_length));
    if (!std::isfinite(o.min_length_fraction) || o.min_length_fraction < 0.0f)
        return status::error(errc::invalid_argument, "min_length_fraction must be finite and >= 0");
    if (!std::isfinite(o.skip_plane.x) || !std::isfinite(o.skip_plane.y) || !std::isfinite(o.skip_plane.z) ||
        !std::isfinite(o.skip_plane.w) || !std::isfinite(o.plane_band) || o.plane_band < 0.0f ||
        !(o.plane_max_sine >= 0.0f && o.plane_max_sine <= 1.0f))
        return status::error(errc::invalid_argument,
                             "skip_plane must be finite, plane_band finite and >= 0, plane_max_sine in [0, 1]");
    if (!(o.extend >= 0.0f && o.extend <= 1.0f))
        return status::error(errc::invalid_argument, "fin extend must lie in [0, 1], got %g", double(o.extend));
    const std::size_t nf = skin.triangle_count();
    if (nf > (std::size_t(1) << 28)) return status::error(errc::out_of_memory, "skin has too many triangles for fins");

    vector<glm::vec3> face_n = ctx.make_vector<glm::vec3>(nf);
    for (std::size_t t = 0; t < nf; ++t) {
        const glm::uvec3 f = skin.triangle(t);
        const glm::vec3 c = glm::cross(skin.positions[f.y] - skin.positions[f.x], skin.positions[f.z] - skin.positions[f.x]);
        const float l = glm::length(c);
        face_n[t] = l > 0.0f ? c / l : glm::vec3(0.0f);
    }
    vector<detail::fin_edge_key> keys = ctx.make_vector<detail::fin_edge_key>();
    keys.reserve(3 * nf);
    double total_length = 0.0;
    for (std::size_t t = 0; t < nf; ++t) {
        const glm::uvec3 f = skin.triangle(t);
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = f[k], b = f[(k + 1) % 3];
            if (a == b) continue;
            keys.push_back({std::min(a, b), std::max(a, b), std::uint32_t(t)});
        }
    }
    std::sort(keys.begin(), keys.end());
    std::size_t unique_edges = 0;
    for (std::size_t i = 0; i < keys.size();) {
        std::size_t j = i;
        while (j < keys.size() && keys[j].lo == keys[i].lo && keys[j].hi == keys[i].hi) ++j;
        total_length += glm::length(skin.positions[keys[i].hi] - skin.positions[keys[i].lo]);
        ++unique_edges;
        i = j;
    }
    const float tex_len = o.texture_length > 0.0f ? o.texture_length
                                                   : float(unique_edges ? total_length / double(unique_edges) : 1.0);
    const float min_len = o.min_length_fraction * shells.length;
    const glm::vec3 plane_n(o.skip_plane);
    const float plane_len = glm::length(plane_n);
    const bool skip_plane = plane_len > 0.0f;
    const float plane_tol = o.plane_band * tex_len;
    auto in_band = [&](std::uint32_t v) {
        return std::fabs(glm::dot(plane_n, skin.positions[v]) + o.skip_plane.w) / plane_len <= plane_tol;
    };
    auto along_plane = [&](std::uint32_t a, std::uint32_t b) {
        if (!in_band(a) || !in_band(b)) return false;
        const glm::vec3 d = skin.positions[b] - skin.positions[a];
        const float len = glm::length(d);
        return !(len > 0.0f) || std::fabs(glm::dot(d, plane_n)) <= o.plane_max_sine * len * plane_len;
    };

    fin_set out(ctx);
    out.fins.positions.reserve(4 * unique_edges);
    out.fins.normals.reserve(4 * unique_edges);
    out.fins.uvs.reserve(4 * unique_edges);
    out.normal0.reserve(4 * unique_edges);
    out.normal1.reserve(4 * unique_edges);
    out.fins.indices.reserve(6 * unique_edges);
    splitmix64 rng(splitmix64_stream_seed(o.seed, 7));
    splitmix64 extend_rng(splitmix64_stream_seed(o.seed, 8));
    for (std::size_t i = 0; i < keys.size();) {
        std::size_t j = i;
        while (j < keys.size() && keys[j].lo == keys[i].lo && keys[j].hi == keys[i].hi) ++j;
        const detail::fin_edge_key& k = keys[i];
        const bool boundary = (j - i) == 1;
        const glm::vec3 n0 = face_n[k.face];
        const glm::vec3 m1 = boundary ? n0 : face_n[keys[i + 1].face];  // non-manifold: the first two faces
        i = j;
        if (boundary && !o.boundary_edges) continue;
        const std::uint32_t a = k.lo, b = k.hi;
        const glm::vec3 ta = shells.offsets[a] + shells.droops[a], tb = shells.offsets[b] + shells.droops[b];
        if (glm::length(shells.offsets[a]) <= min_len && glm::length(shells.offsets[b]) <= min_len) continue;
        if (skip_plane && along_plane(a, b)) continue;
        glm::vec3 pa = skin.positions[a], pb = skin.positions[b];
        glm::vec3 fa = ta, fb = tb;  // strand vectors at the fin's ends
        if (o.extend > 0.0f) {
            const float s0 = -o.extend * extend_rng.next_float(), s1 = 1.0f + o.extend * extend_rng.next_float();
            const glm::vec3 e = pb - pa, et = tb - ta;
            pa = skin.positions[a] + s0 * e;
            pb = skin.positions[a] + s1 * e;
            fa = ta + s0 * et;
            fb = ta + s1 * et;
        }
        const float u0 = rng.next_float();
        const float u1 = u0 + glm::length(pb - pa) / tex_len;
        const std::uint32_t base = std::uint32_t(out.fins.positions.size());
        const glm::vec3 pos[4] = {pa, pb, pb + fb, pa + fa};
        const glm::vec2 uv[4] = {{u0, 0.0f}, {u1, 0.0f}, {u1, 1.0f}, {u0, 1.0f}};
        const std::uint32_t sv[4] = {a, b, b, a};
        for (int q = 0; q < 4; ++q) {
            out.fins.positions.push_back(pos[q]);
            glm::vec3 n = skin.normals.empty() ? glm::normalize(n0 + m1) : skin.normals[sv[q]];
            if (!detail::fur_finite(n)) n = n0;
            out.fins.normals.push_back(n);
            out.fins.uvs.push_back(uv[q]);
            out.normal0.push_back(n0);
            out.normal1.push_back(m1);
        }
        const std::uint32_t idx[6] = {base, base + 1, base + 2, base, base + 2, base + 3};
        out.fins.indices.insert(out.fins.indices.end(), idx, idx + 6);
        out.edges.push_back(a);
        out.edges.push_back(b);
    }
    return out;
}

inline result<fin_set> build_fins(const mesh& skin, const shell_set& shells, const fin_options& o = {},
                                  const context& ctx = default_context()) {
    return build_fins(view_of(skin), shells, o, ctx);
}

struct fin_texture_options {
    std::uint32_t width = 256, height = 128;
    std::uint64_t seed = 1;
    strand_coat overcoat{0.35f, 1.0f, 0.35f, 1.5f, 0.8f, {0.62f, 0.45f, 0.28f}, 0.2f};  ///< density per texel column
    strand_coat undercoat{0.6f, 0.5f, 0.4f, 1.0f, 0.6f, {0.42f, 0.30f, 0.19f}, 0.15f};
    float slant = 3.0f;        ///< max sideways drift of a strand from root to tip, texels
    float root_shadow = 0.55f; ///< color factor at the root, rising linearly to 1 at the tip
    std::uint32_t max_size = default_max_image_size;
};

/// The fin texture: row 0 is the root (v = 0), the last row the tip.
inline result<image_rgba8> make_fin_texture(const fin_texture_options& o, const context& ctx = default_context()) {
    PELT_TRY(check_image_size(o.width, o.height, o.max_size));
    PELT_TRY(detail::check_coat(o.overcoat, "fin overcoat"));
    PELT_TRY(detail::check_coat(o.undercoat, "fin undercoat"));
    if (!std::isfinite(o.slant) || std::fabs(o.slant) > 1e4f)
        return status::error(errc::invalid_argument, "fin slant must be finite (within +-1e4 texels)");
    if (!detail::fur_finite01(o.root_shadow))
        return status::error(errc::invalid_argument, "fin root_shadow must lie in [0, 1]");
    const double columns = double(o.width);
    if (double(o.overcoat.density + o.undercoat.density) * columns > 1e7)
        return status::error(errc::out_of_memory, "fin texture strand count exceeds 1e7; lower the densities");
    image_rgba8 img(ctx);
    PELT_TRY(resize_image(img, o.width, o.height, 4, std::uint8_t(0), o.max_size));
    const strand_coat* coats[2] = {&o.undercoat, &o.overcoat};
    for (int c = 0; c < 2; ++c) {
        const strand_coat& coat = *coats[c];
        splitmix64 rng(splitmix64_stream_seed(o.seed, 10 + std::uint64_t(c)));
        const std::size_t count = std::size_t(std::floor(double(coat.density) * columns + 0.5));
        for (std::size_t s = 0; s < count; ++s) {
            const float x0 = rng.next_float() * float(o.width);
            const float hs = coat.length * (1.0f - coat.length_jitter * rng.next_float());
            const float drift = o.slant * (2.0f * rng.next_float() - 1.0f);
            const float b = 1.0f + coat.color_jitter * (2.0f * rng.next_float() - 1.0f);
            const float rows = hs * float(o.height);
            for (std::uint32_t y = 0; y < o.height && float(y) + 0.5f <= rows; ++y) {
                const float t = (float(y) + 0.5f) / rows;  // 0 root .. 1 tip
                const float r = coat.radius * (1.0f - coat.taper * t);
                const float cx = x0 + drift * t * t;
                const float shade = (o.root_shadow + (1.0f - o.root_shadow) * (float(y) + 0.5f) / float(o.height)) * b;
                const std::int64_t xa = std::int64_t(std::ceil(cx - r - 0.5f)), xb = std::int64_t(std::floor(cx + r - 0.5f));
                for (std::int64_t x = xa; x <= xb; ++x) {
                    std::uint8_t* p = img.at(detail::fur_wrap(x, o.width), y);
                    p[0] = detail::fur_to_byte(coat.color.x * shade);
                    p[1] = detail::fur_to_byte(coat.color.y * shade);
                    p[2] = detail::fur_to_byte(coat.color.z * shade);
                    p[3] = 255;
                }
            }
        }
    }
    return img;
}

PELT_NAMESPACE_END

#endif  // PELT_FUR_FINS_HPP
