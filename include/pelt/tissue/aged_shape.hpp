// pelt/tissue/aged_shape.hpp - the aged face shape: the skin moves toward an
// older shape as it ages (hollow cheeks, a lowered nose tip, sagging jowls).
//
// Technique: Wu, Kalra, Moccozet, Magnenat-Thalmann, "Simulating wrinkles and
// skin aging", The Visual Computer 1999, section 4.3: besides the wrinkles,
// an aged face changes shape, which they obtain by interpolating between the
// young face and an older face geometry by age. pelt builds the older
// geometry as a displacement field on the rest skin from a few features, each
// a smooth bump of radius r around a centre c:
//     d(p) = sum_k  w_k(|p - c_k|) (offset_k - sink_k n(p)),
//     w(s) = (1 - (s / r)^2)^2 for s < r, 0 beyond
// (n: the vertex normal; a positive sink hollows the skin, an offset moves it:
// a sag, a lowered nose tip). w is C1 at the rim, so the aged skin has no
// crease there. The shape at age a in [0, 1] (pelt's age, as the wrinkle
// runtime's) is rest + a d: creature::set_age() applies it. Near spheres the
// skin must stay out of (the eyeballs) the displacement fades out: it is
// scaled by smoothstep(0, R, distance to the sphere's surface), R its radius,
// so a vertex outside never enters one while every move is under 0.88 R.
//
// aged_face_features() places the features on a face from its regions:
// a hollow at the centroid of each side's cheek region, the nose tip (the
// centroid of the nose region) lowered, and at each mouth corner (the mouth
// region's vertex furthest back on each side, pelt's creatures face +z) a sag;
// sizes are fractions of the skin's bounding-box diagonal, so a creature of
// any size ages alike. A face without one of the regions gets the others.
//
// Complexity: O(V * features). Allocates only the output (through the
// context of the vector given).
#ifndef PELT_TISSUE_AGED_SHAPE_HPP
#define PELT_TISSUE_AGED_SHAPE_HPP

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/name.hpp"
#include "pelt/core/shapes.hpp"
#include "pelt/core/status.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>

PELT_NAMESPACE_BEGIN

/// One feature of the aged shape (model units, at full age).
struct aged_shape_feature {
    glm::vec3 center{0.0f};
    float radius = 0.0f;      ///< > 0: the skin within it moves
    glm::vec3 offset{0.0f};   ///< translation at the centre (a sag, a lowered nose tip)
    float sink = 0.0f;        ///< inward along the vertex normal at the centre (> 0 hollows, < 0 swells)
};

/// The feature weight at distance s from its centre: (1 - (s/r)^2)^2 inside r.
inline float aged_shape_falloff(float s, float r) noexcept {
    if (!(r > 0.0f) || !(s < r)) return 0.0f;
    const float t = 1.0f - (s / r) * (s / r);
    return t * t;
}

/// The aged shape's displacement at full age, one per skin vertex (see the
/// file comment). The skin needs positions and one normal per vertex; the
/// displacement fades out near the `keep_out` spheres (the eyeballs).
inline status aged_shape_displacement(vector<glm::vec3>& out, const mesh& skin, const aged_shape_feature* features,
                                      std::size_t count, const sphere* keep_out = nullptr,
                                      std::size_t keep_out_count = 0) {
    if (count > 0 && !features)
        return status::error(errc::invalid_argument, "%zu aged-shape features announced, the array is null", count);
    if (keep_out_count > 0 && !keep_out)
        return status::error(errc::invalid_argument, "%zu keep-out spheres announced, the array is null",
                             keep_out_count);
    for (std::size_t k = 0; k < keep_out_count; ++k) {
        const sphere& b = keep_out[k];
        if (!std::isfinite(b.center.x) || !std::isfinite(b.center.y) || !std::isfinite(b.center.z) ||
            !(b.radius > 0.0f) || !std::isfinite(b.radius))
            return status::error(errc::invalid_argument,
                                 "keep-out sphere %zu: the centre must be finite and the radius > 0 (got %g)", k,
                                 double(b.radius));
    }
    if (skin.normals.size() != skin.positions.size())
        return status::error(errc::invalid_argument,
                             "the aged shape needs one normal per skin vertex (%zu normals, %zu vertices): call "
                             "compute_vertex_normals first",
                             skin.normals.size(), skin.positions.size());
    for (std::size_t k = 0; k < count; ++k) {
        const aged_shape_feature& f = features[k];
        const bool finite = std::isfinite(f.center.x) && std::isfinite(f.center.y) && std::isfinite(f.center.z) &&
                            std::isfinite(f.offset.x) && std::isfinite(f.offset.y) && std::isfinite(f.offset.z) &&
                            std::isfinite(f.sink);
        if (!finite || !(f.radius > 0.0f) || !std::isfinite(f.radius))
            return status::error(errc::invalid_argument,
                                 "aged-shape feature %zu: centre, offset and sink must be finite and the radius > 0 "
                                 "(got %g)",
                                 k, double(f.radius));
    }
    out.assign(skin.positions.size(), glm::vec3(0.0f));
    for (std::size_t k = 0; k < count; ++k) {
        const aged_shape_feature& f = features[k];
        for (std::size_t v = 0; v < skin.positions.size(); ++v) {
            const float w = aged_shape_falloff(glm::length(skin.positions[v] - f.center), f.radius);
            if (w > 0.0f) out[v] += w * (f.offset - f.sink * skin.normals[v]);
        }
    }
    for (std::size_t k = 0; k < keep_out_count; ++k)
        for (std::size_t v = 0; v < skin.positions.size(); ++v) {
            const float t = (glm::length(skin.positions[v] - keep_out[k].center) - keep_out[k].radius) / keep_out[k].radius;
            if (t >= 1.0f) continue;
            out[v] *= t <= 0.0f ? 0.0f : t * t * (3.0f - 2.0f * t);
        }
    return status::success();
}

