// Wrinkle runtime per frame: a 1024^2 color map for a 20k-triangle face with
// 12 action units, 2 of them animating, against a full recompute; and the
// cost of the strain alone. The ratio is printed at the end.
#include <pelt/pelt.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace {

constexpr std::uint32_t tex = 1024;
constexpr int grid_n = 100;  // 20k triangles

glm::vec3 patch(float u, float v) {
    const float a = (u - 0.5f) * 1.8f;
    return {0.1f * std::sin(a), -0.14f * v, 0.1f * std::cos(a)};
}

struct face {
    pelt::mesh mesh;
    pelt::image_rgba8 base;
    pelt::image_f32 micro;
    std::vector<glm::vec2> points;
    std::vector<pelt::runtime_furrow> furrows;
    std::vector<pelt::texture_region> regions;
    std::vector<std::vector<std::uint32_t>> au_regions;
    std::vector<pelt::action_unit_binding> table;
    pelt::runtime_setup setup;

    face() {
        for (int j = 0; j <= grid_n; ++j)
            for (int i = 0; i <= grid_n; ++i) {
                const float u = float(i) / grid_n, v = float(j) / grid_n;
                mesh.positions.push_back(patch(u, v));
                mesh.uvs.push_back({u, v});
            }
        for (int j = 0; j < grid_n; ++j)
            for (int i = 0; i < grid_n; ++i) {
                const std::uint32_t a = j * (grid_n + 1) + i, b = a + 1, c = a + grid_n + 1, d = c + 1;
                for (std::uint32_t x : {a, c, d, a, d, b}) mesh.indices.push_back(x);
            }
        (void)pelt::resize_image(base, tex, tex, 4, std::uint8_t(200));
        pelt::microstructure_params mp;
        mp.width = mp.height = tex;
        mp.edge_size = 28;
        mp.levels = 3;
        micro = std::move(*pelt::make_microstructure(mp));
        // 12 regions on a 4 x 3 grid, one action unit each, 3 furrows per region.
        const int aus[12] = {1, 2, 4, 6, 7, 9, 10, 12, 15, 17, 20, 25};
        points.reserve(12 * 3 * 3);
        for (int r = 0; r < 12; ++r) {
            const std::uint32_t rx = r % 4, ry = r / 4;
            regions.push_back({pelt::action_unit_name(aus[r]), {rx * 256, ry * 341, rx * 256 + 256, std::min(tex, ry * 341 + 341)}});
            for (int k = 0; k < 3; ++k) {
                const float u0 = (rx * 256 + 30) / float(tex), u1 = (rx * 256 + 226) / float(tex);
                const float v = (ry * 341 + 80 + 90 * k) / float(tex);
                const std::size_t first = points.size();
                points.push_back({u0, v});
                points.push_back({0.5f * (u0 + u1), v + 0.01f});
                points.push_back({u1, v});
                pelt::runtime_furrow f;
                f.points = points.data() + first;
                f.point_count = 3;
                f.params.band = 0.025f;
                f.params.depth = 2.0f;
                f.region = std::uint32_t(r);
                furrows.push_back(f);
            }
        }
        for (int r = 0; r < 12; ++r) au_regions.push_back({std::uint32_t(r)});
        for (int r = 0; r < 12; ++r) table.push_back({aus[r], au_regions[r].data(), 1, nullptr, 0});
        setup.base_color = &base;
        setup.microstructure = &micro;
        setup.furrows = furrows.data();
        setup.furrow_count = furrows.size();
        setup.regions = regions.data();
        setup.region_count = regions.size();
        setup.action_units = table.data();
        setup.action_unit_count = table.size();
        setup.rest_mesh = pelt::view_of(mesh);
    }
};

face& the_face() {
    static face f;
    return f;
}

