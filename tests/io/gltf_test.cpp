#include "pelt/io/gltf.hpp"
#include "pelt/io/off_obj.hpp"

#include "io/gltf_test_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <map>
#include <string>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <signal.h>
#include <unistd.h>
#include <vector>

using gltf_test::checker;
using gltf_test::sheet;
using json = nlohmann::json;

namespace {

std::string tmp_dir() {
    static std::string dir = [] {
        char tmpl[] = "/tmp/pelt_gltf_test_XXXXXX";
        const char* d = mkdtemp(tmpl);
        return std::string(d ? d : "/tmp");
    }();
    return dir;
}
std::string tmp_path(const std::string& name) { return tmp_dir() + "/" + name; }

std::vector<std::uint8_t> read_bytes(const std::string& path) {
    std::vector<std::uint8_t> out;
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return out;
    std::uint8_t buf[65536];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) out.insert(out.end(), buf, buf + n);
    std::fclose(f);
    return out;
}
void write_bytes(const std::string& path, const std::vector<std::uint8_t>& b) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fwrite(b.data(), 1, b.size(), f);
    std::fclose(f);
}
bool exists(const std::string& path) {
    struct stat st;
    return ::stat(path.c_str(), &st) == 0;
}
// Leftover temporaries of the atomic writer in a directory.
int temp_files_in(const std::string& dir) {
    int n = 0;
    DIR* d = opendir(dir.c_str());
    if (!d) return 0;
    while (dirent* e = readdir(d))
        if (std::strstr(e->d_name, ".pelt-")) ++n;
    closedir(d);
    return n;
}

json glb_json(const std::vector<std::uint8_t>& glb) {
    std::uint32_t len = 0;
    std::memcpy(&len, glb.data() + 12, 4);
    return json::parse(glb.begin() + 20, glb.begin() + 20 + len, nullptr, false);
}

pelt::scene one_mesh_scene(pelt::mesh m, const char* name = "skin") {
    pelt::scene s;
    pelt::scene_mesh sm;
    sm.name = name;
    sm.mesh = std::move(m);
    s.meshes.push_back(std::move(sm));
    return s;
}

float quantization_step(const pelt::mesh& m, int bits) {
    const pelt::aabb b = pelt::bounds(m);
    const glm::vec3 e = b.extent();
    return std::max(e.x, std::max(e.y, e.z)) / float((1u << bits) - 1);
}

// Compare a decoded mesh with its source: every decoded vertex maps to the
// source vertex nearest to it (within the quantization error), and the mapped
// triangles are exactly the source triangles (same orientation).
void expect_same_surface(const pelt::mesh& src, const pelt::mesh& got, float tol) {
    ASSERT_EQ(got.triangle_count(), src.triangle_count());
    // Bucket source vertices on a grid of cell size 4 * tol.
    const float cell = std::max(4.0f * tol, 1e-6f);
    std::map<std::array<long, 3>, std::vector<std::uint32_t>> grid;
    auto key = [&](const glm::vec3& p) {
        return std::array<long, 3>{long(std::floor(p.x / cell)), long(std::floor(p.y / cell)), long(std::floor(p.z / cell))};
    };
    for (std::uint32_t i = 0; i < src.positions.size(); ++i) grid[key(src.positions[i])].push_back(i);
    std::vector<std::uint32_t> map(got.positions.size());
    float worst = 0.0f;
    for (std::size_t i = 0; i < got.positions.size(); ++i) {
        const glm::vec3 p = got.positions[i];
        const auto k = key(p);
        float best = 1e30f;
        std::uint32_t best_id = 0;
        for (long dx = -1; dx <= 1; ++dx)
            for (long dy = -1; dy <= 1; ++dy)
                for (long dz = -1; dz <= 1; ++dz) {
                    auto it = grid.find({k[0] + dx, k[1] + dy, k[2] + dz});
                    if (it == grid.end()) continue;
                    for (std::uint32_t j : it->second) {
                        const glm::vec3 d = glm::abs(src.positions[j] - p);
                        const float e = std::max(d.x, std::max(d.y, d.z));
                        if (e < best) best = e, best_id = j;
                    }
                }
        ASSERT_LE(best, tol) << "decoded vertex " << i << " is " << best << " from the nearest source vertex";
        worst = std::max(worst, best);
        map[i] = best_id;
    }
    auto canon = [](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        // rotate so the smallest index is first (keeps orientation)
        if (b < a && b < c) return std::array<std::uint32_t, 3>{b, c, a};
        if (c < a && c < b) return std::array<std::uint32_t, 3>{c, a, b};
        return std::array<std::uint32_t, 3>{a, b, c};
    };
    std::vector<std::array<std::uint32_t, 3>> s, g;
    for (std::size_t t = 0; t < src.triangle_count(); ++t)
        s.push_back(canon(src.indices[3 * t], src.indices[3 * t + 1], src.indices[3 * t + 2]));
    for (std::size_t t = 0; t < got.triangle_count(); ++t)
        g.push_back(canon(map[got.indices[3 * t]], map[got.indices[3 * t + 1]], map[got.indices[3 * t + 2]]));
    std::sort(s.begin(), s.end());
    std::sort(g.begin(), g.end());
    EXPECT_TRUE(s == g) << "decoded triangles differ from the source triangles";
}

}  // namespace

