// pelt/tissue/action_units.hpp - FACS action units to muscle activations.
//
// Technique: the Facial Action Coding System (Ekman and Friesen, 1978) names
// the muscles behind each action unit; an expression is a set of action-unit
// intensities in [0, 1], and a muscle's activation is the weighted sum of
// the intensities of the units that use it, clamped to [0, 1]. The action
// unit numbers are pelt/anatomy/facs.hpp's (pelt::facs_action_units()), shared
// with the wrinkle runtime, so one expression drives both the muscles and the
// action-unit wrinkle regions.
//
// Complexity: O(rows) per change. Allocates the table at make(); set() and
// activations() allocate nothing.
#ifndef PELT_TISSUE_ACTION_UNITS_HPP
#define PELT_TISSUE_ACTION_UNITS_HPP

#include "pelt/anatomy/facs.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/status.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

PELT_NAMESPACE_BEGIN

/// One row of an action-unit table: action unit `au` drives muscle `muscle`
/// with `weight` (activation += weight * intensity).
struct au_muscle {
    int au = 0;
    std::uint32_t muscle = 0;
    float weight = 1.0f;
};

/// The muscles FACS names for each action unit, by pelt's muscle naming
/// ("frontalis.medial" matches muscles named "frontalis.medial",
/// "frontalis.medial.L", ...). AU26 and AU27 move the jaw (the engine's
/// skeleton), not a skin muscle, and have no rows.
struct facs_muscle_row {
    int au;
    const char* muscle;
    float weight;
};

inline const facs_muscle_row* facs_muscle_table(std::size_t* count) noexcept {
    static constexpr facs_muscle_row table[] = {
        {1, "frontalis.medial", 1.0f},
        {2, "frontalis.lateral", 1.0f},
        {4, "corrugator", 1.0f},
        {4, "procerus", 1.0f},
        {4, "depressor_supercilii", 1.0f},
        {5, "levator_palpebrae", 1.0f},
        {6, "orbicularis_oculi.orbital", 1.0f},
        {7, "orbicularis_oculi.palpebral", 1.0f},
        {9, "levator_labii_alaeque_nasi", 1.0f},
        {10, "levator_labii", 1.0f},
        {11, "zygomaticus_minor", 1.0f},
        {12, "zygomaticus_major", 1.0f},
        {13, "levator_anguli_oris", 1.0f},
        {14, "buccinator", 1.0f},
        {15, "depressor_anguli_oris", 1.0f},
        {16, "depressor_labii", 1.0f},
        {17, "mentalis", 1.0f},
        {18, "incisivus", 1.0f},
        {20, "risorius", 1.0f},
        {20, "platysma", 0.5f},
        {22, "orbicularis_oris", 0.6f},
        {23, "orbicularis_oris", 0.8f},
        {24, "orbicularis_oris", 1.0f},
        {25, "depressor_labii", 0.5f},
        {28, "orbicularis_oris", 1.0f},
        {43, "orbicularis_oculi.palpebral", 1.0f},
        {45, "orbicularis_oculi.palpebral", 1.0f},
        {46, "orbicularis_oculi.palpebral", 1.0f},
    };
    if (count) *count = sizeof(table) / sizeof(table[0]);
    return table;
}

namespace detail {
// "a.b" matches "a.b", "a.b.L", "a.b.anything": a prefix ending at a dot.
inline bool muscle_name_matches(const char* name, const char* canonical) noexcept {
    if (!name || !canonical) return false;
    const std::size_t n = std::strlen(canonical);
    return std::strncmp(name, canonical, n) == 0 && (name[n] == '\0' || name[n] == '.');
}
}  // namespace detail

class action_unit_map {
public:
    explicit action_unit_map(const context& ctx = default_context())
        : rows_(ctx.allocator_for<au_muscle>()), aus_(ctx.allocator_for<int>()), intensity_(ctx.allocator_for<float>()) {}

