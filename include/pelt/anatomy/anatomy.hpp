// pelt/anatomy/anatomy.hpp - the anatomy a skin grows from, after
// "Anatomy-guided bottom-up creature skinning" (Navarro Newball, Herrera
// Botero, Loaiza Buitrago): named parts (bones, muscles, organs, marker
// spheres), each with a region label, and the creature's mirror plane.
//
// Conventions: +x is the creature's left (parts named "*.L" lie on the
// positive side of the mirror plane, "*.R" on the negative side), +y is up,
// +z points forward (out of the snout). Units are meters unless unit_scale
// says otherwise.
//
// Names and regions are pelt::name_string: short, held in place (no
// allocation at all), compared with string literals; everything large
// (meshes, spheres and capsules) allocates through the context. validate() is O(total vertices +
// parts^2 name comparisons) and allocates nothing.
#ifndef PELT_ANATOMY_ANATOMY_HPP
#define PELT_ANATOMY_ANATOMY_HPP

#include "pelt/core/config.hpp"
#include "pelt/core/adapter.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/shapes.hpp"
#include "pelt/core/name.hpp"
#include "pelt/core/status.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>

PELT_NAMESPACE_BEGIN

enum class part_kind : std::uint8_t { bone, muscle, organ, marker };

constexpr const char* part_kind_name(part_kind k) noexcept {
    switch (k) {
        case part_kind::bone: return "bone";
        case part_kind::muscle: return "muscle";
        case part_kind::organ: return "organ";
        case part_kind::marker: return "marker";
    }
    return "unknown";
}

/// One named piece of anatomy. Its geometry is any mix of a triangle mesh,
/// spheres (eyeballs, markers) and capsules (muscle centerline chains: each
/// capsule is one segment of the chain, in order).
struct anatomy_part {
    name_string name;    ///< e.g. "bone.skull", "muscle.masseter.L", "organ.eye.L", "marker.neck.0"
    part_kind kind = part_kind::bone;
    name_string region;  ///< e.g. "skull", "jaw", "eye.L", "nose", "mouth", "ear_root.L", "neck"
    pelt::mesh mesh;
    vector<sphere> spheres;
    vector<capsule> capsules;
    /// The warm towel fits the skin to this part and keeps it inside the skin.
    /// false for guides that only shape the feature points and may stick out
    /// of the skin (the ear markers of an ear attached later).
    bool fit = true;

    explicit anatomy_part(const context& ctx = default_context())
        : mesh(ctx), spheres(ctx.allocator_for<sphere>()), capsules(ctx.allocator_for<capsule>()) {}
};

/// Points p with dot(normal, p) == offset. normal need not be unit length
/// (validate() requires it to be non-zero); use signed_distance() for
/// metric distances.
struct mirror_plane {
    glm::vec3 normal{1.0f, 0.0f, 0.0f};
    float offset = 0.0f;

    glm::vec3 unit_normal() const noexcept {
        const float l = glm::length(normal);
        return l > 0.0f ? normal / l : glm::vec3(1.0f, 0.0f, 0.0f);
    }
    float signed_distance(const glm::vec3& p) const noexcept {
        const float l = glm::length(normal);
        return l > 0.0f ? (glm::dot(normal, p) - offset) / l : 0.0f;
    }
    glm::vec3 project(const glm::vec3& p) const noexcept { return p - signed_distance(p) * unit_normal(); }
    glm::vec3 reflect(const glm::vec3& p) const noexcept { return p - 2.0f * signed_distance(p) * unit_normal(); }
};

/// A facial muscle as a bicubic B-spline patch (Wu et al. 1999): its
/// bone-side sheet, fibres along u from the origin (u = 0) to the insertion
/// (u = 1); open in both directions for a linear muscle, closed in v (a ring)
/// for a sphincter, whose u runs from the outer ring inward. The tissue
/// model (pelt/tissue) makes its muscles from these; the design operations
/// (key points on the skin, symmetry copy, sub-muscles) are in
/// pelt/anatomy/muscle_sheet.hpp.
struct muscle_sheet {
    name_string name;      ///< e.g. "zygomaticus_major.L" (FACS names let the action-unit table find it)
    name_string region;    ///< the skin region it lies under, e.g. "cheek"
    vector<glm::vec3> control;  ///< count_u * count_v points, u fastest: control[j * count_u + i]
    std::uint32_t count_u = 0, count_v = 0;
    bool closed_v = false;         ///< a sphincter ring
    float anchor = 0.0f;           ///< fibre parameter that stays put
    float max_contraction = 0.3f;  ///< fibre shortening at full activation, (0, 0.9]
    float thickness = 0.003f;      ///< belly thickness (anatomy units)
    float influence_radius = 0.008f;  ///< skin is moved up to this far beyond the patch edge
    float influence_depth = 0.025f;   ///< ... and this far from the sheet along its normal