void BM_frame_2_of_12_action_units(benchmark::State& state) {
    face& f = the_face();
    pelt::runtime_setup s = f.setup;
    s.params.tile_size = std::uint32_t(state.range(0));
    s.params.normal_map = state.range(1) != 0;
    auto rt = pelt::wrinkle_runtime::create(s);
    if (!rt) {
        state.SkipWithError(rt.error().message());
        return;
    }
    std::size_t frame = 0, texels = 0, rects = 0;
    for (auto _ : state) {
        const float t = float(frame++) * 0.05f;
        (void)rt->set_action_unit(1, 0.5f + 0.5f * std::sin(t));
        (void)rt->set_action_unit(12, 0.5f + 0.5f * std::cos(t));
        (void)rt->update(1.0f / 60.0f);
        for (const auto& r : rt->dirty_rects()) texels += std::size_t(r.width()) * r.height();
        rects += rt->dirty_rects().size();
        benchmark::DoNotOptimize(rt->color().pixels.data());
    }
    state.SetItemsProcessed(std::int64_t(texels));
    state.counters["texels/frame"] = double(texels) / double(frame);
    state.counters["rects/frame"] = double(rects) / double(frame);
}
// Args: tile size, normal map on/off.
BENCHMARK(BM_frame_2_of_12_action_units)
    ->ArgNames({"tile", "normals"})
    ->Args({16, 0})
    ->Args({16, 1})
    ->Args({8, 0})
    ->Args({8, 1})
    ->Unit(benchmark::kMicrosecond);

void BM_full_recompute(benchmark::State& state) {
    face& f = the_face();
    auto rt = pelt::wrinkle_runtime::create(f.setup);
    (void)rt->set_action_unit(1, 0.7f);
    (void)rt->set_action_unit(12, 0.4f);
    (void)rt->update(0.0f);
    for (auto _ : state) {
        rt->recompute_all();
        benchmark::DoNotOptimize(rt->color().pixels.data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * tex * tex);
}
BENCHMARK(BM_full_recompute)->Unit(benchmark::kMicrosecond);

void BM_strain_20k_triangles(benchmark::State& state) {
    face& f = the_face();
    auto rest = pelt::strain_rest::build(pelt::view_of(f.mesh));
    std::vector<glm::vec3> cur(f.mesh.positions.begin(), f.mesh.positions.end());
    for (auto& p : cur) p.y *= 0.9f;
    std::vector<pelt::triangle_strain> out(rest->triangle_count());
    const auto view = *pelt::vec3_view::make(cur.data(), cur.size());
    for (auto _ : state) {
        (void)pelt::compute_strain(out.data(), *rest, view);
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations() * rest->triangle_count()));
}
BENCHMARK(BM_strain_20k_triangles)->Unit(benchmark::kMicrosecond);

void BM_frame_strain_drive(benchmark::State& state) {
    face& f = the_face();
    pelt::runtime_setup s = f.setup;
    s.params.drive = pelt::wrinkle_drive::strain;
    auto rt = pelt::wrinkle_runtime::create(s);
    if (!rt) {
        state.SkipWithError(rt.error().message());
        return;
    }
    // Two regions (forehead-like rows 0 and 1 of the grid's first column) squeezed by an animated amount.
    std::vector<std::vector<glm::vec3>> frames(16);
    for (int k = 0; k < 16; ++k) {
        const float s = 0.5f + 0.5f * std::sin(k * 0.39f);
        frames[k].resize(f.mesh.positions.size());
        for (std::size_t i = 0; i < frames[k].size(); ++i) {
            glm::vec2 uv = f.mesh.uvs[i];
            if (uv.x < 0.25f && uv.y < 0.66f) uv.y = uv.y * (1.0f - 0.2f * s);
            frames[k][i] = patch(uv.x, uv.y);
        }
    }
    std::size_t frame = 0;
    for (auto _ : state) {
        const auto& cur = frames[frame++ % 16];
        (void)rt->update(1.0f / 60.0f, *pelt::vec3_view::make(cur.data(), cur.size()));
        benchmark::DoNotOptimize(rt->color().pixels.data());
    }
}
BENCHMARK(BM_frame_strain_drive)->Unit(benchmark::kMicrosecond);

class ratio_reporter : public benchmark::ConsoleReporter {
public:
    std::map<std::string, double> seconds;
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& r : runs)
            if (r.iterations > 0) seconds[r.benchmark_name()] = r.GetAdjustedRealTime() * 1e-6;  // us -> s
        ConsoleReporter::ReportRuns(runs);
    }
};

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    ratio_reporter rep;
    benchmark::RunSpecifiedBenchmarks(&rep);
    const auto full = rep.seconds.find("BM_full_recompute");
    for (const auto& kv : rep.seconds)
        if (kv.first.rfind("BM_frame_2_of_12_action_units", 0) == 0 && full != rep.seconds.end() && kv.second > 0)
            std::printf("%s: %.3f ms per frame; full recompute %.3f ms; full / per-frame = %.1fx\n", kv.first.c_str(),
                        kv.second * 1e3, full->second * 1e3, full->second / kv.second);
    benchmark::Shutdown();
    return 0;
}
