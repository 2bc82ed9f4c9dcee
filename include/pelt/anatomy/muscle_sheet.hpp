// pelt/anatomy/muscle_sheet.hpp - designing patch muscles (Wu, Kalra,
// Moccozet, Magnenat-Thalmann, "Simulating wrinkles and skin aging", The
// Visual Computer 1999, sections 3.1.1-3.1.2).
//
// The operations of the paper's muscle design:
// - muscle_sheet_from_key_points: key points picked on the skin, each moved
//   under it by an offset along the skin normal there; a centre fibre is
//   interpolated through them (cubic B-spline) and resampled at the
//   resolution asked for; the sheet spreads across it (across = skin normal
//   x fibre tangent) to the width given. A ring of key points (a sphincter)
//   gives a sheet closed in v whose u runs from the ring inward to
//   `inner_fraction` of the way to the ring's centre.
// - mirror_muscle_sheet: the symmetry copy across the mirror plane (v order
//   reversed so the sheet's normal still points out of the head).
// - sub_muscle_sheet: the part of a sheet over a (u, v) range, resampled
//   (the sub-sheet's control points are points of the parent patch).
// - potential_wrinkle_lines: the u-lines of the patch, across its fibres,
//   where its contraction folds the skin (the lines a furrow layout follows).
//
// Complexity: key points O(keys * triangles) (closest points, brute force on
// a handful of keys); the others O(control points). Allocates: the output
// sheets' grids and small scratch arrays, through the context.
#ifndef PELT_ANATOMY_MUSCLE_SHEET_HPP
#define PELT_ANATOMY_MUSCLE_SHEET_HPP

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"
#include "pelt/geometry/spline.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

PELT_NAMESPACE_BEGIN

struct muscle_design_options {
    float offset = 0.004f;           ///< depth of the sheet under the skin (anatomy units, >= 0)
    float width = 0.012f;            ///< across the fibres (linear muscles), > 0
    std::uint32_t resolution_u = 6;  ///< control points along the fibres, 2..64
    std::uint32_t resolution_v = 4;  ///< across (around the ring for a sphincter), 2..64 (3.. for a ring)
    bool ring = false;               ///< the key points go around a sphincter (closed in v)
    float inner_fraction = 0.75f;    ///< a ring's u = 1 lies this far toward the ring's centre, (0, 1)
};

namespace detail {

inline glm::dvec3 sheet_closest_on_mesh(const mesh& m, const glm::dvec3& p, glm::dvec3& normal) noexcept {
    double best = std::numeric_limits<double>::infinity();
    glm::dvec3 q(p);
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const std::uint32_t i0 = m.indices[t], i1 = m.indices[t + 1], i2 = m.indices[t + 2];
        const glm::dvec3 a(m.positions[i0]), b(m.positions[i1]), c(m.positions[i2]);
        // Closest point on the triangle (Ericson, Real-Time Collision Detection 5.1.5).
        const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
        const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
        glm::dvec3 bc(1, 0, 0);
        if (d1 <= 0 && d2 <= 0) {
            bc = {1, 0, 0};
        } else {
            const glm::dvec3 bp = p - b;
            const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
            const glm::dvec3 cp = p - c;
            const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
            const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
            if (d3 >= 0 && d4 <= d3) bc = {0, 1, 0};
            else if (d6 >= 0 && d5 <= d6) bc = {0, 0, 1};
            else if (vc <= 0 && d1 >= 0 && d3 <= 0) bc = {1 - d1 / (d1 - d3), d1 / (d1 - d3), 0};
            else if (vb <= 0 && d2 >= 0 && d6 <= 0) bc = {1 - d2 / (d2 - d6), 0, d2 / (d2 - d6)};
            else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
                const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
                bc = {0, 1 - w, w};
            } else {
                const double den = va + vb + vc;
                if (!(std::fabs(den) > 0)) continue;
                bc = {va / den, vb / den, vc / den};
            }
        }
        const glm::dvec3 x = a * bc.x + b * bc.y + c * bc.z;
        const double d = glm::dot(x - p, x - p);
        if (d < best) {
            best = d;
            q = x;
            if (m.normals.size() == m.positions.size())
                normal = glm::dvec3(m.normals[i0]) * bc.x + glm::dvec3(m.normals[i1]) * bc.y + glm::dvec3(m.normals[i2]) * bc.z;
            else
                normal = glm::cross(ab, ac);
        }
    }
    const double l = glm::length(normal);
    normal = l > 0 ? normal / l : glm::dvec3(0, 0, 1);
    return q;
}

}  // namespace detail

