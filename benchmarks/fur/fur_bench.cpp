// Shell fur generation for a 20k-triangle skin (a torus with UVs and a bare
// region): shells, strand map, UV-space fur mask, per-layer textures, fins,
// with 16/32 layers and 512^2/1024^2 textures. The goal: 16 shells with 1024^2
// maps (shells + strand map + mask + 16 baked layer textures) under 30 ms on
// one core. Counters: texels/s, layer coverage, ratios between stages.
#include <benchmark/benchmark.h>

#include <pelt/pelt.hpp>

#include <cmath>
#include <cstdio>

namespace {

constexpr float pi = 3.14159265358979f;

pelt::mesh torus_skin() {  // 160 x 64 quads = 20480 triangles
    const int slices = 160, stacks = 64;
    const float R = 1.0f, r = 0.42f;
    pelt::mesh m;
    for (int j = 0; j <= stacks; ++j)
        for (int i = 0; i <= slices; ++i) {
            const float u = float(i) / slices, v = float(j) / stacks, th = u * 2 * pi, ph = v * 2 * pi;
            const glm::vec3 n(std::cos(ph) * std::cos(th), std::sin(ph), std::cos(ph) * std::sin(th));
            m.positions.push_back(glm::vec3(R * std::cos(th), 0.0f, R * std::sin(th)) + r * n);
            m.normals.push_back(n);
            m.uvs.push_back({u, v});
            const float dth = std::fabs(th - 0.5f * pi), dph = std::fabs(ph - pi / 3);
            m.regions.push_back((dth * dth / 0.05f + dph * dph / 0.2f) < 1.0f ? 1 : 0);
        }
    auto id = [](int i, int j) { return std::uint32_t(j * (slices + 1) + i); };
    for (int j = 0; j < stacks; ++j)
        for (int i = 0; i < slices; ++i) {
            m.indices.insert(m.indices.end(), {id(i, j), id(i, j + 1), id(i + 1, j)});
            m.indices.insert(m.indices.end(), {id(i + 1, j), id(i, j + 1), id(i + 1, j + 1)});
        }
    return m;
}

const pelt::mesh& skin() {
    static const pelt::mesh m = torus_skin();
    return m;
}

const pelt::region_id bare[] = {1};

pelt::fur_texture_options texture_options(std::uint32_t size, bool layers) {
    pelt::fur_texture_options o;
    o.strands.width = o.strands.height = size;
    o.bare_regions = bare;
    o.bare_region_count = 1;
    o.layer_textures = layers;
    return o;
}

// Everything an engine needs for N shells: shell vectors + strand map + mask + N layer textures.
void BM_fur_shells_and_textures(benchmark::State& state) {
    const std::size_t layers = std::size_t(state.range(0));
    const std::uint32_t size = std::uint32_t(state.range(1));
    pelt::shell_options so;
    so.layers = layers;
    so.length = 0.08f;
    so.comb_direction = {1, 0, 0};
    so.comb_strength = 0.5f;
    so.gravity_strength = 0.3f;
    const auto opts = texture_options(size, true);
    double coverage_top = 0;
    for (auto _ : state) {
        auto shells = pelt::build_shells(skin(), so);
        auto tex = pelt::make_fur_textures(skin(), shells->layers, opts);
        if (!tex) state.SkipWithError(tex.error().message());
        benchmark::DoNotOptimize(tex->layers.back().pixels.data());
        coverage_top = pelt::fur_coverage(tex->strand_map, shells->layers.back().threshold);
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(size) * size * std::int64_t(layers));
    state.counters["texels_x_layers"] = double(size) * size * double(layers);
    state.counters["top_coverage_pct"] = 100.0 * coverage_top;
}
BENCHMARK(BM_fur_shells_and_textures)->Args({16, 512})->Args({16, 1024})->Args({32, 512})->Args({32, 1024})
    ->Unit(benchmark::kMillisecond);

// The same, regenerated into the previous call's buffers (update_fur_textures): no allocation.
void BM_fur_shells_and_textures_reuse(benchmark::State& state) {
    const std::size_t layers = std::size_t(state.range(0));
    const std::uint32_t size = std::uint32_t(state.range(1));
    const bool baked = state.range(2) != 0;
    pelt::shell_options so;
    so.layers = layers;
    so.length = 0.08f;
    so.comb_direction = {1, 0, 0};
    so.comb_strength = 0.5f;
    so.gravity_strength = 0.3f;
    const auto opts = texture_options(size, baked);
    pelt::fur_textures tex;
    const auto& m = skin();
    for (auto _ : state) {
        auto shells = pelt::build_shells(m, so);
        auto s = pelt::update_fur_textures(tex, pelt::view_of(m), m.regions.data(), m.regions.size(), shells->layers, opts);
        if (!s) state.SkipWithError(s.message());
        benchmark::DoNotOptimize(tex.strand_map.pixels.data());
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(size) * size * std::int64_t(layers));
    state.SetLabel(baked ? "shells+strand map+mask+baked layers" : "shells+strand map+mask (shader thresholds)");
}
BENCHMARK(BM_fur_shells_and_textures_reuse)
    ->Args({16, 512, 0})->Args({16, 1024, 0})->Args({32, 1024, 0})
    ->Args({16, 512, 1})->Args({16, 1024, 1})->Args({32, 1024, 1})
    ->Unit(benchmark::kMillisecond);

// The shader path: shells + strand map + mask only (fur.frag thresholds the strand map per layer).
void BM_fur_shader_path(benchmark::State& state) {
    const std::size_t layers = std::size_t(state.range(0));
    const std::uint32_t size = std::uint32_t(state.range(1));
    pelt::shell_options so;
    so.layers = layers;
    const auto opts = texture_options(size, false);
    for (auto _ : state) {
        auto shells = pelt::build_shells(skin(), so);
        auto tex = pelt::make_fur_textures(skin(), shells->layers, opts);
        benchmark::DoNotOptimize(tex->strand_map.pixels.data());
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(size) * size);
}
BENCHMARK(BM_fur_shader_path)->Args({16, 512})->Args({16, 1024})->Args({32, 1024})->Unit(benchmark::kMillisecond);

// Stages alone.
void BM_fur_build_shells(benchmark::State& state) {
    pelt::shell_options so;
    so.layers = std::size_t(state.range(0));
    so.comb_direction = {1, 0, 0};
    so.comb_strength = 0.5f;
    so.gravity_strength = 0.3f;
    for (auto _ : state) {
        auto shells = pelt::build_shells(skin(), so);
        benchmark::DoNotOptimize(shells->offsets.data());
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(skin().vertex_count()));
}
BENCHMARK(BM_fur_build_shells)->Arg(16)->Arg(32)->Unit(benchmark::kMicrosecond);

void BM_fur_write_all_shell_positions(benchmark::State& state) {
    pelt::shell_options so;
    so.layers = std::size_t(state.range(0));
    auto shells = pelt::build_shells(skin(), so);
    std::vector<glm::vec3> out(skin().vertex_count() * so.layers);
    auto view = *pelt::vec3_out_view::make(out.data(), out.size());
    for (auto _ : state) {
        auto s = pelt::write_all_shell_positions(view, pelt::view_of(skin()), *shells);
        benchmark::DoNotOptimize(out.data());
        if (!s) state.SkipWithError(s.message());
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(out.size()));
}
BENCHMARK(BM_fur_write_all_shell_positions)->Arg(16)->Arg(32)->Unit(benchmark::kMicrosecond);

void BM_fur_strand_map(benchmark::State& state) {
    pelt::strand_map_options o;
    o.width = o.height = std::uint32_t(state.range(0));
    for (auto _ : state) {
        auto m = pelt::make_strand_map(o);
        benchmark::DoNotOptimize(m->pixels.data());
    }
    state.SetItemsProcessed(state.iterations() * state.range(0) * state.range(0));
}
BENCHMARK(BM_fur_strand_map)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);

