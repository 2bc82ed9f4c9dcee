// pelt/io/recipe_json.hpp - skin recipes (feature generators, outline,
// topology rules) read from and written to JSON.
//
// The text goes through pelt/io/json.hpp (nlohmann-json's SAX parser: strict
// RFC 8259, no duplicate keys, depth at most 64, never throws), because a
// recipe may be untrusted and must never abort. Errors name the line and
// column, and for recipe fields the generator or rule and the field:
// "generator 1 'eye.L': field 'count' (line 3 column 40) must be an integer".
// Unknown fields are errors (typos must not be silently ignored). The recipe
// itself is plain C++ (pelt/anatomy/feature_points.hpp): the header-only core
// never parses text.
//
// Complexity: O(text length). Allocations: the JSON document (context
// allocator), the recipe's own vectors/strings; the writer builds an
// nlohmann::ordered_json.
//
// Format (all fields but "name" and "kind" optional, defaults as in
// feature_generator; docs/recipes.md describes every kind and rule):
//   { "generators": [ { "name": "eye.L", "kind": "eyelid_ring", "parts": ["organ.eye.L"],
//                       "count": 12, "distance": 0.003, "inclination_deg": 50, "hole": true, "closed": true }, ... ],
//     "outline": ["profile", "mouth.upper", "-mouth.lower", ...],
//     "rules": [ { "name": "holes", "kind": "at_most_two", "regions": ["eye.L", "mouth"] },
//                { "name": "neck", "kind": "joins_only", "regions": ["neck.lower"], "allowed": ["neck", "neck.lower"] } ] }
// Generator fields: name, kind, parts (or "part"), source, region, ring_regions, count, threshold,
// distance, inclination_deg, direction [x,y,z], radii [...], angle_begin_deg, angle_end_deg, t_begin,
// t_end, which ["left","right","up","down","front","back"], projected_rings, ring_begin, ring_end, hole, closed, midline,
// project, points [[x,y,z], ...].
#ifndef PELT_IO_RECIPE_JSON_HPP
#define PELT_IO_RECIPE_JSON_HPP

#include "pelt/anatomy/feature_points.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/name.hpp"
#include "pelt/core/status.hpp"
#include "pelt/io/json.hpp"

#include <nlohmann/json.hpp>

#include <glm/vec3.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

PELT_NAMESPACE_BEGIN

namespace detail {

/// Field readers; `who` is e.g. "generator 'eye.L'".
struct recipe_reader {
    const json_document& doc;
    const char* who;

