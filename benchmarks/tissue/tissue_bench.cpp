// Tissue per frame: a 20k-triangle face skin with 12 B-spline patch muscles
// (a 4 x 3 grid of them), all contracting: the muscle pass, one membrane
// sweep, and the whole step (muscles + 12 sweeps), then the strain of the
// result through pelt/wrinkles/strain.hpp; two of them contracting, with and
// without influence zones. Every membrane row runs both elastic laws side by
// side: model 0 is the biaxial plane-stress skin (Wu et al., the default),
// model 1 the edge-spring network.
#include <pelt/pelt.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace {

constexpr int grid_n = 100;  // 100 x 100 quads: 20k triangles

glm::vec3 face(float u, float v) {
    const float a = (u - 0.5f) * 1.8f, r = 0.1f;
    return {r * std::sin(a), -0.14f * v, r * std::cos(a)};
}

struct scene {
    pelt::mesh skin;
    std::vector<std::vector<glm::vec3>> control;
    std::vector<std::string> names;
    std::vector<pelt::muscle_desc> muscles;
    pelt::tissue_setup setup;

    scene() {
        for (int j = 0; j <= grid_n; ++j)
            for (int i = 0; i <= grid_n; ++i) {
                const float u = float(i) / grid_n, v = float(j) / grid_n;
                skin.positions.push_back(face(u, v));
                skin.uvs.push_back({u, v});
            }
        for (int j = 0; j < grid_n; ++j)
            for (int i = 0; i < grid_n; ++i) {
                const std::uint32_t a = j * (grid_n + 1) + i, b = a + 1, c = a + grid_n + 1, d = c + 1;
                for (std::uint32_t x : {a, c, d, a, d, b}) skin.indices.push_back(x);
            }
        // 12 muscles, 4 x 3, alternating vertical and horizontal fibres, 3 mm under the skin.
        control.resize(12);
        for (int m = 0; m < 12; ++m) {
            const float u0 = 0.04f + 0.24f * float(m % 4), v0 = 0.04f + 0.32f * float(m / 4);
            const int cu = 6, cv = 4;
            for (int j = 0; j < cv; ++j)
                for (int i = 0; i < cu; ++i) {
                    const float along = 0.22f * float(i) / (cu - 1), across = 0.16f * float(j) / (cv - 1);
                    const bool vertical = m % 2 == 0;
                    const float u = u0 + (vertical ? across : along), v = v0 + (vertical ? along : across);
                    control[m].push_back(face(u, v) * 0.97f);
                }
            names.push_back("muscle." + std::to_string(m));
        }
        for (int m = 0; m < 12; ++m) {
            pelt::muscle_desc d;
            d.name = names[m].c_str();
            d.control = control[m].data();
            d.count_u = 6;
            d.count_v = 4;
            d.anchor = m % 3 == 0 ? 0.5f : 0.0f;
            d.influence_radius = 0.006f;
            muscles.push_back(d);
        }
        setup.skin = pelt::view_of(skin);
        setup.muscles = muscles.data();
        setup.muscle_count = muscles.size();
    }
};

scene& the_scene() {
    static scene s;
    return s;
}

pelt::membrane_model model_of(std::int64_t arg) {
    return arg == 0 ? pelt::membrane_model::biaxial : pelt::membrane_model::springs;
}

pelt::tissue_model make_model(std::uint32_t sweeps = 12, pelt::membrane_model model = pelt::membrane_model::biaxial) {
    pelt::tissue_setup setup = the_scene().setup;
    setup.membrane.iterations = sweeps;
    setup.membrane.model = model;
    auto t = pelt::tissue_model::create(setup);
    if (!t) {
        std::fprintf(stderr, "tissue setup failed: %s\n", t.error().message());
        std::exit(1);
    }
    return std::move(*t);
}