    explicit muscle_sheet(const context& ctx = default_context()) : control(ctx.allocator_for<glm::vec3>()) {}
};

struct anatomy {
    vector<anatomy_part> parts;
    vector<muscle_sheet> muscles;  ///< patch muscles (optional; the tissue model's)
    mirror_plane plane;
    float unit_scale = 1.0f;  ///< meters per unit

    explicit anatomy(const context& ctx = default_context())
        : parts(ctx.allocator_for<anatomy_part>()), muscles(ctx.allocator_for<muscle_sheet>()) {}
};

/// A sheet's grid: counts that match its control points, at least 2 x 2
/// (3 around a ring), finite points, parameters in range.
inline status validate(const muscle_sheet& m) {
    const char* nm = m.name.c_str();
    if (m.name.truncated() || m.region.truncated())
        return status::error(errc::invalid_argument, "muscle sheet '%s...' (region '%s') has a name longer than %zu characters",
                             nm, m.region.c_str(), name_string::capacity);
    const std::size_t min_v = m.closed_v ? 3 : 2;
    if (m.count_u < 2 || m.count_v < min_v)
        return status::error(errc::invalid_argument, "muscle sheet '%s' has %u x %u control points, at least 2 x %zu are needed",
                             nm, m.count_u, m.count_v, min_v);
    if (std::size_t(m.count_u) * m.count_v != m.control.size())
        return status::error(errc::invalid_argument, "muscle sheet '%s' has %zu control points for a %u x %u grid", nm,
                             m.control.size(), m.count_u, m.count_v);
    for (std::size_t i = 0; i < m.control.size(); ++i)
        if (!detail::finite3(m.control[i]))
            return status::error(errc::invalid_argument, "muscle sheet '%s' control point %zu is NaN or infinite", nm, i);
    if (!(m.anchor >= 0.0f && m.anchor <= 1.0f) || !(m.max_contraction > 0.0f && m.max_contraction <= 0.9f) ||
        !(m.thickness > 0.0f && m.thickness < 1e6f) || !(m.influence_radius > 0.0f && m.influence_radius < 1e6f) ||
        !(m.influence_depth > 0.0f && m.influence_depth < 1e6f))
        return status::error(errc::invalid_argument,
                             "muscle sheet '%s': anchor %g must be in [0, 1], max_contraction %g in (0, 0.9], thickness "
                             "%g and influence %g / %g positive",
                             nm, double(m.anchor), double(m.max_contraction), double(m.thickness),
                             double(m.influence_radius), double(m.influence_depth));
    return status::success();
}

/// Which side of the mirror plane a part belongs to, from its name suffix:
/// +1 for "*.L", -1 for "*.R", 0 for midline parts (which may cross).
inline int part_side(const anatomy_part& p) noexcept {
    const std::size_t n = p.name.size();
    if (n >= 2 && p.name[n - 2] == '.') {
        if (p.name[n - 1] == 'L') return 1;
        if (p.name[n - 1] == 'R') return -1;
    }
    return 0;
}

constexpr std::size_t no_part = static_cast<std::size_t>(-1);

/// Index of the part called `name`, or no_part.
inline std::size_t find_part(const anatomy& a, const char* name) noexcept {
    for (std::size_t i = 0; i < a.parts.size(); ++i)
        if (a.parts[i].name == name) return i;
    return no_part;
}

namespace detail {
/// A part is on the wrong side when any of its geometry reaches further than
/// `tolerance` across the plane from its side.
inline bool part_crosses(const anatomy_part& p, const mirror_plane& plane, int side, float tolerance) noexcept {
    auto bad = [&](const glm::vec3& q, float r) { return side * plane.signed_distance(q) + r < -tolerance; };
    for (const glm::vec3& q : p.mesh.positions)
        if (bad(q, 0.0f)) return true;
    for (const sphere& s : p.spheres)
        if (bad(s.center, 0.0f)) return true;
    for (const capsule& c : p.capsules)
        if (bad(c.a, 0.0f) || bad(c.b, 0.0f)) return true;
    return false;
}
}  // namespace detail

