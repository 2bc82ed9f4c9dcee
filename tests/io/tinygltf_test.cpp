// pelt scenes into an engine's tinygltf::Model and back through tinygltf's own
// writer and pelt's reader; anatomy (with Draco primitives) out of a model
// loaded by tinygltf; malformed models give a status.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NOEXCEPTION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_ENABLE_DRACO  // an engine that loads Draco files with tinygltf
#include <tiny_gltf.h>

#include "pelt/io/tinygltf.hpp"

#include "io/gltf_test_util.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>
#include <string>
#include <vector>

namespace {

using gltf_test::sheet;

// A scene with what append_to_tinygltf must carry: attributes of every kind,
// a textured material, two morph targets (one moving a corner only), a weight
// animation, node extras and a hidden mesh.
pelt::scene sample_scene() {
    pelt::scene s;
    pelt::scene_mesh a;
    a.name = "skin";
    a.mesh = sheet(6, 5, true, true);
    const std::size_t n = a.mesh.positions.size();
    for (std::size_t i = 0; i < n; ++i) {
        a.colors.push_back({0.1f * float(i % 7), 0.5f, 0.25f, 1.0f});
        a.tangents.push_back({1.0f, 0.0f, 0.0f, (i % 2) ? 1.0f : -1.0f});
    }
    for (int t = 0; t < 2; ++t) {
        pelt::morph_target mt;
        mt.name = t == 0 ? "AU12" : "AU26";
        for (std::size_t i = 0; i < n; ++i) {
            const bool moves = t == 0 || i < 3;
            mt.positions.push_back(moves ? glm::vec3(0.01f * float(i), -0.002f * float(t + 1), 0.003f) : glm::vec3(0.0f));
            mt.normals.push_back(moves ? glm::vec3(0.0f, 0.05f, -0.01f * float(t)) : glm::vec3(0.0f));
        }
        a.targets.push_back(std::move(mt));
    }
    a.material = 0;
    a.extras_json = R"({"pelt_region_count": 3, "nested": {"list": [1, 2.5, "x", true]}})";
    s.meshes.push_back(std::move(a));

    pelt::scene_mesh b;
    b.name = "fur.fins";
    b.mesh = sheet(2, 2, false, false, 0.5f);
    b.hidden = true;
    b.material = 1;
    s.meshes.push_back(std::move(b));

    pelt::material m0;
    m0.name = "skin";
    m0.base_color = {0.9f, 0.7f, 0.6f, 1.0f};
    m0.base_color_texture = 0;
    m0.roughness = 0.6f;
    s.materials.push_back(m0);
    pelt::material m1;
    m1.name = "fins";
    m1.alpha_mode = pelt::material::alpha::mask;
    m1.alpha_cutoff = 0.3f;
    m1.double_sided = true;
    s.materials.push_back(m1);
    s.textures.push_back(gltf_test::checker(16, 8));

    pelt::morph_animation anim;
    anim.name = "smile";
    pelt::morph_channel ch;
    ch.mesh = 0;
    ch.times = {0.0f, 0.5f, 1.0f};
    ch.weights = {0.0f, 0.0f, 1.0f, 0.25f, 0.0f, 0.0f};
    anim.channels.push_back(std::move(ch));
    s.animations.push_back(std::move(anim));
    return s;
}

// What the engine had before pelt appended anything: one triangle.
tinygltf::Model engine_model() {
    tinygltf::Model m;
    m.asset.version = "2.0";
    const float tri[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    tinygltf::Buffer buf;
    buf.data.resize(sizeof tri);
    std::memcpy(buf.data.data(), tri, sizeof tri);
    m.buffers.push_back(buf);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteLength = sizeof tri;
    m.bufferViews.push_back(v);
    tinygltf::Accessor a;
    a.bufferView = 0;
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.type = TINYGLTF_TYPE_VEC3;
    a.count = 3;
    a.minValues = {0, 0, 0};
    a.maxValues = {1, 1, 0};
    m.accessors.push_back(a);
    tinygltf::Primitive p;
    p.attributes["POSITION"] = 0;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh mesh;
    mesh.name = "engine.ground";
    mesh.primitives.push_back(p);
    m.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = "engine.ground";
    node.mesh = 0;
    m.nodes.push_back(node);
    tinygltf::Scene sc;
    sc.nodes.push_back(0);
    m.scenes.push_back(sc);
    m.defaultScene = 0;
    return m;
}

const pelt::scene_mesh* find_mesh(const pelt::scene& s, const char* name) {
    for (const pelt::scene_mesh& m : s.meshes)
        if (m.name == name) return &m;
    return nullptr;
}

// Everything pelt appended reads back as it was written (bit for bit for
// positions, uvs, indices, targets and pixels).
void expect_same(const pelt::scene& got, const pelt::scene& src) {
    ASSERT_TRUE(find_mesh(got, "engine.ground")) << "the engine's own mesh went missing";
    for (const pelt::scene_mesh& sm : src.meshes) {
        const pelt::scene_mesh* gm = find_mesh(got, sm.name.c_str());
        ASSERT_TRUE(gm) << sm.name;
        EXPECT_EQ(gm->hidden, sm.hidden) << sm.name;
        ASSERT_EQ(gm->mesh.positions.size(), sm.mesh.positions.size()) << sm.name;
        ASSERT_EQ(gm->mesh.indices.size(), sm.mesh.indices.size()) << sm.name;
        for (std::size_t i = 0; i < sm.mesh.positions.size(); ++i) EXPECT_EQ(gm->mesh.positions[i], sm.mesh.positions[i]);
        for (std::size_t i = 0; i < sm.mesh.indices.size(); ++i) EXPECT_EQ(gm->mesh.indices[i], sm.mesh.indices[i]);
        ASSERT_EQ(gm->mesh.uvs.size(), sm.mesh.uvs.size());
        for (std::size_t i = 0; i < sm.mesh.uvs.size(); ++i) EXPECT_EQ(gm->mesh.uvs[i], sm.mesh.uvs[i]);
        ASSERT_EQ(gm->mesh.normals.size(), sm.mesh.normals.size());
        for (std::size_t i = 0; i < sm.mesh.normals.size(); ++i)
            EXPECT_LT(glm::length(gm->mesh.normals[i] - sm.mesh.normals[i]), 1e-6f);
        ASSERT_EQ(gm->colors.size(), sm.colors.size());
        for (std::size_t i = 0; i < sm.colors.size(); ++i) EXPECT_EQ(gm->colors[i], sm.colors[i]);
        ASSERT_EQ(gm->targets.size(), sm.targets.size()) << sm.name;
        for (std::size_t t = 0; t < sm.targets.size(); ++t) {
            EXPECT_EQ(gm->targets[t].name, sm.targets[t].name);
            ASSERT_EQ(gm->targets[t].positions.size(), sm.targets[t].positions.size());
            ASSERT_EQ(gm->targets[t].normals.size(), sm.targets[t].normals.size());
            for (std::size_t i = 0; i < sm.targets[t].positions.size(); ++i) {
                EXPECT_EQ(gm->targets[t].positions[i], sm.targets[t].positions[i]) << "target " << t << " vertex " << i;
                EXPECT_EQ(gm->targets[t].normals[i], sm.targets[t].normals[i]) << "target " << t << " vertex " << i;
            }
        }
        if (sm.material >= 0) {
            ASSERT_GE(gm->material, 0);
            const pelt::material& gmat = got.materials[std::size_t(gm->material)];
            const pelt::material& smat = src.materials[std::size_t(sm.material)];
            EXPECT_EQ(gmat.name, smat.name);
            EXPECT_EQ(gmat.base_color, smat.base_color);
            EXPECT_EQ(gmat.alpha_mode, smat.alpha_mode);
            EXPECT_FLOAT_EQ(gmat.alpha_cutoff, smat.alpha_cutoff);
            EXPECT_EQ(gmat.double_sided, smat.double_sided);
            EXPECT_FLOAT_EQ(gmat.roughness, smat.roughness);
            EXPECT_EQ(gmat.base_color_texture >= 0, smat.base_color_texture >= 0);
            if (smat.base_color_texture >= 0) {
                const pelt::image_rgba8& gi = got.textures[std::size_t(gmat.base_color_texture)];
                const pelt::image_rgba8& si = src.textures[std::size_t(smat.base_color_texture)];
                ASSERT_EQ(gi.width, si.width);
                ASSERT_EQ(gi.height, si.height);
                EXPECT_TRUE(gi.pixels == si.pixels);
            }
        }
    }
    const pelt::scene_mesh* skin = find_mesh(got, "skin");
    ASSERT_TRUE(skin);
    EXPECT_NE(skin->extras_json.find("\"pelt_region_count\":3"), std::string::npos) << skin->extras_json;
    EXPECT_NE(skin->extras_json.find("\"list\":[1,2.5,\"x\",true]"), std::string::npos) << skin->extras_json;
    ASSERT_EQ(got.animations.size(), src.animations.size());
    EXPECT_EQ(got.animations[0].name, "smile");
    ASSERT_EQ(got.animations[0].channels.size(), 1u);
    const pelt::morph_channel& gc = got.animations[0].channels[0];
    EXPECT_EQ(got.meshes[gc.mesh].name, "skin");
    EXPECT_TRUE(gc.times == src.animations[0].channels[0].times);
    EXPECT_TRUE(gc.weights == src.animations[0].channels[0].weights);
}

std::string write_with_tinygltf(const tinygltf::Model& m) {
    tinygltf::TinyGLTF w;
    std::ostringstream out;
    EXPECT_TRUE(w.WriteGltfSceneToStream(&m, out, false, true));
    return out.str();
}

// Built without stb_image here: the engine keeps the encoded image bytes.
bool keep_encoded_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                        void*) {
    return true;
}

bool load_with_tinygltf(tinygltf::Model& m, const std::string& glb) {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&keep_encoded_image, nullptr);
    std::string err, warn;
    const bool ok = loader.LoadBinaryFromMemory(&m, &err, &warn, reinterpret_cast<const unsigned char*>(glb.data()),
                                                static_cast<unsigned>(glb.size()));
    EXPECT_TRUE(ok) << err;
    return ok;
}

