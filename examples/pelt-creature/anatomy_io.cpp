// pelt-creature anatomy files, BVH and scene assembly.
#include "anatomy_io.hpp"
#include "report.hpp"

#include <pelt/io/gltf_anatomy.hpp>
#include <pelt/io/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace creature {

namespace {

using pelt::detail::json_document;
using pelt::detail::json_node;
using pelt::detail::json_type;
constexpr std::uint32_t json_end = 0xFFFFFFFFu;

std::string at(const json_node& n) {
    return "line " + std::to_string(n.line) + " column " + std::to_string(n.column);
}

bool read_text(std::string& out, const std::string& path, std::string& error) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) {
        error = "cannot open " + path + ": " + std::strerror(errno);
        return false;
    }
    char buf[65536];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) {
        out.append(buf, n);
        if (out.size() > (std::size_t(1) << 28)) {
            std::fclose(f);
            error = path + " is larger than 256 MiB";
            return false;
        }
    }
    const bool bad = std::ferror(f) != 0;
    std::fclose(f);
    if (bad) error = "error reading " + path;
    return !bad;
}

bool numbers(std::vector<double>& out, const json_document& doc, const json_node& n, std::size_t want,
             const std::string& what, std::string& error) {
    out.clear();
    if (n.type != json_type::array) {
        error = what + " (" + at(n) + ") must be an array of " + std::to_string(want) + " numbers";
        return false;
    }
    for (std::uint32_t c = n.first; c != json_end; c = doc.node(c).next) {
        const json_node& e = doc.node(c);
        if (e.type != json_type::number || !std::isfinite(e.number)) {
            error = what + " (" + at(e) + ") must contain only finite numbers";
            return false;
        }
        out.push_back(e.number);
    }
    if (out.size() != want) {
        error = what + " (" + at(n) + ") has " + std::to_string(out.size()) + " numbers, " + std::to_string(want) +
                " are needed";
        return false;
    }
    return true;
}

bool kind_from_name(pelt::part_kind& k, const std::string& name) {
    struct entry {
        const char* prefix;
        pelt::part_kind kind;
    };
    static const entry table[] = {{"bone.", pelt::part_kind::bone},
                                  {"muscle.", pelt::part_kind::muscle},
                                  {"organ.", pelt::part_kind::organ},
                                  {"marker.", pelt::part_kind::marker}};
    for (const entry& e : table) {
        if (name.compare(0, std::strlen(e.prefix), e.prefix) == 0) {
            k = e.kind;
            return true;
        }
    }
    return false;
}

bool kind_from_word(pelt::part_kind& k, const std::string& w) {
    return kind_from_name(k, w + ".");
}

std::string region_from_name(const std::string& name) {
    const std::size_t dot = name.find('.');
    return dot == std::string::npos ? name : name.substr(dot + 1);
}

std::string resolve(const std::string& base_file, const std::string& rel) {
    if (!rel.empty() && rel[0] == '/') return rel;
    const std::size_t slash = base_file.rfind('/');
    return slash == std::string::npos ? rel : base_file.substr(0, slash + 1) + rel;
}

bool ends_with(const std::string& s, const char* suffix) {
    const std::size_t n = std::strlen(suffix);
    if (s.size() < n) return false;
    for (std::size_t i = 0; i < n; ++i)
        if (static_cast<char>(s[s.size() - n + i] | 0x20) != suffix[i]) return false;
    return true;
}

bool read_mesh_file(pelt::mesh& out, const std::string& path, const pelt::context& ctx, std::string& error) {
    if (ends_with(path, ".off")) {
        auto m = pelt::read_off(path.c_str(), {}, ctx);
        if (!m) {
            error = m.error().message();  // names the file
            return false;
        }
        out = std::move(*m);
        return true;
    }
    if (ends_with(path, ".obj")) {
        auto m = pelt::read_obj(path.c_str(), {}, ctx);
        if (!m) {
            error = m.error().message();  // names the file
            return false;
        }
        out = std::move(*m);
        return true;
    }
    error = path + ": part meshes must be .off or .obj files";
    return false;
}

