// pelt-creature anatomy files, the anatomy BVH, and the glTF scene.
//
// --anatomy FILE.glb / .gltf: every mesh node named bone.* / muscle.* /
//   organ.* / marker.* becomes a part (kind from the prefix). Its region is
//   the node's extras {"pelt_part": {"region": ...}} when present, else the
//   name without its kind ("organ.eye.L" -> "eye.L"). Markers become the
//   sphere bounding their mesh, unless the extras give "spheres".
//   A file written by pelt-creature --include-anatomy reads back exactly
//   (the extras carry kind, region, spheres and capsules).
// --anatomy FILE.json: {"unit_scale": 1, "mirror_plane": {"normal": [1,0,0], "offset": 0},
//   "parts": [{"name": "bone.skull", "kind": "bone", "region": "skull", "mesh": "skull.off"},
//             {"name": "organ.eye.L", "region": "eye.L", "spheres": [[x, y, z, r]]},
//             {"name": "muscle.masseter.L", "region": "jaw", "capsules": [[ax, ay, az, bx, by, bz, r]]}]}
//   (mesh paths are relative to the JSON file; OFF or OBJ).
#ifndef PELT_CREATURE_ANATOMY_IO_HPP
#define PELT_CREATURE_ANATOMY_IO_HPP

#include "cli.hpp"

#include <pelt/io/gltf_fur.hpp>
#include <pelt/io/gltf.hpp>
#include <pelt/pelt.hpp>
#include <pelt/skin/eyes.hpp>

#include "../common/wrinkle_description.hpp"

#include <string>

namespace creature {

/// `units` > 0: meters per unit of the file (--units), else the file's own
/// unit. `note` says what was converted (unit, axes), or stays empty.
bool load_anatomy(pelt::anatomy& out, const std::string& path, float units, const pelt::context& ctx, std::string& error,
                  std::string& note);

/// FBX, DAE, OBJ, PLY, STL through Assimp (anatomy_assimp.cpp, built when
/// Assimp is found): node names as part names, converted to meters and +y up
/// from the file's own unit and axes (`units` > 0 overrides the unit).
bool load_anatomy_assimp(pelt::anatomy& out, const std::string& path, float units, const pelt::context& ctx,
                         std::string& error, std::string& note);

/// The wrinkle runtime's set-up as the web viewer rebuilds it: the
/// description and the two textures it names (base colour, packed stamps).
struct wrinkle_setup {
    wrinkle_desc::description description;
    pelt::image_rgba8 base, stamps;
    wrinkle_desc::maps maps;  ///< the same wrinkles as textures for engines without pelt (empty: none)
};

struct scene_inputs {
    const pelt::anatomy& anatomy;
    const pelt::mesh& skin;
    const pelt::mesh* lips;
    const pelt::shell_set* shells;
    const pelt::fur_textures* fur;
    const pelt::image_rgba8* skin_color;
    const options& o;
    const pelt::eye_part* eye_l = nullptr;  ///< eyeballs (both or neither) and their texture
    const pelt::eye_part* eye_r = nullptr;
    const pelt::image_rgba8* eye_texture = nullptr;
    const pelt::mesh* mouth_cavity = nullptr;  ///< the closed mouth's inside, teeth and tongue
    const pelt::mesh* teeth = nullptr;
    const pelt::mesh* tongue = nullptr;
    const pelt::fin_set* fins = nullptr;  ///< shown, alpha-masked (they soften the silhouette)
    const pelt::image_rgba8* fin_texture = nullptr;
    /// Written as two more textures and the scene extras {"pelt": {"wrinkles": ...}}.
    const wrinkle_setup* wrinkles = nullptr;
    const pelt::image_rgba8* lip_texture = nullptr;  ///< for the lips' uvs (make_lip_texture)
};

/// Nodes: skin, lips, eye.L, eye.R, mouth.interior, teeth, tongue, fur.shell.00 ... and, with
/// --include-anatomy, every part.
bool assemble_scene(pelt::scene& out, const scene_inputs& in, const pelt::context& ctx, std::string& error);

}  // namespace creature

#endif  // PELT_CREATURE_ANATOMY_IO_HPP
