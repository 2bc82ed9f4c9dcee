// Morph targets in pelt's glTF writer and reader: sparse accessors, target
// names, Draco's decoded vertex order, and the reader's checks.
#include "pelt/io/gltf.hpp"

#include "io/gltf_test_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace {

using gltf_test::sheet;
using json = nlohmann::json;

struct glb_parts {
    json doc;
    std::vector<std::uint8_t> bin;
};

glb_parts split(const pelt::vector<std::uint8_t>& glb) {
    glb_parts g;
    std::uint32_t jlen = 0, blen = 0;
    std::memcpy(&jlen, glb.data() + 12, 4);
    g.doc = json::parse(glb.begin() + 20, glb.begin() + 20 + jlen, nullptr, false);
    const std::size_t b = 20 + jlen;
    std::memcpy(&blen, glb.data() + b, 4);
    g.bin.assign(glb.begin() + long(b + 8), glb.begin() + long(b + 8 + blen));
    return g;
}

std::vector<std::uint8_t> join(const glb_parts& g) {
    std::string text = g.doc.dump();
    while (text.size() % 4) text.push_back(' ');
    std::vector<std::uint8_t> bin = g.bin;
    while (bin.size() % 4) bin.push_back(0);
    std::vector<std::uint8_t> out(12);
    auto put = [&](std::uint32_t v) {
        std::uint8_t b[4];
        std::memcpy(b, &v, 4);
        out.insert(out.end(), b, b + 4);
    };
    put(std::uint32_t(text.size()));
    put(0x4E4F534Au);
    out.insert(out.end(), text.begin(), text.end());
    put(std::uint32_t(bin.size()));
    put(0x004E4942u);
    out.insert(out.end(), bin.begin(), bin.end());
    const std::uint32_t magic = 0x46546C67u, version = 2, total = std::uint32_t(out.size());
    std::memcpy(out.data(), &magic, 4);
    std::memcpy(out.data() + 4, &version, 4);
    std::memcpy(out.data() + 8, &total, 4);
    return out;
}

// A sheet with two targets: "AU1" lifts the right third, "AU2" pushes a disc in;
// normal deltas on the moved vertices of AU1 only (zero elsewhere).
pelt::scene morph_scene(std::size_t* moved1 = nullptr, std::size_t* moved2 = nullptr) {
    pelt::scene s;
    pelt::scene_mesh sm;
    sm.name = "skin";
    sm.mesh = sheet(30, 20, true, true);
    const std::size_t n = sm.mesh.vertex_count();
    pelt::morph_target a, b;
    a.name = "AU1";
    b.name = "AU2";
    a.positions.assign(n, glm::vec3(0.0f));
    a.normals.assign(n, glm::vec3(0.0f));
    b.positions.assign(n, glm::vec3(0.0f));
    b.normals.assign(n, glm::vec3(0.0f));
    std::size_t m1 = 0, m2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec3 p = sm.mesh.positions[i];
        if (p.x > 0.35f) {
            a.positions[i] = glm::vec3(0.0f, 0.01f * float(i % 7), 0.05f * (p.x - 0.35f));
            a.normals[i] = glm::vec3(-0.1f, 0.0f, 0.0f);
            ++m1;
        }
        const float r = glm::length(glm::vec2(p.x + 0.4f, p.y - 0.2f));
        if (r < 0.3f) {
            b.positions[i] = glm::vec3(0.0f, 0.0f, -0.02f * (0.3f - r));
            ++m2;
        }
    }
    sm.targets.push_back(a);
    sm.targets.push_back(b);
    s.meshes.push_back(sm);
    if (moved1) *moved1 = m1;
    if (moved2) *moved2 = m2;
    return s;
}

// The writer refuses `s` with a message containing `fragment`.
void expect_write_error(const pelt::scene& s, const char* fragment) {
    pelt::vector<std::uint8_t> glb;
    auto rep = pelt::write_glb_to_memory(glb, s, {});
    ASSERT_FALSE(rep.has_value()) << fragment;
    EXPECT_NE(std::string(rep.error().message()).find(fragment), std::string::npos) << rep.error().message();
}

