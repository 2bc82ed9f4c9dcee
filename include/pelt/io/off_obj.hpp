// pelt/io/off_obj.hpp - readers for the plain mesh formats anatomy and test
// meshes come in: OFF (Geomview), Wavefront OBJ, STL (binary and ASCII) and
// PLY (ASCII, binary little/big endian), into pelt::mesh.
//
// Technique: a single pass over the file's bytes with a bounds-checked
// tokenizer; polygons are triangulated as fans; OBJ corners (v/vt/vn) are
// welded into unique vertices with a hash map, STL corners by exact position.
// Files are untrusted: every count is checked against size limits before
// anything is allocated, every index against the vertex count, every number
// for being finite; errors name the line (or byte offset) and what was wrong.
//
// Complexity: O(file size) time; allocates the file's bytes (std::string),
// the output mesh through the context, and (OBJ/STL) one hash map of corners.
#ifndef PELT_IO_OFF_OBJ_HPP
#define PELT_IO_OFF_OBJ_HPP

#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

PELT_NAMESPACE_BEGIN

struct mesh_read_options {
    std::size_t max_file_bytes = std::size_t(1) << 30;
    std::size_t max_vertices = std::size_t(1) << 26;
    std::size_t max_triangles = std::size_t(1) << 26;
    std::size_t max_polygon_size = 1024;  ///< corners per face
};

namespace detail {
namespace meshio {

inline status load_file(std::string& out, const char* path, std::size_t max_bytes) {
    if (!path || !*path) return status::error(errc::invalid_argument, "empty path");
    std::FILE* f = std::fopen(path, "rb");
    if (!f) return status::error(errc::io_error, "cannot open '%s' for reading: %s", path, std::strerror(errno));
    status s;
    if (std::fseek(f, 0, SEEK_END) != 0) {
        s = status::error(errc::io_error, "cannot seek in '%s' (not a regular file?)", path);
    } else {
        const long size = std::ftell(f);
        if (size < 0) {
            s = status::error(errc::io_error, "cannot tell the size of '%s'", path);
        } else if (static_cast<unsigned long>(size) > max_bytes) {
            s = status::error(errc::out_of_memory, "'%s' is %ld bytes, more than the limit of %zu", path, size, max_bytes);
        } else {
            std::rewind(f);
            out.resize(static_cast<std::size_t>(size));
            if (size > 0 && std::fread(&out[0], 1, out.size(), f) != out.size())
                s = status::error(errc::io_error, "could not read all %ld bytes of '%s'", size, path);
        }
    }
    std::fclose(f);
    return s;
}

/// Line-oriented tokenizer over a NUL-terminated buffer (std::string).
class text_cursor {
public:
    text_cursor(const char* data, std::size_t size) : p_(data), end_(data + size) {}

    std::size_t line() const noexcept { return line_; }
    bool at_end() const noexcept { return p_ >= end_; }

