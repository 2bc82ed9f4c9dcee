// pelt/geometry/distance.hpp - exact-as-float primitive distance and
// intersection kernels used by the BVH.
//
//   * closest point on a triangle: Ericson's Voronoi-region method
//     ("Real-Time Collision Detection", 5.1.5), reporting the feature
//     (vertex / edge / face) and barycentric coordinates; zero-area triangles
//     fall back to the closest of their three edges, so no NaN comes out.
//   * closest point on a segment, distance from a point to a box.
//   * solid angle of a triangle (Van Oosterom & Strackee 1983), for the
//     generalized winding number (Jacobson, Kavan, Sorkine-Hornung 2013).
//   * ray-triangle: Moeller & Trumbore 1997.
//   * triangle-triangle overlap: Moeller 1997's plane-interval method in
//     double precision (vertices exactly on the other plane are handled as
//     their own crossing points; coplanar pairs use a 2D edge/containment
//     test).
// Every function is O(1) and allocates nothing.
#ifndef PELT_GEOMETRY_DISTANCE_HPP
#define PELT_GEOMETRY_DISTANCE_HPP

#include "pelt/core/config.hpp"

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

PELT_NAMESPACE_BEGIN

/// Which part of a primitive the closest point lies on.
enum class closest_feature : std::uint8_t { none, vertex, edge, face };

/// The closest point on a triangle, with what the BVH reports about it.
/// `index` names the feature: vertex 0/1/2 (a, b, c), edge 0 (ab), 1 (bc),
/// 2 (ca); 0 for the face.
struct triangle_closest {
    glm::vec3 point{0.0f};
    glm::vec3 barycentric{0.0f};  ///< point = bary.x * a + bary.y * b + bary.z * c
    float distance_squared = 0.0f;
    closest_feature feature = closest_feature::none;
    std::uint8_t index = 0;
};

namespace detail {

PELT_FORCE_INLINE float dot3(const glm::vec3& a, const glm::vec3& b) noexcept {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

/// Parameter in [0, 1] of the point of segment a + t * ab closest to p
/// (0 for a zero-length segment).
PELT_FORCE_INLINE float segment_parameter(const glm::vec3& ap, const glm::vec3& ab) noexcept {
    const float len2 = dot3(ab, ab);
    if (!(len2 > 0.0f)) return 0.0f;
    const float t = dot3(ap, ab) / len2;
    return t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
}

/// Closest point on a zero-area (or numerically flat) triangle: the best of
/// its three edges.
inline triangle_closest closest_on_flat_triangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                                                 const glm::vec3& c) noexcept {
    const glm::vec3 v[3] = {a, b, c};
    triangle_closest best;
    best.distance_squared = INFINITY;
    for (int e = 0; e < 3; ++e) {
        const glm::vec3& s = v[e];
        const glm::vec3& t = v[(e + 1) % 3];
        const float u = segment_parameter(p - s, t - s);
        const glm::vec3 q = s + u * (t - s);
        const glm::vec3 d = p - q;
        const float d2 = dot3(d, d);
        if (d2 < best.distance_squared) {
            best.distance_squared = d2;
            best.point = q;
            best.barycentric = glm::vec3(0.0f);
            best.barycentric[e] = 1.0f - u;
            best.barycentric[(e + 1) % 3] = u;
            if (u <= 0.0f) {
                best.feature = closest_feature::vertex;
                best.index = static_cast<std::uint8_t>(e);
            } else if (u >= 1.0f) {
                best.feature = closest_feature::vertex;
                best.index = static_cast<std::uint8_t>((e + 1) % 3);
            } else {
                best.feature = closest_feature::edge;
                best.index = static_cast<std::uint8_t>(e);
            }
        }
    }
    return best;
}

/// Thin triangles (height below ~3% of the longest edge) lose the sign of
/// Ericson's region tests to cancellation in float; they take this path:
/// the best of the three edges and, in double precision, the projection onto
/// the plane when it falls inside.
inline triangle_closest closest_on_sliver(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                                          const glm::vec3& c) noexcept {
    triangle_closest best = closest_on_flat_triangle(p, a, b, c);
    const glm::dvec3 pd(p), ad(a), bd(b), cd(c);
    const glm::dvec3 n = glm::cross(bd - ad, cd - ad);
    const double nn = glm::dot(n, n);
    if (!(nn > 0.0)) return best;
    const double h = glm::dot(pd - ad, n) / nn;
    const glm::dvec3 proj = pd - h * n;
    const double u = glm::dot(glm::cross(cd - bd, proj - bd), n) / nn;
    const double v = glm::dot(glm::cross(ad - cd, proj - cd), n) / nn;
    const double w = 1.0 - u - v;
    if (u < 0.0 || v < 0.0 || w < 0.0) return best;
    const float d2 = static_cast<float>(h * h * nn);
    if (!(d2 < best.distance_squared)) return best;
    best.distance_squared = d2;
    best.point = glm::vec3(proj);
    best.barycentric = glm::vec3(static_cast<float>(u), static_cast<float>(v), static_cast<float>(w));
    best.feature = closest_feature::face;
    best.index = 0;
    return best;
}

/// True when a triangle with these edge dot products should take the
/// closest_on_sliver path (computed in double from the float inputs).
inline bool is_sliver(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) noexcept {
    const glm::dvec3 ad(a), bd(b), cd(c);
    const double area2 = glm::dot(glm::cross(bd - ad, cd - ad), glm::cross(bd - ad, cd - ad));
    const double l = std::max(glm::dot(bd - ad, bd - ad), std::max(glm::dot(cd - bd, cd - bd), glm::dot(ad - cd, ad - cd)));
    return !(area2 >= 1e-3 * l * l);
}

}  // namespace detail

