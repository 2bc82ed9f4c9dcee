// pelt/fur/opacity.hpp - the shells' opacity maps: a seeded strand map,
// per-layer thresholded RGBA8 layer textures, the fur mask from skin regions,
// and the shadow approximation (Papaioannou 2002 as described by the
// anatomy-guided skinning method: fewer texels survive the threshold toward
// the tips, lower layers are darkened, and a displaced copy of the layer
// above is drawn into each layer as its shadow; plus an AO ramp).
//
// Strand map (one RGBA8 image): each texel holds the color of the tallest
// strand covering it (RGB) and that strand's height there as a fraction of the
// fur length (A, 0 = no strand). A strand is a cone-like tuft: center c, root
// radius R (texels), height hs, taper T; its radius at height h is
// R (1 - T h / hs), so a texel at distance d from c is covered up to
//     H(d) = min(hs, hs (1 - d / R) / T)       (H = hs when T = 0).
// Roots are stratified over 32 x 32 texel tiles (each tile gets its expected
// share density x area, the fraction drawn at random); per tile the undercoat
// (dense, short) is drawn first, then the overcoat (sparse, long), from the
// tile's own splitmix64 stream of the seed, so a seed reproduces the map bit
// for bit on every platform and with any job system (bands of tiles run in a
// fixed phase order). The profile H(d) is tabulated over (d/R)^2. The map
// tiles (strands wrap around the edges). A texel keeps the tallest strand
// (the first one drawn on ties).
//
// Surface strand map (make_surface_strand_map): the same coats with their
// roots sampled on a skin, triangle by triangle (area-weighted, each
// triangle's own streams of the seed), and every texel of the skin's texel
// map taking the tallest strand within reach of its surface point. A UV seam
// then cuts nothing: a strand that straddles it is drawn into both charts,
// and the coat is continuous across the seam.
//
// Layer i then shows a texel iff A >= byte threshold of t_i (shells.hpp), so
// its coverage can only fall with height; a shader can do the same test on the
// strand map alone (fur.frag in examples/fur_shader). make_layer_textures bakes
// the N layer textures from one pass that finds, per texel, how many layers
// its strand (and its shifted shadow caster) reaches, then writes all layers block
// of rows by block of rows (in parallel over blocks): a texel whose strand ends
// below layer i is transparent there, unless the strand map shifted by the
// shadow offset reaches layer i + 1, in which case it is a translucent dark
// shadow texel (the displaced copy); strand texels are multiplied by the
// layer's shadow factor.
//
// Fur mask (image_f32 in [0, 1]): skin triangles rasterized in UV space with
// per-vertex values 0 on bare regions (eyes, lips, nose, mouth, ...) and 1
// elsewhere, interpolated, min over overlapping triangles, dilated by a few
// texels across UV seams; uncovered texels are 0. apply_fur_mask scales strand
// heights by the mask (nearest sampling, any mask size), so a user-painted
// mask simply replaces the rasterized one; mask 0 leaves no strand texel.
//
// UV convention (glTF): texel (x, y), top row first, covers
// u in [x/W, (x+1)/W), v in [y/H, (y+1)/H).
//
// Cost: strand map O(W H + S R^2) for S strands; mask O(W H + sum of triangle
// UV bounding boxes); layer textures O(N W H). Allocates the images through
// the context (strand map 4 W H bytes, mask 4 W H bytes, layers 4 N W H, plus
// 4 W H bytes of per-texel layer counts while baking); update_fur_textures
// and the image-output overloads reuse the caller's buffers.
#ifndef PELT_FUR_OPACITY_HPP
#define PELT_FUR_OPACITY_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/image.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/name.hpp"
#include "pelt/core/random.hpp"
#include "pelt/core/status.hpp"
#include "pelt/fur/shells.hpp"
#include "pelt/geometry/texel_map.hpp"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

PELT_NAMESPACE_BEGIN

/// One coat of strands.
struct strand_coat {
    float density = 0.03f;   ///< expected strand roots per texel, >= 0
    float length = 1.0f;     ///< tallest strand height, fraction of the fur length, (0, 1]
    float length_jitter = 0.35f;  ///< heights uniform in [length (1 - jitter), length], [0, 1]
    float radius = 1.3f;     ///< root radius in texels, (0, 64]
    float taper = 0.7f;      ///< tip radius = radius (1 - taper), [0, 1)
    glm::vec3 color{0.62f, 0.45f, 0.28f};  ///< linear-ish RGB in [0, 1]
    float color_jitter = 0.2f;    ///< per-strand brightness jitter, [0, 1]
};

struct strand_map_options {
    std::uint32_t width = 1024, height = 1024;
    std::uint64_t seed = 1;
    strand_coat overcoat{};
    strand_coat undercoat{0.2f, 0.55f, 0.4f, 1.0f, 0.6f, {0.42f, 0.30f, 0.19f}, 0.15f};
    std::uint32_t max_size = default_max_image_size;   ///< per side
    std::size_t max_strands = std::size_t(1) << 24;    ///< both coats together
    /// Dense underfur at the roots, [0, 1): every texel whose strands end below
    /// this height (a fraction of the fur length) is raised to it, in the
    /// undercoat's colour darkened by root_shade. The shells below base_height
    /// are then opaque wherever fur grows: the skin shows only where the mask
    /// takes the fur away. 0 keeps the gaps between strands.
    float base_height = 0.0f;
    float root_shade = 0.7f;  ///< colour factor of the underfur texels, [0, 1]
};

