// A consumer of pelt: builds a mesh, checks its topology and, when built with
// pelt's glTF path (PELT_CONSUMER_GLTF), writes it as a Draco .glb and reads
// it back; exits 0 when everything matches.
#include <pelt/pelt.hpp>

#if defined(PELT_CONSUMER_GLTF)
#if defined(PELT_CONSUMER_SINGLE_HEADER)
// The single-header edition: the implementation lives in this one file.
#define PELT_GLTF_IMPLEMENTATION
#include <pelt/gltf.hpp>
#else
#include <pelt/io/gltf.hpp>
#endif
#endif

#include <cmath>
#include <cstdio>

int main(int argc, char** argv) {
    pelt::mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    m.indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    auto topo = pelt::analyze_topology(pelt::view_of(m));
    if (!topo || topo->euler_characteristic != 2) {
        std::fprintf(stderr, "unexpected topology\n");
        return 1;
    }
#if defined(PELT_CONSUMER_GLTF)
    const char* path = argc > 1 ? argv[1] : "consumer.glb";
    pelt::scene s;
    s.meshes.emplace_back();
    s.meshes[0].name = "tetrahedron";
    s.meshes[0].mesh = m;
    auto w = pelt::write_gltf(path, s);
    if (!w) {
        std::fprintf(stderr, "writing %s: %s\n", path, w.error().message());
        return 1;
    }
    auto r = pelt::read_gltf(path);
    if (!r) {
        std::fprintf(stderr, "reading %s: %s\n", path, r.error().message());
        return 1;
    }
    if (r->meshes.size() != 1 || r->meshes[0].mesh.triangle_count() != 4 || r->meshes[0].mesh.vertex_count() != 4) {
        std::fprintf(stderr, "%s read back with %zu meshes, not the tetrahedron written\n", path, r->meshes.size());
        return 1;
    }
    // Every vertex comes back within Draco's 14-bit position quantization.
    for (const glm::vec3& p : r->meshes[0].mesh.positions) {
        float best = 1e9f;
        for (const glm::vec3& q : m.positions) best = std::fmin(best, glm::length(p - q));
        if (best > 1e-3f) {
            std::fprintf(stderr, "%s: a vertex came back %g away from every vertex written\n", path, double(best));
            return 1;
        }
    }
    std::printf("pelt %s consumer ok (wrote and read %s, %zu bytes)\n", PELT_VERSION_STRING, path, w->bytes);
#else
    (void)argc;
    (void)argv;
    std::printf("pelt %s consumer ok (no glTF path in this build)\n", PELT_VERSION_STRING);
#endif
    return 0;
}