TEST(gltf, uncompressed_round_trip_is_exact_with_every_attribute) {
    pelt::scene s;
    s.extras_json = R"({"seed": 7, "recipe": "dog"})";
    s.textures.push_back(checker(16, 8));
    s.textures.push_back(checker(4, 4));
    pelt::material skin;
    skin.name = "skin";
    skin.base_color = {0.8f, 0.6f, 0.5f, 1.0f};
    skin.base_color_texture = 0;
    skin.normal_texture = 1;
    skin.roughness = 0.7f;
    pelt::material fur;
    fur.name = "fur";
    fur.alpha_mode = pelt::material::alpha::mask;
    fur.alpha_cutoff = 0.25f;
    fur.double_sided = true;
    pelt::material glass;
    glass.alpha_mode = pelt::material::alpha::blend;
    s.materials = {skin, fur, glass};
    for (int i = 0; i < 3; ++i) {
        pelt::scene_mesh sm;
        sm.name = i == 0 ? "skin" : i == 1 ? "fur.shell.00" : "bone.skull";
        sm.mesh = sheet(5 + i, 4, true, true);
        sm.material = i;
        sm.hidden = i == 2;
        sm.extras_json = i == 1 ? R"({"layer": 0})" : "";
        if (i == 0) {
            for (std::size_t v = 0; v < sm.mesh.vertex_count(); ++v) {
                sm.tangents.push_back({1, 0, 0, v % 2 ? 1.0f : -1.0f});
                sm.colors.push_back({0.25f, 0.5f, 0.75f, 1.0f});
            }
        }
        s.meshes.push_back(std::move(sm));
    }
    pelt::write_options o;
    o.draco = false;
    const std::string path = tmp_path("exact.glb");
    auto rep = pelt::write_gltf(path.c_str(), s, o);
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    EXPECT_EQ(rep->bytes, read_bytes(path).size());
    auto r = pelt::read_gltf(path.c_str());
    ASSERT_TRUE(r.has_value()) << r.error().message();
    ASSERT_EQ(r->meshes.size(), 3u);
    for (int i = 0; i < 3; ++i) {
        const pelt::scene_mesh& a = s.meshes[i];
        const pelt::scene_mesh& b = r->meshes[i];
        EXPECT_EQ(b.name, a.name);
        EXPECT_EQ(b.hidden, a.hidden);
        EXPECT_EQ(b.material, a.material);
        EXPECT_TRUE(b.mesh.positions == a.mesh.positions);
        EXPECT_TRUE(b.mesh.indices == a.mesh.indices);
        EXPECT_TRUE(b.mesh.uvs == a.mesh.uvs);
        ASSERT_EQ(b.mesh.normals.size(), a.mesh.normals.size());
        for (std::size_t v = 0; v < a.mesh.normals.size(); ++v)
            EXPECT_LT(glm::length(b.mesh.normals[v] - a.mesh.normals[v]), 1e-6f);
        EXPECT_TRUE(b.tangents == a.tangents);
        EXPECT_TRUE(b.colors == a.colors);
    }
    EXPECT_EQ(json::parse(r->meshes[1].extras_json, nullptr, false), json::parse(R"({"layer":0})"));
    EXPECT_TRUE(r->meshes[2].extras_json.empty());  // the hidden flag is pelt's own, not returned as extras
    const json extras = json::parse(r->extras_json, nullptr, false);
    EXPECT_EQ(extras["seed"], 7);
    EXPECT_EQ(extras["recipe"], "dog");
    EXPECT_EQ(extras["pelt_version"], PELT_VERSION_STRING);
    ASSERT_EQ(r->materials.size(), 3u);
    EXPECT_EQ(r->materials[0].name, "skin");
    EXPECT_EQ(r->materials[0].base_color, skin.base_color);
    EXPECT_EQ(r->materials[0].base_color_texture, 0);
    EXPECT_EQ(r->materials[0].normal_texture, 1);
    EXPECT_FLOAT_EQ(r->materials[0].roughness, 0.7f);
    EXPECT_EQ(r->materials[1].alpha_mode, pelt::material::alpha::mask);
    EXPECT_FLOAT_EQ(r->materials[1].alpha_cutoff, 0.25f);
    EXPECT_TRUE(r->materials[1].double_sided);
    EXPECT_EQ(r->materials[2].alpha_mode, pelt::material::alpha::blend);
    ASSERT_EQ(r->textures.size(), 2u);
    EXPECT_EQ(r->textures[0].width, 16u);
    EXPECT_EQ(r->textures[0].height, 8u);
    EXPECT_TRUE(r->textures[0].pixels == s.textures[0].pixels);  // PNG is lossless
    // The hidden node is not in the default scene.
    const json doc = glb_json(read_bytes(path));
    EXPECT_EQ(doc["scenes"][0]["nodes"], json::array({0, 1}));
    EXPECT_EQ(doc["scenes"][1]["nodes"], json::array({2}));
    EXPECT_EQ(doc["nodes"][2]["extras"]["pelt_hidden"], true);
    EXPECT_EQ(doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"][0].dump(), "0.8");
}

TEST(gltf, index_width_follows_the_vertex_count) {
    pelt::write_options o;
    o.draco = false;
    for (int n : {10, 300}) {  // 121 and 90601 vertices
        pelt::mesh m = sheet(n, n, false, false);
        pelt::vector<std::uint8_t> glb;
        auto rep = pelt::write_glb_to_memory(glb, one_mesh_scene(m), o);
        ASSERT_TRUE(rep.has_value()) << rep.error().message();
        const json doc = glb_json(std::vector<std::uint8_t>(glb.begin(), glb.end()));
        const int idx = doc["meshes"][0]["primitives"][0]["indices"];
        EXPECT_EQ(doc["accessors"][idx]["componentType"], m.vertex_count() <= 65535 ? 5123 : 5125);
        auto r = pelt::read_gltf_from_memory(glb.data(), glb.size());
        ASSERT_TRUE(r.has_value()) << r.error().message();
        EXPECT_TRUE(r->meshes[0].mesh.indices == m.indices);
        EXPECT_TRUE(r->meshes[0].mesh.positions == m.positions);
        EXPECT_TRUE(r->meshes[0].mesh.normals.empty());
        EXPECT_TRUE(r->meshes[0].mesh.uvs.empty());
    }
}

struct attribute_set {
    bool normals, uvs, extra;
};

class gltf_draco : public ::testing::TestWithParam<attribute_set> {};

TEST_P(gltf_draco, decodes_to_the_source_within_quantization_error) {
    const attribute_set a = GetParam();
    pelt::scene_mesh sm;
    sm.name = "skin";
    sm.mesh = sheet(40, 30, a.normals, a.uvs);
    if (a.extra)
        for (std::size_t v = 0; v < sm.mesh.vertex_count(); ++v) {
            sm.tangents.push_back({1, 0, 0, 1});
            sm.colors.push_back({0.5f, 0.25f, 1.0f, 1.0f});
        }
    pelt::scene s;
    s.meshes.push_back(sm);
    pelt::write_options o;
    pelt::vector<std::uint8_t> glb;
    auto rep = pelt::write_glb_to_memory(glb, s, o);
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    EXPECT_EQ(rep->triangles, sm.mesh.triangle_count());
    EXPECT_EQ(rep->vertices, sm.mesh.vertex_count());
    auto r = pelt::read_gltf_from_memory(glb.data(), glb.size());
    ASSERT_TRUE(r.has_value()) << r.error().message();
    ASSERT_EQ(r->meshes.size(), 1u);
    const pelt::mesh& got = r->meshes[0].mesh;
    const float tol = 0.5f * quantization_step(sm.mesh, o.position_bits) * 1.01f + 1e-7f;
    expect_same_surface(sm.mesh, got, tol);
    EXPECT_EQ(got.normals.size(), a.normals ? got.vertex_count() : 0u);
    EXPECT_EQ(got.uvs.size(), a.uvs ? got.vertex_count() : 0u);
    EXPECT_EQ(r->meshes[0].tangents.size(), a.extra ? got.vertex_count() : 0u);
    EXPECT_EQ(r->meshes[0].colors.size(), a.extra ? got.vertex_count() : 0u);
    if (a.uvs) {  // uvs follow their vertex: compare with the nearest source vertex's uv
        for (std::size_t i = 0; i < got.vertex_count(); ++i) {
            const glm::vec2 expect((got.positions[i].x + 1.0f) / 2.0f, (got.positions[i].y + 1.0f) / 2.0f);
            EXPECT_NEAR(got.uvs[i].x, expect.x, 2e-3f);
            EXPECT_NEAR(got.uvs[i].y, expect.y, 2e-3f);
        }
    }
    if (a.normals) {
        for (std::size_t i = 0; i < got.vertex_count(); ++i) EXPECT_NEAR(glm::length(got.normals[i]), 1.0f, 1e-2f);
    }

    // The JSON follows KHR_draco_mesh_compression.
    const json doc = glb_json(std::vector<std::uint8_t>(glb.begin(), glb.end()));
    EXPECT_EQ(doc["extensionsUsed"], json::array({"KHR_draco_mesh_compression"}));
    EXPECT_EQ(doc["extensionsRequired"], json::array({"KHR_draco_mesh_compression"}));
    const json& prim = doc["meshes"][0]["primitives"][0];
    const json& ext = prim["extensions"]["KHR_draco_mesh_compression"];
    EXPECT_TRUE(ext.contains("bufferView"));
    EXPECT_EQ(ext["attributes"].size(), prim["attributes"].size());
    for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) {
        const json& acc = doc["accessors"][it.value().get<int>()];
        EXPECT_FALSE(acc.contains("bufferView")) << it.key();
        EXPECT_FALSE(acc.contains("byteOffset")) << it.key();
        EXPECT_EQ(acc["count"], got.vertex_count()) << it.key();
        EXPECT_TRUE(ext["attributes"].contains(it.key()));
    }
    const json& pos = doc["accessors"][prim["attributes"]["POSITION"].get<int>()];
    const pelt::aabb box = pelt::bounds(got);  // decoded bounds, exactly
    for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(pos["min"][k].get<double>(), double(box.min[k]));
        EXPECT_EQ(pos["max"][k].get<double>(), double(box.max[k]));
    }
    EXPECT_EQ(doc["accessors"][prim["indices"].get<int>()]["count"], 3 * sm.mesh.triangle_count());
}