namespace detail {
inline status check_coat(const strand_coat& c, const char* name) {
    if (!std::isfinite(c.density) || c.density < 0.0f)
        return status::error(errc::invalid_argument, "%s density must be finite and >= 0, got %g", name,
                             double(c.density));
    if (!std::isfinite(c.length) || !(c.length > 0.0f) || c.length > 1.0f)
        return status::error(errc::invalid_argument, "%s length must lie in (0, 1] (a fraction of the fur length), got %g",
                             name, double(c.length));
    if (!fur_finite01(c.length_jitter) || !fur_finite01(c.color_jitter))
        return status::error(errc::invalid_argument, "%s length_jitter (%g) and color_jitter (%g) must lie in [0, 1]",
                             name, double(c.length_jitter), double(c.color_jitter));
    if (!std::isfinite(c.radius) || !(c.radius > 0.0f) || c.radius > 64.0f)
        return status::error(errc::invalid_argument, "%s radius must lie in (0, 64] texels, got %g", name,
                             double(c.radius));
    if (!std::isfinite(c.taper) || c.taper < 0.0f || !(c.taper < 1.0f))
        return status::error(errc::invalid_argument, "%s taper must lie in [0, 1), got %g", name, double(c.taper));
    if (!fur_finite01(c.color.x) || !fur_finite01(c.color.y) || !fur_finite01(c.color.z))
        return status::error(errc::invalid_argument, "%s color components must lie in [0, 1]", name);
    return status::success();
}

inline std::uint8_t fur_to_byte(float v) noexcept {
    v = std::min(1.0f, std::max(0.0f, v));
    return std::uint8_t(v * 255.0f + 0.5f);
}

inline std::uint32_t fur_wrap(std::int64_t i, std::uint32_t n) noexcept {
    const std::int64_t m = i % std::int64_t(n);
    return std::uint32_t(m < 0 ? m + n : m);
}

constexpr std::uint32_t fur_tile = 32;  // strands are generated tile by tile, so splats stay in cache

struct coat_profile {
    static constexpr int lut_size = 1024;
    float profile[lut_size + 1];  // H / hs = min(1, (1 - d / R) / T) over (d / R)^2
    float to_lut;
    explicit coat_profile(const strand_coat& c) noexcept {
        for (int i = 0; i <= lut_size; ++i) {
            const float d = std::sqrt(float(i) / float(lut_size));
            profile[i] = c.taper > 0.0f ? std::min(1.0f, (1.0f - d) / c.taper) : 1.0f;
        }
        to_lut = float(lut_size) / (c.radius * c.radius);
    }
};

/// Splat the strands of one coat rooted in tile [tx0, tx1) x [ty0, ty1).
inline void splat_tile(image_rgba8& img, const strand_coat& c, const coat_profile& lut, std::uint32_t tx0,
                       std::uint32_t ty0, std::uint32_t tx1, std::uint32_t ty1, splitmix64& rng) {
    const std::uint32_t w = img.width, h = img.height;
    const float r = c.radius, r2 = c.radius * c.radius;
    const double expected = double(c.density) * double(tx1 - tx0) * double(ty1 - ty0);
    std::size_t count = std::size_t(expected);
    if (rng.next_float() < float(expected - double(count))) ++count;
    const float tw = float(tx1 - tx0), th = float(ty1 - ty0);
    for (std::size_t s = 0; s < count; ++s) {
        const float cx = float(tx0) + rng.next_float() * tw, cy = float(ty0) + rng.next_float() * th;
        const float hs = c.length * (1.0f - c.length_jitter * rng.next_float());
        const float b = 1.0f + c.color_jitter * (2.0f * rng.next_float() - 1.0f);
        const std::uint8_t col[3] = {fur_to_byte(c.color.x * b), fur_to_byte(c.color.y * b), fur_to_byte(c.color.z * b)};
        const float hs255 = hs * 255.0f;
        // Texel centers (x + 0.5, y + 0.5) within distance R of (cx, cy).
        const std::int64_t y0 = std::int64_t(std::ceil(cy - r - 0.5f)), y1 = std::int64_t(std::floor(cy + r - 0.5f));
        for (std::int64_t y = y0; y <= y1; ++y) {
            const float dy = float(y) + 0.5f - cy;
            const float dy2 = dy * dy;
            if (dy2 > r2) continue;
            const float half = std::sqrt(r2 - dy2);
            const std::int64_t x0 = std::int64_t(std::ceil(cx - half - 0.5f)), x1 = std::int64_t(std::floor(cx + half - 0.5f));
            const std::uint32_t yw = (y >= 0 && y < std::int64_t(h)) ? std::uint32_t(y) : fur_wrap(y, h);
            std::uint8_t* row = img.pixels.data() + std::size_t(yw) * w * 4;
            for (std::int64_t x = x0; x <= x1; ++x) {
                const float dx = float(x) + 0.5f - cx;
                const int li = std::min(coat_profile::lut_size, int((dx * dx + dy2) * lut.to_lut));
                const std::uint8_t a = std::uint8_t(std::min(255.0f, hs255 * lut.profile[li] + 0.5f));
                const std::uint32_t xw = (x >= 0 && x < std::int64_t(w)) ? std::uint32_t(x) : fur_wrap(x, w);
                std::uint8_t* p = row + std::size_t(xw) * 4;
                if (a > p[3]) {
                    p[0] = col[0];
                    p[1] = col[1];
                    p[2] = col[2];
                    p[3] = a;
                }
            }
        }
    }
}
}  // namespace detail

/// The strand map into `out`, reusing its memory: RGB = strand color, A = strand
/// height (see the top).
inline status make_strand_map(image_rgba8& out, const strand_map_options& o, const context& ctx = default_context()) {
    PELT_TRY(check_image_size(o.width, o.height, o.max_size));
    PELT_TRY(detail::check_coat(o.overcoat, "overcoat"));
    PELT_TRY(detail::check_coat(o.undercoat, "undercoat"));
    if (!(o.base_height >= 0.0f && o.base_height < 1.0f))
        return status::error(errc::invalid_argument, "base_height must lie in [0, 1), got %g", double(o.base_height));
    if (!detail::fur_finite01(o.root_shade))
        return status::error(errc::invalid_argument, "root_shade must lie in [0, 1], got %g", double(o.root_shade));
    const double texels = double(o.width) * double(o.height);
    const double under = double(o.undercoat.density) * texels, over = double(o.overcoat.density) * texels;
    if (under + over > double(o.max_strands))
        return status::error(errc::out_of_memory,
                             "%.0f strands requested (density x %ux%u texels), more than max_strands = %zu; lower the "
                             "densities",
                             under + over, o.width, o.height, o.max_strands);
    if (under + over < 1.0)
        return status::error(errc::degenerate_input, "both coats give no strand on %ux%u texels: raise a density",
                             o.width, o.height);
    PELT_TRY(resize_image(out, o.width, o.height, 4, std::uint8_t(0), o.max_size));
    const detail::coat_profile under_lut(o.undercoat), over_lut(o.overcoat);
    // Tile by tile (stratified roots: each tile gets its expected share of
    // strands), undercoat then overcoat; each tile has its own random stream.
    // Bands of band_tiles tile rows (160 texels, more than a strand's reach of
    // 2 x 64 + 1) run in parallel in phases: even bands, odd bands, then the
    // last band when the count is odd (it touches band 0 across the wrap). The
    // order is fixed, so the map is the same with or without a job system.
    const std::uint32_t tiles_x = (o.width + detail::fur_tile - 1) / detail::fur_tile;
    const std::uint32_t tiles_y = (o.height + detail::fur_tile - 1) / detail::fur_tile;
    constexpr std::uint32_t band_tiles = 5;
    const std::uint32_t bands = (tiles_y + band_tiles - 1) / band_tiles;
    auto run_band = [&](std::uint32_t band) {
        for (std::uint32_t ty = band * band_tiles; ty < std::min(tiles_y, (band + 1) * band_tiles); ++ty)
            for (std::uint32_t tx = 0; tx < tiles_x; ++tx) {
                const std::uint32_t x0 = tx * detail::fur_tile, y0 = ty * detail::fur_tile;
                const std::uint32_t x1 = std::min(o.width, x0 + detail::fur_tile);
                const std::uint32_t y1 = std::min(o.height, y0 + detail::fur_tile);
                const std::uint64_t tile = std::uint64_t(ty) * tiles_x + tx;
                splitmix64 under_rng(splitmix64_stream_seed(o.seed, 2 * tile));
                splitmix64 over_rng(splitmix64_stream_seed(o.seed, 2 * tile + 1));
                detail::splat_tile(out, o.undercoat, under_lut, x0, y0, x1, y1, under_rng);
                detail::splat_tile(out, o.overcoat, over_lut, x0, y0, x1, y1, over_rng);
            }
    };
    const bool odd_tail = bands > 1 && bands % 2 == 1;
    const std::uint32_t paired = odd_tail ? bands - 1 : bands;  // bands [0, paired) alternate
    for (std::uint32_t phase = 0; phase < 2; ++phase) {
        const std::size_t n = (paired + 1 - phase) / 2;
        parallel_for(ctx, n, 1, [&](std::size_t begin, std::size_t end) {
            for (std::size_t k = begin; k < end; ++k) run_band(std::uint32_t(2 * k + phase));
        });
    }
    if (odd_tail) run_band(bands - 1);
    if (o.base_height > 0.0f) {
        const std::uint8_t base = std::max<std::uint8_t>(1, detail::fur_to_byte(o.base_height));
        const std::uint8_t col[3] = {detail::fur_to_byte(o.undercoat.color.x * o.root_shade),
                                     detail::fur_to_byte(o.undercoat.color.y * o.root_shade),
                                     detail::fur_to_byte(o.undercoat.color.z * o.root_shade)};
        parallel_for(ctx, o.height, 64, [&](std::size_t begin, std::size_t end) {
            for (std::size_t y = begin; y < end; ++y) {
                std::uint8_t* p = out.at(0, std::uint32_t(y));
                for (std::uint32_t x = 0; x < o.width; ++x, p += 4)
                    if (p[3] < base) {
                        p[0] = col[0];
                        p[1] = col[1];
                        p[2] = col[2];
                        p[3] = base;
                    }
            }
        });
    }
    return status::success();
}

