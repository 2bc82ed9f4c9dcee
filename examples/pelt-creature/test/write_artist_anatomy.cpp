// Test setup: the built-in creature's anatomy as an artist's file, written by
// Assimp's exporter the way a modelling tool writes it: one mesh object per
// part, named by the convention (bone.skull, organ.eye.L, marker.neck.0, ...),
// no pelt extras (eyes, markers and muscles are plain meshes), in the tool's
// own unit and axes.
//
//   write_artist_anatomy OUT.dae   Z up, centimeters (<up_axis>Z_UP, <unit meter="0.01">)
//   write_artist_anatomy OUT.fbx   Y up, centimeters (ASCII FBX, UnitScaleFactor 1: Assimp 5.2.5 cannot read its own binary FBX back)
#include <pelt/pelt.hpp>

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

void add_sphere(std::vector<glm::vec3>& v, std::vector<unsigned>& t, glm::vec3 c, float r) {
    const int rings = 10, seg = 16;
    const unsigned base = unsigned(v.size());
    for (int i = 0; i <= rings; ++i)
        for (int j = 0; j < seg; ++j) {
            const float th = 3.14159265f * float(i) / rings, ph = 6.2831853f * float(j) / seg;
            v.push_back(c + r * glm::vec3(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)));
        }
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < seg; ++j) {
            const unsigned a = base + unsigned(i * seg + j), b = base + unsigned(i * seg + (j + 1) % seg);
            const unsigned c2 = a + unsigned(seg), d = b + unsigned(seg);
            t.insert(t.end(), {a, c2, b, b, c2, d});
        }
}

void add_capsule(std::vector<glm::vec3>& v, std::vector<unsigned>& t, const pelt::capsule& c) {
    // A chain of spheres along the axis stands in for the capsule (an artist's muscle mesh).
    const int n = std::max(2, int(glm::length(c.b - c.a) / c.radius) + 1);
    for (int k = 0; k <= n; ++k) add_sphere(v, t, c.a + (float(k) / float(n)) * (c.b - c.a), c.radius);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: write_artist_anatomy OUT.dae|OUT.fbx\n");
        return 1;
    }
    const std::string out = argv[1];
    const bool dae = out.size() > 4 && out.compare(out.size() - 4, 4, ".dae") == 0;
    auto a = pelt::make_builtin_creature(pelt::creature_params{});
    if (!a) return 1;
    // pelt's frame (meters, +y up, +z forward) to the tool's: centimeters; Z up, -Y forward (DAE) or Y up (FBX).
    auto to_file = [&](glm::vec3 p) { return dae ? 100.0f * glm::vec3(p.x, -p.z, p.y) : 100.0f * p; };

    aiScene sc;
    sc.mRootNode = new aiNode("root");
    sc.mNumMaterials = 1;
    sc.mMaterials = new aiMaterial*[1]{new aiMaterial()};
    sc.mNumMeshes = unsigned(a->parts.size());
    sc.mMeshes = new aiMesh*[sc.mNumMeshes];
    sc.mRootNode->mNumChildren = sc.mNumMeshes;
    sc.mRootNode->mChildren = new aiNode*[sc.mNumMeshes];
    for (std::size_t i = 0; i < a->parts.size(); ++i) {
        const pelt::anatomy_part& p = a->parts[i];
        std::vector<glm::vec3> v;
        std::vector<unsigned> t;
        for (const glm::vec3& q : p.mesh.positions) v.push_back(q);
        t.assign(p.mesh.indices.begin(), p.mesh.indices.end());
        for (const pelt::sphere& s : p.spheres) add_sphere(v, t, s.center, s.radius);
        for (const pelt::capsule& c : p.capsules) add_capsule(v, t, c);
        aiMesh* m = new aiMesh();
        m->mName = aiString(p.name.c_str());
        m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
        m->mMaterialIndex = 0;
        m->mNumVertices = unsigned(v.size());
        m->mVertices = new aiVector3D[v.size()];
        for (std::size_t k = 0; k < v.size(); ++k) {
            const glm::vec3 q = to_file(v[k]);
            m->mVertices[k] = aiVector3D(q.x, q.y, q.z);
        }
        m->mNumFaces = unsigned(t.size() / 3);
        m->mFaces = new aiFace[m->mNumFaces];
        for (unsigned f = 0; f < m->mNumFaces; ++f) {
            m->mFaces[f].mNumIndices = 3;
            m->mFaces[f].mIndices = new unsigned[3]{t[3 * f], t[3 * f + 1], t[3 * f + 2]};
        }
        sc.mMeshes[i] = m;
        aiNode* n = new aiNode(std::string(p.name.c_str()));
        n->mParent = sc.mRootNode;
        n->mNumMeshes = 1;
        n->mMeshes = new unsigned[1]{unsigned(i)};
        sc.mRootNode->mChildren[i] = n;
    }
    Assimp::Exporter ex;
    if (ex.Export(&sc, dae ? "collada" : "fbxa", out) != AI_SUCCESS) {
        std::fprintf(stderr, "write_artist_anatomy: %s\n", ex.GetErrorString());
        return 1;
    }
    if (dae) {
        // Say what a Z-up, centimeter tool says (Assimp's exporter writes meters, Y up).
        std::ifstream in(out);
        std::stringstream ss;
        ss << in.rdbuf();
        std::string text = ss.str();
        auto replace = [&](const std::string& from, const std::string& to) {
            const std::size_t at = text.find(from);
            if (at == std::string::npos) return false;
            text.replace(at, from.size(), to);
            return true;
        };
        const bool unit = replace("meter=\"1\"", "meter=\"0.01\"") || replace("meter=\"1.0\"", "meter=\"0.01\"");
        const bool up = replace("<up_axis>Y_UP</up_axis>", "<up_axis>Z_UP</up_axis>");
        if (!unit || !up) {
            std::fprintf(stderr, "write_artist_anatomy: the exported DAE has no <unit meter=\"1\"> or <up_axis>Y_UP\n");
            return 1;
        }
        std::ofstream o(out);
        o << text;
        if (!o) return 1;
    }
    std::printf("wrote %s (%zu parts)\n", out.c_str(), a->parts.size());
    return 0;
}
