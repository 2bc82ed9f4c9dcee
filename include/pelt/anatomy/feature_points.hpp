// pelt/anatomy/feature_points.hpp - feature points generated from the
// anatomy, after "Anatomy-guided bottom-up creature skinning" (Navarro
// Newball, Herrera Botero, Loaiza Buitrago), section on feature points and
// its Figure 4:
//   muscle_path    points at a threshold along the path of a muscle (capsule chain)
//   extremes       leftmost / rightmost / lowest / uppermost / front / back vertex of a part plus a threshold
//   eyelid_ring    a ring around an eyeball sphere centre at distance R + d, at inclination alpha from the gaze (Fig. 4A)
//   marker_axis    rings around the main axis of marker spheres at radii D0, D1, D2 (Fig. 4B); for ears only the
//                  root ring is projected
//   plane_outline  the outline of parts as seen across the mirror plane (the nose's boundary, the head profile)
//   displaced      points of another generator moved by a vector
//   mirrored       points of another generator reflected across the mirror plane
//   points         explicit points
// Every point carries its region label and flags (on a hole boundary, on the
// midline, projected into the skin or not). A skin_recipe lists generators,
// the outline of the half skin (a loop of generator chains), and the
// data-driven topology rules the triangulation is filtered with.
//
// Frame: the skin side is +plane normal (the creature's left for x = 0);
// "forward" is +z projected into the plane and "up" is forward x normal
// (+y for the default plane). Angles in the plane are measured from forward
// toward up, in degrees.
//
// Complexity: O(points + vertices of the parts that extremes/plane_outline
// read x directions). Allocations: the output vectors (context allocator);
// names are pelt::name_string (held in place, never allocated).
#ifndef PELT_ANATOMY_FEATURE_POINTS_HPP
#define PELT_ANATOMY_FEATURE_POINTS_HPP

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string_view>

PELT_NAMESPACE_BEGIN

enum class generator_kind : std::uint8_t { muscle_path, extremes, eyelid_ring, marker_axis, plane_outline, displaced, mirrored, points };

constexpr const char* generator_kind_name(generator_kind k) noexcept {
    switch (k) {
        case generator_kind::muscle_path: return "muscle_path";
        case generator_kind::extremes: return "extremes";
        case generator_kind::eyelid_ring: return "eyelid_ring";
        case generator_kind::marker_axis: return "marker_axis";
        case generator_kind::plane_outline: return "plane_outline";
        case generator_kind::displaced: return "displaced";
        case generator_kind::mirrored: return "mirrored";
        case generator_kind::points: return "points";
    }
    return "unknown";
}

/// Bits of feature_generator::which (extremes), in world axes.
enum extreme_bits : std::uint8_t {
    extreme_left = 1,    ///< +x
    extreme_right = 2,   ///< -x
    extreme_up = 4,      ///< +y
    extreme_down = 8,    ///< -y
    extreme_front = 16,  ///< +z
    extreme_back = 32,   ///< -z
};

/// One generator. Which fields matter depends on `kind` (see each field).
struct feature_generator {
    name_string name;             ///< unique; outline entries and sources refer to it
    generator_kind kind = generator_kind::points;
    vector<name_string> parts;    ///< source parts (marker_axis: markers in axis order; others: the first, or all for plane_outline/extremes)
    name_string source;           ///< displaced / mirrored: the generator whose points are used (must come earlier)
    name_string region;           ///< region label; empty: the first part's region (or the source's)
    vector<name_string> ring_regions;  ///< marker_axis: a region per ring (empty: `region`)
    int count = 8;                ///< points per path / ring / sweep
    float threshold = 0.0f;       ///< muscle_path, extremes, plane_outline: distance added outward
    float distance = 0.0f;        ///< eyelid_ring: d (the ring is at R + d from the centre)
    float inclination_deg = 45.0f;  ///< eyelid_ring: alpha, the angle between the gaze and the ring's points
    glm::vec3 direction{0.0f};    ///< eyelid_ring: gaze; muscle_path: offset direction; displaced: the displacement
                                  ///< (zero: outward, along the plane normal on the skin side)
    vector<float> radii;          ///< marker_axis: D0, D1, D2, ... per marker (empty: the sphere radii)
    float angle_begin_deg = -90.0f, angle_end_deg = 90.0f;  ///< marker_axis: ring arc (0 = outward);
                                                            ///< plane_outline: sweep (0 = forward, 90 = up) of rays
                                                            ///< from points[0] (or the parts' box centre)
    float t_begin = 0.0f, t_end = 1.0f;  ///< muscle_path: the stretch of the chain (arc length fraction)
    std::uint8_t which = 0;       ///< extremes: extreme_bits
    int projected_rings = 1000;   ///< marker_axis: rings past this one are generated but not projected (ears)
    int ring_begin = 0, ring_end = 1000;  ///< marker_axis: emit rings [ring_begin, ring_end) (the axis uses all markers)
    bool hole = false;            ///< the points lie on a hole boundary (eyes, mouth, neck opening)
    bool closed = false;          ///< the chain is a closed loop (eyelid rings: a hole constraint with a seed inside)
    bool midline = false;         ///< the points lie on the mirror plane (snapped onto it)
    bool project = true;          ///< the points enter the skin triangulation
    vector<glm::vec3> points;     ///< points: explicit positions