inline result<image_rgba8> make_strand_map(const strand_map_options& o, const context& ctx = default_context()) {
    image_rgba8 img(ctx);
    PELT_TRY(make_strand_map(img, o, ctx));
    return img;
}

// ---------------------------------------------------------------------------
// Strands rooted on the surface

/// One strand rooted on the skin (make_surface_strands).
struct surface_strand {
    glm::vec3 root{0.0f};    ///< surface point
    glm::vec3 normal{0.0f};  ///< unit normal of the root's triangle (0 when it has no area)
    std::uint32_t triangle = 0;
    float radius = 0.0f;     ///< root radius in the skin's units
    float height = 0.0f;     ///< fraction of the fur length
    std::uint8_t color[3] = {0, 0, 0};
    std::uint8_t coat = 0;   ///< 0 undercoat, 1 overcoat
};

/// Texels per unit of length of `skin`'s UV layout on a width x height
/// texture: sqrt(UV area in texels / surface area). 0 when either is 0.
inline double surface_texel_scale(const mesh_view& skin, std::uint32_t width, std::uint32_t height) noexcept {
    double uv_area = 0.0, area = 0.0;
    for (std::size_t t = 0; t < skin.triangle_count(); ++t) {
        const glm::uvec3 f = skin.triangle(t);
        const glm::dvec3 a(skin.positions[f.x]), b(skin.positions[f.y]), c(skin.positions[f.z]);
        const glm::dvec3 e1 = b - a, e2 = c - a;
        const glm::dvec3 n(e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x);
        area += 0.5 * std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
        const glm::dvec2 ua(skin.uvs[f.x]), ub(skin.uvs[f.y]), uc(skin.uvs[f.z]);
        uv_area += 0.5 * std::fabs((ub.x - ua.x) * (uc.y - ua.y) - (ub.y - ua.y) * (uc.x - ua.x)) * double(width) *
                   double(height);
    }
    return area > 0.0 && uv_area > 0.0 && std::isfinite(area) && std::isfinite(uv_area) ? std::sqrt(uv_area / area) : 0.0;
}

/// Roots of both coats sampled on the surface of `skin`: each triangle gets
/// its expected share of strands, density x its area in texels (area x
/// texels_per_unit^2), the fraction drawn at random, from the triangle's own
/// splitmix64 streams of the seed (undercoat then overcoat, uniform
/// barycentric positions), so a seed reproduces the strands bit for bit.
/// Radii are the coats' texel radii divided by texels_per_unit. Strands are
/// listed triangle by triangle, each triangle's undercoat first.
inline status make_surface_strands(vector<surface_strand>& out, const mesh_view& skin, const strand_map_options& o,
                                   double texels_per_unit) {
    PELT_TRY(validate(skin));
    PELT_TRY(detail::check_coat(o.overcoat, "overcoat"));
    PELT_TRY(detail::check_coat(o.undercoat, "undercoat"));
    if (!(texels_per_unit > 0.0) || !std::isfinite(texels_per_unit))
        return status::error(errc::invalid_argument, "texels per unit must be positive and finite, got %g",
                             texels_per_unit);
    const double s2 = texels_per_unit * texels_per_unit;
    double total = 0.0;
    for (std::size_t t = 0; t < skin.triangle_count(); ++t) {
        const glm::uvec3 f = skin.triangle(t);
        const glm::vec3 a = skin.positions[f.x];
        const glm::vec3 n = glm::cross(skin.positions[f.y] - a, skin.positions[f.z] - a);
        total += 0.5 * double(glm::length(n)) * s2 * (double(o.undercoat.density) + double(o.overcoat.density));
    }
    if (!std::isfinite(total) || total > double(o.max_strands))
        return status::error(errc::out_of_memory,
                             "%.0f strands requested (density x the skin's area in texels), more than max_strands = "
                             "%zu; lower the densities",
                             total, o.max_strands);
    if (total < 1.0)
        return status::error(errc::degenerate_input, "both coats give no strand on the skin: raise a density");
    out.clear();
    out.reserve(std::size_t(total * 1.05) + 64);
    const strand_coat* coats[2] = {&o.undercoat, &o.overcoat};
    for (std::size_t t = 0; t < skin.triangle_count(); ++t) {
        const glm::uvec3 f = skin.triangle(t);
        const glm::vec3 a = skin.positions[f.x], e1 = skin.positions[f.y] - a, e2 = skin.positions[f.z] - a;
        const glm::vec3 n = glm::cross(e1, e2);
        const float len = glm::length(n);
        const glm::vec3 unit = len > 0.0f ? n / len : glm::vec3(0.0f);
        const double texel_area = 0.5 * double(len) * s2;
        for (std::uint8_t k = 0; k < 2; ++k) {
            const strand_coat& c = *coats[k];
            splitmix64 rng(splitmix64_stream_seed(o.seed, 2 * std::uint64_t(t) + k));
            const double expected = double(c.density) * texel_area;
            std::size_t count = std::size_t(expected);
            if (rng.next_float() < float(expected - double(count))) ++count;
            for (std::size_t i = 0; i < count; ++i) {
                float r1 = rng.next_float(), r2 = rng.next_float();
                if (r1 + r2 > 1.0f) {
                    r1 = 1.0f - r1;
                    r2 = 1.0f - r2;
                }
                surface_strand st;
                st.root = a + r1 * e1 + r2 * e2;
                st.normal = unit;
                st.triangle = std::uint32_t(t);
                st.radius = float(double(c.radius) / texels_per_unit);
                st.height = c.length * (1.0f - c.length_jitter * rng.next_float());
                const float b = 1.0f + c.color_jitter * (2.0f * rng.next_float() - 1.0f);
                st.color[0] = detail::fur_to_byte(c.color.x * b);
                st.color[1] = detail::fur_to_byte(c.color.y * b);
                st.color[2] = detail::fur_to_byte(c.color.z * b);
                st.coat = k;
                out.push_back(st);
            }
        }
    }
    return status::success();
}

