// pelt/tissue/membrane.hpp - the skin as an elastic membrane tied to the
// flesh below and to the muscles by soft anchor springs, some vertices fixed
// (boundary, bone).
//
// Technique: the biaxial elastic skin of Wu, Kalra, Moccozet,
// Magnenat-Thalmann, "Simulating wrinkles and skin aging", The Visual
// Computer 1999 (their Table 1: area density 5 kg/m^2, thickness 3 mm, Young
// modulus 10 MPa up to 40% strain and 100 MPa above, Poisson coefficient
// 0.333, fat-tissue connection 8000 N/m^2). Two elastic laws
// (membrane_params::model):
//
// biaxial (the default): plane stress per triangle. Each triangle has a
// local frame in its rest plane, the fibre axis (the bound muscle's fibre
// direction, set_fibre_directions(), or a fallback: the model's x axis, else
// its y axis, projected into the plane) and the wrinkle axis across it; its
// deformation gradient F (3x2) maps that frame to the deformed triangle.
// With principal stretches s1 >= s2 of F and strains e_i = s_i - 1, the law
// is linear plane stress, E/(1 - nu^2) (e1 + nu e2) and E/(1 - nu^2) (e2 +
// nu e1), where both principal stresses are tensile. The skin does not resist
// compression (tension-field theory): where the second principal stress
// would be compressive (e2 < -nu e1) the skin buckles across that direction,
// which then carries no stress, and the first carries E e1 (uniaxial); where
// e1 <= 0 the triangle is slack. That compression is what the wrinkles draw.
// The stiff phase adds (E2 - E1)(e_i - threshold) to each principal stress
// beyond the threshold (stress is continuous: E1 e up to 40% strain, slope
// E2 above). The law is isotropic, so the frame names the axes of the
// reported strain and stress (triangle_state(): along the fibres and along
// the wrinkle lines) without changing the motion. Energy per triangle:
// thickness * rest area * W(e1, e2), with W = E/(2(1 - nu^2)) (e1^2 + e2^2 +
// 2 nu e1 e2) taut, E e1^2 / 2 wrinkled, 0 slack, plus the stiff phase.
// Springs between the two vertices opposite each interior edge resist
// bending (membrane_params::bending) in both laws.
//
// springs: a spring network, faster and resisting compression: an edge e
// gets k_e = E t (sum of the areas of its triangles) / |e|^2, which
// reproduces the plane-stress membrane on an equilateral mesh (a triangular
// spring lattice has Poisson ratio 1/3, whatever membrane_params::poisson
// says); the stiffer phase is a second spring that only pulls once the edge
// is longer than (1 + threshold) |e|.
//
// Under the skin, every vertex has an anchor spring to its target (its rest
// place, moved by the muscles it is bound to); where it is bound to a
// muscle, a stiffer spring along its rest normal keeps it on the muscle's
// surface, which also stops the membrane from buckling at the scale of the
// mesh where the muscles compress it (that buckling is what the wrinkle
// textures draw, below the mesh scale). Unbound skin only has the soft
// connective anchor and slides freely over the flesh. Over a muscle the skin
// follows it, smoothed over about sqrt(E t / attachment) (1.7 mm at the
// defaults); the paper's 8000 N/m^2 connection barely holds unbound skin, so
// deformation spreads far from the muscles, and Gauss-Seidel settles those
// long, weakly anchored stretches over several frames (each step starts
// from the last one).
//
// Time stepping: implicit (backward) Euler, solved as projective dynamics
// (Bouaziz et al., "Projective Dynamics", SIGGRAPH 2014) with nonlinear
// Gauss-Seidel: each vertex in turn moves to the exact minimizer of a
// quadratic upper bound of the step's objective
//   sum_i m_i/(2 dt^2) |x_i - y_i|^2 + elastic energy + anchors
// (for springs: the springs projected onto their rest lengths; for a
// triangle: its energy's gradient with the curvature bound of its phase,
// E/(1 - nu), plus E2 - E1 from half the threshold on, as a projective
// constraint's weight; a slack triangle's weight is left out when the move
// stays short of where it could become taut), so no move raises the
// objective as long as no triangle or spring crosses the strain threshold
// during the sweep.
// Vertices are swept color by color (a greedy coloring: no two neighbours
// share a color or a triangle), so the sweep is the same sequential or
// through the job system; the number of sweeps per step is fixed, so a step
// is deterministic. dt = 0 gives a quasi-static solve. Adaptive time step:
// step(dt) splits into n substeps of dt / n, n the smallest count that keeps
// dt / n <= max_substep_dt and the anchor targets' change per substep at or
// under max_strain_per_substep of the edges around them (the targets move
// linearly over the substeps), capped at max_substeps; n is a function of
// the inputs alone (deterministic) and last_substeps() reports it.
//
// Settled vertices are skipped, exactly: a vertex's move is a function of
// its position, its neighbours' positions (spring and triangle neighbours
// are the same vertices), its anchor target and (dt > 0) its inertia target,
// so when none of them changed since its last move and that move left it
// where it was, bit for bit, relaxing it again cannot move it. The sweep
// skips such vertices (one stamp per vertex: when it last changed, when it
// was last relaxed); the positions are the same bits as with every vertex
// relaxed (membrane_params::skip_settled off), at a fraction of the cost
// when a load moves part of the skin (the built-in creature's action units
// move 2-25% of it per sweep). A membrane at rest stays there bit for bit:
// a triangle is slack up to its rest stretch as computed in float.
//
// Influence zones: solve_only(mask) restricts the sweeps to the masked
// vertices (the rest keep their positions, like fixed vertices, with no
// velocity), in the same color order, so the zone's result is the full
// solve's with the skin beyond the zone held where it is.
//
// Complexity: build O(T log T) (edge sort) and O(V * degree) coloring;
// a sweep is O(springs + 3 T) of the solved vertices that are not settled
// (one 2x2 eigen-decomposition per triangle corner for biaxial), plus a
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

