// fur_shader: generates the buffers fur.vert / fur.frag need for a procedural
// torus (skin positions, normals, UVs, region labels -> shell offsets, droops,
// per-layer parameters, strand map, fins), prints a summary, and renders
// software previews of the shells to PNG (out/fur_*.png) with different
// orientation, length and layer counts.
//
//   fur_shader [--out DIR] [--small] [--layers N] [--length L]
//
// --small renders tiny images (for the test suite); --layers / --length render
// one custom image (and report bad values as pelt errors). When built with
// pelt::gltf it also writes out/fur_torus.glb: the skin plus 16 shells
// (add_fur_to_scene, shared strand map with per-shell MASK cutoffs) and the
// fins as a hidden node.
#include <pelt/pelt.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common/png.hpp"
#include "stages.hpp"

#if defined(PELT_FUR_SHADER_GLTF)
#include <pelt/io/gltf_fur.hpp>
#include <pelt/io/gltf.hpp>
#endif

namespace {

constexpr float pi = 3.14159265358979f;

// Torus around +y: major radius R, minor r; u around the major circle, v around the tube.
// One bare patch ("eye.L", label 1) on the top of the tube facing the camera.
pelt::mesh make_torus(int slices, int stacks, float R, float r, std::vector<glm::vec3>& tangents) {
    pelt::mesh m;
    tangents.clear();
    for (int j = 0; j <= stacks; ++j)
        for (int i = 0; i <= slices; ++i) {
            const float u = float(i) / slices, v = float(j) / stacks;
            const float th = u * 2 * pi, ph = v * 2 * pi;
            const glm::vec3 n(std::cos(ph) * std::cos(th), std::sin(ph), std::cos(ph) * std::sin(th));
            const glm::vec3 center(R * std::cos(th), 0.0f, R * std::sin(th));
            m.positions.push_back(center + r * n);
            m.normals.push_back(n);
            m.uvs.push_back({u, v});
            tangents.push_back(glm::vec3(-std::sin(th), 0.0f, std::cos(th)));  // around the major circle
            // bare patch: around theta = 90 deg (toward +z, the camera), phi = 60 deg (upper side)
            const float dth = std::fabs(th - 0.5f * pi), dph = std::fabs(ph - pi / 3);
            m.regions.push_back((dth * dth / 0.05f + dph * dph / 0.2f) < 1.0f ? 1 : 0);
        }
    auto id = [slices](int i, int j) { return std::uint32_t(j * (slices + 1) + i); };
    for (int j = 0; j < stacks; ++j)
        for (int i = 0; i < slices; ++i) {
            m.indices.insert(m.indices.end(), {id(i, j), id(i, j + 1), id(i + 1, j)});
            m.indices.insert(m.indices.end(), {id(i + 1, j), id(i, j + 1), id(i + 1, j + 1)});
        }
    return m;
}

struct look {
    const char* file;
    const char* what;
    std::size_t layers;
    float length;
    float comb_strength;  // along the major circle
    float gravity;
    std::size_t lod;      // 0: all layers
    bool baked = false;   // draw pelt's baked per-layer textures instead of thresholding the strand map
};

struct camera {
    glm::vec3 eye{0.0f, 2.2f, 3.3f}, target{0.0f, -0.1f, 0.05f};
    glm::vec3 light = glm::normalize(glm::vec3(-0.45f, 0.8f, 0.4f));
};

glm::vec3 hair_shade(const glm::vec3& base, const fur_preview::fragment_in& f, const camera& cam, float shadow) {
    const glm::vec3 t = glm::length(f.tangent) > 0 ? glm::normalize(f.tangent) : glm::normalize(f.normal);
    const glm::vec3 n = glm::normalize(f.normal);
    const glm::vec3 v = glm::normalize(cam.eye - f.world);
    const float tl = glm::dot(t, cam.light);
    const float diffuse = std::sqrt(std::max(0.0f, 1.0f - tl * tl)) *
                          std::min(1.0f, std::max(0.0f, 0.5f + 0.5f * glm::dot(n, cam.light)));
    const glm::vec3 h = glm::normalize(cam.light + v);
    const float th = glm::dot(t, h);
    const float spec = std::pow(std::sqrt(std::max(0.0f, 1.0f - th * th)), 48.0f) * 0.25f;
    return base * shadow * (0.25f + 0.75f * diffuse) + glm::vec3(spec * shadow);
}

struct render_input {
    const pelt::mesh* skin;
    const pelt::shell_set* shells;
    const pelt::vector<pelt::fur_layer>* layers;  // drawn innermost first
    const pelt::image_rgba8* strands;
    const pelt::image_f32* mask;
    const pelt::fin_set* fins;
    const pelt::image_rgba8* fin_texture;
    pelt::layer_texture_options shadow;
    const pelt::vector<pelt::image_rgba8>* baked = nullptr;  // per-layer textures (make_layer_textures)
};

bool render(const char* path, const render_input& in, int size, const camera& cam) {
    const int ss = 2;
    fur_preview::framebuffer fb(size * ss, size * ss);
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x)
            fb.color[std::size_t(y) * fb.width + x] = glm::mix(glm::vec3(0.80f, 0.84f, 0.90f), glm::vec3(0.45f, 0.50f, 0.58f),
                                                               float(y) / fb.height);
    const glm::mat4 vp = fur_preview::perspective(0.7f, 1.0f, 0.1f, 20.0f) * fur_preview::look_at(cam.eye, cam.target, {0, 1, 0});
    const pelt::mesh& skin = *in.skin;
    const std::size_t nv = skin.vertex_count();
    std::vector<fur_preview::vertex_out> vo(nv);

