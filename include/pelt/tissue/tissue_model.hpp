// pelt/tissue/tissue_model.hpp - the facial tissue of Wu et al.: B-spline
// patch muscles under an elastic skin membrane, driven by action units; its
// deformed skin feeds the wrinkle strain (pelt/wrinkles/strain.hpp) and the
// strain-driven wrinkle runtime.
//
// Technique: Wu, Kalra, Moccozet, Magnenat-Thalmann, "Simulating wrinkles and
// skin aging", The Visual Computer 1999: action units activate muscles
// (tissue/action_units.hpp), each muscle contracts and bulges
// (tissue/muscle.hpp) and pulls the skin vertices bound to it; the skin is an
// elastic membrane (tissue/membrane.hpp) that follows its muscles through
// soft anchor springs, stays fixed where it is attached to bone or at its
// boundary, and spreads the deformation to the skin around. A vertex bound to
// muscles with weights w_m is pulled toward sum w_m d_m / max(1, sum w_m)
// (d_m: where muscle m takes it), with an anchor stiffness growing with
// min(1, sum w_m): the pull fades in both strength and reach at the edge of a
// muscle, and the membrane alone carries the deformation beyond it.
//
// Influence zones (Wu et al. 1999, section 3.2: only the skin of active
// muscle groups is simulated): with tissue_setup::zone_radius > 0 every
// muscle and pseudo-muscle owns the skin within that distance along the mesh
// of the vertices it drives, and a step solves only the zones of active
// actuators, plus the zones of released ones until their skin is back at rest
// within zone_rest_tolerance (it is then put exactly at rest). Beyond the
// zones the skin stays at rest, which is where the full solve leaves it up to
// what the membrane carries past zone_radius: the difference is bounded by
// the full solve's displacement at the zone's edge (the tests measure it on
// the built-in creature).
//
// Complexity: create() binds every muscle (see muscle.hpp), builds the
// membrane and, with zones, one bounded Dijkstra per actuator over the
// membrane's springs; a frame is O(bindings) for the muscles plus the
// membrane step (O(iterations * springs) of the solved vertices) and O(V)
// when the set of live zones changes.
// Allocates: everything at create(); step() allocates nothing.
#ifndef PELT_TISSUE_TISSUE_MODEL_HPP
#define PELT_TISSUE_TISSUE_MODEL_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/status.hpp"
#include "pelt/tissue/action_units.hpp"
#include "pelt/tissue/membrane.hpp"
#include "pelt/tissue/muscle.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>

PELT_NAMESPACE_BEGIN

/// A region pseudo-muscle (Wu et al. 1999): a group of skin vertices moved
/// as a whole, by a rotation about an axis (the jaw about its joint, an
/// eyelid about the eyeball's centre) and/or a translation (nose wings,
/// lips). At activation a, vertex x with weight w moves to
///   pivot + R(axis, a w angle) (x - pivot) + a w translation;
/// the angle is scaled per vertex (not the displacement), so a lid rotating
/// about the eyeball's centre keeps its distance to it everywhere.
struct pseudo_muscle_desc {
    const char* name = "";                  ///< for messages and the action-unit table (not copied)
    const std::uint32_t* vertices = nullptr;
    const float* weights = nullptr;         ///< per vertex in (0, 1]; null: all 1
    std::size_t count = 0;
    glm::vec3 pivot{0.0f};
    glm::vec3 axis{1.0f, 0.0f, 0.0f};       ///< non-zero when angle is
    float angle = 0.0f;                     ///< radians at activation 1, right-handed about axis, |angle| <= pi
    glm::vec3 translation{0.0f};            ///< model units at activation 1
};