/// The strand map of strands rooted on the surface of `skin` (see
/// make_surface_strands; its texel radii are converted with
/// surface_texel_scale). Every texel of the skin's texel map (the charts and
/// a gutter `gutter` texels wide, texel_map.hpp) shows the tallest strand
/// whose root lies within the strand's radius of the texel's surface point
/// (straight-line distance; strands rooted on a triangle facing away, normal
/// dot < 0, are ignored), at the height of the cone profile H(d) of the top,
/// ties going to the strand listed first. A strand near a UV seam is thus
/// drawn into every chart it overlaps: both sides of the seam show the same
/// strands, and the coat has no parting there. Texels outside the texel map
/// are transparent black; base_height raises the mapped texels as in
/// make_strand_map. Needs a layout whose charts do not overlap (an
/// overlapping texel shows the first triangle's surface point). Per texel
/// independent (parallel over rows): the same map with any job system.
///
/// Cost: O(T) for the roots, O(S log S) to bin them in a 3D grid of cells
/// the size of the largest radius, O(W H g) for the texel map and O(texels
/// x 27 cells) to gather. Allocates the texel map (16 bytes per texel), the
/// strands and the grid through the context.
inline status make_surface_strand_map(image_rgba8& out, const mesh_view& skin, const strand_map_options& o,
                                      std::uint32_t gutter = 2, const context& ctx = default_context()) {
    PELT_TRY(check_image_size(o.width, o.height, o.max_size));
    PELT_TRY(validate(skin));
    if (skin.uvs.empty()) return status::error(errc::invalid_mesh, "the skin has no UVs: a strand map needs them");
    if (!(o.base_height >= 0.0f && o.base_height < 1.0f))
        return status::error(errc::invalid_argument, "base_height must lie in [0, 1), got %g", double(o.base_height));
    if (!detail::fur_finite01(o.root_shade))
        return status::error(errc::invalid_argument, "root_shade must lie in [0, 1], got %g", double(o.root_shade));
    const double scale = surface_texel_scale(skin, o.width, o.height);
    if (!(scale > 0.0))
        return status::error(errc::degenerate_input, "the skin has no surface or no UV area: no strand can be placed");
    vector<surface_strand> strands = ctx.make_vector<surface_strand>();
    PELT_TRY(make_surface_strands(strands, skin, o, scale));
    texel_map map(ctx);
    PELT_TRY(build_texel_map(map, skin, o.width, o.height, gutter, ctx));
    PELT_TRY(resize_image(out, o.width, o.height, 4, std::uint8_t(0), o.max_size));
    std::fill(out.pixels.begin(), out.pixels.end(), std::uint8_t(0));

    // Bin the roots in cells of the largest radius, sorted by (cell, index);
    // an open-addressing table maps a cell to its run.
    float cell = 0.0f;
    glm::vec3 lo(3.4e38f);
    for (const surface_strand& s : strands) {
        cell = std::max(cell, s.radius);
        lo = glm::min(lo, s.root);
    }
    const glm::vec3 origin = lo - glm::vec3(2.0f * cell);
    constexpr std::int64_t axis_cells = std::int64_t(1) << 20;
    auto cell_of = [&](const glm::vec3& p, std::int64_t& ix, std::int64_t& iy, std::int64_t& iz) {
        ix = std::int64_t(std::floor((p.x - origin.x) / cell));
        iy = std::int64_t(std::floor((p.y - origin.y) / cell));
        iz = std::int64_t(std::floor((p.z - origin.z) / cell));
    };
    auto key_of = [](std::int64_t ix, std::int64_t iy, std::int64_t iz) {
        return (std::uint64_t(ix) << 42) | (std::uint64_t(iy) << 21) | std::uint64_t(iz);
    };
    vector<std::uint64_t> keys = ctx.make_vector<std::uint64_t>(strands.size());
    vector<std::uint32_t> order = ctx.make_vector<std::uint32_t>(strands.size());
    for (std::size_t i = 0; i < strands.size(); ++i) {
        std::int64_t ix, iy, iz;
        cell_of(strands[i].root, ix, iy, iz);
        if (ix < 0 || iy < 0 || iz < 0 || ix >= axis_cells || iy >= axis_cells || iz >= axis_cells)
            return status::error(errc::invalid_argument,
                                 "the skin spans more than %lld strand radii along an axis: its UVs are too coarse "
                                 "for its size",
                                 static_cast<long long>(axis_cells));
        keys[i] = key_of(ix, iy, iz);
        order[i] = std::uint32_t(i);
    }
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return keys[a] != keys[b] ? keys[a] < keys[b] : a < b;
    });
    std::size_t table_size = 16;
    while (table_size < 2 * strands.size() + 16) table_size *= 2;
    constexpr std::uint64_t empty_key = ~std::uint64_t(0);
    vector<std::uint64_t> table_key = ctx.make_vector<std::uint64_t>(table_size, empty_key);
    vector<std::uint32_t> table_begin = ctx.make_vector<std::uint32_t>(table_size, 0u);
    vector<std::uint32_t> table_end = ctx.make_vector<std::uint32_t>(table_size, 0u);
    auto slot_of = [&](std::uint64_t key) {
        std::size_t h = std::size_t((key * 0x9E3779B97F4A7C15ull) >> 17) & (table_size - 1);
        while (table_key[h] != empty_key && table_key[h] != key) h = (h + 1) & (table_size - 1);
        return h;
    };
    for (std::size_t i = 0; i < order.size();) {
        std::size_t j = i;
        while (j < order.size() && keys[order[j]] == keys[order[i]]) ++j;
        const std::size_t h = slot_of(keys[order[i]]);
        table_key[h] = keys[order[i]];
        table_begin[h] = std::uint32_t(i);
        table_end[h] = std::uint32_t(j);
        i = j;
    }
    vector<glm::vec3> face_normal = ctx.make_vector<glm::vec3>(skin.triangle_count());
    for (std::size_t t = 0; t < skin.triangle_count(); ++t) {
        const glm::uvec3 f = skin.triangle(t);
        const glm::vec3 n =
            glm::cross(skin.positions[f.y] - skin.positions[f.x], skin.positions[f.z] - skin.positions[f.x]);
        const float len = glm::length(n);
        face_normal[t] = len > 0.0f ? n / len : glm::vec3(0.0f);
    }
    strand_coat under = o.undercoat, over = o.overcoat;
    under.radius = float(double(under.radius) / scale);
    over.radius = float(double(over.radius) / scale);
    const detail::coat_profile luts[2] = {detail::coat_profile(under), detail::coat_profile(over)};
    const std::uint8_t base = o.base_height > 0.0f ? std::max<std::uint8_t>(1, detail::fur_to_byte(o.base_height)) : 0;
    const std::uint8_t base_col[3] = {detail::fur_to_byte(o.undercoat.color.x * o.root_shade),
                                      detail::fur_to_byte(o.undercoat.color.y * o.root_shade),
                                      detail::fur_to_byte(o.undercoat.color.z * o.root_shade)};
    const std::uint32_t w = o.width;
    parallel_for(ctx, o.height, 16, [&](std::size_t begin, std::size_t end) {
        for (std::size_t y = begin; y < end; ++y) {
            std::uint8_t* p = out.at(0, std::uint32_t(y));
            for (std::uint32_t x = 0; x < w; ++x, p += 4) {
                const std::size_t k = map.index(x, std::uint32_t(y));
                const std::uint32_t tri = map.triangle[k];
                if (tri == texel_map::none) continue;
                const glm::vec3 q = map.position(skin, k);
                const glm::vec3 nq = face_normal[tri];
                std::int64_t cx, cy, cz;
                cell_of(q, cx, cy, cz);
                unsigned best = 0;
                std::uint32_t best_index = 0;
                for (std::int64_t dz = -1; dz <= 1; ++dz)
                    for (std::int64_t dy = -1; dy <= 1; ++dy)
                        for (std::int64_t dx = -1; dx <= 1; ++dx) {
                            const std::int64_t ix = cx + dx, iy = cy + dy, iz = cz + dz;
                            if (ix < 0 || iy < 0 || iz < 0 || ix >= axis_cells || iy >= axis_cells || iz >= axis_cells)
                                continue;
                            const std::size_t h = slot_of(key_of(ix, iy, iz));
                            if (table_key[h] == empty_key) continue;
                            for (std::uint32_t r = table_begin[h]; r < table_end[h]; ++r) {
                                const std::uint32_t si = order[r];
                                const surface_strand& s = strands[si];
                                const glm::vec3 d = q - s.root;
                                const float d2 = glm::dot(d, d);
                                if (d2 > s.radius * s.radius || glm::dot(nq, s.normal) < 0.0f) continue;
                                const detail::coat_profile& lut = luts[s.coat];
                                const int li = std::min(detail::coat_profile::lut_size, int(d2 * lut.to_lut));
                                const unsigned a = unsigned(std::min(255.0f, s.height * 255.0f * lut.profile[li] + 0.5f));
                                if (a > best || (a == best && a > 0 && si < best_index)) {
                                    best = a;
                                    best_index = si;
                                }
                            }
                        }
                if (best > 0) {
                    const surface_strand& s = strands[best_index];
                    p[0] = s.color[0];
                    p[1] = s.color[1];
                    p[2] = s.color[2];
                    p[3] = std::uint8_t(best);
                }
                if (p[3] < base) {
                    p[0] = base_col[0];
                    p[1] = base_col[1];
                    p[2] = base_col[2];
                    p[3] = base;
                }
            }
        }
    });
    return status::success();
}