// Spheres and capsules of a part from JSON arrays [[x,y,z,r], ...] / [[ax,ay,az,bx,by,bz,r], ...].
bool read_shapes(pelt::anatomy_part& p, const json_document& doc, const json_node& n, bool capsules,
                 const std::string& what, std::string& error) {
    if (n.type != json_type::array) {
        error = what + " (" + at(n) + ") must be an array";
        return false;
    }
    std::vector<double> v;
    for (std::uint32_t c = n.first; c != json_end; c = doc.node(c).next) {
        if (!numbers(v, doc, doc.node(c), capsules ? 7 : 4, what + " entry", error)) return false;
        if (capsules) {
            pelt::capsule cap;
            cap.a = glm::vec3(float(v[0]), float(v[1]), float(v[2]));
            cap.b = glm::vec3(float(v[3]), float(v[4]), float(v[5]));
            cap.radius = float(v[6]);
            p.capsules.push_back(cap);
        } else {
            pelt::sphere s;
            s.center = glm::vec3(float(v[0]), float(v[1]), float(v[2]));
            s.radius = float(v[3]);
            p.spheres.push_back(s);
        }
    }
    return true;
}

bool load_anatomy_json(pelt::anatomy& out, const std::string& path, const pelt::context& ctx, std::string& error) {
    std::string text;
    if (!read_text(text, path, error)) return false;
    json_document doc(ctx);
    pelt::status s = doc.parse(text.data(), text.size());
    if (!s.ok()) {
        error = path + ": " + s.message();
        return false;
    }
    const json_node& root = doc.node(doc.root());
    if (root.type != json_type::object) {
        error = path + ": an anatomy file is a JSON object with \"parts\"";
        return false;
    }
    bool have_parts = false;
    for (std::uint32_t c = root.first; c != json_end; c = doc.node(c).next) {
        const json_node& n = doc.node(c);
        const std::string key = doc.key_of(n);
        if (key == "unit_scale") {
            if (n.type != json_type::number || !(n.number > 0) || !std::isfinite(n.number)) {
                error = path + ": unit_scale (" + at(n) + ") must be a positive number of meters per unit";
                return false;
            }
            out.unit_scale = float(n.number);
        } else if (key == "mirror_plane") {
            if (n.type != json_type::object) {
                error = path + ": mirror_plane (" + at(n) + ") must be {\"normal\": [x,y,z], \"offset\": d}";
                return false;
            }
            for (std::uint32_t m = n.first; m != json_end; m = doc.node(m).next) {
                const json_node& f = doc.node(m);
                std::vector<double> v;
                if (doc.key_is(f, "normal")) {
                    if (!numbers(v, doc, f, 3, path + ": mirror_plane.normal", error)) return false;
                    out.plane.normal = glm::vec3(float(v[0]), float(v[1]), float(v[2]));
                } else if (doc.key_is(f, "offset") && f.type == json_type::number) {
                    out.plane.offset = float(f.number);
                } else {
                    error = path + ": mirror_plane." + doc.key_of(f) + " (" + at(f) + ") is not a field (normal, offset)";
                    return false;
                }
            }
        } else if (key == "parts") {
            if (n.type != json_type::array) {
                error = path + ": parts (" + at(n) + ") must be an array of part objects";
                return false;
            }
            have_parts = true;
            std::size_t index = 0;
            for (std::uint32_t pc = n.first; pc != json_end; pc = doc.node(pc).next, ++index) {
                const json_node& pn = doc.node(pc);
                const std::string what = path + ": part " + std::to_string(index);
                if (pn.type != json_type::object) {
                    error = what + " (" + at(pn) + ") must be an object";
                    return false;
                }
                pelt::anatomy_part part(ctx);
                bool kind_set = false;
                for (std::uint32_t fc = pn.first; fc != json_end; fc = doc.node(fc).next) {
                    const json_node& f = doc.node(fc);
                    const std::string fk = doc.key_of(f);
                    if ((fk == "name" || fk == "region" || fk == "kind" || fk == "mesh") && f.type != json_type::string) {
                        error = what + " field '" + fk + "' (" + at(f) + ") must be a string";
                        return false;
                    }
                    if (fk == "name") {
                        part.name = doc.string_of(f);
                    } else if (fk == "region") {
                        part.region = doc.string_of(f);
                    } else if (fk == "kind") {
                        if (!kind_from_word(part.kind, doc.string_of(f))) {
                            error = what + " kind '" + doc.string_of(f) + "' must be bone, muscle, organ or marker";
                            return false;
                        }
                        kind_set = true;
                    } else if (fk == "mesh") {
                        if (!read_mesh_file(part.mesh, resolve(path, doc.string_of(f)), ctx, error)) {
                            error = what + ": " + error;
                            return false;
                        }
                    } else if (fk == "spheres") {
                        if (!read_shapes(part, doc, f, false, what + " spheres", error)) return false;
                    } else if (fk == "capsules") {
                        if (!read_shapes(part, doc, f, true, what + " capsules", error)) return false;
                    } else {
                        error = what + ": '" + fk + "' (" + at(f) +
                                ") is not a part field (name, kind, region, mesh, spheres, capsules)";
                        return false;
                    }
                }
                if (part.name.empty()) {
                    error = what + " has no name";
                    return false;
                }
                if (!kind_set && !kind_from_name(part.kind, part.name)) {
                    error = what + " '" + std::string(part.name) + "': give a kind, or name it bone.*, muscle.*, organ.* or marker.*";
                    return false;
                }
                if (part.region.empty()) part.region = region_from_name(part.name);
                out.parts.push_back(std::move(part));
            }
        } else {
            error = path + ": '" + key + "' (" + at(n) + ") is not an anatomy field (unit_scale, mirror_plane, parts)";
            return false;
        }
    }
    if (!have_parts) {
        error = path + ": no \"parts\" array";
        return false;
    }
    return true;
}