struct tissue_setup {
    mesh_view skin;                          ///< rest skin (positions, triangles; UVs only matter for strain)
    const muscle_desc* muscles = nullptr;
    std::size_t muscle_count = 0;
    const std::uint8_t* fixed = nullptr;     ///< optional, one byte per skin vertex: bone-attached (non-zero)
    bool fix_boundary = true;                ///< skin boundary vertices are fixed too
    membrane_params membrane;
    /// The action-unit table. Null: the FACS table resolved by muscle names
    /// (action_unit_map::from_names).
    const au_muscle* action_units = nullptr;
    std::size_t action_unit_count = 0;
    /// Pseudo-muscles; in the action-unit table and set_activation they
    /// follow the muscles (index muscle_count + k).
    const pseudo_muscle_desc* pseudo_muscles = nullptr;
    std::size_t pseudo_muscle_count = 0;
    /// Keep a muscle that binds no skin vertex (it then moves nothing)
    /// instead of failing.
    bool allow_unbound_muscles = false;
    /// Influence zones: the skin within this distance (model units, along
    /// the mesh edges) of an actuator's vertices is its zone, and a step
    /// solves only live zones. 0: the whole membrane every step.
    float zone_radius = 0.0f;
    /// A released actuator's zone is solved until all of its skin outside
    /// the active zones is this close to rest (model units).
    float zone_rest_tolerance = 1e-6f;
};

class tissue_model {
public:
    explicit tissue_model(const context& ctx = default_context())
        : ctx_(ctx), membrane_(ctx), muscles_(ctx.allocator_for<muscle>()), bindings_(ctx.allocator_for<muscle_binding>()),
          binding_muscle_(ctx.allocator_for<std::uint32_t>()), muscle_binding_start_(ctx.allocator_for<std::uint32_t>()),
          displacement_(ctx.allocator_for<glm::vec3>()), vertex_binding_start_(ctx.allocator_for<std::uint32_t>()),
          vertex_bindings_(ctx.allocator_for<std::uint32_t>()), bound_vertices_(ctx.allocator_for<std::uint32_t>()),
          activation_(ctx.allocator_for<float>()), aus_(ctx), pseudo_(ctx.allocator_for<pseudo_muscle_desc>()),
          pseudo_start_(ctx.allocator_for<std::uint32_t>()), pseudo_vertices_(ctx.allocator_for<std::uint32_t>()),
          pseudo_weights_(ctx.allocator_for<float>()), driven_(ctx.allocator_for<std::uint32_t>()),
          vertex_displacement_(ctx.allocator_for<glm::vec3>()), zone_start_(ctx.allocator_for<std::uint32_t>()),
          zone_vertices_(ctx.allocator_for<std::uint32_t>()), zone_live_(ctx.allocator_for<std::uint8_t>()),
          zone_applied_(ctx.allocator_for<std::uint8_t>()), zone_mask_(ctx.allocator_for<std::uint8_t>()),
          zone_active_mask_(ctx.allocator_for<std::uint8_t>()) {}

    static result<tissue_model> create(const tissue_setup& setup, const context& ctx = default_context());

    std::size_t muscle_count() const noexcept { return muscles_.size(); }
    std::size_t pseudo_muscle_count() const noexcept { return pseudo_.size(); }
    /// Muscles and pseudo-muscles: the range of set_activation.
    std::size_t actuator_count() const noexcept { return activation_.size(); }
    const muscle& muscle_at(std::size_t m) const noexcept { return muscles_[m]; }
    /// The skin vertices bound to muscle m.
    const muscle_binding* bindings_of(std::size_t m) const noexcept {
        return bindings_.data() + muscle_binding_start_[m];
    }
    std::size_t binding_count(std::size_t m) const noexcept {
        return muscle_binding_start_[m + 1] - muscle_binding_start_[m];
    }

    /// Activation of muscle m in [0, 1].
    status set_activation(std::size_t m, float a) noexcept {
        if (m >= activation_.size())
            return status::error(errc::invalid_argument, "muscle %zu is out of range (there are %zu, pseudo-muscles included)",
                                 m, activation_.size());
        if (!(a >= 0.0f && a <= 1.0f))
            return status::error(errc::invalid_argument, "muscle %zu activation %g must be in [0, 1]", m, double(a));
        activation_[m] = a;
        return status::success();
    }
    float activation(std::size_t m) const noexcept { return activation_[m]; }

