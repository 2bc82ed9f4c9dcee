// pelt/tissue/muscle.hpp - facial muscles as B-spline surface patches, their
// contraction, and the binding of skin vertices to them.
//
// Technique: Wu, Kalra, Moccozet, Magnenat-Thalmann, "Simulating wrinkles and
// skin aging", The Visual Computer 1999, model muscles as B-spline patches
// (open for linear muscles, closed in one direction for sphincters) under an
// elastic skin. pelt's patch is the muscle's bone-side sheet; the muscle
// fills a thickness h(u, v) above it, toward the skin. Contracting with
// activation a in [0, 1] shortens every fibre uniformly in arc length by
// the factor s = 1 - a * max_contraction toward an anchor parameter t0 (the
// origin on the bone): with L(u; v) the arc length along the fibre (fibres
// along u; the same in v), material point (u, v) slides along the rest sheet
// to (c, v) with L(c) = L(t0) + s (L(u) - L(t0)). The sheet area under a
// material element shrinks from J(u, v) du dv to c_u J(c, v) du dv
// (J = |S_u x S_v|, c_u = s |S_u(u, v)| / |S_u(c, v)|), so keeping volume
// h dA gives the bulge
//   h(u, v) = h0(u, v) J(u, v) / (c_u J(c, v)).
// A ring (a patch closed across its fibres: the orbicularis oris and oculi)
// is a sphincter and contracts toward its centre instead (Wu et al.): the
// sheet shrinks by s toward the ring's axis (through its area-weighted
// centroid, along its mean normal), every point moving radially, keeping
// its height along the axis; the belly thickens by 1/s, as a linear
// muscle's, and the anchor is not used.
// A skin vertex is bound once: its closest point (u, v) on the rest sheet
// (Newton's method on |S(u, v) - x|^2 with the patch's second derivatives,
// projected onto the parameter box, seeded from a sample grid) and its offset
// in the sheet's frame there. It then follows the deformed sheet: the same
// offset in the frame at the contracted location, lifted by the thickness
// gained, with a weight that falls off beyond the patch edge and with the
// distance along the normal.
//
// Complexity: make() O(control points + G^2) for a G x G seed grid (G <= 65)
// plus a 129 x 33 arc-length table; binding O(V_near * (G^2 + Newton
// iterations)); one deformed sample is O(16 + log 129) (one patch evaluation
// with first derivatives, one table inversion).
// Allocates: the patch (control grid with phantoms), the seed grid and the
// arc-length table at make(), the binding list at bind_skin(); evaluation
// allocates nothing.
#ifndef PELT_TISSUE_MUSCLE_HPP
#define PELT_TISSUE_MUSCLE_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/status.hpp"
#include "pelt/geometry/spline.hpp"

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>

PELT_NAMESPACE_BEGIN

/// The parameter direction of a muscle's fibres (the direction it shortens).
enum class muscle_axis : std::uint8_t { u, v };

/// What an engine or a recipe gives for one muscle.
struct muscle_desc {
    const char* name = "";                  ///< for messages and the action-unit table (not copied)
    const glm::vec3* control = nullptr;     ///< count_u * count_v points, u fastest: control[j * count_u + i]
    std::size_t count_u = 0, count_v = 0;
    spline_ends ends_u = spline_ends::clamped, ends_v = spline_ends::clamped;
    muscle_axis fibers = muscle_axis::u;    ///< must not be a closed direction
    float anchor = 0.0f;                    ///< fibre parameter that stays put (the bone origin), in [0, 1]; not used by rings
    float max_contraction = 0.3f;           ///< fibre shortening at activation 1, in (0, 0.9]
    float thickness = 0.004f;               ///< belly thickness at rest (model units, > 0)
    float influence_radius = 0.01f;         ///< skin is bound up to this far beyond the patch edge (> 0)
    float influence_depth = 0.02f;          ///< ... and up to this far from the sheet along its normal (> 0)
};