void BM_fur_mask(benchmark::State& state) {
    pelt::fur_mask_options o;
    o.width = o.height = std::uint32_t(state.range(0));
    o.bare_regions = bare;
    o.bare_region_count = 1;
    for (auto _ : state) {
        auto m = pelt::rasterize_fur_mask(skin(), o);
        benchmark::DoNotOptimize(m->pixels.data());
    }
    state.SetItemsProcessed(state.iterations() * state.range(0) * state.range(0));
}
BENCHMARK(BM_fur_mask)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);

void BM_fur_layer_textures(benchmark::State& state) {
    pelt::strand_map_options o;
    o.width = o.height = std::uint32_t(state.range(1));
    auto m = pelt::make_strand_map(o);
    pelt::shell_options so;
    so.layers = std::size_t(state.range(0));
    pelt::vector<pelt::fur_layer> layers;
    (void)pelt::make_fur_layers(layers, so);
    pelt::vector<pelt::image_rgba8> tex;
    for (auto _ : state) {
        auto s = pelt::make_layer_textures(tex, *m, layers);
        benchmark::DoNotOptimize(tex.back().pixels.data());
        if (!s) state.SkipWithError(s.message());
    }
    state.SetItemsProcessed(state.iterations() * state.range(1) * state.range(1) * state.range(0));
    state.counters["bytes_written"] = 4.0 * double(state.range(1)) * double(state.range(1)) * double(state.range(0));
}
BENCHMARK(BM_fur_layer_textures)->Args({16, 1024})->Args({32, 1024})->Unit(benchmark::kMillisecond);

void BM_fur_fins(benchmark::State& state) {
    pelt::shell_options so;
    auto shells = pelt::build_shells(skin(), so);
    std::size_t fins = 0;
    for (auto _ : state) {
        auto f = pelt::build_fins(skin(), *shells);
        fins = f->fin_count();
        benchmark::DoNotOptimize(f->fins.positions.data());
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(fins));
    state.counters["fins"] = double(fins);
}
BENCHMARK(BM_fur_fins)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
