// Warm-towel fit against CGAL's alpha_wrap_3 wrapping the same anatomy at
// offset = threshold. Reports time, triangles, max deviation from the
// anatomy and self-intersections for both, then the ratios.
//
//   cmake -S . -B build/rel -G Ninja -DCMAKE_BUILD_TYPE=Release -DPELT_BUILD_BENCHMARKS=ON
//   cmake --build build/rel --target pelt_skin_towel_bench && build/rel/benchmarks/skin_towel/pelt_skin_towel_bench
#include "pelt/anatomy/builtin_creature.hpp"
#include "pelt/io/off_obj.hpp"
#include "pelt/skin/bottom_up.hpp"
#include "pelt/skin/initial_skin.hpp"
#include "pelt/skin/lips.hpp"
#include "pelt/skin/towel_remesh.hpp"
#include "pelt/skin/warm_towel.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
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

scene load_scene(const char* file, float threshold, float step) {
    scene sc;
    sc.name = file;
    pelt::anatomy_part p;
    p.name = std::string("bone.") + file;
    p.region = "skull";
    auto read = pelt::read_off((std::string(PELT_BENCH_DATA_DIR) + "/data/meshes/" + file).c_str());
    if (!read) return sc;
    p.mesh = std::move(*read);
    sc.soup = p.mesh;
    sc.points.assign(p.mesh.positions.begin(), p.mesh.positions.end());
    sc.anatomy.parts.push_back(std::move(p));
    auto b = pelt::build_anatomy_bvh(sc.anatomy);
    if (!b) return sc;
    sc.bvh = std::move(*b);
    sc.options.threshold = threshold;
    sc.options.step = step;
    sc.ok = true;
    return sc;
}

scene& femur_scene() {
    static scene s = load_scene("femur.off", 0.01f, 0.005f);
    return s;
}
scene& bones_scene() {
    static scene s = load_scene("bones.off", 0.05f, 0.025f);
    return s;
}

// The built-in creature: anatomy samples at the threshold spacing; the
// peer gets every fitted part as triangles (meshes, spheres and capsules as
// icospheres stretched along the capsule axis).
scene& creature_scene() {
    static scene s = [] {
        scene sc;
        sc.name = "creature";
        auto a = pelt::make_builtin_creature(pelt::creature_params{});
        if (!a) return sc;
        sc.anatomy = std::move(*a);
        auto b = pelt::build_anatomy_bvh(sc.anatomy);
        if (!b) return sc;
        sc.bvh = std::move(*b);
        pelt::vector<glm::vec3> pts;
        pelt::anatomy_sampling_options so;
        so.spacing = sc.options.threshold;
        if (!pelt::sample_anatomy(pts, sc.anatomy, so).ok()) return sc;
        sc.points.assign(pts.begin(), pts.end());
        pelt::mesh ico = *pelt::make_icosphere(2);
        auto append = [&](const pelt::mesh& m, auto&& map) {
            const std::uint32_t base = std::uint32_t(sc.soup.positions.size());
            for (const glm::vec3& p : m.positions) sc.soup.positions.push_back(map(p));
            for (std::uint32_t i : m.indices) sc.soup.indices.push_back(base + i);
        };
        for (const pelt::anatomy_part& p : sc.anatomy.parts) {
            if (!p.fit) continue;  // the towel leaves these out too (the ear markers)
            append(p.mesh, [](const glm::vec3& q) { return q; });
            for (const pelt::sphere& sp : p.spheres)
                append(ico, [&](const glm::vec3& q) { return sp.center + sp.radius * q; });
            for (const pelt::capsule& c : p.capsules) {
                const glm::vec3 mid = 0.5f * (c.a + c.b), axis = c.b - c.a;
                const float half = 0.5f * glm::length(axis);
                const glm::vec3 t = half > 0 ? axis / (2.0f * half) : glm::vec3(1, 0, 0);
                append(ico, [&](const glm::vec3& q) {
                    const float along = glm::dot(q, t);
                    return mid + c.radius * (q - along * t) + (along * (half + c.radius)) * t;
                });
            }
        }
        sc.ok = true;
        return sc;
    }();
    return s;
}