    /// Set an action unit's intensity; every muscle the table ties to it gets
    /// the activation the table gives (other muscles keep theirs).
    status set_action_unit(int au, float intensity) noexcept {
        PELT_TRY(aus_.set(au, intensity));
        for (const au_muscle& r : aus_.rows())
            if (r.au == au) activation_[r.muscle] = aus_.activation(r.muscle);
        return status::success();
    }
    const action_unit_map& action_units() const noexcept { return aus_; }

    /// Muscle displacements of every bound vertex into the membrane's
    /// anchors (step() calls this first).
    void apply_muscles() noexcept {
        const std::size_t mc = muscles_.size();
        for (std::size_t m = 0; m < mc; ++m) {
            const float a = activation_[m];
            const std::uint32_t b0 = muscle_binding_start_[m], b1 = muscle_binding_start_[m + 1];
            if (a == 0.0f) {
                for (std::uint32_t b = b0; b < b1; ++b) displacement_[b] = glm::vec3(0.0f);
                continue;
            }
            const muscle& mu = muscles_[m];
            const vector<glm::vec3>& rest = membrane_.rest_positions();
            parallel_for(ctx_, b1 - b0, 512, [&](std::size_t lo, std::size_t hi) {
                for (std::size_t k = lo; k < hi; ++k) {
                    const muscle_binding& bb = bindings_[b0 + k];
                    displacement_[b0 + k] = glm::vec3(mu.follow(bb, a) - glm::dvec3(rest[bb.vertex]));
                }
            });
        }
        for (std::uint32_t v : driven_) vertex_displacement_[v] = glm::vec3(0.0f);
        for (std::size_t k = 0; k < bound_vertices_.size(); ++k) {
            glm::vec3 sum(0.0f);
            float w = 0.0f;
            for (std::uint32_t j = vertex_binding_start_[k]; j < vertex_binding_start_[k + 1]; ++j) {
                const std::uint32_t b = vertex_bindings_[j];
                sum += bindings_[b].weight * displacement_[b];
                w += bindings_[b].weight;
            }
            vertex_displacement_[bound_vertices_[k]] = w > 1.0f ? sum / w : sum;
        }
        const vector<glm::vec3>& rest = membrane_.rest_positions();
        for (std::size_t k = 0; k < pseudo_.size(); ++k) {
            const float a = activation_[muscles_.size() + k];
            if (a == 0.0f) continue;
            const pseudo_muscle_desc& p = pseudo_[k];
            const glm::dvec3 axis = glm::length(p.axis) > 0.0f ? glm::normalize(glm::dvec3(p.axis)) : glm::dvec3(1, 0, 0);
            for (std::uint32_t j = pseudo_start_[k]; j < pseudo_start_[k + 1]; ++j) {
                const std::uint32_t v = pseudo_vertices_[j];
                const double aw = double(a) * double(pseudo_weights_[j]);
                const glm::dvec3 r = glm::dvec3(rest[v]) - glm::dvec3(p.pivot);
                // Rodrigues' rotation of r by aw * angle about axis.
                const double th = aw * double(p.angle), c = std::cos(th), sn = std::sin(th);
                const glm::dvec3 rr = r * c + glm::cross(axis, r) * sn + axis * (glm::dot(axis, r) * (1.0 - c));
                vertex_displacement_[v] += glm::vec3(rr - r + glm::dvec3(p.translation) * aw);
            }
        }
        for (std::uint32_t v : driven_) membrane_.set_muscle_displacement(v, vertex_displacement_[v]);
    }

