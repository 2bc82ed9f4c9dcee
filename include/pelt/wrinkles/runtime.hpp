// pelt/wrinkles/runtime.hpp - wrinkles at run time: furrow depths from
// action units (or strain) and aging, an embossed height field applied to the
// base color texture, recomputed only where something changed.
//
// Technique: the real-time path of Wu, Kalra, Moccozet, Magnenat-Thalmann,
// "Simulating wrinkles and skin aging", The Visual Computer 1999: the wrinkle
// height field is embossed (its derivative along the light direction) into
// the color map; the texture is split into rectangular regions tied to facial
// action units (FACS), and each frame only the regions whose furrows changed
// are recomputed. pelt refines the regions into fixed tiles, so the dirty
// rectangles it returns are exactly the texels it rewrote (for
// glTexSubImage2D-style partial uploads); a height field and a tangent-space
// normal map come out of the same pass for engines that prefer bump mapping.
//
// Determinism: furrow depths are quantized (depth_quantum) and each texel is
// a fixed function of the quantized depths of the furrows over its tile,
// summed in furrow order, so an incremental update equals a full recompute
// bit for bit.
//
// Complexity: setup rasterizes every furrow once (O(stamp area)); a frame
// costs O(furrows) plus O(texels of the changed tiles * furrows per tile),
// the tiles going through the context's job system (pelt::parallel_for).
// Allocates: everything at create(); update() allocates nothing.
#ifndef PELT_WRINKLES_RUNTIME_HPP
#define PELT_WRINKLES_RUNTIME_HPP

#include "pelt/anatomy/facs.hpp"
#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/image.hpp"
#include "pelt/core/status.hpp"
#include "pelt/wrinkles/dynamic.hpp"
#include "pelt/wrinkles/furrows.hpp"
#include "pelt/wrinkles/strain.hpp"

#include <glm/vec2.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__GNUC__) || defined(__clang__)
#define PELT_WRINKLES_RESTRICT __restrict
#else
#define PELT_WRINKLES_RESTRICT
#endif

PELT_NAMESPACE_BEGIN

namespace detail {
// Bit positions of R, G, B, A bytes in an RGBA8 texel loaded as a 32-bit word.
#if defined(__BYTE_ORDER__) && defined(__ORDER_BIG_ENDIAN__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
constexpr std::uint32_t rgba_shift_r = 24, rgba_shift_g = 16, rgba_shift_b = 8, rgba_shift_a = 0;
#else
constexpr std::uint32_t rgba_shift_r = 0, rgba_shift_g = 8, rgba_shift_b = 16, rgba_shift_a = 24;
#endif
// 1/sqrt(q) for q >= 1 without the errno path of std::sqrt (which keeps
// compilers from vectorizing): a bit-level first guess and three Newton steps
// (relative error below 1e-7, far under the 1/255 of an 8-bit normal).
inline float inverse_sqrt_ge1(float q) noexcept {
    std::uint32_t i;
    std::memcpy(&i, &q, 4);
    i = 0x5F375A86u - (i >> 1);
    float y;
    std::memcpy(&y, &i, 4);
    const float h = 0.5f * q;
    y = y * (1.5f - h * y * y);
    y = y * (1.5f - h * y * y);
    y = y * (1.5f - h * y * y);
    return y;
}
}  // namespace detail

constexpr std::uint32_t no_texture_region = 0xFFFFFFFFu;

/// A named rectangle of the texture (forehead, glabella, crow's feet L ...).
struct texture_region {
    const char* name = "";
    pixel_rect rect;
};

struct au_furrow {
    std::uint32_t furrow = 0;
    float weight = 1.0f;
};

/// One row of the action-unit table: the regions an action unit acts on
/// (all their furrows, weight 1) and/or explicit furrows with weights.
struct action_unit_binding {
    int au = 0;
    const std::uint32_t* regions = nullptr;
    std::size_t region_count = 0;
    const au_furrow* furrows = nullptr;
    std::size_t furrow_count = 0;
};

/// A furrow of the runtime: where it runs (UV points), its shape, its depth
/// at rest (0: invisible until expressed or aged), and its region (the stamp
/// is clipped to it). A furrow drawn elsewhere (on the surface, through a
/// texel map: surface_furrows.hpp) gives its unit-depth stamps instead of
/// points: one per piece, each piece drawn at the furrow's depth (params.depth
/// and rest are used; the action-unit drive only).
struct runtime_furrow {
    const glm::vec2* points = nullptr;
    std::size_t point_count = 0;
    const furrow_stamp* stamps = nullptr;
    std::size_t stamp_count = 0;
    furrow_params params;
    float rest = 0.0f;
    std::uint32_t region = no_texture_region;
};

enum class wrinkle_drive : std::uint8_t {
    action_units,  ///< load of a furrow = sum of weight * intensity of its action units
    strain,        ///< load = compression across the furrow / strain_reference (needs rest mesh and positions)
};

struct shading_params {
    glm::vec2 light{-0.6f, -0.8f};  ///< direction toward the light in texture space (x right, y down)
    float emboss = 0.35f;           ///< brightness change per unit height slope (height units per texel)
    float occlusion = 0.06f;        ///< darkening per unit of depth below 0
    float micro_scale = 1.0f;       ///< microstructure height multiplier
    float normal_scale = 1.0f;      ///< slope multiplier of the normal map
};