/// The membrane's elastic law (see the header comment).
enum class membrane_model : std::uint8_t {
    biaxial,  ///< plane stress per triangle, Poisson, two phases, no compression stress (Wu et al.)
    springs,  ///< edge-spring network (resists compression; Poisson ratio 1/3 fixed by the lattice)
};

struct membrane_params {
    membrane_model model = membrane_model::biaxial;
    float poisson = 0.333f;              ///< Poisson coefficient of the biaxial law, in [0, 0.49]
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
    std::uint32_t iterations = 12;       ///< Gauss-Seidel sweeps per step (per substep), 1..1000
    /// Adaptive time step: a step is split into at most this many substeps
    /// (1..64; 1: one solve per step, as many sweeps as `iterations`).
    std::uint32_t max_substeps = 1;
    float max_substep_dt = 1.0f / 60.0f;   ///< s, longest substep of a dynamic step (> 0)
    float max_strain_per_substep = 0.05f;  ///< anchor target change per substep / nearby rest edge (> 0)
    bool skip_settled = true;            ///< skip vertices a relaxation cannot move (same bits either way)
};

inline status check_membrane_params(const membrane_params& p) noexcept {
    const float v[] = {p.young_modulus,  p.young_modulus_high, p.strain_threshold, p.thickness,
                       p.density,        p.bending,            p.connective,       p.attachment,
                       p.normal_support, p.damping,            p.meters_per_unit,  p.poisson,
                       p.max_substep_dt, p.max_strain_per_substep};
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
    if (p.model != membrane_model::biaxial && p.model != membrane_model::springs)
        return status::error(errc::invalid_argument, "membrane model %u is neither biaxial (0) nor springs (1)",
                             unsigned(p.model));
    if (p.poisson > 0.49f)
        return status::error(errc::invalid_argument, "membrane Poisson coefficient %g must be in [0, 0.49]",
                             double(p.poisson));
    if (p.max_substeps < 1 || p.max_substeps > 64 || !(p.max_substep_dt > 0.0f) || p.max_substep_dt > 10.0f ||
        !(p.max_strain_per_substep > 0.0f) || p.max_strain_per_substep > 10.0f)
        return status::error(errc::invalid_argument,
                             "membrane substeps: max_substeps %u must be in [1, 64], max_substep_dt %g in (0, 10] s "
                             "and max_strain_per_substep %g in (0, 10]",
                             p.max_substeps, double(p.max_substep_dt), double(p.max_strain_per_substep));
    if (p.iterations < 1 || p.iterations > 1000)
        return status::error(errc::invalid_argument, "membrane iterations %u must be in [1, 1000]", p.iterations);
    return status::success();
}