/// Closest point on triangle (a, b, c) to p, with feature and barycentrics.
/// ab = b - a, ac = c - a; the three dot products are those of ab and ac
/// (precomputed by the BVH). This is the fast kernel, exact to float rounding
/// for triangles that are not slivers (see detail::is_sliver); the
/// (p, a, b, c) overload picks the robust path for slivers itself.
PELT_FORCE_INLINE triangle_closest closest_point_on_triangle(const glm::vec3& p, const glm::vec3& a,
                                                             const glm::vec3& ab, const glm::vec3& ac, float abab,
                                                             float abac, float acac) noexcept {
    using detail::dot3;
    triangle_closest r;
    const glm::vec3 ap = p - a;
    const float d1 = dot3(ab, ap), d2 = dot3(ac, ap);
    if (d1 <= 0.0f && d2 <= 0.0f) {
        r.point = a;
        r.barycentric = glm::vec3(1, 0, 0);
        r.feature = closest_feature::vertex;
        r.index = 0;
    } else {
        const float d3 = d1 - abab, d4 = d2 - abac;  // dot(ab, p - b), dot(ac, p - b)
        if (d3 >= 0.0f && d4 <= d3) {
            r.point = a + ab;
            r.barycentric = glm::vec3(0, 1, 0);
            r.feature = closest_feature::vertex;
            r.index = 1;
        } else {
            const float d5 = d1 - abac, d6 = d2 - acac;  // dot(ab, p - c), dot(ac, p - c)
            const float vc = d1 * d4 - d3 * d2;
            if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) {
                const float v = d1 / (d1 - d3);
                r.point = a + v * ab;
                r.barycentric = glm::vec3(1.0f - v, v, 0.0f);
                r.feature = closest_feature::edge;
                r.index = 0;
            } else if (d6 >= 0.0f && d5 <= d6) {
                r.point = a + ac;
                r.barycentric = glm::vec3(0, 0, 1);
                r.feature = closest_feature::vertex;
                r.index = 2;
            } else {
                const float vb = d5 * d2 - d1 * d6;
                if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) {
                    const float w = d2 / (d2 - d6);
                    r.point = a + w * ac;
                    r.barycentric = glm::vec3(1.0f - w, 0.0f, w);
                    r.feature = closest_feature::edge;
                    r.index = 2;
                } else {
                    const float va = d3 * d6 - d5 * d4;
                    const float e43 = d4 - d3, e56 = d5 - d6;
                    if (va <= 0.0f && e43 >= 0.0f && e56 >= 0.0f) {
                        const float w = e43 / (e43 + e56);
                        r.point = a + ab + w * (ac - ab);
                        r.barycentric = glm::vec3(0.0f, 1.0f - w, w);
                        r.feature = closest_feature::edge;
                        r.index = 1;
                    } else {
                        const float sum = va + vb + vc;
                        if (!(sum > 0.0f) || !std::isfinite(sum))
                            return detail::closest_on_flat_triangle(p, a, a + ab, a + ac);
                        const float inv = 1.0f / sum;
                        const float v = vb * inv, w = vc * inv;
                        r.point = a + v * ab + w * ac;
                        r.barycentric = glm::vec3(1.0f - v - w, v, w);
                        r.feature = closest_feature::face;
                        r.index = 0;
                    }
                }
            }
        }
    }
    const glm::vec3 d = p - r.point;
    r.distance_squared = dot3(d, d);
    return r;
}