INSTANTIATE_TEST_SUITE_P(attributes, gltf_draco,
                         ::testing::Values(attribute_set{false, false, false}, attribute_set{true, false, false},
                                           attribute_set{false, true, false}, attribute_set{true, true, true}));

TEST(gltf, draco_counts_are_the_decoded_counts_when_vertices_are_unused) {
    pelt::mesh m = sheet(6, 6, true, true);
    // Four unreferenced vertices: Draco drops them.
    for (int i = 0; i < 4; ++i) {
        m.positions.push_back({9.0f + i, 0, 0});
        m.normals.push_back({0, 0, 1});
        m.uvs.push_back({0, 0});
    }
    pelt::vector<std::uint8_t> glb;
    auto rep = pelt::write_glb_to_memory(glb, one_mesh_scene(m), {});
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    EXPECT_EQ(rep->vertices, m.vertex_count() - 4);
    const json doc = glb_json(std::vector<std::uint8_t>(glb.begin(), glb.end()));
    const json& pos = doc["accessors"][doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<int>()];
    EXPECT_EQ(pos["count"], m.vertex_count() - 4);
    EXPECT_LT(pos["max"][0].get<double>(), 2.0);  // bounds of the decoded (used) vertices only
    auto r = pelt::read_gltf_from_memory(glb.data(), glb.size());
    ASSERT_TRUE(r.has_value()) << r.error().message();
    EXPECT_EQ(r->meshes[0].mesh.vertex_count(), m.vertex_count() - 4);
}