    /// Skip spaces and tabs (not newlines) and an optional comment.
    void skip_blanks(char comment = '#') noexcept {
        while (p_ < end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\r' || *p_ == '\f' || *p_ == '\v')) ++p_;
        if (comment && p_ < end_ && *p_ == comment)
            while (p_ < end_ && *p_ != '\n') ++p_;
    }
    bool at_line_end() noexcept {
        skip_blanks();
        return p_ >= end_ || *p_ == '\n';
    }
    void next_line() noexcept {
        while (p_ < end_ && *p_ != '\n') ++p_;
        if (p_ < end_) {
            ++p_;
            ++line_;
        }
    }
    /// Skip whitespace including newlines and comments (OFF is free-form).
    void skip_space(char comment = '#') noexcept {
        for (;;) {
            skip_blanks(comment);
            if (p_ < end_ && *p_ == '\n') {
                ++p_;
                ++line_;
                continue;
            }
            return;
        }
    }
    /// The next whitespace-delimited word on this line (empty at line end).
    std::string word() {
        skip_blanks();
        const char* b = p_;
        while (p_ < end_ && !is_space(*p_)) ++p_;
        return std::string(b, p_);
    }
    bool number(double& out) noexcept {
        skip_blanks();
        if (p_ >= end_ || *p_ == '\n') return false;
        char* stop = nullptr;
        out = std::strtod(p_, &stop);
        if (stop == p_ || stop > end_ || (stop < end_ && !is_space(*stop) && *stop != '/')) return false;
        p_ = stop;
        return true;
    }
    bool integer(long long& out) noexcept {
        skip_blanks();
        if (p_ >= end_ || *p_ == '\n') return false;
        char* stop = nullptr;
        errno = 0;
        out = std::strtoll(p_, &stop, 10);
        if (stop == p_ || stop > end_ || errno == ERANGE) return false;
        p_ = stop;
        return true;
    }
    bool peek(char c) const noexcept { return p_ < end_ && *p_ == c; }
    void advance() noexcept {
        if (p_ < end_) ++p_;
    }
    const char* position() const noexcept { return p_; }

private:
    static bool is_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
    const char* p_;
    const char* end_;
    std::size_t line_ = 1;
};

inline status finite3(const double v[3], std::size_t line, const char* what) {
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(v[k]) || std::fabs(v[k]) > 3.0e38)
            return status::error(errc::invalid_mesh, "line %zu: %s coordinate %d is not a finite float", line, what, k);
    return status::success();
}

inline status finish(mesh& m, const char* format) {
    if (m.positions.empty()) return status::error(errc::invalid_mesh, "%s file has no vertices", format);
    if (m.indices.empty()) return status::error(errc::invalid_mesh, "%s file has no faces", format);
    return status::success();
}

/// Fan-triangulate polygon `corners` into m.indices (degenerate fans of
/// fewer than three corners are rejected by the caller).
inline void fan(mesh& m, const std::uint32_t* corners, std::size_t n) {
    for (std::size_t k = 1; k + 1 < n; ++k) m.indices.insert(m.indices.end(), {corners[0], corners[k], corners[k + 1]});
}

inline std::uint64_t hash_combine(std::uint64_t h, std::uint64_t v) noexcept {
    h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    return h;
}

// ---- OFF -------------------------------------------------------------------

inline status parse_off(mesh& m, const char* data, std::size_t size, const mesh_read_options& o) {
    text_cursor c(data, size);
    c.skip_space();
    std::string magic = c.word();
    bool has_colors = false, has_normals = false, has_uv = false, has_dim = false;
    std::string rest = magic;
    // Prefixes: ST (texture), C (color), N (normal), 4 (homogeneous), n (dimension), then OFF.
    if (rest.size() >= 3 && rest.compare(rest.size() - 3, 3, "OFF") == 0) {
        std::string pre = rest.substr(0, rest.size() - 3);
        std::size_t i = 0;
        if (pre.compare(0, 2, "ST") == 0) has_uv = true, i = 2;
        if (i < pre.size() && pre[i] == 'C') has_colors = true, ++i;
        if (i < pre.size() && pre[i] == 'N') has_normals = true, ++i;
        if (i < pre.size() && pre[i] == '4')
            return status::error(errc::unsupported, "line %zu: homogeneous 4OFF is not supported", c.line());
        if (i < pre.size() && pre[i] == 'n') has_dim = true, ++i;
        if (i != pre.size())
            return status::error(errc::parse_error, "line %zu: unknown OFF header '%.20s'", c.line(), magic.c_str());
        if (has_dim) return status::error(errc::unsupported, "line %zu: nOFF (arbitrary dimension) is not supported", c.line());
        if (!c.at_line_end() && !(c.position()[0] >= '0' && c.position()[0] <= '9')) {
            const std::string w = c.word();
            if (w == "BINARY") return status::error(errc::unsupported, "line %zu: binary OFF is not supported", c.line());
            return status::error(errc::parse_error, "line %zu: unexpected '%.20s' after the OFF header", c.line(), w.c_str());
        }
    } else {
        return status::error(errc::parse_error, "line %zu: not an OFF file (it starts with '%.20s', not 'OFF')", c.line(),
                             magic.c_str());
    }
    c.skip_space();
    long long nv = 0, nf = 0, ne = 0;
    if (!c.integer(nv) || !c.integer(nf))
        return status::error(errc::parse_error, "line %zu: expected the vertex and face counts", c.line());
    c.integer(ne);  // the edge count is optional and ignored
    if (nv < 0 || nf < 0)
        return status::error(errc::parse_error, "line %zu: negative counts (%lld vertices, %lld faces)", c.line(), nv, nf);
    if (static_cast<unsigned long long>(nv) > o.max_vertices || static_cast<unsigned long long>(nf) > o.max_triangles)
        return status::error(errc::out_of_memory, "line %zu: %lld vertices and %lld faces exceed the limits (%zu, %zu)",
                             c.line(), nv, nf, o.max_vertices, o.max_triangles);
    // Every vertex needs at least 6 bytes ("0 0 0\n"), every face 8: a count
    // far beyond the file size is a lie, refuse it before allocating.
    if (static_cast<unsigned long long>(nv) > size / 6 + 1 || static_cast<unsigned long long>(nf) > size / 8 + 1)
        return status::error(errc::parse_error, "line %zu: %lld vertices and %lld faces cannot fit in a %zu-byte file",
                             c.line(), nv, nf, size);
    c.next_line();
    m.positions.reserve(static_cast<std::size_t>(nv));
    if (has_normals) m.normals.reserve(static_cast<std::size_t>(nv));
    if (has_uv) m.uvs.reserve(static_cast<std::size_t>(nv));
    for (long long i = 0; i < nv; ++i) {
        c.skip_space();
        double v[3];
        for (int k = 0; k < 3; ++k)
            if (!c.number(v[k]))
                return status::error(errc::parse_error, "line %zu: vertex %lld needs 3 coordinates%s", c.line(), i,
                                     c.at_end() ? " (the file ends early)" : "");
        PELT_TRY(finite3(v, c.line(), "vertex"));
        m.positions.push_back(glm::vec3(float(v[0]), float(v[1]), float(v[2])));
        if (has_normals) {
            double nrm[3];
            for (int k = 0; k < 3; ++k)
                if (!c.number(nrm[k])) return status::error(errc::parse_error, "line %zu: vertex %lld needs a normal", c.line(), i);
            PELT_TRY(finite3(nrm, c.line(), "normal"));
            m.normals.push_back(glm::vec3(float(nrm[0]), float(nrm[1]), float(nrm[2])));
        }
        if (has_colors) {
            // Colors may be 3 or 4 components; the line end tells (OFF colors
            // are not kept: pelt meshes have no color channel).
        }
        if (has_uv) {
            // ST comes last on the line; skip colors first.
            std::vector<double> tail;
            double x;
            while (c.number(x)) tail.push_back(x);
            if (tail.size() < 2)
                return status::error(errc::parse_error, "line %zu: vertex %lld needs texture coordinates", c.line(), i);
            m.uvs.push_back(glm::vec2(float(tail[tail.size() - 2]), float(tail[tail.size() - 1])));
        }
        c.next_line();
    }
    std::vector<std::uint32_t> corners;
    for (long long f = 0; f < nf; ++f) {
        c.skip_space();
        long long k = 0;
        if (!c.integer(k))
            return status::error(errc::parse_error, "line %zu: face %lld needs a corner count%s", c.line(), f,
                                 c.at_end() ? " (the file ends early)" : "");
        if (k < 3 || static_cast<unsigned long long>(k) > o.max_polygon_size)
            return status::error(errc::invalid_mesh, "line %zu: face %lld has %lld corners (3..%zu allowed)", c.line(), f, k,
                                 o.max_polygon_size);
        corners.clear();
        for (long long j = 0; j < k; ++j) {
            long long idx = 0;
            if (!c.integer(idx))
                return status::error(errc::parse_error, "line %zu: face %lld lists fewer than %lld corners", c.line(), f, k);
            if (idx < 0 || idx >= nv)
                return status::error(errc::invalid_mesh, "line %zu: face %lld refers to vertex %lld, the file has %lld",
                                     c.line(), f, idx, nv);
            corners.push_back(static_cast<std::uint32_t>(idx));
        }
        if (m.indices.size() / 3 + corners.size() - 2 > o.max_triangles)
            return status::error(errc::out_of_memory, "line %zu: more than %zu triangles", c.line(), o.max_triangles);
        fan(m, corners.data(), corners.size());
        c.next_line();  // face colors, if any, are ignored
    }
    return finish(m, "OFF");
}

// ---- OBJ -------------------------------------------------------------------

inline status parse_obj(mesh& m, const char* data, std::size_t size, const mesh_read_options& o) {
    text_cursor c(data, size);
    std::vector<glm::vec3> v, vn;
    std::vector<glm::vec2> vt;
    struct key_hash {
        std::size_t operator()(const std::uint64_t& k) const noexcept { return static_cast<std::size_t>(hash_combine(0, k)); }
    };
    // Corner (v, vt, vn) -> vertex, keyed by a 64-bit mix plus a check list.
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>, key_hash> welded;
    std::vector<glm::ivec3> corner_of;  // per output vertex: its (v, vt, vn), -1 absent
    bool any_vt = false, any_vn = false, missing_vt = false, missing_vn = false;
    std::vector<std::uint32_t> poly;
    while (!c.at_end()) {
        const std::size_t line = c.line();
        const std::string w = c.word();
        if (w == "v") {
            double x[3];
            for (int k = 0; k < 3; ++k)
                if (!c.number(x[k])) return status::error(errc::parse_error, "line %zu: 'v' needs 3 numbers", line);
            PELT_TRY(finite3(x, line, "vertex"));
            if (v.size() >= o.max_vertices) return status::error(errc::out_of_memory, "line %zu: more than %zu vertices", line, o.max_vertices);
            v.push_back(glm::vec3(float(x[0]), float(x[1]), float(x[2])));
        } else if (w == "vn") {
            double x[3];
            for (int k = 0; k < 3; ++k)
                if (!c.number(x[k])) return status::error(errc::parse_error, "line %zu: 'vn' needs 3 numbers", line);
            PELT_TRY(finite3(x, line, "normal"));
            if (vn.size() >= o.max_vertices) return status::error(errc::out_of_memory, "line %zu: more than %zu normals", line, o.max_vertices);
            vn.push_back(glm::vec3(float(x[0]), float(x[1]), float(x[2])));
        } else if (w == "vt") {
            double x[2];
            for (int k = 0; k < 2; ++k)
                if (!c.number(x[k])) return status::error(errc::parse_error, "line %zu: 'vt' needs 2 numbers", line);
            if (!std::isfinite(x[0]) || !std::isfinite(x[1]))
                return status::error(errc::invalid_mesh, "line %zu: texture coordinate is not finite", line);
            if (vt.size() >= o.max_vertices) return status::error(errc::out_of_memory, "line %zu: more than %zu uvs", line, o.max_vertices);
            vt.push_back(glm::vec2(float(x[0]), float(x[1])));
        } else if (w == "f") {
            poly.clear();
            while (!c.at_line_end()) {
                long long idx[3] = {0, 0, 0};
                bool have[3] = {false, false, false};
                for (int part = 0; part < 3; ++part) {
                    if (part > 0) {
                        if (!c.peek('/')) break;
                        c.advance();
                        if (c.peek('/') || c.peek(' ') || c.peek('\t') || c.peek('\n') || c.peek('\r')) continue;
                    }
                    if (!c.integer(idx[part]))
                        return status::error(errc::parse_error, "line %zu: malformed face corner", line);
                    have[part] = true;
                }
                if (!have[0]) return status::error(errc::parse_error, "line %zu: face corner has no vertex index", line);
                const std::size_t counts[3] = {v.size(), vt.size(), vn.size()};
                int resolved[3] = {-1, -1, -1};
                for (int part = 0; part < 3; ++part) {
                    if (!have[part]) continue;
                    long long x = idx[part];
                    if (x < 0) x += static_cast<long long>(counts[part]) + 1;  // relative index
                    if (x < 1 || x > static_cast<long long>(counts[part]))
                        return status::error(errc::invalid_mesh, "line %zu: face refers to %s %lld, %zu are defined so far",
                                             line, part == 0 ? "vertex" : part == 1 ? "uv" : "normal", idx[part], counts[part]);
                    resolved[part] = static_cast<int>(x - 1);
                }
                (resolved[1] >= 0 ? any_vt : missing_vt) = true;
                (resolved[2] >= 0 ? any_vn : missing_vn) = true;
                const std::uint64_t key = hash_combine(hash_combine(std::uint64_t(resolved[0]), std::uint64_t(std::int64_t(resolved[1]))),
                                                       std::uint64_t(std::int64_t(resolved[2])));
                std::vector<std::uint32_t>& bucket = welded[key];
                std::uint32_t id = 0xFFFFFFFFu;
                for (std::uint32_t b : bucket)
                    if (corner_of[b] == glm::ivec3(resolved[0], resolved[1], resolved[2])) id = b;
                if (id == 0xFFFFFFFFu) {
                    if (corner_of.size() >= o.max_vertices)
                        return status::error(errc::out_of_memory, "line %zu: more than %zu distinct corners", line, o.max_vertices);
                    id = static_cast<std::uint32_t>(corner_of.size());
                    corner_of.push_back(glm::ivec3(resolved[0], resolved[1], resolved[2]));
                    bucket.push_back(id);
                }
                poly.push_back(id);
                if (poly.size() > o.max_polygon_size)
                    return status::error(errc::invalid_mesh, "line %zu: face has more than %zu corners", line, o.max_polygon_size);
            }
            if (poly.size() < 3) return status::error(errc::invalid_mesh, "line %zu: face has %zu corners, at least 3 needed", line, poly.size());
            if (m.indices.size() / 3 + poly.size() - 2 > o.max_triangles)
                return status::error(errc::out_of_memory, "line %zu: more than %zu triangles", line, o.max_triangles);
            fan(m, poly.data(), poly.size());
        } else if (w.empty() || w[0] == '#' || w == "o" || w == "g" || w == "s" || w == "usemtl" || w == "mtllib" ||
                   w == "l" || w == "p" || w == "vp" || w == "cstype" || w == "deg" || w == "curv" || w == "parm" ||
                   w == "end" || w == "surf" || w == "mg") {
            // not geometry pelt reads
        } else {
            return status::error(errc::parse_error, "line %zu: unknown OBJ statement '%.20s'", line, w.c_str());
        }
        c.next_line();
    }
    m.positions.resize(corner_of.size());
    for (std::size_t i = 0; i < corner_of.size(); ++i) m.positions[i] = v[static_cast<std::size_t>(corner_of[i].x)];
    if (any_vt && !missing_vt) {
        m.uvs.resize(corner_of.size());
        for (std::size_t i = 0; i < corner_of.size(); ++i) m.uvs[i] = vt[static_cast<std::size_t>(corner_of[i].y)];
    }
    if (any_vn && !missing_vn) {
        m.normals.resize(corner_of.size());
        for (std::size_t i = 0; i < corner_of.size(); ++i) m.normals[i] = vn[static_cast<std::size_t>(corner_of[i].z)];
    }
    if (m.indices.empty() && !v.empty()) return status::error(errc::invalid_mesh, "OBJ file has vertices but no faces");
    return finish(m, "OBJ");
}

// ---- STL -------------------------------------------------------------------

/// Weld corners by exact position.
class position_welder {
public:
    explicit position_welder(mesh& m) : m_(m) {}
    status add(const glm::vec3& p, std::size_t max_vertices) {
        std::uint32_t bits[3];
        std::memcpy(bits, &p.x, 12);
        const std::uint64_t key = hash_combine(hash_combine(bits[0], bits[1]), bits[2]);
        std::vector<std::uint32_t>& bucket = map_[key];
        for (std::uint32_t b : bucket)
            if (m_.positions[b] == p) {
                m_.indices.push_back(b);
                return status::success();
            }
        if (m_.positions.size() >= max_vertices)
            return status::error(errc::out_of_memory, "STL has more than %zu distinct vertices", max_vertices);
        const std::uint32_t id = static_cast<std::uint32_t>(m_.positions.size());
        m_.positions.push_back(p);
        bucket.push_back(id);
        m_.indices.push_back(id);
        return status::success();
    }

private:
    mesh& m_;
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> map_;
};

inline status parse_stl(mesh& m, const char* data, std::size_t size, const mesh_read_options& o) {
    // Binary STL: 80-byte header, uint32 count, 50 bytes per triangle. Some
    // binary files start with "solid" too, so the size decides.
    if (size >= 84) {
        std::uint32_t n = 0;
        std::memcpy(&n, data + 80, 4);
        if (std::uint64_t(84) + std::uint64_t(n) * 50 == size) {
            if (n > o.max_triangles) return status::error(errc::out_of_memory, "binary STL has %u triangles, more than %zu", n, o.max_triangles);
            position_welder weld(m);
            m.indices.reserve(std::size_t(n) * 3);
            for (std::uint32_t t = 0; t < n; ++t) {
                const char* rec = data + 84 + std::size_t(t) * 50;
                for (int k = 0; k < 3; ++k) {
                    float p[3];
                    std::memcpy(p, rec + 12 + 12 * k, 12);
                    const double d[3] = {p[0], p[1], p[2]};
                    if (!std::isfinite(d[0]) || !std::isfinite(d[1]) || !std::isfinite(d[2]))
                        return status::error(errc::invalid_mesh, "binary STL triangle %u has a non-finite vertex", t);
                    PELT_TRY(weld.add(glm::vec3(p[0], p[1], p[2]), o.max_vertices));
                }
            }
            return finish(m, "STL");
        }
    }
    text_cursor c(data, size);
    c.skip_space(0);
    if (c.word() != "solid")
        return status::error(errc::parse_error, "not an STL file: neither 'solid' (ASCII) nor a consistent binary size (%zu bytes)", size);
    c.next_line();
    position_welder weld(m);
    int corner = 0;
    while (!c.at_end()) {
        const std::size_t line = c.line();
        const std::string w = c.word();
        if (w == "vertex") {
            double x[3];
            for (int k = 0; k < 3; ++k)
                if (!c.number(x[k])) return status::error(errc::parse_error, "line %zu: 'vertex' needs 3 numbers", line);
            PELT_TRY(finite3(x, line, "vertex"));
            if (m.indices.size() / 3 >= o.max_triangles) return status::error(errc::out_of_memory, "line %zu: more than %zu triangles", line, o.max_triangles);
            PELT_TRY(weld.add(glm::vec3(float(x[0]), float(x[1]), float(x[2])), o.max_vertices));
            ++corner;
        } else if (w == "endloop") {
            if (corner != 3) return status::error(errc::invalid_mesh, "line %zu: facet has %d vertices, STL needs 3", line, corner);
            corner = 0;
        } else if (w == "endsolid") {
            break;
        } else if (!(w.empty() || w == "facet" || w == "outer" || w == "endfacet")) {
            return status::error(errc::parse_error, "line %zu: unexpected '%.20s' in ASCII STL", line, w.c_str());
        }
        c.next_line();
    }
    if (corner != 0 || m.indices.size() % 3 != 0) return status::error(errc::parse_error, "ASCII STL ends inside a facet");
    return finish(m, "STL");
}

// ---- PLY -------------------------------------------------------------------

struct ply_property {
    std::string name;
    int type = 0;        // bytes of the value (1,2,4,8); negative: signed int; 100+bytes: float
    int count_type = 0;  // list length type, 0 if not a list
};
struct ply_element {
    std::string name;
    std::size_t count = 0;
    std::vector<ply_property> props;
};

inline int ply_type(const std::string& t) {
    if (t == "char" || t == "int8") return -1;
    if (t == "uchar" || t == "uint8") return 1;
    if (t == "short" || t == "int16") return -2;
    if (t == "ushort" || t == "uint16") return 2;
    if (t == "int" || t == "int32") return -4;
    if (t == "uint" || t == "uint32") return 4;
    if (t == "float" || t == "float32") return 104;
    if (t == "double" || t == "float64") return 108;
    return 0;
}
inline int ply_size(int type) { return type > 100 ? type - 100 : (type < 0 ? -type : type); }

inline double ply_binary_value(const unsigned char* p, int type, bool big) {
    unsigned char b[8];
    const int n = ply_size(type);
    for (int i = 0; i < n; ++i) b[i] = big ? p[n - 1 - i] : p[i];
    switch (type) {
        case -1: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
        case 1: return b[0];
        case -2: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
        case 2: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
        case -4: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
        case 4: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
        case 104: { float v; std::memcpy(&v, b, 4); return v; }
        case 108: { double v; std::memcpy(&v, b, 8); return v; }
        default: return 0;
    }
}

inline status parse_ply(mesh& m, const char* data, std::size_t size, const mesh_read_options& o) {
    text_cursor c(data, size);
    if (c.word() != "ply") return status::error(errc::parse_error, "line 1: not a PLY file (no 'ply' magic)");
    c.next_line();
    int format = -1;  // 0 ascii, 1 little, 2 big
    std::vector<ply_element> elements;
    bool header_done = false;
    while (!c.at_end() && !header_done) {
        const std::size_t line = c.line();
        const std::string w = c.word();
        if (w == "format") {
            const std::string f = c.word();
            format = f == "ascii" ? 0 : f == "binary_little_endian" ? 1 : f == "binary_big_endian" ? 2 : -1;
            if (format < 0) return status::error(errc::parse_error, "line %zu: unknown PLY format '%.30s'", line, f.c_str());
        } else if (w == "element") {
            ply_element e;
            e.name = c.word();
            long long n = 0;
            if (!c.integer(n) || n < 0) return status::error(errc::parse_error, "line %zu: element '%.30s' needs a count", line, e.name.c_str());
            if (static_cast<unsigned long long>(n) > size)  // every element takes at least a byte
                return status::error(errc::parse_error, "line %zu: element '%.30s' count %lld cannot fit in %zu bytes", line,
                                     e.name.c_str(), n, size);
            e.count = static_cast<std::size_t>(n);
            elements.push_back(std::move(e));
        } else if (w == "property") {
            if (elements.empty()) return status::error(errc::parse_error, "line %zu: property before any element", line);
            ply_property p;
            std::string t = c.word();
            if (t == "list") {
                p.count_type = ply_type(c.word());
                t = c.word();
                if (p.count_type == 0 || p.count_type > 100)
                    return status::error(errc::parse_error, "line %zu: bad list length type", line);
            }
            p.type = ply_type(t);
            p.name = c.word();
            if (p.type == 0) return status::error(errc::parse_error, "line %zu: unknown property type '%.20s'", line, t.c_str());
            elements.back().props.push_back(std::move(p));
        } else if (w == "end_header") {
            header_done = true;
        } else if (!(w == "comment" || w == "obj_info" || w.empty())) {
            return status::error(errc::parse_error, "line %zu: unexpected '%.20s' in the PLY header", line, w.c_str());
        }
        c.next_line();
    }
    if (!header_done || format < 0) return status::error(errc::parse_error, "PLY header has no format or no end_header");
    const unsigned char* bin = reinterpret_cast<const unsigned char*>(c.position());
    const unsigned char* bin_end = reinterpret_cast<const unsigned char*>(data + size);
    std::vector<std::uint32_t> poly;
    for (const ply_element& e : elements) {
        const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
        int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, iu = -1, iv = -1, ilist = -1;
        for (std::size_t k = 0; k < e.props.size(); ++k) {
            const std::string& n = e.props[k].name;
            const int kk = static_cast<int>(k);
            if (n == "x") ix = kk;
            else if (n == "y") iy = kk;
            else if (n == "z") iz = kk;
            else if (n == "nx") inx = kk;
            else if (n == "ny") iny = kk;
            else if (n == "nz") inz = kk;
            else if (n == "u" || n == "s" || n == "texture_u") iu = kk;
            else if (n == "v" || n == "t" || n == "texture_v") iv = kk;
            else if ((n == "vertex_indices" || n == "vertex_index") && e.props[k].count_type) ilist = kk;
        }
        if (is_vertex) {
            if (ix < 0 || iy < 0 || iz < 0) return status::error(errc::parse_error, "PLY vertex element has no x, y, z");
            if (e.count > o.max_vertices) return status::error(errc::out_of_memory, "PLY has %zu vertices, more than %zu", e.count, o.max_vertices);
        }
        if (is_face && ilist < 0) return status::error(errc::parse_error, "PLY face element has no vertex_indices list");
        const bool normals = is_vertex && inx >= 0 && iny >= 0 && inz >= 0, uvs = is_vertex && iu >= 0 && iv >= 0;
        std::vector<double> values;
        for (std::size_t i = 0; i < e.count; ++i) {
            poly.clear();
            values.assign(e.props.size(), 0.0);
            for (std::size_t k = 0; k < e.props.size(); ++k) {
                const ply_property& p = e.props[k];
                std::size_t n = 1;
                if (p.count_type) {
                    double len = 0;
                    if (format == 0) {
                        long long l = 0;
                        c.skip_space(0);
                        if (!c.integer(l) || l < 0) return status::error(errc::parse_error, "line %zu: bad list length", c.line());
                        len = double(l);
                    } else {
                        if (bin_end - bin < ply_size(p.count_type)) return status::error(errc::parse_error, "PLY binary data ends early (element %s %zu)", e.name.c_str(), i);
                        len = ply_binary_value(bin, p.count_type, format == 2);
                        bin += ply_size(p.count_type);
                    }
                    if (!(len >= 0) || len > double(o.max_polygon_size))
                        return status::error(errc::invalid_mesh, "PLY %s %zu has a list of %g entries (limit %zu)", e.name.c_str(), i, len, o.max_polygon_size);
                    n = static_cast<std::size_t>(len);
                }
                for (std::size_t j = 0; j < n; ++j) {
                    double x = 0;
                    if (format == 0) {
                        c.skip_space(0);
                        if (!c.number(x)) return status::error(errc::parse_error, "line %zu: PLY %s %zu: expected a number", c.line(), e.name.c_str(), i);
                    } else {
                        if (bin_end - bin < ply_size(p.type)) return status::error(errc::parse_error, "PLY binary data ends early (element %s %zu)", e.name.c_str(), i);
                        x = ply_binary_value(bin, p.type, format == 2);
                        bin += ply_size(p.type);
                    }
                    if (p.count_type) {
                        if (static_cast<int>(k) == ilist) {
                            if (!(x >= 0) || x >= double(0xFFFFFFFFu)) return status::error(errc::invalid_mesh, "PLY face %zu has a negative or huge index", i);
                            poly.push_back(static_cast<std::uint32_t>(x));
                        }
                    } else {
                        values[k] = x;
                    }
                }
            }
            if (is_vertex) {
                const double pos[3] = {values[static_cast<std::size_t>(ix)], values[static_cast<std::size_t>(iy)], values[static_cast<std::size_t>(iz)]};
                PELT_TRY(finite3(pos, c.line(), "vertex"));
                m.positions.push_back(glm::vec3(float(pos[0]), float(pos[1]), float(pos[2])));
                if (normals) {
                    const double nv[3] = {values[static_cast<std::size_t>(inx)], values[static_cast<std::size_t>(iny)], values[static_cast<std::size_t>(inz)]};
                    PELT_TRY(finite3(nv, c.line(), "normal"));
                    m.normals.push_back(glm::vec3(float(nv[0]), float(nv[1]), float(nv[2])));
                }
                if (uvs) m.uvs.push_back(glm::vec2(float(values[static_cast<std::size_t>(iu)]), float(values[static_cast<std::size_t>(iv)])));
            } else if (is_face) {
                if (poly.size() < 3) return status::error(errc::invalid_mesh, "PLY face %zu has %zu corners", i, poly.size());
                if (m.indices.size() / 3 + poly.size() - 2 > o.max_triangles) return status::error(errc::out_of_memory, "PLY has more than %zu triangles", o.max_triangles);
                fan(m, poly.data(), poly.size());
            }
            if (format == 0) c.next_line();
        }
    }
    for (std::size_t i = 0; i < m.indices.size(); ++i)
        if (m.indices[i] >= m.positions.size())
            return status::error(errc::invalid_mesh, "PLY face %zu refers to vertex %u, the file has %zu", i / 3, m.indices[i], m.positions.size());
    for (std::size_t i = 0; i < m.uvs.size(); ++i)
        if (!std::isfinite(m.uvs[i].x) || !std::isfinite(m.uvs[i].y)) return status::error(errc::invalid_mesh, "PLY uv %zu is not finite", i);
    return finish(m, "PLY");
}

template <class Parse>
result<mesh> read_with(Parse parse, const char* path, const mesh_read_options& o, const context& ctx) {
    std::string bytes;
    PELT_TRY(load_file(bytes, path, o.max_file_bytes));
    mesh m(ctx);
    status s = parse(m, bytes.c_str(), bytes.size(), o);
    if (!s.ok()) return s.prepend((std::string(path) + ": ").c_str());
    return m;
}

}  // namespace meshio
}  // namespace detail