    status bad(const json_node& n, const char* what) const {
        return status::error(errc::parse_error, "skin recipe %s: field '%s' (line %u column %u) %s", who, doc.key_of(n).c_str(),
                             n.line, n.column, what);
    }
    status get(float& out, const json_node& n) const {
        if (n.type != json_type::number) return bad(n, "must be a number");
        if (std::fabs(n.number) > 3.0e38) return bad(n, "is out of the float range");
        out = float(n.number);
        return status::success();
    }
    status get(int& out, const json_node& n) const {
        if (n.type != json_type::number || n.number != std::floor(n.number) || std::fabs(n.number) > 1e9)
            return bad(n, "must be an integer");
        out = int(n.number);
        return status::success();
    }
    status get(bool& out, const json_node& n) const {
        if (n.type != json_type::boolean) return bad(n, "must be true or false");
        out = n.boolean;
        return status::success();
    }
    status get(name_string& out, const json_node& n) const {
        if (n.type != json_type::string) return bad(n, "must be a string");
        if (n.str_len > name_string::capacity) return bad(n, "is longer than pelt::name_string::capacity (63 characters)");
        out = doc.view_of(n);
        return status::success();
    }
    status get(vector<name_string>& out, const json_node& n) const {
        if (n.type != json_type::array) return bad(n, "must be an array of strings");
        out.clear();
        for (std::uint32_t c = n.first; c != 0xFFFFFFFFu; c = doc.node(c).next) {
            if (doc.node(c).type != json_type::string) return bad(n, "must hold only strings");
            if (doc.node(c).str_len > name_string::capacity)
                return bad(n, "holds a string longer than pelt::name_string::capacity (63 characters)");
            out.push_back(name_string(doc.view_of(doc.node(c))));
        }
        return status::success();
    }
    status get(vector<float>& out, const json_node& n) const {
        if (n.type != json_type::array) return bad(n, "must be an array of numbers");
        out.clear();
        for (std::uint32_t c = n.first; c != 0xFFFFFFFFu; c = doc.node(c).next) {
            if (doc.node(c).type != json_type::number) return bad(n, "must hold only numbers");
            if (std::fabs(doc.node(c).number) > 3.0e38) return bad(n, "holds a number out of the float range");
            out.push_back(float(doc.node(c).number));
        }
        return status::success();
    }
    status get3(glm::vec3& out, const json_node& n) const {
        if (n.type != json_type::array || n.count != 3) return bad(n, "must be an array of three numbers");
        int k = 0;
        for (std::uint32_t c = n.first; c != 0xFFFFFFFFu; c = doc.node(c).next, ++k) {
            if (doc.node(c).type != json_type::number) return bad(n, "must hold three numbers");
            if (std::fabs(doc.node(c).number) > 3.0e38) return bad(n, "holds a number out of the float range");
            out[k] = float(doc.node(c).number);
        }
        return status::success();
    }
};

inline status read_generator(feature_generator& g, const json_document& doc, const json_node& obj, std::size_t index) {
    if (obj.type != json_type::object)
        return status::error(errc::parse_error, "skin recipe generator %zu (line %u column %u) must be an object", index,
                             obj.line, obj.column);
    // Name and kind first, so every later error can name the generator.
    bool have_kind = false;
    for (std::uint32_t c = obj.first; c != 0xFFFFFFFFu; c = doc.node(c).next) {
        const json_node& n = doc.node(c);
        if (doc.key_is(n, "name") && n.type == json_type::string) {
            if (n.str_len > name_string::capacity)
                return status::error(errc::parse_error, "skin recipe generator %zu (line %u column %u) has a name longer than 63 characters",
                                     index, n.line, n.column);
            g.name = doc.view_of(n);
        }
    }
    char who[200];
    std::snprintf(who, sizeof(who), "generator %zu '%s'", index, g.name.c_str());
    recipe_reader rd{doc, who};
    if (g.name.empty()) return status::error(errc::parse_error, "skin recipe generator %zu (line %u column %u) needs a string 'name'",
                                                        index, obj.line, obj.column);
    for (std::uint32_t c = obj.first; c != 0xFFFFFFFFu; c = doc.node(c).next) {
        const json_node& n = doc.node(c);
        if (doc.key_is(n, "name")) continue;
        if (doc.key_is(n, "kind")) {
            name_string k;
            PELT_TRY(rd.get(k, n));
            const generator_kind all[] = {generator_kind::muscle_path, generator_kind::extremes, generator_kind::eyelid_ring,
                                          generator_kind::marker_axis, generator_kind::plane_outline, generator_kind::displaced,
                                          generator_kind::mirrored, generator_kind::points};
            for (generator_kind gk : all)
                if (k == generator_kind_name(gk)) g.kind = gk, have_kind = true;
            if (k == "nose_outline") g.kind = generator_kind::plane_outline, have_kind = true;
            if (!have_kind)
                return rd.bad(n, "must be one of muscle_path, extremes, eyelid_ring, marker_axis, plane_outline, nose_outline, "
                                 "displaced, mirrored, points");
        } else if (doc.key_is(n, "parts")) {
            PELT_TRY(rd.get(g.parts, n));
        } else if (doc.key_is(n, "part")) {
            name_string p;
            PELT_TRY(rd.get(p, n));
            g.parts.assign(1, p);
        } else if (doc.key_is(n, "source")) {
            PELT_TRY(rd.get(g.source, n));
        } else if (doc.key_is(n, "region")) {
            PELT_TRY(rd.get(g.region, n));
        } else if (doc.key_is(n, "ring_regions")) {
            PELT_TRY(rd.get(g.ring_regions, n));
        } else if (doc.key_is(n, "count")) {
            PELT_TRY(rd.get(g.count, n));
        } else if (doc.key_is(n, "threshold")) {
            PELT_TRY(rd.get(g.threshold, n));
        } else if (doc.key_is(n, "distance")) {
            PELT_TRY(rd.get(g.distance, n));
        } else if (doc.key_is(n, "inclination_deg")) {
            PELT_TRY(rd.get(g.inclination_deg, n));
        } else if (doc.key_is(n, "direction")) {
            PELT_TRY(rd.get3(g.direction, n));
        } else if (doc.key_is(n, "radii")) {
            PELT_TRY(rd.get(g.radii, n));
        } else if (doc.key_is(n, "angle_begin_deg")) {
            PELT_TRY(rd.get(g.angle_begin_deg, n));
        } else if (doc.key_is(n, "angle_end_deg")) {
            PELT_TRY(rd.get(g.angle_end_deg, n));
        } else if (doc.key_is(n, "t_begin")) {
            PELT_TRY(rd.get(g.t_begin, n));
        } else if (doc.key_is(n, "t_end")) {
            PELT_TRY(rd.get(g.t_end, n));
        } else if (doc.key_is(n, "projected_rings")) {
            PELT_TRY(rd.get(g.projected_rings, n));
        } else if (doc.key_is(n, "ring_begin")) {
            PELT_TRY(rd.get(g.ring_begin, n));
        } else if (doc.key_is(n, "ring_end")) {
            PELT_TRY(rd.get(g.ring_end, n));
        } else if (doc.key_is(n, "hole")) {
            PELT_TRY(rd.get(g.hole, n));
        } else if (doc.key_is(n, "closed")) {
            PELT_TRY(rd.get(g.closed, n));
        } else if (doc.key_is(n, "midline")) {
            PELT_TRY(rd.get(g.midline, n));
        } else if (doc.key_is(n, "project")) {
            PELT_TRY(rd.get(g.project, n));
        } else if (doc.key_is(n, "which")) {
            vector<name_string> w(g.parts.get_allocator());
            PELT_TRY(rd.get(w, n));
            g.which = 0;
            const char* names[6] = {"left", "right", "up", "down", "front", "back"};
            for (const name_string& s : w) {
                int bit = -1;
                for (int b = 0; b < 6; ++b)
                    if (s == names[b]) bit = b;
                if (bit < 0) return rd.bad(n, "must hold only left, right, up, down, front, back");
                g.which = std::uint8_t(g.which | (1u << bit));
            }
        } else if (doc.key_is(n, "points")) {
            if (n.type != json_type::array) return rd.bad(n, "must be an array of [x, y, z]");
            g.points.clear();
            for (std::uint32_t p = n.first; p != 0xFFFFFFFFu; p = doc.node(p).next) {
                glm::vec3 v(0.0f);
                PELT_TRY(rd.get3(v, doc.node(p)));
                g.points.push_back(v);
            }
        } else {
            return rd.bad(n, "is not a generator field");
        }
    }
    if (!have_kind) return status::error(errc::parse_error, "skin recipe %s needs a 'kind'", who);
    return status::success();
}

inline status read_rule(topology_rule& r, const json_document& doc, const json_node& obj, std::size_t index) {
    if (obj.type != json_type::object)
        return status::error(errc::parse_error, "skin recipe rule %zu (line %u column %u) must be an object", index, obj.line,
                             obj.column);
    char who[200];
    std::snprintf(who, sizeof(who), "rule %zu", index);
    recipe_reader rd{doc, who};
    bool have_kind = false;
    for (std::uint32_t c = obj.first; c != 0xFFFFFFFFu; c = doc.node(c).next) {
        const json_node& n = doc.node(c);
        if (doc.key_is(n, "name")) {
            PELT_TRY(rd.get(r.name, n));
        } else if (doc.key_is(n, "kind")) {
            name_string k;
            PELT_TRY(rd.get(k, n));
            if (k == "at_most_two") r.kind = rule_kind::at_most_two;
            else if (k == "joins_only") r.kind = rule_kind::joins_only;
            else return rd.bad(n, "must be at_most_two or joins_only");
            have_kind = true;
        } else if (doc.key_is(n, "regions")) {
            PELT_TRY(rd.get(r.regions, n));
        } else if (doc.key_is(n, "allowed")) {
            PELT_TRY(rd.get(r.allowed, n));
        } else {
            return rd.bad(n, "is not a rule field (name, kind, regions, allowed)");
        }
    }
    if (!have_kind) return status::error(errc::parse_error, "skin recipe %s needs a 'kind'", who);
    if (r.regions.empty()) return status::error(errc::parse_error, "skin recipe %s needs a non-empty 'regions'", who);
    if (r.kind == rule_kind::joins_only && r.allowed.empty())
        return status::error(errc::parse_error, "skin recipe %s (joins_only) needs a non-empty 'allowed'", who);
    return status::success();
}

}  // namespace detail

