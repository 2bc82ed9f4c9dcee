// pelt::remesh against CGAL's Polygon_mesh_processing::isotropic_remeshing
// (Epick, Surface_mesh), side by side on the same inputs at the same target
// edge length and number of iterations (8, one relaxation step each). Every
// row reports the output's triangle count, smallest angle and largest aspect
// ratio beside the time; after the runs the ratio CGAL time / pelt time is
// printed for every case both ran (medians of --benchmark_repetitions=N).
//
//   pelt_remesh_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include "pelt/anatomy/builtin_creature.hpp"
#include "pelt/geometry/remesh.hpp"
#include "pelt/skin/bottom_up.hpp"
#include "pelt/skin/warm_towel.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#if defined(PELT_HAVE_CGAL)
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>
#endif

namespace {

constexpr int iterations = 8;

struct input {
    pelt::mesh mesh;
    float target = 0.0f;
    float boundary_collapse_ratio = 0.0f;
};

// Unit sphere as a lat-long grid (thin triangles at the poles) with a vertex
// inserted near one end of every third edge: slivers everywhere.
const input& sliver_sphere() {
    static const input in = [] {
        const int nu = 256, nv = 128;
        input r;
        pelt::mesh& m = r.mesh;
        auto at = [](int i, int j) {
            const float phi = 6.2831853f * float(i) / float(nu), theta = 3.14159265f * float(j) / float(nv);
            return glm::vec3(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
        };
        m.positions.push_back(at(0, 0));
        m.positions.push_back(at(0, nv));
        for (int j = 1; j < nv; ++j)
            for (int i = 0; i < nu; ++i) m.positions.push_back(at(i, j));
        auto id = [&](int i, int j) -> std::uint32_t {
            if (j == 0) return 0;
            if (j == nv) return 1;
            return std::uint32_t(2 + (j - 1) * nu + i % nu);
        };
        // Quads (a, b, c, d) as two outward triangles over the diagonal a-c;
        // every third quad away from the poles gets a vertex on its diagonal
        // at 4% of its length.
        std::size_t counter = 0;
        for (int j = 0; j < nv; ++j)
            for (int i = 0; i < nu; ++i) {
                const std::uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
                if (a == b) {
                    m.indices.insert(m.indices.end(), {a, c, d});
                } else if (c == d) {
                    m.indices.insert(m.indices.end(), {a, b, c});
                } else if (counter++ % 3 == 0) {
                    const std::uint32_t s = std::uint32_t(m.positions.size());
                    m.positions.push_back(glm::normalize(glm::mix(m.positions[a], m.positions[c], 0.04f)));
                    m.indices.insert(m.indices.end(), {a, b, s, b, c, s, a, s, d, s, c, d});
                } else {
                    m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
                }
            }
        r.target = 0.02f;
        return r;
    }();
    return in;
}

// The built-in creature's skin after the warm towel fit (default options).
const input& creature_skin() {
    static const input in = [] {
        input r;
        pelt::creature_params cp;
        auto a = pelt::make_builtin_creature(cp);
        auto built = a ? pelt::build_skin(*a, pelt::builtin_creature_recipe(cp), {}) : pelt::result<pelt::skin_result>(a.error());
        if (!built) return r;
        r.mesh = std::move(built->mesh);
        auto rep = pelt::warm_towel_fit(r.mesh, *a, {});
        if (!rep) r.mesh = pelt::mesh();
        r.target = pelt::measure_mesh_quality(r.mesh).mean_edge_length;
        // CGAL splits and collapses border edges too; let pelt merge nearly
        // coincident rim vertices (the rest of each rim stays).
        r.boundary_collapse_ratio = 0.25f;
        return r;
    }();
    return in;
}

void quality_counters(benchmark::State& state, const pelt::mesh& m) {
    const pelt::mesh_quality q = pelt::measure_mesh_quality(m);
    state.counters["triangles"] = double(m.triangle_count());
    state.counters["min_angle"] = double(q.min_angle_deg);
    state.counters["max_aspect"] = double(q.max_aspect);
}

void run_pelt(benchmark::State& state, const input& in) {
    if (in.mesh.indices.empty()) {
        state.SkipWithError("input could not be built");
        return;
    }
    pelt::remesh_options o;
    o.target_edge_length = in.target;
    o.iterations = iterations;
    o.boundary_collapse_ratio = in.boundary_collapse_ratio;
    pelt::mesh out;
    for (auto _ : state) {
        out = in.mesh;
        auto r = pelt::remesh(out, o);
        if (!r) {
            state.SkipWithError(r.error().message());
            return;
        }
        benchmark::DoNotOptimize(out.indices.data());
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in.mesh.triangle_count()));
    quality_counters(state, out);
}

#if defined(PELT_HAVE_CGAL)
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using surface = CGAL::Surface_mesh<K::Point_3>;

surface to_cgal(const pelt::mesh& m) {
    surface s;
    std::vector<surface::Vertex_index> v;
    for (const glm::vec3& p : m.positions) v.push_back(s.add_vertex(K::Point_3(p.x, p.y, p.z)));
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        s.add_face(v[m.indices[3 * t]], v[m.indices[3 * t + 1]], v[m.indices[3 * t + 2]]);
    return s;
}

pelt::mesh from_cgal(const surface& s) {
    pelt::mesh m;
    std::map<surface::Vertex_index, std::uint32_t> id;
    for (surface::Vertex_index v : s.vertices()) {
        id[v] = std::uint32_t(m.positions.size());
        const K::Point_3& p = s.point(v);
        m.positions.push_back(glm::vec3(float(p.x()), float(p.y()), float(p.z())));
    }
    for (surface::Face_index f : s.faces())
        for (surface::Vertex_index v : CGAL::vertices_around_face(s.halfedge(f), s)) m.indices.push_back(id[v]);
    return m;
}

void run_cgal(benchmark::State& state, const input& in) {
    if (in.mesh.indices.empty()) {
        state.SkipWithError("input could not be built");
        return;
    }
    const surface src = to_cgal(in.mesh);
    surface out;
    for (auto _ : state) {
        out = src;
        CGAL::Polygon_mesh_processing::isotropic_remeshing(
            faces(out), double(in.target), out,
            CGAL::Polygon_mesh_processing::parameters::number_of_iterations(iterations).number_of_relaxation_steps(1));
        benchmark::DoNotOptimize(out.number_of_faces());
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in.mesh.triangle_count()));
    out.collect_garbage();
    quality_counters(state, from_cgal(out));
}
#endif

