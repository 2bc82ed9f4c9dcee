// Per-frame update of pelt's wrinkle runtime as the web viewer drives it, native
// build: set up from a pelt-creature .glb's {"pelt": {"wrinkles"}} extras through
// the C interface the WebAssembly build exports, then the benchmark sequence of
// tools/runtime_test.mjs --bench (the named expressions in turn, each eased in
// and out over 60 frames, 1/60 s per frame). One iteration is one frame.
//
//   PELT_RUNTIME_GLB=out/creature-1024.glb pelt_web_runtime_bench
#include "runtime_json.hpp"

#include <benchmark/benchmark.h>
#include <pelt/io/gltf.hpp>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

struct sequence_state {
    runtime_json::json description;
    pelt::vector<pelt::image_rgba8> textures;
    std::vector<std::string> names;
    std::vector<int> aus;
    std::string error;
};

bool load(sequence_state& s) {
    const char* path = std::getenv("PELT_RUNTIME_GLB");
    if (!path) {
        s.error = "set PELT_RUNTIME_GLB to a pelt-creature .glb";
        return false;
    }
    auto sc = pelt::read_gltf(path);
    if (!sc) {
        s.error = sc.error().message();
        return false;
    }
    const auto extras = runtime_json::json::parse(sc->extras_json, nullptr, false);
    if (extras.is_discarded() || !extras.contains("pelt") || !extras["pelt"].contains("wrinkles")) {
        s.error = "no pelt.wrinkles extras in the file";
        return false;
    }
    s.description = extras["pelt"]["wrinkles"];
    s.textures = std::move(sc->textures);
    for (auto it = s.description["expressions"].begin(); it != s.description["expressions"].end(); ++it)
        s.names.push_back(it.key());
    for (const auto& b : s.description["bindings"]) s.aus.push_back(b[0].get<int>());
    return !s.names.empty();
}

void BM_web_runtime_sequence(benchmark::State& state) {
    sequence_state s;
    if (!load(s)) {
        state.SkipWithError(s.error.c_str());
        return;
    }
    std::string error;
    prt_handle* h = runtime_json::build(s.description, s.textures, error);
    if (!h) {
        state.SkipWithError(error.c_str());
        return;
    }
    std::size_t k = 0, texels = 0;
    const double pi = 3.14159265358979323846;
    for (auto _ : state) {
        const std::string& name = s.names[(k / 60) % s.names.size()];
        const float w = static_cast<float>(0.5 - 0.5 * std::cos(2.0 * pi * double(k % 60) / 60.0));
        for (int au : s.aus) prt_set_action_unit(h, au, 0.0f);
        const auto& units = s.description["expressions"][name];
        for (auto it = units.begin(); it != units.end(); ++it)
            prt_set_action_unit(h, std::atoi(it.key().c_str() + 2), it.value().get<float>() * w);
        prt_update(h, 1.0f / 60.0f);
        texels += prt_dirty_texels(h);
        ++k;
    }
    state.counters["size"] = double(prt_size(h));
    state.counters["texels_per_frame"] = double(texels) / double(k ? k : 1);
    state.SetItemsProcessed(static_cast<std::int64_t>(k));
    prt_free(h);
}
BENCHMARK(BM_web_runtime_sequence)->Unit(benchmark::kMillisecond)->Iterations(600);

}  // namespace

BENCHMARK_MAIN();