    // Skin: dark under the fur, skin colored where the mask is bare.
    for (std::size_t v = 0; v < nv; ++v)
        vo[v] = {vp * glm::vec4(skin.positions[v], 1.0f), skin.uvs[v], skin.normals[v], glm::vec3(0.0f), skin.positions[v]};
    auto skin_shade = [&](const fur_preview::fragment_in& f) {
        const pelt::image_f32& m = *in.mask;
        const std::uint32_t mx = std::min(m.width - 1, std::uint32_t(std::max(0.0f, f.uv.x) * m.width));
        const std::uint32_t my = std::min(m.height - 1, std::uint32_t(std::max(0.0f, f.uv.y) * m.height));
        const float furry = m.at(mx, my);
        const glm::vec3 base = glm::mix(glm::vec3(0.80f, 0.56f, 0.52f), glm::vec3(0.16f, 0.11f, 0.07f), furry);
        const float lambert = std::max(0.0f, glm::dot(glm::normalize(f.normal), cam.light));
        fur_preview::fragment_out o;
        o.keep = true;
        o.rgb = base * (0.3f + 0.7f * lambert);
        return o;
    };
    for (std::size_t t = 0; t < skin.triangle_count(); ++t)
        fur_preview::draw_triangle(fb, vo[skin.indices[3 * t]], vo[skin.indices[3 * t + 1]], vo[skin.indices[3 * t + 2]], skin_shade);

    // Shells, innermost first: the same test fur.frag does.
    const pelt::image_rgba8& sm = *in.strands;
    const glm::vec2 shadow_uv = in.shadow.shadow_offset / glm::vec2(float(sm.width), float(sm.height));
    const auto& layers = *in.layers;
    for (std::size_t i = 0; i < layers.size(); ++i) {
        const pelt::fur_layer l = layers[i];
        const float next_t = i + 1 < layers.size() ? layers[i + 1].threshold : 2.0f;
        for (std::size_t v = 0; v < nv; ++v) {
            const glm::vec3 p = in.shells->position(skin.positions[v], v, l.height);
            vo[v] = {vp * glm::vec4(p, 1.0f), skin.uvs[v], skin.normals[v], in.shells->tangent(v, l.height), p};
        }
        auto shell_shade = [&](const fur_preview::fragment_in& f) {
            fur_preview::fragment_out o;
            if (in.baked) {  // MASK at 0.5 for strands, BLEND for the translucent shadow texels
                const pelt::image_rgba8& lt = (*in.baked)[i];
                const glm::vec4 b = fur_preview::sample_rgba8(lt.pixels.data(), lt.width, lt.height, f.uv);
                if (b.a >= 0.5f) {
                    o.keep = true;
                    o.rgb = hair_shade(glm::vec3(b), f, cam, 1.0f);
                } else if (b.a > 0.02f) {
                    o.keep = true;
                    o.rgb = glm::vec3(0.0f);
                    o.alpha = b.a;
                    o.write_depth = false;
                }
                return o;
            }
            const glm::vec4 s = fur_preview::sample_rgba8(sm.pixels.data(), sm.width, sm.height, f.uv);
            if (s.a < l.threshold) {
                const float above = fur_preview::sample_rgba8(sm.pixels.data(), sm.width, sm.height, f.uv + shadow_uv).a;
                if (above >= next_t && in.shadow.shadow_opacity > 0) {
                    o.keep = true;
                    o.rgb = glm::vec3(0.0f);
                    o.alpha = in.shadow.shadow_opacity;
                    o.write_depth = false;
                }
                return o;
            }
            o.keep = true;
            o.rgb = hair_shade(glm::vec3(s), f, cam, l.shadow);
            return o;
        };
        for (std::size_t t = 0; t < skin.triangle_count(); ++t)
            fur_preview::draw_triangle(fb, vo[skin.indices[3 * t]], vo[skin.indices[3 * t + 1]], vo[skin.indices[3 * t + 2]],
                                       shell_shade);
    }

