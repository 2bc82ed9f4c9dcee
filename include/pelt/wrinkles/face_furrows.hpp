// pelt/wrinkles/face_furrows.hpp - where a creature's expressive furrows run:
// a layout in 3D from the skin's face regions, mapped to texture space, bound
// to FACS action units, and the wrinkle runtime that draws it.
//
// Technique: Wu, Kalra, Moccozet, Magnenat-Thalmann, "Simulating wrinkles and
// skin aging" (The Visual Computer 1999) place expressive wrinkles across the
// pull of the muscles that cause them. Without muscle patches the region
// layout below puts the classic lines at the region centres: forehead lines
// above the eyes, glabella lines between them, crow's feet at the outer eye
// corners, nose wrinkles across the snout, nasolabial folds from the nose to
// the mouth corners and the lip corner lines. Frame: +x lateral (the
// creature's left), +y up, +z forward. Every line is planned per side.
//
// Drawing: draw_face_furrows draws every planned furrow on the surface
// (surface_furrows.hpp) through the skin's texel map, so a furrow that
// crosses a UV seam of an atlas is drawn in both charts, continuously, and
// none is dropped (a furrow is dropped only if its band touches no texel).
// The UV points of map_face_furrows remain for the strain drive, which
// needs furrows as UV polylines: there a furrow whose points jump a seam
// is left out.
//
// Complexity: O(vertices) per region centre, O(points * triangles) for the UV
// mapping (a few dozen points), see surface_furrows.hpp for the drawing.
// Allocates: the layout's arrays and pieces, through the context.
// Deterministic.
#ifndef PELT_WRINKLES_FACE_FURROWS_HPP
#define PELT_WRINKLES_FACE_FURROWS_HPP

#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/image.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/name.hpp"
#include "pelt/core/status.hpp"
#include "pelt/wrinkles/furrows.hpp"
#include "pelt/wrinkles/microstructure.hpp"
#include "pelt/wrinkles/runtime.hpp"
#include "pelt/wrinkles/surface_furrows.hpp"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <string>

PELT_NAMESPACE_BEGIN

/// At most this many action units deepen one planned furrow.
constexpr std::size_t max_furrow_action_units = 4;

/// One planned furrow: a polyline near the skin and its action units.
struct face_furrow {
    char name[32] = {};
    std::size_t first = 0, count = 0;  ///< into face_furrow_layout::points / uvs
    int aus[max_furrow_action_units] = {};
    float au_weights[max_furrow_action_units] = {};
    std::size_t au_count = 0;
    float depth = 1.0f;  ///< groove depth (height units)
    float band = 0.02f;  ///< band size, fraction of the texture width (furrows drawn by UV points)
    float width = 0.0f;  ///< band size on the surface (skin units; furrows drawn on the surface)
    bool crosses_seam = false;  ///< its UV points jump a UV seam (or collapse): not drawable by UV points
    bool kept = true;    ///< false: dropped (drawn on the surface: its band touched no texel)
    std::size_t first_piece = 0, piece_count = 0;  ///< into face_furrow_layout::pieces, once drawn
};

struct face_furrow_layout {
    vector<face_furrow> furrows;
    vector<glm::vec3> points;  ///< 3D, near the skin
    vector<glm::vec2> uvs;     ///< the same points in texture space
    std::size_t dropped = 0;   ///< furrows not kept
    std::size_t crossing_seams = 0;  ///< furrows whose UV points jump a seam (see face_furrow::crosses_seam)
    /// Unit-depth stamps of the furrows drawn on the surface (draw_face_furrows),
    /// for a pieces_size square texture; empty until drawn.
    vector<furrow_stamp> pieces;
    std::uint32_t pieces_size = 0;

    explicit face_furrow_layout(const context& ctx = default_context())
        : furrows(ctx.allocator_for<face_furrow>()), points(ctx.allocator_for<glm::vec3>()),
          uvs(ctx.allocator_for<glm::vec2>()), pieces(ctx.allocator_for<furrow_stamp>()) {}
    std::size_t kept_count() const noexcept { return furrows.size() - dropped; }
    bool drawn() const noexcept { return pieces_size > 0; }
};

/// A region's vertex centre and mean distance from it.
struct face_region {
    bool found = false;
    glm::vec3 center{0.0f};
    float radius = 0.0f;
};

