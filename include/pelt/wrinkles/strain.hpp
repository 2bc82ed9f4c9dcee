// pelt/wrinkles/strain.hpp - per-triangle membrane strain of a deformed skin
// mesh against its rest shape, measured in each triangle's texture (UV)
// frame.
//
// Technique: the deformation gradient of a linear triangle (Wu, Kalra,
// Moccozet, Magnenat-Thalmann, "Simulating wrinkles and skin aging", The
// Visual Computer 1999, use the principal strains of each skin triangle to
// drive expressive wrinkles: the potential wrinkle line is perpendicular to
// the compression). For a triangle with rest edges E_r, current edges E_c and
// UV edges D, the surface maps UV to space by J = E D^-1; with the rest metric
// G_r = J_r^T J_r = L L^T, the right Cauchy-Green tensor in a rest-orthonormal
// frame is A = (E_c D^-1 L^-T)^T (E_c D^-1 L^-T). Its eigenvalues are the
// squared principal stretches; rigid motions give A = I.
//
// Complexity: O(T) to build the rest data, O(1) per triangle per frame.
// Allocates: strain_rest::build allocates 8 floats + 3 indices per triangle
// through the context; compute_strain allocates nothing.
#ifndef PELT_WRINKLES_STRAIN_HPP
#define PELT_WRINKLES_STRAIN_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/status.hpp"

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>

PELT_NAMESPACE_BEGIN

/// The strain of one triangle. Stretches are current length over rest
/// length (1: unstrained, < 1: compressed). Directions are unit vectors in
/// texture (UV) space, the material directions that stretch the most and
/// the least.
struct triangle_strain {
    float stretch_max = 1.0f, stretch_min = 1.0f;
    glm::vec2 dir_max{1.0f, 0.0f}, dir_min{0.0f, 1.0f};
    float a11 = 1.0f, a12 = 0.0f, a22 = 1.0f;  ///< right Cauchy-Green tensor in the rest-orthonormal frame
    float l11 = 1.0f, l21 = 0.0f, l22 = 1.0f;  ///< rest metric factor L (G_r = L L^T), maps UV to that frame
    bool valid = false;                        ///< false for UV- or rest-degenerate triangles (reported unstrained)

    /// Stretch of the material fibre along a UV direction (need not be unit).
    float stretch_along(glm::vec2 uv_dir) const noexcept {
        // y = L^T w
        const float y0 = l11 * uv_dir.x + l21 * uv_dir.y, y1 = l22 * uv_dir.y;
        return stretch_of_frame_vector(y0, y1);
    }
    /// Stretch across a line whose UV tangent is `uv_tangent`, measured along
    /// the rest-surface perpendicular to the line (not the UV perpendicular,
    /// which differ when the UV map is not conformal).
    float stretch_across(glm::vec2 uv_tangent) const noexcept {
        const float y0 = l11 * uv_tangent.x + l21 * uv_tangent.y, y1 = l22 * uv_tangent.y;
        return stretch_of_frame_vector(-y1, y0);
    }
    /// Compression across the line: max(0, 1 - stretch_across).
    float compression_across(glm::vec2 uv_tangent) const noexcept {
        const float s = stretch_across(uv_tangent);
        return s < 1.0f ? 1.0f - s : 0.0f;
    }

private:
    float stretch_of_frame_vector(float y0, float y1) const noexcept {
        if (!valid) return 1.0f;
        const float n = y0 * y0 + y1 * y1;
        if (!(n > 0.0f)) return 1.0f;
        const float q = a11 * y0 * y0 + 2.0f * a12 * y0 * y1 + a22 * y1 * y1;
        return q > 0.0f ? std::sqrt(q / n) : 0.0f;
    }
};

