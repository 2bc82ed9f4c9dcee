// examples/common/wrinkle_description.hpp - the set-up of a creature's wrinkle
// runtime as plain data, so a program that is not the one which grew the
// creature (the web viewer's WebAssembly runtime, the native check in
// examples/web-viewer/runtime/) rebuilds the same pelt::wrinkle_runtime and
// draws the same bytes for the same action units and age.
//
// What pelt::grow_creature gives the runtime, and how it travels in a .glb
// (scene extras {"pelt": {"wrinkles": ...}}, see to_json; written by
// pelt-creature):
//   - the rest base colour map (the colour by region, before any emboss): a
//     texture of the file, PNG (lossless), index "base_texture";
//   - the furrows as unit-depth stamps drawn on the surface through the UV
//     atlas's texel map (pelt::draw_face_furrows): each furrow has a depth,
//     a rest depth and its pieces (a rectangle of the colour map each); the
//     pieces' float values are packed into one RGBA8 texture ("stamp_texture",
//     PNG), each texel the 4 little-endian bytes of one float, piece p at
//     "at" [x, y] of that texture (pack_stamps / unpack_stamps);
//   - the microstructure's parameters (size, coarsest edge, seed; the other
//     microstructure_params at pelt's defaults) and its shading scale;
//   - the action-unit table: [au, furrow, weight] rows, grouped by action
//     unit in ascending order (the runtime keeps their order);
//   - the update tiles (the dirty-rectangle layout), the age mapping from
//     years, the state the file's own colour map was drawn in, and the
//     named expressions.
// Floats travel as %.9g decimal text (exact for float both ways); seeds as
// decimal strings (a JavaScript number holds only 53 bits).
#ifndef PELT_EXAMPLES_COMMON_WRINKLE_DESCRIPTION_HPP
#define PELT_EXAMPLES_COMMON_WRINKLE_DESCRIPTION_HPP

#include <pelt/core/context.hpp>
#include <pelt/core/image.hpp>
#include <pelt/core/status.hpp>
#include <pelt/wrinkles/microstructure.hpp>
#include <pelt/wrinkles/runtime.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace wrinkle_desc {

struct piece {
    pelt::pixel_rect rect;       ///< where the stamp lies in the colour map
    std::uint32_t ax = 0, ay = 0;  ///< its values' top-left texel in the stamp texture
};

struct furrow {
    std::string name;
    float depth = 1.0f, rest = 0.0f;
    std::vector<piece> pieces;
};

struct binding {
    int au = 0;
    std::uint32_t furrow = 0;
    float weight = 1.0f;
};

struct description {
    std::uint32_t size = 512;   ///< texels of the square colour map
    std::uint32_t tile = 16;    ///< runtime_params::tile_size: updates redraw whole tiles
    float micro_edge = 21.3333333f;  ///< microstructure coarsest edge, texels
    std::uint64_t micro_seed = 1;
    float micro_scale = 0.25f;  ///< shading_params::micro_scale
    float age_zero_years = 20.0f, age_full_years = 90.0f;  ///< years -> runtime age in [0, 1]
    int base_texture = -1, stamp_texture = -1;  ///< glTF texture indices
    std::vector<furrow> furrows;
    std::vector<binding> bindings;
    /// The state the file's colour map was drawn in: these action units and
    /// age held for one update(1 s) after create().
    std::vector<binding> baked_units;  ///< (au, unused, intensity)
    float baked_age_years = -1.0f;     ///< < 0: not aged
    /// Also keep the runtime's tangent-space normal map (not in the file: a
    /// choice of the program that rebuilds the runtime; the viewer needs none).
    bool normal_map = false;
};

/// Years to the runtime's age in [0, 1] (negative years: not aged).
inline float runtime_age(const description& d, float years) {
    if (!(years >= 0.0f)) return 0.0f;
    const float span = std::max(1e-6f, d.age_full_years - d.age_zero_years);
    return std::min(1.0f, std::max(0.0f, (years - d.age_zero_years) / span));
}