/// Wu 3.1.1: a muscle from key points picked on (or near) the skin, moved
/// `offset` under it. Linear muscle: keys from origin to insertion. Ring:
/// keys around the sphincter, in order.
inline status muscle_sheet_from_key_points(muscle_sheet& out, const mesh& skin, const glm::vec3* keys, std::size_t key_count,
                                           const muscle_design_options& o, const context& ctx = default_context()) {
    PELT_TRY(validate(view_of(skin)));
    const std::size_t min_keys = o.ring ? 3 : 2;
    if (!keys || key_count < min_keys || key_count > 256)
        return status::error(errc::invalid_argument, "a %s muscle needs %zu to 256 key points, got %zu",
                             o.ring ? "ring" : "linear", min_keys, keys ? key_count : 0);
    if (!(o.offset >= 0.0f) || !std::isfinite(o.offset) || !(o.width > 0.0f) || !std::isfinite(o.width))
        return status::error(errc::invalid_argument, "muscle offset %g must be >= 0 and width %g > 0", double(o.offset),
                             double(o.width));
    if (o.resolution_u < 2 || o.resolution_u > 64 || o.resolution_v < (o.ring ? 3u : 2u) || o.resolution_v > 64)
        return status::error(errc::invalid_argument, "muscle resolution %u x %u must be within 2..64 (3.. around a ring)",
                             o.resolution_u, o.resolution_v);
    if (o.ring && !(o.inner_fraction > 0.0f && o.inner_fraction < 1.0f))
        return status::error(errc::invalid_argument, "ring inner_fraction %g must be in (0, 1)", double(o.inner_fraction));
    vector<glm::dvec3> q = ctx.make_vector<glm::dvec3>(key_count);
    vector<glm::dvec3> nrm = ctx.make_vector<glm::dvec3>(key_count);
    for (std::size_t k = 0; k < key_count; ++k) {
        if (!detail::finite3(keys[k])) return status::error(errc::invalid_argument, "key point %zu is NaN or infinite", k);
        glm::dvec3 n(0.0);
        const glm::dvec3 p = detail::sheet_closest_on_mesh(skin, glm::dvec3(keys[k]), n);
        q[k] = p - double(o.offset) * n;
        nrm[k] = n;
    }
    for (std::size_t k = 1; k < key_count; ++k)
        if (glm::length(q[k] - q[k - 1]) < 1e-9)
            return status::error(errc::degenerate_input, "key points %zu and %zu land on the same skin point", k - 1, k);
    auto centre = cubic_bspline<glm::dvec3>::interpolate(q.data(), key_count, o.ring, ctx);
    if (!centre) return centre.error();
    auto normals = cubic_bspline<glm::dvec3>::interpolate(nrm.data(), key_count, o.ring, ctx);
    if (!normals) return normals.error();
    out.control.clear();
    out.closed_v = o.ring;
    if (!o.ring) {
        out.count_u = o.resolution_u;
        out.count_v = o.resolution_v;
        out.control.resize(std::size_t(out.count_u) * out.count_v);
        for (std::uint32_t i = 0; i < out.count_u; ++i) {
            const double t = double(i) / double(out.count_u - 1);
            const glm::dvec3 c = centre->point(t);
            const glm::dvec3 tan = centre->derivative(t);
            glm::dvec3 across = glm::cross(normals->point(t), tan);
            const double l = glm::length(across);
            if (!(l > 0)) return status::error(errc::degenerate_input, "the skin normal runs along the fibre at t = %g", t);
            across /= l;
            for (std::uint32_t j = 0; j < out.count_v; ++j) {
                const double s = double(j) / double(out.count_v - 1) - 0.5;
                out.control[std::size_t(j) * out.count_u + i] = glm::vec3(c + across * (s * double(o.width)));
            }
        }
    } else {
        glm::dvec3 mid(0.0);
        for (const glm::dvec3& p : q) mid += p;
        mid /= double(key_count);
        out.count_u = o.resolution_u;
        out.count_v = o.resolution_v;
        out.control.resize(std::size_t(out.count_u) * out.count_v);
        for (std::uint32_t j = 0; j < out.count_v; ++j) {
            const glm::dvec3 ring = centre->point(double(j) / double(out.count_v));
            for (std::uint32_t i = 0; i < out.count_u; ++i) {
                const double f = double(o.inner_fraction) * double(i) / double(out.count_u - 1);
                out.control[std::size_t(j) * out.count_u + i] = glm::vec3(ring + (mid - ring) * f);
            }
        }
        out.anchor = 1.0f;  // the inner ring (a ring muscle contracts toward its centre and does not use it)
    }
    return validate(out);
}