TEST(gltf, split_gltf_and_bin_round_trip) {
    pelt::scene s = one_mesh_scene(sheet(8, 8, true, true), "lips");
    for (bool draco : {true, false}) {
        pelt::write_options o;
        o.draco = draco;
        const std::string path = tmp_path(draco ? "split_draco.gltf" : "split_raw.gltf");
        auto rep = pelt::write_gltf(path.c_str(), s, o);
        ASSERT_TRUE(rep.has_value()) << rep.error().message();
        const std::string bin = path.substr(0, path.size() - 5) + ".bin";
        ASSERT_TRUE(exists(bin));
        EXPECT_EQ(rep->bytes, read_bytes(path).size() + read_bytes(bin).size());
        const std::vector<std::uint8_t> text = read_bytes(path);
        const json doc = json::parse(text.begin(), text.end(), nullptr, false);
        ASSERT_FALSE(doc.is_discarded());
        EXPECT_EQ(doc["buffers"][0]["uri"], draco ? "split_draco.bin" : "split_raw.bin");
        auto r = pelt::read_gltf(path.c_str());
        ASSERT_TRUE(r.has_value()) << r.error().message();
        EXPECT_EQ(r->meshes[0].name, "lips");
        EXPECT_EQ(r->meshes[0].mesh.triangle_count(), s.meshes[0].mesh.triangle_count());
        // From memory, the external .bin cannot be reached: a clear error.
        auto m = pelt::read_gltf_from_memory(text.data(), text.size());
        ASSERT_FALSE(m.has_value());
        EXPECT_NE(std::string(m.error().message()).find("external file"), std::string::npos);
    }
}

TEST(gltf, writer_rejects_bad_scenes_and_options_with_clear_messages) {
    pelt::vector<std::uint8_t> glb;
    auto message = [&](const pelt::scene& s, const pelt::write_options& o) {
        auto r = pelt::write_glb_to_memory(glb, s, o);
        return r.has_value() ? std::string("(written)") : std::string(r.error().message());
    };
    pelt::scene empty;
    EXPECT_NE(message(empty, {}).find("no meshes"), std::string::npos);
    const pelt::scene good = one_mesh_scene(sheet(3, 3, true, true));
    pelt::write_options o;
    o.encode_speed = 10;
    EXPECT_NE(message(good, o).find("speed 10"), std::string::npos);
    o = {};
    o.position_bits = 0;
    EXPECT_NE(message(good, o).find("position_bits"), std::string::npos);
    pelt::scene nan = good;
    nan.meshes[0].mesh.positions[3].x = std::nanf("");
    EXPECT_NE(message(nan, {}).find("vertex 3"), std::string::npos);
    pelt::scene range = good;
    range.meshes[0].mesh.indices[5] = 1000;
    EXPECT_NE(message(range, {}).find("refers to vertex 1000"), std::string::npos);
    pelt::scene mat = good;
    mat.meshes[0].material = 2;
    EXPECT_NE(message(mat, {}).find("material 2"), std::string::npos);
    pelt::scene tex = one_mesh_scene(sheet(3, 3, true, false));
    pelt::material textured;
    textured.base_color_texture = 0;
    tex.materials.push_back(textured);
    tex.textures.push_back(checker(4, 4));
    tex.meshes[0].material = 0;
    EXPECT_NE(message(tex, {}).find("no uvs"), std::string::npos);
    tex.textures[0].pixels.pop_back();
    EXPECT_NE(message(tex, {}).find("bytes"), std::string::npos);
    pelt::scene utf = good;
    utf.meshes[0].name = "bad\xff";
    EXPECT_NE(message(utf, {}).find("UTF-8"), std::string::npos);
    pelt::scene extras = good;
    extras.extras_json = "[1, 2]";
    EXPECT_NE(message(extras, {}).find("JSON object"), std::string::npos);
    extras.extras_json = "{oops";
    EXPECT_NE(message(extras, {}).find("not valid JSON"), std::string::npos);
    pelt::scene tangents = one_mesh_scene(sheet(3, 3, false, true));
    tangents.meshes[0].tangents.assign(tangents.meshes[0].mesh.vertex_count(), glm::vec4(1, 0, 0, 1));
    EXPECT_NE(message(tangents, {}).find("no normals"), std::string::npos);
}