    /// A table over `muscle_count` muscles. Unknown action units (not in
    /// pelt::facs_action_units()), muscles out of range and negative or
    /// non-finite weights are errors.
    static result<action_unit_map> make(const au_muscle* rows, std::size_t count, std::size_t muscle_count,
                                        const context& ctx = default_context()) {
        if (count > 0 && rows == nullptr)
            return status::error(errc::invalid_argument, "%zu action-unit rows announced, table is null", count);
        action_unit_map m(ctx);
        m.muscle_count_ = muscle_count;
        std::size_t known = 0;
        const action_unit_info* info = facs_action_units(&known);
        m.aus_.reserve(known);
        for (std::size_t i = 0; i < known; ++i) m.aus_.push_back(info[i].number);
        m.intensity_.assign(known, 0.0f);
        for (std::size_t r = 0; r < count; ++r) {
            const au_muscle& row = rows[r];
            if (!action_unit_name(row.au))
                return status::error(errc::invalid_argument,
                                     "action-unit row %zu: unknown action unit AU%d (see pelt::facs_action_units())", r,
                                     row.au);
            if (row.muscle >= muscle_count)
                return status::error(errc::invalid_argument, "action-unit row %zu (AU%d) refers to muscle %u, there are %zu",
                                     r, row.au, row.muscle, muscle_count);
            if (!std::isfinite(row.weight) || row.weight < 0.0f)
                return status::error(errc::invalid_argument, "action-unit row %zu (AU%d) weight %g must be finite and >= 0",
                                     r, row.au, double(row.weight));
            m.rows_.push_back(row);
        }
        return m;
    }

    /// The FACS table (facs_muscle_table) resolved against muscle names.
    /// Muscles whose names match no row are left to set_activation.
    static result<action_unit_map> from_names(const char* const* names, std::size_t muscle_count,
                                              const context& ctx = default_context()) {
        if (muscle_count > 0 && names == nullptr)
            return status::error(errc::invalid_argument, "%zu muscle names announced, list is null", muscle_count);
        std::size_t n = 0;
        const facs_muscle_row* t = facs_muscle_table(&n);
        vector<au_muscle> rows = ctx.make_vector<au_muscle>();
        for (std::size_t k = 0; k < n; ++k)
            for (std::size_t m = 0; m < muscle_count; ++m)
                if (detail::muscle_name_matches(names[m], t[k].muscle))
                    rows.push_back({t[k].au, static_cast<std::uint32_t>(m), t[k].weight});
        return make(rows.data(), rows.size(), muscle_count, ctx);
    }

    /// Set an action unit's intensity in [0, 1].
    status set(int au, float intensity) noexcept {
        if (!action_unit_name(au))
            return status::error(errc::invalid_argument, "unknown action unit AU%d: see pelt::facs_action_units()", au);
        if (!(intensity >= 0.0f && intensity <= 1.0f))
            return status::error(errc::invalid_argument, "AU%d intensity %g must be in [0, 1]", au, double(intensity));
        for (std::size_t i = 0; i < aus_.size(); ++i)
            if (aus_[i] == au) intensity_[i] = intensity;
        return status::success();
    }
    float intensity(int au) const noexcept {
        for (std::size_t i = 0; i < aus_.size(); ++i)
            if (aus_[i] == au) return intensity_[i];
        return 0.0f;
    }
    /// Whether any row drives muscle m.
    bool drives(std::size_t m) const noexcept {
        for (const au_muscle& r : rows_)
            if (r.muscle == m) return true;
        return false;
    }
    /// Activation of muscle m: clamp(sum of weight * intensity, 0, 1).
    float activation(std::size_t m) const noexcept {
        float a = 0.0f;
        for (const au_muscle& r : rows_)
            if (r.muscle == m) a += r.weight * intensity(r.au);
        return a < 0.0f ? 0.0f : (a > 1.0f ? 1.0f : a);
    }
    const vector<au_muscle>& rows() const noexcept { return rows_; }
    std::size_t muscle_count() const noexcept { return muscle_count_; }

private:
    vector<au_muscle> rows_;
    vector<int> aus_;
    vector<float> intensity_;
    std::size_t muscle_count_ = 0;
};

PELT_NAMESPACE_END

#endif  // PELT_TISSUE_ACTION_UNITS_HPP