/// Parse a skin recipe from JSON text.
inline result<skin_recipe> read_skin_recipe_json(const char* text, std::size_t length, const context& ctx = default_context()) {
    detail::json_document doc(ctx);
    PELT_TRY(doc.parse(text, length));
    const detail::json_node& root = doc.node(doc.root());
    if (root.type != detail::json_type::object) return status::error(errc::parse_error, "skin recipe must be a JSON object");
    skin_recipe r(ctx);
    detail::recipe_reader rd{doc, "top level"};
    for (std::uint32_t c = root.first; c != 0xFFFFFFFFu; c = doc.node(c).next) {
        const detail::json_node& n = doc.node(c);
        if (doc.key_is(n, "generators")) {
            if (n.type != detail::json_type::array) return rd.bad(n, "must be an array of generator objects");
            std::size_t i = 0;
            for (std::uint32_t g = n.first; g != 0xFFFFFFFFu; g = doc.node(g).next, ++i) {
                feature_generator fg(ctx);
                PELT_TRY(detail::read_generator(fg, doc, doc.node(g), i));
                r.generators.push_back(std::move(fg));
            }
        } else if (doc.key_is(n, "outline")) {
            PELT_TRY(rd.get(r.outline, n));
        } else if (doc.key_is(n, "rules")) {
            if (n.type != detail::json_type::array) return rd.bad(n, "must be an array of rule objects");
            std::size_t i = 0;
            for (std::uint32_t g = n.first; g != 0xFFFFFFFFu; g = doc.node(g).next, ++i) {
                topology_rule tr(ctx);
                PELT_TRY(detail::read_rule(tr, doc, doc.node(g), i));
                r.rules.push_back(std::move(tr));
            }
        } else {
            return rd.bad(n, "is not a recipe field (generators, outline, rules)");
        }
    }
    if (r.generators.empty()) return status::error(errc::parse_error, "skin recipe has no 'generators'");
    return r;
}