inline triangle_closest closest_point_on_triangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                                                  const glm::vec3& c) noexcept {
    if (detail::is_sliver(a, b, c)) return detail::closest_on_sliver(p, a, b, c);
    const glm::vec3 ab = b - a, ac = c - a;
    return closest_point_on_triangle(p, a, ab, ac, detail::dot3(ab, ab), detail::dot3(ab, ac), detail::dot3(ac, ac));
}

/// Closest point on segment [a, b] to p.
inline glm::vec3 closest_point_on_segment(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b) noexcept {
    return a + detail::segment_parameter(p - a, b - a) * (b - a);
}

/// Squared distance from p to the box [lo, hi] (0 inside).
PELT_FORCE_INLINE float point_box_distance_squared(const glm::vec3& p, const float lo[3], const float hi[3]) noexcept {
    const float dx = std::max(std::max(lo[0] - p.x, p.x - hi[0]), 0.0f);
    const float dy = std::max(std::max(lo[1] - p.y, p.y - hi[1]), 0.0f);
    const float dz = std::max(std::max(lo[2] - p.z, p.z - hi[2]), 0.0f);
    return dx * dx + dy * dy + dz * dz;
}

/// Signed solid angle of triangle (a, b, c) seen from q, in steradians
/// (positive when q sees the counter-clockwise side's back, i.e. q is behind
/// the outward normal). 0 when q is on a vertex.
inline double triangle_solid_angle(const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b,
                                   const glm::dvec3& c) noexcept {
    const glm::dvec3 A = a - q, B = b - q, C = c - q;
    const double la = glm::length(A), lb = glm::length(B), lc = glm::length(C);
    const double num = glm::dot(A, glm::cross(B, C));
    const double den = la * lb * lc + glm::dot(A, B) * lc + glm::dot(B, C) * la + glm::dot(C, A) * lb;
    if (num == 0.0 && den == 0.0) return 0.0;
    return 2.0 * std::atan2(num, den);
}

/// Moeller-Trumbore ray-triangle test: true and t, u, v (barycentrics of b and
/// c) when origin + t * dir hits the triangle with t in [t_min, t_max].
PELT_FORCE_INLINE bool ray_triangle(float& t, float& u, float& v, const glm::vec3& origin, const glm::vec3& dir,
                                    const glm::vec3& a, const glm::vec3& ab, const glm::vec3& ac, float t_min,
                                    float t_max) noexcept {
    const glm::vec3 pv = glm::cross(dir, ac);
    const float det = detail::dot3(ab, pv);
    if (!(std::fabs(det) > 1e-30f)) return false;
    const float inv = 1.0f / det;
    const glm::vec3 tv = origin - a;
    const float uu = detail::dot3(tv, pv) * inv;
    if (uu < 0.0f || uu > 1.0f) return false;
    const glm::vec3 qv = glm::cross(tv, ab);
    const float vv = detail::dot3(dir, qv) * inv;
    if (vv < 0.0f || uu + vv > 1.0f) return false;
    const float tt = detail::dot3(ac, qv) * inv;
    if (!(tt >= t_min && tt <= t_max)) return false;
    t = tt;
    u = uu;
    v = vv;
    return true;
}