void register_case(const char* name, const input& (*make)()) {
    benchmark::RegisterBenchmark((std::string("pelt/") + name).c_str(),
                                 [make](benchmark::State& s) { run_pelt(s, make()); })
        ->Unit(benchmark::kMillisecond)
        ->MinTime(1.0);
#if defined(PELT_HAVE_CGAL)
    benchmark::RegisterBenchmark((std::string("cgal/") + name).c_str(),
                                 [make](benchmark::State& s) { run_cgal(s, make()); })
        ->Unit(benchmark::kMillisecond)
        ->MinTime(1.0);
#endif
}

// Console output plus a table of CGAL / pelt time ratios at the end, from
// the median of the repetitions of each case.
class ratio_reporter : public benchmark::ConsoleReporter {
public:
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& r : runs) {
            const bool median_run = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
            if (!(r.run_type == Run::RT_Iteration && r.iterations > 0) && !median_run) continue;
            std::string name = r.run_name.function_name;
            const std::size_t slash = name.find("/min_time");
            if (slash != std::string::npos) name.resize(slash);
            times& t = times_[name];
            if (median_run) {
                t.median_wall = r.GetAdjustedRealTime();
                t.median_cpu = r.GetAdjustedCPUTime();
            } else {
                t.wall.push_back(r.GetAdjustedRealTime());
                t.cpu.push_back(r.GetAdjustedCPUTime());
            }
        }
        ConsoleReporter::ReportRuns(runs);
    }
    void print_ratios() const {
        std::printf("\n%-24s %10s %10s %9s %10s %10s %9s  (medians)\n", "case", "pelt cpu", "cgal cpu", "speedup",
                    "pelt wall", "cgal wall", "speedup");
        for (const auto& kv : times_) {
            if (kv.first.rfind("pelt/", 0) != 0) continue;
            const std::string name = kv.first.substr(5);
            const double pc = kv.second.cpu_time(), pw = kv.second.wall_time();
            auto c = times_.find("cgal/" + name);
            if (c == times_.end()) {
                std::printf("%-24s %8.1fms %10s %9s %8.1fms\n", name.c_str(), pc, "-", "-", pw);
                continue;
            }
            const double cc = c->second.cpu_time(), cw = c->second.wall_time();
            std::printf("%-24s %8.1fms %8.1fms %8.2fx %8.1fms %8.1fms %8.2fx\n", name.c_str(), pc, cc, cc / pc, pw, cw,
                        cw / pw);
        }
    }

private:
    struct times {
        std::vector<double> wall, cpu;
        double median_wall = -1, median_cpu = -1;
        double wall_time() const { return median_wall >= 0 ? median_wall : median(wall); }
        double cpu_time() const { return median_cpu >= 0 ? median_cpu : median(cpu); }
    };
    static double median(std::vector<double> v) {
        std::sort(v.begin(), v.end());
        const std::size_t n = v.size();
        return n == 0 ? 0.0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    }
    std::map<std::string, times> times_;
};

}  // namespace

int main(int argc, char** argv) {
    register_case("sliver_sphere_98k", &sliver_sphere);
    register_case("creature_skin_8.7k", &creature_skin);
    benchmark::Initialize(&argc, argv);
    ratio_reporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    reporter.print_ratios();
    benchmark::Shutdown();
    return 0;
}