TEST(gltf, zero_normals_are_repaired_and_counted) {
    pelt::mesh m = sheet(3, 3, true, false);
    m.normals[0] = glm::vec3(0.0f);
    pelt::vector<std::uint8_t> glb;
    pelt::write_options o;
    o.draco = false;
    auto rep = pelt::write_glb_to_memory(glb, one_mesh_scene(m), o);
    ASSERT_TRUE(rep.has_value());
    EXPECT_EQ(rep->repaired_normals, 1u);
}

TEST(gltf, failed_writes_leave_no_partial_file_and_keep_the_old_one) {
    const pelt::scene s = one_mesh_scene(sheet(20, 20, true, true));
    // A directory that does not exist.
    auto r = pelt::write_gltf("/nonexistent-dir/pelt.glb", s);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code(), pelt::errc::io_error);
    EXPECT_NE(std::string(r.error().message()).find("/nonexistent-dir/pelt.glb"), std::string::npos);

    // An existing file stays intact when the scene is rejected.
    const std::string path = tmp_path("keep.glb");
    const std::vector<std::uint8_t> old = {'o', 'l', 'd', '\n'};
    write_bytes(path, old);
    pelt::scene bad = s;
    bad.meshes[0].mesh.indices.pop_back();
    EXPECT_FALSE(pelt::write_gltf(path.c_str(), bad).has_value());
    EXPECT_TRUE(read_bytes(path) == old);

    // The target is a directory: rename fails, the temporary is removed.
    const std::string dir_target = tmp_path("a_directory.glb");
    ::mkdir(dir_target.c_str(), 0755);
    EXPECT_FALSE(pelt::write_gltf(dir_target.c_str(), s).has_value());
    EXPECT_EQ(temp_files_in(tmp_dir()), 0);

    // Disk full, simulated with a file size limit in a child process: the
    // write fails part-way, the old file is intact, nothing is left behind.
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit lim = {4096, 4096};
        setrlimit(RLIMIT_FSIZE, &lim);
        pelt::write_options raw;
        raw.draco = false;  // large enough to pass the limit
        auto w = pelt::write_gltf(path.c_str(), s, raw);
        _exit(w.has_value() ? 1 : (std::strstr(w.error().message(), "File too large") ? 0 : 2));
    }
    int st = 0;
    waitpid(pid, &st, 0);
    EXPECT_TRUE(WIFEXITED(st));
    EXPECT_EQ(WEXITSTATUS(st), 0);
    EXPECT_TRUE(read_bytes(path) == old);
    EXPECT_EQ(temp_files_in(tmp_dir()), 0);

    // A read-only directory (root ignores permissions: skip that part then).
    const std::string ro = tmp_path("readonly");
    ::mkdir(ro.c_str(), 0555);
    ::chmod(ro.c_str(), 0555);
    if (geteuid() != 0) {
        auto w = pelt::write_gltf((ro + "/x.glb").c_str(), s);
        EXPECT_FALSE(w.has_value());
        EXPECT_FALSE(exists(ro + "/x.glb"));
    }
    // A read-only file system.
    auto proc = pelt::write_gltf("/proc/pelt-test.glb", s);
    EXPECT_FALSE(proc.has_value());

    // Success replaces the old file completely.
    auto ok = pelt::write_gltf(path.c_str(), s);
    ASSERT_TRUE(ok.has_value()) << ok.error().message();
    EXPECT_EQ(read_bytes(path).size(), ok->bytes);
    EXPECT_EQ(temp_files_in(tmp_dir()), 0);
}

TEST(gltf, write_png_is_atomic_and_valid) {
    const std::string path = tmp_path("t.png");
    ASSERT_TRUE(pelt::write_png(path.c_str(), checker(33, 17)).ok());
    const std::vector<std::uint8_t> png = read_bytes(path);
    ASSERT_GT(png.size(), 33u);
    EXPECT_EQ(std::memcmp(png.data(), "\x89PNG\r\n\x1a\n", 8), 0);
    EXPECT_EQ(png[16 + 3], 33);  // IHDR width, big endian
    EXPECT_EQ(png[20 + 3], 17);
    pelt::image_rgba8 empty;
    EXPECT_FALSE(pelt::write_png(path.c_str(), empty).ok());
    EXPECT_EQ(read_bytes(path), png);
    EXPECT_FALSE(pelt::write_png("/nonexistent-dir/x.png", checker(2, 2)).ok());
}

