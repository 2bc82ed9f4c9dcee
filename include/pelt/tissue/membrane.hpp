// pelt/tissue/membrane.hpp - the skin as an elastic membrane: triangle-edge
// springs with bending springs, tied to the flesh below and to the muscles by
// soft anchor springs, some vertices fixed (boundary, bone).
//
// Technique: the biaxial elastic skin of Wu, Kalra, Moccozet,
// Magnenat-Thalmann, "Simulating wrinkles and skin aging", The Visual
// Computer 1999 (their Table 1: area density 5 kg/m^2, thickness 3 mm, Young
// modulus 10 MPa up to 40% strain and 100 MPa above, fat-tissue connection
// 8000 N/m^2), discretized as a spring network: an edge e gets
//   k_e = E t (sum of the areas of its triangles) / |e|^2,
// which reproduces the plane-stress membrane exactly on an equilateral mesh
// (a triangular spring lattice has Poisson ratio 1/3, the paper's value);
// the stiffer phase above the strain threshold is a second spring that only
// pulls once the edge is longer than (1 + threshold) |e|. Springs between the
// two vertices opposite each interior edge resist bending.
// Under the skin, every vertex has an anchor spring to its target (its rest
// place, moved by the muscles it is bound to); where it is bound to a
// muscle, a stiffer spring along its rest normal keeps it on the muscle's
// surface, which also stops the spring membrane from buckling at the scale
// of the mesh where the muscles compress it (that buckling is what the
// wrinkle textures draw, below the mesh scale). Unbound skin only has the
// soft connective anchor and slides freely over the flesh. Over a muscle
// the skin follows it, smoothed over about sqrt(E t / attachment) (1.7 mm
// at the defaults); the paper's 8000 N/m^2 connection barely holds unbound
// skin, so deformation spreads far from the muscles, and Gauss-Seidel
// settles those long, weakly anchored stretches over several frames (each
// step starts from the last one).
//
// Time stepping: one implicit (backward) Euler step per frame, solved as
// projective dynamics (Bouaziz et al., "Projective Dynamics", SIGGRAPH 2014)
// with nonlinear Gauss-Seidel: each vertex in turn projects its springs onto
// their rest lengths and moves to the exact minimizer of the resulting
// quadratic. Every such move lowers (never raises) the step's objective
//   sum_i m_i/(2 dt^2) |x_i - y_i|^2 + springs + anchors,
// as long as no spring crosses the strain threshold during the sweep.
// Vertices are swept color by color (a greedy coloring: no two neighbours
// share a color), so the sweep is the same sequential or through the job
// system; the number of sweeps per step is fixed, so a step is deterministic
// and costs the same every frame. dt = 0 gives a quasi-static solve.
//
// Settled vertices are skipped, exactly: a vertex's move is a function of
// its position, its spring neighbours' positions, its anchor target and (dt >
// 0) its inertia target, so when none of them changed since its last move and
// that move left it where it was, bit for bit, relaxing it again cannot move
// it. The sweep skips such vertices (one stamp per vertex: when it last
// changed, when it was last relaxed); the positions are the same bits as
// with every vertex relaxed (membrane_params::skip_settled off), at a
// fraction of the cost when a load moves part of the skin (the built-in
// creature's action units move 2-25% of it per sweep).
//
// Influence zones: solve_only(mask) restricts the sweeps to the masked
// vertices (the rest keep their positions, like fixed vertices, with no
// velocity), in the same color order, so the zone's result is the full
// solve's with the skin beyond the zone held where it is.
//
// Complexity: build O(T log T) (edge sort) and O(V * degree) coloring;
// a sweep is O(springs) of the solved vertices that are not settled, plus a
// stamp read per spring of the settled ones. Allocates at build only;
// step() and solve_only() allocate nothing.
#ifndef PELT_TISSUE_MEMBRANE_HPP
#define PELT_TISSUE_MEMBRANE_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/status.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>

PELT_NAMESPACE_BEGIN