/// Packs the stamps' values into an RGBA8 texture `width` texels wide (shelves,
/// tallest pieces first) and sets each piece's place (ax, ay). `values[p]` are
/// piece p's rect.width() * rect.height() floats, row by row.
inline pelt::status pack_stamps(pelt::image_rgba8& out, std::vector<piece*>& pieces,
                                const std::vector<const float*>& values, std::uint32_t width) {
    std::vector<std::size_t> order(pieces.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return pieces[a]->rect.height() > pieces[b]->rect.height();
    });
    std::uint32_t x = 0, y = 0, shelf = 0;
    for (std::size_t i : order) {
        piece& p = *pieces[i];
        const std::uint32_t w = p.rect.width(), h = p.rect.height();
        if (w > width) return pelt::status::error(pelt::errc::invalid_argument, "stamp %zu is %u wide, the texture %u", i, w, width);
        if (x + w > width) {
            y += shelf;
            x = 0;
            shelf = 0;
        }
        p.ax = x;
        p.ay = y;
        x += w;
        shelf = std::max(shelf, h);
    }
    const std::uint32_t height = std::max<std::uint32_t>(1, y + shelf);
    if (height > 16384) return pelt::status::error(pelt::errc::invalid_argument, "the stamps need %u rows, at most 16384", height);
    out.width = width;
    out.height = height;
    out.pixels.assign(std::size_t(width) * height * 4, 0);
    for (std::size_t i = 0; i < pieces.size(); ++i) {
        const piece& p = *pieces[i];
        const std::uint32_t w = p.rect.width(), h = p.rect.height();
        for (std::uint32_t r = 0; r < h; ++r)
            for (std::uint32_t c = 0; c < w; ++c) {
                std::uint32_t bits;
                std::memcpy(&bits, values[i] + std::size_t(r) * w + c, 4);
                std::uint8_t* t = out.at(p.ax + c, p.ay + r);
                for (int k = 0; k < 4; ++k) t[k] = static_cast<std::uint8_t>(bits >> (8 * k));
            }
    }
    return pelt::status::success();
}

/// The runtime the description sets up over `base` (RGBA8, size x size) with
/// the stamps of `stamps` (pack_stamps): first full draw done, at rest.
inline pelt::result<pelt::wrinkle_runtime> make_runtime(const description& d, const pelt::image_rgba8& base,
                                                       const pelt::image_rgba8& stamps,
                                                       const pelt::context& ctx = pelt::default_context()) {
    using pelt::errc;
    using pelt::status;
    if (d.size < 16 || d.size > 4096) return status::error(errc::invalid_argument, "wrinkle map size %u must be in [16, 4096]", d.size);
    if (base.width != d.size || base.height != d.size || base.pixels.size() != std::size_t(d.size) * d.size * 4)
        return status::error(errc::invalid_argument, "the base colour map is %ux%u, the wrinkle map %ux%u", base.width,
                             base.height, d.size, d.size);
    if (stamps.pixels.size() != std::size_t(stamps.width) * stamps.height * 4)
        return status::error(errc::invalid_argument, "the stamp texture holds %zu bytes, not %ux%u RGBA8", stamps.pixels.size(),
                             stamps.width, stamps.height);
    if (!(d.micro_edge >= 4.0f && d.micro_edge <= float(d.size)))
        return status::error(errc::invalid_argument, "microstructure edge %g must be in [4, %u] texels", double(d.micro_edge), d.size);
    if (!std::isfinite(d.micro_scale) || d.micro_scale < 0.0f || d.micro_scale > 16.0f)
        return status::error(errc::invalid_argument, "microstructure scale %g must be in [0, 16]", double(d.micro_scale));
    pelt::microstructure_params mp;
    mp.width = mp.height = d.size;
    mp.edge_size = d.micro_edge;
    mp.seed = d.micro_seed;
    auto micro = pelt::make_microstructure(mp, nullptr, ctx);
    if (!micro) return micro.error();

    // Stamps out of the stamp texture.
    std::vector<pelt::furrow_stamp> all;
    std::vector<std::size_t> first(d.furrows.size() + 1, 0);
    for (std::size_t f = 0; f < d.furrows.size(); ++f) {
        first[f] = all.size();
        for (std::size_t k = 0; k < d.furrows[f].pieces.size(); ++k) {
            const piece& p = d.furrows[f].pieces[k];
            const std::uint32_t w = p.rect.width(), h = p.rect.height();
            if (w == 0 || h == 0 || p.ax > stamps.width || w > stamps.width - p.ax || p.ay > stamps.height ||
                h > stamps.height - p.ay)
                return status::error(errc::invalid_argument,
                                     "furrow %zu piece %zu: %ux%u values at (%u, %u) are empty or outside the %ux%u stamp texture",
                                     f, k, w, h, p.ax, p.ay, stamps.width, stamps.height);
            pelt::furrow_stamp s(ctx);
            s.rect = p.rect;
            s.values.resize(std::size_t(w) * h);
            for (std::uint32_t r = 0; r < h; ++r)
                for (std::uint32_t c = 0; c < w; ++c) {
                    const std::uint8_t* t = stamps.pixels.data() + (std::size_t(p.ay + r) * stamps.width + p.ax + c) * 4;
                    const std::uint32_t bits = std::uint32_t(t[0]) | std::uint32_t(t[1]) << 8 | std::uint32_t(t[2]) << 16 |
                                               std::uint32_t(t[3]) << 24;
                    std::memcpy(&s.values[std::size_t(r) * w + c], &bits, 4);
                }
            all.push_back(std::move(s));
        }
    }
    first[d.furrows.size()] = all.size();
    std::vector<pelt::runtime_furrow> furrows(d.furrows.size());
    for (std::size_t f = 0; f < d.furrows.size(); ++f) {
        pelt::runtime_furrow& rf = furrows[f];
        rf.stamps = first[f + 1] > first[f] ? all.data() + first[f] : nullptr;
        rf.stamp_count = first[f + 1] - first[f];
        rf.params.depth = d.furrows[f].depth;
        rf.rest = d.furrows[f].rest;
    }
    // The action-unit table: rows grouped by action unit, in the order given.
    std::vector<int> aus;
    for (const binding& b : d.bindings)
        if (aus.empty() || aus.back() != b.au) {
            if (std::find(aus.begin(), aus.end(), b.au) != aus.end())
                return status::error(errc::invalid_argument, "the bindings of AU%d are not grouped together", b.au);
            aus.push_back(b.au);
        }
    std::vector<pelt::au_furrow> rows;
    for (const binding& b : d.bindings) rows.push_back({b.furrow, b.weight});
    std::vector<pelt::action_unit_binding> table(aus.size());
    for (std::size_t i = 0, k = 0; i < aus.size(); ++i) {
        table[i].au = aus[i];
        table[i].furrows = rows.data() + k;
        while (k < d.bindings.size() && d.bindings[k].au == aus[i]) ++k, ++table[i].furrow_count;
    }
    pelt::runtime_setup setup;
    setup.base_color = &base;
    setup.microstructure = &*micro;
    setup.furrows = furrows.data();
    setup.furrow_count = furrows.size();
    setup.action_units = table.data();
    setup.action_unit_count = table.size();
    setup.params.normal_map = d.normal_map;
    setup.params.tile_size = d.tile;
    setup.params.shading.micro_scale = d.micro_scale;
    return pelt::wrinkle_runtime::create(setup, ctx);
}

