// runtime_check: the native side of the web viewer's WebAssembly runtime test.
// Reads a pelt .glb, rebuilds the wrinkle runtime from its scene extras
// ({"pelt": {"wrinkles": ...}}) through the same C interface the WebAssembly
// build exports (runtime_api.cpp), checks that replaying the state the file
// was drawn in gives exactly the skin's color map stored in the file, then
// runs the cases of cases.json and prints one JSON object:
//
//   {"size": 512, "furrows": 62, "texture_matches": true,
//    "cases": {"rest": {"hash": "...", "texels": N}, ...}}
//
//   runtime_check FILE.glb CASES.json          exit 0 ok, 1 usage, 2 unusable input, 3 texture mismatch
#include "runtime_json.hpp"

#include <pelt/io/gltf.hpp>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using json = nlohmann::json;
using namespace runtime_json;

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s FILE.glb CASES.json\n", argv[0]);
        return 1;
    }
    auto sc = pelt::read_gltf(argv[1]);
    if (!sc) {
        std::fprintf(stderr, "runtime_check: %s: %s\n", argv[1], sc.error().message());
        return 2;
    }
    const json extras = json::parse(sc->extras_json, nullptr, false);
    if (extras.is_discarded() || !extras.is_object() || !extras.contains("pelt") || !extras["pelt"].is_object() ||
        !extras["pelt"].contains("wrinkles") || !extras["pelt"]["wrinkles"].is_object()) {
        std::fprintf(stderr, "runtime_check: %s has no pelt.wrinkles scene extras\n", argv[1]);
        return 2;
    }
    const json& d = extras["pelt"]["wrinkles"];
    std::string text;
    if (!read_text(argv[2], text)) {
        std::fprintf(stderr, "runtime_check: cannot read %s\n", argv[2]);
        return 1;
    }
    const json cases = json::parse(text, nullptr, false);
    if (cases.is_discarded() || !cases.contains("cases") || !cases["cases"].is_array()) {
        std::fprintf(stderr, "runtime_check: %s is not a cases file\n", argv[2]);
        return 1;
    }
    std::string error;
    prt_handle* h = build(d, sc->textures, error);
    if (!h) {
        std::fprintf(stderr, "runtime_check: %s\n", error.c_str());
        return 2;
    }
    const std::uint32_t size = prt_size(h);

    // The skin's color map in the file = the runtime replaying the baked state.
    const json baked = d.contains("baked") ? d["baked"] : json::object();
    const json one_second = json::array({1.0});
    if (!run_step(h, d, baked.contains("units") ? baked["units"] : json::object(),
                  baked.contains("age") ? baked["age"] : json(nullptr), one_second, error)) {
        std::fprintf(stderr, "runtime_check: baked state: %s\n", error.c_str());
        return 2;
    }
    const pelt::image_rgba8* texture = nullptr;
    for (const pelt::scene_mesh& m : sc->meshes)
        if (m.name == "skin" && m.material >= 0 && std::size_t(m.material) < sc->materials.size()) {
            const int t = sc->materials[std::size_t(m.material)].base_color_texture;
            if (t >= 0 && std::size_t(t) < sc->textures.size()) texture = &sc->textures[std::size_t(t)];
        }
    std::size_t differing = 0;
    const bool matches = texture && texture->width == size && texture->height == size && [&] {
        const std::uint8_t* c = prt_color(h);
        for (std::size_t i = 0; i < std::size_t(size) * size * 4; ++i) differing += c[i] != texture->pixels[i];
        return differing == 0;
    }();
    prt_free(h);

    std::printf("{\"size\":%u,\"furrows\":%zu,\"texture_matches\":%s,\"differing_bytes\":%zu,\"cases\":{", size,
                d["furrows"].size(), matches ? "true" : "false", differing);
    bool first = true;
    for (const json& c : cases["cases"]) {
        h = build(d, sc->textures, error);
        if (!h) return 2;
        std::uint32_t texels = prt_dirty_texels(h);
        if (c.contains("steps") && c["steps"].is_array())
            for (const json& s : c["steps"]) {
                json units = json::object();
                if (s.contains("expression") && s["expression"].is_string()) {
                    const std::string name = s["expression"].get<std::string>();
                    if (!d.contains("expressions") || !d["expressions"].contains(name)) {
                        std::fprintf(stderr, "runtime_check: the file names no expression %s\n", name.c_str());
                        return 2;
                    }
                    units = d["expressions"][name];
                } else if (s.contains("units")) {
                    units = s["units"];
                }
                if (!run_step(h, d, units, s.contains("age") ? s["age"] : json(nullptr),
                              s.contains("frames") ? s["frames"] : json::array(), error)) {
                    std::fprintf(stderr, "runtime_check: case %s: %s\n", c.value("name", std::string("?")).c_str(),
                                 error.c_str());
                    return 2;
                }
                texels = prt_dirty_texels(h);
            }
        std::printf("%s\"%s\":{\"hash\":\"%08x%08x\",\"texels\":%u}", first ? "" : ",",
                    c.value("name", std::string("?")).c_str(), prt_color_hash_hi(h), prt_color_hash_lo(h), texels);
        first = false;
        prt_free(h);
    }
    std::printf("}}\n");
    return matches ? 0 : 3;
}
