// pelt/anatomy/builtin_creature.hpp - a procedural dog head in the spirit of
// "Londra", the creature of "Anatomy-guided bottom-up creature skinning"
// (Navarro Newball, Herrera Botero, Loaiza Buitrago): a skull (cranium and
// muzzle) with a mandible and teeth, twenty-three facial muscles per side as
// capsule chains, eyeballs, a nose and a tongue, neck and ear marker spheres;
// and its feature-point recipe with topology rules, so a whole skin can be
// grown with no input files.
//
// Units are meters: the default head is about 0.24 m from the back of the
// skull to the nose. +x is the dog's left, +y up, +z forward; the mirror
// plane is x = 0. Parameters scale the whole head, stretch the muzzle, scale
// the ears, and spread the eyes; the seed adds small deterministic
// variations (a few percent) to the bones.
//
// Complexity: O(vertices of the bone meshes), a few thousand. Allocations:
// the anatomy's meshes and vectors (context allocator), names (pelt::name_string, in place).
#ifndef PELT_ANATOMY_BUILTIN_CREATURE_HPP
#define PELT_ANATOMY_BUILTIN_CREATURE_HPP

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/anatomy/muscle_sheet.hpp"
#include "pelt/anatomy/feature_points.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/random.hpp"
#include "pelt/core/shapes.hpp"
#include "pelt/core/status.hpp"
#include "pelt/geometry/subdivision.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string_view>

PELT_NAMESPACE_BEGIN

struct creature_params {
    std::uint64_t seed = 1;
    float size = 1.0f;          ///< overall scale (1: a ~0.24 m head); 0.05 .. 50
    float snout_length = 1.0f;  ///< muzzle length factor; 0.5 .. 2
    float ear_size = 1.0f;      ///< ear marker scale; 0.3 .. 3
    float eye_spacing = 1.0f;   ///< eye distance from the midline factor; 0.7 .. 1.4
};