/// A closest point on a patch.
struct patch_closest {
    double u = 0.0, v = 0.0;
    glm::dvec3 point{0.0};
    double distance = std::numeric_limits<double>::infinity();
    int iterations = 0;
    bool converged = false;
};

namespace detail {
inline double tissue_smoothstep(double e0, double e1, double x) noexcept {
    if (!(e1 > e0)) return x >= e1 ? 1.0 : 0.0;
    double t = (x - e0) / (e1 - e0);
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    return t * t * (3.0 - 2.0 * t);
}
inline double wrap01(double t) noexcept { return t - std::floor(t); }
inline double clamp01(double t) noexcept { return t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t); }
}  // namespace detail

/// Closest point of x on the patch by projected Newton iterations from
/// (u0, v0): open and clamped directions stay in [0, 1] (a coordinate at a
/// bound whose gradient points outward is held there), closed ones wrap.
/// Steps fall back to Gauss-Newton where the Hessian is not positive
/// definite, and are halved until the distance does not grow.
inline patch_closest patch_closest_point(const bspline_patch<glm::dvec3>& p, const glm::dvec3& x, double u0, double v0,
                                         int max_iterations = 40) noexcept {
    const bool cu = p.closed_u(), cv = p.closed_v();
    auto fix = [](double t, bool closed) { return closed ? detail::wrap01(t) : detail::clamp01(t); };
    double u = fix(u0, cu), v = fix(v0, cv);
    glm::dvec3 d[6];
    p.derivatives(d, u, v);
    glm::dvec3 r = d[0] - x;
    double f = glm::dot(r, r);
    patch_closest out;
    for (int it = 0; it < max_iterations; ++it) {
        out.iterations = it + 1;
        const double gu = glm::dot(d[1], r), gv = glm::dot(d[2], r);
        const double guu = glm::dot(d[1], d[1]), guv = glm::dot(d[1], d[2]), gvv = glm::dot(d[2], d[2]);
        double huu = guu + glm::dot(d[3], r), huv = guv + glm::dot(d[4], r), hvv = gvv + glm::dot(d[5], r);
        const bool free_u = cu || !((u <= 0.0 && gu > 0.0) || (u >= 1.0 && gu < 0.0));
        const bool free_v = cv || !((v <= 0.0 && gv > 0.0) || (v >= 1.0 && gv < 0.0));
        double du = 0.0, dv = 0.0;
        if (free_u && free_v) {
            double det = huu * hvv - huv * huv;
            if (!(huu > 0.0 && det > 1e-14 * (huu * hvv + 1e-300))) {  // not positive definite: Gauss-Newton
                huu = guu;
                huv = guv;
                hvv = gvv;
                det = huu * hvv - huv * huv;
            }
            if (det > 0.0 && std::isfinite(det)) {
                du = -(hvv * gu - huv * gv) / det;
                dv = -(huu * gv - huv * gu) / det;
            } else if (guu + gvv > 0.0) {
                du = -gu / (guu + gvv);
                dv = -gv / (guu + gvv);
            }
        } else if (free_u) {
            const double h = huu > 0.0 ? huu : guu;
            if (h > 0.0) du = -gu / h;
        } else if (free_v) {
            const double h = hvv > 0.0 ? hvv : gvv;
            if (h > 0.0) dv = -gv / h;
        }
        if (!std::isfinite(du) || !std::isfinite(dv)) break;
        // Keep steps inside one patch-span worth of parameter.
        const double cap = 0.5;
        const double m = std::max(std::fabs(du), std::fabs(dv));
        if (m > cap) {
            du *= cap / m;
            dv *= cap / m;
        }
        double t = 1.0;
        bool moved = false;
        for (int ls = 0; ls < 30; ++ls, t *= 0.5) {
            const double un = fix(u + t * du, cu), vn = fix(v + t * dv, cv);
            glm::dvec3 dn[6];
            p.derivatives(dn, un, vn);
            const glm::dvec3 rn = dn[0] - x;
            const double fn = glm::dot(rn, rn);
            if (fn <= f) {
                const double step = std::fabs(un - u) + std::fabs(vn - v);
                u = un;
                v = vn;
                for (int k = 0; k < 6; ++k) d[k] = dn[k];
                r = rn;
                const double fo = f;
                f = fn;
                moved = true;
                if (step < 1e-13 || fo - fn <= 1e-30 * (fo + 1e-300)) out.converged = true;
                break;
            }
        }
        if (!moved) {
            out.converged = true;  // no descent direction left (first-order stationary up to rounding)
            break;
        }
        if (out.converged) break;
    }
    out.u = u;
    out.v = v;
    out.point = d[0];
    out.distance = std::sqrt(f);
    return out;
}