struct membrane_params {
    float young_modulus = 10.0e6f;       ///< Pa, for strains up to strain_threshold
    float young_modulus_high = 100.0e6f; ///< Pa, above it (>= young_modulus)
    float strain_threshold = 0.4f;       ///< where the stiff phase starts (> 0)
    float thickness = 0.003f;            ///< m
    float density = 5.0f;                ///< kg per m^2 of skin
    float bending = 0.02f;               ///< bending spring stiffness relative to the edge it crosses (>= 0)
    float connective = 8000.0f;          ///< N/m per m^2: every vertex tied to its rest place (fat tissue)
    float attachment = 1.0e10f;          ///< N/m per m^2 at full binding weight: skin tied to its muscles
    float normal_support = 1.0e11f;      ///< N/m per m^2 at full binding weight, along the rest normal only
    float damping = 0.1f;                ///< fraction of velocity lost per step, in [0, 1]
    float meters_per_unit = 1.0f;        ///< size of one model unit (the anatomy's unit_scale)
    std::uint32_t iterations = 12;       ///< Gauss-Seidel sweeps per step, 1..1000
    bool skip_settled = true;            ///< skip vertices a relaxation cannot move (same bits either way)
};

inline status check_membrane_params(const membrane_params& p) noexcept {
    const float v[] = {p.young_modulus, p.young_modulus_high, p.strain_threshold, p.thickness,
                       p.density,       p.bending,            p.connective,       p.attachment,
                       p.normal_support, p.damping,           p.meters_per_unit};
    for (float x : v)
        if (!std::isfinite(x) || x < 0.0f)
            return status::error(errc::invalid_argument, "membrane parameters must be finite and >= 0 (got %g)",
                                 double(x));
    if (!(p.young_modulus > 0.0f) || !(p.thickness > 0.0f) || !(p.meters_per_unit > 0.0f) ||
        !(p.strain_threshold > 0.0f))
        return status::error(errc::invalid_argument,
                             "membrane Young modulus %g, thickness %g, strain threshold %g and meters per unit %g "
                             "must be > 0",
                             double(p.young_modulus), double(p.thickness), double(p.strain_threshold),
                             double(p.meters_per_unit));
    // Upper bounds keep every stiffness, mass and force far inside float range.
    if (p.young_modulus < 1.0f || p.young_modulus_high > 1e12f || p.thickness > 1.0f || p.density > 1e6f ||
        p.bending > 1e3f || p.connective > 1e15f || p.attachment > 1e15f || p.normal_support > 1e15f ||
        p.strain_threshold > 10.0f || p.meters_per_unit > 1e3f)
        return status::error(errc::invalid_argument,
                             "membrane parameters out of range: Young moduli in [1, 1e12] Pa, thickness <= 1 m, "
                             "density <= 1e6, bending <= 1e3, connective/attachment/normal support <= 1e15, strain "
                             "threshold <= 10, meters per unit <= 1e3");
    if (p.young_modulus_high < p.young_modulus)
        return status::error(errc::invalid_argument, "membrane high-strain modulus %g is below the modulus %g",
                             double(p.young_modulus_high), double(p.young_modulus));
    if (p.damping > 1.0f)
        return status::error(errc::invalid_argument, "membrane damping %g must be in [0, 1]", double(p.damping));
    if (p.iterations < 1 || p.iterations > 1000)
        return status::error(errc::invalid_argument, "membrane iterations %u must be in [1, 1000]", p.iterations);
    return status::success();
}

/// What build() found.
struct membrane_report {
    std::size_t vertices = 0, fixed = 0;
    std::size_t edge_springs = 0, bending_springs = 0;
    std::size_t skipped_springs = 0;  ///< zero-length or zero-stiffness pairs left out
    std::size_t colors = 0;
};

namespace detail {
struct membrane_spring {  // one endpoint's view of a spring
    std::uint32_t other;
    float rest;           // rest length (model units)
    float k;              // N/m
    float k_high;         // extra stiffness beyond (1 + threshold) * rest
};
struct membrane_edge_key {
    std::uint32_t lo, hi, opposite, triangle;
    bool operator<(const membrane_edge_key& o) const noexcept {
        if (lo != o.lo) return lo < o.lo;
        if (hi != o.hi) return hi < o.hi;
        return triangle < o.triangle;
    }
};
inline float membrane_length(const glm::vec3& d) noexcept { return std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z); }
inline bool membrane_same_bits(const glm::vec3& a, const glm::vec3& b) noexcept {
    return std::memcmp(&a, &b, sizeof(glm::vec3)) == 0;
}
}  // namespace detail

