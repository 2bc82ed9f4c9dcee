// pelt/io/tinygltf.hpp - pelt scenes into and anatomy out of an engine's
// tinygltf::Model (tinygltf 2.x, header-only, e.g. Debian's libtinygltf-dev).
//
//   * append_to_tinygltf: adds a pelt::scene (meshes, materials, textures,
//     morph targets, weight animations, node extras) to a model the engine
//     already holds, as plain glTF data an engine's tinygltf path reads
//     directly: one new buffer, uncompressed attributes (no Draco: the engine
//     reads accessors itself), 16-bit indices where they fit, textures both as
//     PNG bytes in a buffer view (what tinygltf's writer saves) and decoded in
//     tinygltf::Image::image (what tinygltf's loader fills). Indices of what was
//     there before are unchanged; the new visible nodes become roots of the
//     default scene (created if the model has none), hidden ones are left out
//     of it with "pelt_hidden": true in their extras, as pelt's writer does.
//     Node extras become tinygltf::Value objects (tinygltf's writer drops JSON
//     null values).
//   * scene_from_tinygltf / anatomy_from_tinygltf: read a loaded model with
//     pelt's hardened reader. The model is serialized with tinygltf's own
//     writer (GLB in memory; buffers other than the first as data URIs) and
//     parsed by read_gltf_from_memory, which checks every offset, stride, count
//     and index and decodes KHR_draco_mesh_compression primitives itself (a
//     model loaded without TINYGLTF_ENABLE_DRACO keeps them compressed). A
//     model with malformed accessors therefore gives a status, never a crash.
//     Costs one serialized copy of the model.
//
// Include <tiny_gltf.h> with your own configuration before this header, or
// let it include it. Build with TINYGLTF_NOEXCEPTION under -fno-exceptions.
// tinygltf's own loader is not the reader for untrusted bytes (see
// pelt/io/gltf.hpp): load those with pelt's reader.
#ifndef PELT_IO_TINYGLTF_HPP
#define PELT_IO_TINYGLTF_HPP

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/status.hpp"
#include "pelt/io/gltf.hpp"
#include "pelt/io/gltf_anatomy.hpp"

#include <nlohmann/json.hpp>
// tiny_gltf.h's implementation part has no include guard: include it only if
// the program has not (the one file that defines TINYGLTF_IMPLEMENTATION
// includes it first, with its own configuration).
#ifndef TINY_GLTF_H_
#include <tiny_gltf.h>
#endif

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

PELT_NAMESPACE_BEGIN

struct tinygltf_append_options {
    /// Morph targets as sparse accessors (only the vertices that move, as
    /// pelt's files store them); false: dense accessors, for engine code that
    /// does not read sparse accessors.
    bool sparse_targets = true;
    /// uint16 indices for meshes with at most 65,536 vertices.
    bool small_indices = true;
    /// Put the new visible nodes into the model's default scene.
    bool add_to_default_scene = true;
};

/// Where the scene went: the first index of each kind of object appended (the
/// scene's i-th mesh is node first_node + i and mesh first_mesh + i), -1 when
/// none of that kind was added.
struct tinygltf_append_report {
    int buffer = -1;
    int first_node = -1, first_mesh = -1, first_material = -1, first_texture = -1, first_image = -1;
    int first_animation = -1;
    int scene = -1;            ///< the scene the visible nodes were added to
    std::size_t bytes = 0;     ///< size of the new buffer
};