/// Check an anatomy: at least one part; unique, non-empty names; a region
/// per part; some geometry per part (markers need spheres); finite values,
/// positive radii; meshes valid (indices in range, a multiple of three);
/// "*.L" parts on the positive side of the plane and "*.R" parts on the
/// negative side (centres and vertices, with a tolerance of 1e-4 of the
/// anatomy's size); a non-zero, finite plane normal and unit scale.
inline status validate(const anatomy& a) {
    if (a.parts.empty()) return status::error(errc::invalid_argument, "anatomy has no parts: add bones, muscles, organs or markers");
    if (!detail::finite3(a.plane.normal) || !std::isfinite(a.plane.offset) || glm::length(a.plane.normal) < 1e-20f)
        return status::error(errc::invalid_argument,
                             "mirror plane normal (%g, %g, %g) offset %g must be finite with a non-zero normal",
                             double(a.plane.normal.x), double(a.plane.normal.y), double(a.plane.normal.z),
                             double(a.plane.offset));
    if (!(a.unit_scale > 0.0f) || !std::isfinite(a.unit_scale))
        return status::error(errc::invalid_argument, "anatomy unit_scale %g must be a positive finite number of meters per unit",
                             double(a.unit_scale));
    aabb box;
    for (std::size_t i = 0; i < a.parts.size(); ++i) {
        const anatomy_part& p = a.parts[i];
        const char* nm = p.name.c_str();
        if (p.name.empty()) return status::error(errc::invalid_argument, "anatomy part %zu has an empty name", i);
        if (p.name.truncated() || p.region.truncated())
            return status::error(errc::invalid_argument, "anatomy part %zu ('%s...', region '%s') has a name longer than %zu characters",
                                 i, nm, p.region.c_str(), name_string::capacity);
        for (std::size_t j = 0; j < i; ++j)
            if (a.parts[j].name == p.name)
                return status::error(errc::invalid_argument, "anatomy parts %zu and %zu are both named '%s'", j, i, nm);
        if (p.region.empty()) return status::error(errc::invalid_argument, "anatomy part '%s' has no region label", nm);
        if (static_cast<unsigned>(p.kind) > static_cast<unsigned>(part_kind::marker))
            return status::error(errc::invalid_argument, "anatomy part '%s' has an unknown kind %u", nm, unsigned(p.kind));
        if (p.kind == part_kind::marker && p.spheres.empty())
            return status::error(errc::invalid_argument, "marker '%s' has no sphere: markers need a centre and a radius", nm);
        if (p.mesh.positions.empty() && p.spheres.empty() && p.capsules.empty())
            return status::error(errc::invalid_mesh, "anatomy part '%s' (%s) has no geometry: give a mesh, spheres or capsules",
                                 nm, part_kind_name(p.kind));
        if (!p.mesh.positions.empty() || !p.mesh.indices.empty()) {
            status s = validate(view_of(p.mesh));
            if (!s.ok()) {
                char prefix[160];
                std::snprintf(prefix, sizeof(prefix), "anatomy part '%s' mesh: ", nm);
                return s.prepend(prefix);
            }
            if (p.mesh.indices.empty())
                return status::error(errc::invalid_mesh, "anatomy part '%s' mesh has %zu vertices but no triangles", nm,
                                     p.mesh.positions.size());
        }
        for (std::size_t k = 0; k < p.spheres.size(); ++k) {
            const sphere& s = p.spheres[k];
            if (!detail::finite3(s.center) || !std::isfinite(s.radius))
                return status::error(errc::invalid_argument, "anatomy part '%s' sphere %zu has a NaN or infinite value", nm, k);
            if (!(s.radius > 0.0f))
                return status::error(errc::invalid_argument, "anatomy part '%s' sphere %zu has radius %g: it must be positive",
                                     nm, k, double(s.radius));
            box.expand(s.center);
        }
        for (std::size_t k = 0; k < p.capsules.size(); ++k) {
            const capsule& c = p.capsules[k];
            if (!detail::finite3(c.a) || !detail::finite3(c.b) || !std::isfinite(c.radius))
                return status::error(errc::invalid_argument, "anatomy part '%s' capsule %zu has a NaN or infinite value", nm, k);
            if (!(c.radius > 0.0f))
                return status::error(errc::invalid_argument, "anatomy part '%s' capsule %zu has radius %g: it must be positive",
                                     nm, k, double(c.radius));
            box.expand(c.a);
            box.expand(c.b);
        }
        for (const glm::vec3& q : p.mesh.positions) box.expand(q);
    }
    for (std::size_t i = 0; i < a.muscles.size(); ++i) {
        const muscle_sheet& m = a.muscles[i];
        PELT_TRY(validate(m));
        if (m.name.empty()) return status::error(errc::invalid_argument, "muscle sheet %zu has an empty name", i);
        for (std::size_t j = 0; j < i; ++j)
            if (a.muscles[j].name == m.name)
                return status::error(errc::invalid_argument, "muscle sheets %zu and %zu are both named '%s'", j, i,
                                     m.name.c_str());
    }
    const float size = box.empty() ? 0.0f : glm::length(box.extent());
    const float tolerance = 1e-4f * size;
    for (const anatomy_part& p : a.parts) {
        const int side = part_side(p);
        if (side != 0 && detail::part_crosses(p, a.plane, side, tolerance))
            return status::error(errc::invalid_argument,
                                 "anatomy part '%s' is on the wrong side of the mirror plane: '.%c' parts must lie where "
                                 "dot(normal, p) %s offset",
                                 p.name.c_str(), side > 0 ? 'L' : 'R', side > 0 ? ">=" : "<=");
    }
    return status::success();
}

PELT_NAMESPACE_END

#endif  // PELT_ANATOMY_ANATOMY_HPP