/// The smallest 8-bit alpha A with A / 255 >= t (256 when none): the byte test
/// equivalent to a shader's `alpha >= threshold`.
inline unsigned fur_threshold_byte(float t) noexcept {
    if (!(t > 0.0f)) return 0;
    if (t > 1.0f) return 256;
    unsigned b = unsigned(std::ceil(t * 255.0f));
    while (b > 0 && float(b - 1) / 255.0f >= t) --b;
    while (b <= 255 && float(b) / 255.0f < t) ++b;
    return b;
}

/// Fraction of texels whose strand height passes threshold t.
inline double fur_coverage(const image_rgba8& strand_map, float t) noexcept {
    if (strand_map.empty()) return 0.0;
    const unsigned b = fur_threshold_byte(t);
    std::size_t n = 0;
    const std::size_t count = std::size_t(strand_map.width) * strand_map.height;
    for (std::size_t i = 0; i < count; ++i) n += strand_map.pixels[4 * i + 3] >= b ? 1u : 0u;
    return double(n) / double(count);
}

// ---------------------------------------------------------------------------
// Fur mask

/// Region labels from names: every name that starts with one of `prefixes`
/// (default: eye, lip, nose, nostril, mouth) gives its index as a bare label.
inline status bare_regions_from_names(vector<region_id>& out, const name_string* names, std::size_t name_count,
                                      const char* const* prefixes = nullptr, std::size_t prefix_count = 0) {
    static const char* const defaults[] = {"eye", "lip", "nose", "nostril", "mouth"};
    if (!prefixes) {
        prefixes = defaults;
        prefix_count = sizeof(defaults) / sizeof(defaults[0]);
    }
    if (name_count > 0 && !names) return status::error(errc::invalid_argument, "region name list is null");
    if (name_count >= no_region)
        return status::error(errc::invalid_argument, "%zu region names, more than 16-bit labels hold", name_count);
    out.clear();
    for (std::size_t i = 0; i < name_count; ++i)
        for (std::size_t k = 0; k < prefix_count; ++k)
            if (prefixes[k] && names[i].view().substr(0, std::strlen(prefixes[k])) == prefixes[k]) {
                out.push_back(region_id(i));
                break;
            }
    return status::success();
}

struct fur_mask_options {
    std::uint32_t width = 1024, height = 1024;
    const region_id* bare_regions = nullptr;  ///< labels that grow no fur
    std::size_t bare_region_count = 0;
    std::uint32_t padding = 2;                ///< texels of dilation across UV seams (<= 64)
    std::uint32_t max_size = default_max_image_size;
    /// Optional mask value per skin vertex in [0, 1] (e.g. fading fur out
    /// toward the openings); replaces the 0 / 1 from bare_regions when given.
    const float* vertex_values = nullptr;
};