void expect_targets_equal(const pelt::scene_mesh& src, const pelt::scene_mesh& got) {
    ASSERT_EQ(got.targets.size(), src.targets.size());
    for (std::size_t k = 0; k < src.targets.size(); ++k) {
        EXPECT_EQ(got.targets[k].name, src.targets[k].name);
        ASSERT_EQ(got.targets[k].positions.size(), src.targets[k].positions.size());
        ASSERT_EQ(got.targets[k].normals.size(), src.targets[k].normals.size());
        for (std::size_t i = 0; i < src.targets[k].positions.size(); ++i) {
            ASSERT_EQ(got.targets[k].positions[i], src.targets[k].positions[i]) << "target " << k << " vertex " << i;
            ASSERT_EQ(got.targets[k].normals[i], src.targets[k].normals[i]) << "target " << k << " vertex " << i;
        }
    }
}

TEST(gltf_morph, targets_round_trip_as_sparse_accessors_raw_and_draco) {
    std::size_t moved1 = 0, moved2 = 0;
    const pelt::scene s = morph_scene(&moved1, &moved2);
    ASSERT_GT(moved1, 10u);
    ASSERT_GT(moved2, 3u);
    for (bool draco : {false, true}) {
        SCOPED_TRACE(draco ? "draco" : "raw");
        pelt::write_options o;
        o.draco = draco;
        pelt::vector<std::uint8_t> glb;
        auto rep = pelt::write_glb_to_memory(glb, s, o);
        ASSERT_TRUE(rep.has_value()) << rep.error().message();
        // indices (2 bytes) + 3 floats per moved vertex, POSITION and NORMAL of AU1, POSITION of AU2
        EXPECT_EQ(rep->morph_bytes, 14 * moved1 + 14 * moved1 + 14 * moved2);
        const glb_parts g = split(glb);
        const json& mesh = g.doc["meshes"][0];
        EXPECT_EQ(mesh["extras"]["targetNames"], json::array({"AU1", "AU2"}));
        EXPECT_EQ(mesh["weights"], json::array({0.0, 0.0}));
        const json& targets = mesh["primitives"][0]["targets"];
        ASSERT_EQ(targets.size(), 2u);
        const json& a = g.doc["accessors"][targets[0]["POSITION"].get<int>()];
        EXPECT_FALSE(a.contains("bufferView"));
        EXPECT_EQ(a["count"], s.meshes[0].mesh.vertex_count());
        EXPECT_EQ(a["sparse"]["count"], moved1);
        EXPECT_EQ(a["min"][0].get<double>(), 0.0);  // the implicit zeros count
        EXPECT_GT(a["max"][2].get<double>(), 0.0);
        EXPECT_EQ(g.doc["accessors"][targets[1]["POSITION"].get<int>()]["sparse"]["count"], moved2);
        // AU2 has zero normal deltas everywhere: an accessor of zeros without data.
        const json& zn = g.doc["accessors"][targets[1]["NORMAL"].get<int>()];
        EXPECT_FALSE(zn.contains("sparse"));
        EXPECT_FALSE(zn.contains("bufferView"));

        auto r = pelt::read_gltf_from_memory(glb.data(), glb.size());
        ASSERT_TRUE(r.has_value()) << r.error().message();
        ASSERT_EQ(r->meshes.size(), 1u);
        expect_targets_equal(s.meshes[0], r->meshes[0]);
        // The decoded vertex order is the targets' order: vertex i is source vertex i.
        const pelt::mesh& src = s.meshes[0].mesh;
        const pelt::mesh& got = r->meshes[0].mesh;
        ASSERT_EQ(got.vertex_count(), src.vertex_count());
        for (std::size_t i = 0; i < src.vertex_count(); ++i) {
            ASSERT_LT(glm::length(got.positions[i] - src.positions[i]), 1e-3f) << "vertex " << i;
            ASSERT_LT(glm::length(got.uvs[i] - src.uvs[i]), 2e-3f) << "vertex " << i;
        }
        if (draco) {
            // Sequential encoding keeps the order but the mesh is still Draco-compressed.
            EXPECT_TRUE(mesh["primitives"][0]["extensions"].contains("KHR_draco_mesh_compression"));
        }
    }
}