    // Fins, faded in at the silhouette (pelt::fin_fade), blended over the shells.
    if (in.fins) {
        const pelt::mesh& fm = in.fins->fins;
        const pelt::image_rgba8& ft = *in.fin_texture;
        for (std::size_t q = 0; q < in.fins->fin_count(); ++q) {
            const std::size_t b = 4 * q;
            const glm::vec3 mid = 0.5f * (fm.positions[b] + fm.positions[b + 1]);
            const float fade = pelt::fin_fade(in.fins->normal0[b], in.fins->normal1[b], glm::normalize(cam.eye - mid), 0.35f);
            if (fade <= 0.0f) continue;
            fur_preview::vertex_out fv[4];
            for (int k = 0; k < 4; ++k) {
                const glm::vec3 p = fm.positions[b + k];
                const std::uint32_t sv = in.fins->edges[2 * q + (k == 1 || k == 2 ? 1 : 0)];
                fv[k] = {vp * glm::vec4(p, 1.0f), fm.uvs[b + k], fm.normals[b + k], in.shells->tangent(sv, 0.5f), p};
            }
            auto fin_shade = [&](const fur_preview::fragment_in& f) {
                fur_preview::fragment_out o;
                const glm::vec4 s = fur_preview::sample_rgba8(ft.pixels.data(), ft.width, ft.height, f.uv);
                const float a = s.a * fade;
                if (a < 0.05f) return o;
                o.keep = true;
                o.rgb = hair_shade(glm::vec3(s), f, cam, 1.0f);
                o.alpha = std::min(1.0f, a) * 0.999f;
                o.write_depth = false;
                return o;
            };
            fur_preview::draw_triangle(fb, fv[0], fv[1], fv[2], fin_shade);
            fur_preview::draw_triangle(fb, fv[0], fv[2], fv[3], fin_shade);
        }
    }

    std::vector<unsigned char> rgb(std::size_t(size) * size * 3);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            glm::vec3 c(0.0f);
            for (int sy = 0; sy < ss; ++sy)
                for (int sx = 0; sx < ss; ++sx) c += fb.color[std::size_t(y * ss + sy) * fb.width + (x * ss + sx)];
            c /= float(ss * ss);
            for (int k = 0; k < 3; ++k) {
                const float g = std::pow(std::min(1.0f, std::max(0.0f, c[k])), 1.0f / 1.6f);  // mild display curve
                rgb[(std::size_t(y) * size + x) * 3 + k] = std::uint8_t(g * 255.0f + 0.5f);
            }
        }
    return example_png::write(path, std::uint32_t(size), std::uint32_t(size), 3, rgb.data());
}

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