class skin_membrane {
public:
    explicit skin_membrane(const context& ctx = default_context())
        : ctx_(ctx), rest_(ctx.allocator_for<glm::vec3>()), x_(ctx.allocator_for<glm::vec3>()),
          x_start_(ctx.allocator_for<glm::vec3>()), vel_(ctx.allocator_for<glm::vec3>()),
          target_(ctx.allocator_for<glm::vec3>()), k_anchor_(ctx.allocator_for<float>()),
          attach_fraction_(ctx.allocator_for<float>()), area_(ctx.allocator_for<float>()),
          normal_(ctx.allocator_for<glm::vec3>()), k_normal_(ctx.allocator_for<float>()),
          fixed_(ctx.allocator_for<std::uint8_t>()), spring_start_(ctx.allocator_for<std::uint32_t>()),
          springs_(ctx.allocator_for<detail::membrane_spring>()), order_(ctx.allocator_for<std::uint32_t>()),
          color_start_(ctx.allocator_for<std::uint32_t>()), zone_order_(ctx.allocator_for<std::uint32_t>()),
          zone_color_start_(ctx.allocator_for<std::uint32_t>()), changed_(ctx.allocator_for<std::uint64_t>()),
          relaxed_(ctx.allocator_for<std::uint64_t>()) {}

    /// The membrane of a rest skin mesh. `fixed` (optional, one byte per
    /// vertex, non-zero: fixed) marks bone-attached vertices; with
    /// `fix_boundary` every vertex on a boundary edge is fixed too.
    static result<skin_membrane> build(const mesh_view& rest, const std::uint8_t* fixed, bool fix_boundary,
                                       const membrane_params& params = {}, const context& ctx = default_context());

    /// Muscle binding strength per vertex, w in [0, 1] (0: tied only to the
    /// flesh below); sets the anchor springs. Allocation-free.
    status set_attachment_weights(const float* weights, std::size_t count) noexcept {
        if (count != rest_.size() || (count > 0 && weights == nullptr))
            return status::error(errc::invalid_argument, "%zu attachment weights for a membrane of %zu vertices",
                                 count, rest_.size());
        for (std::size_t i = 0; i < count; ++i)
            if (!(weights[i] >= 0.0f && weights[i] <= 1.0f))
                return status::error(errc::invalid_argument, "attachment weight %g of vertex %zu must be in [0, 1]",
                                     double(weights[i]), i);
        const double m2 = double(params_.meters_per_unit) * double(params_.meters_per_unit);
        for (std::size_t i = 0; i < count; ++i) {
            const double a = double(area_[i]) * m2;
            const double kc = double(params_.connective) * a, km = double(params_.attachment) * a * double(weights[i]);
            k_anchor_[i] = static_cast<float>(kc + km);
            k_normal_[i] = static_cast<float>(double(params_.normal_support) * a * double(weights[i]));
            attach_fraction_[i] = kc + km > 0.0 ? static_cast<float>(km / (kc + km)) : 0.0f;
        }
        all_changed_ = ++clock_;
        return status::success();
    }

    /// Where the muscles pull vertex i (displacement from rest; unchecked).
    /// The anchor target is rest + attachment share * displacement.
    void set_muscle_displacement(std::size_t i, const glm::vec3& d) noexcept {
        const glm::vec3 t = rest_[i] + attach_fraction_[i] * d;
        if (!detail::membrane_same_bits(t, target_[i])) {
            target_[i] = t;
            changed_[i] = ++clock_;
        }
    }
    /// Every anchor back at rest.
    void clear_muscle_displacements() noexcept {
        std::copy(rest_.begin(), rest_.end(), target_.begin());
        all_changed_ = ++clock_;
    }

    /// One frame: an implicit Euler step of dt seconds (0: quasi-static),
    /// params().iterations sweeps. Allocation-free.
    status step(float dt) noexcept {
        if (!std::isfinite(dt) || dt < 0.0f || dt > 10.0f || (dt > 0.0f && dt < 1e-6f))
            return status::error(errc::invalid_argument,
                                 "membrane time step %g s must be 0 (quasi-static) or in [1e-6, 10]", double(dt));
        begin_step(dt);
        for (std::uint32_t k = 0; k < params_.iterations; ++k) sweep();
        end_step();
        return status::success();
    }

