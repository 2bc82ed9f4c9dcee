// pelt/skin/topology_rules.hpp - the anatomical topology rules that filter
// the half skin's triangulation, after "Anatomy-guided bottom-up creature
// skinning" (Navarro Newball, Herrera Botero, Loaiza Buitrago): no triangle
// joins more than two points of one hole region (eyes, nose, ear roots,
// mouth), and lower-neck points join only neck points. Rules are data
// (pelt::topology_rule in a skin_recipe) so other creatures add theirs.
//
//   at_most_two: for each listed region, a triangle with all three points in
//                it is removed.
//   joins_only:  a triangle with a point in a listed region is removed unless
//                every point is in a listed region or in `allowed`.
//
// Complexity: compiling is O(rules x regions x names); testing a triangle is
// O(listed regions). Allocations: the compiled tables (context allocator).
#ifndef PELT_SKIN_TOPOLOGY_RULES_HPP
#define PELT_SKIN_TOPOLOGY_RULES_HPP

#include "pelt/anatomy/feature_points.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"

#include <cstdint>

PELT_NAMESPACE_BEGIN

/// Rules resolved against a region names table.
class compiled_rules {
public:
    explicit compiled_rules(const context& ctx = default_context())
        : kind_(ctx.allocator_for<rule_kind>()), start_(ctx.allocator_for<std::uint32_t>()),
          listed_(ctx.allocator_for<region_id>()), allowed_start_(ctx.allocator_for<std::uint32_t>()),
          allowed_(ctx.allocator_for<region_id>()) {}

    /// Resolve `rules` against `region_names`. A rule naming a region no
    /// feature point has is an error (a typo would silently disable it),
    /// unless `allow_missing` (shared rule sets across creatures).
    static result<compiled_rules> compile(const vector<topology_rule>& rules, const vector<name_string>& region_names,
                                          bool allow_missing = false, const context& ctx = default_context()) {
        compiled_rules c(ctx);
        c.start_.push_back(0);
        c.allowed_start_.push_back(0);
        auto find = [&](const name_string& n) -> region_id {
            for (std::size_t i = 0; i < region_names.size(); ++i)
                if (region_names[i] == n) return static_cast<region_id>(i);
            return no_region;
        };
        for (std::size_t i = 0; i < rules.size(); ++i) {
            const topology_rule& r = rules[i];
            if (r.regions.empty())
                return status::error(errc::invalid_argument, "topology rule %zu '%s' lists no regions", i, r.name.c_str());
            if (r.kind == rule_kind::joins_only && r.allowed.empty())
                return status::error(errc::invalid_argument, "topology rule %zu '%s' (joins_only) has no 'allowed' regions", i,
                                     r.name.c_str());
            for (int pass = 0; pass < 2; ++pass) {
                const vector<name_string>& names = pass == 0 ? r.regions : r.allowed;
                for (const name_string& n : names) {
                    const region_id id = find(n);
                    if (id == no_region) {
                        if (allow_missing) continue;
                        return status::error(errc::invalid_argument,
                                             "topology rule %zu '%s' names region '%s', which no feature point has", i,
                                             r.name.c_str(), n.c_str());
                    }
                    (pass == 0 ? c.listed_ : c.allowed_).push_back(id);
                }
            }
            c.kind_.push_back(r.kind);
            c.start_.push_back(static_cast<std::uint32_t>(c.listed_.size()));
            c.allowed_start_.push_back(static_cast<std::uint32_t>(c.allowed_.size()));
        }
        return c;
    }

    std::size_t size() const noexcept { return kind_.size(); }

    /// The first rule that removes a triangle with these labels, or -1.
    int violated(const region_id lab[3]) const noexcept {
        for (std::size_t r = 0; r < kind_.size(); ++r) {
            if (kind_[r] == rule_kind::at_most_two) {
                for (std::uint32_t k = start_[r]; k < start_[r + 1]; ++k) {
                    const region_id id = listed_[k];
                    if (lab[0] == id && lab[1] == id && lab[2] == id) return int(r);
                }
            } else {
                bool touches = false, all_ok = true;
                for (int j = 0; j < 3; ++j) {
                    bool listed = false, allowed = false;
                    for (std::uint32_t k = start_[r]; k < start_[r + 1]; ++k) listed |= lab[j] == listed_[k];
                    for (std::uint32_t k = allowed_start_[r]; k < allowed_start_[r + 1]; ++k) allowed |= lab[j] == allowed_[k];
                    touches |= listed;
                    all_ok &= listed || allowed;
                }
                if (touches && !all_ok) return int(r);
            }
        }
        return -1;
    }

private:
    vector<rule_kind> kind_;
    vector<std::uint32_t> start_;
    vector<region_id> listed_;
    vector<std::uint32_t> allowed_start_;
    vector<region_id> allowed_;
};

PELT_NAMESPACE_END

#endif  // PELT_SKIN_TOPOLOGY_RULES_HPP
