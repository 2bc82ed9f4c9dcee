// Shared scenes of the tissue tests: a curved skin sheet with UVs and a
// linear muscle patch lying under it.
#ifndef PELT_TESTS_TISSUE_FIXTURE_HPP
#define PELT_TESTS_TISSUE_FIXTURE_HPP

#include <pelt/core/mesh.hpp>
#include <pelt/tissue/tissue_model.hpp>

#include <cmath>
#include <cstdlib>
#include <thread>
#include <vector>

namespace tissue_test {

// Skin over [-0.05, 0.05]^2 (meters), bent around the y axis; UV (u, v) with
// v growing downward (y = 0.05 - 0.1 v).
inline glm::vec3 skin_point(float u, float v) {
    const float x = 0.1f * u - 0.05f, y = 0.05f - 0.1f * v;
    return {x, y, 0.02f * std::cos(x / 0.05f)};
}

inline pelt::mesh skin_sheet(int n) {
    pelt::mesh m;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const float u = float(i) / n, v = float(j) / n;
            m.positions.push_back(skin_point(u, v));
            m.uvs.push_back({u, v});
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            for (std::uint32_t x : {a, c, d, a, d, b}) m.indices.push_back(x);
        }
    return m;
}

// A vertical muscle (fibres along patch u = skin -y, from the top origin at
// u = 0 down to its insertion) 3 mm under the skin, over u in [0.35, 0.65]
// of the sheet and v in [0.2, 0.7].
struct muscle_grid {
    std::vector<glm::vec3> control;
    pelt::muscle_desc desc;
    explicit muscle_grid(const char* name = "frontalis.medial.L", float u0 = 0.35f, float u1 = 0.65f,
                         float v0 = 0.2f, float v1 = 0.7f) {
        const int cu = 6, cv = 4;  // cu along the fibre
        for (int j = 0; j < cv; ++j)
            for (int i = 0; i < cu; ++i) {
                const float su = u0 + (u1 - u0) * float(j) / (cv - 1);
                const float sv = v0 + (v1 - v0) * float(i) / (cu - 1);
                glm::vec3 p = skin_point(su, sv);
                p.z -= 0.003f;
                control.push_back(p);
            }
        desc.name = name;
        desc.control = control.data();
        desc.count_u = cu;
        desc.count_v = cv;
        desc.fibers = pelt::muscle_axis::u;
        desc.anchor = 0.0f;
        desc.max_contraction = 0.3f;
        desc.thickness = 0.004f;
        desc.influence_radius = 0.008f;
        desc.influence_depth = 0.01f;
    }
};

struct counting_heap {
    std::size_t allocations = 0;
    static void* allocate(std::size_t size, std::size_t alignment, void* user) {
        ++static_cast<counting_heap*>(user)->allocations;
        const std::size_t a = alignment < sizeof(void*) ? sizeof(void*) : alignment;
        return std::aligned_alloc(a, (size + a - 1) / a * a);
    }
    static void deallocate(void* p, std::size_t, std::size_t, void*) { std::free(p); }
};

// A job system that runs chunks in reverse order (what a thread pool might do).
inline void reverse_jobs(void*, std::size_t chunks, void (*task)(void*, std::size_t), void* data) {
    for (std::size_t c = chunks; c-- > 0;) task(data, c);
}

// A job system on two threads: the calling one and one more per call, each
// taking every other chunk.
inline void two_thread_jobs(void*, std::size_t chunks, void (*task)(void*, std::size_t), void* data) {
    std::thread other([&] {
        for (std::size_t c = 1; c < chunks; c += 2) task(data, c);
    });
    for (std::size_t c = 0; c < chunks; c += 2) task(data, c);
    other.join();
}

}  // namespace tissue_test

#endif
