// pelt/io/json.hpp - strict JSON documents for untrusted text (recipes,
// anatomy lists, example configs), parsed by nlohmann-json's SAX interface.
//
// nlohmann-json does the lexing and the grammar (RFC 8259: no comments, no
// trailing commas, UTF-8 and surrogate checks, number overflow); the SAX
// handler here records each value as a node of a flat tree with its position,
// refuses duplicate keys and nesting deeper than 64, and turns every error into
// a pelt::status naming the line and column. Built with -fno-exceptions,
// nlohmann-json aborts wherever it would throw: the SAX path never throws (the
// parser reports errors to the handler), and this file never calls a throwing
// accessor of nlohmann::json, so no input can reach an abort.
//
// Complexity: O(text length + k log k per object of k keys). Allocations: one
// node array and one string pool (context allocator), and nlohmann-json's own
// token buffer.
#ifndef PELT_IO_JSON_HPP
#define PELT_IO_JSON_HPP

#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/status.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <string>
#include <string_view>

PELT_NAMESPACE_BEGIN

namespace detail {

enum class json_type : std::uint8_t { null, boolean, number, string, array, object };

struct json_node {
    json_type type = json_type::null;
    bool boolean = false;
    double number = 0.0;
    std::uint32_t str = 0, str_len = 0;  // string value (pool)
    std::uint32_t key = 0, key_len = 0;  // key when a member of an object
    std::uint32_t first = 0xFFFFFFFFu;   // first child
    std::uint32_t next = 0xFFFFFFFFu;    // next sibling
    std::uint32_t count = 0;             // children
    std::uint32_t line = 1, column = 1;  // where the value starts
    std::size_t offset = 0;              // byte offset of the value
    std::size_t key_offset = 0;          // byte offset of the key (members of objects)
};

constexpr std::uint32_t json_end = 0xFFFFFFFFu;
constexpr std::size_t json_max_depth = 64;
constexpr std::size_t json_max_bytes = std::size_t(1) << 30;

// A char iterator that records how far the parser has read: nlohmann-json
// reads one character at a time, so at each SAX event the count is the end of
// the token just scanned (plus the one character a number looks ahead).
struct json_counting_iterator {
    using iterator_category = std::input_iterator_tag;
    using value_type = char;
    using difference_type = std::ptrdiff_t;
    using pointer = const char*;
    using reference = const char&;

    const char* p = nullptr;
    const char* base = nullptr;
    std::size_t* consumed = nullptr;

    reference operator*() const {
        *consumed = static_cast<std::size_t>(p - base) + 1;
        return *p;
    }
    json_counting_iterator& operator++() {
        ++p;
        return *this;
    }
    json_counting_iterator operator++(int) {
        json_counting_iterator t = *this;
        ++p;
        return t;
    }
    bool operator==(const json_counting_iterator& o) const { return p == o.p; }
    bool operator!=(const json_counting_iterator& o) const { return p != o.p; }
};

class json_document {
public:
    explicit json_document(const context& ctx = default_context())
        : nodes_(ctx.allocator_for<json_node>()), pool_(ctx.allocator_for<char>()),
          stack_(ctx.allocator_for<std::uint32_t>()), last_(ctx.allocator_for<std::uint32_t>()) {}

    /// Parse `len` bytes. Errors name the line and column.
    status parse(const char* text, std::size_t len) {
        nodes_.clear();
        pool_.clear();
        stack_.clear();
        last_.clear();
        error_ = status::success();
        have_key_ = false;
        text_ = text;
        len_ = len;
        consumed_ = 0;
        scan_ = 0;
        if (!text && len) return status::error(errc::invalid_argument, "JSON text is null");
        if (len > json_max_bytes) return status::error(errc::invalid_argument, "JSON text of %zu bytes is too large", len);
        static const char empty = '\0';
        const char* b = text ? text : &empty;
        json_counting_iterator first{b, b, &consumed_}, last{b + len, b, &consumed_};
        handler h{this};
        const bool ok = nlohmann::json::sax_parse(first, last, &h, nlohmann::json::input_format_t::json, true, false);
        if (!error_.ok()) return error_;
        if (!ok || nodes_.empty()) return fail_at(len, "the text is not one JSON value");
        fill_positions();
        return status::success();
    }