int fail(const pelt::status& s, const char* what) {
    std::fprintf(stderr, "fur_shader: %s: %s (%s)\n", what, s.message(), pelt::errc_name(s.code()));
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    std::string out_dir = "out";
    bool small = false;
    long custom_layers = -1;
    double custom_length = -1e30;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--out") && i + 1 < argc) out_dir = argv[++i];
        else if (!std::strcmp(argv[i], "--small")) small = true;
        else if (!std::strcmp(argv[i], "--layers") && i + 1 < argc) custom_layers = std::strtol(argv[++i], nullptr, 10);
        else if (!std::strcmp(argv[i], "--length") && i + 1 < argc) custom_length = std::strtod(argv[++i], nullptr);
        else {
            std::fprintf(stderr, "usage: fur_shader [--out DIR] [--small] [--layers N] [--length L]\n");
            return 1;
        }
    }

    std::vector<glm::vec3> around;
    const pelt::mesh skin = small ? make_torus(48, 24, 1.0f, 0.42f, around) : make_torus(160, 64, 1.0f, 0.42f, around);
    const pelt::name_string names[] = {"fur", "eye.L"};
    pelt::vector<pelt::region_id> bare;
    if (auto s = pelt::bare_regions_from_names(bare, names, 2); !s) return fail(s, "region names");
    pelt::vector<float> length_scale;
    if (auto s = pelt::fur_length_scale_from_regions(length_scale, skin.regions.data(), skin.regions.size(), bare.data(),
                                                     bare.size());
        !s)
        return fail(s, "length scale");

    // Textures are shared by every look: one strand map (masked), one fin texture.
    auto t0 = std::chrono::steady_clock::now();
    pelt::fur_texture_options to;
    to.strands.width = small ? 256 : 1024;
    to.strands.height = small ? 128 : 512;
    to.strands.seed = 2001;
    to.bare_regions = bare.data();
    to.bare_region_count = bare.size();
    to.layer_textures = false;  // the shader path thresholds the strand map itself
    pelt::shell_options base_layers;
    pelt::vector<pelt::fur_layer> table;
    if (auto s = pelt::make_fur_layers(table, base_layers); !s) return fail(s, "layers");
    auto tex = pelt::make_fur_textures(skin, table, to);
    if (!tex) return fail(tex.error(), "fur textures");
    auto fin_tex = pelt::make_fin_texture(pelt::fin_texture_options{});
    if (!fin_tex) return fail(fin_tex.error(), "fin texture");
    const double tex_ms = ms_since(t0);

    std::vector<look> looks = {
        {"fur_a_normal_16.png", "along the normal, length 0.08, 16 layers", 16, 0.08f, 0.0f, 0.0f, 0},
        {"fur_b_combed_16.png", "combed around the ring, length 0.08, 16 layers", 16, 0.08f, 1.4f, 0.0f, 0},
        {"fur_c_long_gravity_32.png", "long (0.2) with gravity droop, 32 layers", 32, 0.20f, 0.3f, 0.5f, 0},
        {"fur_d_short_8.png", "short (0.04), 8 layers", 8, 0.04f, 0.0f, 0.0f, 0},
        {"fur_e_lod_4_of_16.png", "as (a) drawn with the 4-layer LOD subset", 16, 0.08f, 0.0f, 0.0f, 4},
        {"fur_f_baked_layers_16.png", "as (b) from pelt's baked per-layer textures", 16, 0.08f, 1.4f, 0.0f, 0, true},
    };
    if (custom_layers != -1 || custom_length != -1e30) {
        looks = {{"fur_custom.png", "custom", custom_layers < 0 ? std::size_t(0) : std::size_t(custom_layers),
                  custom_length == -1e30 ? 0.08f : float(custom_length), 0.0f, 0.0f, 0}};
        if (custom_layers < 0 && custom_layers != -1) looks[0].layers = 0;
    }

    std::printf("pelt %s fur_shader: torus skin %zu vertices, %zu triangles, %zu bare vertices\n", PELT_VERSION_STRING,
                skin.vertex_count(), skin.triangle_count(),
                std::size_t(std::count(length_scale.begin(), length_scale.end(), 0.0f)));
    std::printf("  strand map %ux%u RGBA8 (rgb color, a strand height), mask %ux%u, fin texture %ux%u: %.1f ms\n",
                tex->strand_map.width, tex->strand_map.height, tex->mask.width, tex->mask.height, fin_tex->width,
                fin_tex->height, tex_ms);
    for (const look& lk : looks) {
        auto t1 = std::chrono::steady_clock::now();
        pelt::shell_options so;
        so.layers = lk.layers;
        so.length = lk.length;
        so.comb_strength = lk.comb_strength;
        so.direction_field = *pelt::vec3_view::make(around.data(), around.size());
        so.gravity_strength = lk.gravity;
        so.length_scale = length_scale.data();
        auto shells = pelt::build_shells(skin, so);
        if (!shells) return fail(shells.error(), lk.file);
        auto fins = pelt::build_fins(skin, *shells);
        if (!fins) return fail(fins.error(), "fins");
        pelt::vector<pelt::fur_layer> drawn = shells->layers;
        if (lk.lod) {
            auto lod = pelt::select_lod_layers(shells->layers, lk.lod);
            if (!lod) return fail(lod.error(), "lod");
            drawn = lod->params;
        }
        const double gen_ms = ms_since(t1);
        std::printf("  %s: %s\n    vertex shader buffers: offsets + droops %zu bytes; %zu layers drawn; %zu fins; %.1f ms\n",
                    lk.file, lk.what, shells->vertex_count() * 2 * sizeof(glm::vec3), drawn.size(), fins->fin_count(),
                    gen_ms);
        std::printf("    layer  height  threshold  shadow  coverage\n");
        for (std::size_t i = 0; i < drawn.size(); i += std::max<std::size_t>(1, drawn.size() / 4)) {
            const pelt::fur_layer& l = drawn[i];
            std::printf("    %5zu  %6.3f  %9.3f  %6.3f  %7.2f%%\n", i, double(l.height), double(l.threshold),
                        double(l.shadow), 100.0 * pelt::fur_coverage(tex->strand_map, l.threshold));
        }
        pelt::vector<pelt::image_rgba8> baked;
        if (lk.baked) {
            if (auto s = pelt::make_layer_textures(baked, tex->strand_map, drawn); !s) return fail(s, "layer textures");
        }
        render_input in{&skin, &*shells, &drawn, &tex->strand_map, &tex->mask, &*fins, &*fin_tex, {},
                        lk.baked ? &baked : nullptr};
        const std::string path = out_dir + "/" + lk.file;
        auto t2 = std::chrono::steady_clock::now();
        if (!render(path.c_str(), in, small ? 96 : 512, camera{})) {
            std::fprintf(stderr, "fur_shader: cannot write %s (does the directory exist?)\n", path.c_str());
            return 3;
        }
        std::printf("    wrote %s (software preview, %.0f ms)\n", path.c_str(), ms_since(t2));
    }