namespace detail {

// nlohmann value -> tinygltf::Value, depth-limited (the extras are pelt's own
// or the caller's; a deep document is still refused rather than recursed into).
inline bool to_tinygltf_value(tinygltf::Value& out, const nlohmann::json& j, int depth) {
    if (depth > 64) return false;
    switch (j.type()) {
        case nlohmann::json::value_t::null: out = tinygltf::Value(); return true;
        case nlohmann::json::value_t::boolean: out = tinygltf::Value(j.get<bool>()); return true;
        case nlohmann::json::value_t::number_integer:
        case nlohmann::json::value_t::number_unsigned: {
            const double d = j.get<double>();
            if (d >= double(std::numeric_limits<int>::min()) && d <= double(std::numeric_limits<int>::max()))
                out = tinygltf::Value(static_cast<int>(j.get<std::int64_t>()));
            else
                out = tinygltf::Value(d);
            return true;
        }
        case nlohmann::json::value_t::number_float: out = tinygltf::Value(j.get<double>()); return true;
        case nlohmann::json::value_t::string: out = tinygltf::Value(j.get<std::string>()); return true;
        case nlohmann::json::value_t::array: {
            tinygltf::Value::Array a(j.size());
            for (std::size_t i = 0; i < j.size(); ++i)
                if (!to_tinygltf_value(a[i], j[i], depth + 1)) return false;
            out = tinygltf::Value(std::move(a));
            return true;
        }
        case nlohmann::json::value_t::object: {
            tinygltf::Value::Object o;
            for (auto it = j.begin(); it != j.end(); ++it)
                if (!to_tinygltf_value(o[it.key()], it.value(), depth + 1)) return false;
            out = tinygltf::Value(std::move(o));
            return true;
        }
        default: return false;  // binary, discarded
    }
}

// Appends bytes to the buffer (4-byte aligned) and a buffer view over them.
class tinygltf_sink {
public:
    tinygltf_sink(tinygltf::Model& m, int buffer) : model_(m), buffer_(buffer) {}

    int view(const void* data, std::size_t size, int target) {
        std::vector<unsigned char>& b = model_.buffers[std::size_t(buffer_)].data;
        while (b.size() % 4) b.push_back(0);
        tinygltf::BufferView v;
        v.buffer = buffer_;
        v.byteOffset = b.size();
        v.byteLength = size;
        v.target = target;
        const auto* p = static_cast<const unsigned char*>(data);
        b.insert(b.end(), p, p + size);
        model_.bufferViews.push_back(std::move(v));
        return static_cast<int>(model_.bufferViews.size() - 1);
    }

    int accessor(int view, int component, int type, std::size_t count, std::vector<double> min = {},
                 std::vector<double> max = {}) {
        tinygltf::Accessor a;
        a.bufferView = view;
        a.byteOffset = 0;
        a.componentType = component;
        a.type = type;
        a.count = count;
        a.minValues = std::move(min);
        a.maxValues = std::move(max);
        model_.accessors.push_back(std::move(a));
        return static_cast<int>(model_.accessors.size() - 1);
    }

    template <class V>
    int floats(const V& data, int type, int comps, bool bounds, int target = TINYGLTF_TARGET_ARRAY_BUFFER) {
        std::vector<double> lo, hi;
        if (bounds) range(lo, hi, reinterpret_cast<const float*>(data.data()), data.size(), comps);
        const int v = view(data.data(), data.size() * sizeof(data[0]), target);
        return accessor(v, TINYGLTF_COMPONENT_TYPE_FLOAT, type, data.size(), std::move(lo), std::move(hi));
    }

    static void range(std::vector<double>& lo, std::vector<double>& hi, const float* p, std::size_t n, int comps) {
        lo.assign(std::size_t(comps), 0.0);
        hi.assign(std::size_t(comps), 0.0);
        for (std::size_t i = 0; i < n; ++i)
            for (int c = 0; c < comps; ++c) {
                const double v = p[i * std::size_t(comps) + std::size_t(c)];
                if (i == 0 || v < lo[std::size_t(c)]) lo[std::size_t(c)] = v;
                if (i == 0 || v > hi[std::size_t(c)]) hi[std::size_t(c)] = v;
            }
    }