inline face_region face_region_of(const mesh& skin, region_id id) noexcept {
    face_region r;
    if (id == no_region || skin.regions.size() != skin.vertex_count()) return r;
    glm::dvec3 sum(0.0);
    std::size_t n = 0;
    for (std::size_t v = 0; v < skin.vertex_count(); ++v)
        if (skin.regions[v] == id) {
            sum += glm::dvec3(skin.positions[v]);
            ++n;
        }
    if (n == 0) return r;
    r.center = glm::vec3(sum / double(n));
    double d = 0.0;
    for (std::size_t v = 0; v < skin.vertex_count(); ++v)
        if (skin.regions[v] == id) d += glm::length(glm::dvec3(skin.positions[v]) - glm::dvec3(r.center));
    r.radius = float(d / double(n));
    r.found = true;
    return r;
}

/// The label of `name` in a region name table, or no_region.
inline region_id find_region_name(const name_string* names, std::size_t count, const char* name) noexcept {
    for (std::size_t i = 0; i < count && i < no_region; ++i)
        if (names[i] == name) return static_cast<region_id>(i);
    return no_region;
}

namespace detail {

struct furrow_au {
    int au;
    float weight;
};

inline void plan_furrow(face_furrow_layout& out, const char* base, int index, const char* side, const glm::vec3& a,
                        const glm::vec3& b, int n, std::initializer_list<furrow_au> aus, float depth, float band,
                        float extent) {
    face_furrow f;
    if (index >= 0)
        std::snprintf(f.name, sizeof(f.name), "%s.%d.%s", base, index, side);
    else
        std::snprintf(f.name, sizeof(f.name), "%s.%s", base, side);
    f.first = out.points.size();
    f.count = std::size_t(n);
    for (int i = 0; i < n; ++i) out.points.push_back(a + (b - a) * (float(i) / float(n - 1)));
    for (const furrow_au& x : aus) {
        if (f.au_count == max_furrow_action_units) break;
        f.aus[f.au_count] = x.au;
        f.au_weights[f.au_count] = x.weight;
        ++f.au_count;
    }
    f.depth = depth;
    f.band = band;
    f.width = band * extent;
    out.furrows.push_back(f);
}

}  // namespace detail

/// Map a layout's points to texture space and mark the furrows that jump a
/// seam (a step longer than `max_uv_step`) or are shorter than
/// `min_uv_length` (face_furrow::crosses_seam). With `drop` they are also
/// dropped (not kept), as a layout drawn by UV points needs.
inline status map_face_furrows(face_furrow_layout& layout, const mesh& skin, float max_uv_step = 0.12f,
                               float min_uv_length = 0.004f, bool drop = false) {
    const mesh_view view = view_of(skin);
    layout.uvs.assign(layout.points.size(), glm::vec2(0.0f));
    layout.dropped = 0;
    layout.crossing_seams = 0;
    for (face_furrow& f : layout.furrows) {
        status s = map_points_to_uv(layout.uvs.data() + f.first, view, layout.points.data() + f.first, f.count);
        if (!s.ok()) {
            char prefix[64];
            std::snprintf(prefix, sizeof(prefix), "mapping furrow %s to UV: ", f.name);
            return s.prepend(prefix);
        }
        float length = 0.0f;
        f.crosses_seam = false;
        for (std::size_t i = 1; i < f.count; ++i) {
            const float step = glm::length(layout.uvs[f.first + i] - layout.uvs[f.first + i - 1]);
            length += step;
            if (step > max_uv_step) f.crosses_seam = true;
        }
        if (length < min_uv_length) f.crosses_seam = true;
        layout.crossing_seams += f.crosses_seam;
        if (drop && f.crosses_seam) f.kept = false;
        if (!f.kept) ++layout.dropped;
    }
    return status::success();
}

