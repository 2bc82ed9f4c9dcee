// pelt/anatomy/recipe_json.hpp - a skin recipe (feature generators, outline,
// topology rules) read from JSON, with a small strict JSON parser of pelt's
// own (RFC 8259: no comments, no trailing commas, no duplicate keys; depth
// at most 64), because the recipe may be untrusted and must never abort.
//
// Errors name the line and column, and for recipe fields the generator or
// rule and the field: "generator 'eye.L': field 'count' must be an integer".
// Unknown fields are errors (typos must not be silently ignored).
//
// Complexity: O(text length). Allocations: one node array and one string
// pool (context allocator), and the recipe's own vectors/strings.
//
// Format (all fields but "name" and "kind" optional, defaults as in
// feature_generator):
//   { "generators": [ { "name": "eye.L", "kind": "eyelid_ring", "parts": ["organ.eye.L"],
//                       "count": 12, "distance": 0.003, "inclination_deg": 50, "hole": true, "closed": true }, ... ],
//     "outline": ["profile", "mouth.upper", "-mouth.lower", ...],
//     "rules": [ { "name": "holes", "kind": "at_most_two", "regions": ["eye.L", "mouth"] },
//                { "name": "neck", "kind": "joins_only", "regions": ["neck.lower"], "allowed": ["neck", "neck.lower"] } ] }
// Generator fields: name, kind, parts (or "part"), source, region, ring_regions, count, threshold,
// distance, inclination_deg, direction [x,y,z], radii [...], angle_begin_deg, angle_end_deg, t_begin,
// t_end, which ["left","right","up","down","front","back"], projected_rings, ring_begin, ring_end, hole, closed, midline,
// project, points [[x,y,z], ...].
#ifndef PELT_ANATOMY_RECIPE_JSON_HPP
#define PELT_ANATOMY_RECIPE_JSON_HPP

#include "pelt/anatomy/feature_points.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/status.hpp"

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

enum class json_type : std::uint8_t { null, boolean, number, string, array, object };

struct json_node {
    json_type type = json_type::null;
    bool boolean = false;
    double number = 0.0;
    std::uint32_t str = 0, str_len = 0;       // string value (pool)
    std::uint32_t key = 0, key_len = 0;       // key when a member of an object
    std::uint32_t first = 0xFFFFFFFFu;        // first child
    std::uint32_t next = 0xFFFFFFFFu;         // next sibling
    std::uint32_t count = 0;                  // children
    std::uint32_t line = 1, column = 1;
};

class json_document {
public:
    explicit json_document(const context& ctx) : nodes_(ctx.allocator_for<json_node>()), pool_(ctx.allocator_for<char>()) {}

    status parse(const char* text, std::size_t len) {
        text_ = text;
        len_ = len;
        pos_ = 0;
        line_ = 1;
        line_start_ = 0;
        nodes_.clear();
        pool_.clear();
        if (!text && len) return status::error(errc::invalid_argument, "JSON text is null");
        if (len > (std::size_t(1) << 30)) return status::error(errc::invalid_argument, "JSON text of %zu bytes is too large", len);
        std::uint32_t root = 0;
        PELT_TRY(value(root, 0));
        skip_ws();
        if (pos_ != len_) return fail("unexpected text after the JSON value");
        return status::success();
    }

