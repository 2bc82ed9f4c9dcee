// examples/web-viewer/runtime/runtime_json.hpp - builds the wrinkle runtime
// (through runtime_api.hpp, as the WebAssembly build does) from a .glb's
// {"pelt": {"wrinkles": ...}} description parsed with nlohmann-json, and
// replays steps of action units, age and frame times. Used by runtime_check
// and the native side of the WebAssembly benchmark.
#ifndef PELT_WEB_VIEWER_RUNTIME_JSON_HPP
#define PELT_WEB_VIEWER_RUNTIME_JSON_HPP

#include "runtime_api.hpp"

#include <pelt/core/image.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace runtime_json {
using json = nlohmann::json;

inline bool read_text(const char* path, std::string& out) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return false;
    std::ostringstream ss;
    ss << f.rdbuf();
    out = ss.str();
    return true;
}

inline bool number(const json& j, const char* key, float& out) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_number()) return false;
    out = it->get<float>();
    return true;
}

inline bool seed(const json& j, std::uint32_t& lo, std::uint32_t& hi) {
    if (!j.is_string()) return false;
    const std::string s = j.get<std::string>();
    if (s.empty() || s.size() > 20 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
    lo = static_cast<std::uint32_t>(v);
    hi = static_cast<std::uint32_t>(v >> 32);
    return true;
}

inline bool uint_of(const json& j, std::uint32_t& out) {
    if (!j.is_number_unsigned() || j.get<std::uint64_t>() > 0xffffffffull) return false;
    out = j.get<std::uint32_t>();
    return true;
}

// Builds the runtime from the description and the file's textures (as
// pelt::read_gltf decoded them); nullptr with a message on error.
inline prt_handle* build(const json& d, const pelt::vector<pelt::image_rgba8>& textures, std::string& error) {
    float edge = 0, scale = 0;
    std::uint32_t mlo = 0, mhi = 0, size = 0, tile = 0, base = 0, stamps = 0;
    const auto micro = d.find("micro");
    if (d.value("format", std::string()) != "pelt.wrinkles.2" || !d.contains("size") || !uint_of(d["size"], size) ||
        !d.contains("tile") || !uint_of(d["tile"], tile) || micro == d.end() || !micro->is_object() ||
        !number(*micro, "edge", edge) || !number(*micro, "scale", scale) || !micro->contains("seed") ||
        !seed((*micro)["seed"], mlo, mhi) || !d.contains("base_texture") || !uint_of(d["base_texture"], base) ||
        !d.contains("stamp_texture") || !uint_of(d["stamp_texture"], stamps)) {
        error = "the wrinkle description lacks format pelt.wrinkles.2, size, tile, micro or its textures";
        return nullptr;
    }
    if (base >= textures.size() || stamps >= textures.size() || textures[base].empty() || textures[stamps].empty()) {
        error = "the wrinkle description names textures the file does not hold";
        return nullptr;
    }
    prt_handle* h = prt_new(size, tile, edge, mlo, mhi, scale);
    auto give_up = [&](const std::string& why) -> prt_handle* {
        error = why;
        prt_free(h);
        return nullptr;
    };
    if (prt_set_image(h, 0, textures[base].pixels.data(), textures[base].width, textures[base].height) != 0 ||
        prt_set_image(h, 1, textures[stamps].pixels.data(), textures[stamps].width, textures[stamps].height) != 0)
        return give_up(prt_error(h));
    const auto furrows = d.find("furrows");
    const auto bindings = d.find("bindings");
    if (furrows == d.end() || !furrows->is_array() || bindings == d.end() || !bindings->is_array())
        return give_up("the wrinkle description lacks furrows or bindings");
    for (const json& f : *furrows) {
        float depth = 0, rest = 0;
        const auto pieces = f.is_object() ? f.find("pieces") : f.end();
        if (!f.is_object() || pieces == f.end() || !pieces->is_array() || !number(f, "depth", depth) || !number(f, "rest", rest))
            return give_up("a furrow lacks depth, rest or pieces");
        if (prt_add_furrow(h, depth, rest) != 0) return give_up(prt_error(h));
        for (const json& p : *pieces) {
            std::uint32_t v[6] = {};
            bool ok = p.is_array() && p.size() == 6;
            for (std::size_t k = 0; ok && k < 6; ++k) ok = uint_of(p[k], v[k]);
            if (!ok) return give_up("a furrow piece is not [x0, y0, x1, y1, ax, ay]");
            if (prt_add_piece(h, v[0], v[1], v[2], v[3], v[4], v[5]) != 0) return give_up(prt_error(h));
        }
    }
    for (const json& b : *bindings) {
        std::uint32_t furrow = 0;
        if (!b.is_array() || b.size() != 3 || !b[0].is_number_integer() || !uint_of(b[1], furrow) || !b[2].is_number())
            return give_up("a binding is not [au, furrow, weight]");
        prt_add_binding(h, b[0].get<int>(), furrow, b[2].get<float>());
    }
    if (prt_create(h) != 0) return give_up(prt_error(h));
    return h;
}

inline float runtime_age(const json& d, float years) {
    if (!(years >= 0.0f)) return 0.0f;
    float zero = 20.0f, full = 90.0f;
    const auto a = d.find("age");
    if (a != d.end() && a->is_object()) {
        number(*a, "zero_years", zero);
        number(*a, "full_years", full);
    }
    const float span = std::max(1e-6f, full - zero);
    return std::min(1.0f, std::max(0.0f, (years - zero) / span));
}

// Sets every bound action unit (0 unless given) and the age, then runs the frames.
inline bool run_step(prt_handle* h, const json& d, const json& units, const json& age, const json& frames, std::string& error) {
    for (const json& b : d["bindings"]) prt_set_action_unit(h, b[0].get<int>(), 0.0f);
    if (units.is_object())
        for (auto it = units.begin(); it != units.end(); ++it) {
            if (it.key().rfind("AU", 0) != 0 || !it.value().is_number()) {
                error = "bad action unit " + it.key();
                return false;
            }
            if (prt_set_action_unit(h, std::atoi(it.key().c_str() + 2), it.value().get<float>()) != 0) {
                error = prt_error(h);
                return false;
            }
        }
    prt_set_age(h, runtime_age(d, age.is_number() ? age.get<float>() : -1.0f));
    for (const json& dt : frames)
        if (!dt.is_number() || prt_update(h, dt.get<float>()) != 0) {
            error = "bad frame time";
            return false;
        }
    return true;
}

}  // namespace runtime_json

#endif  // PELT_WEB_VIEWER_RUNTIME_JSON_HPP