/// Rasterize the fur mask in UV space. `regions` (one label per vertex, may be
/// null: no bare region) is usually `skin.regions` of a pelt::mesh.
inline status rasterize_fur_mask(image_f32& mask, const mesh_view& skin, const region_id* regions,
                                 std::size_t region_count, const fur_mask_options& o,
                                 const context& ctx = default_context()) {
    PELT_TRY(validate(skin));
    if (skin.uvs.empty())
        return status::error(errc::invalid_mesh,
                             "skin has no UVs: fur opacity maps live in UV space (give the skin texture coordinates)");
    if (regions && region_count != skin.vertex_count())
        return status::error(errc::invalid_argument, "%zu region labels for %zu skin vertices", region_count,
                             skin.vertex_count());
    if (o.bare_region_count > 0 && !o.bare_regions)
        return status::error(errc::invalid_argument, "bare_region_count is %zu but bare_regions is null",
                             o.bare_region_count);
    if (o.padding > 64) return status::error(errc::invalid_argument, "mask padding %u exceeds 64 texels", o.padding);
    PELT_TRY(resize_image(mask, o.width, o.height, 1, -1.0f, o.max_size));
    const std::uint32_t w = o.width, h = o.height;

    vector<float> value = ctx.make_vector<float>(skin.vertex_count(), 1.0f);
    if (o.vertex_values) {
        for (std::size_t v = 0; v < skin.vertex_count(); ++v) {
            const float m = o.vertex_values[v];
            if (!(m >= 0.0f && m <= 1.0f))
                return status::error(errc::invalid_argument, "fur mask value of vertex %zu is %g, outside [0, 1]", v,
                                     double(m));
            value[v] = m;
        }
    } else if (regions)
        for (std::size_t v = 0; v < skin.vertex_count(); ++v)
            for (std::size_t k = 0; k < o.bare_region_count; ++k)
                if (regions[v] == o.bare_regions[k]) {
                    value[v] = 0.0f;
                    break;
                }
    for (std::size_t v = 0; v < skin.uvs.size(); ++v) {
        const glm::vec2 t = skin.uvs[v];
        if (!std::isfinite(t.x) || !std::isfinite(t.y) || std::fabs(t.x) > 1e6f || std::fabs(t.y) > 1e6f)
            return status::error(errc::invalid_mesh, "skin UV %zu is not finite or is beyond +-1e6", v);
    }

    for (std::size_t tri = 0; tri < skin.triangle_count(); ++tri) {
        const glm::uvec3 f = skin.triangle(tri);
        glm::vec2 p[3];
        float val[3];
        for (int k = 0; k < 3; ++k) {
            const glm::vec2 t = skin.uvs[f[k]];
            p[k] = glm::vec2(t.x * float(w) - 0.5f, t.y * float(h) - 0.5f);  // texel centers at integers
            val[k] = value[f[k]];
        }
        const float area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[1].y - p[0].y) * (p[2].x - p[0].x);
        if (!(std::fabs(area) > 1e-12f)) continue;
        const float inv = 1.0f / area;
        float minx = std::min({p[0].x, p[1].x, p[2].x}), maxx = std::max({p[0].x, p[1].x, p[2].x});
        float miny = std::min({p[0].y, p[1].y, p[2].y}), maxy = std::max({p[0].y, p[1].y, p[2].y});
        // A triangle larger than the texture covers it (wrapped) at most once per texel.
        maxx = std::min(maxx, minx + float(w));
        maxy = std::min(maxy, miny + float(h));
        const std::int64_t x0 = std::int64_t(std::ceil(minx)), x1 = std::int64_t(std::floor(maxx));
        const std::int64_t y0 = std::int64_t(std::ceil(miny)), y1 = std::int64_t(std::floor(maxy));
        const float eps = -1e-5f;
        // b0 = (a0 x + e0 y + c0) / area etc.: edge functions are linear in the texel position.
        const float a0 = (p[1].y - p[2].y) * inv, e0 = (p[2].x - p[1].x) * inv, c0 = (p[1].x * p[2].y - p[1].y * p[2].x) * inv;
        const float a1 = (p[2].y - p[0].y) * inv, e1 = (p[0].x - p[2].x) * inv, c1 = (p[2].x * p[0].y - p[2].y * p[0].x) * inv;
        for (std::int64_t y = y0; y <= y1; ++y) {
            const float py = float(y);
            const std::uint32_t yw = (y >= 0 && y < std::int64_t(h)) ? std::uint32_t(y) : detail::fur_wrap(y, h);
            float* row = mask.pixels.data() + std::size_t(yw) * w;
            const float r0 = e0 * py + c0, r1 = e1 * py + c1;
            for (std::int64_t x = x0; x <= x1; ++x) {
                const float px = float(x);
                const float b0 = a0 * px + r0;
                const float b1 = a1 * px + r1;
                const float b2 = 1.0f - b0 - b1;
                if (b0 < eps || b1 < eps || b2 < eps) continue;
                const float m = std::min(1.0f, std::max(0.0f, b0 * val[0] + b1 * val[1] + b2 * val[2]));
                const std::uint32_t xw = (x >= 0 && x < std::int64_t(w)) ? std::uint32_t(x) : detail::fur_wrap(x, w);
                float& dst = row[xw];
                dst = dst < 0.0f ? m : std::min(dst, m);
            }
        }
    }
    // Dilation across seams: an uncovered texel takes the minimum of its covered 4-neighbours.
    vector<float> next = ctx.make_vector<float>();
    for (std::uint32_t pass = 0; pass < o.padding; ++pass) {
        if (std::find_if(mask.pixels.begin(), mask.pixels.end(), [](float m) { return m < 0.0f; }) == mask.pixels.end())
            break;
        next.assign(mask.pixels.begin(), mask.pixels.end());
        bool changed = false;
        for (std::uint32_t y = 0; y < h; ++y)
            for (std::uint32_t x = 0; x < w; ++x) {
                if (mask.at(x, y) >= 0.0f) continue;
                float best = 2.0f;
                if (x > 0 && mask.at(x - 1, y) >= 0.0f) best = std::min(best, mask.at(x - 1, y));
                if (x + 1 < w && mask.at(x + 1, y) >= 0.0f) best = std::min(best, mask.at(x + 1, y));
                if (y > 0 && mask.at(x, y - 1) >= 0.0f) best = std::min(best, mask.at(x, y - 1));
                if (y + 1 < h && mask.at(x, y + 1) >= 0.0f) best = std::min(best, mask.at(x, y + 1));
                if (best <= 1.0f) {
                    next[std::size_t(y) * w + x] = best;
                    changed = true;
                }
            }
        mask.pixels.swap(next);
        if (!changed) break;
    }
    for (float& m : mask.pixels) m = std::max(0.0f, m);
    return status::success();
}

inline result<image_f32> rasterize_fur_mask(const mesh_view& skin, const region_id* regions, std::size_t region_count,
                                            const fur_mask_options& o, const context& ctx = default_context()) {
    image_f32 mask(ctx);
    PELT_TRY(rasterize_fur_mask(mask, skin, regions, region_count, o, ctx));
    return mask;
}

