// pelt/io/gltf_anatomy.hpp - an anatomy from a glTF scene, by node names.
//
// The naming convention (README, "Your own anatomy"): a node whose name starts
// with "bone.", "muscle.", "organ." or "marker." is an anatomy part of that
// kind; the rest of its name is its region ("bone.jaw" -> region "jaw",
// "organ.eye.L" -> "eye.L"). Every other node (the skin, lips, fur shells,
// cameras' helpers, ...) is skipped. A node's extras may refine the part, as
// pelt-creature writes them with --include-anatomy:
//
//     {"pelt_part": {"kind": "muscle", "region": "cheek.L",
//                    "spheres": [[x, y, z, r], ...],
//                    "capsules": [[ax, ay, az, bx, by, bz, r], ...]}}
//
// A part with spheres or capsules is made of them (its mesh is dropped); a
// marker without them is the sphere bounding its mesh. Positions are the
// scene's (the reader bakes node transforms by default), in meters.
//
// Untrusted input: read the scene with pelt's reader (read_gltf, or
// read_gltf_from_memory), which checks every accessor; this header then checks
// names, kinds and shapes (finite, positive radii) and says which node is wrong.
// Requires nlohmann-json (the extras), like the rest of pelt::gltf.
#ifndef PELT_IO_GLTF_ANATOMY_HPP
#define PELT_IO_GLTF_ANATOMY_HPP

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/status.hpp"
#include "pelt/io/gltf.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>
#include <utility>

PELT_NAMESPACE_BEGIN

namespace detail {

inline bool part_kind_from_prefix(part_kind& k, const char* name, std::size_t n) noexcept {
    struct entry {
        const char* prefix;
        part_kind kind;
    };
    static constexpr entry table[] = {{"bone.", part_kind::bone},
                                      {"muscle.", part_kind::muscle},
                                      {"organ.", part_kind::organ},
                                      {"marker.", part_kind::marker}};
    for (const entry& e : table) {
        const std::size_t p = std::strlen(e.prefix);
        if (n >= p && std::memcmp(name, e.prefix, p) == 0) {
            k = e.kind;
            return true;
        }
    }
    return false;
}

// [[x, y, z, r], ...] or [[ax, ay, az, bx, by, bz, r], ...]: finite numbers,
// radius > 0.
inline status read_part_shapes(anatomy_part& part, const nlohmann::json& list, bool capsules, const char* node) {
    const char* what = capsules ? "capsules" : "spheres";
    const std::size_t want = capsules ? 7 : 4;
    if (!list.is_array())
        return status::error(errc::invalid_argument, "node '%s': extras pelt_part.%s must be an array", node, what);
    for (std::size_t i = 0; i < list.size(); ++i) {
        const nlohmann::json& e = list[i];
        if (!e.is_array() || e.size() != want)
            return status::error(errc::invalid_argument, "node '%s': extras pelt_part.%s[%zu] must be an array of %zu numbers",
                                 node, what, i, want);
        float v[7] = {};
        for (std::size_t c = 0; c < want; ++c) {
            if (!e[c].is_number())
                return status::error(errc::invalid_argument, "node '%s': extras pelt_part.%s[%zu][%zu] is not a number", node,
                                     what, i, c);
            v[c] = static_cast<float>(e[c].get<double>());
            if (!std::isfinite(v[c]))
                return status::error(errc::invalid_argument, "node '%s': extras pelt_part.%s[%zu][%zu] is not finite", node,
                                     what, i, c);
        }
        const float r = v[want - 1];
        if (!(r > 0.0f))
            return status::error(errc::invalid_argument, "node '%s': extras pelt_part.%s[%zu] has radius %g (must be > 0)",
                                 node, what, i, double(r));
        if (capsules) {
            capsule c;
            c.a = glm::vec3(v[0], v[1], v[2]);
            c.b = glm::vec3(v[3], v[4], v[5]);
            c.radius = r;
            part.capsules.push_back(c);
        } else {
            sphere s;
            s.center = glm::vec3(v[0], v[1], v[2]);
            s.radius = r;
            part.spheres.push_back(s);
        }
    }
    return {};
}

inline status apply_part_extras(anatomy_part& part, const std::string& extras, const char* node) {
    if (extras.empty()) return {};
    const nlohmann::json doc = nlohmann::json::parse(extras, nullptr, false);
    if (doc.is_discarded()) return status::error(errc::invalid_argument, "node '%s': extras are not valid JSON", node);
    if (!doc.is_object()) return {};
    const auto it = doc.find("pelt_part");
    if (it == doc.end()) return {};
    if (!it->is_object()) return status::error(errc::invalid_argument, "node '%s': extras pelt_part must be an object", node);
    for (auto f = it->begin(); f != it->end(); ++f) {
        const std::string& key = f.key();
        const nlohmann::json& v = f.value();
        if (key == "region" || key == "kind") {
            if (!v.is_string())
                return status::error(errc::invalid_argument, "node '%s': extras pelt_part.%s must be a string", node,
                                     key.c_str());
            const std::string& s = v.get_ref<const std::string&>();
            if (key == "region") {
                part.region.assign(s);
                if (part.region.truncated())
                    return status::error(errc::invalid_argument, "node '%s': region '%.40s...' is longer than %zu characters",
                                         node, s.c_str(), name_string::capacity);
            } else {
                const std::string prefixed = s + ".";
                if (!part_kind_from_prefix(part.kind, prefixed.data(), prefixed.size()))
                    return status::error(errc::invalid_argument,
                                         "node '%s': extras kind '%.40s' is not bone, muscle, organ or marker", node, s.c_str());
            }
        } else if (key == "spheres" || key == "capsules") {
            const bool caps = key == "capsules";
            if (caps)
                part.capsules.clear();
            else
                part.spheres.clear();
            status s = read_part_shapes(part, v, caps, node);
            if (!s) return s;
        }
        // Other keys are left for the caller (pelt writes none today).
    }
    return {};
}

}  // namespace detail

