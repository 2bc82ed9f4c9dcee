// pelt/anatomy/sampling.hpp - what a skin must enclose and what it measures
// distances to: points sampled on an anatomy, and a compound BVH over it.
//
// Sampling: every vertex of every part mesh, and points on the surfaces of
// spheres (Fibonacci spiral) and capsules (rings along the axis plus the two
// caps), about `spacing` apart. O(total vertices + samples), appends to the
// caller's vector. The BVH: one triangle BVH per part mesh, one sphere BVH
// over every sphere, one capsule BVH over every capsule; O(N log N), allocated
// through the context. Both deterministic; parts with `fit == false` are left
// out of both.
#ifndef PELT_ANATOMY_SAMPLING_HPP
#define PELT_ANATOMY_SAMPLING_HPP

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"
#include "pelt/geometry/bvh.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>

PELT_NAMESPACE_BEGIN

struct anatomy_sampling_options {
    float spacing = 0.0f;          ///< distance between samples on spheres and capsules; 0: the warm towel threshold
    std::size_t max_samples_per_shape = 4096;
    bool include_markers = true;   ///< marker spheres must end inside the skin too
};

/// Points that must end inside the skin: every mesh vertex of every part
/// (parts with `fit == false` are left out), and
/// samples on the surfaces of spheres (Fibonacci spiral) and capsules (rings
/// along the axis plus the two caps), spaced about `spacing` apart.
/// O(total vertices + samples); appends to `out`.
inline status sample_anatomy(vector<glm::vec3>& out, const anatomy& a, const anatomy_sampling_options& o = {}) {
    if (!(o.spacing > 0.0f) || !std::isfinite(o.spacing))
        return status::error(errc::invalid_argument, "anatomy sample spacing must be positive and finite, got %g",
                             double(o.spacing));
    const float golden = 2.39996322972865332f;  // pi (3 - sqrt 5)
    auto sphere_samples = [&](const glm::vec3& c, float r) {
        const double area = 4.0 * 3.14159265358979 * double(r) * double(r);
        std::size_t count = static_cast<std::size_t>(std::ceil(area / (double(o.spacing) * double(o.spacing))));
        count = std::max<std::size_t>(12, std::min(count, o.max_samples_per_shape));
        for (std::size_t i = 0; i < count; ++i) {
            const float z = 1.0f - 2.0f * (float(i) + 0.5f) / float(count);
            const float rr = std::sqrt(std::max(0.0f, 1.0f - z * z));
            const float th = golden * float(i);
            out.push_back(c + r * glm::vec3(rr * std::cos(th), rr * std::sin(th), z));
        }
    };
    for (const anatomy_part& p : a.parts) {
        if (!p.fit || (p.kind == part_kind::marker && !o.include_markers)) continue;
        out.insert(out.end(), p.mesh.positions.begin(), p.mesh.positions.end());
        for (const sphere& s : p.spheres) sphere_samples(s.center, s.radius);
        for (const capsule& c : p.capsules) {
            const glm::vec3 axis = c.b - c.a;
            const float len = glm::length(axis);
            sphere_samples(c.a, c.radius);
            if (len > 0.0f) sphere_samples(c.b, c.radius);
            if (!(len > 0.0f) || !(c.radius > 0.0f)) continue;
            const glm::vec3 t = axis / len;
            const glm::vec3 ref = std::fabs(t.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
            const glm::vec3 u = glm::normalize(glm::cross(t, ref)), w = glm::cross(t, u);
            std::size_t around = static_cast<std::size_t>(std::ceil(6.2831853f * c.radius / o.spacing));
            std::size_t along = static_cast<std::size_t>(std::ceil(len / o.spacing));
            around = std::max<std::size_t>(8, std::min<std::size_t>(around, 256));
            along = std::max<std::size_t>(1, std::min<std::size_t>(along, o.max_samples_per_shape / around + 1));
            for (std::size_t i = 1; i < along; ++i)
                for (std::size_t j = 0; j < around; ++j) {
                    const float th = 6.2831853f * float(j) / float(around);
                    out.push_back(c.a + axis * (float(i) / float(along)) +
                                  c.radius * (std::cos(th) * u + std::sin(th) * w));
                }
        }
    }
    return status::success();
}

/// A compound BVH over an anatomy: one triangle BVH per part mesh, one sphere
/// BVH over every sphere, one capsule BVH over every capsule (parts with
/// `fit == false` are left out).
inline result<compound_bvh> build_anatomy_bvh(const anatomy& a, const context& ctx = default_context()) {
    PELT_TRY(validate(a));
    compound_bvh c(ctx);
    vector<sphere> spheres = ctx.make_vector<sphere>();
    vector<capsule> capsules = ctx.make_vector<capsule>();
    for (const anatomy_part& p : a.parts) {
        if (!p.fit) continue;
        if (!p.mesh.indices.empty()) {
            auto b = triangle_bvh::build(view_of(p.mesh), bvh_build_options{}, ctx);
            if (!b) {
                status e = b.error();
                e.prepend(": ").prepend(p.name.c_str()).prepend("anatomy part ");
                return e;
            }
            c.add(std::move(*b));
        }
        spheres.insert(spheres.end(), p.spheres.begin(), p.spheres.end());
        capsules.insert(capsules.end(), p.capsules.begin(), p.capsules.end());
    }
    if (!spheres.empty()) {
        auto b = sphere_bvh::build(spheres.data(), spheres.size(), bvh_build_options{}, ctx);
        if (!b) return b.error();
        c.add(std::move(*b));
    }
    if (!capsules.empty()) {
        auto b = capsule_bvh::build(capsules.data(), capsules.size(), bvh_build_options{}, ctx);
        if (!b) return b.error();
        c.add(std::move(*b));
    }
    if (c.part_count() == 0)
        return status::error(errc::invalid_argument,
                             "the anatomy has no geometry to fit to (no parts, or every part has fit == false)");
    return c;
}

/// What a fit against an anatomy works with: the anatomy's BVH and the
/// points that must end inside the skin. `points` owns the samples that
/// `points_view()` shows; the view stays valid while the object lives (a
/// move keeps the buffer).
struct anatomy_fit_input {
    compound_bvh bvh;
    vector<glm::vec3> points;

    explicit anatomy_fit_input(const context& ctx = default_context())
        : bvh(ctx), points(ctx.make_vector<glm::vec3>()) {}
    vec3_view points_view() const { return *vec3_view::make(points.data(), points.size()); }
};

/// Validates the anatomy, builds its BVH and samples it `spacing` apart (a
/// spacing that is not a positive finite length samples 1 unit apart: the
/// caller's own option validation names the bad value). What
/// warm_towel_fit(skin, anatomy) and remesh_skin(skin, anatomy) both start
/// from. O(N log N + samples), allocated through the context.
inline result<anatomy_fit_input> prepare_anatomy_fit(const anatomy& a, float spacing,
                                                     const context& ctx = default_context()) {
    anatomy_fit_input in(ctx);
    auto bvh = build_anatomy_bvh(a, ctx);
    if (!bvh) return bvh.error();
    in.bvh = std::move(*bvh);
    anatomy_sampling_options so;
    so.spacing = std::isfinite(spacing) && spacing > 0.0f ? spacing : 1.0f;
    PELT_TRY(sample_anatomy(in.points, a, so));
    auto view = vec3_view::make(in.points.data(), in.points.size());
    if (!view) return view.error();
    return in;
}

PELT_NAMESPACE_END

#endif  // PELT_ANATOMY_SAMPLING_HPP