    const json_node& node(std::uint32_t i) const noexcept { return nodes_[i]; }
    std::uint32_t root() const noexcept { return 0; }
    std::size_t size() const noexcept { return nodes_.size(); }
    std::string string_of(const json_node& n) const { return std::string(pool_.data() + n.str, n.str_len); }
    std::string_view view_of(const json_node& n) const noexcept { return std::string_view(pool_.data() + n.str, n.str_len); }
    std::string key_of(const json_node& n) const { return std::string(pool_.data() + n.key, n.key_len); }
    bool key_is(const json_node& n, const char* k) const noexcept {
        return std::strlen(k) == n.key_len && (n.key_len == 0 || std::memcmp(pool_.data() + n.key, k, n.key_len) == 0);
    }
    /// The member `key` of object `obj`, or nullptr.
    const json_node* member(const json_node& obj, const char* key) const noexcept {
        if (obj.type != json_type::object) return nullptr;
        for (std::uint32_t c = obj.first; c != json_end; c = nodes_[c].next)
            if (key_is(nodes_[c], key)) return &nodes_[c];
        return nullptr;
    }

private:
    friend struct handler;
    struct handler {
        json_document* d;
        using number_integer_t = nlohmann::json::number_integer_t;
        using number_unsigned_t = nlohmann::json::number_unsigned_t;
        using number_float_t = nlohmann::json::number_float_t;
        using string_t = nlohmann::json::string_t;
        using binary_t = nlohmann::json::binary_t;

        bool null() { return d->value(json_type::null) != json_end; }
        bool boolean(bool v) {
            const std::uint32_t n = d->value(json_type::boolean);
            if (n != json_end) d->nodes_[n].boolean = v;
            return n != json_end;
        }
        bool number_integer(number_integer_t v) { return number(double(v)); }
        bool number_unsigned(number_unsigned_t v) { return number(double(v)); }
        bool number_float(number_float_t v, const string_t&) { return number(double(v)); }
        bool number(double v) {
            const std::uint32_t n = d->value(json_type::number);
            if (n != json_end) d->nodes_[n].number = v;
            return n != json_end;
        }
        bool string(string_t& s) {
            const std::uint32_t n = d->value(json_type::string);
            if (n == json_end) return false;
            d->nodes_[n].str = d->intern(s.data(), s.size());
            d->nodes_[n].str_len = static_cast<std::uint32_t>(s.size());
            return true;
        }
        bool binary(binary_t&) { return d->fail_here("binary values are not JSON"); }
        bool start_object(std::size_t) { return d->open(json_type::object); }
        bool start_array(std::size_t) { return d->open(json_type::array); }
        bool end_object() {
            d->scan_ = d->consumed_;
            return d->close_object();
        }
        bool end_array() {
            d->scan_ = d->consumed_;
            d->stack_.pop_back();
            d->last_.pop_back();
            return true;
        }
        bool key(string_t& k) {
            d->key_offset_ = d->token_start();
            d->scan_ = d->consumed_;
            d->key_ = d->intern(k.data(), k.size());
            d->key_len_ = static_cast<std::uint32_t>(k.size());
            d->have_key_ = true;
            return true;
        }
        bool parse_error(std::size_t position, const std::string&, const nlohmann::json::exception& ex) {
            d->nlohmann_error(position, ex.what());
            return false;
        }
    };