    /// The pieces of step(), for callers that watch each sweep (tests, tools).
    void begin_step(float dt) noexcept {
        const bool inertia_before = inertia_scale_ > 0.0f;
        dt_ = dt;
        const double m2 = double(params_.meters_per_unit) * double(params_.meters_per_unit);
        inertia_scale_ = dt > 0.0f ? static_cast<float>(double(params_.density) * m2 / (double(dt) * double(dt))) : 0.0f;
        // A dynamic step moves every inertia target (x_start + dt v); a quasi-static one has none.
        if (inertia_before || inertia_scale_ > 0.0f) all_changed_ = ++clock_;
        if (zoned_) {
            for (std::size_t k = 0; k < zone_size_; ++k) x_start_[zone_order_[k]] = x_[zone_order_[k]];
        } else {
            std::copy(x_.begin(), x_.end(), x_start_.begin());
        }
    }
    void sweep() noexcept {
        const vector<std::uint32_t>& order = zoned_ ? zone_order_ : order_;
        const vector<std::uint32_t>& start = zoned_ ? zone_color_start_ : color_start_;
        for (std::size_t c = 0; c + 1 < start.size(); ++c) {
            const std::uint32_t* list = order.data() + start[c];
            const std::size_t n = start[c + 1] - start[c];
            // One stamp per color: neighbours never share a color, so a vertex
            // reads only stamps no other vertex of this color writes.
            const std::uint64_t pass = ++clock_;
            if (params_.skip_settled) {
                parallel_for(ctx_, n, 1024, [this, list, pass](std::size_t b, std::size_t e) {
                    for (std::size_t k = b; k < e; ++k) relax_unless_settled(list[k], pass);
                });
            } else {
                parallel_for(ctx_, n, 1024, [this, list](std::size_t b, std::size_t e) {
                    for (std::size_t k = b; k < e; ++k) relax(list[k]);
                });
            }
        }
    }
    void end_step() noexcept {
        if (dt_ > 0.0f) {
            const float keep = (1.0f - params_.damping) / dt_;
            if (zoned_) {
                for (std::size_t k = 0; k < zone_size_; ++k) {
                    const std::uint32_t i = zone_order_[k];
                    vel_[i] = (x_[i] - x_start_[i]) * keep;
                }
            } else {
                for (std::size_t i = 0; i < x_.size(); ++i) vel_[i] = (x_[i] - x_start_[i]) * keep;
            }
        }
    }

    /// Influence zones: from now on the sweeps move only the free vertices
    /// with a non-zero mask byte (one per vertex); the others stay where they
    /// are and lose their velocity. Null: the whole membrane again.
    /// Allocation-free, O(V).
    void solve_only(const std::uint8_t* mask) noexcept {
        if (!mask) {
            zoned_ = false;
            return;
        }
        if (color_start_.empty()) return;
        zoned_ = true;
        const std::uint64_t now = ++clock_;
        std::uint32_t k = 0;
        for (std::size_t c = 0; c + 1 < color_start_.size(); ++c) {
            zone_color_start_[c] = k;
            for (std::uint32_t j = color_start_[c]; j < color_start_[c + 1]; ++j) {
                const std::uint32_t i = order_[j];
                if (mask[i]) {
                    zone_order_[k++] = i;
                } else {
                    vel_[i] = glm::vec3(0.0f);
                    x_start_[i] = x_[i];
                    if (inertia_scale_ > 0.0f) changed_[i] = now;  // its inertia target moved
                }
            }
        }
        zone_color_start_[color_start_.size() - 1] = k;
        zone_size_ = k;
    }
    bool zoned() const noexcept { return zoned_; }
    /// How many vertices a step moves (every free vertex without zones).
    std::size_t solved_count() const noexcept { return zoned_ ? zone_size_ : order_.size(); }
    /// Vertex i back at rest (position, step start, anchor target, velocity).
    void put_at_rest(std::size_t i) noexcept {
        x_[i] = x_start_[i] = target_[i] = rest_[i];
        vel_[i] = glm::vec3(0.0f);
        changed_[i] = ++clock_;
    }
    /// The springs of vertex i (edges and bending): other endpoints and rest lengths.
    std::uint32_t neighbour_count(std::size_t i) const noexcept { return spring_start_[i + 1] - spring_start_[i]; }
    std::uint32_t neighbour(std::size_t i, std::uint32_t k) const noexcept { return springs_[spring_start_[i] + k].other; }
    float neighbour_rest_length(std::size_t i, std::uint32_t k) const noexcept {
        return springs_[spring_start_[i] + k].rest;
    }