/// The wrinkles as textures for engines without pelt (Wu et al.'s emboss
/// done in a shader): the runtime's height field is linear in the action
/// units and the age as long as no plastic depth has built up (a furrow's
/// depth is depth * (elastic_gain * load + age * age_depth), the load a
/// weighted sum of intensities, the microstructure grows by 1 + age *
/// micro_age_gain), so
///   H = rest + age * d_age + sum over action units of intensity * d_AU
/// holds up to the runtime's depth quantum. Channels: "rest", "age", then
/// one per action unit, four per RGBA8 texture, each byte b meaning
/// scale * (b - 128) / 127. Masks: one RGBA8 texture, bit k of the 32-bit
/// word R | G << 8 | B << 16 | A << 24 set where action unit k (in channel
/// order) changes the height at the texel or a 4-neighbour (the emboss reads
/// neighbours), so a shader can skip the units that do not touch a texel.
struct maps {
    std::vector<pelt::image_rgba8> heights;
    pelt::image_rgba8 masks;
    std::vector<std::string> channels;
    std::vector<float> scales;
    pelt::shading_params shading;
    float aging_micro_gain = 0.0f;  ///< informative: what the age channel holds besides the furrows
};

/// Bakes the maps of the runtime a description sets up (see `maps`).
inline pelt::status bake_maps(maps& out, const description& d, const pelt::image_rgba8& base, const pelt::image_rgba8& stamps,
                              const pelt::context& ctx = pelt::default_context()) {
    auto rt = make_runtime(d, base, stamps, ctx);
    if (!rt) return rt.error();
    const std::size_t n = std::size_t(d.size) * d.size;
    std::vector<int> aus;
    for (const binding& b : d.bindings)
        if (aus.empty() || aus.back() != b.au) aus.push_back(b.au);
    if (aus.size() > 32) return pelt::status::error(pelt::errc::unsupported, "%zu action units: the masks hold 32", aus.size());
    const std::vector<float> rest(rt->height().pixels.begin(), rt->height().pixels.end());
    std::vector<std::vector<float>> ch;
    ch.push_back(rest);
    out.channels = {"rest", "age"};
    auto delta = [&]() {
        std::vector<float> v(n);
        for (std::size_t i = 0; i < n; ++i) v[i] = rt->height().pixels[i] - rest[i];
        return v;
    };
    PELT_TRY(rt->set_age(1.0f));
    PELT_TRY(rt->update(0.0f));
    ch.push_back(delta());
    PELT_TRY(rt->set_age(0.0f));
    for (int au : aus) {
        PELT_TRY(rt->set_action_unit(au, 1.0f));
        PELT_TRY(rt->update(0.0f));
        ch.push_back(delta());
        PELT_TRY(rt->set_action_unit(au, 0.0f));
        out.channels.push_back("AU" + std::to_string(au));
    }
    out.scales.clear();
    out.heights.clear();
    for (std::size_t c = 0; c < ch.size(); ++c) {
        float m = 0.0f;
        for (float v : ch[c]) m = std::max(m, std::fabs(v));
        out.scales.push_back(m > 0.0f ? m : 1.0f);
    }
    for (std::size_t t = 0; t * 4 < ch.size(); ++t) {
        pelt::image_rgba8 img(ctx);
        img.width = img.height = d.size;
        img.pixels.assign(n * 4, 128);
        for (std::size_t k = 0; k < 4 && 4 * t + k < ch.size(); ++k) {
            const std::vector<float>& v = ch[4 * t + k];
            const float sc = out.scales[4 * t + k];
            for (std::size_t i = 0; i < n; ++i) {
                const long q = std::lround(128.0 + 127.0 * double(v[i]) / double(sc));
                img.pixels[4 * i + k] = static_cast<std::uint8_t>(q < 1 ? 1 : (q > 255 ? 255 : q));
            }
        }
        out.heights.push_back(std::move(img));
    }
    out.masks = pelt::image_rgba8(ctx);
    out.masks.width = out.masks.height = d.size;
    out.masks.pixels.assign(n * 4, 0);
    for (std::size_t k = 0; k < aus.size(); ++k) {
        const std::vector<float>& v = ch[2 + k];
        for (std::uint32_t y = 0; y < d.size; ++y)
            for (std::uint32_t x = 0; x < d.size; ++x) {
                bool on = v[std::size_t(y) * d.size + x] != 0.0f;
                if (!on && x > 0) on = v[std::size_t(y) * d.size + x - 1] != 0.0f;
                if (!on && x + 1 < d.size) on = v[std::size_t(y) * d.size + x + 1] != 0.0f;
                if (!on && y > 0) on = v[std::size_t(y - 1) * d.size + x] != 0.0f;
                if (!on && y + 1 < d.size) on = v[std::size_t(y + 1) * d.size + x] != 0.0f;
                if (on) out.masks.pixels[(std::size_t(y) * d.size + x) * 4 + k / 8] |= static_cast<std::uint8_t>(1u << (k % 8));
            }
    }
    out.shading = pelt::shading_params{};
    out.shading.micro_scale = d.micro_scale;
    out.aging_micro_gain = pelt::aging_params{}.micro_age_gain;
    return pelt::status::success();
}