/// The anatomy parts of `s`, by node name (see the top of this file). Moves
/// the part meshes out of `s`. Errors name the node; a scene without any
/// anatomy node is an error (errc::invalid_argument) that says what names are
/// expected.
[[nodiscard]] inline result<anatomy> anatomy_from_scene(scene&& s, const context& ctx = default_context()) {
    anatomy out(ctx);
    for (scene_mesh& m : s.meshes) {
        anatomy_part part(ctx);
        if (!detail::part_kind_from_prefix(part.kind, m.name.data(), m.name.size())) continue;
        const char* node = m.name.c_str();
        part.name.assign(m.name);
        const std::size_t dot = m.name.find('.');
        part.region.assign(std::string_view(m.name).substr(dot + 1));
        if (part.name.truncated())
            return status::error(errc::invalid_argument, "node '%.40s...' has a name longer than %zu characters", node,
                                 name_string::capacity);
        status st = detail::apply_part_extras(part, m.extras_json, node);
        if (!st) return st;
        if (part.spheres.empty() && part.capsules.empty()) {
            part.mesh = std::move(m.mesh);
            part.mesh.uvs.clear();
            part.mesh.regions.clear();
            if (part.kind == part_kind::marker) {
                // A marker is a sphere: the one bounding its mesh.
                const aabb box = bounds(part.mesh);
                if (box.empty())
                    return status::error(errc::invalid_argument, "node '%s' is a marker without geometry or spheres", node);
                const glm::vec3 e = box.extent();
                sphere sp;
                sp.center = box.center();
                sp.radius = 0.5f * std::fmax(e.x, std::fmax(e.y, e.z));
                if (!(sp.radius > 0.0f))
                    return status::error(errc::invalid_argument, "node '%s' is a marker whose mesh has no extent", node);
                part.spheres.push_back(sp);
                part.mesh = pelt::mesh(ctx);
            } else if (part.mesh.positions.empty() || part.mesh.indices.empty()) {
                return status::error(errc::invalid_argument, "node '%s' is a %s without triangles, spheres or capsules", node,
                                     part_kind_name(part.kind));
            }
        }
        out.parts.push_back(std::move(part));
    }
    if (out.parts.empty())
        return status::error(errc::invalid_argument,
                             "the scene has no anatomy nodes (names starting with bone., muscle., organ. or marker.)");
    return out;
}

/// read_gltf + anatomy_from_scene; errors start with the path.
[[nodiscard]] inline result<anatomy> read_anatomy_gltf(const char* path, const read_options& o = {},
                                                       const context& ctx = default_context()) {
    read_options ro = o;
    ro.load_textures = false;  // anatomy needs no pixels
    auto sc = read_gltf(path, ro, ctx);
    if (!sc) return sc.error();
    auto a = anatomy_from_scene(std::move(*sc), ctx);
    if (!a) {
        status e = a.error();
        e.prepend(": ");
        e.prepend(path);
        return e;
    }
    return a;
}

PELT_NAMESPACE_END

#endif  // PELT_IO_GLTF_ANATOMY_HPP