/// pelt::mesh overload: uses skin.regions when it has one label per vertex.
inline result<image_f32> rasterize_fur_mask(const mesh& skin, const fur_mask_options& o,
                                            const context& ctx = default_context()) {
    const bool has = !skin.regions.empty();
    return rasterize_fur_mask(view_of(skin), has ? skin.regions.data() : nullptr, skin.regions.size(), o, ctx);
}

/// Scale strand heights by a mask in [0, 1] (sampled nearest; any size). Texels
/// whose height falls to 0 become fully transparent black.
inline status apply_fur_mask(image_rgba8& strand_map, const image_f32& mask, const context& ctx = default_context()) {
    if (strand_map.empty() || strand_map.pixels.size() != std::size_t(strand_map.width) * strand_map.height * 4)
        return status::error(errc::invalid_argument, "strand map is empty or its pixel buffer has the wrong size");
    if (mask.empty() || mask.pixels.size() != std::size_t(mask.width) * mask.height)
        return status::error(errc::invalid_argument, "fur mask is empty or its pixel buffer has the wrong size");
    const std::uint32_t w = strand_map.width, h = strand_map.height;
    vector<std::uint32_t> column = ctx.make_vector<std::uint32_t>(w);
    for (std::uint32_t x = 0; x < w; ++x) column[x] = std::uint32_t((std::uint64_t(x) * mask.width) / w);
    parallel_for(ctx, h, 64, [&](std::size_t begin, std::size_t end) {
        for (std::size_t y = begin; y < end; ++y) {
            const std::uint32_t my = std::uint32_t((std::uint64_t(y) * mask.height) / h);
            const float* mrow = mask.pixels.data() + std::size_t(my) * mask.width;
            std::uint8_t* p = strand_map.at(0, std::uint32_t(y));
            for (std::uint32_t x = 0; x < w; ++x, p += 4) {
                if (p[3] == 0) continue;
                float m = mrow[column[x]];
                if (!(m > 0.0f)) m = 0.0f;  // NaN and negatives: no fur
                if (m >= 1.0f) continue;
                const std::uint8_t a = std::uint8_t(float(p[3]) * m + 0.5f);
                if (a == 0) {
                    p[0] = p[1] = p[2] = p[3] = 0;
                } else {
                    p[3] = a;
                }
            }
        }
    });
    return status::success();
}

// ---------------------------------------------------------------------------
// Layer textures

struct layer_texture_options {
    glm::vec2 shadow_offset{2.0f, 2.0f};  ///< texels: where the shadow copy of the layer above falls
    float shadow_opacity = 0.45f;         ///< alpha of shadow texels, [0, 1]; 0 disables the copy
    bool bake_shadow = true;              ///< multiply strand texels by the layer's shadow factor
    std::size_t max_total_bytes = std::size_t(1) << 30;  ///< all layers together
};

/// Bake one RGBA8 texture per entry of `layers` (usually shell_set::layers or
/// an LOD's params) from the strand map, in one pass over its texels.
inline status make_layer_textures(vector<image_rgba8>& out, const image_rgba8& strand_map, const fur_layer* layers,
                                  std::size_t layer_count, const layer_texture_options& o,
                                  const context& ctx = default_context()) {
    if (strand_map.empty() || strand_map.pixels.size() != std::size_t(strand_map.width) * strand_map.height * 4)
        return status::error(errc::invalid_argument, "strand map is empty or its pixel buffer has the wrong size");
    if (layer_count == 0 || !layers)
        return status::error(errc::invalid_argument, "no layers to bake textures for");
    if (layer_count > max_fur_layers)
        return status::error(errc::invalid_argument, "%zu layers, more than the limit of %zu", layer_count,
                             max_fur_layers);
    if (!std::isfinite(o.shadow_offset.x) || !std::isfinite(o.shadow_offset.y) ||
        std::fabs(o.shadow_offset.x) > 1e6f || std::fabs(o.shadow_offset.y) > 1e6f)
        return status::error(errc::invalid_argument, "shadow offset must be finite (and within +-1e6 texels)");
    if (!detail::fur_finite01(o.shadow_opacity))
        return status::error(errc::invalid_argument, "shadow_opacity must lie in [0, 1], got %g",
                             double(o.shadow_opacity));
    const std::uint32_t w = strand_map.width, h = strand_map.height;
    const std::size_t texels = std::size_t(w) * h;
    if (double(texels) * 4.0 * double(layer_count) > double(o.max_total_bytes))
        return status::error(errc::out_of_memory, "%zu layer textures of %ux%u need %.0f bytes, more than %zu",
                             layer_count, w, h, double(texels) * 4.0 * double(layer_count), o.max_total_bytes);
    unsigned tb[max_fur_layers + 1];
    for (std::size_t i = 0; i < layer_count; ++i) {
        const fur_layer& l = layers[i];
        if (!detail::fur_finite01(l.threshold) || !detail::fur_finite01(l.shadow))
            return status::error(errc::invalid_argument, "layer %zu has threshold %g and shadow %g; both must lie in [0, 1]",
                                 i, double(l.threshold), double(l.shadow));
        tb[i] = std::max(1u, fur_threshold_byte(l.threshold));
        if (i > 0 && tb[i] < tb[i - 1])
            return status::error(errc::invalid_argument, "layer thresholds must not decrease (layer %zu)", i);
    }
    tb[layer_count] = 256;
    // shown[a]: how many layers a strand of height byte a reaches.
    std::uint16_t shown[256];
    for (unsigned a = 0; a < 256; ++a) {
        std::uint16_t k = 0;
        while (k < layer_count && a >= tb[k]) ++k;
        shown[a] = k;
    }
    const std::uint8_t shadow_a = detail::fur_to_byte(o.shadow_opacity);
    std::uint32_t shadow_px;
    {
        const std::uint8_t px[4] = {0, 0, 0, shadow_a};
        std::memcpy(&shadow_px, px, 4);
    }
    std::uint16_t scale[max_fur_layers];  // 8.8 fixed point shadow factor
    for (std::size_t i = 0; i < layer_count; ++i)
        scale[i] = std::uint16_t(o.bake_shadow ? std::lround(layers[i].shadow * 256.0f) : 256);

    // Reuse the caller's images when they already have the right size (every
    // texel is written below, so no clearing is needed).
    const bool reuse = out.size() == layer_count &&
                       std::all_of(out.begin(), out.end(), [&](const image_rgba8& im) {
                           return im.width == w && im.height == h && im.pixels.size() == texels * 4;
                       });
    if (!reuse) {
        out.clear();
        out.reserve(layer_count);
        for (std::size_t i = 0; i < layer_count; ++i) {
            out.emplace_back(ctx);
            out.back().width = w;
            out.back().height = h;
            out.back().pixels.resize(texels * 4);
        }
    }

    // Per texel: how many layers its strand reaches (k) and how many the
    // shifted strand reaches (k2); layer i shows a strand iff i < k, a shadow
    // iff k <= i and i + 1 < k2.
    vector<std::uint16_t> reach = ctx.make_vector<std::uint16_t>(texels * 2);
    const std::int64_t sx = std::int64_t(std::lround(o.shadow_offset.x)), sy = std::int64_t(std::lround(o.shadow_offset.y));
    const bool shadows = shadow_a > 0;
    const std::uint8_t* src = strand_map.pixels.data();
    const std::uint32_t sxw = detail::fur_wrap(sx, w);
    parallel_for(ctx, h, 64, [&](std::size_t begin, std::size_t end) {
        for (std::size_t y = begin; y < end; ++y) {
            const std::uint8_t* shadow_row = src + std::size_t(detail::fur_wrap(std::int64_t(y) + sy, h)) * w * 4;
            std::uint16_t* rr = reach.data() + y * w * 2;
            const std::uint8_t* s = src + y * w * 4;
            for (std::uint32_t x = 0; x < w; ++x) {
                const std::size_t k = shown[s[4 * x + 3]];
                std::uint32_t xs = x + sxw;
                if (xs >= w) xs -= w;
                const std::size_t k2 = shadows ? shown[shadow_row[std::size_t(xs) * 4 + 3]] : 0;
                rr[2 * x] = std::uint16_t(k);
                rr[2 * x + 1] = std::uint16_t(k2 > 0 ? k2 - 1 : 0);  // shadow iff i < k2 - 1
            }
        }
    });
    // Blocks of rows, every layer per block: the strand map and the counts of a
    // block stay in cache while the layers are written.
    const std::size_t block_rows = std::max<std::size_t>(1, 16384 / std::max<std::uint32_t>(1, w));
    parallel_for(ctx, h, block_rows, [&](std::size_t row_begin, std::size_t row_end) {
        const std::size_t p0 = row_begin * w, p1 = row_end * w;
        for (std::size_t i = 0; i < layer_count; ++i) {
            std::uint8_t* d = out[i].pixels.data() + p0 * 4;
            const unsigned sc = scale[i];
            const std::uint16_t li = std::uint16_t(i);
            for (std::size_t p = p0; p < p1; ++p, d += 4) {
                const std::uint8_t* s = src + p * 4;
                if (reach[2 * p] > li) {
                    d[0] = std::uint8_t((unsigned(s[0]) * sc) >> 8);
                    d[1] = std::uint8_t((unsigned(s[1]) * sc) >> 8);
                    d[2] = std::uint8_t((unsigned(s[2]) * sc) >> 8);
                    d[3] = 255;
                } else if (reach[2 * p + 1] > li) {
                    std::memcpy(d, &shadow_px, 4);
                } else if (reuse) {  // fresh buffers are zero already
                    std::memset(d, 0, 4);
                }
            }
        }
    });
    return status::success();
}