/// Read a skin recipe from a JSON file (at most 64 MiB).
inline result<skin_recipe> read_skin_recipe_file(const char* path, const context& ctx = default_context()) {
    vector<char> text = ctx.make_vector<char>();
    PELT_TRY(detail::read_file_bytes(text, path, std::size_t(1) << 26, "skin recipe"));
    auto r = read_skin_recipe_json(text.data(), text.size(), ctx);
    if (!r) {
        status s = r.error();
        char prefix[300];
        std::snprintf(prefix, sizeof(prefix), "%s: ", path);
        return s.prepend(prefix);
    }
    return r;
}

namespace detail {

// The shortest decimal that reads back as the same float, as a double, so
// the writer prints 0.003 rather than 0.0030000000260770321.
inline double shortest_float(float v) noexcept {
    char buf[32];
    for (int digits = 6; digits <= 9; ++digits) {
        std::snprintf(buf, sizeof(buf), "%.*g", digits, double(v));
        if (std::strtof(buf, nullptr) == v) break;
    }
    return std::strtod(buf, nullptr);
}

inline std::string json_string(const name_string& s) { return std::string(s.data(), s.size()); }

inline nlohmann::ordered_json json_strings(const vector<name_string>& v) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const name_string& s : v) a.push_back(json_string(s));
    return a;
}