    explicit feature_generator(const context& ctx = default_context())
        : parts(ctx.allocator_for<name_string>()), ring_regions(ctx.allocator_for<name_string>()),
          radii(ctx.allocator_for<float>()), points(ctx.allocator_for<glm::vec3>()) {}
};

enum class rule_kind : std::uint8_t {
    at_most_two,  ///< no triangle joins more than two points of any one of `regions` (hole regions)
    joins_only,   ///< a triangle with a point of `regions` joins only points of `allowed`
};

struct topology_rule {
    name_string name;
    rule_kind kind = rule_kind::at_most_two;
    vector<name_string> regions;
    vector<name_string> allowed;

    explicit topology_rule(const context& ctx = default_context())
        : regions(ctx.allocator_for<name_string>()), allowed(ctx.allocator_for<name_string>()) {}
};

/// The "holes" rule: no triangle joins more than two points of any one of
/// these regions, so each stays an opening (eyes, nose, mouth).
template <class Names>
topology_rule holes_rule(const Names& hole_regions, const context& ctx = default_context()) {
    topology_rule rule(ctx);
    rule.name = "holes";
    rule.kind = rule_kind::at_most_two;
    for (const auto& n : hole_regions) rule.regions.push_back(name_string(n));
    return rule;
}

/// The "lower neck" rule: the ring where the skin ends below the neck joins
/// only the neck (never the jaw or the ears above it).
inline topology_rule lower_neck_rule(const context& ctx = default_context()) {
    topology_rule rule(ctx);
    rule.name = "lower neck";
    rule.kind = rule_kind::joins_only;
    rule.regions.push_back("neck.lower");
    rule.allowed.push_back("neck");
    return rule;
}

/// Everything the bottom-up skin needs besides the anatomy.
struct skin_recipe {
    vector<feature_generator> generators;
    /// The half skin's outer boundary: generator names in loop order, a
    /// leading '-' walks that generator's points backwards. Consecutive
    /// chains are joined by an edge; the last joins the first.
    vector<name_string> outline;
    vector<topology_rule> rules;

    explicit skin_recipe(const context& ctx = default_context())
        : generators(ctx.allocator_for<feature_generator>()), outline(ctx.allocator_for<name_string>()),
          rules(ctx.allocator_for<topology_rule>()) {}
};

enum feature_flags : std::uint8_t {
    feature_hole = 1,
    feature_midline = 2,
    feature_projected = 4,
};

struct feature_point {
    glm::vec3 position{0.0f};
    region_id region = no_region;
    std::uint16_t generator = 0;  ///< index into the recipe's generators
    std::uint8_t flags = 0;
};

/// Feature points of a recipe, with the region names table (region ids
/// index it) and each generator's range of points.
struct feature_set {
    vector<feature_point> points;
    vector<name_string> region_names;
    vector<std::uint32_t> generator_begin;  ///< generators + 1 offsets into points