TEST(Tinygltf, AppendKeepsTheEngineModelAndReadsBackTheSameScene) {
    const pelt::scene src = sample_scene();
    for (const bool sparse : {true, false}) {
        SCOPED_TRACE(sparse ? "sparse targets" : "dense targets");
        tinygltf::Model model = engine_model();
        pelt::tinygltf_append_options o;
        o.sparse_targets = sparse;
        auto rep = pelt::append_to_tinygltf(model, src, o);
        ASSERT_TRUE(rep) << rep.error().message();
        EXPECT_EQ(rep->buffer, 1);
        EXPECT_EQ(rep->first_mesh, 1);
        EXPECT_EQ(rep->first_node, 1);
        EXPECT_EQ(rep->first_material, 0);
        EXPECT_EQ(rep->first_animation, 0);
        EXPECT_EQ(rep->scene, 0);
        // Engine data untouched; the visible node joins the default scene, the hidden one does not.
        EXPECT_EQ(model.meshes[0].name, "engine.ground");
        EXPECT_EQ(model.accessors[0].count, 3u);
        EXPECT_EQ(model.buffers[0].data.size(), 36u);
        EXPECT_EQ(model.scenes[0].nodes, (std::vector<int>{0, 1}));
        // What an engine reads directly: small indices, decoded pixels, sparse or dense targets, names.
        const tinygltf::Primitive& p = model.meshes[1].primitives[0];
        EXPECT_EQ(model.accessors[std::size_t(p.indices)].componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
        const tinygltf::Accessor& t1 = model.accessors[std::size_t(p.targets[1].at("POSITION"))];
        EXPECT_EQ(t1.sparse.isSparse, sparse);
        if (sparse) {
            EXPECT_EQ(t1.sparse.count, 3);
        }
        ASSERT_TRUE(model.meshes[1].extras.Has("targetNames"));
        EXPECT_EQ(model.meshes[1].extras.Get("targetNames").Get(1).Get<std::string>(), "AU26");
        ASSERT_EQ(model.images.size(), 1u);
        EXPECT_EQ(model.images[0].width, 16);
        EXPECT_TRUE(std::equal(model.images[0].image.begin(), model.images[0].image.end(), src.textures[0].pixels.begin()));
        EXPECT_TRUE(model.nodes[2].extras.Has("pelt_hidden"));

        // pelt's reader over the model.
        auto back = pelt::scene_from_tinygltf(model);
        ASSERT_TRUE(back) << back.error().message();
        expect_same(*back, src);

        // tinygltf's own writer and loader in between, then pelt's reader again.
        tinygltf::Model reloaded;
        ASSERT_TRUE(load_with_tinygltf(reloaded, write_with_tinygltf(model)));
        auto again = pelt::scene_from_tinygltf(reloaded);
        ASSERT_TRUE(again) << again.error().message();
        expect_same(*again, src);
    }
}

TEST(Tinygltf, AppendLargeMeshUses32BitIndices) {
    pelt::scene s;
    pelt::scene_mesh m;
    m.name = "big";
    m.mesh = sheet(300, 220, false, false);  // 66,521 vertices
    ASSERT_GT(m.mesh.positions.size(), 65536u);
    s.meshes.push_back(std::move(m));
    tinygltf::Model model;
    auto rep = pelt::append_to_tinygltf(model, s);
    ASSERT_TRUE(rep) << rep.error().message();
    const tinygltf::Primitive& p = model.meshes[0].primitives[0];
    EXPECT_EQ(model.accessors[std::size_t(p.indices)].componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
    auto back = pelt::scene_from_tinygltf(model);
    ASSERT_TRUE(back) << back.error().message();
    ASSERT_EQ(back->meshes.size(), 1u);
    EXPECT_TRUE(back->meshes[0].mesh.indices == s.meshes[0].mesh.indices);
}

TEST(Tinygltf, InvalidSceneLeavesTheModelUnchanged) {
    tinygltf::Model model = engine_model();
    pelt::scene s = sample_scene();
    s.meshes[0].mesh.indices[4] = 100000;  // out of range
    auto rep = pelt::append_to_tinygltf(model, s);
    ASSERT_FALSE(rep);
    EXPECT_NE(std::strstr(rep.error().message(), "vertex 100000"), nullptr) << rep.error().message();
    s = sample_scene();
    s.meshes[1].extras_json = "[1, 2]";  // not an object
    rep = pelt::append_to_tinygltf(model, s);
    ASSERT_FALSE(rep);
    EXPECT_NE(std::strstr(rep.error().message(), "fur.fins"), nullptr) << rep.error().message();
    EXPECT_EQ(model.buffers.size(), 1u);
    EXPECT_EQ(model.meshes.size(), 1u);
    EXPECT_EQ(model.accessors.size(), 1u);
    EXPECT_EQ(model.nodes.size(), 1u);
}

TEST(Tinygltf, MalformedModelsGiveAStatus) {
    tinygltf::Model good = engine_model();
    auto rep = pelt::append_to_tinygltf(good, sample_scene());
    ASSERT_TRUE(rep);
    const int pos = good.meshes[1].primitives[0].attributes.at("POSITION");
    const int idx = good.meshes[1].primitives[0].indices;
    const int tgt = good.meshes[1].primitives[0].targets[1].at("POSITION");
    struct breakage {
        const char* what;
        void (*apply)(tinygltf::Model&, int, int, int);
    };
    const breakage cases[] = {
        {"accessor count past its buffer view",
         [](tinygltf::Model& m, int p, int, int) { m.accessors[std::size_t(p)].count = 1u << 28; }},
        {"buffer view index out of range",
         [](tinygltf::Model& m, int p, int, int) { m.accessors[std::size_t(p)].bufferView = 9999; }},
        {"buffer view past its buffer",
         [](tinygltf::Model& m, int p, int, int) {
             m.bufferViews[std::size_t(m.accessors[std::size_t(p)].bufferView)].byteOffset = 1u << 30;
         }},
        {"vertex index out of range",
         [](tinygltf::Model& m, int, int i, int) {
             const tinygltf::BufferView& v = m.bufferViews[std::size_t(m.accessors[std::size_t(i)].bufferView)];
             m.buffers[std::size_t(v.buffer)].data[v.byteOffset] = 0xFF;
             m.buffers[std::size_t(v.buffer)].data[v.byteOffset + 1] = 0xFF;
         }},
        {"sparse index out of range",
         [](tinygltf::Model& m, int, int, int t) {
             const tinygltf::BufferView& v = m.bufferViews[std::size_t(m.accessors[std::size_t(t)].sparse.indices.bufferView)];
             std::memset(&m.buffers[std::size_t(v.buffer)].data[v.byteOffset], 0x7F, 4);
         }},
        {"scalar positions",
         [](tinygltf::Model& m, int p, int, int) { m.accessors[std::size_t(p)].type = TINYGLTF_TYPE_SCALAR; }},
        {"primitive refers to a missing accessor",
         [](tinygltf::Model& m, int, int, int) { m.meshes[1].primitives[0].attributes["NORMAL"] = 12345; }},
    };
    for (const breakage& b : cases) {
        SCOPED_TRACE(b.what);
        tinygltf::Model bad = good;
        b.apply(bad, pos, idx, tgt);
        auto sc = pelt::scene_from_tinygltf(bad);
        ASSERT_FALSE(sc) << "accepted: " << b.what;
        EXPECT_EQ(std::strncmp(sc.error().message(), "tinygltf model: ", 16), 0) << sc.error().message();
    }
}

TEST(Tinygltf, AnatomyFromAModelTinygltfLoadedWithDracoPrimitives) {
    pelt::scene s;
    pelt::scene_mesh bone;
    bone.name = "bone.skull";
    bone.mesh = sheet(12, 9, true, false, 0.2f);
    pelt::scene_mesh marker;
    marker.name = "marker.neck.0";
    marker.mesh = sheet(1, 1, false, false, 0.01f);
    marker.extras_json = R"({"pelt_part": {"kind": "marker", "region": "neck", "spheres": [[0.0, -0.1, 0.02, 0.015]]}})";
    pelt::scene_mesh skin;  // not anatomy: skipped
    skin.name = "skin";
    skin.mesh = sheet(3, 3, false, false);
    s.meshes.push_back(bone);
    s.meshes.push_back(marker);
    s.meshes.push_back(skin);
    pelt::vector<std::uint8_t> glb;
    auto w = pelt::write_glb_to_memory(glb, s);  // Draco
    ASSERT_TRUE(w) << w.error().message();

    // The engine loads it with tinygltf (TINYGLTF_ENABLE_DRACO): the primitives
    // keep their KHR_draco_mesh_compression extension, which pelt's reader decodes.
    tinygltf::Model model;
    ASSERT_TRUE(load_with_tinygltf(model, std::string(glb.begin(), glb.end())));
    ASSERT_TRUE(model.meshes[0].primitives[0].extensions.count("KHR_draco_mesh_compression"));

    auto a = pelt::anatomy_from_tinygltf(model);
    ASSERT_TRUE(a) << a.error().message();
    ASSERT_EQ(a->parts.size(), 2u);
    const pelt::anatomy_part& b = a->parts[0];
    EXPECT_STREQ(b.name.c_str(), "bone.skull");
    EXPECT_EQ(b.kind, pelt::part_kind::bone);
    EXPECT_STREQ(b.region.c_str(), "skull");
    ASSERT_EQ(b.mesh.indices.size(), bone.mesh.indices.size());
    ASSERT_EQ(b.mesh.positions.size(), bone.mesh.positions.size());
    // Draco quantizes positions to 14 bits over the bounding box: the decoded
    // skull lies within one step of the source, vertex for vertex (Draco may
    // reorder, so compare each decoded vertex with its nearest source vertex).
    const float step = 0.2f / float(1 << 14) * 2.0f;
    for (const glm::vec3& p : b.mesh.positions) {
        float best = 1e9f;
        for (const glm::vec3& q : bone.mesh.positions) best = std::fmin(best, glm::length(p - q));
        EXPECT_LT(best, step);
    }
    const pelt::anatomy_part& m = a->parts[1];
    EXPECT_EQ(m.kind, pelt::part_kind::marker);
    EXPECT_STREQ(m.region.c_str(), "neck");
    ASSERT_EQ(m.spheres.size(), 1u);
    EXPECT_FLOAT_EQ(m.spheres[0].radius, 0.015f);
    EXPECT_FLOAT_EQ(m.spheres[0].center.y, -0.1f);
    EXPECT_TRUE(m.mesh.positions.empty());
}

TEST(Tinygltf, AnatomyErrorsNameTheNode) {
    const char* bad_extras[] = {
        R"({"pelt_part": {"spheres": [[0, 0, 0, -1]]}})",
        R"({"pelt_part": {"kind": "tendon"}})",
        R"({"pelt_part": {"capsules": [[0, 0, 0, 1, 1]]}})",
        R"({"pelt_part": "marker"})",
        "{not json",
    };
    for (const char* extras : bad_extras) {
        SCOPED_TRACE(extras);
        pelt::scene s;
        pelt::scene_mesh m;
        m.name = "muscle.cheek.L";
        m.mesh = sheet(2, 2, false, false);
        m.extras_json = extras;
        s.meshes.push_back(std::move(m));
        auto a = pelt::anatomy_from_scene(std::move(s));
        ASSERT_FALSE(a);
        EXPECT_NE(std::strstr(a.error().message(), "muscle.cheek.L"), nullptr) << a.error().message();
    }
    pelt::scene none;
    pelt::scene_mesh skin;
    skin.name = "skin";
    skin.mesh = sheet(2, 2, false, false);
    none.meshes.push_back(std::move(skin));
    auto a = pelt::anatomy_from_scene(std::move(none));
    ASSERT_FALSE(a);
    EXPECT_NE(std::strstr(a.error().message(), "bone., muscle., organ. or marker."), nullptr) << a.error().message();
}

}  // namespace