/// One skin vertex bound to one muscle.
struct muscle_binding {
    std::uint32_t vertex = 0;
    float weight = 0.0f;          ///< falloff in (0, 1]
    double u = 0.0, v = 0.0;      ///< closest point on the rest sheet (material coordinates)
    glm::dvec3 offset{0.0};       ///< vertex - S(u, v) in the sheet frame (tangent u, tangent 2, normal toward the skin)
    double rest_jacobian = 0.0;   ///< |S_u x S_v| at (u, v)
    double rest_speed = 0.0;      ///< |dS/d(fibre parameter)| at (u, v)
    double arc = 0.0;             ///< fibre arc length from parameter 0 to the vertex's fibre parameter
    double arc_anchor = 0.0;      ///< ... and to the anchor, on the same fibre
    double rest_thickness = 0.0;  ///< h0(u, v)
};

/// A muscle: its rest sheet, fibre direction, anchor and belly.
class muscle {
public:
    explicit muscle(const context& ctx = default_context())
        : patch_(ctx), seeds_(ctx.allocator_for<glm::dvec3>()), arc_(ctx.allocator_for<double>()) {}

    static result<muscle> make(const muscle_desc& d, const context& ctx = default_context()) {
        if (d.control == nullptr || d.count_u == 0 || d.count_v == 0)
            return status::error(errc::invalid_argument, "muscle has no control grid (%zu x %zu points)", d.count_u,
                                 d.count_v);
        if (d.count_u > 4096 || d.count_v > 4096)
            return status::error(errc::invalid_argument, "muscle control grid %zu x %zu is larger than 4096 x 4096",
                                 d.count_u, d.count_v);
        for (std::size_t i = 0; i < d.count_u * d.count_v; ++i)
            if (!detail::finite3(d.control[i]))
                return status::error(errc::invalid_argument,
                                     "muscle control point %zu (row %zu, column %zu) is NaN or infinite", i,
                                     i / d.count_u, i % d.count_u);
            else if (std::fabs(d.control[i].x) > 1e6f || std::fabs(d.control[i].y) > 1e6f ||
                     std::fabs(d.control[i].z) > 1e6f)
                return status::error(errc::invalid_argument,
                                     "muscle control point %zu is beyond 1e6 units from the origin: rescale", i);
        const bool fibers_closed =
            (d.fibers == muscle_axis::u ? d.ends_u : d.ends_v) == spline_ends::closed;
        if (fibers_closed)
            return status::error(errc::invalid_argument,
                                 "muscle fibres run along its closed direction %s: put the fibres along the open "
                                 "direction (a ring contracts toward its centre either way)",
                                 d.fibers == muscle_axis::u ? "u" : "v");
        if (!(d.anchor >= 0.0f && d.anchor <= 1.0f))
            return status::error(errc::invalid_argument, "muscle anchor %g must be a fibre parameter in [0, 1]",
                                 double(d.anchor));
        if (!(d.max_contraction > 0.0f && d.max_contraction <= 0.9f))
            return status::error(errc::invalid_argument, "muscle max_contraction %g must be in (0, 0.9]",
                                 double(d.max_contraction));
        if (!(d.thickness > 0.0f) || !(d.thickness < 1e6f))
            return status::error(errc::invalid_argument, "muscle thickness %g must be in (0, 1e6)",
                                 double(d.thickness));
        if (!(d.influence_radius > 0.0f) || !(d.influence_radius < 1e6f) || !(d.influence_depth > 0.0f) ||
            !(d.influence_depth < 1e6f))
            return status::error(errc::invalid_argument,
                                 "muscle influence radius %g and depth %g must be in (0, 1e6)",
                                 double(d.influence_radius), double(d.influence_depth));
        vector<glm::dvec3> grid = ctx.make_vector<glm::dvec3>();
        grid.reserve(d.count_u * d.count_v);
        for (std::size_t i = 0; i < d.count_u * d.count_v; ++i) grid.push_back(glm::dvec3(d.control[i]));
        auto p = bspline_patch<glm::dvec3>::make(grid.data(), d.count_u, d.count_v, d.ends_u, d.ends_v, ctx);
        if (!p) return p.error();
        muscle m(ctx);
        m.patch_ = std::move(*p);
        m.fibers_ = d.fibers;
        m.anchor_ = d.anchor;
        m.max_contraction_ = d.max_contraction;
        m.thickness_ = d.thickness;
        m.radius_ = d.influence_radius;
        m.depth_ = d.influence_depth;
        // Seed grid, bounds and a degeneracy check.
        const std::size_t segs = std::max(m.patch_.segments_u(), m.patch_.segments_v());
        m.grid_ = static_cast<std::uint32_t>(std::min<std::size_t>(65, 4 * segs + 1));
        if (m.grid_ < 9) m.grid_ = 9;
        m.seeds_.resize(std::size_t(m.grid_) * m.grid_);
        glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
        double area = 0.0, len_u = 0.0, len_v = 0.0;
        for (std::uint32_t j = 0; j < m.grid_; ++j)
            for (std::uint32_t i = 0; i < m.grid_; ++i) {
                const double u = m.grid_param(i), v = m.grid_param(j);
                glm::dvec3 dd[6];
                m.patch_.derivatives(dd, u, v);
                m.seeds_[std::size_t(j) * m.grid_ + i] = dd[0];
                lo = glm::min(lo, dd[0]);
                hi = glm::max(hi, dd[0]);
                area += glm::length(glm::cross(dd[1], dd[2]));
                len_u += glm::length(dd[1]);
                len_v += glm::length(dd[2]);
            }
        const double n = double(m.grid_) * double(m.grid_);
        area /= n;
        len_u /= n;
        len_v /= n;
        const double diag = glm::length(hi - lo);
        if (!(diag > 0.0) || !(len_u > 1e-9 * diag) || !(len_v > 1e-9 * diag) || !(area > 1e-9 * diag * diag))
            return status::error(errc::degenerate_input,
                                 "muscle patch is degenerate: extent %g, mean |S_u| %g, |S_v| %g, area %g (control "
                                 "points coincide or lie on a curve)",
                                 diag, len_u, len_v, area);
        m.lo_ = lo;
        m.hi_ = hi;
        m.area_ = area;
        // A ring's centre and axis: area-weighted centroid and mean normal of the sheet.
        m.ring_ = m.cross_closed();
        if (m.ring_) {
            glm::dvec3 c(0.0), nsum(0.0);
            double w = 0.0;
            // Midpoint rule, so the closed direction's seam is not counted twice.
            const std::uint32_t nu = 64, nv = 16;
            for (std::uint32_t j = 0; j < nv; ++j)
                for (std::uint32_t i = 0; i < nu; ++i) {
                    glm::dvec3 dd[3];
                    m.patch_.first_derivatives(dd, (double(i) + 0.5) / nu, (double(j) + 0.5) / nv);
                    const glm::dvec3 nn = glm::cross(dd[1], dd[2]);
                    const double a = glm::length(nn);
                    c += a * dd[0];
                    nsum += nn;
                    w += a;
                }
            const double nl = glm::length(nsum);
            if (!(w > 0.0) || !(nl > 1e-6 * w))
                return status::error(errc::degenerate_input,
                                     "muscle ring has no axis: its sheet's normals cancel out (a ring must be a band "
                                     "around an opening)");
            m.centre_ = c / w;
            m.axis_ = nsum / nl;
        }
        // Arc length along the fibres, row by row across them (trapezoid rule on the speed).
        m.arc_.assign(std::size_t(arc_fibre) * arc_cross, 0.0);
        for (std::uint32_t j = 0; j < arc_cross; ++j) {
            const double c = double(j) / double(arc_cross - 1);
            double prev = m.speed_at(0.0, c), sum = 0.0;
            for (std::uint32_t i = 1; i < arc_fibre; ++i) {
                const double sp = m.speed_at(double(i) / double(arc_fibre - 1), c);
                sum += 0.5 * (prev + sp) / double(arc_fibre - 1);
                prev = sp;
                m.arc_[std::size_t(j) * arc_fibre + i] = sum;
            }
            if (!(sum > 1e-9 * diag))
                return status::error(errc::degenerate_input,
                                     "muscle patch is degenerate: a fibre (cross parameter %g) has zero length", c);
        }
        return m;
    }

