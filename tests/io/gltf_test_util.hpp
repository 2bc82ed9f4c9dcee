// Shared helpers for the glTF tests and the sample writer.
#ifndef PELT_TESTS_IO_GLTF_TEST_UTIL_HPP
#define PELT_TESTS_IO_GLTF_TEST_UTIL_HPP

#include "pelt/io/gltf.hpp"

#include <cmath>
#include <cstdint>

namespace gltf_test {

// (nx x ny) quads on a wavy sheet, with optional normals and uvs.
inline pelt::mesh sheet(int nx, int ny, bool normals, bool uvs, float size = 2.0f) {
    pelt::mesh m;
    for (int y = 0; y <= ny; ++y)
        for (int x = 0; x <= nx; ++x) {
            const float u = float(x) / float(nx), v = float(y) / float(ny);
            m.positions.push_back({size * (u - 0.5f), size * (v - 0.5f), 0.1f * std::sin(6.0f * u) * std::cos(5.0f * v)});
            if (uvs) m.uvs.push_back({u, v});
        }
    auto id = [nx](int x, int y) { return std::uint32_t(y * (nx + 1) + x); };
    for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
            m.indices.insert(m.indices.end(), {id(x, y), id(x + 1, y), id(x + 1, y + 1)});
            m.indices.insert(m.indices.end(), {id(x, y), id(x + 1, y + 1), id(x, y + 1)});
        }
    if (normals) {
        pelt::status s = pelt::compute_vertex_normals(m);
        (void)s;
    }
    return m;
}

inline pelt::image_rgba8 checker(std::uint32_t w, std::uint32_t h) {
    pelt::image_rgba8 img;
    img.width = w;
    img.height = h;
    img.pixels.resize(std::size_t(w) * h * 4);
    for (std::uint32_t y = 0; y < h; ++y)
        for (std::uint32_t x = 0; x < w; ++x) {
            std::uint8_t* p = img.at(x, y);
            p[0] = std::uint8_t(((x / 4 + y / 4) & 1) ? 230 : 20);
            p[1] = std::uint8_t(x * 7);
            p[2] = std::uint8_t(y * 13);
            p[3] = std::uint8_t((x * y) & 0xFF);
        }
    return img;
}

}  // namespace gltf_test

#endif
