// A consumer of pelt: builds a mesh, checks its topology, exits 0 on success.
#include <pelt/pelt.hpp>

#include <cstdio>

int main() {
    pelt::mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    m.indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    auto topo = pelt::analyze_topology(pelt::view_of(m));
    if (!topo || topo->euler_characteristic != 2) {
        std::fprintf(stderr, "unexpected topology\n");
        return 1;
    }
    std::printf("pelt %s consumer ok\n", PELT_VERSION_STRING);
    return 0;
}