/// What build() found.
struct membrane_report {
    std::size_t vertices = 0, fixed = 0;
    std::size_t edge_springs = 0, bending_springs = 0;
    std::size_t skipped_springs = 0;  ///< zero-length or zero-stiffness pairs left out
    std::size_t triangles = 0;        ///< plane-stress triangles (every triangle with a frame)
    std::size_t skipped_triangles = 0;  ///< degenerate ones (no area, or too thin for a frame) left out
    std::size_t colors = 0;
};

/// One triangle's strain and stress under the biaxial law (triangle_state()).
struct membrane_triangle_state {
    float stretch[2] = {1.0f, 1.0f};  ///< principal stretches, largest first
    float stress[2] = {0.0f, 0.0f};   ///< principal stresses (Pa, per rest area; never compressive)
    float strain_fibre = 0.0f;        ///< engineering strain along the fibre axis
    float strain_cross = 0.0f;        ///< ... and across it (along the wrinkle lines' normal)
    float stress_fibre = 0.0f;        ///< normal stress along the fibre axis (Pa)
    float stress_cross = 0.0f;        ///< ... and across it
    bool wrinkled = false;            ///< compressed across its tension (buckles there), or slack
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
// A plane-stress triangle: the gradient of F with respect to each corner
// (F = sum_c x_c g_c^T, in the triangle's fibre frame, per model unit).
struct membrane_triangle {
    std::uint32_t v[3];
    float g[3][2];
    float w;      // rest area (model units^2) * thickness (m): stress * w * g is a force in N/m * units
    float slack;  // stretch up to which the triangle is slack (1, or its rest stretch as float computes it)
};
// The biaxial law's constants.
struct membrane_law {
    float young = 0.0f, extra = 0.0f;  // E1, E2 - E1 (Pa)
    float nu = 0.0f, threshold = 0.0f;
    float plane = 0.0f;                // E1 / (1 - nu^2)
    float curvature = 0.0f;            // E1 / (1 - nu): the largest curvature of the first phase
};
// F's columns and its principal stretches (squared via C = F^T F).
struct membrane_deformation {
    glm::vec3 f0, f1;
    float h, c01, r;  // C = mid I + [[h, c01], [c01, -h]], r = |(h, c01)|
    float s1, s2;     // principal stretches, s1 >= s2
};
inline void membrane_deform(membrane_deformation& d, const glm::vec3& xa, const glm::vec3& xb, const glm::vec3& xc,
                            const membrane_triangle& t) noexcept {
    const glm::vec3 e1 = xb - xa, e2 = xc - xa;
    d.f0 = e1 * t.g[1][0] + e2 * t.g[2][0];
    d.f1 = e1 * t.g[1][1] + e2 * t.g[2][1];
    const float c00 = glm::dot(d.f0, d.f0), c11 = glm::dot(d.f1, d.f1);
    d.c01 = glm::dot(d.f0, d.f1);
    d.h = 0.5f * (c00 - c11);
    d.r = std::sqrt(d.h * d.h + d.c01 * d.c01);
    const float mid = 0.5f * (c00 + c11);
    d.s1 = std::sqrt(mid + d.r);
    d.s2 = std::sqrt(std::max(mid - d.r, 0.0f));
}
// Principal stresses from principal strains (e1 >= e2): taut plane stress,
// wrinkled (uniaxial along 1) or slack, plus the stiff phase.
inline void membrane_principal_stress(const membrane_law& l, float e1, float e2, float& t1, float& t2) noexcept {
    if (!(e1 > 0.0f)) {
        t1 = t2 = 0.0f;
        return;
    }
    if (e2 < -l.nu * e1) {
        t1 = l.young * e1;
        t2 = 0.0f;
    } else {
        t1 = l.plane * (e1 + l.nu * e2);
        t2 = l.plane * (e2 + l.nu * e1);
    }
    if (e1 > l.threshold) t1 += l.extra * (e1 - l.threshold);
    if (e2 > l.threshold) t2 += l.extra * (e2 - l.threshold);
}
inline double membrane_energy_density(const membrane_law& l, double e1, double e2) noexcept {
    if (!(e1 > 0.0)) return 0.0;
    double w = e2 < -double(l.nu) * e1
                   ? 0.5 * double(l.young) * e1 * e1
                   : 0.5 * double(l.plane) * (e1 * e1 + e2 * e2 + 2.0 * double(l.nu) * e1 * e2);
    const double th = double(l.threshold);
    if (e1 > th) w += 0.5 * double(l.extra) * (e1 - th) * (e1 - th);
    if (e2 > th) w += 0.5 * double(l.extra) * (e2 - th) * (e2 - th);
    return w;
}
// The symmetric 2x2 matrix V diag(q1, q2) V^T with V the eigenvectors of C
// (largest first), as (m00, m01, m11).
inline glm::vec3 membrane_principal_matrix(const membrane_deformation& d, float q1, float q2) noexcept {
    if (d.r > 0.0f && q1 != q2) {
        const float a = (q1 - q2) / (2.0f * d.r);
        return {q2 + a * (d.h + d.r), a * d.c01, q2 + a * (d.r - d.h)};
    }
    const float q = 0.5f * (q1 + q2);
    return {q, 0.0f, q};
}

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
          relaxed_(ctx.allocator_for<std::uint64_t>()), tris_(ctx.allocator_for<detail::membrane_triangle>()),
          tri_start_(ctx.allocator_for<std::uint32_t>()), tri_ref_(ctx.allocator_for<std::uint32_t>()),
          target_prev_(ctx.allocator_for<glm::vec3>()), target_goal_(ctx.allocator_for<glm::vec3>()),
          min_edge_(ctx.allocator_for<float>()), tri_mesh_(ctx.allocator_for<std::uint32_t>()) {}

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