// The bottom-up skin of the built-in creature and its lips, per stage;
// `remeshed`: the fit remeshed and fitted again as pelt-creature does it
// (skin/towel_remesh.hpp; first_* are the first fit's numbers).
void BM_creature_bottom_up(benchmark::State& state, int levels, bool remeshed) {
    pelt::creature_params cp;
    auto a = pelt::make_builtin_creature(cp);
    const pelt::skin_recipe recipe = pelt::builtin_creature_recipe(cp);
    pelt::skin_options so;
    so.subdivision_levels = levels;
    std::size_t tris = 0, lip_tris = 0;
    double t_skin = 0, t_lips = 0, t_towel = 0, fit_ok = 0, unreachable = 0;
    float max_dev = 0, p95 = 0, min_angle = 0, max_aspect = 0, symmetry = -1;
    double symmetric = 0, outside = 0;
    float first_max = 0, first_p95 = 0, first_min_angle = 0;
    double rounds = 0, ms_remesh = 0, ms_refit = 0, ms_final = 0, ms_first = 0;
    pelt::warm_towel_phase_seconds phases;
    for (auto _ : state) {
        std::clock_t c0 = std::clock();
        auto sk = pelt::build_skin(*a, recipe, so);
        std::clock_t c1 = std::clock();
        if (!sk) {
            state.SkipWithError(sk.error().message());
            return;
        }
        pelt::boundary_loops mouth;
        const pelt::region_id mouth_id = sk->find_region("mouth");
        if (mouth_id != pelt::no_region && pelt::find_region_loops(mouth, sk->mesh, mouth_id).ok() && mouth.size()) {
            auto lips = pelt::grow_lips(sk->mesh, mouth.loop(0), mouth.loop_size(0));
            if (lips) lip_tris = lips->tube.triangle_count();
        }
        std::clock_t c2 = std::clock();
        // the warm towel on the bottom-up skin (the lips above grow on the unfitted mouth loop;
        // pelt-creature grows them after the fit, the cost is the same)
        pelt::result<pelt::warm_towel_report> fit = pelt::status::error(pelt::errc::invalid_argument, "not run");
        if (remeshed) {
            auto r = pelt::warm_towel_fit_remeshed(sk->mesh, *a, pelt::warm_towel_options{});
            if (r) {
                first_max = r->first_max_distance;
                first_p95 = r->first_p95_distance;
                first_min_angle = r->first_min_angle_deg;
                rounds = r->rounds;
                ms_first = r->first_fit_seconds * 1e3;
                ms_remesh = r->remesh_seconds * 1e3;
                ms_refit = r->refit_seconds * 1e3;
                ms_final = r->final_seconds * 1e3;
                fit = std::move(r->towel);
            } else {
                fit = r.error();
            }
        } else {
            fit = pelt::warm_towel_fit(sk->mesh, *a);
        }
        std::clock_t c3 = std::clock();
        if (!fit) {
            state.SkipWithError(fit.error().message());
            return;
        }
        max_dev = fit->max_distance;
        p95 = fit->p95_distance;
        min_angle = fit->min_angle_deg;
        max_aspect = fit->max_aspect;
        symmetry = fit->symmetry_error;
        symmetric = fit->symmetric ? 1.0 : 0.0;
        outside = double(fit->uncontained_points);
        phases = fit->phases;
        fit_ok = fit->ok() ? 1.0 : 0.0;
        unreachable = double(fit->unreachable_vertices);
        tris = sk->mesh.triangle_count();
        t_skin = double(c1 - c0) / CLOCKS_PER_SEC;
        t_lips = double(c2 - c1) / CLOCKS_PER_SEC;
        t_towel = double(c3 - c2) / CLOCKS_PER_SEC;
    }
    state.counters["triangles"] = double(tris);
    state.counters["lip_tris"] = double(lip_tris);
    state.counters["skin_ms"] = t_skin * 1e3;
    state.counters["lips_ms"] = t_lips * 1e3;
    state.counters["towel_ms"] = t_towel * 1e3;
    state.counters["max_dev_mm"] = double(max_dev) * 1e3;
    state.counters["p95_mm"] = double(p95) * 1e3;
    state.counters["fit_ok"] = fit_ok;
    state.counters["unreachable"] = unreachable;
    state.counters["min_angle_deg"] = double(min_angle);
    state.counters["max_aspect"] = double(max_aspect);
    state.counters["symmetric"] = symmetric;
    state.counters["symmetry_error"] = double(symmetry);  // over the anatomy's diagonal
    state.counters["points_outside"] = outside;
    // wall time per phase of the last fit
    state.counters["ms_coarse"] = phases.coarse * 1e3;
    state.counters["ms_setup"] = phases.setup * 1e3;
    state.counters["ms_inflate"] = phases.inflate * 1e3;
    state.counters["ms_push_out"] = phases.push_out * 1e3;
    state.counters["ms_deflate"] = phases.deflate * 1e3;
    state.counters["ms_fair"] = phases.fair * 1e3;
    state.counters["ms_repair"] = phases.repair * 1e3;
    state.counters["ms_measure"] = phases.measure * 1e3;
    if (remeshed) {
        // wall time of the first fit, the remeshes, the refits and the final sliver pass
        state.counters["rounds"] = rounds;
        state.counters["first_max_mm"] = double(first_max) * 1e3;
        state.counters["first_p95_mm"] = double(first_p95) * 1e3;
        state.counters["first_min_angle"] = double(first_min_angle);
        state.counters["ms_first_fit"] = ms_first;
        state.counters["ms_remesh"] = ms_remesh;
        state.counters["ms_refit"] = ms_refit;
        state.counters["ms_final"] = ms_final;
    }
}