/// Parse OFF text (`data` need not be NUL-terminated).
inline result<mesh> read_off_from_memory(const char* data, std::size_t size, const mesh_read_options& o = {},
                                         const context& ctx = default_context()) {
    const std::string bytes(data, size);  // NUL-terminated for strtod
    mesh m(ctx);
    PELT_TRY(detail::meshio::parse_off(m, bytes.c_str(), bytes.size(), o));
    return m;
}
inline result<mesh> read_obj_from_memory(const char* data, std::size_t size, const mesh_read_options& o = {},
                                         const context& ctx = default_context()) {
    const std::string bytes(data, size);
    mesh m(ctx);
    PELT_TRY(detail::meshio::parse_obj(m, bytes.c_str(), bytes.size(), o));
    return m;
}
inline result<mesh> read_stl_from_memory(const char* data, std::size_t size, const mesh_read_options& o = {},
                                         const context& ctx = default_context()) {
    const std::string bytes(data, size);
    mesh m(ctx);
    PELT_TRY(detail::meshio::parse_stl(m, bytes.c_str(), bytes.size(), o));
    return m;
}
inline result<mesh> read_ply_from_memory(const char* data, std::size_t size, const mesh_read_options& o = {},
                                         const context& ctx = default_context()) {
    const std::string bytes(data, size);
    mesh m(ctx);
    PELT_TRY(detail::meshio::parse_ply(m, bytes.c_str(), bytes.size(), o));
    return m;
}