bool load_anatomy_gltf(pelt::anatomy& out, const std::string& path, const pelt::context& ctx, std::string& error) {
    auto a = pelt::read_anatomy_gltf(path.c_str(), {}, ctx);  // the node-name convention, in the library
    if (!a) {
        error = a.error().message();  // names the file and the node
        return false;
    }
    out = std::move(*a);
    return true;
}

}  // namespace

bool load_anatomy(pelt::anatomy& out, const std::string& path, float units, const pelt::context& ctx, std::string& error,
                  std::string& note) {
    out = pelt::anatomy(ctx);
    bool ok = false;
    if (ends_with(path, ".json")) {
        ok = load_anatomy_json(out, path, ctx, error);
    } else if (ends_with(path, ".glb") || ends_with(path, ".gltf")) {
        ok = load_anatomy_gltf(out, path, ctx, error);
    } else if (ends_with(path, ".fbx") || ends_with(path, ".dae") || ends_with(path, ".obj") || ends_with(path, ".ply") ||
               ends_with(path, ".stl") || ends_with(path, ".FBX") || ends_with(path, ".DAE") || ends_with(path, ".OBJ") ||
               ends_with(path, ".PLY") || ends_with(path, ".STL")) {
#if PELT_CREATURE_HAVE_ASSIMP
        return load_anatomy_assimp(out, path, units, ctx, error, note);  // converted to meters there
#else
        error = "--anatomy " + path + ": this build of pelt-creature reads FBX, DAE, OBJ, PLY and STL through Assimp, "
                "which was not found when it was built (Debian: libassimp-dev)";
        return false;
#endif
    } else {
        error = "--anatomy " + path + ": expected a .glb, .gltf, .fbx, .dae, .obj, .ply, .stl or .json file";
        return false;
    }
    if (ok && units > 0.0f) {
        out.unit_scale = units;
        note = "--units: " + std::to_string(units) + " m per unit";
    }
    return ok;
}