    explicit feature_set(const context& ctx = default_context())
        : points(ctx.allocator_for<feature_point>()), region_names(ctx.allocator_for<name_string>()),
          generator_begin(ctx.allocator_for<std::uint32_t>()) {}

    /// The id of a region name, or no_region.
    region_id find_region(std::string_view name) const noexcept {
        for (std::size_t i = 0; i < region_names.size(); ++i)
            if (region_names[i] == name) return static_cast<region_id>(i);
        return no_region;
    }
};

/// The orthonormal frame of the mirror plane: n (skin side), forward, up,
/// with up x forward == n so that counter-clockwise in (up, forward)
/// coordinates faces the skin side.
struct plane_frame {
    glm::vec3 n{1, 0, 0}, forward{0, 0, 1}, up{0, 1, 0};
    float offset = 0.0f;

    static plane_frame of(const mirror_plane& p) noexcept {
        plane_frame f;
        f.n = p.unit_normal();
        const float len = glm::length(p.normal);
        f.offset = len > 0.0f ? p.offset / len : 0.0f;
        glm::vec3 fw = glm::vec3(0, 0, 1) - glm::dot(glm::vec3(0, 0, 1), f.n) * f.n;
        if (glm::length(fw) < 1e-3f) fw = glm::vec3(0, 1, 0) - glm::dot(glm::vec3(0, 1, 0), f.n) * f.n;
        f.forward = glm::normalize(fw);
        f.up = glm::cross(f.forward, f.n);
        return f;
    }
    float side_distance(const glm::vec3& p) const noexcept { return glm::dot(n, p) - offset; }
    /// In-plane coordinates (along up, along forward): counter-clockwise faces +n.
    glm::dvec2 to_2d(const glm::vec3& p) const noexcept {
        return glm::dvec2(double(glm::dot(up, p)), double(glm::dot(forward, p)));
    }
    glm::vec3 snap(const glm::vec3& p) const noexcept { return p - side_distance(p) * n; }
    glm::vec3 in_plane(float angle_deg) const noexcept {
        const float a = angle_deg * 0.017453292519943295f;
        return std::cos(a) * forward + std::sin(a) * up;
    }
};