struct runtime_params {
    shading_params shading;
    aging_params aging;
    wrinkle_drive drive = wrinkle_drive::action_units;
    float strain_reference = 0.2f;    ///< compression that gives unit load (strain drive)
    std::uint32_t tile_size = 16;     ///< update granularity in texels, 4..256
    bool normal_map = true;           ///< also keep a tangent-space normal map (RGBA8, glTF convention)
    float depth_quantum = 1.0f / 1024.0f;  ///< furrow depth changes smaller than this do not redraw
};

struct runtime_setup {
    const image_rgba8* base_color = nullptr;   ///< required; its size is the size of every output
    const image_f32* microstructure = nullptr; ///< optional static height, same size
    const runtime_furrow* furrows = nullptr;
    std::size_t furrow_count = 0;
    const texture_region* regions = nullptr;
    std::size_t region_count = 0;
    const action_unit_binding* action_units = nullptr;
    std::size_t action_unit_count = 0;
    mesh_view rest_mesh;                       ///< with UVs; required for wrinkle_drive::strain
    runtime_params params;
};

class wrinkle_runtime {
public:
    explicit wrinkle_runtime(const context& ctx = default_context())
        : ctx_(ctx), base_(ctx.allocator_for<std::uint8_t>()), micro_(ctx.allocator_for<float>()), color_(ctx), height_(ctx),
          normal_(ctx), stamps_(ctx.allocator_for<furrow_stamp>()), piece_furrow_(ctx.allocator_for<std::uint32_t>()),
          furrow_piece_start_(ctx.allocator_for<std::uint32_t>()), furrow_depth_(ctx.allocator_for<float>()),
          furrow_rest_(ctx.allocator_for<float>()), furrow_region_(ctx.allocator_for<std::uint32_t>()),
          load_(ctx.allocator_for<float>()), plastic_(ctx.allocator_for<float>()),
          level_(ctx.allocator_for<std::int64_t>()), furrow_tiles_(ctx.allocator_for<std::uint32_t>()),
          furrow_tile_start_(ctx.allocator_for<std::uint32_t>()), tile_furrows_(ctx.allocator_for<std::uint32_t>()),
          tile_furrow_start_(ctx.allocator_for<std::uint32_t>()), furrow_aus_(ctx.allocator_for<au_furrow>()),
          furrow_au_start_(ctx.allocator_for<std::uint32_t>()), au_numbers_(ctx.allocator_for<int>()),
          au_intensity_(ctx.allocator_for<float>()), tile_dirty_(ctx.allocator_for<std::uint8_t>()),
          dirty_tiles_(ctx.allocator_for<std::uint32_t>()),
          dirty_rects_(ctx.allocator_for<pixel_rect>()), region_rects_(ctx.allocator_for<pixel_rect>()),
          strain_rest_(ctx), binding_(ctx) {}

    static result<wrinkle_runtime> create(const runtime_setup& setup, const context& ctx = default_context());

    /// Set an action unit's intensity in [0, 1] by FACS number. Unknown
    /// numbers are an error; known ones the table does not bind are ignored.
    status set_action_unit(int au, float intensity) noexcept {
        if (!action_unit_name(au))
            return status::error(errc::invalid_argument, "unknown action unit AU%d: see pelt::facs_action_units()", au);
        if (!(intensity >= 0.0f && intensity <= 1.0f))
            return status::error(errc::invalid_argument, "AU%d intensity %g must be in [0, 1]", au, double(intensity));
        for (std::size_t i = 0; i < au_numbers_.size(); ++i)
            if (au_numbers_[i] == au) au_intensity_[i] = intensity;
        return status::success();
    }
    float action_unit(int au) const noexcept {
        for (std::size_t i = 0; i < au_numbers_.size(); ++i)
            if (au_numbers_[i] == au) return au_intensity_[i];
        return 0.0f;
    }
    /// Age in [0, 1]: deepens every furrow and the microstructure, and speeds
    /// up plastic flow (the next update redraws what changed: everything
    /// when there is a microstructure).
    status set_age(float age) noexcept {
        if (!(age >= 0.0f && age <= 1.0f))
            return status::error(errc::invalid_argument, "age %g must be in [0, 1]", double(age));
        params_.aging.age = age;
        return status::success();
    }
    float age() const noexcept { return params_.aging.age; }

    /// Advance `dt` seconds: new loads, plastic flow, then redraw the tiles
    /// of every furrow whose quantized depth changed. `current` (deformed
    /// positions, one per rest vertex) is needed by the strain drive only.
    status update(float dt, const vec3_view& current = vec3_view()) noexcept {
        if (!std::isfinite(dt) || dt < 0.0f || dt > 3600.0f)
            return status::error(errc::invalid_argument, "frame time %g s must be in [0, 3600]", double(dt));
        if (params_.drive == wrinkle_drive::strain && current.size() != strain_rest_.vertex_count())
            return status::error(errc::invalid_argument,
                                 "strain drive: %zu current positions given, the rest mesh has %zu vertices",
                                 current.size(), strain_rest_.vertex_count());
        if (params_.drive == wrinkle_drive::strain)
            for (std::size_t i = 0; i < current.size(); ++i) {
                const glm::vec3 q = current[i];
                if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
                    return status::error(errc::invalid_argument, "current position %zu is NaN or infinite", i);
            }
        advance(dt, current, false);
        return status::success();
    }