inline nlohmann::ordered_json json_vec3(const glm::vec3& v) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (int k = 0; k < 3; ++k) a.push_back(shortest_float(v[k]));
    return a;
}

inline nlohmann::ordered_json generator_json(const feature_generator& g) {
    const feature_generator d;
    nlohmann::ordered_json o = nlohmann::ordered_json::object();
    o["name"] = json_string(g.name);
    o["kind"] = generator_kind_name(g.kind);
    if (!g.parts.empty()) o["parts"] = json_strings(g.parts);
    if (!g.source.empty()) o["source"] = json_string(g.source);
    if (!g.region.empty()) o["region"] = json_string(g.region);
    if (!g.ring_regions.empty()) o["ring_regions"] = json_strings(g.ring_regions);
    if (g.count != d.count) o["count"] = g.count;
    auto real = [&](const char* key, float v, float dv) {
        if (v != dv) o[key] = shortest_float(v);
    };
    real("threshold", g.threshold, d.threshold);
    real("distance", g.distance, d.distance);
    real("inclination_deg", g.inclination_deg, d.inclination_deg);
    if (g.direction != d.direction) o["direction"] = json_vec3(g.direction);
    if (!g.radii.empty()) {
        nlohmann::ordered_json a = nlohmann::ordered_json::array();
        for (float r : g.radii) a.push_back(shortest_float(r));
        o["radii"] = a;
    }
    real("angle_begin_deg", g.angle_begin_deg, d.angle_begin_deg);
    real("angle_end_deg", g.angle_end_deg, d.angle_end_deg);
    real("t_begin", g.t_begin, d.t_begin);
    real("t_end", g.t_end, d.t_end);
    if (g.which != 0) {
        const char* names[6] = {"left", "right", "up", "down", "front", "back"};
        nlohmann::ordered_json a = nlohmann::ordered_json::array();
        for (int b = 0; b < 6; ++b)
            if (g.which & (1u << b)) a.push_back(names[b]);
        o["which"] = a;
    }
    if (g.projected_rings != d.projected_rings) o["projected_rings"] = g.projected_rings;
    if (g.ring_begin != d.ring_begin) o["ring_begin"] = g.ring_begin;
    if (g.ring_end != d.ring_end) o["ring_end"] = g.ring_end;
    if (g.hole != d.hole) o["hole"] = g.hole;
    if (g.closed != d.closed) o["closed"] = g.closed;
    if (g.midline != d.midline) o["midline"] = g.midline;
    if (g.project != d.project) o["project"] = g.project;
    if (!g.points.empty()) {
        nlohmann::ordered_json a = nlohmann::ordered_json::array();
        for (const glm::vec3& p : g.points) a.push_back(json_vec3(p));
        o["points"] = a;
    }
    return o;
}

}  // namespace detail

/// A recipe as JSON text that read_skin_recipe_json reads back to the same
/// recipe (floats print as their shortest round-trip decimals; fields at
/// their defaults are left out). Invalid UTF-8 in names is replaced (U+FFFD),
/// never an abort.
inline std::string write_skin_recipe_json(const skin_recipe& r) {
    nlohmann::ordered_json root = nlohmann::ordered_json::object();
    nlohmann::ordered_json gens = nlohmann::ordered_json::array();
    for (const feature_generator& g : r.generators) gens.push_back(detail::generator_json(g));
    root["generators"] = gens;
    root["outline"] = detail::json_strings(r.outline);
    nlohmann::ordered_json rules = nlohmann::ordered_json::array();
    for (const topology_rule& t : r.rules) {
        nlohmann::ordered_json o = nlohmann::ordered_json::object();
        if (!t.name.empty()) o["name"] = detail::json_string(t.name);
        o["kind"] = t.kind == rule_kind::at_most_two ? "at_most_two" : "joins_only";
        o["regions"] = detail::json_strings(t.regions);
        if (!t.allowed.empty()) o["allowed"] = detail::json_strings(t.allowed);
        rules.push_back(o);
    }
    root["rules"] = rules;
    return root.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

PELT_NAMESPACE_END

#endif  // PELT_IO_RECIPE_JSON_HPP
