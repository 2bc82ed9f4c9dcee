// Writes sample files for the third-party checks run by CTest (the Khronos
// validator and a glTF Transform + draco3dgltf decode), each with a
// NAME.expect.json holding what the decoder must find.
//   pelt_gltf_samples OUTDIR [CGAL_MESH_DIR]
#include "pelt/io/gltf.hpp"
#include "pelt/io/off_obj.hpp"

#include "io/gltf_test_util.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace {

float tolerance(const pelt::scene& s, const pelt::write_options& o) {
    if (!o.draco) return 0.0f;
    float worst = 0.0f;
    for (const auto& m : s.meshes) {
        const pelt::aabb b = pelt::bounds(m.mesh);
        const glm::vec3 e = b.extent();
        worst = std::max(worst, std::max(e.x, std::max(e.y, e.z)) / float((1u << o.position_bits) - 1));
    }
    return 0.5f * worst * 1.01f + 1e-6f;
}

// The "morph" expectation of check_gltf.mjs: the mesh's targets by name, its
// source positions in order (the decoded order must be the same) and some
// target deltas to find again.
std::string morph_expectation(const pelt::scene_mesh& m) {
    std::string e = ", \"morph\": {\"mesh\": \"" + m.name + "\", \"names\": [";
    char buf[192];
    for (std::size_t k = 0; k < m.targets.size(); ++k) e += (k ? ", \"" : "\"") + m.targets[k].name + "\"";
    e += "], \"positions\": [";
    for (std::size_t i = 0; i < m.mesh.vertex_count(); ++i) {
        const glm::vec3 p = m.mesh.positions[i];
        std::snprintf(buf, sizeof(buf), "%s%.9g, %.9g, %.9g", i ? ", " : "", double(p.x), double(p.y), double(p.z));
        e += buf;
    }
    e += "], \"probes\": [";
    bool first = true;
    for (std::size_t k = 0; k < m.targets.size(); ++k)
        for (std::size_t i = 0; i < m.mesh.vertex_count(); i += 37) {
            const glm::vec3 d = m.targets[k].positions[i];
            std::snprintf(buf, sizeof(buf), "%s[%zu, %zu, %.9g, %.9g, %.9g]", first ? "" : ", ", k, i, double(d.x),
                          double(d.y), double(d.z));
            e += buf;
            first = false;
        }
    return e + "]}";
}

bool write(const std::string& dir, const char* name, const pelt::scene& s, const pelt::write_options& o) {
    const std::string path = dir + "/" + name;
    auto rep = pelt::write_gltf(path.c_str(), s, o);
    if (!rep.has_value()) {
        std::fprintf(stderr, "%s: %s\n", path.c_str(), rep.error().message());
        return false;
    }
    pelt::aabb box;
    std::size_t triangles = 0;
    for (const auto& m : s.meshes) {
        const pelt::aabb b = pelt::bounds(m.mesh);
        box.expand(b.min);
        box.expand(b.max);
        triangles += m.mesh.triangle_count();
    }
    const std::string expect = path + ".expect.json";
    std::FILE* f = std::fopen(expect.c_str(), "w");
    if (!f) return false;
    std::fprintf(f,
                 "{\"meshes\": %zu, \"triangles\": %zu, \"vertices\": %zu, \"min\": [%.9g, %.9g, %.9g], "
                 "\"max\": [%.9g, %.9g, %.9g], \"tolerance\": %.9g",
                 s.meshes.size(), triangles, rep->vertices, double(box.min.x), double(box.min.y), double(box.min.z),
                 double(box.max.x), double(box.max.y), double(box.max.z), double(tolerance(s, o)));
    for (const auto& m : s.meshes)
        if (!m.targets.empty()) {
            std::fputs(morph_expectation(m).c_str(), f);
            break;
        }
    std::fputs("}\n", f);
    std::fclose(f);
    std::printf("%s: %zu bytes, %zu vertices, %zu triangles\n", path.c_str(), rep->bytes, rep->vertices, rep->triangles);
    return triangles == rep->triangles;
}