// A skin that starts near the anatomy, as the bottom-up skin does: the bone
// surface itself, smoothed (so ridges sink inside the bone) and subdivided
// `levels` times.
pelt::mesh near_skin(const scene& sc, int levels) {
    pelt::mesh m = sc.soup;
    pelt::vector<pelt::edge> edges;
    (void)pelt::extract_edges(edges, pelt::view_of(m));
    std::vector<glm::vec3> sum(m.vertex_count());
    std::vector<int> cnt(m.vertex_count());
    for (int it = 0; it < 3; ++it) {
        std::fill(sum.begin(), sum.end(), glm::vec3(0));
        std::fill(cnt.begin(), cnt.end(), 0);
        for (const pelt::edge& e : edges) {
            sum[e.a] += m.positions[e.b];
            sum[e.b] += m.positions[e.a];
            ++cnt[e.a];
            ++cnt[e.b];
        }
        for (std::size_t v = 0; v < m.vertex_count(); ++v)
            if (cnt[v]) m.positions[v] += 0.5f * (sum[v] / float(cnt[v]) - m.positions[v]);
    }
    for (int l = 0; l < levels; ++l) (void)pelt::subdivide_midpoint(m);
    return m;
}

struct fit_stats {
    double seconds = 0;
    std::size_t triangles = 0, self_intersections = 0, unreachable = 0;
    int inflate = 0, deflate = 0;
    float max_deviation = 0, p95 = 0;
};

// Largest distance from the wrap's vertices to the anatomy surface.
float max_deviation(const pelt::mesh& m, const pelt::compound_bvh& bvh) {
    float d = 0;
    for (const glm::vec3& p : m.positions) d = std::max(d, std::sqrt(bvh.closest_point(p).distance_squared));
    return d;
}