namespace {

// A sphere or capsule as triangles, for writing the anatomy.
void append_mesh(pelt::mesh& dst, const pelt::mesh& src, const glm::vec3& scale, const glm::vec3& offset) {
    const std::uint32_t base = static_cast<std::uint32_t>(dst.positions.size());
    for (std::size_t i = 0; i < src.positions.size(); ++i) {
        dst.positions.push_back(src.positions[i] * scale + offset);
        dst.normals.push_back(src.normals.empty() ? glm::vec3(0, 1, 0) : src.normals[i]);
    }
    for (std::uint32_t i : src.indices) dst.indices.push_back(base + i);
}

void append_capsule(pelt::mesh& dst, const pelt::capsule& c, int sides, int rings) {
    const glm::vec3 axis = c.b - c.a;
    const float len = glm::length(axis);
    const glm::vec3 z = len > 1e-12f ? axis / len : glm::vec3(0, 1, 0);
    const glm::vec3 x = glm::normalize(std::fabs(z.x) < 0.9f ? glm::cross(z, glm::vec3(1, 0, 0)) : glm::cross(z, glm::vec3(0, 1, 0)));
    const glm::vec3 y = glm::cross(z, x);
    const std::uint32_t base = static_cast<std::uint32_t>(dst.positions.size());
    // Rings from the a pole to the b pole: hemisphere at a, hemisphere at b.
    const int total = 2 * rings + 2;
    for (int r = 0; r < total; ++r) {
        const bool top = r > rings;
        const int k = top ? r - 1 : r;
        const float phi = -0.5f * 3.14159265f + 3.14159265f * float(k) / float(2 * rings);
        const glm::vec3 center = top ? c.b : c.a;
        for (int s = 0; s < sides; ++s) {
            const float th = 2.0f * 3.14159265f * float(s) / float(sides);
            const glm::vec3 n = std::cos(phi) * (std::cos(th) * x + std::sin(th) * y) + std::sin(phi) * z;
            dst.positions.push_back(center + c.radius * n);
            dst.normals.push_back(n);
        }
    }
    for (int r = 0; r + 1 < total; ++r)
        for (int s = 0; s < sides; ++s) {
            const std::uint32_t a0 = base + std::uint32_t(r * sides + s), a1 = base + std::uint32_t(r * sides + (s + 1) % sides);
            const std::uint32_t b0 = a0 + std::uint32_t(sides), b1 = a1 + std::uint32_t(sides);
            const std::uint32_t t[6] = {a0, a1, b1, a0, b1, b0};
            dst.indices.insert(dst.indices.end(), t, t + 6);
        }
}

std::string part_extras(const pelt::anatomy_part& p) {
    std::string e = "{\"pelt_part\":{\"kind\":\"" + std::string(pelt::part_kind_name(p.kind)) + "\",\"region\":" +
                    json_escape(p.region);
    char buf[256];
    if (!p.spheres.empty()) {
        e += ",\"spheres\":[";
        for (std::size_t i = 0; i < p.spheres.size(); ++i) {
            const pelt::sphere& s = p.spheres[i];
            std::snprintf(buf, sizeof(buf), "%s[%.9g,%.9g,%.9g,%.9g]", i ? "," : "", double(s.center.x),
                          double(s.center.y), double(s.center.z), double(s.radius));
            e += buf;
        }
        e += "]";
    }
    if (!p.capsules.empty()) {
        e += ",\"capsules\":[";
        for (std::size_t i = 0; i < p.capsules.size(); ++i) {
            const pelt::capsule& c = p.capsules[i];
            std::snprintf(buf, sizeof(buf), "%s[%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g]", i ? "," : "", double(c.a.x),
                          double(c.a.y), double(c.a.z), double(c.b.x), double(c.b.y), double(c.b.z), double(c.radius));
            e += buf;
        }
        e += "]";
    }
    return e + "}}";
}

int add_material(pelt::scene& sc, const char* name, glm::vec4 color, float roughness) {
    pelt::material m;
    m.name = name;
    m.base_color = color;
    m.roughness = roughness;
    sc.materials.push_back(m);
    return static_cast<int>(sc.materials.size() - 1);
}

/// A material whose base colour is `texture` (appended to the scene's textures).
int add_textured_material(pelt::scene& sc, const char* name, const pelt::image_rgba8& texture, float roughness) {
    const int m = add_material(sc, name, glm::vec4(1.0f), roughness);
    sc.materials[std::size_t(m)].base_color_texture = static_cast<int>(sc.textures.size());
    sc.textures.push_back(texture);
    return m;
}

}  // namespace