    const json_node& node(std::uint32_t i) const noexcept { return nodes_[i]; }
    std::uint32_t root() const noexcept { return 0; }
    std::string string_of(const json_node& n) const { return std::string(pool_.data() + n.str, n.str_len); }
    std::string_view view_of(const json_node& n) const noexcept { return std::string_view(pool_.data() + n.str, n.str_len); }
    std::string key_of(const json_node& n) const { return std::string(pool_.data() + n.key, n.key_len); }
    bool key_is(const json_node& n, const char* k) const noexcept {
        return std::strlen(k) == n.key_len && std::memcmp(pool_.data() + n.key, k, n.key_len) == 0;
    }

private:
    status fail(const char* what) const {
        return status::error(errc::parse_error, "JSON line %zu column %zu: %s", line_, pos_ - line_start_ + 1, what);
    }
    void skip_ws() noexcept {
        while (pos_ < len_) {
            const char c = text_[pos_];
            if (c == '\n') {
                ++pos_;
                ++line_;
                line_start_ = pos_;
            } else if (c == ' ' || c == '\t' || c == '\r') {
                ++pos_;
            } else {
                break;
            }
        }
    }
    std::uint32_t add(json_type t) {
        json_node n;
        n.type = t;
        n.line = static_cast<std::uint32_t>(line_);
        n.column = static_cast<std::uint32_t>(pos_ - line_start_ + 1);
        nodes_.push_back(n);
        return static_cast<std::uint32_t>(nodes_.size() - 1);
    }
    static void put_utf8(vector<char>& o, std::uint32_t cp) {
        if (cp < 0x80) {
            o.push_back(char(cp));
        } else if (cp < 0x800) {
            o.push_back(char(0xC0 | (cp >> 6)));
            o.push_back(char(0x80 | (cp & 0x3F)));
        } else if (cp < 0x10000) {
            o.push_back(char(0xE0 | (cp >> 12)));
            o.push_back(char(0x80 | ((cp >> 6) & 0x3F)));
            o.push_back(char(0x80 | (cp & 0x3F)));
        } else {
            o.push_back(char(0xF0 | (cp >> 18)));
            o.push_back(char(0x80 | ((cp >> 12) & 0x3F)));
            o.push_back(char(0x80 | ((cp >> 6) & 0x3F)));
            o.push_back(char(0x80 | (cp & 0x3F)));
        }
    }
    bool hex4(std::uint32_t& v) noexcept {
        if (pos_ + 4 > len_) return false;
        v = 0;
        for (int i = 0; i < 4; ++i) {
            const char c = text_[pos_++];
            v <<= 4;
            if (c >= '0' && c <= '9') v |= std::uint32_t(c - '0');
            else if (c >= 'a' && c <= 'f') v |= std::uint32_t(c - 'a' + 10);
            else if (c >= 'A' && c <= 'F') v |= std::uint32_t(c - 'A' + 10);
            else return false;
        }
        return true;
    }
    status string(std::uint32_t& begin, std::uint32_t& length) {
        ++pos_;  // opening quote
        begin = static_cast<std::uint32_t>(pool_.size());
        while (true) {
            if (pos_ >= len_) return fail("unterminated string");
            const unsigned char c = static_cast<unsigned char>(text_[pos_]);
            if (c == '"') {
                ++pos_;
                break;
            }
            if (c < 0x20) return fail("control character inside a string (escape it)");
            if (c != '\\') {
                pool_.push_back(char(c));
                ++pos_;
                continue;
            }
            ++pos_;
            if (pos_ >= len_) return fail("unterminated escape");
            const char e = text_[pos_++];
            switch (e) {
                case '"': pool_.push_back('"'); break;
                case '\\': pool_.push_back('\\'); break;
                case '/': pool_.push_back('/'); break;
                case 'b': pool_.push_back('\b'); break;
                case 'f': pool_.push_back('\f'); break;
                case 'n': pool_.push_back('\n'); break;
                case 'r': pool_.push_back('\r'); break;
                case 't': pool_.push_back('\t'); break;
                case 'u': {
                    std::uint32_t cp = 0;
                    if (!hex4(cp)) return fail("bad \\u escape (four hex digits expected)");
                    if (cp >= 0xD800 && cp < 0xDC00) {
                        std::uint32_t lo = 0;
                        if (pos_ + 2 > len_ || text_[pos_] != '\\' || text_[pos_ + 1] != 'u') return fail("lone high surrogate");
                        pos_ += 2;
                        if (!hex4(lo) || lo < 0xDC00 || lo >= 0xE000) return fail("bad low surrogate");
                        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                    } else if (cp >= 0xDC00 && cp < 0xE000) {
                        return fail("lone low surrogate");
                    }
                    put_utf8(pool_, cp);
                    break;
                }
                default: return fail("unknown escape in a string");
            }
        }
        length = static_cast<std::uint32_t>(pool_.size() - begin);
        return status::success();
    }
    status number(double& out) {
        const std::size_t start = pos_;
        auto digit = [&](std::size_t p) { return p < len_ && text_[p] >= '0' && text_[p] <= '9'; };
        if (pos_ < len_ && text_[pos_] == '-') ++pos_;
        if (!digit(pos_)) return fail("bad number");
        if (text_[pos_] == '0') {
            ++pos_;
            if (digit(pos_)) return fail("numbers may not have leading zeros");
        } else {
            while (digit(pos_)) ++pos_;
        }
        if (pos_ < len_ && text_[pos_] == '.') {
            ++pos_;
            if (!digit(pos_)) return fail("bad number: digits expected after '.'");
            while (digit(pos_)) ++pos_;
        }
        if (pos_ < len_ && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
            ++pos_;
            if (pos_ < len_ && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
            if (!digit(pos_)) return fail("bad number: digits expected in the exponent");
            while (digit(pos_)) ++pos_;
        }
        char buf[64];
        const std::size_t n = pos_ - start;
        if (n >= sizeof(buf)) return fail("number too long");
        std::memcpy(buf, text_ + start, n);
        buf[n] = '\0';
        out = std::strtod(buf, nullptr);
        if (!std::isfinite(out)) return fail("number out of range");
        return status::success();
    }
    bool literal(const char* w) noexcept {
        const std::size_t n = std::strlen(w);
        if (pos_ + n > len_ || std::memcmp(text_ + pos_, w, n) != 0) return false;
        pos_ += n;
        return true;
    }
    status value(std::uint32_t& out, int depth) {
        if (depth > 64) return fail("nesting deeper than 64");
        skip_ws();
        if (pos_ >= len_) return fail("unexpected end of text, a value was expected");
        const char c = text_[pos_];
        if (c == '{' || c == '[') {
            const bool obj = c == '{';
            out = add(obj ? json_type::object : json_type::array);
            ++pos_;
            skip_ws();
            std::uint32_t last = 0xFFFFFFFFu;
            if (pos_ < len_ && text_[pos_] == (obj ? '}' : ']')) {
                ++pos_;
                return status::success();
            }
            while (true) {
                std::uint32_t kb = 0, kl = 0;
                skip_ws();
                if (obj) {
                    if (pos_ >= len_ || text_[pos_] != '"') return fail("a member name in double quotes was expected");
                    PELT_TRY(string(kb, kl));
                    for (std::uint32_t ch = nodes_[out].first; ch != 0xFFFFFFFFu; ch = nodes_[ch].next)
                        if (nodes_[ch].key_len == kl && std::memcmp(pool_.data() + nodes_[ch].key, pool_.data() + kb, kl) == 0)
                            return fail("duplicate member name in an object");
                    skip_ws();
                    if (pos_ >= len_ || text_[pos_] != ':') return fail("':' expected after a member name");
                    ++pos_;
                }
                std::uint32_t child = 0;
                PELT_TRY(value(child, depth + 1));
                nodes_[child].key = kb;
                nodes_[child].key_len = kl;
                if (last == 0xFFFFFFFFu) nodes_[out].first = child;
                else nodes_[last].next = child;
                last = child;
                ++nodes_[out].count;
                skip_ws();
                if (pos_ < len_ && text_[pos_] == ',') {
                    ++pos_;
                    continue;
                }
                if (pos_ < len_ && text_[pos_] == (obj ? '}' : ']')) {
                    ++pos_;
                    return status::success();
                }
                return fail(obj ? "',' or '}' expected in an object" : "',' or ']' expected in an array");
            }
        }
        if (c == '"') {
            out = add(json_type::string);
            std::uint32_t b = 0, l = 0;
            PELT_TRY(string(b, l));
            nodes_[out].str = b;
            nodes_[out].str_len = l;
            return status::success();
        }
        if (c == '-' || (c >= '0' && c <= '9')) {
            out = add(json_type::number);
            double v = 0.0;
            PELT_TRY(number(v));
            nodes_[out].number = v;
            return status::success();
        }
        if (literal("true") || literal("false")) {
            out = add(json_type::boolean);
            nodes_[out].boolean = text_[pos_ - 1] == 'e' && text_[pos_ - 2] == 'u';
            return status::success();
        }
        if (literal("null")) {
            out = add(json_type::null);
            return status::success();
        }
        return fail("unexpected character, a value was expected");
    }

    vector<json_node> nodes_;
    vector<char> pool_;
    const char* text_ = nullptr;
    std::size_t len_ = 0, pos_ = 0, line_ = 1, line_start_ = 0;
};

/// Field readers; `who` is e.g. "generator 'eye.L'".
struct recipe_reader {
    const json_document& doc;
    const char* who;

