// pelt/io/gltf_fur.hpp - shell fur into a pelt::scene for the glTF writer
// (pelt/io/gltf.hpp). Uses only the scene structs: no tinygltf, no Draco.
//
// Each shell becomes one scene_mesh (one node, one triangle primitive) named
// "fur.shell.NN", innermost first, sharing the skin's topology (glTF cannot
// share accessors between Draco-compressed primitives: every Draco primitive
// carries its own compressed indices, so each shell is its own primitive).
// Materials are double sided and come in two kinds:
//   * shared strand map (default): ONE texture, the masked strand map (RGB
//     color, A strand height). Shell i gets alphaMode MASK with alphaCutoff =
//     fur_layer::threshold and baseColorFactor = (s_i, s_i, s_i, 1), s_i the
//     layer's shadow factor. glTF's MASK test (alpha >= cutoff) is exactly the
//     shell threshold, so any glTF viewer draws the thinning strands and the
//     darkened lower layers with no custom shader.
//   * baked layers: one texture per shell (make_layer_textures: shadow factor
//     baked in, plus the displaced shadow copy as translucent texels) with
//     BLEND (default) or MASK (cutoff 0.5; the shadow texels are then dropped).
// Each shell node's extras hold {"pelt_fur": {"layer", "height", "threshold",
// "shadow", "length"}} so an engine can rebuild its own shader parameters.
// Fins, when given, become one node "fur.fins": hidden with a BLEND material
// by default (glTF has no silhouette fade; engines that fade them with
// fin_fade unhide it), or, with fins_visible, shown with a MASK material.
//
// Cost: O(N V) to copy shell meshes; textures are copied into the scene
// (4 W H bytes, or 4 N W H for baked layers). Allocates through the scene's
// containers and the context.
#ifndef PELT_IO_GLTF_FUR_HPP
#define PELT_IO_GLTF_FUR_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/image.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"
#include "pelt/fur/fins.hpp"
#include "pelt/fur/opacity.hpp"
#include "pelt/fur/shells.hpp"
#include "pelt/io/gltf.hpp"

#include <cstddef>
#include <cstdio>
#include <string>

PELT_NAMESPACE_BEGIN

struct fur_gltf_options {
    enum class texture_mode { shared_strand_map, baked_layers } textures = texture_mode::shared_strand_map;
    material::alpha baked_alpha = material::alpha::blend;  ///< baked layers: blend or mask
    const fur_layer* layers = nullptr;  ///< optional subset (e.g. fur_lod::params); null: shell_set::layers
    const std::uint32_t* layer_ids = nullptr;  ///< with `layers`: the shell index of each (fur_lod::layers)
    std::size_t layer_count = 0;
    float roughness = 0.85f;
    /// Fins: hidden by default (BLEND cards, for engines that fade them). With
    /// fins_visible they are drawn in the default scene as MASK cards cut at
    /// fin_alpha_cutoff: without a fade they stand edge-on where the skin faces
    /// the viewer and show their strands toward the silhouette, softening it.
    bool fins_visible = false;
    float fin_alpha_cutoff = 0.5f;
};

struct fur_gltf_report {
    std::size_t first_mesh = 0, mesh_count = 0;         ///< into scene::meshes (shells, then fins)
    std::size_t first_material = 0, material_count = 0;
    std::size_t first_texture = 0, texture_count = 0;
};

