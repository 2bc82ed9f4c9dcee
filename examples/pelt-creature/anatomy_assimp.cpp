// pelt-creature anatomy from artists' files (FBX, DAE, OBJ, PLY, STL, glTF)
// through Debian's Assimp: a dependency of this command, never of the SDK.
//
// The file is untrusted: its size is checked before Assimp sees it, and the
// scene's counts and indices before anything is copied. Assimp catches its
// own exceptions and returns null with a message: exit code 2 with it.
//
// Part names: a node (or, for an unnamed node with one mesh, that mesh; for a
// file with one unnamed mesh, the file name) named by the convention of
// pelt/io/gltf_anatomy.hpp (bone., muscle., organ., marker.). The meshes of a
// part node's children that are not parts themselves belong to it.
//
// Units and axes, converted to meters with +y up and +z forward (pelt's
// frame): FBX carries UnitScaleFactor (centimeters per unit) and
// UpAxis / FrontAxis / CoordAxis with their signs, which Assimp passes on as
// scene metadata; Collada's <unit> and <up_axis> Assimp applies itself to the
// root node; glTF is meters and +y up; OBJ, PLY and STL have no unit: meters.
// --units M overrides the unit (meters per file unit).
//
// Then the conventions a mesh-only file needs: markers and eyeballs
// (organ.eye.*) are the spheres bounding their meshes, ear markers are not
// fitted (they shape the ear root only), and the mirror plane is fitted.
#include "anatomy_io.hpp"