    const bspline_patch<glm::dvec3>& patch() const noexcept { return patch_; }
    muscle_axis fibers() const noexcept { return fibers_; }
    float anchor() const noexcept { return anchor_; }
    float max_contraction() const noexcept { return max_contraction_; }
    float influence_radius() const noexcept { return radius_; }
    float influence_depth() const noexcept { return depth_; }
    glm::dvec3 bounds_min() const noexcept { return lo_; }
    glm::dvec3 bounds_max() const noexcept { return hi_; }
    /// +1 when the patch normal S_u x S_v points toward the skin, -1 otherwise
    /// (set by bind_skin from where the skin lies).
    double normal_sign() const noexcept { return normal_sign_; }
    void set_normal_sign(double s) noexcept { normal_sign_ = s < 0.0 ? -1.0 : 1.0; }

    /// Fibre length factor at activation a.
    double shortening(float activation) const noexcept { return 1.0 - double(activation) * double(max_contraction_); }

    /// Whether the muscle is a ring (contracts toward centre() along axis()).
    bool ring() const noexcept { return ring_; }
    glm::dvec3 centre() const noexcept { return centre_; }
    glm::dvec3 axis() const noexcept { return axis_; }

    /// Where material point (u, v) sits on the rest sheet at activation a
    /// (a ring's material stays at its parameters: the ring shrinks instead).
    glm::dvec2 contracted(double u, double v, float activation) const noexcept {
        if (ring_) return {u, v};
        const double s = shortening(activation);
        const double f = fibre_of(u, v), c = cross_of(u, v);
        const double a0 = arc(double(anchor_), c);
        return compose(inverse_arc(a0 + s * (arc(f, c) - a0), c), c);
    }
    /// Unit fibre direction of the rest sheet at (u, v) (zero where singular).
    glm::dvec3 fibre_direction(double u, double v) const noexcept {
        const glm::dvec3 d = fibers_ == muscle_axis::u ? patch_.derivative_u(u, v) : patch_.derivative_v(u, v);
        const double l = glm::length(d);
        return l > 0.0 && std::isfinite(l) ? d / l : glm::dvec3(0.0);
    }
    /// Arc length along the fibre through (u, v) from fibre parameter 0.
    double fibre_length_to(double u, double v) const noexcept { return arc(fibre_of(u, v), cross_of(u, v)); }