    /// One frame: implicit Euler over dt seconds (0: quasi-static) in
    /// last_substeps() substeps (the adaptive time step), params().iterations
    /// sweeps each. A bad dt (NaN, negative, over 10 s, or in (0, 1e-6))
    /// changes nothing. Allocation-free.
    status step(float dt) noexcept {
        if (!std::isfinite(dt) || dt < 0.0f || dt > 10.0f || (dt > 0.0f && dt < 1e-6f))
            return status::error(errc::invalid_argument,
                                 "membrane time step %g s must be 0 (quasi-static) or in [1e-6, 10]", double(dt));
        const std::uint32_t n = substeps_for(dt);
        last_substeps_ = n;
        const std::uint32_t* list = zoned_ ? zone_order_.data() : order_.data();
        const std::size_t count = zoned_ ? zone_size_ : order_.size();
        if (n > 1)
            for (std::size_t k = 0; k < count; ++k) target_goal_[list[k]] = target_[list[k]];
        for (std::uint32_t sub = 1; sub <= n; ++sub) {
            if (n > 1) {
                // The anchor targets move linearly from where the last step left them.
                const std::uint64_t now = ++clock_;
                const float f = float(sub) / float(n);
                for (std::size_t k = 0; k < count; ++k) {
                    const std::uint32_t i = list[k];
                    const glm::vec3 t = sub == n ? target_goal_[i] : target_prev_[i] + (target_goal_[i] - target_prev_[i]) * f;
                    if (!detail::membrane_same_bits(t, target_[i])) {
                        target_[i] = t;
                        changed_[i] = now;
                    }
                }
            }
            begin_step(n > 1 ? dt / float(n) : dt);
            for (std::uint32_t k = 0; k < params_.iterations; ++k) sweep();
            end_step();
        }
        if (params_.max_substeps > 1)
            for (std::size_t k = 0; k < count; ++k) target_prev_[list[k]] = target_[list[k]];
        return status::success();
    }
    /// Substeps of the last step() (1 without the adaptive time step).
    std::uint32_t last_substeps() const noexcept { return last_substeps_; }
    /// The substeps step(dt) would take now: enough that no substep is longer
    /// than max_substep_dt and no solved vertex's anchor target moves by more
    /// than max_strain_per_substep of its shortest rest edge, at most
    /// max_substeps. O(solved vertices) when max_substeps > 1.
    std::uint32_t substeps_for(float dt) const noexcept {
        if (params_.max_substeps <= 1) return 1;
        double need = dt > 0.0f ? std::ceil(double(dt) / double(params_.max_substep_dt) - 1e-9) : 1.0;
        const std::uint32_t* list = zoned_ ? zone_order_.data() : order_.data();
        const std::size_t count = zoned_ ? zone_size_ : order_.size();
        float worst = 0.0f;
        for (std::size_t k = 0; k < count; ++k) {
            const std::uint32_t i = list[k];
            const float d = detail::membrane_length(target_[i] - target_prev_[i]);
            if (d > worst * min_edge_[i]) worst = d / min_edge_[i];
        }
        need = std::max(need, std::ceil(double(worst) / double(params_.max_strain_per_substep) - 1e-9));
        if (!(need >= 1.0)) need = 1.0;
        return need > double(params_.max_substeps) ? params_.max_substeps : static_cast<std::uint32_t>(need);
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
        x_[i] = x_start_[i] = target_[i] = target_prev_[i] = rest_[i];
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
    double energy() const noexcept { return objective(inertia_scale_ > 0.0f); }
    /// energy() with or without the inertia term.
    double objective(bool inertia) const noexcept {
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
            if (inertia) {
                const glm::dvec3 y = glm::dvec3(x_start_[i]) + double(dt_) * glm::dvec3(vel_[i]);
                const glm::dvec3 q = glm::dvec3(x_[i]) - y;
                e += 0.5 * double(inertia_scale_) * double(area_[i]) * glm::dot(q, q) * mpu2;
            }
        }
        return e + (params_.model == membrane_model::biaxial ? triangle_energy() : 0.0);
    }
    /// The plane-stress energy of the triangles (J) at the current positions
    /// (what the biaxial law stores; the springs law does not use it).
    double triangle_energy() const noexcept {
        double e = 0.0;
        const double mpu2 = double(params_.meters_per_unit) * double(params_.meters_per_unit);
        for (const detail::membrane_triangle& t : tris_) {
            detail::membrane_deformation d;
            detail::membrane_deform(d, x_[t.v[0]], x_[t.v[1]], x_[t.v[2]], t);  // as relax() sees it
            e += double(t.w) * mpu2 *
                 detail::membrane_energy_density(law_, double(d.s1 - t.slack), double(d.s2 - t.slack));
        }
        return e;
    }