namespace detail {

inline glm::vec3 any_perpendicular(const glm::vec3& a, const glm::vec3& hint) noexcept {
    glm::vec3 p = hint - glm::dot(hint, a) * a;
    if (glm::length(p) < 1e-6f) {
        const glm::vec3 h2 = std::fabs(a.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
        p = h2 - glm::dot(h2, a) * a;
    }
    return glm::normalize(p);
}

inline status generator_error(const feature_generator& g, errc code, const char* what) {
    return status::error(code, "feature generator '%s' (%s): %s", g.name.c_str(), generator_kind_name(g.kind), what);
}

/// Extreme support point of a part's geometry in direction d.
inline bool part_support(glm::vec3& out, float& best, const anatomy_part& p, const glm::vec3& d,
                         const plane_frame* flatten) noexcept {
    bool any = false;
    auto take = [&](const glm::vec3& q) {
        const glm::vec3 qq = flatten ? flatten->snap(q) : q;
        const float s = glm::dot(d, qq);
        if (!any || s > best) {
            best = s;
            out = qq;
            any = true;
        }
    };
    // Analytic shapes: the support of a sphere in d (d in the plane for
    // flattened outlines, so the projection keeps the radius).
    for (const glm::vec3& q : p.mesh.positions) take(q);
    for (const sphere& s : p.spheres) take(s.center + s.radius * d);
    for (const capsule& c : p.capsules) {
        take(c.a + c.radius * d);
        take(c.b + c.radius * d);
    }
    return any;
}

/// Far end (ray parameter) of a 2D ray leaving a part's projection onto the
/// plane, or -1 when the ray misses it.
inline double ray_exit(const anatomy_part& p, const plane_frame& fr, const glm::dvec2& c, const glm::dvec2& d) noexcept {
    double best = -1.0;
    auto segment = [&](const glm::dvec2& a, const glm::dvec2& b) {
        const glm::dvec2 e = b - a;
        const double den = d.x * e.y - d.y * e.x;
        if (den == 0.0) return;
        const glm::dvec2 w = a - c;
        const double t = (w.x * e.y - w.y * e.x) / den;
        const double s = (w.x * d.y - w.y * d.x) / den;
        if (t >= 0.0 && s >= 0.0 && s <= 1.0) best = std::max(best, t);
    };
    auto circle = [&](const glm::dvec2& m, double r) {
        const glm::dvec2 w = m - c;
        const double along = w.x * d.x + w.y * d.y;
        const double perp2 = (w.x * w.x + w.y * w.y) - along * along;
        if (perp2 > r * r) return;
        const double t = along + std::sqrt(r * r - perp2);
        if (t >= 0.0) best = std::max(best, t);
    };
    const vector<glm::vec3>& v = p.mesh.positions;
    for (std::size_t t = 0; t + 2 < p.mesh.indices.size(); t += 3) {
        const glm::dvec2 a = fr.to_2d(v[p.mesh.indices[t]]), b = fr.to_2d(v[p.mesh.indices[t + 1]]),
                         cc = fr.to_2d(v[p.mesh.indices[t + 2]]);
        segment(a, b);
        segment(b, cc);
        segment(cc, a);
    }
    for (const sphere& s : p.spheres) circle(fr.to_2d(s.center), double(s.radius));
    for (const capsule& k : p.capsules) {
        const glm::dvec2 a = fr.to_2d(k.a), b = fr.to_2d(k.b);
        circle(a, double(k.radius));
        circle(b, double(k.radius));
        const glm::dvec2 e = b - a;
        const double l = std::sqrt(e.x * e.x + e.y * e.y);
        if (l > 0.0) {
            const glm::dvec2 n = glm::dvec2(-e.y, e.x) * (double(k.radius) / l);
            segment(a + n, b + n);
            segment(a - n, b - n);
        }
    }
    return best;
}

}  // namespace detail

/// Run every generator of `r` over `a`. Errors name the generator and the
/// missing part or bad field.
inline status generate_feature_points(feature_set& out, const anatomy& a, const skin_recipe& r) {
    out.points.clear();
    out.region_names.clear();
    out.generator_begin.assign(1, 0u);
    if (r.generators.empty()) return status::error(errc::invalid_argument, "skin recipe has no feature generators");
    if (r.generators.size() > 0xFFFFu) return status::error(errc::invalid_argument, "skin recipe has more than 65535 generators");
    const plane_frame fr = plane_frame::of(a.plane);
    auto region_of = [&](const name_string& name) -> region_id {
        for (std::size_t i = 0; i < out.region_names.size(); ++i)
            if (out.region_names[i] == name) return static_cast<region_id>(i);
        out.region_names.push_back(name);
        return static_cast<region_id>(out.region_names.size() - 1);
    };
    for (std::size_t gi = 0; gi < r.generators.size(); ++gi) {
        const feature_generator& g = r.generators[gi];
        if (g.name.empty()) return status::error(errc::invalid_argument, "feature generator %zu has no name", gi);
        if (g.name.truncated() || g.source.truncated() || g.region.truncated())
            return status::error(errc::invalid_argument, "feature generator %zu ('%s...') has a name longer than %zu characters",
                                 gi, g.name.c_str(), name_string::capacity);
        for (std::size_t j = 0; j < gi; ++j)
            if (r.generators[j].name == g.name)
                return status::error(errc::invalid_argument, "feature generators %zu and %zu are both named '%s'", j, gi,
                                     g.name.c_str());
        const std::uint8_t flags = std::uint8_t((g.hole ? feature_hole : 0) | (g.midline ? feature_midline : 0) |
                                                (g.project ? feature_projected : 0));
        // Parts.
        const anatomy_part* first = nullptr;
        for (const name_string& pn : g.parts) {
            const std::size_t pi = find_part(a, pn.c_str());
            if (pi == no_part)
                return status::error(errc::invalid_argument,
                                     "feature generator '%s' (%s) names part '%s', which the anatomy does not have",
                                     g.name.c_str(), generator_kind_name(g.kind), pn.c_str());
            if (!first) first = &a.parts[pi];
        }
        const bool needs_part = g.kind != generator_kind::displaced && g.kind != generator_kind::mirrored &&
                                g.kind != generator_kind::points;
        if (needs_part && !first) return detail::generator_error(g, errc::invalid_argument, "needs at least one entry in 'parts'");
        const feature_generator* src = nullptr;
        std::size_t src_index = 0;
        if (!needs_part && g.kind != generator_kind::points) {
            for (std::size_t j = 0; j < gi; ++j)
                if (r.generators[j].name == g.source) src = &r.generators[j], src_index = j;
            if (!src) {
                return status::error(errc::invalid_argument,
                                     "feature generator '%s' (%s) uses source '%s', which is not an earlier generator",
                                     g.name.c_str(), generator_kind_name(g.kind), g.source.c_str());
            }
        }
        name_string region_name = g.region;
        if (region_name.empty()) {
            if (first) region_name = first->region;
            else if (src && out.generator_begin[src_index] < out.generator_begin[src_index + 1])
                region_name = out.region_names[out.points[out.generator_begin[src_index]].region];
        }
        if (region_name.empty()) return detail::generator_error(g, errc::invalid_argument, "has no 'region' and no part to take one from");
        const region_id reg = region_of(region_name);
        if (out.region_names.size() >= no_region) return status::error(errc::invalid_argument, "more than 65534 regions");
        const bool counted = g.kind == generator_kind::muscle_path || g.kind == generator_kind::eyelid_ring ||
                             g.kind == generator_kind::marker_axis || g.kind == generator_kind::plane_outline;
        if (counted && (g.count < 1 || g.count > 100000))
            return detail::generator_error(g, errc::invalid_argument, "'count' must be within 1..100000");
        if (!std::isfinite(g.threshold) || !std::isfinite(g.distance) || !std::isfinite(g.inclination_deg) ||
            !detail::finite3(g.direction) || !std::isfinite(g.angle_begin_deg) || !std::isfinite(g.angle_end_deg) ||
            !std::isfinite(g.t_begin) || !std::isfinite(g.t_end))
            return detail::generator_error(g, errc::invalid_argument, "a parameter is NaN or infinite");
        auto push = [&](const glm::vec3& p, region_id rg, std::uint8_t fl) {
            feature_point fp;
            fp.position = (fl & feature_midline) ? fr.snap(p) : p;
            fp.region = rg;
            fp.generator = static_cast<std::uint16_t>(gi);
            fp.flags = fl;
            out.points.push_back(fp);
        };
        const glm::vec3 outward = fr.n;
        switch (g.kind) {
            case generator_kind::muscle_path: {
                const vector<capsule>& caps = first->capsules;
                if (caps.empty()) return detail::generator_error(g, errc::invalid_argument, "the part has no capsule chain to follow");
                if (!(g.t_begin >= 0.0f && g.t_end <= 1.0f && g.t_begin <= g.t_end))
                    return detail::generator_error(g, errc::invalid_argument, "needs 0 <= t_begin <= t_end <= 1");
                double total = 0.0;
                for (const capsule& c : caps) total += double(glm::length(c.b - c.a));
                if (!(total > 0.0)) return detail::generator_error(g, errc::degenerate_input, "the capsule chain has zero length");
                for (int k = 0; k < g.count; ++k) {
                    const double t = g.count == 1 ? 0.5 * double(g.t_begin + g.t_end)
                                                  : double(g.t_begin) + double(g.t_end - g.t_begin) * k / (g.count - 1);
                    double s = t * total;
                    std::size_t ci = 0;
                    for (; ci + 1 < caps.size(); ++ci) {
                        const double l = double(glm::length(caps[ci].b - caps[ci].a));
                        if (s <= l) break;
                        s -= l;
                    }
                    const capsule& c = caps[ci];
                    const float l = glm::length(c.b - c.a);
                    const float u = l > 0.0f ? float(std::min(1.0, std::max(0.0, s / double(l)))) : 0.0f;
                    const glm::vec3 axis = l > 0.0f ? (c.b - c.a) / l : glm::vec3(0, 0, 1);
                    const glm::vec3 centre = c.a + u * (c.b - c.a);
                    const glm::vec3 want = glm::length(g.direction) > 0.0f ? glm::normalize(g.direction) : outward;
                    const glm::vec3 d = detail::any_perpendicular(axis, want);
                    push(centre + (c.radius + g.threshold) * d, reg, flags);
                }
                break;
            }
            case generator_kind::extremes: {
                if (g.which == 0 || g.which > 63) return detail::generator_error(g, errc::invalid_argument, "'which' names no extreme");
                const glm::vec3 dirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
                for (int b = 0; b < 6; ++b) {
                    if (!(g.which & (1u << b))) continue;
                    glm::vec3 best_p(0.0f);
                    float best = 0.0f;
                    bool any = false;
                    for (const name_string& pn : g.parts) {
                        glm::vec3 p(0.0f);
                        float s = 0.0f;
                        if (detail::part_support(p, s, a.parts[find_part(a, pn.c_str())], dirs[b], nullptr) && (!any || s > best))
                            best = s, best_p = p, any = true;
                    }
                    if (!any) return detail::generator_error(g, errc::degenerate_input, "the parts have no geometry");
                    push(best_p + g.threshold * dirs[b], reg, flags);
                }
                break;
            }
            case generator_kind::eyelid_ring: {
                if (first->spheres.empty()) return detail::generator_error(g, errc::invalid_argument, "the part has no eyeball sphere");
                const sphere& s = first->spheres[0];
                const glm::vec3 gaze = glm::length(g.direction) > 0.0f ? glm::normalize(g.direction) : outward;
                const glm::vec3 u = detail::any_perpendicular(gaze, fr.up);
                const glm::vec3 w = glm::cross(gaze, u);
                const float alpha = g.inclination_deg * 0.017453292519943295f;
                const float rad = s.radius + g.distance;
                if (!(rad > 0.0f)) return detail::generator_error(g, errc::invalid_argument, "R + d must be positive");
                for (int k = 0; k < g.count; ++k) {
                    const float phi = 6.283185307179586f * float(k) / float(g.count);
                    const glm::vec3 dir = std::cos(alpha) * gaze + std::sin(alpha) * (std::cos(phi) * u + std::sin(phi) * w);
                    push(s.center + rad * dir, reg, flags);
                }
                break;
            }
            case generator_kind::marker_axis: {
                vector<sphere> markers(a.parts.get_allocator());
                for (const name_string& pn : g.parts)
                    for (const sphere& s : a.parts[find_part(a, pn.c_str())].spheres) markers.push_back(s);
                if (markers.size() < 2)
                    return detail::generator_error(g, errc::invalid_argument, "needs at least two marker spheres to define an axis");
                if (!g.radii.empty() && g.radii.size() != markers.size())
                    return detail::generator_error(g, errc::invalid_argument, "'radii' must give one radius (D0, D1, ...) per marker");
                if (!g.ring_regions.empty() && g.ring_regions.size() != markers.size())
                    return detail::generator_error(g, errc::invalid_argument, "'ring_regions' must give one region per marker");
                if (g.ring_begin < 0 || g.ring_begin >= g.ring_end || std::size_t(g.ring_begin) >= markers.size())
                    return detail::generator_error(g, errc::invalid_argument, "'ring_begin'..'ring_end' selects no marker ring");
                for (std::size_t k = std::size_t(g.ring_begin); k < markers.size() && int(k) < g.ring_end; ++k) {
                    const glm::vec3 prev = markers[k == 0 ? 0 : k - 1].center;
                    const glm::vec3 next = markers[k + 1 < markers.size() ? k + 1 : k].center;
                    if (!(glm::length(next - prev) > 0.0f))
                        return detail::generator_error(g, errc::degenerate_input, "two marker spheres share a centre: the axis is undefined");
                    const glm::vec3 axis = glm::normalize(next - prev);
                    const glm::vec3 e0 = detail::any_perpendicular(axis, outward);
                    const glm::vec3 e1 = glm::cross(axis, e0);
                    const float rad = g.radii.empty() ? markers[k].radius : g.radii[k];
                    if (!(rad > 0.0f) || !std::isfinite(rad)) return detail::generator_error(g, errc::invalid_argument, "a ring radius is not positive");
                    const region_id rg = g.ring_regions.empty() ? reg : region_of(g.ring_regions[k]);
                    std::uint8_t fl = flags;
                    if (int(k) >= g.projected_rings) fl = std::uint8_t(fl & ~feature_projected);
                    const int n = g.count;
                    for (int j = 0; j < n; ++j) {
                        const float t = g.closed ? float(j) / float(n) : (n == 1 ? 0.5f : float(j) / float(n - 1));
                        const float ang = (g.angle_begin_deg + t * (g.angle_end_deg - g.angle_begin_deg)) * 0.017453292519943295f;
                        const glm::vec3 p = markers[k].center + rad * (std::cos(ang) * e0 + std::sin(ang) * e1);
                        // Arc ends that reach the plane are midline points.
                        std::uint8_t f2 = fl;
                        if (!g.closed && (j == 0 || j == n - 1) && std::fabs(fr.side_distance(p)) < 1e-3f * rad) f2 |= feature_midline;
                        push(p, rg, f2);
                    }
                }
                break;
            }
            case generator_kind::plane_outline: {
                // The outline as seen across the plane: rays from a centre in
                // the plane (points[0], else the parts' box centre), each
                // leaving the parts' projected silhouette at its far end.
                if (g.count < 2 && g.angle_begin_deg != g.angle_end_deg)
                    return detail::generator_error(g, errc::invalid_argument, "'count' must be at least 2 for a sweep");
                aabb box;
                for (const name_string& pn : g.parts) {
                    const anatomy_part& part = a.parts[find_part(a, pn.c_str())];
                    for (const glm::vec3& q : part.mesh.positions) box.expand(q);
                    for (const sphere& sp : part.spheres) box.expand(sp.center - sp.radius), box.expand(sp.center + sp.radius);
                    for (const capsule& c : part.capsules) box.expand(c.a), box.expand(c.b);
                }
                if (box.empty()) return detail::generator_error(g, errc::degenerate_input, "the parts have no geometry");
                const glm::vec3 centre3 = fr.snap(g.points.empty() ? box.center() : g.points[0]);
                const glm::dvec2 c2 = fr.to_2d(centre3);
                for (int k = 0; k < g.count; ++k) {
                    const float t = g.count == 1 ? 0.0f : float(k) / float(g.count - 1);
                    const float ang = g.angle_begin_deg + t * (g.angle_end_deg - g.angle_begin_deg);
                    const glm::vec3 d3 = fr.in_plane(ang);
                    const glm::dvec2 d2 = fr.to_2d(d3);
                    double far = -1.0;
                    for (const name_string& pn : g.parts)
                        far = std::max(far, detail::ray_exit(a.parts[find_part(a, pn.c_str())], fr, c2, d2));
                    if (!(far >= 0.0)) {
                        char what[160];
                        std::snprintf(what, sizeof(what), "the ray at %g degrees from the centre misses the parts", double(ang));
                        return detail::generator_error(g, errc::degenerate_input, what);
                    }
                    push(centre3 + (float(far) + g.threshold) * d3, reg, std::uint8_t(flags | feature_midline));
                }
                break;
            }
            case generator_kind::displaced:
            case generator_kind::mirrored: {
                const std::uint32_t b = out.generator_begin[src_index], e = out.generator_begin[src_index + 1];
                const glm::vec3 disp = g.direction;
                for (std::uint32_t k = b; k < e; ++k) {
                    const glm::vec3 p = out.points[k].position;
                    const glm::vec3 q = g.kind == generator_kind::mirrored ? p - 2.0f * fr.side_distance(p) * fr.n : p + disp;
                    push(q, g.region.empty() ? out.points[k].region : reg, flags);
                }
                break;
            }
            case generator_kind::points: {
                if (g.points.empty()) return detail::generator_error(g, errc::invalid_argument, "'points' is empty");
                for (const glm::vec3& p : g.points) {
                    if (!detail::finite3(p)) return detail::generator_error(g, errc::invalid_argument, "a point is NaN or infinite");
                    push(p, reg, flags);
                }
                break;
            }
        }
        out.generator_begin.push_back(static_cast<std::uint32_t>(out.points.size()));
    }
    return status::success();
}

PELT_NAMESPACE_END

#endif  // PELT_ANATOMY_FEATURE_POINTS_HPP
