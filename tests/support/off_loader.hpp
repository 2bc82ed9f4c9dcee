// Minimal OFF reader for tests (polygons fan-triangulated, colors ignored).
// The library's own reader is pelt/io/off_obj.hpp; this one only lets tests
// load the libcgal-demo meshes without depending on it.
#ifndef PELT_TESTS_SUPPORT_OFF_LOADER_HPP
#define PELT_TESTS_SUPPORT_OFF_LOADER_HPP

#include "pelt/core/mesh.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace pelt_test {

// Returns false when the file is missing or malformed.
inline bool load_off(pelt::mesh& out, const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    std::string text;
    char buf[1 << 16];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) text.append(buf, n);
    std::fclose(f);
    // Tokenize, dropping comments.
    std::vector<std::string> tok;
    std::string cur;
    bool comment = false;
    for (char c : text) {
        if (c == '\n' || c == '\r') comment = false;
        if (comment) continue;
        if (c == '#') {
            comment = true;
            if (!cur.empty()) tok.push_back(cur), cur.clear();
            continue;
        }
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
            if (!cur.empty()) tok.push_back(cur), cur.clear();
        } else {
            cur += c;
        }
    }
    if (!cur.empty()) tok.push_back(cur);
    std::size_t i = 0;
    if (i < tok.size() && tok[i].find("OFF") != std::string::npos) ++i;
    if (i + 3 > tok.size()) return false;
    const long nv = std::strtol(tok[i].c_str(), nullptr, 10), nf = std::strtol(tok[i + 1].c_str(), nullptr, 10);
    i += 3;
    if (nv <= 0 || nf <= 0) return false;
    // Faces are read line-free: each starts with its vertex count; trailing
    // per-face colors are not supported by this test loader (none of the
    // meshes used have them).
    out.positions.clear();
    out.indices.clear();
    for (long v = 0; v < nv; ++v) {
        if (i + 3 > tok.size()) return false;
        out.positions.push_back({std::strtof(tok[i].c_str(), nullptr), std::strtof(tok[i + 1].c_str(), nullptr),
                                 std::strtof(tok[i + 2].c_str(), nullptr)});
        i += 3;
    }
    for (long fi = 0; fi < nf; ++fi) {
        if (i >= tok.size()) return false;
        const long k = std::strtol(tok[i++].c_str(), nullptr, 10);
        if (k < 3 || i + static_cast<std::size_t>(k) > tok.size()) return false;
        std::vector<std::uint32_t> poly;
        for (long j = 0; j < k; ++j) poly.push_back(static_cast<std::uint32_t>(std::strtoul(tok[i++].c_str(), nullptr, 10)));
        for (long j = 1; j + 1 < k; ++j) out.indices.insert(out.indices.end(), {poly[0], poly[j], poly[j + 1]});
    }
    return true;
}

}  // namespace pelt_test

#endif  // PELT_TESTS_SUPPORT_OFF_LOADER_HPP
