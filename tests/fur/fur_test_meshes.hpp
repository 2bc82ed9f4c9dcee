// Small procedural skins with normals, UVs and region labels for the fur tests.
#ifndef PELT_TESTS_FUR_TEST_MESHES_HPP
#define PELT_TESTS_FUR_TEST_MESHES_HPP

#include "pelt/core/mesh.hpp"

#include <cmath>

namespace pelt_test {

// n x n quads in the z = 0 plane over [0,1]^2, normals +z, uv = (x, y).
inline pelt::mesh fur_grid(int n) {
    pelt::mesh m;
    for (int y = 0; y <= n; ++y)
        for (int x = 0; x <= n; ++x) {
            m.positions.push_back({float(x) / n, float(y) / n, 0.0f});
            m.normals.push_back({0.0f, 0.0f, 1.0f});
            m.uvs.push_back({float(x) / n, float(y) / n});
        }
    auto id = [n](int x, int y) { return std::uint32_t(y * (n + 1) + x); };
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            m.indices.insert(m.indices.end(), {id(x, y), id(x + 1, y), id(x + 1, y + 1)});
            m.indices.insert(m.indices.end(), {id(x, y), id(x + 1, y + 1), id(x, y + 1)});
        }
    return m;
}

// UV sphere (radius r) with a seam column, normals, uv = (lon, lat) in [0,1].
inline pelt::mesh fur_sphere(int slices, int stacks, float r = 1.0f) {
    pelt::mesh m;
    const float pi = 3.14159265358979f;
    for (int j = 0; j <= stacks; ++j)
        for (int i = 0; i <= slices; ++i) {
            const float u = float(i) / slices, v = float(j) / stacks;
            const float th = u * 2 * pi, ph = v * pi;
            const pelt::vec3_view::value_type n(std::sin(ph) * std::cos(th), std::cos(ph), std::sin(ph) * std::sin(th));
            m.positions.push_back(r * n);
            m.normals.push_back(n);
            m.uvs.push_back({u, v});
        }
    auto id = [slices](int i, int j) { return std::uint32_t(j * (slices + 1) + i); };
    for (int j = 0; j < stacks; ++j)
        for (int i = 0; i < slices; ++i) {
            if (j != 0) m.indices.insert(m.indices.end(), {id(i, j), id(i + 1, j), id(i, j + 1)});
            if (j != stacks - 1) m.indices.insert(m.indices.end(), {id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    return m;
}

}  // namespace pelt_test

#endif