    /// One frame of dt seconds (0: quasi-static).
    status step(float dt) noexcept {
        if (!std::isfinite(dt) || dt < 0.0f || dt > 10.0f || (dt > 0.0f && dt < 1e-6f))
            return status::error(errc::invalid_argument,
                                 "tissue time step %g s must be 0 (quasi-static) or in [1e-6, 10]", double(dt));
        apply_muscles();
        if (zones_) open_zones();
        PELT_TRY(membrane_.step(dt));
        if (zones_) close_settled_zones();
        return status::success();
    }

    /// Everything back at rest (activations kept).
    void reset() noexcept {
        membrane_.reset();
        if (zones_) {
            std::fill(zone_live_.begin(), zone_live_.end(), std::uint8_t(0));
            rebuild_zone_masks();
        }
    }

    /// Influence zones (tissue_setup::zone_radius > 0).
    bool has_zones() const noexcept { return zones_; }
    /// The skin vertices of actuator m's zone, ascending (none without zones).
    const std::uint32_t* zone_of(std::size_t m) const noexcept {
        return zones_ ? zone_vertices_.data() + zone_start_[m] : nullptr;
    }
    std::size_t zone_size(std::size_t m) const noexcept { return zones_ ? zone_start_[m + 1] - zone_start_[m] : 0; }
    /// Whether actuator m's zone is solved now (active, or released and not yet at rest).
    bool zone_live(std::size_t m) const noexcept { return zones_ && zone_live_[m] == 1; }
    /// Skin vertices the last step solved (every free vertex without zones).
    std::size_t solved_vertex_count() const noexcept { return membrane_.solved_count(); }

    const skin_membrane& membrane() const noexcept { return membrane_; }
    skin_membrane& membrane() noexcept { return membrane_; }
    /// The deformed skin, one position per rest vertex (for compute_strain
    /// and wrinkle_runtime::update).
    vec3_view positions() const noexcept { return membrane_.positions_view(); }

private:
    context ctx_;
    skin_membrane membrane_;
    vector<muscle> muscles_;
    vector<muscle_binding> bindings_;                 // muscle-major
    vector<std::uint32_t> binding_muscle_;
    vector<std::uint32_t> muscle_binding_start_;
    vector<glm::vec3> displacement_;                  // per binding, this frame
    vector<std::uint32_t> vertex_binding_start_;      // per bound vertex (CSR into vertex_bindings_)
    vector<std::uint32_t> vertex_bindings_;
    vector<std::uint32_t> bound_vertices_;
    vector<float> activation_;
    action_unit_map aus_;
    vector<pseudo_muscle_desc> pseudo_;               // names not copied
    vector<std::uint32_t> pseudo_start_, pseudo_vertices_;
    vector<float> pseudo_weights_;
    vector<std::uint32_t> driven_;                    // bound or pseudo-driven vertices, ascending
    vector<glm::vec3> vertex_displacement_;           // per skin vertex, this frame
    bool zones_ = false;
    float zone_rest_tolerance_ = 0.0f;
    vector<std::uint32_t> zone_start_, zone_vertices_;  // per actuator (CSR)
    vector<std::uint8_t> zone_live_;     // per actuator: 1 solved now, 2 closing (inside close_settled_zones)
    vector<std::uint8_t> zone_applied_;  // per actuator: live | active << 1 when the masks were built
    vector<std::uint8_t> zone_mask_, zone_active_mask_;  // per vertex: in a live zone / in an active actuator's zone