    /// Plane-stress triangles (report().triangles); triangle_state(k) is the
    /// state of the k-th, whose corners are triangle_vertices(k).
    std::size_t triangle_count() const noexcept { return tris_.size(); }
    const std::uint32_t* triangle_vertices(std::size_t k) const noexcept { return tris_[k].v; }
    /// The mesh triangle index of plane-stress triangle k (degenerate ones are left out).
    std::uint32_t mesh_triangle(std::size_t k) const noexcept { return tri_mesh_[k]; }
    /// Strain and stress of plane-stress triangle k under the biaxial law,
    /// in its fibre frame, at the current positions.
    membrane_triangle_state triangle_state(std::size_t k) const noexcept {
        const detail::membrane_triangle& t = tris_[k];
        detail::membrane_deformation d;
        detail::membrane_deform(d, x_[t.v[0]], x_[t.v[1]], x_[t.v[2]], t);
        membrane_triangle_state out;
        out.stretch[0] = d.s1;
        out.stretch[1] = d.s2;
        const float e1 = d.s1 - t.slack, e2 = d.s2 - t.slack;
        detail::membrane_principal_stress(law_, e1, e2, out.stress[0], out.stress[1]);
        out.strain_fibre = detail::membrane_length(d.f0) - 1.0f;
        out.strain_cross = detail::membrane_length(d.f1) - 1.0f;
        const glm::vec3 m = detail::membrane_principal_matrix(d, out.stress[0], out.stress[1]);
        out.stress_fibre = m.x;
        out.stress_cross = m.z;
        out.wrinkled = !(e1 > 0.0f) || e2 < -law_.nu * e1;
        return out;
    }