/// Append the shells (and optionally fins) of `shells` over `skin` to `s`.
/// `textures` comes from make_fur_textures (its layer textures are needed for
/// texture_mode::baked_layers and must match the drawn layers one to one).
inline result<fur_gltf_report> add_fur_to_scene(scene& s, const mesh_view& skin, const shell_set& shells,
                                                const fur_textures& textures, const fin_set* fins,
                                                const image_rgba8* fin_texture, const fur_gltf_options& o = {},
                                                const context& ctx = default_context()) {
    PELT_TRY(validate(skin));
    if (skin.uvs.empty())
        return status::error(errc::invalid_mesh, "skin has no UVs: the fur textures cannot be mapped onto the shells");
    if (shells.vertex_count() != skin.vertex_count())
        return status::error(errc::invalid_argument, "shell set has %zu vertices, the skin %zu", shells.vertex_count(),
                             skin.vertex_count());
    if (textures.strand_map.empty())
        return status::error(errc::invalid_argument, "fur textures have no strand map");
    const fur_layer* layers = o.layers ? o.layers : shells.layers.data();
    const std::size_t count = o.layers ? o.layer_count : shells.layer_count();
    if (count == 0 || count > max_fur_layers)
        return status::error(errc::invalid_argument, "%zu fur layers to export; 1..%zu are allowed", count,
                             max_fur_layers);
    if (o.layers && !o.layer_ids)
        return status::error(errc::invalid_argument, "a layer subset needs layer_ids (the shell index of each layer)");
    const bool baked = o.textures == fur_gltf_options::texture_mode::baked_layers;
    if (baked && textures.layers.size() != count)
        return status::error(errc::invalid_argument,
                             "baked-layer export needs one layer texture per exported layer: %zu textures, %zu layers",
                             textures.layers.size(), count);
    if (fins && !fin_texture) return status::error(errc::invalid_argument, "fins need a fin texture");
    if (!(o.roughness >= 0.0f && o.roughness <= 1.0f))
        return status::error(errc::invalid_argument, "roughness must lie in [0, 1]");
    if (!(o.fin_alpha_cutoff >= 0.0f && o.fin_alpha_cutoff <= 1.0f))
        return status::error(errc::invalid_argument, "fin_alpha_cutoff must lie in [0, 1]");

    fur_gltf_report r;
    r.first_mesh = s.meshes.size();
    r.first_material = s.materials.size();
    r.first_texture = s.textures.size();
    const int strand_tex = int(s.textures.size());
    if (!baked) s.textures.push_back(textures.strand_map);
    for (std::size_t i = 0; i < count; ++i) {
        const fur_layer& l = layers[i];
        const std::size_t shell_index = o.layers ? std::size_t(o.layer_ids[i]) : i;
        if (shell_index >= shells.layer_count())
            return status::error(errc::invalid_argument, "layer_ids[%zu] = %zu is not a shell (the set has %zu)", i,
                                 shell_index, shells.layer_count());
        char name[64];
        std::snprintf(name, sizeof(name), "fur.shell.%02zu", i);
        material m;
        m.name = name;
        m.double_sided = true;
        m.roughness = o.roughness;
        if (baked) {
            m.base_color_texture = int(s.textures.size());
            s.textures.push_back(textures.layers[i]);
            m.alpha_mode = o.baked_alpha;
            m.alpha_cutoff = 0.5f;
        } else {
            m.base_color_texture = strand_tex;
            m.base_color = glm::vec4(l.shadow, l.shadow, l.shadow, 1.0f);
            m.alpha_mode = material::alpha::mask;
            m.alpha_cutoff = l.threshold;
        }
        const int material_index = int(s.materials.size());
        s.materials.push_back(m);

        s.meshes.emplace_back(ctx);
        scene_mesh& sm = s.meshes.back();
        sm.name = name;
        sm.material = material_index;
        PELT_TRY(assign(sm.mesh, skin));
        auto pv = vec3_out_view::make(sm.mesh.positions.data(), sm.mesh.positions.size());
        if (!pv) return pv.error();
        PELT_TRY(write_shell_positions_at(*pv, skin, shells, l.height));
        if (sm.mesh.normals.empty()) PELT_TRY(compute_vertex_normals(sm.mesh, ctx));
        char extras[256];
        std::snprintf(extras, sizeof(extras),
                      "{\"pelt_fur\":{\"layer\":%zu,\"shell\":%zu,\"height\":%.6g,\"threshold\":%.6g,\"shadow\":%.6g,"
                      "\"length\":%.6g}}",
                      i, shell_index, double(l.height), double(l.threshold), double(l.shadow), double(shells.length));
        sm.extras_json = extras;
    }
    if (fins && fins->fin_count() > 0) {
        material m;
        m.name = "fur.fins";
        m.double_sided = true;
        m.roughness = o.roughness;
        m.alpha_mode = o.fins_visible ? material::alpha::mask : material::alpha::blend;
        m.alpha_cutoff = o.fin_alpha_cutoff;
        m.base_color_texture = int(s.textures.size());
        s.textures.push_back(*fin_texture);
        const int material_index = int(s.materials.size());
        s.materials.push_back(m);
        s.meshes.emplace_back(ctx);
        scene_mesh& sm = s.meshes.back();
        sm.name = "fur.fins";
        sm.material = material_index;
        sm.mesh = fins->fins;
        sm.hidden = !o.fins_visible;
        sm.extras_json = "{\"pelt_fur\":{\"fins\":true,\"fade\":\"silhouette, see pelt/fur/fins.hpp\"}}";
    }
    r.mesh_count = s.meshes.size() - r.first_mesh;
    r.material_count = s.materials.size() - r.first_material;
    r.texture_count = s.textures.size() - r.first_texture;
    return r;
}

inline result<fur_gltf_report> add_fur_to_scene(scene& s, const mesh& skin, const shell_set& shells,
                                                const fur_textures& textures, const fin_set* fins = nullptr,
                                                const image_rgba8* fin_texture = nullptr,
                                                const fur_gltf_options& o = {},
                                                const context& ctx = default_context()) {
    return add_fur_to_scene(s, view_of(skin), shells, textures, fins, fin_texture, o, ctx);
}

PELT_NAMESPACE_END

#endif  // PELT_IO_GLTF_FUR_HPP