TEST(gltf_morph, equal_target_attributes_share_one_accessor) {
    // A second mesh with the skin's topology and the skin's targets (a fur
    // shell), except that AU2's positions differ by one vertex.
    pelt::scene s = morph_scene();
    pelt::scene_mesh shell = s.meshes[0];
    shell.name = "fur.shell.00";
    for (glm::vec3& p : shell.mesh.positions) p.z += 0.01f;
    std::size_t changed = 0;
    while (shell.targets[1].positions[changed] != glm::vec3(0.0f)) ++changed;
    shell.targets[1].positions[changed] = glm::vec3(0.0f, 0.0f, 0.001f);
    s.meshes.push_back(shell);
    for (bool draco : {false, true}) {
        SCOPED_TRACE(draco ? "draco" : "raw");
        pelt::write_options o;
        o.draco = draco;
        pelt::vector<std::uint8_t> glb;
        auto rep = pelt::write_glb_to_memory(glb, s, o);
        ASSERT_TRUE(rep.has_value()) << rep.error().message();
        const glb_parts g = split(glb);
        const json& t0 = g.doc["meshes"][0]["primitives"][0]["targets"];
        const json& t1 = g.doc["meshes"][1]["primitives"][0]["targets"];
        EXPECT_EQ(t0[0]["POSITION"], t1[0]["POSITION"]);
        EXPECT_EQ(t0[0]["NORMAL"], t1[0]["NORMAL"]);
        EXPECT_EQ(t0[1]["NORMAL"], t1[1]["NORMAL"]);
        EXPECT_NE(t0[1]["POSITION"], t1[1]["POSITION"]) << "one delta differs: its own accessor";
        auto r = pelt::read_gltf_from_memory(glb.data(), glb.size());
        ASSERT_TRUE(r.has_value()) << r.error().message();
        ASSERT_EQ(r->meshes.size(), 2u);
        expect_targets_equal(s.meshes[0], r->meshes[0]);
        expect_targets_equal(s.meshes[1], r->meshes[1]);
    }
}

TEST(gltf_morph, meshes_without_targets_keep_edgebreaker_and_write_no_target_json) {
    pelt::scene s = morph_scene();
    s.meshes[0].targets.clear();
    pelt::vector<std::uint8_t> glb;
    auto rep = pelt::write_glb_to_memory(glb, s, {});
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    EXPECT_EQ(rep->morph_bytes, 0u);
    const glb_parts g = split(glb);
    EXPECT_FALSE(g.doc["meshes"][0].contains("weights"));
    EXPECT_FALSE(g.doc["meshes"][0]["primitives"][0].contains("targets"));
    // Edgebreaker reorders: some decoded vertex is not the source vertex of the same index.
    auto r = pelt::read_gltf_from_memory(glb.data(), glb.size());
    ASSERT_TRUE(r.has_value()) << r.error().message();
    std::size_t moved = 0;
    for (std::size_t i = 0; i < s.meshes[0].mesh.vertex_count(); ++i)
        moved += glm::length(r->meshes[0].mesh.positions[i] - s.meshes[0].mesh.positions[i]) > 1e-3f;
    EXPECT_GT(moved, 0u) << "without targets the writer is expected to use Edgebreaker, which reorders vertices";
}

TEST(gltf_morph, writer_rejects_bad_targets_with_clear_messages) {
    pelt::scene s = morph_scene();
    s.meshes[0].targets[1].positions.pop_back();
    expect_write_error(s, "position deltas for");
    s = morph_scene();
    s.meshes[0].targets[0].positions[5].y = std::numeric_limits<float>::quiet_NaN();
    expect_write_error(s, "is not finite");
    s = morph_scene();
    s.meshes[0].targets[1].normals[3].x = std::numeric_limits<float>::infinity();
    expect_write_error(s, "is not finite");
    s = morph_scene();
    s.meshes[0].targets[1].normals.clear();
    expect_write_error(s, "the same for all targets");
    s = morph_scene();
    s.meshes[0].mesh.normals.clear();
    expect_write_error(s, "the mesh has no normals");
    // Sequential Draco keeps even an unused vertex (Edgebreaker would drop it), so the targets still line up.
    s = morph_scene();
    pelt::scene_mesh& m = s.meshes[0];
    m.mesh.positions.push_back({5, 5, 5});
    m.mesh.normals.push_back({0, 0, 1});
    m.mesh.uvs.push_back({0, 0});
    for (pelt::morph_target& t : m.targets) {
        t.positions.push_back(glm::vec3(0.0f));
        t.normals.push_back(glm::vec3(0.0f));
    }
    m.targets[0].positions.back() = glm::vec3(0.5f, 0.0f, 0.0f);
    pelt::vector<std::uint8_t> glb;
    auto rep = pelt::write_glb_to_memory(glb, s, {});
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    auto r = pelt::read_gltf_from_memory(glb.data(), glb.size());
    ASSERT_TRUE(r.has_value()) << r.error().message();
    ASSERT_EQ(r->meshes[0].mesh.vertex_count(), m.mesh.vertex_count());
    EXPECT_LT(glm::length(r->meshes[0].mesh.positions.back() - glm::vec3(5, 5, 5)), 1e-3f);
    expect_targets_equal(m, r->meshes[0]);
}