namespace detail {

inline double orient2d_approx(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) noexcept {
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Closed segments [p0, p1] and [q0, q1] in the plane intersect.
inline bool segments_intersect_2d(const glm::dvec2& p0, const glm::dvec2& p1, const glm::dvec2& q0,
                                  const glm::dvec2& q1) noexcept {
    const double o1 = orient2d_approx(p0, p1, q0), o2 = orient2d_approx(p0, p1, q1);
    const double o3 = orient2d_approx(q0, q1, p0), o4 = orient2d_approx(q0, q1, p1);
    if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) return true;
    auto on_segment = [](const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
        return std::min(a.x, b.x) <= c.x && c.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= c.y &&
               c.y <= std::max(a.y, b.y);
    };
    if (o1 == 0 && on_segment(p0, p1, q0)) return true;
    if (o2 == 0 && on_segment(p0, p1, q1)) return true;
    if (o3 == 0 && on_segment(q0, q1, p0)) return true;
    if (o4 == 0 && on_segment(q0, q1, p1)) return true;
    return false;
}

inline bool point_in_triangle_2d(const glm::dvec2& p, const glm::dvec2& a, const glm::dvec2& b,
                                 const glm::dvec2& c) noexcept {
    const double o1 = orient2d_approx(a, b, p), o2 = orient2d_approx(b, c, p), o3 = orient2d_approx(c, a, p);
    const bool has_neg = o1 < 0 || o2 < 0 || o3 < 0, has_pos = o1 > 0 || o2 > 0 || o3 > 0;
    return !(has_neg && has_pos);
}

inline bool coplanar_triangles_intersect(const glm::dvec3* t1, const glm::dvec3* t2, const glm::dvec3& n) noexcept {
    // Project onto the plane of the largest normal component.
    const glm::dvec3 an(std::fabs(n.x), std::fabs(n.y), std::fabs(n.z));
    int i0 = 1, i1 = 2;
    if (an.y >= an.x && an.y >= an.z) {
        i0 = 0;
        i1 = 2;
    } else if (an.z >= an.x && an.z >= an.y) {
        i0 = 0;
        i1 = 1;
    }
    glm::dvec2 a[3], b[3];
    for (int k = 0; k < 3; ++k) {
        a[k] = glm::dvec2(t1[k][i0], t1[k][i1]);
        b[k] = glm::dvec2(t2[k][i0], t2[k][i1]);
    }
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            if (segments_intersect_2d(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3])) return true;
    if (point_in_triangle_2d(a[0], b[0], b[1], b[2])) return true;
    if (point_in_triangle_2d(b[0], a[0], a[1], a[2])) return true;
    return false;
}

// Interval of the triangle's crossing of the other plane, projected on dir.
inline void plane_crossing_interval(double& lo, double& hi, const glm::dvec3* t, const double* d,
                                    const glm::dvec3& dir) noexcept {
    lo = INFINITY;
    hi = -INFINITY;
    for (int k = 0; k < 3; ++k) {
        if (d[k] == 0.0) {
            const double s = glm::dot(t[k], dir);
            lo = std::min(lo, s);
            hi = std::max(hi, s);
        }
        const int j = (k + 1) % 3;
        if ((d[k] < 0 && d[j] > 0) || (d[k] > 0 && d[j] < 0)) {
            const double u = d[k] / (d[k] - d[j]);
            const double s = glm::dot(t[k] + u * (t[j] - t[k]), dir);
            lo = std::min(lo, s);
            hi = std::max(hi, s);
        }
    }
}

}  // namespace detail

/// True when the closed triangles t1 and t2 share at least one point
/// (touching counts). Zero-area triangles never intersect anything here.
inline bool triangles_intersect(const glm::dvec3 t1[3], const glm::dvec3 t2[3]) noexcept {
    const glm::dvec3 n1 = glm::cross(t1[1] - t1[0], t1[2] - t1[0]);
    const glm::dvec3 n2 = glm::cross(t2[1] - t2[0], t2[2] - t2[0]);
    if (glm::dot(n1, n1) == 0.0 || glm::dot(n2, n2) == 0.0) return false;
    double d2[3], d1[3];
    for (int k = 0; k < 3; ++k) d2[k] = glm::dot(n1, t2[k] - t1[0]);
    if ((d2[0] > 0 && d2[1] > 0 && d2[2] > 0) || (d2[0] < 0 && d2[1] < 0 && d2[2] < 0)) return false;
    for (int k = 0; k < 3; ++k) d1[k] = glm::dot(n2, t1[k] - t2[0]);
    if ((d1[0] > 0 && d1[1] > 0 && d1[2] > 0) || (d1[0] < 0 && d1[1] < 0 && d1[2] < 0)) return false;
    if (d2[0] == 0 && d2[1] == 0 && d2[2] == 0) return detail::coplanar_triangles_intersect(t1, t2, n1);
    const glm::dvec3 dir = glm::cross(n1, n2);
    if (glm::dot(dir, dir) == 0.0) return detail::coplanar_triangles_intersect(t1, t2, n1);
    double lo1, hi1, lo2, hi2;
    detail::plane_crossing_interval(lo1, hi1, t1, d1, dir);
    detail::plane_crossing_interval(lo2, hi2, t2, d2, dir);
    if (!(lo1 <= hi1) || !(lo2 <= hi2)) return false;
    return lo1 <= hi2 && lo2 <= hi1;
}

PELT_NAMESPACE_END

#endif  // PELT_GEOMETRY_DISTANCE_HPP