    /// The fibre axis of every mesh triangle (one direction per triangle of
    /// the rest mesh, any length; null, or a zero or non-finite direction, or
    /// one along the triangle's normal: the fallback axis). Re-derives the
    /// triangles' frames; the motion does not depend on them (the law is
    /// isotropic), triangle_state() does. Allocation-free.
    status set_fibre_directions(const glm::vec3* directions, std::size_t count) noexcept {
        if (directions && count != mesh_triangles_)
            return status::error(errc::invalid_argument, "%zu fibre directions for a membrane of %zu triangles", count,
                                 mesh_triangles_);
        for (std::size_t k = 0; k < tris_.size(); ++k) {
            detail::membrane_triangle& t = tris_[k];
            const glm::vec3 dir = directions ? directions[tri_mesh_[k]] : glm::vec3(0.0f);
            (void)frame_triangle(t, dir);
        }
        all_changed_ = ++clock_;
        return status::success();
    }

    /// Kinetic energy (J) of the velocities the last dynamic step left.
    double kinetic_energy() const noexcept {
        double e = 0.0;
        const double mpu2 = double(params_.meters_per_unit) * double(params_.meters_per_unit);
        for (std::size_t i = 0; i < x_.size(); ++i) {
            const glm::dvec3 v(vel_[i]);
            e += 0.5 * double(params_.density) * double(area_[i]) * mpu2 * glm::dot(v, v) * mpu2;
        }
        return e;
    }
    /// Elastic energy (J): the law's (triangles, or edge springs) plus the
    /// bending springs and the anchors, without the step's inertia term.
    double potential_energy() const noexcept { return objective(false); }

    /// Put the free vertices at `positions` (one per vertex, finite), at
    /// rest there (no velocity); fixed vertices keep theirs. A warm start,
    /// or a test's prescribed deformation. Allocation-free.
    status set_positions(const glm::vec3* positions, std::size_t count) noexcept {
        if (count != x_.size() || (count > 0 && positions == nullptr))
            return status::error(errc::invalid_argument, "%zu positions for a membrane of %zu vertices", count, x_.size());
        for (std::size_t i = 0; i < count; ++i)
            if (!detail::finite3(positions[i]))
                return status::error(errc::invalid_argument, "position %zu is NaN or infinite", i);
        for (std::size_t i = 0; i < count; ++i) {
            if (fixed_[i]) continue;
            x_[i] = x_start_[i] = positions[i];
            vel_[i] = glm::vec3(0.0f);
        }
        all_changed_ = ++clock_;
        return status::success();
    }