    // Live zones: every active actuator's, and released ones not yet at rest.
    void open_zones() noexcept {
        bool changed = false;
        for (std::size_t m = 0; m < activation_.size(); ++m) {
            if (activation_[m] > 0.0f) zone_live_[m] = 1;
            const std::uint8_t applied = std::uint8_t(zone_live_[m] == 1 ? 1 : 0) | std::uint8_t(activation_[m] > 0.0f ? 2 : 0);
            if (applied != zone_applied_[m]) changed = true;
        }
        if (changed) rebuild_zone_masks();
    }
    void rebuild_zone_masks() noexcept {
        std::fill(zone_mask_.begin(), zone_mask_.end(), std::uint8_t(0));
        std::fill(zone_active_mask_.begin(), zone_active_mask_.end(), std::uint8_t(0));
        for (std::size_t m = 0; m < activation_.size(); ++m) {
            const std::uint8_t live = zone_live_[m] == 1 ? 1 : 0;
            zone_applied_[m] = live | std::uint8_t(activation_[m] > 0.0f ? 2 : 0);
            if (!live) continue;
            const bool active = activation_[m] > 0.0f;
            for (std::uint32_t j = zone_start_[m]; j < zone_start_[m + 1]; ++j) {
                zone_mask_[zone_vertices_[j]] = 1;
                if (active) zone_active_mask_[zone_vertices_[j]] = 1;
            }
        }
        membrane_.solve_only(zone_mask_.data());
    }
    // A released zone whose skin (outside the active zones) is back at rest
    // within the tolerance stops being solved, and that skin is put at rest.
    void close_settled_zones() noexcept {
        const vector<glm::vec3>& x = membrane_.positions();
        const vector<glm::vec3>& r = membrane_.rest_positions();
        const float tol2 = zone_rest_tolerance_ * zone_rest_tolerance_;
        bool closed = false;
        for (std::size_t m = 0; m < activation_.size(); ++m) {
            if (!zone_live_[m] || activation_[m] > 0.0f) continue;
            bool at_rest = true;
            for (std::uint32_t j = zone_start_[m]; j < zone_start_[m + 1] && at_rest; ++j) {
                const std::uint32_t v = zone_vertices_[j];
                const glm::vec3 d = x[v] - r[v];
                if (!zone_active_mask_[v] && glm::dot(d, d) > tol2) at_rest = false;
            }
            if (!at_rest) continue;
            zone_live_[m] = 2;  // closing
            closed = true;
        }
        if (!closed) return;
        rebuild_zone_masks();
        for (std::size_t m = 0; m < activation_.size(); ++m) {
            if (zone_live_[m] != 2) continue;
            zone_live_[m] = 0;
            for (std::uint32_t j = zone_start_[m]; j < zone_start_[m + 1]; ++j)
                if (!zone_mask_[zone_vertices_[j]]) membrane_.put_at_rest(zone_vertices_[j]);
        }
    }
    status build_zones(float radius, const context& ctx);
};