    /// The objective the current step minimizes (J), at the current positions.
    double energy() const noexcept {
        double e = 0.0;
        const double th = 1.0 + double(params_.strain_threshold);
        for (std::size_t i = 0; i < x_.size(); ++i) {
            for (std::uint32_t s = spring_start_[i]; s < spring_start_[i + 1]; ++s) {
                const detail::membrane_spring& sp = springs_[s];
                if (sp.other < i) continue;  // each spring once
                // The length as relax() sees it (float), so a mesh at rest has zero energy.
                const double l = double(detail::membrane_length(x_[i] - x_[sp.other])) * double(params_.meters_per_unit);
                const double r = double(sp.rest) * double(params_.meters_per_unit);
                e += 0.5 * double(sp.k) * (l - r) * (l - r);
                if (l > th * r) e += 0.5 * double(sp.k_high) * (l - th * r) * (l - th * r);
            }
            const double mpu2 = double(params_.meters_per_unit) * double(params_.meters_per_unit);
            const glm::dvec3 a = glm::dvec3(x_[i]) - glm::dvec3(target_[i]);
            const double an = glm::dot(a, glm::dvec3(normal_[i]));
            e += 0.5 * (double(k_anchor_[i]) * glm::dot(a, a) + double(k_normal_[i]) * an * an) * mpu2;
            if (inertia_scale_ > 0.0f) {
                const glm::dvec3 y = glm::dvec3(x_start_[i]) + double(dt_) * glm::dvec3(vel_[i]);
                const glm::dvec3 q = glm::dvec3(x_[i]) - y;
                e += 0.5 * double(inertia_scale_) * double(area_[i]) * glm::dot(q, q) * mpu2;
            }
        }
        return e;
    }

    /// Contact with a rigid sphere (an eyeball): the listed vertices that are
    /// inside it after a step are put back on its surface (radius r around c).
    void keep_outside_sphere(const glm::vec3& c, float r, const std::uint32_t* vertices, std::size_t count) noexcept {
        const std::uint64_t now = ++clock_;
        for (std::size_t k = 0; k < count; ++k) {
            const std::uint32_t i = vertices[k];
            if (i >= x_.size() || fixed_[i]) continue;
            const glm::vec3 d = x_[i] - c;
            const float l = detail::membrane_length(d);
            if (l < r && l > 0.0f) {
                x_[i] = c + d * (r / l);
                changed_[i] = now;
            }
        }
    }

    /// Back to rest, at rest.
    void reset() noexcept {
        std::copy(rest_.begin(), rest_.end(), x_.begin());
        std::copy(rest_.begin(), rest_.end(), x_start_.begin());
        std::copy(rest_.begin(), rest_.end(), target_.begin());
        std::fill(vel_.begin(), vel_.end(), glm::vec3(0.0f));
        all_changed_ = ++clock_;
    }

