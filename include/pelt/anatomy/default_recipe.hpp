// pelt/anatomy/default_recipe.hpp - a working skin recipe derived from the
// anatomy's part names and kinds, so a creature can be grown without writing
// one; and the mirror plane fitted from its bilateral parts.
//
// The naming convention (docs/recipes.md): kind prefix, then the part, then
// the side: "bone.skull", "muscle.masseter.L", "organ.eye.L", "organ.nose",
// "marker.neck.0", "marker.ear.L.0". From it:
//   eyes (organ.eye.*)             -> an eyelid ring hole and an outer ring
//   muscles on the skin side       -> muscle_path generators (capsule chains;
//                                     a mesh muscle is covered by the outline,
//                                     the surface points and the fit)
//   lips (muscles named orbicularis_oris_upper / _lower, or lip.upper / lip.lower;
//   capsule chains or meshes)      -> the mouth: two hole chains in the outline
//   nose (organ.nose*)             -> its stretch of the outline, a hole-region
//                                     rule and a lateral extreme
//   neck markers (marker.neck.N)   -> rings around their axis, the last one the
//                                     neck opening
//   ear markers (marker.ear.S.N)   -> a projected root ring with a centre point
//   bones                          -> the lateral extreme vertex and points over
//                                     the lateral face
// A bone's lateral extreme under another part (within one threshold of it in
// the plane, more than half a threshold less far out) is dropped.
// The outline is found from the projected anatomy: rays from the bones'
// centre in the mirror plane, every 360/N degrees, each ending where it
// leaves the last part it crosses; runs of rays leaving the same part become
// one plane_outline generator with that part's region; the rays across the
// mouth and the neck are left out and the lip chains and neck rings take
// their place; the chains are ordered by angle (the order a person writes
// by hand in a recipe's "outline"). Point generators whose points fall
// outside the outline or into a hole ring are dropped.
//
// Complexity: O(parts x (vertices + rays)). Allocations: the recipe and a few
// temporary feature sets (context allocator).
#ifndef PELT_ANATOMY_DEFAULT_RECIPE_HPP
#define PELT_ANATOMY_DEFAULT_RECIPE_HPP

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/anatomy/feature_points.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/name.hpp"
#include "pelt/core/status.hpp"

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>

PELT_NAMESPACE_BEGIN

struct default_recipe_options {
    float threshold = 0.0f;  ///< distance of the feature points outside the anatomy; 0: 1/60 of the anatomy's length
    int outline_rays = 72;   ///< rays of the outline sweep (every 5 degrees)
};

namespace detail {

inline glm::vec3 part_centroid(const anatomy_part& p) noexcept {
    glm::vec3 s(0.0f);
    float n = 0.0f;
    for (const glm::vec3& q : p.mesh.positions) s += q, n += 1.0f;
    for (const sphere& q : p.spheres) s += q.center, n += 1.0f;
    for (const capsule& c : p.capsules) s += c.a + c.b, n += 2.0f;
    return n > 0.0f ? s / n : s;
}

inline void expand_part(aabb& box, const anatomy_part& p) noexcept {
    for (const glm::vec3& q : p.mesh.positions) box.expand(q);
    for (const sphere& s : p.spheres) box.expand(s.center - s.radius), box.expand(s.center + s.radius);
    for (const capsule& c : p.capsules) box.expand(c.a - c.radius), box.expand(c.b + c.radius), box.expand(c.a + c.radius), box.expand(c.b - c.radius);
}

inline std::string str(const name_string& s) { return std::string(s.data(), s.size()); }

// The name without its kind prefix and side suffix: "muscle.masseter.L" -> "masseter".
inline std::string part_stem(const name_string& name) {
    std::string s = str(name);
    const std::size_t dot = s.find('.');
    if (dot != std::string::npos) s = s.substr(dot + 1);
    const std::size_t n = s.size();
    if (n >= 2 && s[n - 2] == '.' && (s[n - 1] == 'L' || s[n - 1] == 'R')) s.resize(n - 2);
    return s;
}

inline bool contains(const std::string& s, const char* w) { return s.find(w) != std::string::npos; }

// A trailing ".N" number of a name, or -1.
inline int trailing_number(std::string_view s) {
    const std::size_t dot = s.rfind('.');
    if (dot == std::string::npos || dot + 1 >= s.size()) return -1;
    int v = 0;
    for (std::size_t i = dot + 1; i < s.size(); ++i) {
        if (s[i] < '0' || s[i] > '9' || v > 100000) return -1;
        v = v * 10 + (s[i] - '0');
    }
    return v;
}

inline float wrap360(float a) noexcept {
    a = std::fmod(a, 360.0f);
    return a < 0.0f ? a + 360.0f : a;
}

inline float angle_of(const plane_frame& fr, const glm::dvec2& c2, const glm::vec3& p) noexcept {
    const glm::dvec2 d = fr.to_2d(p) - c2;  // (along up, along forward)
    return float(std::atan2(d.x, d.y) * 57.29577951308232);
}

// The smallest arc [lo, lo + width] (degrees) holding every angle.
inline void covering_arc(const float* ang, std::size_t n, float& lo, float& width) {
    float a[64] = {};
    n = std::min<std::size_t>(n, 64);
    if (n == 0) {
        lo = 0.0f, width = -1.0f;
        return;
    }
    for (std::size_t i = 0; i < n; ++i) a[i] = wrap360(ang[i]);
    std::sort(a, a + n);
    float gap = 360.0f - (a[n - 1] - a[0]);
    lo = a[0];
    for (std::size_t i = 1; i < n; ++i)
        if (a[i] - a[i - 1] > gap) gap = a[i] - a[i - 1], lo = a[i];
    width = 360.0f - gap;
}

inline bool in_arc(float a, float lo, float width) noexcept { return wrap360(a - lo) <= width; }

inline bool point_in_polygon(const glm::dvec2& p, const glm::dvec2* poly, std::size_t n) noexcept {
    bool in = false;
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
        const glm::dvec2 a = poly[i], b = poly[j];
        if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
    }
    return in;
}