pelt::scene creature_like() {
    pelt::scene s;
    s.extras_json = R"({"generator": "pelt_gltf_samples", "seed": 1})";
    s.textures.push_back(gltf_test::checker(64, 32));
    pelt::material skin;
    skin.name = "skin";
    skin.base_color = {0.9f, 0.75f, 0.7f, 1.0f};
    skin.roughness = 0.6f;
    pelt::material fur;
    fur.name = "fur.shell";
    fur.base_color_texture = 0;
    fur.alpha_mode = pelt::material::alpha::mask;
    fur.alpha_cutoff = 0.3f;
    fur.double_sided = true;
    pelt::material fin;
    fin.name = "fur.fin";
    fin.base_color_texture = 0;
    fin.alpha_mode = pelt::material::alpha::blend;
    fin.double_sided = true;
    s.materials = {skin, fur, fin};
    const char* names[] = {"skin", "fur.shell.00", "fur.fin", "bone.skull"};
    for (int i = 0; i < 4; ++i) {
        pelt::scene_mesh m;
        m.name = names[i];
        m.mesh = gltf_test::sheet(30 + i, 20, true, true, 1.0f + 0.1f * i);
        m.material = i < 3 ? i : -1;
        m.hidden = i == 3;
        if (i == 0)
            for (std::size_t v = 0; v < m.mesh.vertex_count(); ++v) {
                m.tangents.push_back({1, 0, 0, 1});
                m.colors.push_back({1.0f, 0.5f, 0.25f, 1.0f});
            }
        s.meshes.push_back(std::move(m));
    }
    return s;
}

// A skin with three action-unit targets (POSITION and NORMAL deltas, each on a region).
pelt::scene morphing() {
    pelt::scene s;
    pelt::scene_mesh sm;
    sm.name = "skin";
    sm.mesh = gltf_test::sheet(40, 30, true, true);
    const std::size_t n = sm.mesh.vertex_count();
    const char* names[] = {"AU1", "AU2", "AU12"};
    for (int k = 0; k < 3; ++k) {
        pelt::morph_target t;
        t.name = names[k];
        t.positions.assign(n, glm::vec3(0.0f));
        t.normals.assign(n, glm::vec3(0.0f));
        for (std::size_t i = 0; i < n; ++i) {
            const glm::vec3 p = sm.mesh.positions[i];
            const float r = glm::length(glm::vec2(p.x - 0.5f * float(k - 1), p.y - 0.3f * float(k % 2)));
            if (r < 0.35f) {
                t.positions[i] = glm::vec3(0.02f * float(k), 0.01f, 0.1f * (0.35f - r));
                t.normals[i] = glm::vec3(0.05f, -0.02f * float(k), 0.0f);
            }
        }
        sm.targets.push_back(std::move(t));
    }
    s.meshes.push_back(std::move(sm));
    // An expression: rest, AU1 + AU12 at full weight, rest (the validator checks the animation too).
    pelt::morph_animation a;
    a.name = "smile";
    pelt::morph_channel ch;
    ch.mesh = 0;
    ch.times.assign({0.0f, 0.5f, 1.5f});
    ch.weights.assign({0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f});
    a.channels.push_back(std::move(ch));
    s.animations.push_back(std::move(a));
    return s;
}

pelt::scene single(pelt::mesh m, const char* name) {
    pelt::scene s;
    pelt::scene_mesh sm;
    sm.name = name;
    sm.mesh = std::move(m);
    s.meshes.push_back(std::move(sm));
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s OUTDIR [CGAL_MESH_DIR]\n", argv[0]);
        return 2;
    }
    const std::string dir = argv[1];
    pelt::write_options draco, raw;
    raw.draco = false;
    bool ok = true;
    const pelt::scene c = creature_like();
    ok &= write(dir, "creature_draco.glb", c, draco);
    ok &= write(dir, "creature_raw.glb", c, raw);
    ok &= write(dir, "creature_draco.gltf", c, draco);
    ok &= write(dir, "creature_raw.gltf", c, raw);
    const pelt::scene morph = morphing();
    ok &= write(dir, "morph_draco.glb", morph, draco);
    ok &= write(dir, "morph_raw.glb", morph, raw);
    const pelt::scene plain = single(gltf_test::sheet(12, 9, false, false), "positions_only");
    ok &= write(dir, "plain_draco.glb", plain, draco);
    ok &= write(dir, "plain_raw.glb", plain, raw);
    const pelt::scene tiny = single(gltf_test::sheet(2, 1, true, true), "tiny");  // fuzz seeds
    ok &= write(dir, "tiny_draco.glb", tiny, draco);
    ok &= write(dir, "tiny_raw.glb", tiny, raw);
    const pelt::scene big = single(gltf_test::sheet(300, 250, true, true), "big");  // 75551 vertices: 32-bit indices
    ok &= write(dir, "big32_draco.glb", big, draco);
    ok &= write(dir, "big32_raw.glb", big, raw);
    if (argc > 2)
        for (const char* name : {"bunny00", "femur", "ChineseDragon-10kv"}) {
            const std::string path = std::string(argv[2]) + "/" + name + ".off";
            auto m = pelt::read_off(path.c_str());
            if (!m.has_value()) {
                std::fprintf(stderr, "%s\n", m.error().message());
                ok = false;
                continue;
            }
            ok &= write(dir, (std::string(name) + ".glb").c_str(), single(std::move(*m), name), draco);
        }
    return ok ? 0 : 1;
}
