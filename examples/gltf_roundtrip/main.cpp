// gltf_roundtrip - convert and inspect meshes with pelt's glTF/Draco writer
// and readers.
//
//   gltf_roundtrip IN [OUT] [--no-draco] [--info] [--bits N] [--speed N]
//
// IN is .glb/.gltf (any node names, Draco or not) or .off/.obj/.stl/.ply;
// OUT is .glb, or .gltf (+ .bin). --info prints every mesh of IN (and of OUT
// as decoded again). Exit status: 0 ok, 1 error (printed), 2 usage.
#include "pelt/io/gltf.hpp"
#include "pelt/io/off_obj.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

int usage(const char* argv0) {
    std::fprintf(stderr, "usage: %s IN [OUT] [--no-draco] [--info] [--bits N] [--speed N]\n", argv0);
    return 2;
}

bool ends_with(const std::string& s, const char* suffix) {
    const std::size_t n = std::strlen(suffix);
    return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

void print_info(const char* what, const pelt::scene& s) {
    std::size_t v = 0, t = 0;
    for (const auto& m : s.meshes) v += m.mesh.vertex_count(), t += m.mesh.triangle_count();
    std::printf("%s: %zu meshes, %zu vertices, %zu triangles, %zu materials, %zu textures\n", what, s.meshes.size(), v,
                t, s.materials.size(), s.textures.size());
    for (const auto& m : s.meshes) {
        const pelt::aabb b = pelt::bounds(m.mesh);
        std::printf("  %-24s %8zu v %8zu t%s%s%s%s%s  [%g %g %g] .. [%g %g %g]\n", m.name.c_str(), m.mesh.vertex_count(),
                    m.mesh.triangle_count(), m.mesh.normals.empty() ? "" : " N", m.mesh.uvs.empty() ? "" : " UV",
                    m.tangents.empty() ? "" : " T", m.colors.empty() ? "" : " C", m.hidden ? " hidden" : "",
                    double(b.min.x), double(b.min.y), double(b.min.z), double(b.max.x), double(b.max.y),
                    double(b.max.z));
    }
    if (!s.extras_json.empty()) std::printf("  extras: %.200s\n", s.extras_json.c_str());
}

}  // namespace

int main(int argc, char** argv) {
    std::string in, out;
    bool info = false;
    pelt::write_options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--no-draco") {
            o.draco = false;
        } else if (a == "--info") {
            info = true;
        } else if ((a == "--bits" || a == "--speed") && i + 1 < argc) {
            char* end = nullptr;
            const long v = std::strtol(argv[++i], &end, 10);
            if (!end || *end) return usage(argv[0]);
            if (a == "--bits") o.position_bits = int(v);
            else o.encode_speed = o.decode_speed = int(v);
        } else if (!a.empty() && a[0] == '-') {
            return usage(argv[0]);
        } else if (in.empty()) {
            in = a;
        } else if (out.empty()) {
            out = a;
        } else {
            return usage(argv[0]);
        }
    }
    if (in.empty() || (out.empty() && !info)) return usage(argv[0]);

    pelt::scene s;
    if (ends_with(in, ".glb") || ends_with(in, ".gltf") || ends_with(in, ".GLB") || ends_with(in, ".GLTF")) {
        auto r = pelt::read_gltf(in.c_str());
        if (!r.has_value()) {
            std::fprintf(stderr, "error: %s\n", r.error().message());
            return 1;
        }
        s = std::move(*r);
    } else {
        auto m = pelt::read_mesh(in.c_str());
        if (!m.has_value()) {
            std::fprintf(stderr, "error: %s\n", m.error().message());
            return 1;
        }
        pelt::scene_mesh sm;
        const std::size_t slash = in.find_last_of('/');
        sm.name = in.substr(slash == std::string::npos ? 0 : slash + 1);
        sm.mesh = std::move(*m);
        s.meshes.push_back(std::move(sm));
    }
    if (info) print_info(in.c_str(), s);
    if (out.empty()) return 0;

    auto rep = pelt::write_gltf(out.c_str(), s, o);
    if (!rep.has_value()) {
        std::fprintf(stderr, "error: %s\n", rep.error().message());
        return 1;
    }
    std::printf("%s: %zu bytes (%zu geometry, %zu textures), %zu vertices, %zu triangles%s\n", out.c_str(), rep->bytes,
                rep->geometry_bytes, rep->texture_bytes, rep->vertices, rep->triangles, o.draco ? ", Draco" : "");
    if (info) {
        auto back = pelt::read_gltf(out.c_str());
        if (!back.has_value()) {
            std::fprintf(stderr, "error: reading back: %s\n", back.error().message());
            return 1;
        }
        print_info(out.c_str(), *back);
    }
    return 0;
}