bool assemble_scene(pelt::scene& sc, const scene_inputs& in, const pelt::context& ctx, std::string& error) {
    const options& o = in.o;
    // skin
    {
        pelt::material m;
        m.name = "skin";
        m.base_color = glm::vec4(0.80f, 0.62f, 0.52f, 1.0f);
        m.roughness = 0.7f;
        if (in.skin_color) {
            sc.textures.push_back(*in.skin_color);
            m.base_color_texture = static_cast<int>(sc.textures.size() - 1);
            m.base_color = glm::vec4(1.0f);
        }
        sc.materials.push_back(m);
        pelt::scene_mesh sm(ctx);
        sm.name = "skin";
        sm.mesh = in.skin;
        sm.material = static_cast<int>(sc.materials.size() - 1);
        sc.meshes.push_back(std::move(sm));
    }
    if (in.lips) {
        pelt::scene_mesh sm(ctx);
        sm.name = "lips";
        sm.mesh = *in.lips;
        // Pigmented, creased outside and wet inside (make_lip_texture): a
        // little glossier than the skin.
        sm.material = in.lip_texture ? add_textured_material(sc, "lips", *in.lip_texture, 0.4f)
                                     : add_material(sc, "lips", glm::vec4(0.18f, 0.10f, 0.10f, 1.0f), 0.45f);
        sc.meshes.push_back(std::move(sm));
    }
    if (in.eye_l && in.eye_r && in.eye_texture) {
        // Glossy (the wet highlight), one procedural texture for both; the
        // extras give each ball's pivot so an engine can turn it.
        const int eye_material = add_textured_material(sc, "eye", *in.eye_texture, 0.08f);
        for (const pelt::eye_part* e : {in.eye_l, in.eye_r}) {
            pelt::scene_mesh sm(ctx);
            sm.name = e == in.eye_l ? "eye.L" : "eye.R";
            sm.mesh = e->ball_mesh;
            sm.material = eye_material;
            char buf[256];
            std::snprintf(buf, sizeof(buf), "{\"pelt_eye\":{\"center\":[%.7g,%.7g,%.7g],\"radius\":%.7g,\"gaze\":[%.5g,%.5g,%.5g]}}",
                          double(e->ball.center.x), double(e->ball.center.y), double(e->ball.center.z),
                          double(e->ball.radius), double(e->gaze.x), double(e->gaze.y), double(e->gaze.z));
            sm.extras_json = buf;
            sc.meshes.push_back(std::move(sm));
        }
    }
    if (in.mouth_cavity) {
        pelt::material m;
        m.name = "mouth.interior";
        m.base_color = glm::vec4(0.30f, 0.07f, 0.08f, 1.0f);
        m.roughness = 0.5f;
        m.double_sided = true;
        sc.materials.push_back(m);
        pelt::scene_mesh sm(ctx);
        sm.name = "mouth.interior";
        sm.mesh = *in.mouth_cavity;
        sm.mesh.uvs.clear();
        sm.material = static_cast<int>(sc.materials.size() - 1);
        sc.meshes.push_back(std::move(sm));
        if (in.teeth && !in.teeth->indices.empty()) {
            pelt::scene_mesh t(ctx);
            t.name = "teeth";
            t.mesh = *in.teeth;
            t.material = add_material(sc, "teeth", glm::vec4(0.92f, 0.89f, 0.80f, 1.0f), 0.3f);
            sc.meshes.push_back(std::move(t));
        }
        if (in.tongue && !in.tongue->indices.empty()) {
            pelt::scene_mesh t(ctx);
            t.name = "tongue";
            t.mesh = *in.tongue;
            t.material = add_material(sc, "tongue", glm::vec4(0.72f, 0.30f, 0.32f, 1.0f), 0.35f);
            sc.meshes.push_back(std::move(t));
        }
    }
    if (in.shells && in.fur) {
        // pelt's fur-to-glTF: one shared strand map, each shell an alpha-mask material cut at its threshold.
        pelt::fur_gltf_options fo;
        fo.fins_visible = true;
        auto r = pelt::add_fur_to_scene(sc, in.skin, *in.shells, *in.fur, in.fins, in.fins ? in.fin_texture : nullptr, fo, ctx);
        if (!r) {
            error = std::string("fur: ") + r.error().message();
            return false;
        }
        for (std::size_t i = r->first_mesh; i < r->first_mesh + r->mesh_count; ++i) sc.meshes[i].mesh.regions.clear();
    }
    if (o.include_anatomy) {
        const int bone = add_material(sc, "bone", glm::vec4(0.89f, 0.85f, 0.74f, 1.0f), 0.6f);
        const int muscle = add_material(sc, "muscle", glm::vec4(0.62f, 0.16f, 0.14f, 1.0f), 0.5f);
        const int organ = add_material(sc, "organ", glm::vec4(0.90f, 0.90f, 0.86f, 1.0f), 0.2f);
        const int marker = add_material(sc, "marker", glm::vec4(0.95f, 0.80f, 0.15f, 1.0f), 0.5f);
        auto ico = pelt::make_icosphere(2, ctx);
        if (!ico) {
            error = ico.error().message();
            return false;
        }
        for (const pelt::anatomy_part& p : in.anatomy.parts) {
            pelt::scene_mesh sm(ctx);
            sm.name = p.name;
            if (!p.mesh.indices.empty()) {
                sm.mesh = p.mesh;
                sm.mesh.uvs.clear();
                sm.mesh.regions.clear();
                if (sm.mesh.normals.size() != sm.mesh.positions.size()) {
                    pelt::status s = pelt::compute_vertex_normals(sm.mesh, ctx);
                    if (!s.ok()) {
                        error = "part '" + std::string(p.name) + "': " + s.message();
                        return false;
                    }
                }
            }
            for (const pelt::sphere& s : p.spheres) append_mesh(sm.mesh, *ico, glm::vec3(s.radius), s.center);
            for (const pelt::capsule& c : p.capsules) append_capsule(sm.mesh, c, 12, 4);
            if (sm.mesh.indices.empty()) continue;
            switch (p.kind) {
                case pelt::part_kind::bone: sm.material = bone; break;
                case pelt::part_kind::muscle: sm.material = muscle; break;
                case pelt::part_kind::organ: sm.material = organ; break;
                case pelt::part_kind::marker: sm.material = marker; break;
            }
            sm.extras_json = part_extras(p);
            sc.meshes.push_back(std::move(sm));
        }
    }
    char extras[512];
    std::snprintf(extras, sizeof(extras),
                  "{\"pelt\":{\"generator\":\"pelt-creature %s\",\"front\":[0,0,1],\"up\":[0,1,0],\"unit_scale\":%.7g,"
                  "\"seed\":%llu%s",
                  PELT_VERSION_STRING, double(in.anatomy.unit_scale), static_cast<unsigned long long>(o.seed),
                  "");
    std::string e = extras;
    if (in.shells) {
        std::snprintf(extras, sizeof(extras), ",\"fur\":{\"layers\":%zu,\"length\":%.7g}", in.shells->layer_count(),
                      double(in.shells->length));
        e += extras;
    }
    // The wrinkle runtime's set-up: the web viewer redraws the color map live from it.
    if (in.wrinkles) {
        wrinkle_desc::description d = in.wrinkles->description;
        d.base_texture = static_cast<int>(sc.textures.size());
        sc.textures.push_back(in.wrinkles->base);
        d.stamp_texture = static_cast<int>(sc.textures.size());
        sc.textures.push_back(in.wrinkles->stamps);
        std::string maps;
        if (!in.wrinkles->maps.heights.empty()) {
            maps = wrinkle_desc::maps_json(in.wrinkles->maps, static_cast<int>(sc.textures.size()));
            for (const pelt::image_rgba8& h : in.wrinkles->maps.heights) sc.textures.push_back(h);
            sc.textures.push_back(in.wrinkles->maps.masks);
        }
        e += ",\"wrinkles\":" + wrinkle_desc::to_json(d, named_expressions_json(), maps);
    }
    sc.extras_json = e + "}}";
    return true;
}

}  // namespace creature