TEST(gltf_morph, reader_rejects_wrong_counts_and_non_finite_deltas) {
    pelt::write_options o;
    o.draco = false;
    pelt::vector<std::uint8_t> glb;
    auto rep = pelt::write_glb_to_memory(glb, morph_scene(), o);
    ASSERT_TRUE(rep.has_value()) << rep.error().message();
    const glb_parts good = split(glb);
    auto expect_error = [](const std::vector<std::uint8_t>& bytes, const char* fragment) {
        auto r = pelt::read_gltf_from_memory(bytes.data(), bytes.size());
        ASSERT_FALSE(r.has_value()) << fragment;
        EXPECT_NE(std::string(r.error().message()).find(fragment), std::string::npos) << r.error().message();
    };
    const int pos0 = good.doc["meshes"][0]["primitives"][0]["targets"][0]["POSITION"].get<int>();

    glb_parts g = good;  // a target with the wrong number of deltas
    g.doc["accessors"][pos0]["count"] = g.doc["accessors"][pos0]["count"].get<int>() - 1;
    expect_error(join(g), "deltas, the primitive has");

    g = good;  // a NaN among the sparse values
    {
        const int vv = g.doc["accessors"][pos0]["sparse"]["values"]["bufferView"].get<int>();
        const std::size_t off = g.doc["bufferViews"][vv]["byteOffset"].get<std::size_t>();
        const float nan = std::numeric_limits<float>::quiet_NaN();
        std::memcpy(g.bin.data() + off + 4, &nan, 4);
    }
    expect_error(join(g), "is not finite");

    g = good;  // sparse indices that do not increase
    {
        const int iv = g.doc["accessors"][pos0]["sparse"]["indices"]["bufferView"].get<int>();
        const std::size_t off = g.doc["bufferViews"][iv]["byteOffset"].get<std::size_t>();
        std::uint16_t first;
        std::memcpy(&first, g.bin.data() + off, 2);
        std::memcpy(g.bin.data() + off + 2, &first, 2);
    }
    expect_error(join(g), "indices must increase");

    g = good;  // more names than targets
    g.doc["meshes"][0]["extras"]["targetNames"].push_back("AU4");
    expect_error(join(g), "weights and");
    g = good;
    g.doc["meshes"][0]["extras"]["targetNames"].push_back("AU4");
    g.doc["meshes"][0]["weights"].push_back(0.0);
    expect_error(join(g), "morph targets but its weights / targetNames count");

    g = good;  // the unchanged file reads
    const std::vector<std::uint8_t> same = join(g);
    auto r = pelt::read_gltf_from_memory(same.data(), same.size());
    ASSERT_TRUE(r.has_value()) << r.error().message();
    EXPECT_EQ(r->meshes[0].targets.size(), 2u);
}

}  // namespace

namespace {

// morph_scene() plus a second mesh ("lips") with the same two targets, and two
// animations: "smile" drives both meshes with equal key frames, "blink" only
// the skin.
pelt::scene animated_scene() {
    pelt::scene s = morph_scene();
    pelt::scene_mesh lips = s.meshes[0];
    lips.name = "lips";
    s.meshes.push_back(lips);
    pelt::morph_animation smile;
    smile.name = "smile";
    for (std::uint32_t m : {0u, 1u}) {
        pelt::morph_channel ch;
        ch.mesh = m;
        ch.times.assign({0.0f, 0.4f, 1.2f});
        ch.weights.assign({0.0f, 0.0f, 1.0f, 0.25f, 0.0f, 0.0f});
        smile.channels.push_back(ch);
    }
    pelt::morph_animation blink;
    blink.name = "blink";
    pelt::morph_channel ch;
    ch.mesh = 0;
    ch.times.assign({0.0f, 0.1f, 0.2f, 0.35f});
    ch.weights.assign({0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 1.0f, 0.0f, 0.0f});
    blink.channels.push_back(ch);
    s.animations.push_back(smile);
    s.animations.push_back(blink);
    return s;
}

}  // namespace

