// Warm-towel fit against CGAL's alpha_wrap_3 wrapping the same anatomy at
// offset = threshold. Reports time, triangles, max deviation from the
// anatomy and self-intersections for both, then the ratios.
//
//   cmake -S . -B build/rel -G Ninja -DCMAKE_BUILD_TYPE=Release -DPELT_BUILD_BENCHMARKS=ON
//   cmake --build build/rel --target pelt_skin_towel_bench && build/rel/benchmarks/skin_towel/pelt_skin_towel_bench
#include "pelt/skin/initial_skin.hpp"
#include "pelt/skin/lips.hpp"
#include "pelt/skin/warm_towel.hpp"
#include "support/off_reader.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#if defined(PELT_HAVE_CGAL)
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/alpha_wrap_3.h>
#endif

namespace {

struct scene {
    std::string name;
    pelt::anatomy anatomy;
    pelt::compound_bvh bvh;
    std::vector<glm::vec3> points;
    pelt::mesh soup;  // every part as triangles (for the peer)
    pelt::warm_towel_options options;
    bool ok = false;
};

pelt::vec3_view view(const std::vector<glm::vec3>& v) { return *pelt::vec3_view::make(v.data(), v.size()); }

scene& femur_scene() {
    static scene s = [] {
        scene sc;
        sc.name = "femur";
        pelt::anatomy_part p;
        p.name = "bone.femur";
        p.region = "skull";
        if (!pelt_test::read_off(p.mesh, std::string(PELT_BENCH_DATA_DIR) + "/data/meshes/femur.off")) return sc;
        sc.soup = p.mesh;
        sc.points.assign(p.mesh.positions.begin(), p.mesh.positions.end());
        sc.anatomy.parts.push_back(std::move(p));
        auto b = pelt::build_anatomy_bvh(sc.anatomy);
        if (!b) return sc;
        sc.bvh = std::move(*b);
        sc.options.threshold = 0.01f;
        sc.options.step = 0.005f;
        sc.ok = true;
        return sc;
    }();
    return s;
}

struct fit_stats {
    double seconds = 0;
    std::size_t triangles = 0, self_intersections = 0, unreachable = 0;
    float max_deviation = 0, p95 = 0;
};

// Largest distance from the wrap's vertices to the anatomy surface.
float max_deviation(const pelt::mesh& m, const pelt::compound_bvh& bvh) {
    float d = 0;
    for (const glm::vec3& p : m.positions) d = std::max(d, std::sqrt(bvh.closest_point(p).distance_squared));
    return d;
}

fit_stats run_towel(const scene& sc, int level) {
    fit_stats st;
    const auto t0 = std::chrono::steady_clock::now();
    auto start = pelt::initial_skin_from_bounds(view(sc.points), {level, 0.05f, true});
    pelt::mesh skin = std::move(*start);
    auto rep = pelt::warm_towel_fit(skin, sc.bvh, view(sc.points), sc.options);
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!rep) {
        std::fprintf(stderr, "towel: %s\n", rep.error().message());
        return st;
    }
    st.triangles = skin.triangle_count();
    st.self_intersections = rep->self_intersections;
    st.unreachable = rep->unreachable_vertices;
    st.max_deviation = rep->max_distance;
    st.p95 = rep->p95_distance;
    return st;
}

void BM_towel(benchmark::State& state, scene& (*get)(), int level) {
    scene& sc = get();
    if (!sc.ok) {
        state.SkipWithError("scene data not available");
        return;
    }
    fit_stats st;
    for (auto _ : state) st = run_towel(sc, level);
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * st.triangles));
    state.counters["triangles"] = double(st.triangles);
    state.counters["max_dev"] = st.max_deviation;
    state.counters["p95_dev"] = st.p95;
    state.counters["self_x"] = double(st.self_intersections);
    state.counters["unreachable"] = double(st.unreachable);
}

#if defined(PELT_HAVE_CGAL)
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using cgal_mesh = CGAL::Surface_mesh<K::Point_3>;