void BM_tissue_step_20k_triangles_12_muscles(benchmark::State& state) {
    pelt::tissue_model t = make_model(std::uint32_t(state.range(1)), model_of(state.range(0)));
    std::size_t bindings = 0;
    for (std::size_t m = 0; m < t.muscle_count(); ++m) bindings += t.binding_count(m);
    std::size_t frame = 0;
    for (auto _ : state) {
        const float a = 0.5f + 0.5f * std::sin(0.05f * float(frame++));
        for (std::size_t m = 0; m < t.muscle_count(); ++m) (void)t.set_activation(m, a);
        (void)t.step(1.0f / 60.0f);
        benchmark::DoNotOptimize(t.membrane().positions().data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(the_scene().skin.triangle_count()));
    state.counters["bindings"] = double(bindings);
    state.counters["colors"] = double(t.membrane().report().colors);
    state.counters["sweeps"] = double(t.membrane().params().iterations);
}
BENCHMARK(BM_tissue_step_20k_triangles_12_muscles)
    ->ArgNames({"model", "sweeps"})
    ->Args({0, 6})
    ->Args({1, 6})
    ->Args({0, 12})
    ->Args({1, 12})
    ->Unit(benchmark::kMicrosecond);

// Influence zones: 2 of the 12 muscles (two muscle groups) contracting,
// the whole membrane solved every frame (zone_mm 0) against only the skin
// within zone_mm of them (the full solve at 12 sweeps is the reference).
void BM_tissue_step_2_active_muscles(benchmark::State& state) {
    pelt::tissue_setup setup = the_scene().setup;
    setup.membrane.model = model_of(state.range(0));
    setup.zone_radius = float(state.range(1)) * 1e-3f;
    auto made = pelt::tissue_model::create(setup);
    if (!made) {
        state.SkipWithError(made.error().message());
        return;
    }
    pelt::tissue_model& t = *made;
    std::size_t frame = 0;
    for (auto _ : state) {
        const float a = 0.5f + 0.5f * std::sin(0.05f * float(frame++));
        (void)t.set_activation(1, a);
        (void)t.set_activation(6, a);
        (void)t.step(1.0f / 60.0f);
        benchmark::DoNotOptimize(t.membrane().positions().data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(the_scene().skin.triangle_count()));
    state.counters["solved_vertices"] = double(t.solved_vertex_count());
    state.counters["vertices"] = double(t.membrane().vertex_count());
}
BENCHMARK(BM_tissue_step_2_active_muscles)
    ->ArgNames({"model", "zone_mm"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 10})
    ->Args({1, 10})
    ->Args({0, 20})
    ->Args({1, 20})
    ->Unit(benchmark::kMicrosecond);

void BM_muscles_only(benchmark::State& state) {
    pelt::tissue_model t = make_model();
    for (std::size_t m = 0; m < t.muscle_count(); ++m) (void)t.set_activation(m, 0.7f);
    for (auto _ : state) {
        t.apply_muscles();
        benchmark::DoNotOptimize(t.membrane().targets().data());
    }
}
BENCHMARK(BM_muscles_only)->Unit(benchmark::kMicrosecond);

void BM_membrane_sweep(benchmark::State& state) {
    pelt::tissue_model t = make_model(12, model_of(state.range(0)));
    for (std::size_t m = 0; m < t.muscle_count(); ++m) (void)t.set_activation(m, 0.7f);
    t.apply_muscles();
    t.membrane().begin_step(1.0f / 60.0f);
    for (auto _ : state) {
        t.membrane().sweep();
        benchmark::DoNotOptimize(t.membrane().positions().data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(t.membrane().vertex_count()));
}
BENCHMARK(BM_membrane_sweep)->ArgName("model")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Quality: how far the skin over the muscles gets toward the fibre shortening
// after k frames at full activation (mean compression along the fibres of the
// triangles over the muscle bellies; 0.3 is the muscles' own).
void BM_convergence(benchmark::State& state) {
    scene& s = the_scene();
    auto rest = pelt::strain_rest::build(pelt::view_of(s.skin));
    std::vector<pelt::triangle_strain> st(rest->triangle_count());
    double compression = 0.0;
    for (auto _ : state) {
        state.PauseTiming();
        pelt::tissue_model t = make_model(std::uint32_t(state.range(1)), model_of(state.range(2)));
        for (std::size_t m = 0; m < t.muscle_count(); ++m) (void)t.set_activation(m, 1.0f);
        state.ResumeTiming();
        for (int f = 0; f < state.range(0); ++f) (void)t.step(1.0f / 60.0f);
        state.PauseTiming();
        (void)pelt::compute_strain(st.data(), *rest, t.positions());
        double sum = 0.0;
        int n = 0;
        for (std::size_t tri = 0; tri < st.size(); ++tri) {
            const glm::uvec3 f = rest->triangle(tri);
            const glm::vec2 c = (s.skin.uvs[f.x] + s.skin.uvs[f.y] + s.skin.uvs[f.z]) / 3.0f;
            const int m = std::min(3, int((c.x - 0.04f) / 0.24f)) + 4 * std::min(2, int((c.y - 0.04f) / 0.32f));
            if (m < 0 || m >= 12) continue;
            const float u0 = 0.04f + 0.24f * float(m % 4), v0 = 0.04f + 0.32f * float(m / 4);
            const bool vertical = m % 2 == 0;
            const float along = vertical ? c.y - v0 : c.x - u0, across = vertical ? c.x - u0 : c.y - v0;
            if (along < 0.06f || along > 0.16f || across < 0.05f || across > 0.11f) continue;
            sum += 1.0 - st[tri].stretch_along(vertical ? glm::vec2(0, 1) : glm::vec2(1, 0));
            ++n;
        }
        compression = n ? sum / n : 0.0;
        state.ResumeTiming();
    }
    state.counters["fibre_compression"] = compression;
}
BENCHMARK(BM_convergence)
    ->ArgNames({"frames", "sweeps", "model"})
    ->Args({1, 12, 0})
    ->Args({1, 12, 1})
    ->Args({10, 12, 0})
    ->Args({10, 12, 1})
    ->Args({60, 12, 0})
    ->Args({60, 12, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