/// Wu 3.1.2: the symmetry copy across the mirror plane, named `name`.
inline status mirror_muscle_sheet(muscle_sheet& out, const muscle_sheet& in, const mirror_plane& plane, const char* name) {
    PELT_TRY(validate(in));
    if (&out == &in) return status::error(errc::invalid_argument, "mirror_muscle_sheet needs a separate output");
    const std::uint32_t nu = in.count_u, nv = in.count_v;
    out.name = name ? name : "";
    out.region = in.region;
    out.count_u = nu;
    out.count_v = nv;
    out.closed_v = in.closed_v;
    out.anchor = in.anchor;
    out.max_contraction = in.max_contraction;
    out.thickness = in.thickness;
    out.influence_radius = in.influence_radius;
    out.influence_depth = in.influence_depth;
    out.control.resize(in.control.size());
    for (std::uint32_t j = 0; j < nv; ++j)
        for (std::uint32_t i = 0; i < nu; ++i)
            out.control[std::size_t(nv - 1 - j) * nu + i] = plane.reflect(in.control[std::size_t(j) * nu + i]);
    return status::success();
}

/// Wu 3.1.2: the sub-muscle over u in [u0, u1], v in [v0, v1] (each within
/// [0, 1], u0 < u1, v0 < v1), with res_u x res_v control points taken on the
/// parent patch. A ring's sub-muscle over its whole v range stays a ring;
/// any other v range opens it. The anchor is re-expressed in the new u.
inline status sub_muscle_sheet(muscle_sheet& out, const muscle_sheet& in, float u0, float u1, float v0, float v1,
                               std::uint32_t res_u, std::uint32_t res_v, const char* name,
                               const context& ctx = default_context()) {
    PELT_TRY(validate(in));
    if (&out == &in) return status::error(errc::invalid_argument, "sub_muscle_sheet needs a separate output");
    if (!(u0 >= 0.0f && u1 <= 1.0f && u0 < u1 && v0 >= 0.0f && v1 <= 1.0f && v0 < v1))
        return status::error(errc::invalid_argument, "sub-muscle range u [%g, %g] v [%g, %g] must be increasing within [0, 1]",
                             double(u0), double(u1), double(v0), double(v1));
    const bool ring = in.closed_v && v0 == 0.0f && v1 == 1.0f;
    if (res_u < 2 || res_u > 64 || res_v < (ring ? 3u : 2u) || res_v > 64)
        return status::error(errc::invalid_argument, "sub-muscle resolution %u x %u must be within 2..64", res_u, res_v);
    vector<glm::dvec3> grid = ctx.make_vector<glm::dvec3>(in.control.size());
    for (std::size_t k = 0; k < in.control.size(); ++k) grid[k] = glm::dvec3(in.control[k]);
    auto p = bspline_patch<glm::dvec3>::make(grid.data(), in.count_u, in.count_v, spline_ends::clamped,
                                             in.closed_v ? spline_ends::closed : spline_ends::clamped, ctx);
    if (!p) return p.error();
    out.name = name ? name : "";
    out.region = in.region;
    out.count_u = res_u;
    out.count_v = res_v;
    out.closed_v = ring;
    out.max_contraction = in.max_contraction;
    out.thickness = in.thickness;
    out.influence_radius = in.influence_radius;
    out.influence_depth = in.influence_depth;
    const float a = (in.anchor - u0) / (u1 - u0);
    out.anchor = a < 0.0f ? 0.0f : (a > 1.0f ? 1.0f : a);
    out.control.resize(std::size_t(res_u) * res_v);
    for (std::uint32_t j = 0; j < res_v; ++j) {
        const double v = ring ? double(j) / double(res_v) : double(v0) + (double(v1) - double(v0)) * double(j) / double(res_v - 1);
        for (std::uint32_t i = 0; i < res_u; ++i) {
            const double u = double(u0) + (double(u1) - double(u0)) * double(i) / double(res_u - 1);
            out.control[std::size_t(j) * res_u + i] = glm::vec3(p->point(u, v));
        }
    }
    return validate(out);
}