    /// Redraw everything from the current state (same result as any sequence
    /// of incremental updates reaching it, bit for bit).
    void recompute_all() noexcept {
        std::fill(tile_dirty_.begin(), tile_dirty_.end(), std::uint8_t(1));
        redraw();
    }

    /// The rectangles the last update() / recompute_all() rewrote (in color,
    /// height and normal map alike); disjoint, row-major order.
    const vector<pixel_rect>& dirty_rects() const noexcept { return dirty_rects_; }
    const image_rgba8& color() const noexcept { return color_; }
    const image_f32& height() const noexcept { return height_; }
    /// Empty when runtime_params::normal_map is false.
    const image_rgba8& normal_map() const noexcept { return normal_; }

    std::size_t furrow_count() const noexcept { return furrow_depth_.size(); }
    /// Stamps drawn: one per furrow given by points, one per piece otherwise.
    std::size_t piece_count() const noexcept { return stamps_.size(); }
    std::size_t piece_furrow(std::size_t p) const noexcept { return piece_furrow_[p]; }
    /// Depth of furrow f as drawn (height units, quantized).
    float furrow_depth(std::size_t f) const noexcept { return level_depth(level_[f]); }
    float furrow_load(std::size_t f) const noexcept { return load_[f]; }
    float furrow_plastic(std::size_t f) const noexcept { return plastic_[f]; }
    /// The rectangle of the furrow's first piece (its only one when given by points).
    pixel_rect furrow_rect(std::size_t f) const noexcept { return stamps_[furrow_piece_start_[f]].rect; }
    /// A piece's stamp (for furrows given by points, piece f is furrow f).
    const furrow_stamp& stamp(std::size_t p) const noexcept { return stamps_[p]; }
    std::size_t region_count() const noexcept { return region_rects_.size(); }
    pixel_rect region_rect(std::size_t r) const noexcept { return region_rects_[r]; }
    std::uint32_t tile_size() const noexcept { return tile_; }

private:
    float level_depth(std::int64_t level) const noexcept {
        return static_cast<float>(static_cast<double>(level) * static_cast<double>(params_.depth_quantum));
    }

    void advance(float dt, const vec3_view& current, bool force) noexcept {
        const std::size_t fc = furrow_depth_.size();
        // Aged skin: the microstructure deepens everywhere.
        const float ms = params_.shading.micro_scale * (1.0f + params_.aging.age * params_.aging.micro_age_gain);
        if (ms != micro_scale_now_ || force) {
            micro_scale_now_ = ms;
            if (!micro_.empty()) std::fill(tile_dirty_.begin(), tile_dirty_.end(), std::uint8_t(1));
        }
        for (std::size_t f = 0; f < fc; ++f) {
            float load = 0.0f;
            if (params_.drive == wrinkle_drive::action_units) {
                for (std::uint32_t k = furrow_au_start_[f]; k < furrow_au_start_[f + 1]; ++k)
                    load += furrow_aus_[k].weight * au_intensity_[furrow_aus_[k].furrow];
            } else if (current.size() == strain_rest_.vertex_count() && current.size() > 0) {
                load = binding_.compression(f, strain_rest_, current) / params_.strain_reference;
                load = load > 2.0f ? 2.0f : load;
            }
            load_[f] = load;
            plastic_[f] = plastic_step(plastic_[f], load, dt, params_.aging);
            const float factor = furrow_depth_factor(furrow_rest_[f], load, plastic_[f], params_.aging);
            const double depth = double(furrow_depth_[f]) * double(factor);
            const std::int64_t level = static_cast<std::int64_t>(std::llround(depth / double(params_.depth_quantum)));
            if (level != level_[f] || force) {
                level_[f] = level;
                for (std::uint32_t k = furrow_tile_start_[f]; k < furrow_tile_start_[f + 1]; ++k)
                    tile_dirty_[furrow_tiles_[k]] = 1;
            }
        }
        redraw();
    }

    void tile_rect(std::uint32_t t, std::uint32_t& x0, std::uint32_t& y0, std::uint32_t& x1,
                   std::uint32_t& y1) const noexcept {
        const std::uint32_t tx = t % tiles_x_, ty = t / tiles_x_;
        x0 = tx * tile_;
        y0 = ty * tile_;
        x1 = std::min(width_, x0 + tile_);
        y1 = std::min(height_px_, y0 + tile_);
    }