namespace detail {

/// The head's shape transform: muzzle stretch, then overall size.
struct creature_shape {
    float size, snout;
    glm::vec3 operator()(glm::vec3 p) const noexcept {
        const float pivot = 0.04f;  // in front of the eyes: the cranium and the eyes keep their place
        if (p.z > pivot) p.z = pivot + (p.z - pivot) * snout;
        return p * size;
    }
};

/// Append an ellipsoid (a unit icosphere of `levels` Loop levels, pushed onto
/// the sphere, then scaled) to `m`; `bend` lowers its front (a muzzle droop).
inline status append_ellipsoid(mesh& m, const glm::vec3& centre, const glm::vec3& radii, int levels,
                               const creature_shape& shape, const context& ctx) {
    mesh ico(ctx);
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    const glm::vec3 p[12] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                             {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (const glm::vec3& q : p) ico.positions.push_back(glm::normalize(q));
    const std::uint32_t idx[60] = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,
                                   3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
    ico.indices.assign(idx, idx + 60);
    auto sub = loop_subdivider::build(ico, levels, {}, ctx);
    if (!sub) return sub.error();
    vector<glm::vec3> pos = ctx.make_vector<glm::vec3>(sub->vertex_count());
    PELT_TRY(sub->evaluate(pos.data(), ico.positions.data()));
    const std::uint32_t base = static_cast<std::uint32_t>(m.positions.size());
    for (const glm::vec3& q : pos) m.positions.push_back(shape(centre + radii * glm::normalize(q)));
    for (std::uint32_t i : sub->indices()) m.indices.push_back(base + i);
    return status::success();
}

struct muscle_spec {
    const char* name;
    const char* region;
    float radius;
    int count;
    float pts[4][3];
};

/// The twenty-three facial muscles of the left side (x > 0), as centerline
/// chains of up to four points (unused points are zero).
inline const muscle_spec* creature_muscles(std::size_t& n) noexcept {
    static const muscle_spec table[] = {
        {"temporalis", "skull", 0.008f, 3, {{0.020f, 0.072f, -0.050f}, {0.040f, 0.052f, -0.030f}, {0.046f, 0.022f, -0.010f}, {0, 0, 0}}},
        {"masseter", "jaw", 0.010f, 3, {{0.046f, 0.002f, 0.000f}, {0.040f, -0.024f, 0.020f}, {0.032f, -0.040f, 0.030f}, {0, 0, 0}}},
        {"zygomaticus", "cheek", 0.003f, 3, {{0.046f, 0.006f, -0.010f}, {0.036f, -0.010f, 0.030f}, {0.031f, -0.018f, 0.045f}, {0, 0, 0}}},
        {"levator_labii_superioris", "muzzle", 0.003f, 3, {{0.022f, 0.034f, 0.055f}, {0.024f, 0.012f, 0.080f}, {0.022f, -0.008f, 0.100f}, {0, 0, 0}}},
        {"levator_nasolabialis", "muzzle", 0.003f, 3, {{0.012f, 0.036f, 0.056f}, {0.016f, 0.028f, 0.090f}, {0.014f, 0.016f, 0.112f}, {0, 0, 0}}},
        {"caninus", "muzzle", 0.003f, 2, {{0.026f, 0.010f, 0.070f}, {0.027f, -0.011f, 0.082f}, {0, 0, 0}, {0, 0, 0}}},
        {"orbicularis_oris_upper", "mouth", 0.003f, 4, {{0.008f, -0.016f, 0.117f}, {0.020f, -0.018f, 0.095f}, {0.027f, -0.019f, 0.060f}, {0.030f, -0.020f, 0.030f}}},
        {"orbicularis_oris_lower", "mouth", 0.003f, 4, {{0.008f, -0.028f, 0.111f}, {0.019f, -0.029f, 0.090f}, {0.026f, -0.027f, 0.060f}, {0.029f, -0.024f, 0.033f}}},
        {"buccinator", "cheek", 0.005f, 2, {{0.030f, -0.018f, 0.020f}, {0.027f, -0.020f, 0.060f}, {0, 0, 0}, {0, 0, 0}}},
        {"depressor_labii_inferioris", "jaw", 0.003f, 2, {{0.030f, -0.040f, 0.030f}, {0.021f, -0.040f, 0.085f}, {0, 0, 0}, {0, 0, 0}}},
        {"mentalis", "jaw", 0.003f, 2, {{0.006f, -0.040f, 0.100f}, {0.008f, -0.046f, 0.110f}, {0, 0, 0}, {0, 0, 0}}},
        {"orbicularis_oculi", "skull", 0.003f, 3, {{0.030f, 0.056f, 0.020f}, {0.040f, 0.052f, 0.035f}, {0.043f, 0.038f, 0.050f}, {0, 0, 0}}},
        {"levator_anguli_oculi", "skull", 0.002f, 2, {{0.012f, 0.062f, 0.010f}, {0.022f, 0.054f, 0.030f}, {0, 0, 0}, {0, 0, 0}}},
        {"retractor_anguli_oculi", "skull", 0.002f, 2, {{0.046f, 0.032f, 0.030f}, {0.050f, 0.026f, 0.000f}, {0, 0, 0}, {0, 0, 0}}},
        {"frontalis", "skull", 0.003f, 3, {{0.006f, 0.078f, -0.030f}, {0.015f, 0.068f, 0.000f}, {0.020f, 0.058f, 0.020f}, {0, 0, 0}}},
        {"malaris", "cheek", 0.003f, 2, {{0.040f, 0.020f, 0.045f}, {0.045f, 0.005f, 0.020f}, {0, 0, 0}, {0, 0, 0}}},
        {"platysma", "neck", 0.004f, 3, {{0.035f, -0.045f, 0.000f}, {0.042f, -0.050f, -0.050f}, {0.046f, -0.052f, -0.095f}, {0, 0, 0}}},
        {"sphincter_colli", "neck", 0.004f, 2, {{0.042f, -0.030f, -0.060f}, {0.050f, -0.030f, -0.100f}, {0, 0, 0}, {0, 0, 0}}},
        {"auricularis_rostralis", "skull", 0.002f, 2, {{0.030f, 0.068f, -0.030f}, {0.040f, 0.066f, -0.045f}, {0, 0, 0}, {0, 0, 0}}},
        {"auricularis_caudalis", "skull", 0.003f, 2, {{0.020f, 0.070f, -0.085f}, {0.036f, 0.066f, -0.062f}, {0, 0, 0}, {0, 0, 0}}},
        {"zygomaticoauricularis", "cheek", 0.002f, 2, {{0.047f, 0.032f, -0.030f}, {0.046f, 0.016f, 0.015f}, {0, 0, 0}, {0, 0, 0}}},
        {"nasalis", "muzzle", 0.002f, 2, {{0.006f, 0.030f, 0.100f}, {0.010f, 0.020f, 0.116f}, {0, 0, 0}, {0, 0, 0}}},
        {"digastricus", "jaw", 0.004f, 2, {{0.020f, -0.046f, 0.000f}, {0.025f, -0.050f, -0.040f}, {0, 0, 0}, {0, 0, 0}}},
    };
    n = sizeof(table) / sizeof(table[0]);
    return table;
}

inline status check_creature_params(const creature_params& p) {
    auto bad = [](float v, float lo, float hi) { return !(v >= lo && v <= hi); };
    if (bad(p.size, 0.05f, 50.0f)) return status::error(errc::invalid_argument, "creature size %g must be within 0.05 .. 50", double(p.size));
    if (bad(p.snout_length, 0.5f, 2.0f))
        return status::error(errc::invalid_argument, "creature snout_length %g must be within 0.5 .. 2", double(p.snout_length));
    if (bad(p.ear_size, 0.3f, 3.0f)) return status::error(errc::invalid_argument, "creature ear_size %g must be within 0.3 .. 3", double(p.ear_size));
    if (bad(p.eye_spacing, 0.7f, 1.4f))
        return status::error(errc::invalid_argument, "creature eye_spacing %g must be within 0.7 .. 1.4", double(p.eye_spacing));
    return status::success();
}

/// Key positions shared by the anatomy and its recipe (before the shape transform).
struct creature_layout {
    glm::vec3 eye{0.032f, 0.030f, 0.028f};
    float eye_radius = 0.013f;
    glm::vec3 nose{0.0f, 0.012f, 0.120f};
    float nose_radius = 0.016f;
    glm::vec3 ear[3];
    float ear_radius[3];
    glm::vec3 neck[3] = {{0.0f, -0.020f, -0.085f}, {0.0f, -0.035f, -0.115f}, {0.0f, -0.050f, -0.145f}};
    float neck_radius[3] = {0.050f, 0.052f, 0.054f};

    explicit creature_layout(const creature_params& p) {
        eye.x *= p.eye_spacing;
        const glm::vec3 root(0.036f, 0.066f, -0.050f);
        const glm::vec3 dir[3] = {{0.0f, 0.0f, 0.0f}, {0.016f, 0.026f, -0.008f}, {0.030f, 0.050f, -0.012f}};
        const float rad[3] = {0.016f, 0.012f, 0.006f};
        for (int k = 0; k < 3; ++k) {
            ear[k] = root + p.ear_size * dir[k];
            // The root ring grows slower than the ear, so it stays on its side of the plane.
            ear_radius[k] = rad[k] * (k == 0 ? std::sqrt(p.ear_size) : p.ear_size);
        }
    }
};

/// The built-in creature's patch muscles (Wu's B-spline sheets): every
/// muscle chain of the table becomes an open sheet whose centre fibre runs
/// through the chain (origin first), spread across the skin's outward
/// direction; the orbicularis oris is one closed ring through the upper and
/// lower lip chains of both sides, the orbicularis oculi a ring around each
/// eye whose inner half is its palpebral sub-muscle, and the frontalis is
/// split into medial and lateral sub-muscles. The right side is the
/// symmetry copy of the left. Names follow FACS where one fits, so the
/// action-unit table finds them.
inline const char* builtin_sheet_name(const char* chain) noexcept {
    static const char* const map[][2] = {
        {"zygomaticus", "zygomaticus_major"},          {"levator_labii_superioris", "levator_labii"},
        {"levator_nasolabialis", "levator_labii_alaeque_nasi"}, {"caninus", "levator_anguli_oris"},
        {"depressor_labii_inferioris", "depressor_labii"},
    };
    for (const auto& m : map)
        if (std::strcmp(m[0], chain) == 0) return m[1];
    return chain;
}

inline status sheet_along_chain(muscle_sheet& out, const glm::vec3* pts, int count, float width,
                                const glm::vec3& centre, const context& ctx) {
    vector<glm::dvec3> q = ctx.make_vector<glm::dvec3>();
    for (int k = 0; k < count; ++k) q.push_back(glm::dvec3(pts[k]));
    auto c = cubic_bspline<glm::dvec3>::interpolate(q.data(), q.size(), false, ctx);
    if (!c) return c.error();
    out.count_u = 5;
    out.count_v = 3;
    out.closed_v = false;
    out.control.resize(15);
    for (std::uint32_t i = 0; i < out.count_u; ++i) {
        const double t = double(i) / double(out.count_u - 1);
        const glm::dvec3 x = c->point(t), tan = c->derivative(t);
        glm::dvec3 across = glm::cross(glm::normalize(x - glm::dvec3(centre)), tan);
        across /= std::max(1e-30, glm::length(across));
        for (std::uint32_t j = 0; j < out.count_v; ++j)
            out.control[std::size_t(j) * out.count_u + i] = glm::vec3(x + across * ((double(j) - 1.0) * 0.5 * double(width)));
    }
    return status::success();
}

inline status ring_sheet(muscle_sheet& out, const glm::vec3* ring, std::size_t count, float inner_fraction,
                         const context& ctx) {
    vector<glm::dvec3> q = ctx.make_vector<glm::dvec3>();
    glm::dvec3 mid(0.0);
    for (std::size_t k = 0; k < count; ++k) {
        q.push_back(glm::dvec3(ring[k]));
        mid += q.back();
    }
    mid /= double(count);
    auto c = cubic_bspline<glm::dvec3>::interpolate(q.data(), q.size(), true, ctx);
    if (!c) return c.error();
    out.count_u = 4;
    out.count_v = 16;
    out.closed_v = true;
    out.anchor = 1.0f;  // the inner ring (a ring muscle contracts toward its centre and does not use it)
    out.control.resize(std::size_t(out.count_u) * out.count_v);
    for (std::uint32_t j = 0; j < out.count_v; ++j) {
        const glm::dvec3 r = c->point(double(j) / double(out.count_v));
        for (std::uint32_t i = 0; i < out.count_u; ++i)
            out.control[std::size_t(j) * out.count_u + i] =
                glm::vec3(r + (mid - r) * (double(inner_fraction) * double(i) / double(out.count_u - 1)));
    }
    return status::success();
}

inline status add_builtin_muscle_sheets(anatomy& a, const creature_params& p, const creature_shape& shape,
                                        const creature_layout& lay, const context& ctx) {
    std::size_t nm = 0;
    const muscle_spec* ms = creature_muscles(nm);
    const glm::vec3 centre = shape(glm::vec3(0.0f, 0.005f, 0.02f));
    auto push_pair = [&](muscle_sheet& left) -> status {
        PELT_TRY(validate(left));
        muscle_sheet right(ctx);
        name_string rn(left.name.view().substr(0, left.name.size() - 1));
        rn.push_back('R');
        PELT_TRY(mirror_muscle_sheet(right, left, a.plane, rn.c_str()));
        a.muscles.push_back(std::move(left));
        a.muscles.push_back(std::move(right));
        return status::success();
    };
    const muscle_spec* oris_upper = nullptr;
    const muscle_spec* oris_lower = nullptr;
    for (std::size_t i = 0; i < nm; ++i) {
        const muscle_spec& m = ms[i];
        if (std::strcmp(m.name, "orbicularis_oris_upper") == 0) { oris_upper = &m; continue; }
        if (std::strcmp(m.name, "orbicularis_oris_lower") == 0) { oris_lower = &m; continue; }
        if (std::strcmp(m.name, "orbicularis_oculi") == 0) continue;  // a ring around the eye, below
        glm::vec3 pts[4];
        for (int k = 0; k < m.count; ++k) pts[k] = shape(glm::vec3(m.pts[k][0], m.pts[k][1], m.pts[k][2]));
        muscle_sheet s(ctx);
        s.region = m.region;
        s.thickness = 2.0f * m.radius * p.size;
        s.influence_radius = 0.006f * p.size;
        s.influence_depth = 0.03f * p.size;
        const float width = std::max(6.0f * m.radius, 0.010f) * p.size;
        PELT_TRY(sheet_along_chain(s, pts, m.count, width, centre, ctx));
        if (std::strcmp(m.name, "frontalis") == 0) {
            // Sub-muscles by v range: the half nearer the midline is the medial part.
            muscle_sheet a0(ctx), a1(ctx);
            s.name = "frontalis.L";
            PELT_TRY(sub_muscle_sheet(a0, s, 0.0f, 1.0f, 0.0f, 0.5f, 5, 3, "", ctx));
            PELT_TRY(sub_muscle_sheet(a1, s, 0.0f, 1.0f, 0.5f, 1.0f, 5, 3, "", ctx));
            float x0 = 0.0f, x1 = 0.0f;
            for (const glm::vec3& c : a0.control) x0 += c.x;
            for (const glm::vec3& c : a1.control) x1 += c.x;
            a0.name = x0 < x1 ? "frontalis.medial.L" : "frontalis.lateral.L";
            a1.name = x0 < x1 ? "frontalis.lateral.L" : "frontalis.medial.L";
            PELT_TRY(push_pair(a0));
            PELT_TRY(push_pair(a1));
            continue;
        }
        s.name = builtin_sheet_name(m.name);
        s.name += ".L";
        PELT_TRY(push_pair(s));
    }
    // Orbicularis oculi: a ring around each eye opening; its inner half is the palpebral part.
    {
        const glm::vec3 eye = shape(lay.eye);
        const float r = lay.eye_radius * p.size;
        const glm::vec3 gaze = glm::normalize(glm::vec3(0.75f, 0.05f, 0.66f));
        glm::vec3 e1 = glm::normalize(glm::cross(gaze, glm::vec3(0, 1, 0)));
        const glm::vec3 e2 = glm::cross(e1, gaze);
        glm::vec3 ring[12];
        for (int k = 0; k < 12; ++k) {
            const float t = 6.2831853f * float(k) / 12.0f;
            ring[k] = eye + gaze * (0.75f * r) + (std::cos(t) * e1 + std::sin(t) * e2) * (1.7f * r);
        }
        muscle_sheet s(ctx);
        s.name = "orbicularis_oculi.orbital.L";
        s.region = "eye.L";
        s.thickness = 0.002f * p.size;
        s.influence_radius = 0.005f * p.size;
        s.influence_depth = 0.02f * p.size;
        s.max_contraction = 0.25f;
        PELT_TRY(ring_sheet(s, ring, 12, 0.55f, ctx));
        muscle_sheet inner(ctx);
        PELT_TRY(sub_muscle_sheet(inner, s, 0.5f, 1.0f, 0.0f, 1.0f, 3, 16, "orbicularis_oculi.palpebral.L", ctx));
        muscle_sheet outer(ctx);
        PELT_TRY(sub_muscle_sheet(outer, s, 0.0f, 0.5f, 0.0f, 1.0f, 3, 16, "orbicularis_oculi.orbital.L", ctx));
        PELT_TRY(push_pair(outer));
        PELT_TRY(push_pair(inner));
    }
    // Orbicularis oris: one ring through both lips of both sides (a midline muscle).
    if (oris_upper && oris_lower) {
        vector<glm::vec3> ring = ctx.make_vector<glm::vec3>();
        auto at = [&](const muscle_spec& m, int k, float sx) {
            return shape(glm::vec3(sx * m.pts[k][0], m.pts[k][1], m.pts[k][2]));
        };
        for (int k = 0; k < oris_upper->count; ++k) ring.push_back(at(*oris_upper, k, 1.0f));
        for (int k = oris_lower->count - 1; k >= 0; --k) ring.push_back(at(*oris_lower, k, 1.0f));
        for (int k = 0; k < oris_lower->count; ++k) ring.push_back(at(*oris_lower, k, -1.0f));
        for (int k = oris_upper->count - 1; k >= 0; --k) ring.push_back(at(*oris_upper, k, -1.0f));
        muscle_sheet s(ctx);
        s.name = "orbicularis_oris";
        s.region = "mouth";
        s.thickness = 2.0f * oris_upper->radius * p.size;
        s.influence_radius = 0.006f * p.size;
        s.influence_depth = 0.02f * p.size;
        PELT_TRY(ring_sheet(s, ring.data(), ring.size(), 0.5f, ctx));
        PELT_TRY(validate(s));
        a.muscles.push_back(std::move(s));
    }
    return status::success();
}

}  // namespace detail

/// The built-in dog head anatomy.
inline result<anatomy> make_builtin_creature(const creature_params& p, const context& ctx = default_context()) {
    PELT_TRY(detail::check_creature_params(p));
    splitmix64 rng(p.seed ^ 0x70656C74ull);
    const detail::creature_shape shape{p.size, p.snout_length};
    const detail::creature_layout lay(p);
    auto vary = [&](float amount) { return 1.0f + amount * float(rng.next_signed()); };
    anatomy a(ctx);
    a.unit_scale = 1.0f;

    auto add = [&](const char* name, part_kind kind, const char* region) -> anatomy_part& {
        anatomy_part part(ctx);
        part.name = name;
        part.kind = kind;
        part.region = region;
        a.parts.push_back(std::move(part));
        return a.parts.back();
    };
    // Skull: cranium and muzzle; mandible; teeth.
    {
        anatomy_part& skull = add("bone.skull", part_kind::bone, "skull");
        PELT_TRY(detail::append_ellipsoid(skull.mesh, {0.0f, 0.030f, -0.030f},
                                          glm::vec3(0.050f * vary(0.04f), 0.050f * vary(0.04f), 0.070f * vary(0.03f)), 3, shape, ctx));
        PELT_TRY(detail::append_ellipsoid(skull.mesh, {0.0f, 0.004f, 0.058f},
                                          glm::vec3(0.027f * vary(0.05f), 0.025f * vary(0.04f), 0.066f), 3, shape, ctx));
        anatomy_part& jaw = add("bone.mandible", part_kind::bone, "jaw");
        PELT_TRY(detail::append_ellipsoid(jaw.mesh, {0.0f, -0.036f, 0.038f},
                                          glm::vec3(0.030f * vary(0.05f), 0.011f * vary(0.05f), 0.082f), 3, shape, ctx));
        anatomy_part& teeth = add("bone.teeth", part_kind::bone, "mouth");
        for (int jawi = 0; jawi < 2; ++jawi)
            for (int side = -1; side <= 1; side += 2)
                for (int k = 0; k < 6; ++k) {
                    const float t = float(k) / 5.0f;
                    const float z = 0.108f - 0.075f * t;
                    const float x = float(side) * (0.005f + 0.017f * std::sqrt(t));
                    const bool canine = k == 1;
                    const float h = canine ? 0.007f : 0.0035f;
                    const float y = jawi == 0 ? -0.019f : -0.027f;
                    PELT_TRY(detail::append_ellipsoid(teeth.mesh, {x, y, z}, glm::vec3(0.0022f, h, 0.0025f), 1, shape, ctx));
                }
    }
    // Organs.
    for (int side = 0; side < 2; ++side) {
        const float sx = side == 0 ? 1.0f : -1.0f;
        anatomy_part& eye = add(side == 0 ? "organ.eye.L" : "organ.eye.R", part_kind::organ, side == 0 ? "eye.L" : "eye.R");
        eye.spheres.push_back({shape(glm::vec3(sx * lay.eye.x, lay.eye.y, lay.eye.z)), lay.eye_radius * p.size});
    }
    {
        anatomy_part& nose = add("organ.nose", part_kind::organ, "nose");
        nose.spheres.push_back({shape(lay.nose), lay.nose_radius * p.size});
        anatomy_part& tongue = add("organ.tongue", part_kind::organ, "mouth");
        const glm::vec3 t[3] = {{0.0f, -0.024f, 0.0f}, {0.0f, -0.024f, 0.060f}, {0.0f, -0.022f, 0.098f}};
        for (int k = 0; k < 2; ++k) tongue.capsules.push_back({shape(t[k]), shape(t[k + 1]), 0.008f * p.size});
    }
    // Muscles, both sides.
    std::size_t nm = 0;
    const detail::muscle_spec* ms = detail::creature_muscles(nm);
    for (int side = 0; side < 2; ++side) {
        const float sx = side == 0 ? 1.0f : -1.0f;
        for (std::size_t i = 0; i < nm; ++i) {
            name_string name("muscle.");
            name.append(ms[i].name).append(side == 0 ? ".L" : ".R");
            anatomy_part& m = add(name.c_str(), part_kind::muscle, ms[i].region);
            for (int k = 0; k + 1 < ms[i].count; ++k) {
                const glm::vec3 pa(sx * ms[i].pts[k][0], ms[i].pts[k][1], ms[i].pts[k][2]);
                const glm::vec3 pb(sx * ms[i].pts[k + 1][0], ms[i].pts[k + 1][1], ms[i].pts[k + 1][2]);
                m.capsules.push_back({shape(pa), shape(pb), ms[i].radius * p.size});
            }
        }
    }
    PELT_TRY(detail::add_builtin_muscle_sheets(a, p, shape, lay, ctx));
    // Markers: neck along its axis; ears from root to tip.
    for (int k = 0; k < 3; ++k) {
        name_string name("marker.neck.");
        name.append_number(static_cast<unsigned>(k));
        anatomy_part& m = add(name.c_str(), part_kind::marker, "neck");
        m.spheres.push_back({shape(lay.neck[k]), lay.neck_radius[k] * p.size});
    }
    for (int side = 0; side < 2; ++side) {
        const float sx = side == 0 ? 1.0f : -1.0f;
        for (int k = 0; k < 3; ++k) {
            name_string name("marker.ear.");
            name.append(side == 0 ? "L." : "R.").append_number(static_cast<unsigned>(k));
            anatomy_part& m = add(name.c_str(), part_kind::marker, side == 0 ? "ear_root.L" : "ear_root.R");
            m.fit = false;  // the ear grows out of the skin: its markers stay outside
            m.spheres.push_back({shape(glm::vec3(sx * lay.ear[k].x, lay.ear[k].y, lay.ear[k].z)), lay.ear_radius[k] * p.size});
        }
    }
    PELT_TRY(validate(a));
    return a;
}

/// The feature-point recipe of the built-in creature (skin side: left, x > 0).
inline skin_recipe builtin_creature_recipe(const creature_params& p, const context& ctx = default_context()) {
    skin_recipe r(ctx);
    const float s = p.size;
    const detail::creature_layout lay(p);
    const detail::creature_shape shape{p.size, p.snout_length};
    auto gen = [&](const char* name, generator_kind kind) -> feature_generator& {
        feature_generator g(ctx);
        g.name = name;
        g.kind = kind;
        r.generators.push_back(std::move(g));
        return r.generators.back();
    };
    // The midline profile: top of the head, the muzzle, the nose (as seen
    // across the plane), each swept by rays from its own centre.
    {
        feature_generator& g = gen("profile.top", generator_kind::plane_outline);
        g.parts = {"bone.skull"};
        g.angle_begin_deg = 160.0f;
        g.angle_end_deg = 40.0f;
        g.count = 10;
        g.threshold = 0.004f * s;
        g.region = "skull";
        g.points = {shape(glm::vec3(0.0f, 0.030f, -0.030f))};
    }
    {
        feature_generator& g = gen("profile.muzzle", generator_kind::plane_outline);
        g.parts = {"bone.skull"};
        g.angle_begin_deg = 105.0f;
        g.angle_end_deg = 45.0f;
        g.count = 7;
        g.threshold = 0.004f * s;
        g.region = "muzzle";
        g.points = {shape(glm::vec3(0.0f, 0.004f, 0.058f))};
    }
    {
        feature_generator& g = gen("nose", generator_kind::plane_outline);
        g.parts = {"organ.nose", "bone.skull"};
        g.angle_begin_deg = 70.0f;
        g.angle_end_deg = -80.0f;
        g.count = 7;
        g.threshold = 0.003f * s;
        g.points = {shape(lay.nose)};
    }
    // Lips along the orbicularis oris (front to the mouth corner).
    for (int k = 0; k < 2; ++k) {
        feature_generator& g = gen(k == 0 ? "mouth.upper" : "mouth.lower", generator_kind::muscle_path);
        g.parts = {k == 0 ? "muscle.orbicularis_oris_upper.L" : "muscle.orbicularis_oris_lower.L"};
        g.count = 6;
        g.threshold = 0.002f * s;
        g.hole = true;
    }
    {
        feature_generator& g = gen("profile.bottom", generator_kind::plane_outline);
        // The mandible and what hangs below it (the throat muscles, the
        // tongue): the skin is lifted from the plane, so its lower outline
        // must already pass under them.
        g.parts = {"bone.mandible", "muscle.digastricus.L", "muscle.platysma.L", "muscle.sphincter_colli.L",
                   "muscle.masseter.L", "organ.tongue"};
        // Aim the first ray at the chin, whatever the muzzle length.
        const glm::vec3 centre = shape(glm::vec3(0.0f, -0.005f, 0.02f));
        const glm::vec3 chin = shape(glm::vec3(0.0f, -0.038f, 0.105f));
        g.angle_begin_deg = std::atan2(chin.y - centre.y, chin.z - centre.z) * 57.29578f;
        g.angle_end_deg = -150.0f;
        g.count = 10;
        g.points = {centre};
        g.threshold = 0.004f * s;
    }
    // Neck rings at D0, D1, D2 around the neck markers' axis; the last is the opening.
    for (int k = 0; k < 3; ++k) {
        const char* names[3] = {"neck.0", "neck.1", "neck.lower"};
        feature_generator& g = gen(names[k], generator_kind::marker_axis);
        g.parts = {"marker.neck.0", "marker.neck.1", "marker.neck.2"};
        g.radii = {lay.neck_radius[0] * s + 0.004f * s, lay.neck_radius[1] * s + 0.004f * s, lay.neck_radius[2] * s + 0.004f * s};
        g.ring_begin = k;
        g.ring_end = k + 1;
        g.count = 7;
        g.region = k == 2 ? "neck.lower" : "neck";
        g.hole = k == 2;
    }
    // Eyelids (Fig. 4A): the opening ring and an outer ring.
    {
        feature_generator& g = gen("eye.L", generator_kind::eyelid_ring);
        g.parts = {"organ.eye.L"};
        g.count = 10;
        g.distance = 0.0015f * s;
        g.inclination_deg = 50.0f;
        g.direction = glm::vec3(0.75f, 0.12f, 0.65f);
        g.hole = true;
        g.closed = true;
    }
    {
        feature_generator& g = gen("eye.L.outer", generator_kind::eyelid_ring);
        g.parts = {"organ.eye.L"};
        g.count = 10;
        g.distance = 0.006f * s;
        g.inclination_deg = 80.0f;
        g.direction = glm::vec3(0.75f, 0.12f, 0.65f);
        g.region = "skull";
    }
    // Ear root (Fig. 4B): only the root ring is projected; a centre point closes it.
    {
        feature_generator& g = gen("ear_root.L", generator_kind::marker_axis);
        g.parts = {"marker.ear.L.0", "marker.ear.L.1", "marker.ear.L.2"};
        g.count = 8;
        g.angle_begin_deg = 0.0f;
        g.angle_end_deg = 360.0f;
        g.closed = true;
        g.projected_rings = 1;
    }
    {
        feature_generator& g = gen("ear_root.L.centre", generator_kind::points);
        g.points = {shape(lay.ear[0]) + glm::vec3(0.006f * s, 0.0f, 0.0f)};  // lateral only: projects onto the ring's centre
        g.region = "skull";
    }
    // The lateral surface: points at a threshold along the muscles.
    std::size_t nm = 0;
    const detail::muscle_spec* ms = detail::creature_muscles(nm);
    for (std::size_t i = 0; i < nm; ++i) {
        const std::string_view n = ms[i].name;
        if (n == "orbicularis_oris_upper" || n == "orbicularis_oris_lower" || n == "auricularis_rostralis" ||
            n == "levator_anguli_oculi" || n == "sphincter_colli" || n == "retractor_anguli_oculi")
            continue;
        name_string gname("muscle.");
        gname.append(n);
        feature_generator& g = gen(gname.c_str(), generator_kind::muscle_path);
        g.parts.push_back(name_string(gname).append(".L"));
        g.count = ms[i].count + 1;
        g.threshold = 0.004f * s;
    }
    // Rounding points over the bones' lateral faces (on their ellipsoids,
    // one threshold out), so the skin is not pulled flat between muscles.
    {
        struct dome {
            const char* name;
            const char* region;
            glm::vec3 c, r;
            float theta[2];
            int phis;
            float phi[6];
        };
        const dome domes[3] = {
            {"cranium.dome", "skull", {0.0f, 0.030f, -0.030f}, {0.050f, 0.050f, 0.070f}, {35.0f, 62.0f}, 6, {0, 60, 120, 180, 240, 300}},
            {"muzzle.dome", "muzzle", {0.0f, 0.004f, 0.058f}, {0.027f, 0.025f, 0.066f}, {40.0f, 62.0f}, 4, {-40, 0, 40, 80, 0, 0}},
            {"jaw.dome", "jaw", {0.0f, -0.036f, 0.038f}, {0.030f, 0.011f, 0.082f}, {45.0f, 45.0f}, 3, {200, 250, 320, 0, 0, 0}},
        };
        for (const dome& d : domes) {
            feature_generator& g = gen(d.name, generator_kind::points);
            g.region = d.region;
            for (int t = 0; t < 2; ++t) {
                if (t == 1 && d.theta[1] == d.theta[0]) break;
                const float th = d.theta[t] * 0.017453293f;
                for (int k = 0; k < d.phis; ++k) {
                    const float ph = d.phi[k] * 0.017453293f;
                    const glm::vec3 u(std::cos(th), std::sin(th) * std::sin(ph), std::sin(th) * std::cos(ph));
                    const glm::vec3 rr = d.r + glm::vec3(0.004f);
                    g.points.push_back(shape(d.c + rr * u));
                }
            }
        }
    }
    {
        feature_generator& g = gen("cranium.side", generator_kind::extremes);
        g.parts = {"bone.skull"};
        g.which = extreme_left;
        g.threshold = 0.004f * s;
    }
    {
        feature_generator& g = gen("nose.side", generator_kind::extremes);
        g.parts = {"organ.nose"};
        g.which = extreme_left;
        g.threshold = 0.002f * s;
        g.region = "muzzle";
    }
    r.outline = {"profile.top", "profile.muzzle", "nose", "mouth.upper", "-mouth.lower", "profile.bottom", "neck.0[-1]", "neck.1[-1]",
                 "-neck.lower", "neck.1[0]", "neck.0[0]"};
    // The ear root is not a hole: its ring projects to a thin ellipse whose
    // tips form three-point triangles; the ear attaches to a closed patch
    // (ring plus centre) instead.
    const char* const holes[] = {"eye.L", "nose", "mouth"};
    r.rules.push_back(holes_rule(holes, ctx));
    r.rules.push_back(lower_neck_rule(ctx));
    return r;
}

PELT_NAMESPACE_END

#endif  // PELT_ANATOMY_BUILTIN_CREATURE_HPP