/// Draw every kept furrow of a layout on the surface of `skin` (which may be
/// another copy of the skin the layout was planned on, e.g. its seam-split
/// atlas) into unit-depth stamps for a `size` square texture, through the
/// skin's texel map with a `gutter` texels wide margin around the charts. A
/// furrow whose band touches no texel, or whose points all land on one point
/// of this surface (a layout planned from regions on a skin whose eye or mouth
/// opening is shaped unlike the built-in one's), is dropped (not kept).
inline status draw_face_furrows(face_furrow_layout& layout, const mesh& skin, std::uint32_t size, std::uint32_t gutter = 4,
                                const context& ctx = default_context()) {
    if (size < 16 || size > 8192) return status::error(errc::invalid_argument, "furrow texture size %u must be within 16..8192", size);
    const mesh_view view = view_of(skin);
    texel_map map(ctx);
    PELT_TRY(build_texel_map(map, view, size, size, gutter, ctx));
    layout.pieces.clear();
    layout.pieces_size = 0;
    layout.dropped = 0;
    vector<furrow_stamp> pieces = ctx.make_vector<furrow_stamp>();
    for (face_furrow& f : layout.furrows) {
        f.first_piece = layout.pieces.size();
        f.piece_count = 0;
        if (f.kept) {
            furrow_params fp;
            fp.depth = 1.0f;
            status s = rasterize_surface_furrow(pieces, map, view, layout.points.data() + f.first, f.count, f.width, fp, ctx);
            if (s.code() == errc::degenerate_input) {
                pieces.clear();
                s = status::success();
            }
            if (!s.ok()) {
                char prefix[64];
                std::snprintf(prefix, sizeof(prefix), "drawing furrow %s: ", f.name);
                return s.prepend(prefix);
            }
            for (furrow_stamp& p : pieces) layout.pieces.push_back(std::move(p));
            f.piece_count = pieces.size();
            f.kept = f.piece_count > 0;
        }
        if (!f.kept) ++layout.dropped;
    }
    layout.pieces_size = size;
    return status::success();
}