inline status make_layer_textures(vector<image_rgba8>& out, const image_rgba8& strand_map,
                                  const vector<fur_layer>& layers, const layer_texture_options& o = {},
                                  const context& ctx = default_context()) {
    return make_layer_textures(out, strand_map, layers.data(), layers.size(), o, ctx);
}

// ---------------------------------------------------------------------------
// Everything at once

struct fur_texture_options {
    strand_map_options strands{};
    const region_id* bare_regions = nullptr;  ///< labels that grow no fur (see bare_regions_from_names)
    std::size_t bare_region_count = 0;
    std::uint32_t mask_padding = 2;
    const image_f32* painted_mask = nullptr;  ///< overrides the region mask when given
    const float* vertex_mask = nullptr;       ///< per-vertex mask values in [0, 1], replacing bare_regions
    /// Roots on the surface, each strand drawn into every UV chart it
    /// overlaps (make_surface_strand_map, gutter = mask_padding), instead of a
    /// strand map tiled in texture space. Needs charts that do not overlap.
    bool surface_strands = false;
    bool layer_textures = false;              ///< also bake per-layer textures (not needed by shaders or the shared-map glTF export)
    layer_texture_options layers{};
};

struct fur_textures {
    image_rgba8 strand_map;            ///< masked; RGB color, A strand height
    image_f32 mask;                    ///< the rasterized mask (empty when a painted mask was used)
    vector<image_rgba8> layers;        ///< one per layer when asked for

    explicit fur_textures(const context& ctx = default_context())
        : strand_map(ctx), mask(ctx), layers(ctx.allocator_for<image_rgba8>()) {}
};

/// Strand map + mask (rasterized from regions, or the painted one) + layer
/// textures, into `t`, reusing its images' memory (regenerating fur every
/// frame or on edits allocates nothing once the sizes are stable).
inline status update_fur_textures(fur_textures& t, const mesh_view& skin, const region_id* regions,
                                  std::size_t region_count, const vector<fur_layer>& layers,
                                  const fur_texture_options& o, const context& ctx = default_context()) {
    if (o.surface_strands) {
        PELT_TRY(make_surface_strand_map(t.strand_map, skin, o.strands, o.mask_padding, ctx));
    } else {
        PELT_TRY(make_strand_map(t.strand_map, o.strands, ctx));
    }
    if (o.painted_mask) {
        t.mask.width = t.mask.height = 0;
        t.mask.pixels.clear();
        PELT_TRY(apply_fur_mask(t.strand_map, *o.painted_mask, ctx));
    } else {
        fur_mask_options mo;
        mo.width = o.strands.width;
        mo.height = o.strands.height;
        mo.bare_regions = o.bare_regions;
        mo.bare_region_count = o.bare_region_count;
        mo.padding = o.mask_padding;
        mo.max_size = o.strands.max_size;
        mo.vertex_values = o.vertex_mask;
        PELT_TRY(rasterize_fur_mask(t.mask, skin, regions, region_count, mo, ctx));
        PELT_TRY(apply_fur_mask(t.strand_map, t.mask, ctx));
    }
    if (o.layer_textures) {
        PELT_TRY(make_layer_textures(t.layers, t.strand_map, layers, o.layers, ctx));
    } else {
        t.layers.clear();
    }
    return status::success();
}

inline result<fur_textures> make_fur_textures(const mesh_view& skin, const region_id* regions,
                                              std::size_t region_count, const vector<fur_layer>& layers,
                                              const fur_texture_options& o, const context& ctx = default_context()) {
    fur_textures t(ctx);
    PELT_TRY(update_fur_textures(t, skin, regions, region_count, layers, o, ctx));
    return t;
}

inline result<fur_textures> make_fur_textures(const mesh& skin, const vector<fur_layer>& layers,
                                              const fur_texture_options& o, const context& ctx = default_context()) {
    const bool has = !skin.regions.empty();
    return make_fur_textures(view_of(skin), has ? skin.regions.data() : nullptr, skin.regions.size(), layers, o, ctx);
}

PELT_NAMESPACE_END

#endif  // PELT_FUR_OPACITY_HPP