#include <pelt/io/gltf_anatomy.hpp>

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace creature {

namespace {

constexpr unsigned long long max_file_bytes = 256ull << 20;
constexpr unsigned long long max_vertices = 20000000ull;

bool convention_name(const std::string& name) {
    for (const char* p : {"bone.", "muscle.", "organ.", "marker."})
        if (name.compare(0, std::strlen(p), p) == 0 && name.size() > std::strlen(p)) return true;
    return false;
}

bool meta_number(const aiScene* sc, const char* key, double& out) {
    if (!sc->mMetaData) return false;
    double d = 0.0;
    float f = 0.0f;
    int i = 0;
    if (sc->mMetaData->Get(key, d)) return out = d, std::isfinite(d);
    if (sc->mMetaData->Get(key, f)) return out = double(f), std::isfinite(f);
    if (sc->mMetaData->Get(key, i)) return out = double(i), true;
    return false;
}

aiVector3D axis_vector(double axis, double sign) {
    aiVector3D v(0, 0, 0);
    const int a = int(axis);
    if (a >= 0 && a <= 2) v[static_cast<unsigned>(a)] = sign < 0 ? -1.0f : 1.0f;
    return v;
}

// The file's frame to pelt's: FBX axes and unit from the metadata; the
// --units override for every format.
aiMatrix4x4 file_frame(const aiScene* sc, bool fbx, float units, std::string& note) {
    aiMatrix4x4 rot;
    double meters = 1.0, unit = 0.0;
    if (fbx && meta_number(sc, "UnitScaleFactor", unit) && unit > 0.0 && unit < 1e6) {
        meters = unit / 100.0;
        char buf[64];
        std::snprintf(buf, sizeof(buf), "%g m per unit", meters);
        note = buf;
    }
    if (units > 0.0f) {
        meters = double(units);
        char buf[64];
        std::snprintf(buf, sizeof(buf), "%g m per unit (--units)", meters);
        note = buf;
    }
    double up = 1, up_sign = 1, front = 2, front_sign = 1, coord = 0, coord_sign = 1;
    if (fbx && meta_number(sc, "UpAxis", up) && meta_number(sc, "UpAxisSign", up_sign) &&
        meta_number(sc, "FrontAxis", front) && meta_number(sc, "FrontAxisSign", front_sign) &&
        meta_number(sc, "CoordAxis", coord) && meta_number(sc, "CoordAxisSign", coord_sign)) {
        const aiVector3D x = axis_vector(coord, coord_sign), y = axis_vector(up, up_sign), z = axis_vector(front, front_sign);
        if ((x ^ y).Length() > 0.5f && (y ^ z).Length() > 0.5f && (x ^ z).Length() > 0.5f) {
            // Rows: pelt's axes in the file's.
            rot = aiMatrix4x4(x.x, x.y, x.z, 0, y.x, y.y, y.z, 0, z.x, z.y, z.z, 0, 0, 0, 0, 1);
            char buf[96];
            std::snprintf(buf, sizeof(buf), ", up %c%c, front %c%c", up_sign < 0 ? '-' : '+', "XYZ"[int(up) % 3],
                          front_sign < 0 ? '-' : '+', "XYZ"[int(front) % 3]);
            note += buf;
        }
    }
    aiMatrix4x4 s;
    aiMatrix4x4::Scaling(aiVector3D(float(meters)), s);
    return s * rot;
}

struct collector {
    const aiScene* sc;
    pelt::scene& out;
    const pelt::context& ctx;
    const std::string& path;
    std::string& error;
    unsigned long long vertices = 0;

    bool mesh_into(pelt::mesh& dst, const aiMesh* am, const aiMatrix4x4& world) {
        if (!am || !(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) return true;  // points and lines
        if (!am->mVertices && am->mNumVertices) {
            error = path + ": mesh '" + am->mName.C_Str() + "' has no vertex array";
            return false;
        }
        vertices += am->mNumVertices;
        if (vertices > max_vertices) {
            error = path + ": more than " + std::to_string(max_vertices) + " vertices";
            return false;
        }
        if (dst.positions.size() + am->mNumVertices > 0xFFFFFFFFull) {
            error = path + ": a part has more than 2^32 vertices";
            return false;
        }
        const std::uint32_t base = static_cast<std::uint32_t>(dst.positions.size());
        for (unsigned v = 0; v < am->mNumVertices; ++v) {
            const aiVector3D p = world * am->mVertices[v];
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
                error = path + ": mesh '" + am->mName.C_Str() + "' has a NaN or infinite vertex";
                return false;
            }
            dst.positions.push_back(glm::vec3(p.x, p.y, p.z));
        }
        for (unsigned f = 0; f < am->mNumFaces; ++f) {
            const aiFace& face = am->mFaces[f];
            if (face.mNumIndices != 3 || !face.mIndices) continue;
            for (unsigned k = 0; k < 3; ++k) {
                if (face.mIndices[k] >= am->mNumVertices) {
                    error = path + ": mesh '" + am->mName.C_Str() + "' face " + std::to_string(f) + " indexes past its vertices";
                    return false;
                }
                dst.indices.push_back(base + face.mIndices[k]);
            }
        }
        return true;
    }

    bool walk(const aiNode* node, const aiMatrix4x4& parent, int into, int depth) {
        if (depth > 256) {
            error = path + ": the node hierarchy is deeper than 256";
            return false;
        }
        const aiMatrix4x4 world = parent * node->mTransformation;
        std::string name = node->mName.C_Str();
        // Mesh names stand in for unnamed nodes (OBJ groups, STL solids).
        if (!convention_name(name) && node->mNumMeshes == 1 && node->mMeshes && node->mMeshes[0] < sc->mNumMeshes)
            name = sc->mMeshes[node->mMeshes[0]]->mName.C_Str();
        int target = into;
        // Assimp's FBX pivot helpers ("bone.skull_$AssimpFbx$_Translation") are transforms, not parts.
        if (convention_name(name) && name.find("$AssimpFbx$") == std::string::npos) {
            for (const pelt::scene_mesh& m : out.meshes)
                if (m.name == name) {
                    error = path + ": two nodes are named '" + name + "'";
                    return false;
                }
            pelt::scene_mesh m(ctx);
            m.name = name;
            out.meshes.push_back(std::move(m));
            target = int(out.meshes.size()) - 1;
        }
        for (unsigned i = 0; i < node->mNumMeshes; ++i) {
            if (!node->mMeshes || node->mMeshes[i] >= sc->mNumMeshes) {
                error = path + ": node '" + name + "' names a mesh the file does not have";
                return false;
            }
            if (target >= 0 && !mesh_into(out.meshes[std::size_t(target)].mesh, sc->mMeshes[node->mMeshes[i]], world))
                return false;
        }
        for (unsigned c = 0; c < node->mNumChildren; ++c) {
            if (!node->mChildren || !node->mChildren[c]) continue;
            if (!walk(node->mChildren[c], world, target, depth + 1)) return false;
        }
        return true;
    }
};

std::string stem_of(const std::string& path) {
    const std::size_t slash = path.rfind('/');
    std::string s = slash == std::string::npos ? path : path.substr(slash + 1);
    const std::size_t dot = s.rfind('.');
    return dot == std::string::npos ? s : s.substr(0, dot);
}

bool ends_with_ci(const std::string& s, const char* suffix) {
    const std::size_t n = std::strlen(suffix);
    if (s.size() < n) return false;
    for (std::size_t i = 0; i < n; ++i) {
        char c = s[s.size() - n + i];
        if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
        if (c != suffix[i]) return false;
    }
    return true;
}

}  // namespace

bool load_anatomy_assimp(pelt::anatomy& out, const std::string& path, float units, const pelt::context& ctx,
                         std::string& error, std::string& note) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
        error = "--anatomy " + path + ": not a readable file";
        return false;
    }
    if (static_cast<unsigned long long>(st.st_size) > max_file_bytes) {
        error = "--anatomy " + path + ": " + std::to_string(static_cast<unsigned long long>(st.st_size)) +
                " bytes, more than the 256 MiB an anatomy file may have";
        return false;
    }
    if (st.st_size == 0) {
        error = "--anatomy " + path + ": the file is empty";
        return false;
    }
    Assimp::Importer importer;
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_USE_COLLADA_NAMES, true);
    importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
    const aiScene* sc = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                                    aiProcess_SortByPType | aiProcess_ValidateDataStructure);
    if (!sc || !sc->mRootNode || (sc->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
        const char* why = importer.GetErrorString();
        error = path + ": Assimp cannot read it: " + (why && *why ? why : "the scene is incomplete");
        return false;
    }
    if (sc->mNumMeshes && !sc->mMeshes) {
        error = path + ": the scene lists meshes it does not hold";
        return false;
    }
    const aiMatrix4x4 frame = file_frame(sc, ends_with_ci(path, ".fbx"), units, note);
    pelt::scene parts(ctx);
    collector c{sc, parts, ctx, path, error};
    if (!c.walk(sc->mRootNode, frame, -1, 0)) return false;
    if (parts.meshes.empty() && sc->mNumMeshes > 0 && convention_name(stem_of(path))) {
        // One unnamed object (PLY, STL): the file name is the part name.
        pelt::scene_mesh m(ctx);
        m.name = stem_of(path);
        for (unsigned k = 0; k < sc->mNumMeshes; ++k)
            if (!c.mesh_into(m.mesh, sc->mMeshes[k], frame)) return false;
        parts.meshes.push_back(std::move(m));
    }
    auto a = pelt::anatomy_from_scene(std::move(parts), ctx);
    if (!a) {
        error = path + ": " + a.error().message() + " (see docs/recipes.md for the part names)";
        return false;
    }
    out = std::move(*a);
    for (pelt::anatomy_part& p : out.parts) {
        const std::string name(p.name.data(), p.name.size());
        if (p.kind == pelt::part_kind::organ && name.compare(0, 10, "organ.eye.") == 0 && p.spheres.empty()) {
            const pelt::aabb box = pelt::bounds(p.mesh);
            pelt::sphere s;
            s.center = box.center();
            s.radius = 0.5f * std::max(box.extent().x, std::max(box.extent().y, box.extent().z));
            if (!(s.radius > 0.0f)) {
                error = path + ": part '" + name + "' is an eye whose mesh has no extent";
                return false;
            }
            p.spheres.push_back(s);
            p.mesh = pelt::mesh(ctx);
        }
        if (p.kind == pelt::part_kind::marker && name.compare(0, 11, "marker.ear.") == 0) p.fit = false;
    }
    out.unit_scale = 1.0f;
    auto plane = pelt::fit_mirror_plane(out);
    if (!plane) {
        error = path + ": " + plane.error().message();
        return false;
    }
    out.plane = *plane;
    return true;
}

}  // namespace creature