    /// Belly profile at rest: full thickness in the middle, tapering to zero
    /// over the outer fifth of each open direction.
    double rest_thickness(double u, double v) const noexcept {
        auto taper = [](double t, bool closed) {
            if (closed) return 1.0;
            return detail::tissue_smoothstep(0.0, 0.2, t) * detail::tissue_smoothstep(0.0, 0.2, 1.0 - t);
        };
        return double(thickness_) * taper(u, patch_.closed_u()) * taper(v, patch_.closed_v());
    }

    /// |S_u x S_v| of the rest sheet.
    double jacobian(double u, double v) const noexcept {
        return glm::length(glm::cross(patch_.derivative_u(u, v), patch_.derivative_v(u, v)));
    }

    /// Volume-preserving thickness of material point (u, v) at activation a.
    double thickness(double u, double v, float activation) const noexcept {
        if (ring_) return rest_thickness(u, v) / shortening(activation);
        return thickness_from(rest_thickness(u, v), jacobian(u, v), u, v, activation);
    }

    /// The deformed bone-side sheet at material point (u, v).
    glm::dvec3 sheet_point(double u, double v, float activation) const noexcept {
        if (ring_) return ring_map(patch_.point(u, v), shortening(activation));
        const glm::dvec2 c = contracted(u, v, activation);
        return patch_.point(c.x, c.y);
    }