    void draw_height(std::uint32_t t) noexcept {
        std::uint32_t x0, y0, x1, y1;
        tile_rect(t, x0, y0, x1, y1);
        const float ms = micro_scale_now_;
        float* hp = height_.pixels.data();
        for (std::uint32_t y = y0; y < y1; ++y) {
            float* row = hp + std::size_t(y) * width_;
            if (!micro_.empty()) {
                const float* m = micro_.data() + std::size_t(y) * width_;
                for (std::uint32_t x = x0; x < x1; ++x) row[x] = ms * m[x];
            } else {
                for (std::uint32_t x = x0; x < x1; ++x) row[x] = 0.0f;
            }
        }
        for (std::uint32_t k = tile_furrow_start_[t]; k < tile_furrow_start_[t + 1]; ++k) {
            const std::uint32_t pc = tile_furrows_[k];
            const float d = level_depth(level_[piece_furrow_[pc]]);
            if (d == 0.0f) continue;
            const furrow_stamp& s = stamps_[pc];
            const std::uint32_t sx0 = std::max(x0, s.rect.x0), sx1 = std::min(x1, s.rect.x1);
            const std::uint32_t sy0 = std::max(y0, s.rect.y0), sy1 = std::min(y1, s.rect.y1);
            const std::uint32_t sw = s.rect.width();
            for (std::uint32_t y = sy0; y < sy1; ++y) {
                float* row = hp + std::size_t(y) * width_;
                const float* src = s.values.data() + std::size_t(y - s.rect.y0) * sw - s.rect.x0;
                for (std::uint32_t x = sx0; x < sx1; ++x) row[x] += d * src[x];
            }
        }
    }

    // Shading of one tile, a row at a time in separate simple loops (slopes,
    // shade, color, normals) that compilers vectorize; the image border
    // clamps only touch the first and last column.
    void draw_shading(std::uint32_t t) noexcept {
        std::uint32_t x0, y0, x1, y1;
        tile_rect(t, x0, y0, x1, y1);
        const float* hp = height_.pixels.data();
        const float lx = light_.x, ly = light_.y, k = params_.shading.emboss, occ = params_.shading.occlusion;
        const float ns = params_.shading.normal_scale;
        const bool normals = !normal_.pixels.empty();
        const std::uint32_t n = x1 - x0;
        float gxs[256], gys[256], shade[256];
        for (std::uint32_t y = y0; y < y1; ++y) {
            const float* PELT_WRINKLES_RESTRICT row = hp + std::size_t(y) * width_;
            const float* PELT_WRINKLES_RESTRICT up = hp + std::size_t(y > 0 ? y - 1 : y) * width_;
            const float* PELT_WRINKLES_RESTRICT dn = hp + std::size_t(y + 1 < height_px_ ? y + 1 : y) * width_;
            const std::uint32_t xa = x0 > 0 ? x0 : 1, xb = x1 < width_ ? x1 : width_ - 1;
            for (std::uint32_t x = xa; x < xb; ++x) gxs[x - x0] = 0.5f * (row[x + 1] - row[x - 1]);
            if (x0 == 0) gxs[0] = 0.5f * (row[width_ > 1 ? 1 : 0] - row[0]);
            if (x1 == width_ && width_ > 1 && xb < x1) gxs[x1 - 1 - x0] = 0.5f * (row[width_ - 1] - row[width_ - 2]);
            if (width_ == 1) gxs[0] = 0.0f;
            for (std::uint32_t i = 0; i < n; ++i) gys[i] = 0.5f * (dn[x0 + i] - up[x0 + i]);
            for (std::uint32_t i = 0; i < n; ++i) {
                const float h = row[x0 + i];
                float sv = 1.0f - k * (gxs[i] * lx + gys[i] * ly) + occ * (h < 0.0f ? h : 0.0f);
                sv = sv < 0.0f ? 0.0f : sv;
                shade[i] = sv > 2.0f ? 2.0f : sv;
            }
            // Colors in 8.8 fixed point on whole RGBA words (byte order independent shifts).
            std::int32_t sfx[256];
            for (std::uint32_t i = 0; i < n; ++i) sfx[i] = static_cast<std::int32_t>(shade[i] * 256.0f + 0.5f);
            const std::uint8_t* PELT_WRINKLES_RESTRICT bsrc = base_.data() + (std::size_t(y) * width_ + x0) * 4;
            std::uint8_t* PELT_WRINKLES_RESTRICT cdst = color_.pixels.data() + (std::size_t(y) * width_ + x0) * 4;
            for (std::uint32_t i = 0; i < n; ++i) {
                std::uint32_t w;
                std::memcpy(&w, bsrc + 4 * i, 4);
                const std::uint32_t sv = static_cast<std::uint32_t>(sfx[i]);
                std::uint32_t r = (((w >> detail::rgba_shift_r) & 255u) * sv + 128u) >> 8;
                std::uint32_t g = (((w >> detail::rgba_shift_g) & 255u) * sv + 128u) >> 8;
                std::uint32_t b = (((w >> detail::rgba_shift_b) & 255u) * sv + 128u) >> 8;
                r = r > 255u ? 255u : r;
                g = g > 255u ? 255u : g;
                b = b > 255u ? 255u : b;
                const std::uint32_t o = (r << detail::rgba_shift_r) | (g << detail::rgba_shift_g) |
                                        (b << detail::rgba_shift_b) | (w & (255u << detail::rgba_shift_a));
                std::memcpy(cdst + 4 * i, &o, 4);
            }
            if (normals) {
                std::uint8_t* PELT_WRINKLES_RESTRICT ndst = normal_.pixels.data() + (std::size_t(y) * width_ + x0) * 4;
                for (std::uint32_t i = 0; i < n; ++i) {
                    const float nx = -gxs[i] * ns, ny = gys[i] * ns;  // +Y up (glTF), image rows grow downward
                    const float inv = detail::inverse_sqrt_ge1(nx * nx + ny * ny + 1.0f);
                    const std::uint32_t r = static_cast<std::uint32_t>(static_cast<std::int32_t>((nx * inv + 1.0f) * 127.5f + 0.5f));
                    const std::uint32_t g = static_cast<std::uint32_t>(static_cast<std::int32_t>((ny * inv + 1.0f) * 127.5f + 0.5f));
                    const std::uint32_t b = static_cast<std::uint32_t>(static_cast<std::int32_t>((inv + 1.0f) * 127.5f + 0.5f));
                    const std::uint32_t o = (r << detail::rgba_shift_r) | (g << detail::rgba_shift_g) |
                                            (b << detail::rgba_shift_b) | (255u << detail::rgba_shift_a);
                    std::memcpy(ndst + 4 * i, &o, 4);
                }
            }
        }
    }