/// Where aged_face_features() puts the older shape; sizes are fractions of
/// the skin's bounding-box diagonal (0 leaves a feature out).
struct aged_face_options {
    float cheek_hollow = 0.02f, cheek_radius = 0.09f;  ///< each side's cheek sinks
    float nose_drop = 0.02f, nose_radius = 0.09f;      ///< the nose tip moves down
    float jowl_sag = 0.018f, jowl_radius = 0.08f;      ///< the skin at the mouth corners moves down
    glm::vec3 up{0.0f, 1.0f, 0.0f};                      ///< the model's up (non-zero)
    const char* cheek_region = "cheek";
    const char* nose_region = "nose";
    const char* mouth_region = "mouth";
};

/// The aged-shape features of a face from its region labels (see the file
/// comment): region_names index skin.regions; the sides are the two sides
/// of `plane`. Clears `out`; a face without the regions gets no feature.
inline status aged_face_features(vector<aged_shape_feature>& out, const mesh& skin, const name_string* region_names,
                                 std::size_t region_count, const mirror_plane& plane, const aged_face_options& o = {}) {
    out.clear();
    if (region_count > 0 && !region_names)
        return status::error(errc::invalid_argument, "%zu region names announced, the array is null", region_count);
    const float sizes[6] = {o.cheek_hollow, o.cheek_radius, o.nose_drop, o.nose_radius, o.jowl_sag, o.jowl_radius};
    for (float s : sizes)
        if (!(s >= 0.0f && s <= 1.0f))
            return status::error(errc::invalid_argument,
                                 "aged face sizes are fractions of the skin's diagonal in [0, 1] (got %g)", double(s));
    const float up_len = glm::length(o.up);
    if (!(up_len > 0.0f) || !std::isfinite(up_len))
        return status::error(errc::invalid_argument, "the aged face's up direction must be finite and non-zero");
    if (skin.regions.size() != skin.positions.size() || skin.positions.empty()) return status::success();
    const glm::vec3 up = o.up / up_len;
    glm::vec3 lo = skin.positions[0], hi = skin.positions[0];
    for (const glm::vec3& p : skin.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const float diag = glm::length(hi - lo);
    if (!(diag > 0.0f) || !std::isfinite(diag)) return status::success();
    auto label = [&](const char* name) -> std::uint32_t {
        if (!name) return 0xFFFFFFFFu;
        for (std::size_t i = 0; i < region_count; ++i)
            if (region_names[i] == name) return std::uint32_t(i);
        return 0xFFFFFFFFu;
    };
    const std::uint32_t cheek = label(o.cheek_region), nose = label(o.nose_region), mouth = label(o.mouth_region);
    for (int side = -1; side <= 1; side += 2) {
        // the cheek's centroid on this side
        glm::dvec3 sum(0.0);
        std::size_t n = 0;
        std::uint32_t corner = 0xFFFFFFFFu;
        for (std::size_t v = 0; v < skin.positions.size(); ++v) {
            const glm::vec3& p = skin.positions[v];
            if (plane.signed_distance(p) * float(side) <= 0.0f) continue;
            if (skin.regions[v] == cheek) sum += glm::dvec3(p), ++n;
            if (skin.regions[v] == mouth && (corner == 0xFFFFFFFFu || p.z < skin.positions[corner].z))
                corner = std::uint32_t(v);
        }
        if (n >= 3 && o.cheek_hollow > 0.0f && o.cheek_radius > 0.0f) {
            aged_shape_feature f;
            f.center = glm::vec3(sum / double(n));
            f.radius = o.cheek_radius * diag;
            f.sink = o.cheek_hollow * diag;
            out.push_back(f);
        }
        if (corner != 0xFFFFFFFFu && o.jowl_sag > 0.0f && o.jowl_radius > 0.0f) {
            aged_shape_feature f;
            f.center = skin.positions[corner];
            f.radius = o.jowl_radius * diag;
            f.offset = -up * (o.jowl_sag * diag);
            out.push_back(f);
        }
    }
    glm::dvec3 sum(0.0);
    std::size_t n = 0;
    for (std::size_t v = 0; v < skin.positions.size(); ++v)
        if (skin.regions[v] == nose) sum += glm::dvec3(skin.positions[v]), ++n;
    if (n >= 3 && o.nose_drop > 0.0f && o.nose_radius > 0.0f) {
        aged_shape_feature f;
        f.center = glm::vec3(sum / double(n));
        f.radius = o.nose_radius * diag;
        f.offset = -up * (o.nose_drop * diag);
        out.push_back(f);
    }
    return status::success();
}

PELT_NAMESPACE_END

#endif  // PELT_TISSUE_AGED_SHAPE_HPP