    /// Where a bound skin vertex goes at activation a (a > 0).
    glm::dvec3 follow(const muscle_binding& b, float activation) const noexcept {
        const double s = shortening(activation);
        if (ring_) {
            // The rest frame moves with the sheet point (the shrink is radial,
            // the frame's tilt is not worth a rotation at these contractions).
            glm::dvec3 d[3];
            patch_.first_derivatives(d, b.u, b.v);
            glm::dvec3 t1, t2, n;
            double jc;
            frame_of(d[1], d[2], t1, t2, n, jc);
            return ring_map(d[0], s) + t1 * b.offset.x + t2 * b.offset.y + n * (b.offset.z + b.rest_thickness * (1.0 / s - 1.0));
        }
        const double cross = cross_of(b.u, b.v);
        const glm::dvec2 c = compose(inverse_arc(b.arc_anchor + s * (b.arc - b.arc_anchor), cross), cross);
        glm::dvec3 d[3];
        patch_.first_derivatives(d, c.x, c.y);
        glm::dvec3 t1, t2, n;
        double jc;
        frame_of(d[1], d[2], t1, t2, n, jc);
        const double speed = glm::length(fibers_ == muscle_axis::u ? d[1] : d[2]);
        const double h = bulged(b.rest_thickness, b.rest_jacobian, b.rest_speed, jc, speed, s);
        return d[0] + t1 * b.offset.x + t2 * b.offset.y + n * (b.offset.z + (h - b.rest_thickness));
    }

    /// Closest point on the rest sheet, seeded from the nearest grid sample.
    patch_closest closest_point(const glm::dvec3& x) const noexcept {
        std::size_t best = 0;
        double bd = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < seeds_.size(); ++k) {
            const glm::dvec3 e = seeds_[k] - x;
            const double dd = glm::dot(e, e);
            if (dd < bd) {
                bd = dd;
                best = k;
            }
        }
        const double u0 = grid_param(std::uint32_t(best % grid_)), v0 = grid_param(std::uint32_t(best / grid_));
        return patch_closest_point(patch_, x, u0, v0);
    }

    /// Bind the skin vertices within the influence of this muscle: their
    /// closest point, offset and falloff weight (vertices with a weight under
    /// 1e-3 are left out). Sets normal_sign() from the side the bound skin
    /// lies on. `out` is cleared first.
    status bind_skin(vector<muscle_binding>& out, const vec3_view& skin) {
        out.clear();
        normal_sign_ = 1.0;
        const double reach = double(radius_) + double(depth_);
        const glm::dvec3 lo = lo_ - glm::dvec3(reach), hi = hi_ + glm::dvec3(reach);
        double side = 0.0;
        for (std::size_t i = 0; i < skin.size(); ++i) {
            const glm::dvec3 x(skin[i]);
            if (x.x < lo.x || x.y < lo.y || x.z < lo.z || x.x > hi.x || x.y > hi.y || x.z > hi.z) continue;
            const patch_closest c = closest_point(x);
            glm::dvec3 d[6];
            patch_.derivatives(d, c.u, c.v);
            glm::dvec3 t1, t2, n;
            double j;
            if (!frame_of(d[1], d[2], t1, t2, n, j)) continue;
            const glm::dvec3 o = x - d[0];
            const double on = glm::dot(o, n);
            const double ot = glm::length(o - on * n);
            const double w = (1.0 - detail::tissue_smoothstep(0.0, double(radius_), ot)) *
                             (1.0 - detail::tissue_smoothstep(0.5 * double(depth_), double(depth_), std::fabs(on)));
            if (!(w >= 1e-3)) continue;
            side += on;
            muscle_binding b;
            b.vertex = static_cast<std::uint32_t>(i);
            b.weight = static_cast<float>(w);
            b.u = c.u;
            b.v = c.v;
            b.offset = glm::dvec3(glm::dot(o, t1), glm::dot(o, t2), on);  // normal sign applied below
            b.rest_jacobian = j;
            b.rest_speed = glm::length(fibers_ == muscle_axis::u ? d[1] : d[2]);
            b.arc = arc(fibre_of(c.u, c.v), cross_of(c.u, c.v));
            b.arc_anchor = arc(double(anchor_), cross_of(c.u, c.v));
            b.rest_thickness = rest_thickness(c.u, c.v);
            out.push_back(b);
        }
        normal_sign_ = side < 0.0 ? -1.0 : 1.0;
        if (normal_sign_ < 0.0)
            for (muscle_binding& b : out) b.offset = glm::dvec3(b.offset.x, -b.offset.y, -b.offset.z);
        return status::success();
    }

