// pelt-creature's own preview renderer: reads the .glb it just wrote (so the
// pictures show the file, not the pipeline's memory) and draws the front and
// three-quarter views on the CPU: perspective camera framed as the web viewer
// frames it, z-buffer, 2x2 supersampling, the glTF materials' base colour
// (factor x sRGB texture, mipmapped), alpha MASK as an alpha test and BLEND
// over what is drawn, back faces culled unless double-sided, and the web
// viewer's lights (hemisphere, a key and a rim light that follow the camera)
// on a Lambert surface. Rows are split into bands for the job system.
#ifndef PELT_CREATURE_RASTER_PREVIEW_HPP
#define PELT_CREATURE_RASTER_PREVIEW_HPP

#include "files.hpp"

#include "pelt/core/context.hpp"
#include "pelt/io/gltf.hpp"

#include <string>
#include <vector>

namespace creature {

struct raster_view_stats {
    double coverage = 0;  ///< fraction of pixels that differ from the background
    double stddev = 0;    ///< luminance standard deviation (0..255)
    std::size_t border = 0;  ///< creature pixels on the image's outermost rows and columns
};

struct raster_preview_options {
    int width = 960, height = 720;  ///< the web viewer's default size
    int supersample = 2;            ///< samples per pixel along each axis (1..4)
    float fill = 0.92f;             ///< fraction of the frame the silhouette's rectangle fills
};

/// Draw `s` (its visible meshes) from a named view ("front", "three-quarter",
/// "side", "back", "top": azimuth and elevation as in the web viewer) into an
/// sRGB RGBA8 image. false with a message on bad input (no visible mesh,
/// non-positive sizes).
bool render_scene_view(const pelt::scene& s, const char* view, const raster_preview_options& o,
                       const pelt::context& ctx, pelt::image_rgba8& out, raster_view_stats& stats,
                       std::string& error);

/// pelt-creature's previews: PREFIX.front.png and PREFIX.three-quarter.png
/// from the file at `glb`; fails (leaving no PNG behind) when the file does not
/// decode to `triangles` triangles or a view is blank or uniform.
preview_outcome render_previews_native(const std::string& glb, const std::string& prefix, unsigned long long triangles,
                                       const pelt::context& ctx, const raster_preview_options& o = {});

}  // namespace creature

#endif  // PELT_CREATURE_RASTER_PREVIEW_HPP