    // Heights of every dirty tile first (shading reads neighbours across
    // tile borders), then shading, then the dirty runs of each tile row.
    void redraw() noexcept {
        dirty_rects_.clear();
        dirty_tiles_.clear();
        const std::uint32_t n = tiles_x_ * tiles_y_;
        for (std::uint32_t t = 0; t < n; ++t)
            if (tile_dirty_[t]) dirty_tiles_.push_back(t);
        // Tiles are independent within each pass (a tile writes only its own
        // texels), so the engine's job system may run them in any order.
        const std::uint32_t* list = dirty_tiles_.data();
        parallel_for(ctx_, dirty_tiles_.size(), 8, [this, list](std::size_t b, std::size_t e) {
            for (std::size_t k = b; k < e; ++k) draw_height(list[k]);
        });
        parallel_for(ctx_, dirty_tiles_.size(), 8, [this, list](std::size_t b, std::size_t e) {
            for (std::size_t k = b; k < e; ++k) draw_shading(list[k]);
        });
        for (std::uint32_t ty = 0; ty < tiles_y_; ++ty) {
            std::uint32_t tx = 0;
            while (tx < tiles_x_) {
                if (!tile_dirty_[ty * tiles_x_ + tx]) {
                    ++tx;
                    continue;
                }
                const std::uint32_t start = tx;
                while (tx < tiles_x_ && tile_dirty_[ty * tiles_x_ + tx]) tile_dirty_[ty * tiles_x_ + tx++] = 0;
                pixel_rect r;
                r.x0 = start * tile_;
                r.x1 = std::min(width_, tx * tile_);
                r.y0 = ty * tile_;
                r.y1 = std::min(height_px_, r.y0 + tile_);
                dirty_rects_.push_back(r);
            }
        }
    }

    context ctx_;
    std::uint32_t width_ = 0, height_px_ = 0, tile_ = 16, tiles_x_ = 0, tiles_y_ = 0;
    runtime_params params_;
    float micro_scale_now_ = 1.0f;
    glm::vec2 light_{0.0f};
    vector<std::uint8_t> base_;
    vector<float> micro_;
    image_rgba8 color_;
    image_f32 height_;
    image_rgba8 normal_;
    vector<furrow_stamp> stamps_;                              // one per piece
    vector<std::uint32_t> piece_furrow_, furrow_piece_start_;  // piece -> furrow; furrow -> first piece
    vector<float> furrow_depth_, furrow_rest_;
    vector<std::uint32_t> furrow_region_;
    vector<float> load_, plastic_;
    vector<std::int64_t> level_;
    vector<std::uint32_t> furrow_tiles_, furrow_tile_start_;   // furrow -> tiles (CSR)
    vector<std::uint32_t> tile_furrows_, tile_furrow_start_;   // tile -> pieces (CSR, ascending)
    vector<au_furrow> furrow_aus_;                             // furrow -> (action unit index, weight) (CSR)
    vector<std::uint32_t> furrow_au_start_;
    vector<int> au_numbers_;
    vector<float> au_intensity_;
    vector<std::uint8_t> tile_dirty_;
    vector<std::uint32_t> dirty_tiles_;
    vector<pixel_rect> dirty_rects_;
    vector<pixel_rect> region_rects_;
    strain_rest strain_rest_;
    furrow_strain_binding binding_;
};