    tinygltf::Model& model() { return model_; }

private:
    tinygltf::Model& model_;
    int buffer_;
};

// One morph target attribute: dense, or sparse over the vertices with a
// non-zero delta (an accessor without a buffer view is all zeros).
inline int tinygltf_target(tinygltf_sink& sink, const pelt::vector<glm::vec3>& d, bool sparse, bool bounds) {
    if (!sparse) return sink.floats(d, TINYGLTF_TYPE_VEC3, 3, bounds);
    std::vector<std::uint32_t> idx;
    std::vector<glm::vec3> val;
    for (std::size_t i = 0; i < d.size(); ++i)
        if (d[i] != glm::vec3(0.0f)) {
            idx.push_back(static_cast<std::uint32_t>(i));
            val.push_back(d[i]);
        }
    std::vector<double> lo, hi;
    if (bounds) {
        tinygltf_sink::range(lo, hi, reinterpret_cast<const float*>(val.data()), val.size(), 3);
        if (val.size() < d.size())  // the unlisted vertices are zero
            for (int c = 0; c < 3; ++c) {
                lo[std::size_t(c)] = std::fmin(lo[std::size_t(c)], 0.0);
                hi[std::size_t(c)] = std::fmax(hi[std::size_t(c)], 0.0);
            }
    }
    const int a = sink.accessor(-1, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, d.size(), std::move(lo), std::move(hi));
    if (idx.empty()) return a;
    tinygltf::Accessor& acc = sink.model().accessors[std::size_t(a)];
    acc.sparse.isSparse = true;
    acc.sparse.count = static_cast<int>(idx.size());
    acc.sparse.indices.bufferView = sink.view(idx.data(), idx.size() * sizeof(std::uint32_t), 0);
    acc.sparse.indices.byteOffset = 0;
    acc.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    acc.sparse.values.bufferView = sink.view(val.data(), val.size() * sizeof(glm::vec3), 0);
    acc.sparse.values.byteOffset = 0;
    return a;
}

}  // namespace detail