// level > 0: shrink-wrap from the enclosing ellipsoid (icosphere level);
// level < 0: the near skin subdivided -level times.
fit_stats run_towel(const scene& sc, int level) {
    fit_stats st;
    pelt::mesh skin;
    if (level < 0) skin = near_skin(sc, -level);
    const std::clock_t t0 = std::clock();
    if (level > 0) skin = std::move(*pelt::initial_skin_from_bounds(view(sc.points), {level, 0.05f, true}));
    auto rep = pelt::warm_towel_fit(skin, sc.bvh, view(sc.points), sc.options);
    st.seconds = double(std::clock() - t0) / CLOCKS_PER_SEC;  // CPU time: the machine may be shared
    if (!rep) {
        std::fprintf(stderr, "towel: %s\n", rep.error().message());
        return st;
    }
    st.triangles = skin.triangle_count();
    st.inflate = rep->inflate_iterations;
    st.deflate = rep->deflate_iterations;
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
    state.counters["deflate_its"] = double(st.deflate);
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
    const std::clock_t t0 = std::clock();
    CGAL::alpha_wrap_3(pts, faces, alpha_fraction * diag, double(sc.options.threshold), wrap);
    st.seconds = double(std::clock() - t0) / CLOCKS_PER_SEC;  // CPU time: the machine may be shared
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

void print_row(const char* what, const fit_stats& t) {
    std::printf("%-34s %10.1f %10zu %10.4f %8zu %11zu\n", what, t.seconds * 1e3, t.triangles, double(t.max_deviation),
                t.self_intersections, t.unreachable);
}

// One timed run per configuration (CPU time of this process), side by side.
void print_ratios() {
    struct row {
        const char* scene_name;
        scene& (*get)();
        int level;
        double alpha;
    };
    const row rows[] = {{"creature, ellipsoid L5", &creature_scene, 5, 0.006},
                        {"creature, ellipsoid L6", &creature_scene, 6, 0.003},
                        {"femur, ellipsoid L5", &femur_scene, 5, 0.006},
                        {"femur, ellipsoid L6", &femur_scene, 6, 0.003},
                        {"bones, ellipsoid L5", &bones_scene, 5, 0.006}};
    std::printf("\n%-34s %10s %10s %10s %8s %11s\n", "(offset = threshold)", "ms", "triangles", "max dev", "self-x",
                "unreachable");
    for (const row& r : rows) {
        scene& sc = r.get();
        if (!sc.ok) continue;
        fit_stats t = run_towel(sc, r.level);
        print_row((std::string("pelt warm towel, ") + r.scene_name).c_str(), t);
#if defined(PELT_HAVE_CGAL)
        fit_stats c = run_alpha_wrap(sc, r.alpha);
        print_row(("CGAL alpha_wrap_3 alpha=" + std::to_string(r.alpha)).c_str(), c);
        std::printf("%-34s %10.2fx  (alpha_wrap time / pelt time)\n", "speed ratio", c.seconds / t.seconds);
#endif
    }
}

}  // namespace

BENCHMARK_CAPTURE(BM_creature_bottom_up, L2, 2, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_creature_bottom_up, L2_remeshed, 2, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_creature_bottom_up, L3, 3, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_towel, creature_ellipsoid_L5, &creature_scene, 5)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_towel, creature_ellipsoid_L6, &creature_scene, 6)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_towel, femur_ellipsoid_L5, &femur_scene, 5)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_towel, femur_ellipsoid_L6, &femur_scene, 6)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_towel, bones_ellipsoid_L5, &bones_scene, 5)->Unit(benchmark::kMillisecond);
#if defined(PELT_HAVE_CGAL)
BENCHMARK_CAPTURE(BM_alpha_wrap, creature_a006, &creature_scene, 0.006)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_alpha_wrap, femur_a006, &femur_scene, 0.006)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_alpha_wrap, bones_a006, &bones_scene, 0.006)->Unit(benchmark::kMillisecond);
#endif

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    // --no_ratios: only the selected benchmarks (the side-by-side table takes about a minute)
    bool ratios = true;
    for (int i = 1; i < argc; ++i) ratios = ratios && std::string(argv[i]) != "--no_ratios";
    benchmark::RunSpecifiedBenchmarks();
    if (ratios) print_ratios();
    benchmark::Shutdown();
    return 0;
}