/// JSON object for the maps (textures from `first_texture`: the height
/// textures, then the mask texture).
inline std::string maps_json(const maps& m, int first_texture) {
    std::string s = "{\"heights\":[";
    char buf[192];
    for (std::size_t t = 0; t < m.heights.size(); ++t) {
        std::snprintf(buf, sizeof(buf), "%s%d", t ? "," : "", first_texture + int(t));
        s += buf;
    }
    std::snprintf(buf, sizeof(buf), "],\"masks\":%d,\"channels\":[", first_texture + int(m.heights.size()));
    s += buf;
    for (std::size_t c = 0; c < m.channels.size(); ++c) s += (c ? ",\"" : "\"") + m.channels[c] + "\"";
    s += "],\"scales\":[";
    for (std::size_t c = 0; c < m.scales.size(); ++c) {
        std::snprintf(buf, sizeof(buf), "%s%.9g", c ? "," : "", double(m.scales[c]));
        s += buf;
    }
    const float ll = std::sqrt(m.shading.light.x * m.shading.light.x + m.shading.light.y * m.shading.light.y);
    std::snprintf(buf, sizeof(buf), "],\"light\":[%.9g,%.9g],\"emboss\":%.9g,\"occlusion\":%.9g,\"normal_scale\":%.9g",
                  double(ll > 0.0f ? m.shading.light.x / ll : 0.0f), double(ll > 0.0f ? m.shading.light.y / ll : 0.0f),
                  double(m.shading.emboss), double(m.shading.occlusion), double(m.shading.normal_scale));
    s += buf;
    s += ",\"combine\":\"H = sum over channels k of w_k * scales[k] * (byte_k - 128) / 127, w_rest = 1, w_age = age in [0, 1], "
         "w_AUn = the action unit's intensity; slope g = (H(x+1,y) - H(x-1,y)) / 2 * light[0] + (H(x,y+1) - H(x,y-1)) / 2 * "
         "light[1] in texels (x right, y down the image, edges clamped); colour = base colour bytes * clamp(1 - emboss * g + "
         "occlusion * min(H, 0), 0, 2); mask bit k (R | G << 8 | B << 16 | A << 24) marks where channel k + 2 is not 0\","
         "\"normal\":\"tangent-space normal n = normalize(-normal_scale * (H(x+1,y) - H(x-1,y)) / 2, normal_scale * (H(x,y+1) - "
         "H(x,y-1)) / 2, 1) of the combined H (+Y up, glTF normal texture convention; stored n * 0.5 + 0.5): derive it "
         "from H after the sum, never add per-unit normals (normals do not add; no normal maps are stored)\"}";
    return s;
}

