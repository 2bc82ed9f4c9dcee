// pelt/pelt.hpp - every pelt module that needs only GLM.
//
// The glTF/Draco reader and writer live in pelt/io/gltf.hpp (target
// pelt::gltf), which brings tinygltf and Draco in.
#ifndef PELT_PELT_HPP
#define PELT_PELT_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/image.hpp"
#include "pelt/core/jobs.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/name.hpp"
#include "pelt/core/random.hpp"
#include "pelt/core/shapes.hpp"
#include "pelt/core/status.hpp"

#include "pelt/geometry/bvh.hpp"
#include "pelt/geometry/bvh_build.hpp"
#include "pelt/geometry/containment.hpp"
#include "pelt/geometry/delaunay.hpp"
#include "pelt/geometry/distance.hpp"
#include "pelt/geometry/predicates.hpp"
#include "pelt/geometry/remesh.hpp"
#include "pelt/geometry/self_intersection.hpp"
#include "pelt/geometry/spline.hpp"
#include "pelt/geometry/subdivision.hpp"
#include "pelt/geometry/texel_map.hpp"
#include "pelt/geometry/uv_raster.hpp"

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/anatomy/builtin_creature.hpp"
#include "pelt/anatomy/default_recipe.hpp"
#include "pelt/anatomy/facs.hpp"
#include "pelt/anatomy/feature_points.hpp"
#include "pelt/anatomy/sampling.hpp"

#include "pelt/skin/bottom_up.hpp"
#include "pelt/skin/eyes.hpp"
#include "pelt/skin/initial_skin.hpp"
#include "pelt/skin/lips.hpp"
#include "pelt/skin/mirror_stitch.hpp"
#include "pelt/skin/mouth.hpp"
#include "pelt/skin/remesh_skin.hpp"
#include "pelt/skin/towel_remesh.hpp"
#include "pelt/skin/skin_color.hpp"
#include "pelt/skin/topology_rules.hpp"
#include "pelt/skin/uv_atlas.hpp"
#include "pelt/skin/warm_towel.hpp"

#include "pelt/fur/fins.hpp"
#include "pelt/fur/opacity.hpp"
#include "pelt/fur/regions.hpp"
#include "pelt/fur/shells.hpp"

#include "pelt/wrinkles/dynamic.hpp"
#include "pelt/wrinkles/face_furrows.hpp"
#include "pelt/wrinkles/furrows.hpp"
#include "pelt/wrinkles/microstructure.hpp"
#include "pelt/wrinkles/runtime.hpp"
#include "pelt/wrinkles/strain.hpp"
#include "pelt/wrinkles/surface_furrows.hpp"

#include "pelt/tissue/action_units.hpp"
#include "pelt/tissue/aged_shape.hpp"
#include "pelt/tissue/membrane.hpp"
#include "pelt/tissue/muscle.hpp"
#include "pelt/tissue/tissue_model.hpp"

#include "pelt/creature.hpp"

#include "pelt/io/off_obj.hpp"

#endif  // PELT_PELT_HPP
