// pelt's glTF writer: Draco encode time and file size per mesh and encoder
// speed, plus Draco's bare encoder on the same mesh (what the writer adds on
// top: the decode that makes counts/bounds exact, attribute preparation, JSON).
// The CLI peers (draco_transcoder, gltf-transform draco) run as processes:
// tools/bench_gltf.sh times them on the inputs this program writes with
//   pelt_gltf_bench --write-inputs DIR
#include "pelt/io/gltf.hpp"
#include "pelt/io/off_obj.hpp"

#include <benchmark/benchmark.h>
#include <draco/compression/encode.h>
#include <draco/compression/expert_encode.h>
#include <draco/mesh/mesh.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace {

// A bumpy torus: 2 * 500 * 200 = 200,000 triangles, with normals and uvs
// (the uv seam duplicates one ring and one column of vertices, as real meshes do).
pelt::mesh bumpy_torus(int w = 500, int h = 200) {
    pelt::mesh m;
    const float pi = 3.14159265358979f;
    for (int j = 0; j <= h; ++j)
        for (int i = 0; i <= w; ++i) {
            const float u = float(i) / float(w), v = float(j) / float(h);
            const float a = 2 * pi * u, b = 2 * pi * v;
            const float bump = 0.03f * std::sin(37 * a) * std::cos(23 * b) + 0.015f * std::sin(91 * a + 13 * b);
            const float r = 0.35f + bump;
            m.positions.push_back({(1.0f + r * std::cos(b)) * std::cos(a), (1.0f + r * std::cos(b)) * std::sin(a), r * std::sin(b)});
            m.uvs.push_back({u, v});
        }
    auto id = [w](int i, int j) { return std::uint32_t(j * (w + 1) + i); };
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            m.indices.insert(m.indices.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            m.indices.insert(m.indices.end(), {id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    (void)pelt::compute_vertex_normals(m);
    return m;
}

struct named_mesh {
    std::string name;
    pelt::mesh mesh;
};

std::vector<named_mesh>& meshes() {
    static std::vector<named_mesh> all = [] {
        std::vector<named_mesh> v;
        v.push_back({"torus200k", bumpy_torus()});
        for (const char* n : {"bunny00", "armadillo", "refined_elephant", "ChineseDragon-10kv"}) {
            const std::string path = std::string(PELT_BENCH_MESH_DIR) + "/" + n + ".off";
            auto m = pelt::read_off(path.c_str());
            if (m.has_value()) v.push_back({n, std::move(*m)});
            else std::fprintf(stderr, "skipping %s: %s\n", n, m.error().message());
        }
        return v;
    }();
    return all;
}

pelt::scene scene_of(const pelt::mesh& m, const std::string& name) {
    pelt::scene s;
    pelt::scene_mesh sm;
    sm.name = name;
    sm.mesh = m;
    s.meshes.push_back(std::move(sm));
    return s;
}

void bm_pelt_write(benchmark::State& state, std::size_t index) {
    const named_mesh& nm = meshes()[index];
    const pelt::scene s = scene_of(nm.mesh, nm.name);
    pelt::write_options o;
    o.encode_speed = o.decode_speed = static_cast<int>(state.range(0));
    pelt::vector<std::uint8_t> glb;
    std::size_t bytes = 0;
    for (auto _ : state) {
        auto r = pelt::write_glb_to_memory(glb, s, o);
        if (!r.has_value()) {
            state.SkipWithError(r.error().message());
            return;
        }
        bytes = r->bytes;
        benchmark::DoNotOptimize(glb.data());
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * nm.mesh.triangle_count()));
    state.counters["bytes"] = double(bytes);
    state.counters["bits_per_tri"] = 8.0 * double(bytes) / double(nm.mesh.triangle_count());
    state.counters["triangles"] = double(nm.mesh.triangle_count());
}

// Reading back (Draco decode + pelt's checks) what the writer produced at a speed.
void bm_pelt_read(benchmark::State& state, std::size_t index) {
    const named_mesh& nm = meshes()[index];
    pelt::write_options o;
    o.encode_speed = o.decode_speed = static_cast<int>(state.range(0));
    pelt::vector<std::uint8_t> glb;
    auto w = pelt::write_glb_to_memory(glb, scene_of(nm.mesh, nm.name), o);
    if (!w.has_value()) {
        state.SkipWithError(w.error().message());
        return;
    }
    for (auto _ : state) {
        auto r = pelt::read_gltf_from_memory(glb.data(), glb.size());
        if (!r.has_value()) {
            state.SkipWithError(r.error().message());
            return;
        }
        benchmark::DoNotOptimize(r->meshes[0].mesh.positions.data());
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * nm.mesh.triangle_count()));
    state.counters["bytes"] = double(glb.size());
}

// Draco's encoder alone on a prepared draco::Mesh (no decode, no glTF).
void bm_draco_only(benchmark::State& state, std::size_t index) {
    const named_mesh& nm = meshes()[index];
    const pelt::mesh& m = nm.mesh;
    draco::Mesh dm;
    dm.set_num_points(static_cast<std::uint32_t>(m.vertex_count()));
    dm.SetNumFaces(m.triangle_count());
    for (std::size_t f = 0; f < m.triangle_count(); ++f) {
        draco::Mesh::Face face;
        for (int k = 0; k < 3; ++k) face[k] = draco::PointIndex(m.indices[3 * f + k]);
        dm.SetFace(draco::FaceIndex(static_cast<std::uint32_t>(f)), face);
    }
    auto add = [&](draco::GeometryAttribute::Type t, int comps, const float* data) {
        draco::GeometryAttribute ga;
        ga.Init(t, nullptr, static_cast<std::uint8_t>(comps), draco::DT_FLOAT32, false, sizeof(float) * comps, 0);
        const int id = dm.AddAttribute(ga, true, static_cast<std::uint32_t>(m.vertex_count()));
        for (std::size_t i = 0; i < m.vertex_count(); ++i)
            dm.attribute(id)->SetAttributeValue(draco::AttributeValueIndex(static_cast<std::uint32_t>(i)), data + comps * i);
        return id;
    };
    const int pos = add(draco::GeometryAttribute::POSITION, 3, &m.positions[0].x);
    const int nrm = m.normals.empty() ? -1 : add(draco::GeometryAttribute::NORMAL, 3, &m.normals[0].x);
    const int uv = m.uvs.empty() ? -1 : add(draco::GeometryAttribute::TEX_COORD, 2, &m.uvs[0].x);
    std::size_t bytes = 0;
    for (auto _ : state) {
        draco::ExpertEncoder enc(dm);
        enc.SetAttributeQuantization(pos, 14);
        if (nrm >= 0) enc.SetAttributeQuantization(nrm, 10);
        if (uv >= 0) enc.SetAttributeQuantization(uv, 12);
        enc.SetSpeedOptions(static_cast<int>(state.range(0)), static_cast<int>(state.range(0)));
        enc.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
        draco::EncoderBuffer buf;
        if (!enc.EncodeToBuffer(&buf).ok()) {
            state.SkipWithError("draco encode failed");
            return;
        }
        bytes = buf.size();
        benchmark::DoNotOptimize(buf.data());
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * m.triangle_count()));
    state.counters["bytes"] = double(bytes);
    state.counters["bits_per_tri"] = 8.0 * double(bytes) / double(m.triangle_count());
}