inline result<mesh> read_off(const char* path, const mesh_read_options& o = {}, const context& ctx = default_context()) {
    return detail::meshio::read_with(&detail::meshio::parse_off, path, o, ctx);
}
inline result<mesh> read_obj(const char* path, const mesh_read_options& o = {}, const context& ctx = default_context()) {
    return detail::meshio::read_with(&detail::meshio::parse_obj, path, o, ctx);
}
inline result<mesh> read_stl(const char* path, const mesh_read_options& o = {}, const context& ctx = default_context()) {
    return detail::meshio::read_with(&detail::meshio::parse_stl, path, o, ctx);
}
inline result<mesh> read_ply(const char* path, const mesh_read_options& o = {}, const context& ctx = default_context()) {
    return detail::meshio::read_with(&detail::meshio::parse_ply, path, o, ctx);
}

/// Pick the reader from the file extension (.off, .obj, .stl, .ply; case-insensitive).
inline result<mesh> read_mesh(const char* path, const mesh_read_options& o = {}, const context& ctx = default_context()) {
    if (!path) return status::error(errc::invalid_argument, "read_mesh: null path");
    const std::size_t n = std::strlen(path);
    char ext[5] = {0, 0, 0, 0, 0};
    if (n >= 4)
        for (int i = 0; i < 4; ++i) {
            char ch = path[n - 4 + static_cast<std::size_t>(i)];
            ext[i] = (ch >= 'A' && ch <= 'Z') ? static_cast<char>(ch - 'A' + 'a') : ch;
        }
    if (std::strcmp(ext, ".off") == 0) return read_off(path, o, ctx);
    if (std::strcmp(ext, ".obj") == 0) return read_obj(path, o, ctx);
    if (std::strcmp(ext, ".stl") == 0) return read_stl(path, o, ctx);
    if (std::strcmp(ext, ".ply") == 0) return read_ply(path, o, ctx);
    return status::error(errc::unsupported, "'%s': unknown mesh extension (expected .off, .obj, .stl or .ply)", path);
}

PELT_NAMESPACE_END

#endif  // PELT_IO_OFF_OBJ_HPP