/// The region layout (see the file comment) on a skin with UVs and the
/// regions "eye.L", "eye.R" and optionally "nose" and "mouth", mapped to the
/// skin's UVs (furrows crossing a seam are marked, not dropped). A skin
/// without both eye regions gives an empty layout (not an error).
inline status layout_face_furrows_from_regions(face_furrow_layout& out, const mesh& skin, const name_string* region_names,
                                               std::size_t region_count) {
    out.furrows.clear();
    out.points.clear();
    out.uvs.clear();
    out.pieces.clear();
    out.pieces_size = 0;
    out.dropped = out.crossing_seams = 0;
    if (region_count > 0 && !region_names) return status::error(errc::invalid_argument, "region name table is null");
    if (skin.uvs.size() != skin.vertex_count())
        return status::error(errc::invalid_mesh, "the skin has no UVs: furrows cannot be mapped to texture space");
    auto region = [&](const char* n) { return face_region_of(skin, find_region_name(region_names, region_count, n)); };
    const face_region eye_l = region("eye.L"), eye_r = region("eye.R");
    const face_region nose = region("nose"), mouth = region("mouth");
    if (!eye_l.found || !eye_r.found) return status::success();

    // Surface band widths: the texture-space band as a fraction of the skin's extent.
    glm::vec3 lo(3.4e38f), hi(-3.4e38f);
    for (const glm::vec3& p : skin.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const float extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    const glm::vec3 lateral(1, 0, 0), up(0, 1, 0), forward(0, 0, 1);
    const glm::vec3 mid = 0.5f * (eye_l.center + eye_r.center);
    const float spread = std::max(1e-6f, 0.5f * glm::length(eye_l.center - eye_r.center));
    const float er = std::max(eye_l.radius, eye_r.radius);
    for (int side = -1; side <= 1; side += 2) {
        const char* s = side > 0 ? "L" : "R";
        const face_region& eye = side > 0 ? eye_l : eye_r;
        const glm::vec3 lat = float(side) * lateral;
        for (int k = 0; k < 3; ++k) {  // forehead lines (brow raisers)
            const float h = er * (1.9f + 0.7f * float(k));
            detail::plan_furrow(out, "forehead", k, s, mid + up * h + lat * (0.08f * spread) - forward * (0.3f * er),
                                mid + up * h + lat * (0.9f * spread) - forward * (0.6f * er), 5, {{1, 0.8f}, {2, 0.6f}},
                                0.8f, 0.018f, extent);
        }
        // Glabella (brow lowerer): short vertical lines between the eyes.
        detail::plan_furrow(out, "glabella", -1, s, mid + lat * (0.22f * spread) + up * (0.6f * er) + forward * (0.2f * er),
                            mid + lat * (0.18f * spread) + up * (1.8f * er), 4, {{4, 1.0f}, {9, 0.4f}}, 1.0f, 0.016f, extent);
        // The eye opening's outer corner: its region's vertex farthest from the
        // midline (a point of the skin, so the furrow cannot collapse onto the
        // rim when the skin lies away from a corner guessed from the centre).
        glm::vec3 corner = eye.center + lat * (1.25f * eye.radius);
        {
            const region_id id = find_region_name(region_names, region_count, side > 0 ? "eye.L" : "eye.R");
            float best = -3.4e38f;
            for (std::size_t v = 0; v < skin.vertex_count(); ++v)
                if (skin.regions[v] == id && glm::dot(skin.positions[v] - eye.center, lat) > best) {
                    best = glm::dot(skin.positions[v] - eye.center, lat);
                    corner = skin.positions[v];
                }
        }
        for (int k = -1; k <= 1; ++k) {  // crow's feet (cheek raiser, lid tightener)
            const glm::vec3 dir = glm::normalize(lat + up * (0.45f * float(k)) - forward * 0.3f);
            detail::plan_furrow(out, "crows_feet", k + 1, s, corner, corner + dir * (1.1f * eye.radius), 3,
                                {{6, 1.0f}, {7, 0.6f}, {12, 0.3f}}, 0.9f, 0.012f, extent);
        }
        if (nose.found) {
            for (int k = 0; k < 2; ++k) {  // across the top of the snout, behind the nose
                const glm::vec3 c =
                    nose.center + (mid - nose.center) * (0.35f + 0.12f * float(k)) + up * (0.6f * nose.radius);
                detail::plan_furrow(out, "nose", k, s, c + lat * (0.05f * spread),
                                    c + lat * (0.5f * spread) - up * (0.2f * nose.radius), 4, {{9, 1.0f}, {10, 0.5f}},
                                    0.9f, 0.014f, extent);
            }
        }
        if (nose.found && mouth.found) {  // nasolabial fold: beside the nose down to the mouth corner
            const glm::vec3 top = nose.center + lat * (1.2f * nose.radius) - forward * (0.4f * nose.radius);
            const glm::vec3 corner = mouth.center + lat * (1.1f * mouth.radius) - forward * (0.5f * mouth.radius) +
                                     up * (0.3f * mouth.radius);
            detail::plan_furrow(out, "nasolabial", -1, s, top, corner, 5, {{10, 0.6f}, {11, 1.0f}, {12, 0.8f}, {13, 0.3f}},
                                1.1f, 0.022f, extent);
        }
        if (mouth.found) {  // lip corner line (depressor, dimpler)
            const glm::vec3 corner = mouth.center + lat * (1.15f * mouth.radius) - forward * (0.5f * mouth.radius);
            detail::plan_furrow(out, "mouth_corner", -1, s, corner,
                                corner - up * (0.9f * mouth.radius) - forward * (0.2f * mouth.radius), 3,
                                {{14, 0.7f}, {15, 1.0f}, {17, 0.5f}}, 0.8f, 0.012f, extent);
        }
    }
    return map_face_furrows(out, skin);
}

struct face_wrinkle_options {
    std::uint32_t texture_size = 512;  ///< color map width and height
    std::uint8_t base_rgba[4] = {205, 160, 138, 255};
    /// Optional base colour map (texture_size square, e.g. paint_skin_base_color);
    /// replaces the plain base_rgba.
    const image_rgba8* base_color = nullptr;
    std::uint64_t seed = 1;            ///< microstructure seed; furrow f uses seed + f
    float deviation = 0.002f;          ///< furrow lateral deviation, fraction of the texture width
    float micro_scale = 0.25f;
    bool normal_map = false;
    wrinkle_drive drive = wrinkle_drive::action_units;
};

/// The wrinkle runtime of a layout's kept furrows over a plain base color
/// with a Delaunay microstructure; each action unit is bound to the furrows
/// that name it. Drawn once (neutral, not aged) before it is returned. A
/// layout drawn on the surface (draw_face_furrows, at texture_size) gives
/// its pieces; otherwise (and always under the strain drive) the furrows
/// are drawn by their UV points, leaving out those that cross a seam.
inline result<wrinkle_runtime> make_face_wrinkle_runtime(const face_furrow_layout& layout, const mesh& skin,
                                                         const face_wrinkle_options& o,
                                                         const context& ctx = default_context()) {
    if (o.texture_size < 16 || o.texture_size > 8192)
        return status::error(errc::invalid_argument, "wrinkle texture size %u must be within 16..8192", o.texture_size);
    if (layout.uvs.size() != layout.points.size())
        return status::error(errc::invalid_argument, "the furrow layout is not mapped to texture space");
    const bool by_pieces = layout.drawn() && o.drive != wrinkle_drive::strain;
    if (by_pieces && layout.pieces_size != o.texture_size)
        return status::error(errc::invalid_argument, "the furrows were drawn for a %u texture, the wrinkle texture is %u",
                             layout.pieces_size, o.texture_size);
    const std::uint32_t size = o.texture_size;
    image_rgba8 base(ctx);
    base.width = base.height = size;
    if (o.base_color) {
        if (o.base_color->width != size || o.base_color->height != size ||
            o.base_color->pixels.size() != std::size_t(size) * size * 4)
            return status::error(errc::invalid_argument, "the base colour map is %ux%u, the wrinkle texture %ux%u",
                                 o.base_color->width, o.base_color->height, size, size);
        base.pixels.assign(o.base_color->pixels.begin(), o.base_color->pixels.end());
    } else {
        base.pixels.assign(std::size_t(size) * size * 4, 0);
        for (std::size_t i = 0; i < std::size_t(size) * size; ++i)
            for (int c = 0; c < 4; ++c) base.pixels[4 * i + std::size_t(c)] = o.base_rgba[c];
    }
    microstructure_params mp;
    mp.width = mp.height = size;
    mp.edge_size = std::max(8.0f, float(size) / 24.0f);
    mp.seed = o.seed;
    auto micro = make_microstructure(mp, nullptr, ctx);
    if (!micro) {
        status e = micro.error();
        return e.prepend("microstructure: ");
    }

    vector<runtime_furrow> furrows = ctx.make_vector<runtime_furrow>();
    vector<std::size_t> plan_of = ctx.make_vector<std::size_t>();
    for (std::size_t f = 0; f < layout.furrows.size(); ++f) {
        const face_furrow& p = layout.furrows[f];
        if (!p.kept || (!by_pieces && p.crosses_seam)) continue;
        runtime_furrow rf;
        if (by_pieces) {
            rf.stamps = layout.pieces.data() + p.first_piece;
            rf.stamp_count = p.piece_count;
        } else {
            rf.points = layout.uvs.data() + p.first;
            rf.point_count = p.count;
        }
        rf.params.band = p.band;
        rf.params.depth = p.depth;
        rf.params.seed = o.seed + f;
        rf.params.deviation = o.deviation;
        rf.rest = 0.0f;
        furrows.push_back(rf);
        plan_of.push_back(f);
    }
    // The action unit table: each action unit with the furrows it deepens, in FACS order.
    vector<int> au_numbers = ctx.make_vector<int>();
    for (std::size_t f : plan_of)
        for (std::size_t a = 0; a < layout.furrows[f].au_count; ++a)
            if (std::find(au_numbers.begin(), au_numbers.end(), layout.furrows[f].aus[a]) == au_numbers.end())
                au_numbers.push_back(layout.furrows[f].aus[a]);
    std::sort(au_numbers.begin(), au_numbers.end());
    vector<au_furrow> pairs = ctx.make_vector<au_furrow>();
    vector<std::size_t> start = ctx.make_vector<std::size_t>(au_numbers.size() + 1, 0);
    for (std::size_t i = 0; i < au_numbers.size(); ++i) {
        start[i] = pairs.size();
        for (std::size_t k = 0; k < plan_of.size(); ++k) {
            const face_furrow& p = layout.furrows[plan_of[k]];
            for (std::size_t a = 0; a < p.au_count; ++a)
                if (p.aus[a] == au_numbers[i]) pairs.push_back({static_cast<std::uint32_t>(k), p.au_weights[a]});
        }
    }
    start[au_numbers.size()] = pairs.size();
    vector<action_unit_binding> bindings = ctx.make_vector<action_unit_binding>(au_numbers.size());
    for (std::size_t i = 0; i < au_numbers.size(); ++i) {
        bindings[i].au = au_numbers[i];
        bindings[i].furrows = pairs.data() + start[i];
        bindings[i].furrow_count = start[i + 1] - start[i];
    }
    runtime_setup setup;
    setup.base_color = &base;
    setup.microstructure = &*micro;
    setup.furrows = furrows.data();
    setup.furrow_count = furrows.size();
    setup.action_units = bindings.data();
    setup.action_unit_count = bindings.size();
    setup.rest_mesh = view_of(skin);
    setup.params.normal_map = o.normal_map;
    setup.params.shading.micro_scale = o.micro_scale;
    setup.params.drive = o.drive;
    auto rt = wrinkle_runtime::create(setup, ctx);
    if (!rt) {
        status e = rt.error();
        return e.prepend("wrinkle runtime: ");
    }
    return rt;
}

PELT_NAMESPACE_END

#endif  // PELT_WRINKLES_FACE_FURROWS_HPP