namespace {
// A minimal glTF with one triangle in an embedded data: URI buffer.
std::string triangle_gltf(const std::string& nodes_json, const std::string& scenes_json) {
    // 3 float3 positions + 3 ushort indices (+2 padding) = 44 bytes
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const std::uint16_t idx[4] = {0, 1, 2, 0};
    std::string raw(reinterpret_cast<const char*>(p), 36);
    raw.append(reinterpret_cast<const char*>(idx), 8);
    static const char* b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string enc;
    for (std::size_t i = 0; i < raw.size(); i += 3) {
        std::uint32_t v = std::uint8_t(raw[i]) << 16;
        if (i + 1 < raw.size()) v |= std::uint8_t(raw[i + 1]) << 8;
        if (i + 2 < raw.size()) v |= std::uint8_t(raw[i + 2]);
        enc += b64[(v >> 18) & 63];
        enc += b64[(v >> 12) & 63];
        enc += i + 1 < raw.size() ? b64[(v >> 6) & 63] : '=';
        enc += i + 2 < raw.size() ? b64[v & 63] : '=';
    }
    return R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":44,"uri":"data:application/octet-stream;base64,)" + enc +
           R"("}],"bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],
      "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
                   {"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}],
      "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
      "nodes":)" + nodes_json + R"(,"scenes":)" + scenes_json + R"(,"scene":0})";
}
pelt::result<pelt::scene> read_text(const std::string& text, const pelt::read_options& o = {}) {
    return pelt::read_gltf_from_memory(text.data(), text.size(), o);
}
}  // namespace

TEST(gltf, reader_bakes_node_transforms_and_names) {
    const std::string text = triangle_gltf(
        R"([{"name":"parent","translation":[10,0,0],"children":[1]},
            {"name":"bone.skull","mesh":0,"scale":[2,2,2],"rotation":[0,0,0.7071068,0.7071068]},
            {"name":"mirror","mesh":0,"matrix":[-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}])",
        R"([{"nodes":[0]},{"nodes":[2]}])");
    auto r = read_text(text);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    ASSERT_EQ(r->meshes.size(), 2u);
    const pelt::mesh& a = r->meshes[0].mesh;
    EXPECT_EQ(r->meshes[0].name, "bone.skull");
    EXPECT_FALSE(r->meshes[0].hidden);
    // (1,0,0) scaled by 2, turned 90 degrees about z, moved by 10 in x -> (10,2,0)
    EXPECT_NEAR(a.positions[1].x, 10.0f, 1e-5f);
    EXPECT_NEAR(a.positions[1].y, 2.0f, 1e-5f);
    EXPECT_EQ(r->meshes[1].name, "mirror");
    EXPECT_TRUE(r->meshes[1].hidden);  // only in scene 1
    EXPECT_EQ(r->meshes[1].mesh.positions[1], glm::vec3(-1, 0, 0));
    // A mirroring transform flips the winding so the surface still faces out.
    EXPECT_EQ(r->meshes[1].mesh.indices[1], 2u);
    pelt::read_options keep;
    keep.apply_transforms = false;
    auto raw = read_text(text, keep);
    ASSERT_TRUE(raw.has_value());
    EXPECT_EQ(raw->meshes[0].mesh.positions[1], glm::vec3(1, 0, 0));
}

