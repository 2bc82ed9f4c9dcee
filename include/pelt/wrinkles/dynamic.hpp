// pelt/wrinkles/dynamic.hpp - how deep a furrow is at this instant:
// expressive (elastic) depth from the compression of the skin under it, and
// age depth from a linear plastic model.
//
// Technique: Wu, Kalra, Moccozet, Magnenat-Thalmann, "Simulating wrinkles and
// skin aging", The Visual Computer 1999. Expressive wrinkles follow the
// compressive strain perpendicular to the furrow line; aging adds a plastic
// deformation that grows linearly with the load and the time it is held,
// with an empirical rate that increases with age, and never recovers:
//   plastic' = rate * (1 + age * age_rate_gain) * max(0, load - yield)
//   depth    = furrow depth * (rest + elastic_gain * load + plastic + age * age_depth)
//
// Complexity: binding is O(samples * triangles per UV grid cell) once;
// compression per frame is O(bound samples). Allocates only when binding
// (the UV grid and the per-furrow sample lists, through the context).
#ifndef PELT_WRINKLES_DYNAMIC_HPP
#define PELT_WRINKLES_DYNAMIC_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/status.hpp"
#include "pelt/wrinkles/furrows.hpp"
#include "pelt/wrinkles/strain.hpp"

#include <glm/vec2.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

PELT_NAMESPACE_BEGIN

struct aging_params {
    float age = 0.0f;             ///< 0 (young) .. 1 (old)
    float plastic_rate = 0.02f;   ///< plastic depth gained per second under unit load at age 0
    float age_rate_gain = 4.0f;   ///< the rate is multiplied by 1 + age * age_rate_gain
    float yield = 0.1f;           ///< loads at or below this leave no permanent trace
    float max_plastic = 1.0f;     ///< plastic depth saturates here
    float age_depth = 0.6f;       ///< depth added at age 1 without any load (relative to the furrow depth)
    float elastic_gain = 1.0f;    ///< expressive depth per unit load
};

inline status check_aging_params(const aging_params& a) noexcept {
    const float v[] = {a.age, a.plastic_rate, a.age_rate_gain, a.yield, a.max_plastic, a.age_depth, a.elastic_gain};
    for (float x : v)
        if (!std::isfinite(x) || x < 0.0f)
            return status::error(errc::invalid_argument, "aging parameters must be finite and >= 0 (got %g)", double(x));
    if (a.age > 1.0f) return status::error(errc::invalid_argument, "age %g must be in [0, 1]", double(a.age));
    return status::success();
}

/// One step of the linear plastic model: the plastic depth after holding
/// `load` for `dt` seconds. Never decreases.
inline float plastic_step(float plastic, float load, float dt, const aging_params& a) noexcept {
    const float excess = load - a.yield;
    if (!(excess > 0.0f) || !(dt > 0.0f)) return plastic;
    const float p = plastic + a.plastic_rate * (1.0f + a.age * a.age_rate_gain) * excess * dt;
    return p < a.max_plastic ? p : (plastic > a.max_plastic ? plastic : a.max_plastic);
}

/// Depth multiplier of a furrow (times its furrow_params::depth).
inline float furrow_depth_factor(float rest, float load, float plastic, const aging_params& a) noexcept {
    return rest + a.elastic_gain * load + plastic + a.age * a.age_depth;
}

/// Which triangles lie under which furrow, and the furrow's direction there.
class furrow_strain_binding {
public:
    struct sample {
        std::uint32_t triangle;
        glm::vec2 tangent;  ///< UV tangent of the furrow at that point
    };

    explicit furrow_strain_binding(const context& ctx = default_context())
        : samples_(ctx.allocator_for<sample>()), offsets_(ctx.allocator_for<std::uint32_t>()) {}