inline result<wrinkle_runtime> wrinkle_runtime::create(const runtime_setup& setup, const context& ctx) {
    const runtime_params& p = setup.params;
    if (!setup.base_color) return status::error(errc::invalid_argument, "wrinkle runtime: no base color texture given");
    const image_rgba8& base = *setup.base_color;
    if (base.empty())
        return status::error(errc::invalid_argument,
                             "wrinkle runtime: base color texture is %ux%u: width and height must be at least 1",
                             base.width, base.height);
    PELT_TRY(check_image_size(base.width, base.height));
    if (base.pixels.size() != std::size_t(base.width) * base.height * 4)
        return status::error(errc::invalid_argument, "base color texture holds %zu bytes, %ux%u RGBA8 needs %zu",
                             base.pixels.size(), base.width, base.height, std::size_t(base.width) * base.height * 4);
    if (setup.microstructure) {
        const image_f32& m = *setup.microstructure;
        if (m.width != base.width || m.height != base.height || m.pixels.size() != std::size_t(m.width) * m.height)
            return status::error(errc::invalid_argument, "microstructure is %ux%u, the base color texture is %ux%u",
                                 m.width, m.height, base.width, base.height);
    }
    if (p.tile_size < 4 || p.tile_size > 256)
        return status::error(errc::invalid_argument, "tile size %u must be in [4, 256]", p.tile_size);
    if (!(p.depth_quantum > 1e-7f) || !std::isfinite(p.depth_quantum))
        return status::error(errc::invalid_argument, "depth quantum %g must be > 1e-7", double(p.depth_quantum));
    if (!(p.strain_reference > 0.0f) || !std::isfinite(p.strain_reference))
        return status::error(errc::invalid_argument, "strain reference %g must be > 0", double(p.strain_reference));
    PELT_TRY(check_aging_params(p.aging));
    const shading_params& sh = p.shading;
    if (!std::isfinite(sh.light.x + sh.light.y + sh.emboss + sh.occlusion + sh.micro_scale + sh.normal_scale))
        return status::error(errc::invalid_argument, "shading parameters must be finite");
    if (setup.furrow_count > 0 && !setup.furrows)
        return status::error(errc::invalid_argument, "%zu furrows announced, furrow array is null", setup.furrow_count);
    if (setup.region_count > 0 && !setup.regions)
        return status::error(errc::invalid_argument, "%zu regions announced, region array is null", setup.region_count);
    if (setup.action_unit_count > 0 && !setup.action_units)
        return status::error(errc::invalid_argument, "%zu action units announced, table is null",
                             setup.action_unit_count);
    if (setup.furrow_count > (1u << 16))
        return status::error(errc::invalid_argument, "%zu furrows, at most 65536", setup.furrow_count);

    wrinkle_runtime rt(ctx);
    rt.params_ = p;
    rt.width_ = base.width;
    rt.height_px_ = base.height;
    rt.tile_ = p.tile_size;
    rt.tiles_x_ = (base.width + p.tile_size - 1) / p.tile_size;
    rt.tiles_y_ = (base.height + p.tile_size - 1) / p.tile_size;
    const float ll = std::sqrt(sh.light.x * sh.light.x + sh.light.y * sh.light.y);
    rt.light_ = ll > 0.0f ? sh.light / ll : glm::vec2(0.0f);
    rt.base_.assign(base.pixels.begin(), base.pixels.end());
    if (setup.microstructure) rt.micro_.assign(setup.microstructure->pixels.begin(), setup.microstructure->pixels.end());
    PELT_TRY(resize_image(rt.color_, base.width, base.height, 4, std::uint8_t(0)));
    PELT_TRY(resize_image(rt.height_, base.width, base.height, 1, 0.0f));
    if (p.normal_map) PELT_TRY(resize_image(rt.normal_, base.width, base.height, 4, std::uint8_t(0)));

    // Regions.
    for (std::size_t r = 0; r < setup.region_count; ++r) {
        pixel_rect rr = setup.regions[r].rect;
        if (rr.empty() || rr.x1 > base.width || rr.y1 > base.height)
            return status::error(errc::invalid_argument,
                                 "region %zu (%s) [%u,%u)x[%u,%u) is empty or outside the %ux%u texture", r,
                                 setup.regions[r].name ? setup.regions[r].name : "", rr.x0, rr.x1, rr.y0, rr.y1,
                                 base.width, base.height);
        rt.region_rects_.push_back(rr);
    }

    // Furrows: shape, stamp, tiles.
    const std::size_t fc = setup.furrow_count;
    vector<furrow> furrows = ctx.make_vector<furrow>();
    furrows.reserve(fc);
    rt.stamps_.reserve(fc);
    const std::uint32_t tile_count = rt.tiles_x_ * rt.tiles_y_;
    vector<std::uint8_t> mark = ctx.make_vector<std::uint8_t>(tile_count, std::uint8_t(0));
    vector<std::uint32_t> tile_count_of = ctx.make_vector<std::uint32_t>(tile_count + 1, 0u);
    rt.furrow_tile_start_.push_back(0);
    for (std::size_t f = 0; f < fc; ++f) {
        const runtime_furrow& rf = setup.furrows[f];
        if (rf.region != no_texture_region && rf.region >= setup.region_count)
            return status::error(errc::invalid_argument, "furrow %zu refers to region %u, there are %zu regions", f,
                                 rf.region, setup.region_count);
        if (!std::isfinite(rf.rest) || rf.rest < 0.0f)
            return status::error(errc::invalid_argument, "furrow %zu rest depth %g must be finite and >= 0", f,
                                 double(rf.rest));
        rt.furrow_piece_start_.push_back(static_cast<std::uint32_t>(rt.stamps_.size()));
        if (rf.stamp_count > 0 || rf.stamps) {
            if (!rf.stamps || rf.stamp_count == 0)
                return status::error(errc::invalid_argument, "furrow %zu: %zu stamps announced, stamp array is %s", f,
                                     rf.stamp_count, rf.stamps ? "given" : "null");
            if (p.drive == wrinkle_drive::strain)
                return status::error(errc::unsupported,
                                     "furrow %zu is given as stamps: the strain drive needs furrows given by UV points", f);
            if (!std::isfinite(rf.params.depth))
                return status::error(errc::invalid_argument, "furrow %zu depth is NaN or infinite", f);
            for (std::size_t k = 0; k < rf.stamp_count; ++k) {
                const furrow_stamp& st = rf.stamps[k];
                const pixel_rect& r = st.rect;
                if (r.empty() || r.x1 > base.width || r.y1 > base.height ||
                    st.values.size() != std::size_t(r.width()) * r.height())
                    return status::error(errc::invalid_argument,
                                         "furrow %zu stamp %zu: rectangle [%u,%u)x[%u,%u) is empty, outside the %ux%u "
                                         "texture or does not match its %zu values",
                                         f, k, r.x0, r.x1, r.y0, r.y1, base.width, base.height, st.values.size());
                for (float v : st.values)
                    if (!std::isfinite(v))
                        return status::error(errc::invalid_argument, "furrow %zu stamp %zu has a NaN or infinite value", f, k);
                rt.stamps_.push_back(st);
                rt.piece_furrow_.push_back(static_cast<std::uint32_t>(f));
            }
        } else {
            result<furrow> made = make_furrow(rf.points, rf.point_count, rf.params, base.width, base.height, ctx);
            if (!made) {
                status s = made.error();
                char prefix[48];
                std::snprintf(prefix, sizeof(prefix), "furrow %zu: ", f);
                s.prepend(prefix);
                return s;
            }
            furrows.push_back(std::move(*made));
            rt.stamps_.emplace_back(ctx);
            rt.piece_furrow_.push_back(static_cast<std::uint32_t>(f));
            PELT_TRY(rasterize_furrow(rt.stamps_.back(), furrows.back(),
                                      rf.region != no_texture_region ? &rt.region_rects_[rf.region] : nullptr, ctx));
        }
        rt.furrow_depth_.push_back(rf.params.depth);
        rt.furrow_rest_.push_back(rf.rest);
        rt.furrow_region_.push_back(rf.region);
        // Tiles with a non-zero texel within one texel (the shading stencil), over the furrow's pieces.
        std::fill(mark.begin(), mark.end(), std::uint8_t(0));
        for (std::size_t pc = rt.furrow_piece_start_.back(); pc < rt.stamps_.size(); ++pc) {
            const furrow_stamp& s = rt.stamps_[pc];
            for (std::uint32_t y = s.rect.y0; y < s.rect.y1; ++y)
                for (std::uint32_t x = s.rect.x0; x < s.rect.x1; ++x) {
                    if (s.at(x, y) == 0.0f) continue;
                    const std::uint32_t xa = x > 0 ? x - 1 : 0, xb = std::min(rt.width_ - 1, x + 1);
                    const std::uint32_t ya = y > 0 ? y - 1 : 0, yb = std::min(rt.height_px_ - 1, y + 1);
                    for (std::uint32_t ty = ya / rt.tile_; ty <= yb / rt.tile_; ++ty)
                        for (std::uint32_t tx = xa / rt.tile_; tx <= xb / rt.tile_; ++tx) mark[ty * rt.tiles_x_ + tx] = 1;
                }
        }
        for (std::uint32_t t = 0; t < tile_count; ++t)
            if (mark[t]) rt.furrow_tiles_.push_back(t);
        rt.furrow_tile_start_.push_back(static_cast<std::uint32_t>(rt.furrow_tiles_.size()));
    }
    rt.furrow_piece_start_.push_back(static_cast<std::uint32_t>(rt.stamps_.size()));
    // Pieces' tiles (a piece marks the tiles its own non-zero texels reach).
    vector<std::uint32_t> piece_tiles = ctx.make_vector<std::uint32_t>();
    vector<std::uint32_t> piece_tile_start = ctx.make_vector<std::uint32_t>(1, 0u);
    for (std::size_t pc = 0; pc < rt.stamps_.size(); ++pc) {
        const furrow_stamp& s = rt.stamps_[pc];
        std::fill(mark.begin(), mark.end(), std::uint8_t(0));
        for (std::uint32_t y = s.rect.y0; y < s.rect.y1; ++y)
            for (std::uint32_t x = s.rect.x0; x < s.rect.x1; ++x) {
                if (s.at(x, y) == 0.0f) continue;
                const std::uint32_t xa = x > 0 ? x - 1 : 0, xb = std::min(rt.width_ - 1, x + 1);
                const std::uint32_t ya = y > 0 ? y - 1 : 0, yb = std::min(rt.height_px_ - 1, y + 1);
                for (std::uint32_t ty = ya / rt.tile_; ty <= yb / rt.tile_; ++ty)
                    for (std::uint32_t tx = xa / rt.tile_; tx <= xb / rt.tile_; ++tx) mark[ty * rt.tiles_x_ + tx] = 1;
            }
        for (std::uint32_t t = 0; t < tile_count; ++t)
            if (mark[t]) {
                piece_tiles.push_back(t);
                ++tile_count_of[t + 1];
            }
        piece_tile_start.push_back(static_cast<std::uint32_t>(piece_tiles.size()));
    }
    // Invert: tile -> pieces, ascending piece (so furrow) order.
    for (std::uint32_t t = 0; t < tile_count; ++t) tile_count_of[t + 1] += tile_count_of[t];
    rt.tile_furrow_start_.assign(tile_count_of.begin(), tile_count_of.end());
    rt.tile_furrows_.resize(tile_count_of.back());
    for (std::size_t pc = 0; pc < rt.stamps_.size(); ++pc)
        for (std::uint32_t k = piece_tile_start[pc]; k < piece_tile_start[pc + 1]; ++k)
            rt.tile_furrows_[tile_count_of[piece_tiles[k]]++] = static_cast<std::uint32_t>(pc);

    // Action units: furrow -> (action unit index, weight).
    vector<au_furrow> pairs = ctx.make_vector<au_furrow>();     // (furrow, au index) as (furrow, weight) pairs below
    vector<std::uint32_t> pair_au = ctx.make_vector<std::uint32_t>();
    for (std::size_t a = 0; a < setup.action_unit_count; ++a) {
        const action_unit_binding& b = setup.action_units[a];
        if (!action_unit_name(b.au))
            return status::error(errc::invalid_argument,
                                 "action unit table row %zu: unknown action unit AU%d (see pelt::facs_action_units())",
                                 a, b.au);
        for (std::size_t k = 0; k < rt.au_numbers_.size(); ++k)
            if (rt.au_numbers_[k] == b.au)
                return status::error(errc::invalid_argument, "action unit AU%d (%s) appears twice in the table", b.au,
                                     action_unit_name(b.au));
        if ((b.region_count > 0 && !b.regions) || (b.furrow_count > 0 && !b.furrows))
            return status::error(errc::invalid_argument, "AU%d: null region or furrow list", b.au);
        const std::uint32_t ai = static_cast<std::uint32_t>(rt.au_numbers_.size());
        rt.au_numbers_.push_back(b.au);
        rt.au_intensity_.push_back(0.0f);
        for (std::size_t k = 0; k < b.furrow_count; ++k) {
            const au_furrow& af = b.furrows[k];
            if (af.furrow >= fc)
                return status::error(errc::invalid_argument, "AU%d refers to furrow %u, there are %zu furrows", b.au,
                                     af.furrow, fc);
            if (!std::isfinite(af.weight) || af.weight < 0.0f)
                return status::error(errc::invalid_argument, "AU%d furrow %u weight %g must be finite and >= 0",
                                     b.au, af.furrow, double(af.weight));
            pairs.push_back({af.furrow, af.weight});
            pair_au.push_back(ai);
        }
        for (std::size_t k = 0; k < b.region_count; ++k) {
            const std::uint32_t r = b.regions[k];
            if (r >= setup.region_count)
                return status::error(errc::invalid_argument, "AU%d refers to region %u, there are %zu regions", b.au, r,
                                     setup.region_count);
            for (std::size_t f = 0; f < fc; ++f) {
                if (rt.furrow_region_[f] != r) continue;
                bool listed = false;
                for (std::size_t j = 0; j < b.furrow_count; ++j) listed = listed || b.furrows[j].furrow == f;
                if (listed) continue;
                pairs.push_back({static_cast<std::uint32_t>(f), 1.0f});
                pair_au.push_back(ai);
            }
        }
    }
    rt.furrow_au_start_.assign(fc + 1, 0u);
    for (const au_furrow& pr : pairs) ++rt.furrow_au_start_[pr.furrow + 1];
    for (std::size_t f = 0; f < fc; ++f) rt.furrow_au_start_[f + 1] += rt.furrow_au_start_[f];
    rt.furrow_aus_.resize(pairs.size());
    {
        vector<std::uint32_t> fill(rt.furrow_au_start_.begin(), rt.furrow_au_start_.end() - 1,
                                   ctx.allocator_for<std::uint32_t>());
        for (std::size_t k = 0; k < pairs.size(); ++k)  // stored as (action unit index, weight)
            rt.furrow_aus_[fill[pairs[k].furrow]++] = {pair_au[k], pairs[k].weight};
    }

    // Strain drive: rest frames and triangles under each furrow.
    if (p.drive == wrinkle_drive::strain) {
        if (setup.rest_mesh.positions.empty())
            return status::error(errc::invalid_argument, "strain drive needs the rest mesh (with UVs)");
        auto rest = strain_rest::build(setup.rest_mesh, ctx);
        if (!rest) return rest.error();
        rt.strain_rest_ = std::move(*rest);
        vector<const furrow*> ptrs = ctx.make_vector<const furrow*>();
        for (const furrow& f : furrows) ptrs.push_back(&f);
        auto b = furrow_strain_binding::build(setup.rest_mesh, ptrs.data(), ptrs.size(), 4.0f, ctx);
        if (!b) return b.error();
        rt.binding_ = std::move(*b);
    }

    rt.load_.assign(fc, 0.0f);
    rt.plastic_.assign(fc, 0.0f);
    rt.level_.assign(fc, 0);
    rt.tile_dirty_.assign(tile_count, std::uint8_t(1));
    rt.dirty_rects_.reserve(tile_count);
    rt.dirty_tiles_.reserve(tile_count);
    rt.advance(0.0f, vec3_view(), true);  // every tile is dirty: the first full draw
    return rt;
}

PELT_NAMESPACE_END

#endif  // PELT_WRINKLES_RUNTIME_HPP