TEST(gltf_morph, weight_animations_round_trip_and_share_equal_samplers) {
    const pelt::scene s = animated_scene();
    for (bool draco : {false, true}) {
        SCOPED_TRACE(draco ? "draco" : "raw");
        pelt::write_options o;
        o.draco = draco;
        pelt::vector<std::uint8_t> glb;
        auto rep = pelt::write_glb_to_memory(glb, s, o);
        ASSERT_TRUE(rep.has_value()) << rep.error().message();
        const glb_parts g = split(glb);
        ASSERT_EQ(g.doc["animations"].size(), 2u);
        const json& smile = g.doc["animations"][0];
        EXPECT_EQ(smile["name"], "smile");
        EXPECT_EQ(smile["samplers"].size(), 1u) << "equal key frames share one sampler";
        ASSERT_EQ(smile["channels"].size(), 2u);
        EXPECT_EQ(smile["channels"][1]["target"]["node"], 1);
        EXPECT_EQ(smile["channels"][1]["target"]["path"], "weights");
        const json& input = g.doc["accessors"][smile["samplers"][0]["input"].get<int>()];
        EXPECT_EQ(input["min"][0].get<double>(), 0.0);
        EXPECT_NEAR(input["max"][0].get<double>(), 1.2, 1e-6);
        EXPECT_EQ(g.doc["accessors"][smile["samplers"][0]["output"].get<int>()]["count"], 6);

        auto r = pelt::read_gltf_from_memory(glb.data(), glb.size());
        ASSERT_TRUE(r.has_value()) << r.error().message();
        ASSERT_EQ(r->animations.size(), s.animations.size());
        for (std::size_t a = 0; a < s.animations.size(); ++a) {
            EXPECT_EQ(r->animations[a].name, s.animations[a].name);
            ASSERT_EQ(r->animations[a].channels.size(), s.animations[a].channels.size());
            for (std::size_t c = 0; c < s.animations[a].channels.size(); ++c) {
                const pelt::morph_channel &want = s.animations[a].channels[c], &got = r->animations[a].channels[c];
                EXPECT_EQ(r->meshes[got.mesh].name, s.meshes[want.mesh].name);
                EXPECT_EQ(got.times, want.times);
                EXPECT_EQ(got.weights, want.weights);
            }
        }
    }
}

TEST(gltf_morph, writer_rejects_bad_animations_and_reader_bad_channels) {
    pelt::scene s = animated_scene();
    s.animations[1].channels[0].times[2] = 0.1f;
    expect_write_error(s, "not after the previous key");
    s = animated_scene();
    s.animations[1].channels[0].weights.pop_back();
    expect_write_error(s, "7 weights for 4 keys x 2 targets");
    s = animated_scene();
    s.animations[0].channels[1].mesh = 0;
    expect_write_error(s, "two channels for mesh 'skin'");
    s = animated_scene();
    s.animations[0].channels[1].mesh = 9;
    expect_write_error(s, "drives mesh 9, the scene has 2");
    s = animated_scene();
    s.animations[0].channels[0].weights[1] = std::numeric_limits<float>::quiet_NaN();
    expect_write_error(s, "weight 1 is not finite");
    s = animated_scene();
    s.meshes[1].targets.clear();
    s.animations.pop_back();
    expect_write_error(s, "which has no morph targets");

    pelt::write_options o;
    o.draco = false;
    pelt::vector<std::uint8_t> glb;
    ASSERT_TRUE(pelt::write_glb_to_memory(glb, animated_scene(), o).has_value());
    const glb_parts good = split(glb);
    auto expect_read_error = [&](const glb_parts& g, const char* fragment) {
        const std::vector<std::uint8_t> bytes = join(g);
        auto r = pelt::read_gltf_from_memory(bytes.data(), bytes.size());
        ASSERT_FALSE(r.has_value()) << fragment;
        EXPECT_NE(std::string(r.error().message()).find(fragment), std::string::npos) << r.error().message();
    };
    glb_parts g = good;
    g.doc["animations"][0]["channels"][0]["sampler"] = 7;
    expect_read_error(g, "samplers");
    g = good;
    g.doc["animations"][1]["samplers"][0]["output"] = g.doc["animations"][0]["samplers"][0]["output"];  // 6 weights, 4 keys
    expect_read_error(g, "6 weights for 4 keys");
    g = good;
    g.doc["animations"][0]["samplers"][0]["interpolation"] = "BEZIER";
    expect_read_error(g, "unknown interpolation 'BEZIER'");
    // A node transform channel is not read; the animation's weight channels still are.
    g = good;
    g.doc["animations"][1]["channels"].push_back({{"sampler", 0}, {"target", {{"node", 1}, {"path", "rotation"}}}});
    const std::vector<std::uint8_t> bytes = join(g);
    auto r = pelt::read_gltf_from_memory(bytes.data(), bytes.size());
    ASSERT_TRUE(r.has_value()) << r.error().message();
    ASSERT_EQ(r->animations.size(), 2u);
    EXPECT_EQ(r->animations[1].channels.size(), 1u);
}