TEST(gltf, reader_rejects_malformed_structures) {
    auto err = [](const std::string& text) {
        auto r = read_text(text);
        return r.has_value() ? std::string("(read)") : std::string(r.error().message());
    };
    EXPECT_NE(err(triangle_gltf(R"([{"mesh":0,"children":[1]},{"children":[0]}])", R"([{"nodes":[0]}])")).find("cycle"),
              std::string::npos);
    EXPECT_NE(err(triangle_gltf(R"([{"mesh":0,"children":[1]},{"children":[2]},{"children":[1]}])", R"([{"nodes":[0]}])"))
                  .find("parent"),
              std::string::npos);
    EXPECT_NE(err(triangle_gltf(R"([{"mesh":0,"children":[0]}])", R"([{"nodes":[0]}])")).find("own child"),
              std::string::npos);
    EXPECT_NE(err(triangle_gltf(R"([{"mesh":3}])", R"([{"nodes":[0]}])")).find("nodes[0].mesh is 3"), std::string::npos);
    EXPECT_NE(err(triangle_gltf(R"([{"mesh":-1}])", R"([{"nodes":[0]}])")).find("non-negative integer"), std::string::npos);
    EXPECT_NE(err(triangle_gltf(R"([{"mesh":0}])", R"([{"nodes":[7]}])")).find("invalid node"), std::string::npos);
    std::string deep = "{\"asset\":{\"version\":\"2.0\"},\"extras\":" + std::string(5000, '[') + std::string(5000, ']') + "}";
    EXPECT_NE(err(deep).find("deeper"), std::string::npos);
    EXPECT_NE(err("{\"asset\":{\"version\":\"2.0\"}").find("malformed"), std::string::npos);
    EXPECT_NE(err("{\"asset\":{\"version\":\"2.0\", \"x\": \"\xff\"}}").find("malformed"), std::string::npos);
    EXPECT_NE(err("{\"asset\":{\"version\":\"1.0\"}}").find("not supported"), std::string::npos);
    EXPECT_NE(err("{}").find("asset"), std::string::npos);
    EXPECT_NE(err("[]").find("not an object"), std::string::npos);
    EXPECT_NE(err("").find("empty"), std::string::npos);
    std::string zero = triangle_gltf(R"([{"mesh":0}])", R"([{"nodes":[0]}])");
    zero.replace(zero.find("\"byteLength\":44"), 15, "\"byteLength\":0");
    EXPECT_NE(err(zero).find("byteLength is 0"), std::string::npos);
    std::string view = triangle_gltf(R"([{"mesh":0}])", R"([{"nodes":[0]}])");
    view.replace(view.find("\"byteOffset\":36,\"byteLength\":6"), 30, "\"byteOffset\":40,\"byteLength\":6");
    EXPECT_NE(err(view).find("outside buffer"), std::string::npos);
    std::string count = triangle_gltf(R"([{"mesh":0}])", R"([{"nodes":[0]}])");
    count.replace(count.find("\"count\":3,\"type\":\"VEC3\""), 9, "\"count\":4");
    EXPECT_NE(err(count).find("needs"), std::string::npos);
    std::string uri = triangle_gltf(R"([{"mesh":0}])", R"([{"nodes":[0]}])");
    uri.replace(uri.find("data:application"), 16, "../../etc/passwd");
    EXPECT_FALSE(read_text(uri).has_value());
    std::string req = triangle_gltf(R"([{"mesh":0}])", R"([{"nodes":[0]}])");
    req.insert(1, "\"extensionsRequired\":[\"EXT_meshopt_compression\"],");
    EXPECT_NE(err(req).find("EXT_meshopt_compression"), std::string::npos);
    EXPECT_TRUE(read_text(triangle_gltf(R"([{"mesh":0}])", R"([{"nodes":[0]}])")).has_value());
}

TEST(gltf, truncated_glbs_are_rejected) {
    pelt::vector<std::uint8_t> glb;
    ASSERT_TRUE(pelt::write_glb_to_memory(glb, one_mesh_scene(sheet(6, 6, true, true)), {}).has_value());
    for (std::size_t n = 0; n < glb.size(); n += (n < 64 ? 1 : 7)) {
        auto r = pelt::read_gltf_from_memory(glb.data(), n);
        EXPECT_FALSE(r.has_value()) << "prefix of " << n << " bytes was read";
        if (!r.has_value()) {
            EXPECT_GT(std::strlen(r.error().message()), 10u);
        }
    }
    EXPECT_TRUE(pelt::read_gltf_from_memory(glb.data(), glb.size()).has_value());
}

TEST(gltf, corrupted_draco_bytes_give_an_error_or_a_valid_mesh) {
    pelt::vector<std::uint8_t> glb;
    ASSERT_TRUE(pelt::write_glb_to_memory(glb, one_mesh_scene(sheet(12, 12, true, true)), {}).has_value());
    const json doc = glb_json(std::vector<std::uint8_t>(glb.begin(), glb.end()));
    std::uint32_t json_len = 0;
    std::memcpy(&json_len, glb.data() + 12, 4);
    const std::size_t bin = 20 + json_len + 8;
    const std::size_t off = bin + doc["bufferViews"][0].value("byteOffset", 0u);
    const std::size_t len = doc["bufferViews"][0]["byteLength"];
    std::uint64_t rng = 12345;
    int errors = 0, decoded = 0;
    for (int trial = 0; trial < 300; ++trial) {
        std::vector<std::uint8_t> bad(glb.begin(), glb.end());
        const int flips = 1 + trial % 4;
        for (int f = 0; f < flips; ++f) {
            rng = rng * 6364136223846793005ull + 1442695040888963407ull;
            const std::size_t at = off + (trial < 40 ? std::size_t(trial) % len : (rng >> 33) % len);
            bad[at] ^= std::uint8_t(1u + (rng >> 56) % 255);
        }
        auto r = pelt::read_gltf_from_memory(bad.data(), bad.size());
        if (r.has_value()) {
            ++decoded;
            for (const auto& m : r->meshes) EXPECT_TRUE(pelt::validate(pelt::view_of(m.mesh)).ok());
        } else {
            ++errors;
            EXPECT_GT(std::strlen(r.error().message()), 10u);
        }
    }
    EXPECT_GT(errors, 0);
    (void)decoded;
}

namespace {
std::vector<std::string> files_under(const std::string& dir) {
    std::vector<std::string> out;
    DIR* d = opendir(dir.c_str());
    if (!d) return out;
    while (dirent* e = readdir(d)) {
        const std::string n = e->d_name;
        if (n == "." || n == "..") continue;
        const std::string p = dir + "/" + n;
        struct stat st;
        if (::stat(p.c_str(), &st) != 0) continue;
        if (S_ISDIR(st.st_mode)) {
            for (const std::string& s : files_under(p)) out.push_back(s);
        } else {
            out.push_back(p);
        }
    }
    closedir(d);
    std::sort(out.begin(), out.end());
    return out;
}
bool is_gltf(const std::string& p) {
    return (p.size() > 5 && p.compare(p.size() - 5, 5, ".gltf") == 0) || (p.size() > 4 && p.compare(p.size() - 4, 4, ".glb") == 0);
}
}  // namespace