namespace detail {
struct strain_frame {
    float q00 = 0, q01 = 0, q10 = 0, q11 = 0;  // D^-1 L^-T, column-major: columns (q00,q10), (q01,q11)
    float l11 = 1, l21 = 0, l22 = 1;
    bool valid = false;
};

// Rest frame of one triangle; false when the UV or rest triangle is degenerate.
inline bool make_strain_frame(strain_frame& f, const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2,
                              const glm::dvec2& w0, const glm::dvec2& w1, const glm::dvec2& w2) noexcept {
    f = strain_frame{};
    const glm::dvec2 d1 = w1 - w0, d2 = w2 - w0;
    const double det = d1.x * d2.y - d2.x * d1.y;
    const double uv_scale = glm::dot(d1, d1) + glm::dot(d2, d2);
    if (!(std::fabs(det) > 1e-12 * uv_scale) || !std::isfinite(det)) return false;
    // D^-1 with D = [d1 d2] (columns).
    const double i00 = d2.y / det, i01 = -d2.x / det, i10 = -d1.y / det, i11 = d1.x / det;
    const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0;
    const glm::dvec3 ju = e1 * i00 + e2 * i10, jv = e1 * i01 + e2 * i11;  // J = E D^-1
    const double g11 = glm::dot(ju, ju), g12 = glm::dot(ju, jv), g22 = glm::dot(jv, jv);
    const double gdet = g11 * g22 - g12 * g12;
    if (!(g11 > 0.0) || !(gdet > 1e-12 * g11 * g22) || !std::isfinite(gdet)) return false;
    const double l11 = std::sqrt(g11), l21 = g12 / l11, l22 = std::sqrt(gdet / g11);
    // L^-T = [[1/l11, -l21/(l11 l22)], [0, 1/l22]]
    const double t00 = 1.0 / l11, t01 = -l21 / (l11 * l22), t11 = 1.0 / l22;
    // Q = D^-1 L^-T
    f.q00 = static_cast<float>(i00 * t00);
    f.q01 = static_cast<float>(i00 * t01 + i01 * t11);
    f.q10 = static_cast<float>(i10 * t00);
    f.q11 = static_cast<float>(i10 * t01 + i11 * t11);
    f.l11 = static_cast<float>(l11);
    f.l21 = static_cast<float>(l21);
    f.l22 = static_cast<float>(l22);
    f.valid = true;
    return true;
}

inline triangle_strain evaluate_strain(const strain_frame& f, const glm::vec3& c0, const glm::vec3& c1,
                                       const glm::vec3& c2) noexcept {
    triangle_strain s;
    s.l11 = f.l11;
    s.l21 = f.l21;
    s.l22 = f.l22;
    if (!f.valid) return s;
    const glm::vec3 e1 = c1 - c0, e2 = c2 - c0;
    const glm::vec3 fa = e1 * f.q00 + e2 * f.q10, fb = e1 * f.q01 + e2 * f.q11;  // F = E_c Q
    const float a11 = glm::dot(fa, fa), a12 = glm::dot(fa, fb), a22 = glm::dot(fb, fb);
    if (!std::isfinite(a11) || !std::isfinite(a12) || !std::isfinite(a22)) return s;
    const float half_tr = 0.5f * (a11 + a22);
    const float diff = 0.5f * (a11 - a22);
    const float r = std::sqrt(diff * diff + a12 * a12);
    const float lmax = half_tr + r, lmin = half_tr - r > 0.0f ? half_tr - r : 0.0f;
    // Eigenvector of the larger eigenvalue in the rest-orthonormal frame.
    float y0, y1;
    if (r <= 1e-6f * (half_tr > 0.0f ? half_tr : 1.0f)) {
        y0 = 1.0f;
        y1 = 0.0f;
    } else if (diff >= 0.0f) {
        y0 = diff + r;
        y1 = a12;
    } else {
        y0 = a12;
        y1 = r - diff;
    }
    // UV direction w = L^-T y (and the Gr-orthogonal partner from perp(y)).
    const float il11 = 1.0f / f.l11, il22 = 1.0f / f.l22;
    auto to_uv = [&](float z0, float z1) {
        const float w1 = z1 * il22;
        const float w0 = (z0 - f.l21 * w1) * il11;
        const float n2 = w0 * w0 + w1 * w1;
        if (!(n2 > 0.0f)) return glm::vec2(1.0f, 0.0f);
        const float inv = 1.0f / std::sqrt(n2);
        return glm::vec2(w0 * inv, w1 * inv);
    };
    s.a11 = a11;
    s.a12 = a12;
    s.a22 = a22;
    s.stretch_max = std::sqrt(lmax);
    s.stretch_min = std::sqrt(lmin);
    s.dir_max = to_uv(y0, y1);
    s.dir_min = to_uv(-y1, y0);
    s.valid = true;
    return s;
}
}  // namespace detail