    /// Anchor stiffness of vertex i (N/m: connective tissue plus its muscle attachment).
    float anchor_stiffness(std::size_t i) const noexcept { return k_anchor_[i]; }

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
        std::copy(rest_.begin(), rest_.end(), target_prev_.begin());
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
            if (sp.k == 0.0f) continue;  // a biaxial membrane's edge (its triangles carry it)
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
        // Slack triangles (biaxial): their weight, and how far x_i may move
        // before one of them can become taut.
        float k_slack = 0.0f, reach = std::numeric_limits<float>::infinity();
        if (params_.model == membrane_model::biaxial) {
            // Each triangle: minus its energy's gradient, with the curvature
            // bound of its phase as the weight (a projective constraint's).
            const float k_high_from = 0.5f * law_.threshold;
            for (std::uint32_t r = tri_start_[i]; r < tri_start_[i + 1]; ++r) {
                const detail::membrane_triangle& t = tris_[tri_ref_[r] >> 2];
                const std::uint32_t c = tri_ref_[r] & 3u;
                detail::membrane_deformation d;
                detail::membrane_deform(d, x_[t.v[0]], x_[t.v[1]], x_[t.v[2]], t);
                const float e1 = d.s1 - t.slack, e2 = d.s2 - t.slack;
                const float gx = t.g[c][0], gy = t.g[c][1], g2 = gx * gx + gy * gy;
                const float k = law_.curvature + (e1 > k_high_from ? law_.extra : 0.0f);
                if (!(e1 > 0.0f)) {
                    // Slack: no stress, and none while x_i moves less than
                    // -e1 / |g| (F changes by |move| |g| in norm, and the
                    // stretch s1 is 1-Lipschitz in F).
                    k_slack += t.w * k * g2;
                    reach = std::min(reach, -e1 / std::sqrt(g2));
                    continue;
                }
                k_sum += t.w * k * g2;
                float t1, t2;
                detail::membrane_principal_stress(law_, e1, e2, t1, t2);
                // First Piola stress P = F V diag(t / s) V^T; the force on corner c is -w P g_c.
                const glm::vec3 q = detail::membrane_principal_matrix(d, t1 / d.s1, d.s2 > 1e-6f ? t2 / d.s2 : 0.0f);
                const float sx = q.x * gx + q.y * gy, sy = q.y * gx + q.z * gy;
                acc -= (d.f0 * sx + d.f1 * sy) * t.w;
            }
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
        if (k_slack > 0.0f && k_sum > 0.0f) {
            // Without the slack triangles' weight the quadratic still bounds
            // the objective as long as the move stays within their reach:
            // take that (longer) move when it does, the fully weighted one
            // otherwise. The slack skin then follows its anchors at once
            // instead of creeping back through the stiff triangles' weight.
            const glm::vec3 move = (acc - n * (kn / (k_sum + kn) * glm::dot(n, acc))) / k_sum;
            if (detail::membrane_length(move) <= reach) {
                x_[i] = xi + move;
                return;
            }
        }
        k_sum += k_slack;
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
    // Plane-stress triangles and, per vertex, its triangles (triangle << 2 | corner).
    detail::membrane_law law_;
    vector<detail::membrane_triangle> tris_;
    vector<std::uint32_t> tri_start_, tri_ref_;
    // Adaptive time step: anchor targets at the end of the last step, this step's, shortest rest edge per vertex.
    vector<glm::vec3> target_prev_, target_goal_;
    vector<float> min_edge_;
    vector<std::uint32_t> tri_mesh_;  // mesh triangle of each plane-stress triangle
    std::size_t mesh_triangles_ = 0;
    std::uint32_t last_substeps_ = 1;

    // The frame (fibre axis from `dir`, else the fallback), the corner
    // gradients and the slack stretch of triangle t; false if degenerate.
    bool frame_triangle(detail::membrane_triangle& t, const glm::vec3& dir) noexcept {
        const glm::dvec3 a(rest_[t.v[0]]), b(rest_[t.v[1]]), c(rest_[t.v[2]]);
        const glm::dvec3 e1 = b - a, e2 = c - a, cr = glm::cross(e1, e2);
        const double area2 = glm::length(cr), l1 = glm::length(e1), l2 = glm::length(e2);
        if (!(area2 > 1e-6 * l1 * l2) || !std::isfinite(area2)) return false;  // sine of its angle under 1e-6
        const glm::dvec3 n = cr / area2;
        auto in_plane = [&n](const glm::dvec3& d) { return d - n * glm::dot(n, d); };
        glm::dvec3 f(0.0);
        const glm::dvec3 dd(dir);
        const double dl = glm::length(dd);
        if (std::isfinite(dl) && dl > 0.0) {
            f = in_plane(dd / dl);
            if (!(glm::length(f) > 0.1)) f = glm::dvec3(0.0);  // (nearly) along the normal
        }
        if (!(glm::length(f) > 0.0)) {
            f = in_plane(glm::dvec3(1.0, 0.0, 0.0));
            if (!(glm::length(f) > 0.3)) f = in_plane(glm::dvec3(0.0, 1.0, 0.0));
        }
        f = glm::normalize(f);
        const glm::dvec3 g = glm::cross(n, f);
        const double m00 = glm::dot(e1, f), m01 = glm::dot(e2, f), m10 = glm::dot(e1, g), m11 = glm::dot(e2, g);
        const double det = m00 * m11 - m01 * m10;
        if (!(det > 0.0)) return false;
        const float gb[2] = {static_cast<float>(m11 / det), static_cast<float>(-m01 / det)};
        const float gc[2] = {static_cast<float>(-m10 / det), static_cast<float>(m00 / det)};
        for (float x : {gb[0], gb[1], gc[0], gc[1]})
            if (!std::isfinite(x)) return false;
        t.g[1][0] = gb[0];
        t.g[1][1] = gb[1];
        t.g[2][0] = gc[0];
        t.g[2][1] = gc[1];
        t.g[0][0] = -(gb[0] + gc[0]);
        t.g[0][1] = -(gb[1] + gc[1]);
        // Slack up to the rest stretch as float computes it (a hair above 1),
        // so a membrane at rest feels no stress, bit for bit.
        detail::membrane_deformation d;
        detail::membrane_deform(d, rest_[t.v[0]], rest_[t.v[1]], rest_[t.v[2]], t);
        t.slack = std::max(1.0f, d.s1) * (1.0f + 1e-5f);
        return true;
    }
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
        bool edge;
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
            pairs.push_back({a, b, len, static_cast<float>(k), static_cast<float>(k * high), true});
            ++m.report_.edge_springs;
            if (uses == 2 && params.bending > 0.0f) {
                const std::uint32_t c = keys[i].opposite, d = keys[i + 1].opposite;
                const float lb = detail::membrane_length(m.rest_[c] - m.rest_[d]);
                if (c != d && lb > 0.0f) {
                    const double kb = double(params.bending) * k;
                    pairs.push_back({std::min(c, d), std::max(c, d), lb, static_cast<float>(kb), 0.0f, false});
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

    // Shortest rest edge per vertex (the adaptive time step's strain scale).
    m.min_edge_.assign(n, std::numeric_limits<float>::infinity());
    for (const pair_spring& p : pairs)
        if (p.edge) {
            m.min_edge_[p.a] = std::min(m.min_edge_[p.a], p.rest);
            m.min_edge_[p.b] = std::min(m.min_edge_[p.b], p.rest);
        }
    // A biaxial membrane keeps its edges as zero-stiffness springs: they are
    // the neighbourhoods the coloring, the settled-vertex stamps and the
    // zones walk; its triangles carry the load.
    if (params.model == membrane_model::biaxial)
        for (pair_spring& p : pairs)
            if (p.edge) p.k = p.k_high = 0.0f;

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

    // Plane-stress triangles (built for either law: triangle_state() reports
    // the biaxial law's strain and stress on any membrane).
    m.law_.young = params.young_modulus;
    m.law_.extra = params.young_modulus_high - params.young_modulus;
    m.law_.nu = params.poisson;
    m.law_.threshold = params.strain_threshold;
    m.law_.plane = static_cast<float>(double(params.young_modulus) / (1.0 - double(params.poisson) * double(params.poisson)));
    m.law_.curvature = static_cast<float>(double(params.young_modulus) / (1.0 - double(params.poisson)));
    m.mesh_triangles_ = tc;
    m.tris_.reserve(tc);
    m.tri_mesh_.reserve(tc);
    for (std::size_t t = 0; t < tc; ++t) {
        const glm::uvec3 f = rest.triangle(t);
        detail::membrane_triangle tri{};
        tri.v[0] = f.x;
        tri.v[1] = f.y;
        tri.v[2] = f.z;
        tri.w = static_cast<float>(tri_area[t] * double(params.thickness));
        if (f.x == f.y || f.y == f.z || f.x == f.z || !(tri.w > 0.0f) || !m.frame_triangle(tri, glm::vec3(0.0f))) {
            ++m.report_.skipped_triangles;
            continue;
        }
        m.tris_.push_back(tri);
        m.tri_mesh_.push_back(static_cast<std::uint32_t>(t));
    }
    m.report_.triangles = m.tris_.size();
    m.tri_start_.assign(n + 1, 0u);
    for (const detail::membrane_triangle& t : m.tris_)
        for (std::uint32_t v : t.v) ++m.tri_start_[v + 1];
    for (std::size_t i = 0; i < n; ++i) m.tri_start_[i + 1] += m.tri_start_[i];
    m.tri_ref_.resize(m.tri_start_[n]);
    {
        vector<std::uint32_t> fill(m.tri_start_.begin(), m.tri_start_.end() - 1, ctx.allocator_for<std::uint32_t>());
        for (std::size_t k = 0; k < m.tris_.size(); ++k)
            for (std::uint32_t c = 0; c < 3; ++c) m.tri_ref_[fill[m.tris_[k].v[c]]++] = static_cast<std::uint32_t>(k << 2) | c;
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
    m.target_prev_.assign(m.rest_.begin(), m.rest_.end());
    m.target_goal_.assign(m.rest_.begin(), m.rest_.end());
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