    /// Bind furrows to the triangles of `rest` (needs UVs) under their centre
    /// lines, one sample about every `spacing_px` pixels. Samples over no
    /// triangle (UV gaps) are skipped; a furrow over no triangle at all is an error.
    static result<furrow_strain_binding> build(const mesh_view& rest, const furrow* const* furrows, std::size_t count,
                                               float spacing_px = 4.0f, const context& ctx = default_context()) {
        PELT_TRY(validate(rest));
        if (rest.uvs.empty())
            return status::error(errc::invalid_mesh, "mesh has no UVs: furrows cannot be placed on its triangles");
        if (!(spacing_px >= 0.5f) || !std::isfinite(spacing_px))
            return status::error(errc::invalid_argument, "sample spacing %g px must be >= 0.5", double(spacing_px));
        furrow_strain_binding b(ctx);
        // Uniform UV grid of triangle ids (CSR).
        const std::size_t tc = rest.triangle_count();
        const std::uint32_t g = static_cast<std::uint32_t>(std::max(1.0, std::min(512.0, std::sqrt(double(tc)))));
        vector<std::uint32_t> cell_start = ctx.make_vector<std::uint32_t>(std::size_t(g) * g + 1, 0u);
        vector<std::uint32_t> cell_items = ctx.make_vector<std::uint32_t>();
        auto cell_range = [&](std::size_t t, std::uint32_t& cx0, std::uint32_t& cy0, std::uint32_t& cx1,
                              std::uint32_t& cy1) {
            const glm::uvec3 f = rest.triangle(t);
            const glm::vec2 a = rest.uvs[f.x], bb = rest.uvs[f.y], c = rest.uvs[f.z];
            auto cl = [&](float v) {
                const float x = std::floor(v * float(g));
                return static_cast<std::uint32_t>(x < 0.0f ? 0.0f : (x > float(g - 1) ? float(g - 1) : x));
            };
            cx0 = cl(std::min({a.x, bb.x, c.x}));
            cx1 = cl(std::max({a.x, bb.x, c.x}));
            cy0 = cl(std::min({a.y, bb.y, c.y}));
            cy1 = cl(std::max({a.y, bb.y, c.y}));
        };
        for (std::size_t t = 0; t < tc; ++t) {
            std::uint32_t x0, y0, x1, y1;
            cell_range(t, x0, y0, x1, y1);
            for (std::uint32_t y = y0; y <= y1; ++y)
                for (std::uint32_t x = x0; x <= x1; ++x) ++cell_start[std::size_t(y) * g + x + 1];
        }
        for (std::size_t i = 1; i < cell_start.size(); ++i) cell_start[i] += cell_start[i - 1];
        cell_items.resize(cell_start.back());
        {
            vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1, ctx.allocator_for<std::uint32_t>());
            for (std::size_t t = 0; t < tc; ++t) {
                std::uint32_t x0, y0, x1, y1;
                cell_range(t, x0, y0, x1, y1);
                for (std::uint32_t y = y0; y <= y1; ++y)
                    for (std::uint32_t x = x0; x <= x1; ++x)
                        cell_items[fill[std::size_t(y) * g + x]++] = static_cast<std::uint32_t>(t);
            }
        }
        auto locate = [&](glm::vec2 p) -> std::uint32_t {
            if (!(p.x >= 0.0f && p.x <= 1.0f && p.y >= 0.0f && p.y <= 1.0f)) return 0xFFFFFFFFu;
            const std::uint32_t cx = std::min(g - 1, static_cast<std::uint32_t>(p.x * float(g)));
            const std::uint32_t cy = std::min(g - 1, static_cast<std::uint32_t>(p.y * float(g)));
            const std::size_t c = std::size_t(cy) * g + cx;
            for (std::uint32_t k = cell_start[c]; k < cell_start[c + 1]; ++k) {
                const std::uint32_t t = cell_items[k];
                const glm::uvec3 f = rest.triangle(t);
                const glm::dvec2 a(rest.uvs[f.x]), bb(rest.uvs[f.y]), cc(rest.uvs[f.z]), q(p);
                const double d = (bb.x - a.x) * (cc.y - a.y) - (cc.x - a.x) * (bb.y - a.y);
                if (!(std::fabs(d) > 0.0)) continue;
                const double l1 = ((q.x - a.x) * (cc.y - a.y) - (cc.x - a.x) * (q.y - a.y)) / d;
                const double l2 = ((bb.x - a.x) * (q.y - a.y) - (q.x - a.x) * (bb.y - a.y)) / d;
                const double eps = -1e-9;
                if (l1 >= eps && l2 >= eps && 1.0 - l1 - l2 >= eps) return t;
            }
            return 0xFFFFFFFFu;
        };
        b.offsets_.push_back(0);
        for (std::size_t i = 0; i < count; ++i) {
            if (furrows == nullptr || furrows[i] == nullptr)
                return status::error(errc::invalid_argument, "furrow %zu is null", i);
            const furrow& f = *furrows[i];
            const auto& s = f.samples();
            const float w = float(f.texture_width()), h = float(f.texture_height());
            float since = spacing_px;
            const std::size_t before = b.samples_.size();
            for (std::size_t k = 0; k < s.size(); ++k) {
                if (k > 0) since += glm::length(s[k].pixel - s[k - 1].pixel);
                if (since < spacing_px && k + 1 != s.size()) continue;
                since = 0.0f;
                const std::uint32_t t = locate(glm::vec2(s[k].pixel.x / w, s[k].pixel.y / h));
                if (t != 0xFFFFFFFFu) b.samples_.push_back({t, s[k].tangent});
            }
            if (b.samples_.size() == before)
                return status::error(errc::invalid_argument,
                                     "furrow %zu lies over no triangle of the mesh in UV space: check the UVs", i);
            b.offsets_.push_back(static_cast<std::uint32_t>(b.samples_.size()));
        }
        return b;
    }

    std::size_t furrow_count() const noexcept { return offsets_.empty() ? 0 : offsets_.size() - 1; }
    const sample* samples_of(std::size_t f) const noexcept { return samples_.data() + offsets_[f]; }
    std::size_t sample_count(std::size_t f) const noexcept { return offsets_[f + 1] - offsets_[f]; }

    /// Mean compression across furrow f for the current positions (no checks:
    /// `current` must hold one position per rest vertex).
    float compression(std::size_t f, const strain_rest& rest, const vec3_view& current) const noexcept {
        const std::size_t n = sample_count(f);
        if (n == 0) return 0.0f;
        const sample* s = samples_of(f);
        float sum = 0.0f;
        for (std::size_t k = 0; k < n; ++k) sum += rest.compression_across(s[k].triangle, current, s[k].tangent);
        return sum / float(n);
    }

private:
    vector<sample> samples_;
    vector<std::uint32_t> offsets_;
};

PELT_NAMESPACE_END

#endif  // PELT_WRINKLES_DYNAMIC_HPP