/// Append `s` to `model` (see the top of this file). The scene is checked as
/// pelt's writer checks it (validate_scene) before the model is touched: on
/// error the model is unchanged.
[[nodiscard]] inline result<tinygltf_append_report> append_to_tinygltf(tinygltf::Model& model, const scene& s,
                                                                        const tinygltf_append_options& o = {}) {
    status st = validate_scene(s);
    if (!st) return st;
    // The extras are checked too before anything is appended.
    std::vector<tinygltf::Value> node_extras(s.meshes.size());
    for (std::size_t i = 0; i < s.meshes.size(); ++i) {
        const scene_mesh& m = s.meshes[i];
        nlohmann::json j = m.extras_json.empty() ? nlohmann::json::object()
                                                 : nlohmann::json::parse(m.extras_json, nullptr, false);
        if (j.is_discarded() || !j.is_object())
            return status::error(errc::invalid_argument, "mesh %zu ('%s'): extras_json is not a JSON object", i,
                                 m.name.c_str());
        if (m.hidden) j["pelt_hidden"] = true;
        if (!j.empty() && !detail::to_tinygltf_value(node_extras[i], j, 0))
            return status::error(errc::invalid_argument, "mesh %zu ('%s'): extras_json nests deeper than 64 levels", i,
                                 m.name.c_str());
    }
    std::vector<pelt::vector<std::uint8_t>> pngs;
    pngs.reserve(s.textures.size());
    for (std::size_t t = 0; t < s.textures.size(); ++t) {
        pngs.emplace_back();
        st = encode_png(pngs.back(), s.textures[t]);
        if (!st) return st.prepend("texture: ");
    }

    tinygltf_append_report rep;
    rep.buffer = static_cast<int>(model.buffers.size());
    model.buffers.emplace_back();
    detail::tinygltf_sink sink(model, rep.buffer);

    // Textures: one sampler (trilinear, repeat), PNG bytes + decoded pixels.
    if (!s.textures.empty()) {
        tinygltf::Sampler smp;
        smp.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
        smp.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
        smp.wrapS = smp.wrapT = TINYGLTF_TEXTURE_WRAP_REPEAT;
        model.samplers.push_back(smp);
        const int sampler = static_cast<int>(model.samplers.size() - 1);
        rep.first_image = static_cast<int>(model.images.size());
        rep.first_texture = static_cast<int>(model.textures.size());
        for (std::size_t t = 0; t < s.textures.size(); ++t) {
            const image_rgba8& img = s.textures[t];
            tinygltf::Image im;
            im.width = int(img.width);
            im.height = int(img.height);
            im.component = 4;
            im.bits = 8;
            im.pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
            im.image.assign(img.pixels.begin(), img.pixels.end());
            im.mimeType = "image/png";
            im.bufferView = sink.view(pngs[t].data(), pngs[t].size(), 0);
            model.images.push_back(std::move(im));
            tinygltf::Texture tex;
            tex.source = rep.first_image + static_cast<int>(t);
            tex.sampler = sampler;
            model.textures.push_back(std::move(tex));
        }
    }

    // Materials.
    if (!s.materials.empty()) rep.first_material = static_cast<int>(model.materials.size());
    for (const material& m : s.materials) {
        tinygltf::Material mat;
        mat.name = m.name;
        mat.pbrMetallicRoughness.baseColorFactor = {m.base_color.r, m.base_color.g, m.base_color.b, m.base_color.a};
        mat.pbrMetallicRoughness.metallicFactor = m.metallic;
        mat.pbrMetallicRoughness.roughnessFactor = m.roughness;
        if (m.base_color_texture >= 0) mat.pbrMetallicRoughness.baseColorTexture.index = rep.first_texture + m.base_color_texture;
        if (m.normal_texture >= 0) mat.normalTexture.index = rep.first_texture + m.normal_texture;
        mat.alphaMode = m.alpha_mode == material::alpha::mask ? "MASK" : m.alpha_mode == material::alpha::blend ? "BLEND" : "OPAQUE";
        mat.alphaCutoff = m.alpha_cutoff;
        mat.doubleSided = m.double_sided;
        model.materials.push_back(std::move(mat));
    }

    // Meshes and their nodes.
    if (!s.meshes.empty()) {
        rep.first_mesh = static_cast<int>(model.meshes.size());
        rep.first_node = static_cast<int>(model.nodes.size());
    }
    for (std::size_t i = 0; i < s.meshes.size(); ++i) {
        const scene_mesh& sm = s.meshes[i];
        const pelt::mesh& m = sm.mesh;
        tinygltf::Primitive prim;
        prim.mode = TINYGLTF_MODE_TRIANGLES;
        prim.attributes["POSITION"] = sink.floats(m.positions, TINYGLTF_TYPE_VEC3, 3, true);
        if (!m.normals.empty()) prim.attributes["NORMAL"] = sink.floats(m.normals, TINYGLTF_TYPE_VEC3, 3, false);
        if (!m.uvs.empty()) prim.attributes["TEXCOORD_0"] = sink.floats(m.uvs, TINYGLTF_TYPE_VEC2, 2, false);
        if (!sm.tangents.empty()) prim.attributes["TANGENT"] = sink.floats(sm.tangents, TINYGLTF_TYPE_VEC4, 4, false);
        if (!sm.colors.empty()) prim.attributes["COLOR_0"] = sink.floats(sm.colors, TINYGLTF_TYPE_VEC4, 4, false);
        if (o.small_indices && m.positions.size() <= 65536) {
            std::vector<std::uint16_t> idx(m.indices.begin(), m.indices.end());
            const int v = sink.view(idx.data(), idx.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
            prim.indices = sink.accessor(v, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, idx.size());
        } else {
            const int v = sink.view(m.indices.data(), m.indices.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
            prim.indices = sink.accessor(v, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, m.indices.size());
        }
        if (sm.material >= 0) prim.material = rep.first_material + sm.material;
        tinygltf::Mesh mesh;
        mesh.name = sm.name;
        if (!sm.targets.empty()) {
            tinygltf::Value::Array names;
            for (const morph_target& t : sm.targets) {
                std::map<std::string, int> attrs;
                attrs["POSITION"] = detail::tinygltf_target(sink, t.positions, o.sparse_targets, true);
                if (!t.normals.empty()) attrs["NORMAL"] = detail::tinygltf_target(sink, t.normals, o.sparse_targets, false);
                prim.targets.push_back(std::move(attrs));
                names.push_back(tinygltf::Value(t.name));
                mesh.weights.push_back(0.0);
            }
            tinygltf::Value::Object extras;
            extras["targetNames"] = tinygltf::Value(std::move(names));
            mesh.extras = tinygltf::Value(std::move(extras));
        }
        mesh.primitives.push_back(std::move(prim));
        model.meshes.push_back(std::move(mesh));
        tinygltf::Node node;
        node.name = sm.name;
        node.mesh = rep.first_mesh + static_cast<int>(i);
        node.extras = std::move(node_extras[i]);
        model.nodes.push_back(std::move(node));
    }

    // Weight animations; channels with equal key times share the time accessor.
    if (!s.animations.empty()) rep.first_animation = static_cast<int>(model.animations.size());
    for (const morph_animation& a : s.animations) {
        tinygltf::Animation anim;
        anim.name = a.name;
        for (const morph_channel& ch : a.channels) {
            tinygltf::AnimationSampler smp;
            smp.input = sink.floats(ch.times, TINYGLTF_TYPE_SCALAR, 1, true, 0);
            smp.output = sink.floats(ch.weights, TINYGLTF_TYPE_SCALAR, 1, false, 0);
            smp.interpolation = "LINEAR";
            anim.samplers.push_back(std::move(smp));
            tinygltf::AnimationChannel c;
            c.sampler = static_cast<int>(anim.samplers.size() - 1);
            c.target_node = rep.first_node + static_cast<int>(ch.mesh);
            c.target_path = "weights";
            anim.channels.push_back(std::move(c));
        }
        model.animations.push_back(std::move(anim));
    }

    if (o.add_to_default_scene && !s.meshes.empty()) {
        if (model.scenes.empty()) model.scenes.emplace_back();
        if (model.defaultScene < 0 || model.defaultScene >= int(model.scenes.size())) model.defaultScene = 0;
        rep.scene = model.defaultScene;
        for (std::size_t i = 0; i < s.meshes.size(); ++i)
            if (!s.meshes[i].hidden) model.scenes[std::size_t(rep.scene)].nodes.push_back(rep.first_node + int(i));
    }
    rep.bytes = model.buffers[std::size_t(rep.buffer)].data.size();
    return rep;
}

/// Read `model` with pelt's reader (see the top of this file). Errors start
/// with "tinygltf model: ".
[[nodiscard]] inline result<scene> scene_from_tinygltf(const tinygltf::Model& model, const read_options& o = {},
                                                       const context& ctx = default_context()) {
    tinygltf::TinyGLTF writer;
    std::ostringstream glb;
    // tinygltf writes buffer 0 as the BIN chunk only when it has no URI; it
    // gives no reason when it fails.
    if (!writer.WriteGltfSceneToStream(&model, glb, false, true))
        return status::error(errc::io_error, "tinygltf model: tinygltf could not serialize it");
    const std::string bytes = glb.str();
    auto sc = read_gltf_from_memory(bytes.data(), bytes.size(), o, ctx);
    if (!sc) {
        status e = sc.error();
        return e.prepend("tinygltf model: ");
    }
    return sc;
}

/// The anatomy in `model`, by node names (pelt/io/gltf_anatomy.hpp).
[[nodiscard]] inline result<anatomy> anatomy_from_tinygltf(const tinygltf::Model& model, const read_options& o = {},
                                                           const context& ctx = default_context()) {
    read_options ro = o;
    ro.load_textures = false;
    auto sc = scene_from_tinygltf(model, ro, ctx);
    if (!sc) return sc.error();
    auto a = anatomy_from_scene(std::move(*sc), ctx);
    if (!a) {
        status e = a.error();
        return e.prepend("tinygltf model: ");
    }
    return a;
}

PELT_NAMESPACE_END

#endif  // PELT_IO_TINYGLTF_HPP
