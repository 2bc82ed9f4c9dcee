// A tiny OFF reader for tests and benchmarks (polygons are fan-triangulated).
// Not part of the SDK: pelt's own readers live in pelt/io/off_obj.hpp.
#ifndef PELT_TESTS_SUPPORT_OFF_READER_HPP
#define PELT_TESTS_SUPPORT_OFF_READER_HPP

#include "pelt/core/mesh.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace pelt_test {

inline bool file_exists(const std::string& path) {
    std::ifstream f(path);
    return f.good();
}

/// Returns false (and leaves `out` empty) when the file is missing or malformed.
inline bool read_off(pelt::mesh& out, const std::string& path) {
    std::ifstream f(path);
    if (!f) return false;
    std::stringstream clean;
    std::string line;
    while (std::getline(f, line)) {
        const std::size_t hash = line.find('#');
        if (hash != std::string::npos) line.resize(hash);
        clean << line << '\n';
    }
    std::string magic;
    clean >> magic;
    if (magic != "OFF") return false;
    std::size_t nv = 0, nf = 0, ne = 0;
    if (!(clean >> nv >> nf >> ne)) return false;
    out.positions.resize(nv);
    for (std::size_t i = 0; i < nv; ++i)
        if (!(clean >> out.positions[i].x >> out.positions[i].y >> out.positions[i].z)) return false;
    out.indices.clear();
    for (std::size_t i = 0; i < nf; ++i) {
        std::size_t k = 0;
        if (!(clean >> k) || k < 3 || k > 1024) return false;
        std::uint32_t first = 0, prev = 0, cur = 0;
        for (std::size_t j = 0; j < k; ++j) {
            if (!(clean >> cur) || cur >= nv) return false;
            if (j == 0) first = cur;
            if (j >= 2) out.indices.insert(out.indices.end(), {first, prev, cur});
            prev = cur;
        }
        std::getline(clean, line);  // optional colour
    }
    return true;
}

}  // namespace pelt_test

#endif  // PELT_TESTS_SUPPORT_OFF_READER_HPP