    const vector<glm::vec3>& positions() const noexcept { return x_; }
    vec3_view positions_view() const noexcept { return *vec3_view::make(x_.data(), x_.size()); }
    const vector<glm::vec3>& rest_positions() const noexcept { return rest_; }
    const vector<glm::vec3>& targets() const noexcept { return target_; }
    bool fixed(std::size_t i) const noexcept { return fixed_[i] != 0; }
    /// Vertex area (one third of its triangles', model units^2).
    float vertex_area(std::size_t i) const noexcept { return area_[i]; }
    std::size_t vertex_count() const noexcept { return rest_.size(); }
    const membrane_report& report() const noexcept { return report_; }
    const membrane_params& params() const noexcept { return params_; }

private:
    // Exact minimizer for vertex i of the step objective with its springs
    // projected at the current positions, written as a correction so that a
    // vertex already at equilibrium with everything at rest does not move by
    // a single bit.
    void relax(std::uint32_t i) noexcept {
        const glm::vec3 xi = x_[i];
        glm::vec3 acc(0.0f);
        float k_sum = 0.0f;
        const float th = 1.0f + params_.strain_threshold;
        for (std::uint32_t s = spring_start_[i]; s < spring_start_[i + 1]; ++s) {
            const detail::membrane_spring& sp = springs_[s];
            const glm::vec3 d = xi - x_[sp.other];
            const float l = detail::membrane_length(d);
            if (l > 0.0f) {
                acc += d * (sp.k * (sp.rest - l) / l);
                const float lim = th * sp.rest;
                if (l > lim) {
                    acc += d * (sp.k_high * (lim - l) / l);
                    k_sum += sp.k_high;
                }
            } else {
                const glm::vec3 r = rest_[i] - rest_[sp.other];
                acc += r * sp.k;  // any direction is a projection; the rest one is stable
            }
            k_sum += sp.k;
        }
        const float ka = k_anchor_[i];
        const glm::vec3 to_target = target_[i] - xi;
        acc += to_target * ka;
        k_sum += ka;
        if (inertia_scale_ > 0.0f) {
            const float m = inertia_scale_ * area_[i];
            acc += (x_start_[i] + dt_ * vel_[i] - xi) * m;
            k_sum += m;
        }
        // Normal support: the system matrix is k_sum I + kn n n^T; its
        // inverse is (I - kn / (k_sum + kn) n n^T) / k_sum.
        const float kn = k_normal_[i];
        const glm::vec3 n = normal_[i];
        acc += n * (kn * glm::dot(n, to_target));
        if (k_sum > 0.0f) x_[i] = xi + (acc - n * (kn / (k_sum + kn) * glm::dot(n, acc))) / k_sum;
    }

    // relax(i) unless nothing it reads changed since its last relaxation and
    // that one left x_i as it was (then it would give the same bits again).
    void relax_unless_settled(std::uint32_t i, std::uint64_t pass) noexcept {
        const std::uint64_t last = relaxed_[i];
        bool stale = all_changed_ > last || changed_[i] >= last;  // equal: its own last relaxation moved it
        for (std::uint32_t s = spring_start_[i]; !stale && s < spring_start_[i + 1]; ++s)
            stale = changed_[springs_[s].other] > last;
        if (!stale) return;
        relaxed_[i] = pass;
        const glm::vec3 before = x_[i];
        relax(i);
        if (!detail::membrane_same_bits(x_[i], before)) changed_[i] = pass;
    }

    context ctx_;
    membrane_params params_;
    membrane_report report_;
    float dt_ = 0.0f, inertia_scale_ = 0.0f;
    vector<glm::vec3> rest_, x_, x_start_, vel_, target_;
    vector<float> k_anchor_, attach_fraction_, area_;
    vector<glm::vec3> normal_;
    vector<float> k_normal_;
    vector<std::uint8_t> fixed_;
    vector<std::uint32_t> spring_start_;
    vector<detail::membrane_spring> springs_;
    vector<std::uint32_t> order_, color_start_;
    bool zoned_ = false;
    std::size_t zone_size_ = 0;
    vector<std::uint32_t> zone_order_, zone_color_start_;  // order_ / color_start_ restricted to the zone
    // Settled-vertex stamps (a clock that only grows: one tick per color pass and per outside change).
    vector<std::uint64_t> changed_;  // per vertex: when x_i or its anchor target last changed
    vector<std::uint64_t> relaxed_;  // per vertex: the color pass of its last relaxation
    std::uint64_t clock_ = 1, all_changed_ = 1;  // all_changed_: when every vertex's inputs last changed
};