TEST(gltf, assimp_malformed_files_give_clear_errors) {
    const std::string root = "/usr/share/assimp/models";
    std::vector<std::string> files = files_under(root + "/invalid");
    for (const std::string& f : files_under(root + "/glTF2/wrongTypes")) files.push_back(f);
    if (files.empty()) GTEST_SKIP() << "assimp-testmodels is not installed";
    int wrong_types = 0;
    for (const std::string& f : files) {
        auto r = pelt::read_gltf(f.c_str());
        // Nothing under invalid/ is glTF, and every wrongTypes file has a
        // member of the wrong JSON type: all must be refused, with a reason.
        ASSERT_FALSE(r.has_value()) << f << " was read";
        EXPECT_GT(std::strlen(r.error().message()), 20u) << f;
        if (f.find("wrongTypes") != std::string::npos && is_gltf(f)) {
            ++wrong_types;
            EXPECT_EQ(r.error().code(), pelt::errc::parse_error) << f << ": " << r.error().message();
        }
    }
    EXPECT_EQ(wrong_types, 6);
    // Broken samples elsewhere in the tree: refused or read, never a crash.
    for (const char* name : {"IndexOutOfRange/IndexOutOfRange.gltf", "IndexOutOfRange/AllIndicesOutOfRange.gltf",
                             "MissingBin/BoxTextured.gltf", "RecursiveNodes/RecursiveNodes.gltf",
                             "SchemaFailures/sceneWrongType.gltf", "BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb",
                             "IncorrectVertexArrays/Cube.gltf"}) {
        const std::string f = root + "/glTF2/" + name;
        auto r = pelt::read_gltf(f.c_str());
        if (std::strstr(name, "OutOfRange") || std::strstr(name, "Missing") || std::strstr(name, "Recursive") ||
            std::strstr(name, "Infinites")) {
            EXPECT_FALSE(r.has_value()) << f;
        }
        if (!r.has_value()) {
            EXPECT_GT(std::strlen(r.error().message()), 20u) << f;
        }
    }
}

TEST(gltf, assimp_valid_samples_read_including_draco) {
    const std::string root = "/usr/share/assimp/models/glTF2";
    std::vector<std::string> files;
    for (const std::string& f : files_under(root))
        if (is_gltf(f)) files.push_back(f);
    if (files.empty()) GTEST_SKIP() << "assimp-testmodels is not installed";
    int read = 0;
    for (const std::string& f : files) {
        auto r = pelt::read_gltf(f.c_str());
        if (r.has_value()) {
            ++read;
            for (const auto& m : r->meshes) EXPECT_TRUE(pelt::validate(pelt::view_of(m.mesh)).ok()) << f;
        }
    }
    EXPECT_GT(read, 10);
    auto engine = pelt::read_gltf((root + "/draco/2CylinderEngine.gltf").c_str());
    ASSERT_TRUE(engine.has_value()) << engine.error().message();
    std::size_t triangles = 0;
    for (const auto& m : engine->meshes) triangles += m.mesh.triangle_count();
    EXPECT_GT(engine->meshes.size(), 20u);
    EXPECT_GT(triangles, 50000u);
}

TEST(gltf, real_cgal_meshes_round_trip_through_draco) {
    int found = 0;
    for (const char* name : {"bunny00.off", "femur.off", "bones.off", "ChineseDragon-10kv.off"}) {
        const std::string path = std::string(PELT_TEST_DATA_DIR) + "/data/meshes/" + name;
        auto src = pelt::read_off(path.c_str());
        if (!src.has_value()) continue;
        ++found;
        pelt::scene s = one_mesh_scene(*src, name);
        pelt::vector<std::uint8_t> glb;
        auto rep = pelt::write_glb_to_memory(glb, s, {});
        ASSERT_TRUE(rep.has_value()) << name << ": " << rep.error().message();
        auto r = pelt::read_gltf_from_memory(glb.data(), glb.size());
        ASSERT_TRUE(r.has_value()) << name << ": " << r.error().message();
        const pelt::mesh& got = r->meshes[0].mesh;
        EXPECT_EQ(got.triangle_count(), src->triangle_count()) << name;
        const float tol = 0.5f * quantization_step(*src, 14) * 1.01f + 1e-7f;
        const pelt::aabb a = pelt::bounds(*src), b = pelt::bounds(got);
        for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(a.min[k], b.min[k], tol) << name;
            EXPECT_NEAR(a.max[k], b.max[k], tol) << name;
        }
        // Compact meshes without unused/duplicate vertices map one to one.
        auto topo = pelt::analyze_topology(pelt::view_of(*src));
        if (topo.has_value() && topo->manifold() && topo->unreferenced_vertices == 0)
            expect_same_surface(*src, got, tol);
        const std::size_t raw = src->vertex_count() * 12 + src->triangle_count() * 12;
        EXPECT_LT(rep->bytes, raw / 2) << name << ": Draco should halve raw positions + indices";
    }
    if (!found) GTEST_SKIP() << "libcgal-demo meshes are not unpacked";
}