inline double segment_distance(const glm::dvec2& p, const glm::dvec2& a, const glm::dvec2& b) noexcept {
    const glm::dvec2 e = b - a;
    const double l2 = e.x * e.x + e.y * e.y;
    double t = l2 > 0.0 ? ((p.x - a.x) * e.x + (p.y - a.y) * e.y) / l2 : 0.0;
    t = std::min(1.0, std::max(0.0, t));
    const glm::dvec2 q = a + t * e - p;
    return std::sqrt(q.x * q.x + q.y * q.y);
}

// A lip given as a mesh (an artist's file has no capsule chains): `count`
// points along its long axis, as muscle_path puts them along a chain. In each
// slice, the centre of its vertices moved out from the axis by the slice's
// radius plus `threshold`, toward the skin side; ordered from the end nearer
// the mirror plane (the front of the mouth) to the corner.
inline void mesh_path_points(vector<glm::vec3>& out, const anatomy_part& p, const plane_frame& fr, int count, float threshold) {
    const vector<glm::vec3>& v = p.mesh.positions;
    if (v.size() < 2 || count < 2) return;
    glm::vec3 a = v[0], b = v[0];
    float best = -1.0f;
    for (int k = 0; k < 3; ++k) {
        glm::vec3 mn = v[0], mx = v[0];
        for (const glm::vec3& q : v) {
            if (q[k] < mn[k]) mn = q;
            if (q[k] > mx[k]) mx = q;
        }
        const float d = glm::length(mx - mn);
        if (d > best) best = d, a = mn, b = mx;
    }
    if (std::fabs(fr.side_distance(b)) < std::fabs(fr.side_distance(a))) std::swap(a, b);
    const glm::vec3 axis = b - a;
    const float len2 = glm::dot(axis, axis);
    if (!(len2 > 0.0f)) return;
    const glm::vec3 dir = axis / std::sqrt(len2);
    const glm::vec3 out_dir = any_perpendicular(dir, fr.n);
    for (int s = 0; s < count; ++s) {
        const float t0 = float(s) / float(count), t1 = float(s + 1) / float(count);
        glm::vec3 c(0.0f);
        std::size_t n = 0;
        for (const glm::vec3& q : v) {
            const float t = glm::dot(q - a, axis) / len2;
            if (t < t0 || t > t1) continue;
            c += q;
            ++n;
        }
        if (n == 0) continue;
        c /= float(n);
        float r = 0.0f;
        for (const glm::vec3& q : v) {
            const float t = glm::dot(q - a, axis) / len2;
            if (t < t0 || t > t1) continue;
            const glm::vec3 d = q - c - glm::dot(q - c, dir) * dir;
            r = std::max(r, glm::length(d));
        }
        out.push_back(c + (r + threshold) * out_dir);
    }
}

}  // namespace detail