inline result<tissue_model> tissue_model::create(const tissue_setup& setup, const context& ctx) {
    {
        status s = validate(setup.skin);
        if (!s.ok()) return s.prepend("tissue skin: ");
    }
    if (setup.muscle_count > 0 && setup.muscles == nullptr)
        return status::error(errc::invalid_argument, "%zu muscles announced, muscle array is null", setup.muscle_count);
    if (setup.muscle_count > 4096)
        return status::error(errc::invalid_argument, "%zu muscles, at most 4096", setup.muscle_count);
    tissue_model t(ctx);
    auto mem = skin_membrane::build(setup.skin, setup.fixed, setup.fix_boundary, setup.membrane, ctx);
    if (!mem) return mem.error();
    t.membrane_ = std::move(*mem);
    const std::size_t n = setup.skin.vertex_count();

    vector<muscle_binding> one = ctx.make_vector<muscle_binding>();
    t.muscle_binding_start_.push_back(0);
    for (std::size_t m = 0; m < setup.muscle_count; ++m) {
        const muscle_desc& d = setup.muscles[m];
        char prefix[96];
        std::snprintf(prefix, sizeof(prefix), "muscle %zu (%s): ", m, d.name ? d.name : "");
        auto mu = muscle::make(d, ctx);
        if (!mu) {
            status s = mu.error();
            return s.prepend(prefix);
        }
        t.muscles_.push_back(std::move(*mu));
        PELT_TRY(t.muscles_.back().bind_skin(one, setup.skin.positions));
        if (one.empty() && !setup.allow_unbound_muscles)
            return status::error(errc::invalid_argument,
                                 "muscle %zu (%s) binds no skin vertex: none lies within its influence radius %g and "
                                 "depth %g of the patch",
                                 m, d.name ? d.name : "", double(d.influence_radius), double(d.influence_depth));
        for (const muscle_binding& b : one) {
            t.bindings_.push_back(b);
            t.binding_muscle_.push_back(static_cast<std::uint32_t>(m));
        }
        t.muscle_binding_start_.push_back(static_cast<std::uint32_t>(t.bindings_.size()));
    }
    t.displacement_.assign(t.bindings_.size(), glm::vec3(0.0f));
    if (setup.pseudo_muscle_count > 0 && setup.pseudo_muscles == nullptr)
        return status::error(errc::invalid_argument, "%zu pseudo-muscles announced, array is null", setup.pseudo_muscle_count);
    if (setup.pseudo_muscle_count > 256)
        return status::error(errc::invalid_argument, "%zu pseudo-muscles, at most 256", setup.pseudo_muscle_count);
    t.pseudo_start_.push_back(0);
    for (std::size_t k = 0; k < setup.pseudo_muscle_count; ++k) {
        const pseudo_muscle_desc& p = setup.pseudo_muscles[k];
        const char* nm = p.name ? p.name : "";
        if (p.count == 0 || p.vertices == nullptr)
            return status::error(errc::invalid_argument, "pseudo-muscle %zu (%s) moves no vertex", k, nm);
        if (!detail::finite3(p.pivot) || !detail::finite3(p.axis) || !detail::finite3(p.translation) ||
            !std::isfinite(p.angle) || std::fabs(p.angle) > 3.1415927f)
            return status::error(errc::invalid_argument,
                                 "pseudo-muscle %zu (%s): pivot, axis and translation must be finite and |angle| <= pi", k, nm);
        if (p.angle != 0.0f && !(glm::length(p.axis) > 0.0f))
            return status::error(errc::degenerate_input, "pseudo-muscle %zu (%s) rotates about a zero axis", k, nm);
        for (std::size_t i = 0; i < p.count; ++i) {
            if (p.vertices[i] >= n)
                return status::error(errc::invalid_argument, "pseudo-muscle %zu (%s) vertex %u is out of range (%zu)", k,
                                     nm, p.vertices[i], n);
            const float w = p.weights ? p.weights[i] : 1.0f;
            if (!(w > 0.0f && w <= 1.0f))
                return status::error(errc::invalid_argument, "pseudo-muscle %zu (%s) weight %g must be in (0, 1]", k, nm,
                                     double(w));
            t.pseudo_vertices_.push_back(p.vertices[i]);
            t.pseudo_weights_.push_back(w);
        }
        t.pseudo_.push_back(p);
        t.pseudo_.back().vertices = nullptr;  // copied above; the caller's arrays may go
        t.pseudo_.back().weights = nullptr;
        t.pseudo_.back().name = nullptr;
        t.pseudo_start_.push_back(static_cast<std::uint32_t>(t.pseudo_vertices_.size()));
    }
    t.activation_.assign(setup.muscle_count + setup.pseudo_muscle_count, 0.0f);

    // Vertex -> bindings (muscle order within a vertex), and attachment weights.
    vector<std::uint32_t> count = ctx.make_vector<std::uint32_t>(n, 0u);
    for (const muscle_binding& b : t.bindings_) ++count[b.vertex];
    vector<std::uint32_t> slot = ctx.make_vector<std::uint32_t>(n, 0xFFFFFFFFu);
    for (std::size_t i = 0; i < n; ++i)
        if (count[i]) {
            slot[i] = static_cast<std::uint32_t>(t.bound_vertices_.size());
            t.bound_vertices_.push_back(static_cast<std::uint32_t>(i));
        }
    t.vertex_binding_start_.assign(t.bound_vertices_.size() + 1, 0u);
    for (std::size_t k = 0; k < t.bound_vertices_.size(); ++k)
        t.vertex_binding_start_[k + 1] = t.vertex_binding_start_[k] + count[t.bound_vertices_[k]];
    t.vertex_bindings_.resize(t.bindings_.size());
    {
        vector<std::uint32_t> fill(t.vertex_binding_start_.begin(), t.vertex_binding_start_.end() - 1,
                                   ctx.allocator_for<std::uint32_t>());
        for (std::size_t b = 0; b < t.bindings_.size(); ++b)
            t.vertex_bindings_[fill[slot[t.bindings_[b].vertex]]++] = static_cast<std::uint32_t>(b);
    }
    vector<float> weight = ctx.make_vector<float>(n, 0.0f);
    for (const muscle_binding& b : t.bindings_) weight[b.vertex] += b.weight;
    for (std::size_t j = 0; j < t.pseudo_vertices_.size(); ++j) weight[t.pseudo_vertices_[j]] += t.pseudo_weights_[j];
    for (std::size_t i = 0; i < n; ++i)
        if (weight[i] > 0.0f) t.driven_.push_back(static_cast<std::uint32_t>(i));
    t.vertex_displacement_.assign(n, glm::vec3(0.0f));
    for (float& w : weight) w = w > 1.0f ? 1.0f : w;
    PELT_TRY(t.membrane_.set_attachment_weights(weight.data(), n));
    // The membrane's fibre frames: a triangle takes the fibre direction of
    // its corners' strongest binding (the fallback axis where none is bound).
    {
        vector<std::uint32_t> best = ctx.make_vector<std::uint32_t>(n, 0xFFFFFFFFu);
        for (std::size_t b = 0; b < t.bindings_.size(); ++b) {
            const std::uint32_t v = t.bindings_[b].vertex;
            if (best[v] == 0xFFFFFFFFu || t.bindings_[b].weight > t.bindings_[best[v]].weight)
                best[v] = static_cast<std::uint32_t>(b);
        }
        const std::size_t tc = setup.skin.triangle_count();
        vector<glm::vec3> dirs = ctx.make_vector<glm::vec3>(tc, glm::vec3(0.0f));
        for (std::size_t k = 0; k < tc; ++k) {
            const glm::uvec3 f = setup.skin.triangle(k);
            std::uint32_t pick = 0xFFFFFFFFu;
            for (std::uint32_t v : {f.x, f.y, f.z})
                if (best[v] != 0xFFFFFFFFu && (pick == 0xFFFFFFFFu || t.bindings_[best[v]].weight > t.bindings_[pick].weight))
                    pick = best[v];
            if (pick == 0xFFFFFFFFu) continue;
            const muscle_binding& b = t.bindings_[pick];
            dirs[k] = glm::vec3(t.muscles_[t.binding_muscle_[pick]].fibre_direction(b.u, b.v));
        }
        PELT_TRY(t.membrane_.set_fibre_directions(dirs.data(), tc));
    }
    if (!(setup.zone_radius >= 0.0f && setup.zone_radius < 1e6f) ||
        !(setup.zone_rest_tolerance > 0.0f && setup.zone_rest_tolerance < 1e6f))
        return status::error(errc::invalid_argument,
                             "tissue zone radius %g must be >= 0 (0: no zones) and the zone rest tolerance %g > 0, both "
                             "finite",
                             double(setup.zone_radius), double(setup.zone_rest_tolerance));
    if (setup.zone_radius > 0.0f) {
        t.zone_rest_tolerance_ = setup.zone_rest_tolerance;
        PELT_TRY(t.build_zones(setup.zone_radius, ctx));
    }

    // Action units.
    if (setup.action_units || setup.action_unit_count > 0) {
        auto a = action_unit_map::make(setup.action_units, setup.action_unit_count, t.activation_.size(), ctx);
        if (!a) return a.error();
        t.aus_ = std::move(*a);
    } else {
        vector<const char*> names = ctx.make_vector<const char*>();
        for (std::size_t m = 0; m < setup.muscle_count; ++m) names.push_back(setup.muscles[m].name);
        for (std::size_t k = 0; k < setup.pseudo_muscle_count; ++k) names.push_back(setup.pseudo_muscles[k].name);
        auto a = action_unit_map::from_names(names.data(), names.size(), ctx);
        if (!a) return a.error();
        t.aus_ = std::move(*a);
    }
    return t;
}