/// Strain of a single triangle: rest positions, current positions, UVs.
inline triangle_strain triangle_strain_of(const glm::vec3 rest[3], const glm::vec3 current[3],
                                          const glm::vec2 uv[3]) noexcept {
    detail::strain_frame f;
    detail::make_strain_frame(f, glm::dvec3(rest[0]), glm::dvec3(rest[1]), glm::dvec3(rest[2]), glm::dvec2(uv[0]),
                              glm::dvec2(uv[1]), glm::dvec2(uv[2]));
    return detail::evaluate_strain(f, current[0], current[1], current[2]);
}

/// Per-triangle rest frames of a skin mesh (positions + UVs), reused every frame.
class strain_rest {
public:
    explicit strain_rest(const context& ctx = default_context())
        : frames_(ctx.allocator_for<detail::strain_frame>()), indices_(ctx.allocator_for<std::uint32_t>()) {}

    /// Fails on an invalid mesh, a mesh without UVs, or one whose every
    /// triangle is degenerate in UV or in space.
    static result<strain_rest> build(const mesh_view& rest, const context& ctx = default_context()) {
        PELT_TRY(validate(rest));
        if (rest.uvs.empty())
            return status::error(errc::invalid_mesh,
                                 "mesh has no UVs: strain is measured in the texture frame, give the mesh texture "
                                 "coordinates");
        strain_rest out(ctx);
        const std::size_t t_count = rest.triangle_count();
        out.vertex_count_ = rest.vertex_count();
        out.frames_.resize(t_count);
        out.indices_.resize(3 * t_count);
        for (std::size_t t = 0; t < t_count; ++t) {
            const glm::uvec3 f = rest.triangle(t);
            out.indices_[3 * t] = f.x;
            out.indices_[3 * t + 1] = f.y;
            out.indices_[3 * t + 2] = f.z;
            const glm::vec2 w0 = rest.uvs[f.x], w1 = rest.uvs[f.y], w2 = rest.uvs[f.z];
            if (!std::isfinite(w0.x + w0.y + w1.x + w1.y + w2.x + w2.y))
                return status::error(errc::invalid_mesh, "triangle %zu has a non-finite UV coordinate", t);
            if (!detail::make_strain_frame(out.frames_[t], glm::dvec3(rest.positions[f.x]),
                                           glm::dvec3(rest.positions[f.y]), glm::dvec3(rest.positions[f.z]),
                                           glm::dvec2(w0), glm::dvec2(w1), glm::dvec2(w2)))
                ++out.degenerate_;
        }
        if (out.degenerate_ == t_count)
            return status::error(errc::degenerate_input,
                                 "all %zu triangles are degenerate in UV space or in space: no strain can be measured",
                                 t_count);
        return out;
    }

    std::size_t triangle_count() const noexcept { return frames_.size(); }
    std::size_t vertex_count() const noexcept { return vertex_count_; }
    /// Triangles with zero UV or rest area (reported as unstrained, valid = false).
    std::size_t degenerate_count() const noexcept { return degenerate_; }
    glm::uvec3 triangle(std::size_t t) const noexcept {
        return glm::uvec3(indices_[3 * t], indices_[3 * t + 1], indices_[3 * t + 2]);
    }