/// The mirror plane of a bilateral anatomy: through the midpoints of the
/// centroids of parts named X.L and X.R, normal from R to L (so the .L side
/// is the skin side). Without such pairs: the plane through the centroid,
/// normal to one of the coordinate axes, that maps the parts' points closest
/// onto themselves.
inline result<mirror_plane> fit_mirror_plane(const anatomy& a) {
    if (a.parts.empty()) return status::error(errc::invalid_argument, "fit_mirror_plane: the anatomy has no parts");
    glm::vec3 dir(0.0f), mid(0.0f);
    int pairs = 0;
    for (const anatomy_part& l : a.parts) {
        if (part_side(l) != 1) continue;
        std::string rn = detail::str(l.name);
        rn.back() = 'R';
        const std::size_t ri = find_part(a, rn.c_str());
        if (ri == no_part) continue;
        const glm::vec3 cl = detail::part_centroid(l), cr = detail::part_centroid(a.parts[ri]);
        if (!(glm::length(cl - cr) > 0.0f)) continue;
        dir += glm::normalize(cl - cr);
        mid += 0.5f * (cl + cr);
        ++pairs;
    }
    mirror_plane p;
    if (pairs > 0 && glm::length(dir) > 1e-6f) {
        p.normal = glm::normalize(dir);
        p.offset = glm::dot(p.normal, mid / float(pairs));
        return p;
    }
    // No pairs: try the three axes through the centroid of a point sample.
    vector<glm::vec3> pts(a.parts.get_allocator());
    for (const anatomy_part& q : a.parts) {
        const std::size_t step = std::max<std::size_t>(1, q.mesh.positions.size() / 400);
        for (std::size_t i = 0; i < q.mesh.positions.size(); i += step) pts.push_back(q.mesh.positions[i]);
        for (const sphere& s : q.spheres) pts.push_back(s.center);
        for (const capsule& c : q.capsules) pts.push_back(c.a), pts.push_back(c.b);
    }
    if (pts.empty()) return status::error(errc::degenerate_input, "fit_mirror_plane: the anatomy has no geometry");
    glm::vec3 c(0.0f);
    for (const glm::vec3& q : pts) c += q;
    c /= float(pts.size());
    double best = -1.0;
    for (int k = 0; k < 3; ++k) {
        glm::vec3 n(0.0f);
        n[k] = 1.0f;
        mirror_plane t;
        t.normal = n;
        t.offset = glm::dot(n, c);
        double err = 0.0;
        for (const glm::vec3& q : pts) {
            const glm::vec3 r = t.reflect(q);
            float d = 3.4e38f;
            for (const glm::vec3& s : pts) d = std::min(d, glm::dot(r - s, r - s));
            err += double(d);
        }
        if (best < 0.0 || err < best) best = err, p = t;
    }
    return p;
}

