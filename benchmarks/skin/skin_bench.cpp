// Bottom-up skin per stage for the built-in creature at Loop levels 1-3, and
// Loop subdivision alone (one level of a 327,680-triangle icosphere) against
// CGAL's Subdivision_method_3::Loop_subdivision on the same mesh.
#include <benchmark/benchmark.h>

#include "pelt/anatomy/builtin_creature.hpp"
#include "pelt/geometry/subdivision.hpp"
#include "pelt/skin/bottom_up.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#if defined(PELT_HAVE_CGAL)
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/subdivision_method_3.h>
#endif

namespace {

pelt::mesh icosphere(int levels) {
    pelt::mesh m;
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    const glm::vec3 p[12] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                             {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (const glm::vec3& q : p) m.positions.push_back(glm::normalize(q));
    m.indices = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,
                 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
    auto s = pelt::loop_subdivide(m, levels);
    pelt::mesh out = std::move(*s);
    for (glm::vec3& q : out.positions) q = glm::normalize(q);
    return out;
}

const pelt::mesh& big_mesh() {
    static const pelt::mesh m = icosphere(6);  // 81,920 triangles -> one level: 327,680
    return m;
}

const pelt::mesh& big_mesh_400k() {
    static const pelt::mesh m = icosphere(7);  // 327,680 triangles in
    return m;
}

void BM_skin_stages(benchmark::State& state) {
    pelt::creature_params p;
    auto a = pelt::make_builtin_creature(p);
    const pelt::skin_recipe r = pelt::builtin_creature_recipe(p);
    pelt::skin_options o;
    o.subdivision_levels = int(state.range(0));
    double pts = 0, tri = 0, st = 0, sub = 0, uv = 0, total = 0;
    std::size_t tris = 0, fps = 0;
    for (auto _ : state) {
        auto s = pelt::build_skin(*a, r, o);
        if (!s) {
            state.SkipWithError(s.error().message());
            return;
        }
        pts += s->report.seconds_points, tri += s->report.seconds_triangulate, st += s->report.seconds_stitch;
        sub += s->report.seconds_subdivide, uv += s->report.seconds_uv, total += s->report.seconds_total;
        tris = s->report.triangles;
        fps = s->report.projected_points;
        benchmark::DoNotOptimize(s->mesh.positions.data());
    }
    const double n = double(state.iterations());
    state.counters["points_ms"] = 1e3 * pts / n;
    state.counters["triangulate_ms"] = 1e3 * tri / n;
    state.counters["stitch_ms"] = 1e3 * st / n;
    state.counters["subdivide_ms"] = 1e3 * sub / n;
    state.counters["uv_normals_ms"] = 1e3 * uv / n;
    state.counters["total_ms"] = 1e3 * total / n;
    state.counters["triangles"] = double(tris);
    state.counters["feature_points"] = double(fps);
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(tris));
}
BENCHMARK(BM_skin_stages)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

double g_pelt_seconds = 0, g_cgal_seconds = 0;

void BM_loop_pelt_one_shot(benchmark::State& state) {
    const pelt::mesh& m = big_mesh_400k();
    for (auto _ : state) {
        auto s = pelt::loop_subdivider::build(m, 1);
        pelt::vector<glm::vec3> out(s->vertex_count());
        (void)s->evaluate(out.data(), m.positions.data());
        benchmark::DoNotOptimize(out.data());
    }
    state.counters["triangles_in"] = double(m.triangle_count());
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(m.triangle_count()));
    const auto t0 = std::chrono::steady_clock::now();
    auto s = pelt::loop_subdivider::build(m, 1);
    pelt::vector<glm::vec3> out(s->vertex_count());
    (void)s->evaluate(out.data(), m.positions.data());
    g_pelt_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
BENCHMARK(BM_loop_pelt_one_shot)->Unit(benchmark::kMillisecond);

void BM_loop_pelt_evaluate_only(benchmark::State& state) {
    const pelt::mesh& m = big_mesh_400k();
    auto s = pelt::loop_subdivider::build(m, 1);
    pelt::vector<glm::vec3> out(s->vertex_count());
    for (auto _ : state) {
        (void)s->evaluate(out.data(), m.positions.data());
        benchmark::DoNotOptimize(out.data());
    }
    state.counters["triangles_in"] = double(m.triangle_count());
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(m.triangle_count()));
}
BENCHMARK(BM_loop_pelt_evaluate_only)->Unit(benchmark::kMillisecond);

void BM_loop_pelt_three_levels(benchmark::State& state) {
    const pelt::mesh& m = big_mesh();
    for (auto _ : state) {
        auto s = pelt::loop_subdivide(m, 2);
        benchmark::DoNotOptimize(s->positions.data());
    }
    state.counters["triangles_in"] = double(m.triangle_count());
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(m.triangle_count()));
}
BENCHMARK(BM_loop_pelt_three_levels)->Unit(benchmark::kMillisecond);

#if defined(PELT_HAVE_CGAL)
using cgal_kernel = CGAL::Simple_cartesian<double>;
using cgal_mesh = CGAL::Surface_mesh<cgal_kernel::Point_3>;

cgal_mesh to_cgal(const pelt::mesh& m) {
    cgal_mesh sm;
    std::vector<cgal_mesh::Vertex_index> v;
    for (const glm::vec3& p : m.positions) v.push_back(sm.add_vertex(cgal_kernel::Point_3(p.x, p.y, p.z)));
    for (std::size_t t = 0; t < m.indices.size(); t += 3) sm.add_face(v[m.indices[t]], v[m.indices[t + 1]], v[m.indices[t + 2]]);
    return sm;
}

void BM_loop_cgal(benchmark::State& state) {
    const cgal_mesh base = to_cgal(big_mesh_400k());
    for (auto _ : state) {
        state.PauseTiming();
        cgal_mesh sm = base;
        state.ResumeTiming();
        CGAL::Subdivision_method_3::Loop_subdivision(sm, CGAL::parameters::number_of_iterations(1));
        benchmark::DoNotOptimize(&sm);
    }
    state.counters["triangles_in"] = double(base.number_of_faces());
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(base.number_of_faces()));
    cgal_mesh sm = base;
    const auto t0 = std::chrono::steady_clock::now();
    CGAL::Subdivision_method_3::Loop_subdivision(sm, CGAL::parameters::number_of_iterations(1));
    g_cgal_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
BENCHMARK(BM_loop_cgal)->Unit(benchmark::kMillisecond);
#endif

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    if (g_pelt_seconds > 0 && g_cgal_seconds > 0)
        std::printf("Loop subdivision, one level of 327,680 triangles: pelt %.1f ms, CGAL %.1f ms, pelt is %.2fx faster\n",
                    1e3 * g_pelt_seconds, 1e3 * g_cgal_seconds, g_cgal_seconds / g_pelt_seconds);
    return 0;
}
