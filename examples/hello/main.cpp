// hello: the smallest pelt program - a mesh in engine memory, read through a
// view without copying, analysed, and reported.
#include <pelt/pelt.hpp>

#include <cstdio>

int main() {
    // An octahedron as an engine would hold it: interleaved vertices, 16-bit indices.
    struct vertex {
        float pos[3];
        float uv[2];
    };
    const vertex vertices[] = {{{1, 0, 0}, {0, 0}},  {{-1, 0, 0}, {0, 0}}, {{0, 1, 0}, {0, 0}},
                               {{0, -1, 0}, {0, 0}}, {{0, 0, 1}, {0, 0}},  {{0, 0, -1}, {0, 0}}};
    const std::uint16_t indices[] = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
    auto view = pelt::make_interleaved_view(vertices, 6, indices, 24, offsetof(vertex, pos));
    if (!view) {
        std::fprintf(stderr, "error: %s\n", view.error().message());
        return 1;
    }
    auto topo = pelt::analyze_topology(*view);
    if (!topo) {
        std::fprintf(stderr, "error: %s\n", topo.error().message());
        return 1;
    }
    std::printf("pelt %s: %zu vertices, %zu edges, %zu faces, Euler characteristic %td, %s, %s\n",
                PELT_VERSION_STRING, topo->vertices, topo->edges, topo->faces, topo->euler_characteristic,
                topo->manifold() ? "manifold" : "not manifold", topo->closed() ? "closed" : "open");
    return topo->euler_characteristic == 2 ? 0 : 1;
}
