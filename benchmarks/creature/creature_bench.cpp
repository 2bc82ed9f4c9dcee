// creature::update on the built-in creature (the command's defaults: fitted
// skin, lips, wrinkles, tissue; fur off, it does not take part in a frame):
// one frame of 1/60 s with one action unit (AU12) and with four (AU1, AU12,
// AU26, AU45) held at 0.8, with the tissue's influence zones (3 cm) and
// with the whole skin solved every frame (the default). And one morph target
// (creature::action_unit_displacement, AU12 settled from rest) with the
// membrane's sweeps skipping settled vertices (the default) against relaxing
// every vertex in every sweep (membrane_params::skip_settled off; same bits).
#include <pelt/pelt.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

namespace {

pelt::creature grow(bool zones, bool skip_settled = true) {
    const pelt::creature_params p;
    auto a = pelt::make_builtin_creature(p);
    if (!a) {
        std::fprintf(stderr, "built-in anatomy failed: %s\n", a.error().message());
        std::exit(1);
    }
    pelt::creature_options o = pelt::builtin_creature_options(p);
    o.fur = false;
    o.tissue_zone_radius = zones ? 0.03f * p.size : 0.0f;
    o.membrane.skip_settled = skip_settled;
    auto c = pelt::grow_creature(*a, pelt::builtin_creature_recipe(p), o);
    if (!c || !c->has_tissue) {
        std::fprintf(stderr, "grow_creature failed: %s\n", c ? "no tissue" : c.error().message());
        std::exit(1);
    }
    return std::move(*c);
}

pelt::creature& creature(bool zones) {
    static pelt::creature with = grow(true), without = grow(false);
    return zones ? with : without;
}

template <bool TissueOnly>
void frames(benchmark::State& state) {
    const bool zones = state.range(1) != 0;
    pelt::creature& c = creature(zones);
    static const int one[] = {12}, four[] = {1, 12, 26, 45};
    const int* aus = state.range(0) == 1 ? one : four;
    const int count = state.range(0) == 1 ? 1 : 4;
    c.tissue.reset();
    for (int k = 0; k < count; ++k) (void)c.set_action_unit(aus[k], 0.8f);
    for (int f = 0; f < 30; ++f) (void)c.update(1.0f / 60.0f);  // into motion before timing
    for (auto _ : state) {
        const pelt::status s = TissueOnly ? c.tissue.step(1.0f / 60.0f) : c.update(1.0f / 60.0f);
        if (!s.ok()) state.SkipWithError("update failed");
        benchmark::DoNotOptimize(c.skin_positions().size());
    }
    state.counters["skin_vertices"] = double(c.skin.vertex_count());
    state.counters["solved_vertices"] = double(c.tissue.solved_vertex_count());
    for (int k = 0; k < count; ++k) (void)c.set_action_unit(aus[k], 0.0f);
    c.tissue.reset();
}
// The whole frame: tissue, eyelid contact, lips, wrinkle runtime by strain.
void BM_creature_update(benchmark::State& state) { frames<false>(state); }
// The tissue model's step alone.
void BM_creature_tissue_step(benchmark::State& state) { frames<true>(state); }
#define PELT_CREATURE_BENCH_ARGS ArgNames({"aus", "zones"})->Args({1, 1})->Args({1, 0})->Args({4, 1})->Args({4, 0})
BENCHMARK(BM_creature_update)->PELT_CREATURE_BENCH_ARGS->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_creature_tissue_step)->PELT_CREATURE_BENCH_ARGS->Unit(benchmark::kMicrosecond);

void BM_creature_morph_target(benchmark::State& state) {
    static pelt::creature relax_all = grow(false, false);
    pelt::creature& c = state.range(0) ? creature(false) : relax_all;
    pelt::vector<glm::vec3> d;
    for (auto _ : state) {
        if (!c.action_unit_displacement(d, 12).ok()) state.SkipWithError("action_unit_displacement failed");
        benchmark::DoNotOptimize(d.data());
    }
    state.counters["settle_steps"] = double(c.settle_steps);
    state.counters["sweeps"] = double(c.settle_steps * c.tissue.membrane().params().iterations);
}
BENCHMARK(BM_creature_morph_target)->ArgName("skip_settled")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