    status bad(const json_node& n, const char* what) const {
        return status::error(errc::parse_error, "skin recipe %s: field '%s' (line %u) %s", who, doc.key_of(n).c_str(), n.line, what);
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
            out.push_back(float(doc.node(c).number));
        }
        return status::success();
    }
    status get3(glm::vec3& out, const json_node& n) const {
        if (n.type != json_type::array || n.count != 3) return bad(n, "must be an array of three numbers");
        int k = 0;
        for (std::uint32_t c = n.first; c != 0xFFFFFFFFu; c = doc.node(c).next, ++k) {
            if (doc.node(c).type != json_type::number) return bad(n, "must hold three numbers");
            out[k] = float(doc.node(c).number);
        }
        return status::success();
    }
};

inline status read_generator(feature_generator& g, const json_document& doc, const json_node& obj, std::size_t index) {
    if (obj.type != json_type::object)
        return status::error(errc::parse_error, "skin recipe generator %zu (line %u) must be an object", index, obj.line);
    // Name and kind first, so every later error can name the generator.
    bool have_kind = false;
    for (std::uint32_t c = obj.first; c != 0xFFFFFFFFu; c = doc.node(c).next) {
        const json_node& n = doc.node(c);
        if (doc.key_is(n, "name") && n.type == json_type::string) {
            if (n.str_len > name_string::capacity)
                return status::error(errc::parse_error, "skin recipe generator %zu (line %u) has a name longer than 63 characters",
                                     index, obj.line);
            g.name = doc.view_of(n);
        }
    }
    char who[200];
    std::snprintf(who, sizeof(who), "generator %zu '%s'", index, g.name.c_str());
    recipe_reader rd{doc, who};
    if (g.name.empty()) return status::error(errc::parse_error, "skin recipe generator %zu (line %u) needs a string 'name'", index, obj.line);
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
        return status::error(errc::parse_error, "skin recipe rule %zu (line %u) must be an object", index, obj.line);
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

/// Read a skin recipe from a JSON file.
inline result<skin_recipe> read_skin_recipe_file(const char* path, const context& ctx = default_context()) {
    if (!path) return status::error(errc::invalid_argument, "recipe path is null");
    std::FILE* f = std::fopen(path, "rb");
    if (!f) return status::error(errc::io_error, "cannot open skin recipe '%s'", path);
    vector<char> text = ctx.make_vector<char>();
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) {
        text.insert(text.end(), buf, buf + n);
        if (text.size() > (std::size_t(1) << 26)) {
            std::fclose(f);
            return status::error(errc::invalid_argument, "skin recipe '%s' is larger than 64 MiB", path);
        }
    }
    const bool err = std::ferror(f) != 0;
    std::fclose(f);
    if (err) return status::error(errc::io_error, "error reading skin recipe '%s'", path);
    auto r = read_skin_recipe_json(text.data(), text.size(), ctx);
    if (!r) {
        status s = r.error();
        char prefix[300];
        std::snprintf(prefix, sizeof(prefix), "%s: ", path);
        return s.prepend(prefix);
    }
    return r;
}

PELT_NAMESPACE_END

#endif  // PELT_ANATOMY_RECIPE_JSON_HPP