private:
    double grid_param(std::uint32_t i) const noexcept { return double(i) / double(grid_ - 1); }
    // A ring's contraction: x moved toward the axis by the factor s, at its height along it.
    glm::dvec3 ring_map(const glm::dvec3& x, double s) const noexcept {
        const glm::dvec3 r = x - centre_;
        const glm::dvec3 along = axis_ * glm::dot(axis_, r);
        return centre_ + along + s * (r - along);
    }

    static constexpr std::uint32_t arc_fibre = 129, arc_cross = 33;

    double fibre_of(double u, double v) const noexcept { return fibers_ == muscle_axis::u ? u : v; }
    double cross_of(double u, double v) const noexcept { return fibers_ == muscle_axis::u ? v : u; }
    glm::dvec2 compose(double f, double c) const noexcept {
        return fibers_ == muscle_axis::u ? glm::dvec2(f, c) : glm::dvec2(c, f);
    }
    bool cross_closed() const noexcept { return fibers_ == muscle_axis::u ? patch_.closed_v() : patch_.closed_u(); }
    double speed_at(double f, double c) const noexcept {
        const glm::dvec2 uv = compose(f, c);
        return glm::length(fibers_ == muscle_axis::u ? patch_.derivative_u(uv.x, uv.y) : patch_.derivative_v(uv.x, uv.y));
    }
    // Row of the arc table for cross parameter c: index and blend.
    void arc_row(double c, std::size_t& j, double& b) const noexcept {
        c = cross_closed() ? detail::wrap01(c) : detail::clamp01(c);
        const double x = c * double(arc_cross - 1);
        double k = std::floor(x);
        if (k > double(arc_cross - 2)) k = double(arc_cross - 2);
        if (k < 0.0) k = 0.0;
        j = static_cast<std::size_t>(k);
        b = x - k;
    }
    double arc_value(std::size_t j, double b, std::size_t i) const noexcept {
        const double a0 = arc_[j * arc_fibre + i], a1 = arc_[(j + 1) * arc_fibre + i];
        return a0 + b * (a1 - a0);
    }
    double arc(double f, double c) const noexcept {
        std::size_t j;
        double b;
        arc_row(c, j, b);
        f = detail::clamp01(f);
        const double y = f * double(arc_fibre - 1);
        double k = std::floor(y);
        if (k > double(arc_fibre - 2)) k = double(arc_fibre - 2);
        const std::size_t i = static_cast<std::size_t>(k);
        const double a = y - k;
        const double v0 = arc_value(j, b, i), v1 = arc_value(j, b, i + 1);
        return v0 + a * (v1 - v0);
    }
    double inverse_arc(double target, double c) const noexcept {
        std::size_t j;
        double b;
        arc_row(c, j, b);
        const double total = arc_value(j, b, arc_fibre - 1);
        if (!(target > 0.0)) return 0.0;
        if (!(target < total)) return 1.0;
        // Arc length is close to linear in the parameter: start from the
        // proportional guess and walk (a step or two), binary search if far.
        double g = target / total * double(arc_fibre - 1);
        std::size_t lo = static_cast<std::size_t>(g < double(arc_fibre - 2) ? g : double(arc_fibre - 2));
        for (int walk = 0; walk < 4; ++walk) {
            if (arc_value(j, b, lo) > target && lo > 0) --lo;
            else if (arc_value(j, b, lo + 1) <= target && lo + 2 < arc_fibre) ++lo;
            else break;
        }
        std::size_t hi = lo + 1;
        if (!(arc_value(j, b, lo) <= target && target < arc_value(j, b, hi))) {
            lo = 0;
            hi = arc_fibre - 1;
            while (hi - lo > 1) {
                const std::size_t mid = (lo + hi) / 2;
                if (arc_value(j, b, mid) <= target) lo = mid;
                else hi = mid;
            }
        }
        const double v0 = arc_value(j, b, lo), v1 = arc_value(j, b, hi);
        const double a = v1 > v0 ? (target - v0) / (v1 - v0) : 0.0;
        return (double(lo) + a) / double(arc_fibre - 1);
    }
    // Volume-preserving thickness from the rest and contracted Jacobians and fibre speeds.
    static double bulged(double h0, double j_rest, double speed_rest, double j_now, double speed_now, double s) noexcept {
        const double cu = speed_now > 0.0 ? s * speed_rest / speed_now : s;
        const double cap = 4.0 * h0 / s;  // where the sheet nearly collapses the bulge saturates
        if (j_now > 0.0 && j_rest > 0.0 && cu > 0.0) {
            const double h = h0 * j_rest / (cu * j_now);
            return h < cap ? h : cap;
        }
        return h0 / s;
    }
    double thickness_from(double h0, double j_rest, double u, double v, float activation) const noexcept {
        const glm::dvec2 c = contracted(u, v, activation);
        return bulged(h0, j_rest, speed_at(fibre_of(u, v), cross_of(u, v)), jacobian(c.x, c.y),
                      speed_at(fibre_of(c.x, c.y), cross_of(c.x, c.y)), shortening(activation));
    }

    // Orthonormal frame (tangent along u, second tangent, normal toward the
    // skin) and |S_u x S_v|; false where the sheet is singular.
    bool frame_of(const glm::dvec3& su, const glm::dvec3& sv, glm::dvec3& t1, glm::dvec3& t2, glm::dvec3& n,
                  double& j) const noexcept {
        const glm::dvec3 c = glm::cross(su, sv);
        j = glm::length(c);
        const double lu = glm::length(su);
        if (!(j > 0.0) || !(lu > 0.0)) {
            t1 = glm::dvec3(1, 0, 0);
            t2 = glm::dvec3(0, 1, 0);
            n = glm::dvec3(0, 0, 1);
            j = 0.0;
            return false;
        }
        t1 = su / lu;
        n = c * (normal_sign_ / j);
        t2 = glm::cross(n, t1);
        return true;
    }

    bspline_patch<glm::dvec3> patch_;
    vector<glm::dvec3> seeds_;
    vector<double> arc_;  // arc_cross rows of arc_fibre cumulative fibre lengths
    std::uint32_t grid_ = 9;
    muscle_axis fibers_ = muscle_axis::u;
    float anchor_ = 0.0f, max_contraction_ = 0.3f, thickness_ = 0.004f, radius_ = 0.01f, depth_ = 0.02f;
    glm::dvec3 lo_{0.0}, hi_{0.0};
    double area_ = 0.0;
    double normal_sign_ = 1.0;
    bool ring_ = false;
    glm::dvec3 centre_{0.0}, axis_{0.0, 0.0, 1.0};
};

PELT_NAMESPACE_END

#endif  // PELT_TISSUE_MUSCLE_HPP