    status fail_at(std::size_t offset, const char* what) const {
        std::size_t line = 1, col = 1;
        position_of(offset, line, col);
        return status::error(errc::parse_error, "JSON line %zu column %zu: %s", line, col, what);
    }
    bool fail_here(const char* what) {
        if (error_.ok()) error_ = fail_at(token_start(), what);
        return false;
    }
    void position_of(std::size_t offset, std::size_t& line, std::size_t& col) const noexcept {
        line = 1;
        std::size_t start = 0;
        const std::size_t end = offset < len_ ? offset : len_;
        for (std::size_t i = 0; i < end; ++i)
            if (text_[i] == '\n') ++line, start = i + 1;
        col = end - start + 1;
    }
    // nlohmann-json's message without its "[json.exception...] parse error at
    // line L, column C: " prefix; the position is recomputed the same way for
    // every error of this file. `position` counts the characters read, the
    // offending one included.
    void nlohmann_error(std::size_t position, const char* what) {
        if (!error_.ok()) return;
        const char* m = what;
        if (m[0] == '[') {
            const char* close = std::strchr(m, ']');
            if (close) m = close + 1;
            while (*m == ' ') ++m;
        }
        if (std::strncmp(m, "parse error", 11) == 0) {
            const char* colon = std::strstr(m, ": ");
            if (colon) m = colon + 2;
        }
        error_ = fail_at(position > 0 ? position - 1 : 0, m);
    }
    std::uint32_t intern(const char* s, std::size_t n) {
        const std::uint32_t at = static_cast<std::uint32_t>(pool_.size());
        pool_.insert(pool_.end(), s, s + n);
        return at;
    }
    // The first byte of the token the parser just reported: past the previous
    // token, skipping white space and the separators that have no event.
    std::size_t token_start() {
        std::size_t i = scan_;
        while (i < len_ && (text_[i] == ' ' || text_[i] == '\t' || text_[i] == '\r' || text_[i] == '\n' ||
                            text_[i] == ',' || text_[i] == ':'))
            ++i;
        return i;
    }
    std::uint32_t value(json_type t) {
        json_node n;
        n.type = t;
        n.offset = token_start();
        scan_ = consumed_;
        if (have_key_) {
            n.key = key_;
            n.key_len = key_len_;
            n.key_offset = key_offset_;
            have_key_ = false;
        }
        const std::uint32_t id = static_cast<std::uint32_t>(nodes_.size());
        if (!stack_.empty()) {
            json_node& parent = nodes_[stack_.back()];
            if (last_.back() == json_end) parent.first = id;
            else nodes_[last_.back()].next = id;
            last_.back() = id;
            ++parent.count;
        } else if (!nodes_.empty()) {
            fail_here("unexpected text after the JSON value");
            return json_end;
        }
        nodes_.push_back(n);
        return id;
    }
    bool open(json_type t) {
        if (stack_.size() >= json_max_depth) return fail_here("arrays and objects nest deeper than 64 levels");
        const std::uint32_t id = value(t);
        if (id == json_end) return false;
        stack_.push_back(id);
        last_.push_back(json_end);
        return true;
    }
    // Duplicate keys: sort the members by key, compare neighbours, report the
    // later of the two.
    bool close_object() {
        const json_node& obj = nodes_[stack_.back()];
        if (obj.count > 1) {
            vector<std::uint32_t> members(stack_.get_allocator());
            members.reserve(obj.count);
            for (std::uint32_t c = obj.first; c != json_end; c = nodes_[c].next) members.push_back(c);
            auto less = [this](std::uint32_t a, std::uint32_t b) {
                const json_node &x = nodes_[a], &y = nodes_[b];
                const int c = std::memcmp(pool_.data() + x.key, pool_.data() + y.key, std::min(x.key_len, y.key_len));
                if (c != 0) return c < 0;
                if (x.key_len != y.key_len) return x.key_len < y.key_len;
                return a < b;
            };
            std::sort(members.begin(), members.end(), less);
            for (std::size_t i = 1; i < members.size(); ++i) {
                const json_node &x = nodes_[members[i - 1]], &y = nodes_[members[i]];
                if (x.key_len == y.key_len && std::memcmp(pool_.data() + x.key, pool_.data() + y.key, x.key_len) == 0) {
                    const std::string k = key_of(y);
                    char msg[160];
                    std::snprintf(msg, sizeof(msg), "duplicate key \"%.100s\"", k.c_str());
                    error_ = fail_at(y.key_offset, msg);
                    return false;
                }
            }
        }
        stack_.pop_back();
        last_.pop_back();
        return true;
    }
    // Offsets grow in document order: one pass fills every line and column.
    void fill_positions() noexcept {
        std::size_t line = 1, start = 0, i = 0;
        for (json_node& n : nodes_) {
            for (; i < n.offset && i < len_; ++i)
                if (text_[i] == '\n') ++line, start = i + 1;
            n.line = static_cast<std::uint32_t>(line);
            n.column = static_cast<std::uint32_t>(n.offset - start + 1);
        }
    }

    vector<json_node> nodes_;
    vector<char> pool_;
    vector<std::uint32_t> stack_, last_;
    status error_ = status::success();
    const char* text_ = nullptr;
    std::size_t len_ = 0, consumed_ = 0, scan_ = 0, key_offset_ = 0;
    std::uint32_t key_ = 0, key_len_ = 0;
    bool have_key_ = false;
};

/// Read a whole file into `out` (at most `max_bytes`); messages name the file.
template <class Vector>
status read_file_bytes(Vector& out, const char* path, std::size_t max_bytes, const char* what) {
    if (!path) return status::error(errc::invalid_argument, "%s path is null", what);
    std::FILE* f = std::fopen(path, "rb");
    if (!f) return status::error(errc::io_error, "cannot open %s '%s'", what, path);
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) {
        out.insert(out.end(), buf, buf + n);
        if (out.size() > max_bytes) {
            std::fclose(f);
            return status::error(errc::invalid_argument, "%s '%s' is larger than %zu MiB", what, path, max_bytes >> 20);
        }
    }
    const bool err = std::ferror(f) != 0;
    std::fclose(f);
    if (err) return status::error(errc::io_error, "error reading %s '%s'", what, path);
    return status::success();
}

}  // namespace detail

PELT_NAMESPACE_END

#endif  // PELT_IO_JSON_HPP