inline result<skin_membrane> skin_membrane::build(const mesh_view& rest, const std::uint8_t* fixed, bool fix_boundary,
                                                  const membrane_params& params, const context& ctx) {
    {
        status s = validate(rest);
        if (!s.ok()) return s.prepend("skin membrane: ");
    }
    PELT_TRY(check_membrane_params(params));
    const std::size_t n = rest.vertex_count(), tc = rest.triangle_count();
    if (n >= (std::size_t(1) << 31) || tc >= (std::size_t(1) << 29))
        return status::error(errc::out_of_memory, "skin membrane: %zu vertices / %zu triangles is too large", n, tc);
    skin_membrane m(ctx);
    m.params_ = params;
    m.rest_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        m.rest_[i] = rest.positions[i];
        const glm::vec3& p = m.rest_[i];
        const float reach = 1e4f / params.meters_per_unit;  // 10 km
        if (std::fabs(p.x) > 1e6f || std::fabs(p.y) > 1e6f || std::fabs(p.z) > 1e6f || std::fabs(p.x) > reach ||
            std::fabs(p.y) > reach || std::fabs(p.z) > reach)
            return status::error(errc::invalid_mesh,
                                 "skin membrane: vertex %zu (%g, %g, %g) is beyond 1e6 units (or 10 km) from the "
                                 "origin: rescale the mesh (and set meters_per_unit)",
                                 i, double(p.x), double(p.y), double(p.z));
    }
    m.area_.assign(n, 0.0f);
    m.fixed_.assign(n, std::uint8_t(0));
    if (fixed)
        for (std::size_t i = 0; i < n; ++i) m.fixed_[i] = fixed[i] ? 1 : 0;

    // Triangle areas and the three edges of every triangle, sorted.
    vector<double> tri_area = ctx.make_vector<double>(tc, 0.0);
    vector<glm::dvec3> normal_sum = ctx.make_vector<glm::dvec3>(n, glm::dvec3(0.0));
    vector<detail::membrane_edge_key> keys = ctx.make_vector<detail::membrane_edge_key>();
    keys.reserve(3 * tc);
    std::size_t degenerate = 0;
    for (std::size_t t = 0; t < tc; ++t) {
        const glm::uvec3 f = rest.triangle(t);
        const glm::dvec3 a(m.rest_[f.x]), b(m.rest_[f.y]), c(m.rest_[f.z]);
        const double ar = 0.5 * glm::length(glm::cross(b - a, c - a));
        tri_area[t] = std::isfinite(ar) ? ar : 0.0;
        if (!(tri_area[t] > 0.0)) ++degenerate;
        for (std::uint32_t k : {f.x, f.y, f.z}) m.area_[k] += static_cast<float>(tri_area[t] / 3.0);
        const glm::dvec3 an = glm::cross(b - a, c - a);  // area-weighted normal
        for (std::uint32_t k : {f.x, f.y, f.z}) normal_sum[k] += an;
        const std::uint32_t v[3] = {f.x, f.y, f.z};
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t p = v[e], q = v[(e + 1) % 3], o = v[(e + 2) % 3];
            if (p == q) continue;
            keys.push_back({std::min(p, q), std::max(p, q), o, static_cast<std::uint32_t>(t)});
        }
    }
    if (degenerate == tc)
        return status::error(errc::degenerate_input, "skin membrane: all %zu triangles have zero area", tc);
    std::sort(keys.begin(), keys.end());

    struct pair_spring {
        std::uint32_t a, b;
        float rest, k, k_high;
    };
    vector<pair_spring> pairs = ctx.make_vector<pair_spring>();
    pairs.reserve(keys.size() + keys.size() / 2);
    const double et = double(params.young_modulus) * double(params.thickness);
    const double high = (double(params.young_modulus_high) - double(params.young_modulus)) / double(params.young_modulus);
    const double mpu = double(params.meters_per_unit);
    for (std::size_t i = 0; i < keys.size();) {
        std::size_t j = i;
        double area = 0.0;
        while (j < keys.size() && keys[j].lo == keys[i].lo && keys[j].hi == keys[i].hi) area += tri_area[keys[j++].triangle];
        const std::size_t uses = j - i;
        const std::uint32_t a = keys[i].lo, b = keys[i].hi;
        if (uses == 1 && fix_boundary) m.fixed_[a] = m.fixed_[b] = 1;
        const float len = detail::membrane_length(m.rest_[a] - m.rest_[b]);
        const double lm = double(len) * mpu;
        const double k = lm > 0.0 ? et * area * mpu * mpu / (lm * lm) : 0.0;
        if (len > 0.0f && k > 0.0 && std::isfinite(k)) {
            pairs.push_back({a, b, len, static_cast<float>(k), static_cast<float>(k * high)});
            ++m.report_.edge_springs;
            if (uses == 2 && params.bending > 0.0f) {
                const std::uint32_t c = keys[i].opposite, d = keys[i + 1].opposite;
                const float lb = detail::membrane_length(m.rest_[c] - m.rest_[d]);
                if (c != d && lb > 0.0f) {
                    const double kb = double(params.bending) * k;
                    pairs.push_back({std::min(c, d), std::max(c, d), lb, static_cast<float>(kb), 0.0f});
                    ++m.report_.bending_springs;
                } else {
                    ++m.report_.skipped_springs;
                }
            }
        } else {
            ++m.report_.skipped_springs;
        }
        i = j;
    }

    // CSR: both endpoints see every spring (pairs in sorted-key order, so
    // the per-vertex order is deterministic).
    m.spring_start_.assign(n + 1, 0u);
    for (const pair_spring& p : pairs) {
        ++m.spring_start_[p.a + 1];
        ++m.spring_start_[p.b + 1];
    }
    for (std::size_t i = 0; i < n; ++i) m.spring_start_[i + 1] += m.spring_start_[i];
    m.springs_.resize(m.spring_start_[n]);
    {
        vector<std::uint32_t> fill(m.spring_start_.begin(), m.spring_start_.end() - 1, ctx.allocator_for<std::uint32_t>());
        for (const pair_spring& p : pairs) {
            m.springs_[fill[p.a]++] = {p.b, p.rest, p.k, p.k_high};
            m.springs_[fill[p.b]++] = {p.a, p.rest, p.k, p.k_high};
        }
    }

    // Greedy coloring of the free vertices.
    vector<std::uint32_t> color = ctx.make_vector<std::uint32_t>(n, 0xFFFFFFFFu);
    std::uint32_t max_degree = 0;
    for (std::size_t i = 0; i < n; ++i) max_degree = std::max(max_degree, m.spring_start_[i + 1] - m.spring_start_[i]);
    vector<std::uint32_t> seen = ctx.make_vector<std::uint32_t>(std::size_t(max_degree) + 2, 0xFFFFFFFFu);
    std::uint32_t colors = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (m.fixed_[i]) {
            ++m.report_.fixed;
            continue;
        }
        for (std::uint32_t s = m.spring_start_[i]; s < m.spring_start_[i + 1]; ++s) {
            const std::uint32_t c = color[m.springs_[s].other];
            if (c != 0xFFFFFFFFu) seen[c] = static_cast<std::uint32_t>(i);
        }
        std::uint32_t c = 0;
        while (seen[c] == static_cast<std::uint32_t>(i)) ++c;
        color[i] = c;
        colors = std::max(colors, c + 1);
    }
    m.color_start_.assign(std::size_t(colors) + 1, 0u);
    for (std::size_t i = 0; i < n; ++i)
        if (color[i] != 0xFFFFFFFFu) ++m.color_start_[color[i] + 1];
    for (std::uint32_t c = 0; c < colors; ++c) m.color_start_[c + 1] += m.color_start_[c];
    m.order_.resize(m.color_start_[colors]);
    {
        vector<std::uint32_t> fill(m.color_start_.begin(), m.color_start_.end() - 1, ctx.allocator_for<std::uint32_t>());
        for (std::size_t i = 0; i < n; ++i)
            if (color[i] != 0xFFFFFFFFu) m.order_[fill[color[i]]++] = static_cast<std::uint32_t>(i);
    }
    m.report_.vertices = n;
    m.report_.colors = colors;
    m.zone_order_.assign(m.order_.size(), 0u);
    m.zone_color_start_.assign(m.color_start_.size(), 0u);

    m.x_.assign(m.rest_.begin(), m.rest_.end());
    m.x_start_.assign(m.rest_.begin(), m.rest_.end());
    m.target_.assign(m.rest_.begin(), m.rest_.end());
    m.vel_.assign(n, glm::vec3(0.0f));
    m.changed_.assign(n, 0u);
    m.relaxed_.assign(n, 0u);
    m.k_anchor_.assign(n, 0.0f);
    m.normal_.assign(n, glm::vec3(0.0f));
    m.k_normal_.assign(n, 0.0f);
    for (std::size_t i = 0; i < n; ++i) {
        const double l = glm::length(normal_sum[i]);
        if (l > 0.0) m.normal_[i] = glm::vec3(normal_sum[i] / l);  // else no normal: no support
    }
    m.attach_fraction_.assign(n, 0.0f);
    vector<float> zero = ctx.make_vector<float>(n, 0.0f);
    PELT_TRY(m.set_attachment_weights(zero.data(), n));
    return m;
}

PELT_NAMESPACE_END

#endif  // PELT_TISSUE_MEMBRANE_HPP