/// 64-bit FNV-1a of bytes: the fingerprint both builds print for a colour map.
inline std::uint64_t fnv1a(const std::uint8_t* p, std::size_t n) {
    std::uint64_t h = 1469598103934665603ull;
    for (std::size_t i = 0; i < n; ++i) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

/// JSON object (no trailing newline) for the scene extras; `expressions` is
/// an already formatted JSON object of named expressions, `maps_text` the
/// maps' (maps_json), either may be empty.
inline std::string to_json(const description& d, const std::string& expressions = std::string(),
                           const std::string& maps_text = std::string()) {
    std::string s;
    char buf[192];
    auto num = [&](float v) {
        std::snprintf(buf, sizeof(buf), "%.9g", double(v));
        s += buf;
    };
    std::snprintf(buf, sizeof(buf),
                  "{\"format\":\"pelt.wrinkles.2\",\"size\":%u,\"tile\":%u,\"base_texture\":%d,\"stamp_texture\":%d,"
                  "\"micro\":{\"edge\":",
                  d.size, d.tile, d.base_texture, d.stamp_texture);
    s += buf;
    num(d.micro_edge);
    std::snprintf(buf, sizeof(buf), ",\"seed\":\"%llu\",\"scale\":", static_cast<unsigned long long>(d.micro_seed));
    s += buf;
    num(d.micro_scale);
    s += "},\"age\":{\"zero_years\":";
    num(d.age_zero_years);
    s += ",\"full_years\":";
    num(d.age_full_years);
    s += "},\"furrows\":[";
    for (std::size_t f = 0; f < d.furrows.size(); ++f) {
        const furrow& fw = d.furrows[f];
        if (f) s += ',';
        s += "{\"name\":\"";
        for (char c : fw.name)
            if (c != '"' && c != '\\' && static_cast<unsigned char>(c) >= 0x20) s += c;
        s += "\",\"depth\":";
        num(fw.depth);
        s += ",\"rest\":";
        num(fw.rest);
        s += ",\"pieces\":[";
        for (std::size_t k = 0; k < fw.pieces.size(); ++k) {
            const piece& p = fw.pieces[k];
            std::snprintf(buf, sizeof(buf), "%s[%u,%u,%u,%u,%u,%u]", k ? "," : "", p.rect.x0, p.rect.y0, p.rect.x1, p.rect.y1,
                          p.ax, p.ay);
            s += buf;
        }
        s += "]}";
    }
    s += "],\"bindings\":[";
    for (std::size_t k = 0; k < d.bindings.size(); ++k) {
        std::snprintf(buf, sizeof(buf), "%s[%d,%u,", k ? "," : "", d.bindings[k].au, d.bindings[k].furrow);
        s += buf;
        num(d.bindings[k].weight);
        s += ']';
    }
    s += "],\"baked\":{\"units\":{";
    for (std::size_t k = 0; k < d.baked_units.size(); ++k) {
        std::snprintf(buf, sizeof(buf), "%s\"AU%d\":", k ? "," : "", d.baked_units[k].au);
        s += buf;
        num(d.baked_units[k].weight);
    }
    s += "},\"age\":";
    if (d.baked_age_years >= 0.0f)
        num(d.baked_age_years);
    else
        s += "null";
    s += '}';
    if (!expressions.empty()) s += ",\"expressions\":" + expressions;
    if (!maps_text.empty()) s += ",\"maps\":" + maps_text;
    s += '}';
    return s;
}

}  // namespace wrinkle_desc

#endif  // PELT_EXAMPLES_COMMON_WRINKLE_DESCRIPTION_HPP