    /// Compression across a line of UV tangent `uv_tangent` in triangle t,
    /// without the principal decomposition (unchecked sizes).
    float compression_across(std::size_t t, const vec3_view& current, glm::vec2 uv_tangent) const noexcept {
        const detail::strain_frame& f = frames_[t];
        if (!f.valid) return 0.0f;
        const std::uint32_t* i = indices_.data() + 3 * t;
        const glm::vec3 c0 = current[i[0]], e1 = current[i[1]] - c0, e2 = current[i[2]] - c0;
        const glm::vec3 fa = e1 * f.q00 + e2 * f.q10, fb = e1 * f.q01 + e2 * f.q11;
        // y = perp(L^T d); fibre F y
        const float t0 = f.l11 * uv_tangent.x + f.l21 * uv_tangent.y, t1 = f.l22 * uv_tangent.y;
        const float y0 = -t1, y1 = t0;
        const float n = y0 * y0 + y1 * y1;
        if (!(n > 0.0f)) return 0.0f;
        const glm::vec3 g = fa * y0 + fb * y1;
        const float st = std::sqrt(glm::dot(g, g) / n);
        return st < 1.0f ? 1.0f - st : 0.0f;
    }

    /// Strain of triangle t for the current positions (unchecked sizes).
    triangle_strain evaluate(std::size_t t, const vec3_view& current) const noexcept {
        const std::uint32_t* i = indices_.data() + 3 * t;
        return detail::evaluate_strain(frames_[t], current[i[0]], current[i[1]], current[i[2]]);
    }

private:
    vector<detail::strain_frame> frames_;
    vector<std::uint32_t> indices_;
    std::size_t vertex_count_ = 0;
    std::size_t degenerate_ = 0;
};

/// Strain of every triangle: out[t] for t < rest.triangle_count().
/// `current` holds the deformed positions, one per rest vertex.
inline status compute_strain(triangle_strain* out, const strain_rest& rest, const vec3_view& current,
                             const context& ctx = default_context()) {
    if (current.size() != rest.vertex_count())
        return status::error(errc::invalid_argument, "current positions hold %zu vertices, the rest mesh has %zu",
                             current.size(), rest.vertex_count());
    if (rest.triangle_count() > 0 && out == nullptr)
        return status::error(errc::invalid_argument, "strain output is null");
    parallel_for(ctx, rest.triangle_count(), 2048, [&](std::size_t b, std::size_t e) {
        for (std::size_t t = b; t < e; ++t) out[t] = rest.evaluate(t, current);
    });
    return status::success();
}

/// Strain of the listed triangles only: out[k] is the strain of triangles[k].
inline status compute_strain(triangle_strain* out, const strain_rest& rest, const vec3_view& current,
                             const std::uint32_t* triangles, std::size_t count, const context& ctx = default_context()) {
    if (current.size() != rest.vertex_count())
        return status::error(errc::invalid_argument, "current positions hold %zu vertices, the rest mesh has %zu",
                             current.size(), rest.vertex_count());
    if (count > 0 && (out == nullptr || triangles == nullptr))
        return status::error(errc::invalid_argument, "strain output or triangle list is null");
    for (std::size_t k = 0; k < count; ++k)
        if (triangles[k] >= rest.triangle_count())
            return status::error(errc::invalid_argument, "triangle %u is out of range (the mesh has %zu triangles)",
                                 triangles[k], rest.triangle_count());
    parallel_for(ctx, count, 2048, [&](std::size_t b, std::size_t e) {
        for (std::size_t k = b; k < e; ++k) out[k] = rest.evaluate(triangles[k], current);
    });
    return status::success();
}

PELT_NAMESPACE_END

#endif  // PELT_WRINKLES_STRAIN_HPP