#if defined(PELT_FUR_SHADER_GLTF)
    if (custom_layers == -1 && custom_length == -1e30) {
        pelt::shell_options so;
        so.layers = 16;
        so.length = 0.08f;
        so.comb_strength = 0.6f;
        so.direction_field = *pelt::vec3_view::make(around.data(), around.size());
        so.length_scale = length_scale.data();
        auto shells = pelt::build_shells(skin, so);
        if (!shells) return fail(shells.error(), "glTF shells");
        auto fins = pelt::build_fins(skin, *shells);
        if (!fins) return fail(fins.error(), "glTF fins");
        pelt::scene scene;
        pelt::material skin_material;
        skin_material.name = "skin";
        skin_material.base_color = glm::vec4(0.16f, 0.11f, 0.07f, 1.0f);
        scene.materials.push_back(skin_material);
        scene.meshes.emplace_back();
        scene.meshes.back().name = "skin";
        scene.meshes.back().mesh = skin;
        scene.meshes.back().material = 0;
        auto added = pelt::add_fur_to_scene(scene, skin, *shells, *tex, &*fins, &*fin_tex);
        if (!added) return fail(added.error(), "add_fur_to_scene");
        const std::string path = out_dir + "/fur_torus.glb";
        auto written = pelt::write_gltf(path.c_str(), scene);
        if (!written) return fail(written.error(), "write_gltf");
        std::printf("  wrote %s: %zu nodes (skin, %zu shells, hidden fins), %zu materials, %zu textures, %zu bytes\n",
                    path.c_str(), scene.meshes.size(), shells->layer_count(), scene.materials.size(),
                    scene.textures.size(), written->bytes);
    }
#endif
    return 0;
}