/// A skin recipe for `a` from its part names and kinds (see the top of this
/// file and docs/recipes.md). The plane's normal points to the skin side.
inline result<skin_recipe> default_recipe(const anatomy& a, const default_recipe_options& o = {},
                                          const context& ctx = default_context()) {
    using detail::contains;
    PELT_TRY(validate(a));
    if (o.outline_rays < 8 || o.outline_rays > 4096)
        return status::error(errc::invalid_argument, "default_recipe: outline_rays %d must be within 8..4096", o.outline_rays);
    const plane_frame fr = plane_frame::of(a.plane);
    // Which suffix is the skin side (+n): the side where the .L parts lie, else .R.
    float l_side = 0.0f;
    for (const anatomy_part& p : a.parts)
        if (part_side(p) != 0) l_side += float(part_side(p)) * fr.side_distance(detail::part_centroid(p));
    const int skin_side = l_side >= 0.0f ? 1 : -1;
    const char side_char = skin_side == 1 ? 'L' : 'R';
    const std::string side_suffix = std::string(".") + side_char;
    auto on_skin_side = [&](const anatomy_part& p) {
        const int s = part_side(p);
        return s == 0 ? fr.side_distance(detail::part_centroid(p)) > 0.0f : s == skin_side;
    };

    aabb all, bones;
    for (const anatomy_part& p : a.parts) {
        detail::expand_part(all, p);
        if (p.kind == part_kind::bone) detail::expand_part(bones, p);
    }
    if (bones.empty()) bones = all;
    const glm::vec3 ext = all.extent();
    const float length = std::max(ext.x, std::max(ext.y, ext.z));
    if (!(length > 0.0f)) return status::error(errc::degenerate_input, "default_recipe: the anatomy has no extent");
    const float thr = o.threshold > 0.0f ? o.threshold : length / 60.0f;
    if (!std::isfinite(thr)) return status::error(errc::invalid_argument, "default_recipe: threshold must be finite");
    const glm::vec3 centre3 = fr.snap(bones.center());
    const glm::dvec2 c2 = fr.to_2d(centre3);

    vector<name_string> hole_regions(ctx.allocator_for<name_string>());
    // The region of the bone nearest to a point (rings around organs take
    // it), hole regions (the teeth's "mouth") aside.
    auto nearest_bone_region = [&](const glm::vec3& q) -> std::string {
        std::string best;
        float bd = 0.0f;
        for (const anatomy_part& p : a.parts) {
            if (p.kind != part_kind::bone || p.region == "mouth") continue;
            if (std::find(hole_regions.begin(), hole_regions.end(), p.region) != hole_regions.end()) continue;
            float d = 3.4e38f;
            for (const glm::vec3& v : p.mesh.positions) d = std::min(d, glm::dot(v - q, v - q));
            for (const sphere& s : p.spheres) d = std::min(d, glm::dot(s.center - q, s.center - q));
            for (const capsule& c : p.capsules) d = std::min(d, std::min(glm::dot(c.a - q, c.a - q), glm::dot(c.b - q, c.b - q)));
            if (best.empty() || d < bd) bd = d, best = detail::str(p.region);
        }
        return best.empty() ? std::string("skin") : best;
    };

    skin_recipe special(ctx);  // chains that shape the outline and the holes
    auto gen = [&](skin_recipe& r, std::string_view name, generator_kind kind) -> feature_generator& {
        feature_generator g(ctx);
        g.name = name;
        g.kind = kind;
        r.generators.push_back(std::move(g));
        return r.generators.back();
    };
    bool have_mouth = false, have_neck = false;
    std::size_t neck_rings = 0;

    // Lips: the mouth's two hole chains.
    {
        const anatomy_part *upper = nullptr, *lower = nullptr;
        for (const anatomy_part& p : a.parts) {
            // Capsule chains (pelt's own files) or meshes (an artist's file).
            if (p.kind != part_kind::muscle || !on_skin_side(p) || (p.capsules.empty() && p.mesh.positions.size() < 2)) continue;
            const std::string s = detail::part_stem(p.name);
            const bool lip = contains(s, "orbicularis_oris") || contains(s, "lip");
            if (!lip) continue;
            if (contains(s, "upper") || contains(s, "superior")) upper = &p;
            if (contains(s, "lower") || contains(s, "inferior")) lower = &p;
        }
        if (upper && lower) {
            bool both = true;
            for (int k = 0; k < 2; ++k) {
                const anatomy_part& p = k == 0 ? *upper : *lower;
                const char* name = k == 0 ? "mouth.upper" : "mouth.lower";
                if (!p.capsules.empty()) {
                    feature_generator& g = gen(special, name, generator_kind::muscle_path);
                    g.parts = {p.name};
                    g.count = 6;
                    g.threshold = 0.5f * thr;
                    g.hole = true;
                    g.region = "mouth";
                } else {
                    feature_generator& g = gen(special, name, generator_kind::points);
                    detail::mesh_path_points(g.points, p, fr, 6, 0.5f * thr);
                    g.hole = true;
                    g.region = "mouth";
                    if (g.points.size() < 2) both = false;
                }
            }
            if (both) {
                have_mouth = true;
                hole_regions.push_back("mouth");
            } else {
                for (int k = 0; k < 2; ++k) special.generators.pop_back();
            }
        }
    }
    // Neck markers: rings D0, D1, ... around their axis; the last is the opening.
    {
        const anatomy_part* neck[64];
        std::size_t n = 0;
        for (int want = 0; want < 64; ++want)
            for (const anatomy_part& p : a.parts)
                if (p.kind == part_kind::marker && detail::part_stem(p.name).rfind("neck.", 0) == 0 &&
                    detail::trailing_number(p.name) == want && !p.spheres.empty() && n < 64)
                    neck[n++] = &p;
        if (n >= 2) {
            for (std::size_t k = 0; k < n; ++k) {
                const bool last = k + 1 == n;
                feature_generator& g = gen(special, last ? std::string("neck.lower") : "neck." + std::to_string(k),
                                           generator_kind::marker_axis);
                for (std::size_t j = 0; j < n; ++j) {
                    g.parts.push_back(neck[j]->name);
                    g.radii.push_back(neck[j]->spheres[0].radius + thr);
                }
                g.ring_begin = int(k);
                g.ring_end = int(k) + 1;
                g.count = 7;
                g.region = last ? "neck.lower" : "neck";
                g.hole = last;
            }
            have_neck = true;
            neck_rings = n;
        }
    }
    // Eyes: an eyelid ring (hole) and an outer ring.
    for (const anatomy_part& p : a.parts) {
        if (p.kind != part_kind::organ || !on_skin_side(p) || p.spheres.empty() || !contains(detail::part_stem(p.name), "eye"))
            continue;
        const sphere& s = p.spheres[0];
        const glm::vec3 gaze = glm::length(s.center - bones.center()) > 0.0f ? glm::normalize(s.center - bones.center()) : fr.n;
        feature_generator& g = gen(special, p.region, generator_kind::eyelid_ring);
        g.parts = {p.name};
        g.count = 10;
        g.distance = 0.12f * s.radius;
        g.inclination_deg = 50.0f;
        g.direction = gaze;
        g.hole = true;
        g.closed = true;
        g.region = p.region;
        hole_regions.push_back(p.region);
        feature_generator& h = gen(special, detail::str(p.region) + ".outer", generator_kind::eyelid_ring);
        h.parts = {p.name};
        h.count = 10;
        h.distance = 0.46f * s.radius;
        h.inclination_deg = 80.0f;
        h.direction = gaze;
        h.region = nearest_bone_region(s.center);
    }
    // Ears: the root ring of the ear markers (only the root projects) and a centre point.
    {
        vector<name_string> names(ctx.allocator_for<name_string>());
        const anatomy_part* root = nullptr;
        for (int want = 0; want < 64; ++want)
            for (const anatomy_part& p : a.parts) {
                const std::string s = detail::part_stem(p.name);  // "ear.L.0" keeps its side inside
                if (p.kind == part_kind::marker && s.rfind("ear.", 0) == 0 && contains(s, side_suffix.c_str()) &&
                    detail::trailing_number(p.name) == want && !p.spheres.empty()) {
                    names.push_back(p.name);
                    if (!root) root = &p;
                }
            }
        if (names.size() >= 2) {
        const std::string region = std::string("ear_root.") + side_char;
        feature_generator& g = gen(special, region, generator_kind::marker_axis);
        g.parts = names;
        g.count = 8;
        g.angle_begin_deg = 0.0f;
        g.angle_end_deg = 360.0f;
        g.closed = true;
        g.projected_rings = 1;
        g.region = region;
        feature_generator& c = gen(special, region + ".centre", generator_kind::points);
        c.points = {root->spheres[0].center + 0.375f * root->spheres[0].radius * fr.n};
        c.region = nearest_bone_region(root->spheres[0].center);
        }
    }
    feature_set sf(ctx);
    if (!special.generators.empty()) {
        status s = generate_feature_points(sf, a, special);
        if (!s.ok()) return s.prepend("default_recipe: ");
    }
    auto points_of = [&](const char* name, std::uint32_t& b, std::uint32_t& e) {
        for (std::size_t i = 0; i < special.generators.size(); ++i)
            if (special.generators[i].name == name) {
                b = sf.generator_begin[i];
                e = sf.generator_begin[i + 1];
                return true;
            }
        return false;
    };

    // Sectors of the outline sweep that the mouth and the neck replace.
    float sector_lo[2] = {0, 0}, sector_w[2] = {-1, -1};
    const float step = 360.0f / float(o.outline_rays);
    {
        float ang[64];
        std::size_t n = 0;
        std::uint32_t b = 0, e = 0;
        for (const char* m : {"mouth.upper", "mouth.lower"})
            if (points_of(m, b, e))
                for (std::uint32_t k = b; k < e && n < 64; ++k) ang[n++] = detail::angle_of(fr, c2, sf.points[k].position);
        if (n > 0) detail::covering_arc(ang, n, sector_lo[0], sector_w[0]);
        n = 0;
        for (std::size_t r = 0; r < neck_rings; ++r) {
            const std::string nm = r + 1 == neck_rings ? std::string("neck.lower") : "neck." + std::to_string(r);
            if (points_of(nm.c_str(), b, e) && e > b) {
                ang[n++] = detail::angle_of(fr, c2, sf.points[b].position);
                ang[n++] = detail::angle_of(fr, c2, sf.points[e - 1].position);
            }
        }
        if (n > 0) detail::covering_arc(ang, n, sector_lo[1], sector_w[1]);
        for (int k = 0; k < 2; ++k)
            if (sector_w[k] >= 0.0f) sector_lo[k] -= 0.5f * step, sector_w[k] += step;
    }
    auto excluded = [&](float ang) {
        for (int k = 0; k < 2; ++k)
            if (sector_w[k] >= 0.0f && detail::in_arc(ang, sector_lo[k], sector_w[k])) return true;
        return false;
    };
    // The reference angle: the ray farthest from both sectors (the outline starts there).
    float ref = 180.0f;
    {
        float best = -1.0f;
        for (int k = 0; k < o.outline_rays; ++k) {
            const float ang = 180.0f - float(k) * step;
            if (excluded(ang)) continue;
            float d = 360.0f;
            for (int s = 0; s < 2; ++s) {
                if (sector_w[s] < 0.0f) continue;
                const float mid = sector_lo[s] + 0.5f * sector_w[s];
                const float off = detail::wrap360(ang - mid);
                d = std::min(d, std::min(off, 360.0f - off) - 0.5f * sector_w[s]);
            }
            if (d > best) best = d, ref = ang;
        }
    }
    auto key = [&](float ang) { return detail::wrap360(ref - ang); };

    // The silhouette: fitted parts on the skin side (or on the plane), markers aside.
    vector<std::size_t> silhouette(ctx.allocator_for<std::size_t>());
    for (std::size_t i = 0; i < a.parts.size(); ++i) {
        const anatomy_part& p = a.parts[i];
        if (!p.fit || p.kind == part_kind::marker) continue;
        if (part_side(p) != 0 && part_side(p) != skin_side) continue;
        silhouette.push_back(i);
    }
    if (silhouette.empty()) return status::error(errc::invalid_argument, "default_recipe: no fitted bone, muscle or organ to outline");

    skin_recipe r(ctx);
    struct item {
        std::string entry;
        float key;
    };
    vector<item> items(ctx.allocator_for<item>());
    {
        int run_start = -1;
        std::size_t run_part = no_part;
        int run = 0;
        auto close_run = [&](int last) {
            if (run_start < 0) return;
            const anatomy_part& p = a.parts[run_part];
            const std::string name = "outline." + std::to_string(run++) + "." + detail::str(p.region);
            feature_generator& g = gen(r, name, generator_kind::plane_outline);
            g.parts = {p.name};
            g.points = {centre3};
            g.angle_begin_deg = ref - float(run_start) * step;
            g.angle_end_deg = ref - float(last) * step;
            g.count = last - run_start + 1;
            g.threshold = thr;
            g.region = p.region;
            items.push_back({name, float(run_start) * step});
            run_start = -1;
        };
        for (int k = 0; k < o.outline_rays; ++k) {
            const float ang = ref - float(k) * step;
            if (excluded(ang)) {
                close_run(k - 1);
                continue;
            }
            const glm::dvec2 d2 = fr.to_2d(fr.in_plane(ang));
            double far = -1.0;
            std::size_t who = no_part;
            for (std::size_t i : silhouette) {
                const double t = detail::ray_exit(a.parts[i], fr, c2, d2);
                if (t > far) far = t, who = i;
            }
            if (who == no_part) {
                close_run(k - 1);
                continue;
            }
            if (run_start >= 0 && who != run_part) close_run(k - 1);
            if (run_start < 0) run_start = k, run_part = who;
        }
        close_run(o.outline_rays - 1);
    }
    // Special chains, in the recipe first (sources of later generators never needed).
    for (std::size_t i = 0; i < special.generators.size(); ++i) {
        const feature_generator& g = special.generators[i];
        r.generators.insert(r.generators.begin() + std::ptrdiff_t(i), g);
        const std::uint32_t b = sf.generator_begin[i], e = sf.generator_begin[i + 1];
        if (e <= b) continue;
        auto ka = [&](std::uint32_t k) { return key(detail::angle_of(fr, c2, sf.points[k].position)); };
        if (g.name == "neck.lower") {
            const bool rev = ka(b) > ka(e - 1);
            items.push_back({(rev ? "-" : "") + detail::str(g.name), rev ? ka(e - 1) : ka(b)});
        } else if (g.kind == generator_kind::marker_axis && have_neck && g.region == "neck") {
            items.push_back({detail::str(g.name) + "[0]", ka(b)});
            items.push_back({detail::str(g.name) + "[-1]", ka(e - 1)});
        }
    }
    // The mouth is a slit: in along the lip met first (front to corner), out
    // along the other (corner to front).
    if (have_mouth) {
        std::uint32_t ub = 0, ue = 0, lb = 0, le = 0;
        points_of("mouth.upper", ub, ue);
        points_of("mouth.lower", lb, le);
        if (ue > ub && le > lb) {
            const float ku = key(detail::angle_of(fr, c2, sf.points[ub].position));
            const float kl = key(detail::angle_of(fr, c2, sf.points[lb].position));
            const bool upper_first = ku <= kl;
            const float k0 = std::min(ku, kl);
            items.push_back({upper_first ? "mouth.upper" : "mouth.lower", k0});
            items.push_back({upper_first ? "-mouth.lower" : "-mouth.upper", k0 + 1e-3f});
        }
    }
    std::stable_sort(items.begin(), items.end(), [](const item& x, const item& y) { return x.key < y.key; });
    for (const item& it : items) r.outline.push_back(it.entry);

    // Point generators over the lateral surface; kept only when every point
    // lands inside the outline and away from the hole rings.
    skin_recipe extra(ctx);
    // The part each extra muscle or extreme generator comes from (surface points: none).
    constexpr std::uint32_t no_own_part = 0xFFFFFFFFu;
    vector<std::uint32_t> extra_part(ctx.allocator_for<std::uint32_t>());
    const glm::vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    int lateral_bit = 0;
    for (int b = 1; b < 6; ++b)
        if (glm::dot(axes[b], fr.n) > glm::dot(axes[lateral_bit], fr.n)) lateral_bit = b;
    for (std::size_t pi = 0; pi < a.parts.size(); ++pi) {
        const anatomy_part& p = a.parts[pi];
        if (!p.fit || !on_skin_side(p) || p.kind == part_kind::marker) continue;
        const std::string stem = detail::part_stem(p.name);
        if (p.kind == part_kind::muscle) {
            if (have_mouth && (contains(stem, "orbicularis_oris") || contains(stem, "lip"))) continue;
            if (!p.capsules.empty()) {
                feature_generator& g = gen(extra, "muscle." + stem, generator_kind::muscle_path);
                g.parts = {p.name};
                g.count = int(p.capsules.size()) + 2;
                g.threshold = thr;
            }
            // A mesh muscle gives no points of its own: the outline, the
            // surface points and the fit cover it. (Points on it, at each
            // slice's outermost vertex or along its centre line, pinned the
            // skin: an artist's head of meshes left 550-570 muscle vertices
            // outside the fitted skin; without them, none.)
        } else if (p.kind == part_kind::bone || contains(stem, "nose")) {
            feature_generator& g = gen(extra, stem + ".side", generator_kind::extremes);
            g.parts = {p.name};
            g.which = std::uint8_t(1u << lateral_bit);
            g.threshold = thr;
            if (p.kind != part_kind::bone) g.region = nearest_bone_region(detail::part_centroid(p));
        }
        extra_part.resize(extra.generators.size(), std::uint32_t(pi));
    }
    // The lateral surface: over a grid on the plane, the outermost point of
    // the fitted parts in each cell, one threshold out.
    {
        vector<glm::vec3> samples(ctx.allocator_for<glm::vec3>());
        for (std::size_t i : silhouette) {
            const anatomy_part& p = a.parts[i];
            for (const glm::vec3& v : p.mesh.positions) samples.push_back(v);
            for (const sphere& sp : p.spheres) samples.push_back(sp.center + sp.radius * fr.n);
            for (const capsule& c : p.capsules)
                for (int k = 0; k <= 4; ++k) samples.push_back(c.a + (float(k) / 4.0f) * (c.b - c.a) + c.radius * fr.n);
        }
        glm::dvec2 lo(1e300), hi(-1e300);
        for (const glm::vec3& v : samples) {
            const glm::dvec2 q = fr.to_2d(v);
            lo = glm::min(lo, q), hi = glm::max(hi, q);
        }
        constexpr int grid = 10;
        glm::vec3 cell[grid * grid];
        float cd[grid * grid];
        for (float& x : cd) x = -3.4e38f;
        const glm::dvec2 span = glm::max(hi - lo, glm::dvec2(1e-30));
        for (const glm::vec3& v : samples) {
            const glm::dvec2 q = (fr.to_2d(v) - lo) / span;
            const int cx = std::min(grid - 1, int(q.x * grid)), cy = std::min(grid - 1, int(q.y * grid));
            const float d = fr.side_distance(v);
            if (d > cd[cy * grid + cx]) cd[cy * grid + cx] = d, cell[cy * grid + cx] = v;
        }
        for (int c = 0; c < grid * grid; ++c) {
            if (!(cd[c] > thr)) continue;  // cells over the midline only: the outline covers them
            feature_generator& f = gen(extra, "surface." + std::to_string(c), generator_kind::points);
            f.points = {cell[c] + thr * fr.n};
            f.region = nearest_bone_region(cell[c]);
        }
    }
    extra_part.resize(extra.generators.size(), no_own_part);
    // Filter against the outline polygon, the hole rings and the parts over them.
    {
        skin_recipe probe(ctx);
        probe.generators = r.generators;
        for (const feature_generator& g : extra.generators) probe.generators.push_back(g);
        feature_set fp(ctx);
        status s = generate_feature_points(fp, a, probe);
        if (!s.ok()) return s.prepend("default_recipe: ");
        vector<glm::dvec2> outline(ctx.allocator_for<glm::dvec2>());
        // The outline loop in order, as bottom_up reads it.
        for (const name_string& entry : r.outline) {
            std::string nm = detail::str(entry);
            bool rev = false;
            if (!nm.empty() && nm[0] == '-') rev = true, nm = nm.substr(1);
            long idx = -2;
            const std::size_t lb = nm.rfind('[');
            if (lb != std::string::npos) idx = std::strtol(nm.c_str() + lb + 1, nullptr, 10), nm.resize(lb);
            for (std::size_t i = 0; i < probe.generators.size(); ++i) {
                if (probe.generators[i].name != nm) continue;
                const std::uint32_t b = fp.generator_begin[i], e = fp.generator_begin[i + 1];
                if (e <= b) break;
                if (idx != -2) {
                    const std::uint32_t k = idx < 0 ? e - 1 : b + std::uint32_t(idx);
                    if (k < e) outline.push_back(fr.to_2d(fp.points[k].position));
                } else {
                    for (std::uint32_t k = 0; k < e - b; ++k) outline.push_back(fr.to_2d(fp.points[rev ? e - 1 - k : b + k].position));
                }
                break;
            }
        }
        // A bone's lateral extreme must not lie under another fitted part
        // (vertices, the outer side of spheres and capsules): with another
        // part's point within one threshold of it in the plane and more than
        // half a threshold farther out (a jaw under the masseter, the teeth
        // under the cheek), its generator would pin the skin inside the
        // anatomy (an artist's head as meshes: 554 anatomy points outside).
        vector<glm::vec3> cover(ctx.allocator_for<glm::vec3>());
        vector<std::uint32_t> cover_part(ctx.allocator_for<std::uint32_t>());
        for (std::size_t i = 0; i < a.parts.size(); ++i) {
            const anatomy_part& p = a.parts[i];
            if (!p.fit) continue;
            for (const glm::vec3& v : p.mesh.positions) cover.push_back(v);
            for (const sphere& sp : p.spheres) cover.push_back(sp.center + sp.radius * fr.n);
            for (const capsule& c : p.capsules)
                for (int k = 0; k <= 4; ++k) cover.push_back(c.a + (float(k) / 4.0f) * (c.b - c.a) + c.radius * fr.n);
            cover_part.resize(cover.size(), std::uint32_t(i));
        }
        // Under a part other than `own` (the generator's part).
        auto covered = [&](const glm::vec3& q, std::uint32_t own) {
            const glm::dvec2 q2 = fr.to_2d(q);
            const float out = fr.side_distance(q) - 0.5f * thr;
            const double r2 = double(thr) * double(thr);
            for (std::size_t k = 0; k < cover.size(); ++k) {
                if (cover_part[k] == own || !(fr.side_distance(cover[k]) > out)) continue;
                const glm::dvec2 d = fr.to_2d(cover[k]) - q2;
                if (d.x * d.x + d.y * d.y < r2) return true;
            }
            return false;
        };
        // Rings the extra points must stay out of (eyelid and ear rings), with their 2D centres.
        const double margin = 0.5 * double(thr);
        const std::size_t base = r.generators.size();
        for (std::size_t j = 0; j < extra.generators.size(); ++j) {
            const std::size_t gi = base + j;
            const std::uint32_t b = fp.generator_begin[gi], e = fp.generator_begin[gi + 1];
            bool keep = e > b && outline.size() >= 3;
            for (std::uint32_t k = b; k < e && keep; ++k) {
                const glm::dvec2 q = fr.to_2d(fp.points[k].position);
                if (!detail::point_in_polygon(q, outline.data(), outline.size())) keep = false;
                if (keep && extra.generators[j].kind == generator_kind::extremes && extra_part[j] != no_own_part &&
                    covered(fp.points[k].position, extra_part[j]))
                    keep = false;
                for (std::size_t t = 0; t < outline.size() && keep; ++t)
                    if (detail::segment_distance(q, outline[t], outline[(t + 1) % outline.size()]) < margin) keep = false;
                for (std::size_t i = 0; i < base && keep; ++i) {
                    const feature_generator& g = r.generators[i];
                    const bool ring = g.kind == generator_kind::eyelid_ring || (g.kind == generator_kind::marker_axis && g.closed);
                    if (!ring) continue;
                    const std::uint32_t rb = fp.generator_begin[i], re = fp.generator_begin[i + 1];
                    vector<glm::dvec2> poly(ctx.allocator_for<glm::dvec2>());
                    for (std::uint32_t m = rb; m < re; ++m)
                        if (fp.points[m].flags & feature_projected) poly.push_back(fr.to_2d(fp.points[m].position));
                    if (poly.size() < 3) continue;
                    if (detail::point_in_polygon(q, poly.data(), poly.size())) keep = false;
                    for (std::size_t t = 0; t < poly.size() && keep; ++t)
                        if (detail::segment_distance(q, poly[t], poly[(t + 1) % poly.size()]) < margin) keep = false;
                }
            }
            if (keep) r.generators.push_back(extra.generators[j]);
        }
    }
    // Topology rules: no triangle of three points of one hole region; the
    // neck opening joins only the neck.
    for (const anatomy_part& p : a.parts)
        if (p.kind == part_kind::organ && contains(detail::part_stem(p.name), "nose")) {
            bool in_outline = false;
            for (const feature_generator& g : r.generators)
                if (g.kind == generator_kind::plane_outline && g.region == p.region) in_outline = true;
            if (in_outline && std::find(hole_regions.begin(), hole_regions.end(), p.region) == hole_regions.end())
                hole_regions.push_back(p.region);
        }
    if (!hole_regions.empty()) r.rules.push_back(holes_rule(hole_regions, ctx));
    if (have_neck) r.rules.push_back(lower_neck_rule(ctx));
    return r;
}

PELT_NAMESPACE_END

#endif  // PELT_ANATOMY_DEFAULT_RECIPE_HPP