int write_inputs(const char* dir) {
    for (const named_mesh& nm : meshes()) {
        pelt::write_options raw;
        raw.draco = false;
        const std::string path = std::string(dir) + "/" + nm.name + ".raw.glb";
        auto r = pelt::write_gltf(path.c_str(), scene_of(nm.mesh, nm.name), raw);
        if (!r.has_value()) {
            std::fprintf(stderr, "%s\n", r.error().message());
            return 1;
        }
        std::printf("%s %zu %zu%s%s\n", path.c_str(), nm.mesh.vertex_count(), nm.mesh.triangle_count(),
                    nm.mesh.normals.empty() ? "" : " normals", nm.mesh.uvs.empty() ? "" : " uvs");
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc == 3 && std::strcmp(argv[1], "--write-inputs") == 0) return write_inputs(argv[2]);
    for (std::size_t i = 0; i < meshes().size(); ++i) {
        const std::string n = meshes()[i].name;
        auto* p = benchmark::RegisterBenchmark(("pelt_write_glb/" + n).c_str(), bm_pelt_write, i);
        auto* d = benchmark::RegisterBenchmark(("draco_encode_only/" + n).c_str(), bm_draco_only, i);
        auto* r = benchmark::RegisterBenchmark(("pelt_read_glb/" + n).c_str(), bm_pelt_read, i);
        for (auto* b : {p, d, r}) {
            b->Unit(benchmark::kMillisecond);
            for (int speed : {0, 3, 5, 7, 9}) b->Arg(speed);
            b->ArgName("speed");
        }
    }
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