// One Dijkstra per actuator from the vertices it drives over the membrane's
// springs, cut at `radius`.
inline status tissue_model::build_zones(float radius, const context& ctx) {
    const std::size_t n = membrane_.vertex_count(), na = activation_.size();
    vector<float> dist = ctx.make_vector<float>(n, std::numeric_limits<float>::infinity());
    vector<std::uint32_t> touched = ctx.make_vector<std::uint32_t>();
    struct item {
        float d;
        std::uint32_t v;
        bool operator<(const item& o) const noexcept { return d > o.d || (d == o.d && v > o.v); }  // min-heap
    };
    vector<item> heap = ctx.make_vector<item>();
    zone_start_.assign(1, 0u);
    for (std::size_t m = 0; m < na; ++m) {
        touched.clear();
        heap.clear();
        auto seed = [&](std::uint32_t v) {
            if (dist[v] == 0.0f) return;
            if (dist[v] == std::numeric_limits<float>::infinity()) touched.push_back(v);
            dist[v] = 0.0f;
            heap.push_back({0.0f, v});
            std::push_heap(heap.begin(), heap.end());
        };
        if (m < muscles_.size()) {
            for (std::uint32_t b = muscle_binding_start_[m]; b < muscle_binding_start_[m + 1]; ++b) seed(bindings_[b].vertex);
        } else {
            const std::size_t k = m - muscles_.size();
            for (std::uint32_t j = pseudo_start_[k]; j < pseudo_start_[k + 1]; ++j) seed(pseudo_vertices_[j]);
        }
        while (!heap.empty()) {
            std::pop_heap(heap.begin(), heap.end());
            const item it = heap.back();
            heap.pop_back();
            if (it.d > dist[it.v]) continue;
            for (std::uint32_t k = 0; k < membrane_.neighbour_count(it.v); ++k) {
                const std::uint32_t o = membrane_.neighbour(it.v, k);
                const float d = it.d + membrane_.neighbour_rest_length(it.v, k);
                if (d > radius || !(d < dist[o])) continue;
                if (dist[o] == std::numeric_limits<float>::infinity()) touched.push_back(o);
                dist[o] = d;
                heap.push_back({d, o});
                std::push_heap(heap.begin(), heap.end());
            }
        }
        std::sort(touched.begin(), touched.end());
        for (std::uint32_t v : touched) {
            zone_vertices_.push_back(v);
            dist[v] = std::numeric_limits<float>::infinity();
        }
        if (zone_vertices_.size() >= 0xFFFFFFFFu)
            return status::error(errc::out_of_memory, "tissue zones hold more than 2^32 vertices: lower zone_radius");
        zone_start_.push_back(static_cast<std::uint32_t>(zone_vertices_.size()));
    }
    zone_live_.assign(na, std::uint8_t(0));
    zone_applied_.assign(na, std::uint8_t(0));
    zone_mask_.assign(n, std::uint8_t(0));
    zone_active_mask_.assign(n, std::uint8_t(0));
    zones_ = true;
    membrane_.solve_only(zone_mask_.data());
    return status::success();
}

PELT_NAMESPACE_END

#endif  // PELT_TISSUE_TISSUE_MODEL_HPP