/// The patch's point at (u, v) (for tools and tests).
inline result<glm::vec3> muscle_sheet_point(const muscle_sheet& m, double u, double v, const context& ctx = default_context()) {
    PELT_TRY(validate(m));
    vector<glm::dvec3> grid = ctx.make_vector<glm::dvec3>(m.control.size());
    for (std::size_t k = 0; k < m.control.size(); ++k) grid[k] = glm::dvec3(m.control[k]);
    auto p = bspline_patch<glm::dvec3>::make(grid.data(), m.count_u, m.count_v, spline_ends::clamped,
                                             m.closed_v ? spline_ends::closed : spline_ends::clamped, ctx);
    if (!p) return p.error();
    return glm::vec3(p->point(u, v));
}

/// Wu 3.1.1: the potential wrinkle lines of a muscle, its u-lines (constant
/// u, across the fibres), at `count` fibre parameters spread over
/// [u_begin, u_end], each sampled at `samples` points: out gets count *
/// samples points, line after line.
inline status potential_wrinkle_lines(vector<glm::vec3>& out, const muscle_sheet& m, std::uint32_t count,
                                      std::uint32_t samples, float u_begin = 0.25f, float u_end = 0.75f,
                                      const context& ctx = default_context()) {
    PELT_TRY(validate(m));
    if (count < 1 || count > 64 || samples < 2 || samples > 256)
        return status::error(errc::invalid_argument, "wrinkle lines: %u lines of %u samples (1..64 lines, 2..256 samples)",
                             count, samples);
    if (!(u_begin >= 0.0f && u_end <= 1.0f && u_begin <= u_end))
        return status::error(errc::invalid_argument, "wrinkle line range [%g, %g] must lie in [0, 1]", double(u_begin),
                             double(u_end));
    vector<glm::dvec3> grid = ctx.make_vector<glm::dvec3>(m.control.size());
    for (std::size_t k = 0; k < m.control.size(); ++k) grid[k] = glm::dvec3(m.control[k]);
    auto p = bspline_patch<glm::dvec3>::make(grid.data(), m.count_u, m.count_v, spline_ends::clamped,
                                             m.closed_v ? spline_ends::closed : spline_ends::clamped, ctx);
    if (!p) return p.error();
    out.clear();
    for (std::uint32_t l = 0; l < count; ++l) {
        const double u = count == 1 ? 0.5 * (double(u_begin) + double(u_end))
                                    : double(u_begin) + (double(u_end) - double(u_begin)) * double(l) / double(count - 1);
        for (std::uint32_t s = 0; s < samples; ++s) {
            const double v = m.closed_v ? double(s) / double(samples) : double(s) / double(samples - 1);
            out.push_back(glm::vec3(p->point(u, v)));
        }
    }
    return status::success();
}

PELT_NAMESPACE_END

#endif  // PELT_ANATOMY_MUSCLE_SHEET_HPP