fit_stats run_alpha_wrap(const scene& sc, double alpha_fraction) {
    fit_stats st;
    std::vector<K::Point_3> pts;
    std::vector<std::array<std::size_t, 3>> faces;
    for (const glm::vec3& p : sc.soup.positions) pts.emplace_back(p.x, p.y, p.z);
    for (std::size_t t = 0; t < sc.soup.triangle_count(); ++t)
        faces.push_back({sc.soup.indices[3 * t], sc.soup.indices[3 * t + 1], sc.soup.indices[3 * t + 2]});
    const pelt::aabb box = pelt::bounds(sc.soup);
    const double diag = glm::length(box.extent());
    cgal_mesh wrap;
    const auto t0 = std::chrono::steady_clock::now();
    CGAL::alpha_wrap_3(pts, faces, alpha_fraction * diag, double(sc.options.threshold), wrap);
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    pelt::mesh m;
    std::vector<std::uint32_t> id(wrap.number_of_vertices() + wrap.number_of_removed_vertices(), 0);
    for (auto v : wrap.vertices()) {
        id[v.idx()] = std::uint32_t(m.positions.size());
        const auto& p = wrap.point(v);
        m.positions.push_back(glm::vec3(float(p.x()), float(p.y()), float(p.z())));
    }
    for (auto f : wrap.faces())
        for (auto v : CGAL::vertices_around_face(wrap.halfedge(f), wrap)) m.indices.push_back(id[v.idx()]);
    st.triangles = m.triangle_count();
    if (!m.indices.empty()) {
        auto si = pelt::count_self_intersections(pelt::view_of(m));
        st.self_intersections = si ? *si : 0;
        st.max_deviation = max_deviation(m, sc.bvh);
    }
    return st;
}

void BM_alpha_wrap(benchmark::State& state, scene& (*get)(), double alpha_fraction) {
    scene& sc = get();
    if (!sc.ok) {
        state.SkipWithError("scene data not available");
        return;
    }
    fit_stats st;
    for (auto _ : state) st = run_alpha_wrap(sc, alpha_fraction);
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * st.triangles));
    state.counters["triangles"] = double(st.triangles);
    state.counters["max_dev"] = st.max_deviation;
    state.counters["self_x"] = double(st.self_intersections);
}
#endif

void print_ratios() {
    scene& sc = femur_scene();
    if (!sc.ok) return;
    std::printf("\n%-28s %10s %10s %10s %8s\n", "femur (offset = threshold)", "ms", "triangles", "max dev", "self-x");
    const int levels[2] = {5, 6};
    for (int level : levels) {
        fit_stats t = run_towel(sc, level);
        t = run_towel(sc, level);
        std::printf("%-28s %10.2f %10zu %10.4f %8zu\n", ("pelt warm towel L" + std::to_string(level)).c_str(),
                    t.seconds * 1e3, t.triangles, double(t.max_deviation), t.self_intersections);
#if defined(PELT_HAVE_CGAL)
        const double alpha = level == 5 ? 0.012 : 0.006;
        fit_stats c = run_alpha_wrap(sc, alpha);
        std::printf("%-28s %10.2f %10zu %10.4f %8zu\n", ("CGAL alpha_wrap_3 a=" + std::to_string(alpha)).c_str(),
                    c.seconds * 1e3, c.triangles, double(c.max_deviation), c.self_intersections);
        std::printf("%-28s %10.2fx (pelt faster when > 1)\n", "speed ratio", c.seconds / t.seconds);
#endif
    }
}

}  // namespace

BENCHMARK_CAPTURE(BM_towel, femur_L5, &femur_scene, 5)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_towel, femur_L6, &femur_scene, 6)->Unit(benchmark::kMillisecond);
#if defined(PELT_HAVE_CGAL)
BENCHMARK_CAPTURE(BM_alpha_wrap, femur_a012, &femur_scene, 0.012)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_alpha_wrap, femur_a006, &femur_scene, 0.006)->Unit(benchmark::kMillisecond);
#endif

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    print_ratios();
    benchmark::Shutdown();
    return 0;
}
