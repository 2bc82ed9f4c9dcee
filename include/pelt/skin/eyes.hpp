// pelt/skin/eyes.hpp - eyeballs that fill the skin's eye openings: a sphere
// mesh centred on the anatomy's eye, sized to meet the eyelid rim, with a
// small procedural texture (sclera, iris fibres, limbal ring, pupil) for a
// glossy PBR material whose low roughness gives the wet highlight.
//
// Geometry. The anatomy's eye sphere (centre c, radius r) places the ball.
// Its radius grows to the 90th percentile of the distances from c to the rim
// vertices (clamped to [r, max_growth r]), so the lids close on the ball
// instead of leaving a dark slit between skin and eye. The gaze g (the pole the
// iris is painted around) is the direction from c to the rim's centroid,
// blended with the creature's forward direction (`gaze_forward`): the ball
// looks out of its opening. The ball is a geodesic sphere (`subdivisions`
// Loop levels of an icosahedron) and rigid: an engine animates it with its
// centre as the pivot (eye_part::ball), which is why it is a separate mesh
// and not part of the skin.
//
// Texture mapping. Azimuthal equidistant around g: a direction at polar angle
// theta from g and azimuth phi maps to uv = 0.5 + 0.5 (theta / pi)(cos phi,
// sin phi), so the iris is a disc in the middle of the texture and the only
// singular point is the back pole, inside the head. The texture paints, by
// polar angle: pupil (theta < pupil_angle), iris (radial fibres from a seeded
// hash of the azimuth, darker toward the limbal ring), sclera (faint
// pinkening toward the back).
//
// Cost: O(4^subdivisions) vertices per ball, O(rim) for the fit, O(S^2) for
// the texture. Allocates the mesh and the image through the context.
#ifndef PELT_SKIN_EYES_HPP
#define PELT_SKIN_EYES_HPP

#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/image.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/random.hpp"
#include "pelt/core/shapes.hpp"
#include "pelt/core/status.hpp"
#include "pelt/skin/initial_skin.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

PELT_NAMESPACE_BEGIN

struct eye_options {
    glm::vec3 forward{0.0f, 0.0f, 1.0f};  ///< creature forward (+z, the anatomy convention)
    float gaze_forward = 0.35f;           ///< 0: look out of the opening, 1: straight forward
    float max_growth = 1.4f;              ///< the ball grows at most to this times the anatomy radius, >= 1
    int subdivisions = 3;                 ///< icosphere levels, 0..6 (3: 1280 triangles)
    std::uint32_t texture_size = 256;     ///< eye texture side, 16..4096
    float pupil_angle = 0.34f;            ///< radians from the gaze pole, (0, iris_angle)
    float iris_angle = 0.88f;             ///< radians, (pupil_angle, pi/2]
    glm::vec3 pupil_color{0.015f, 0.012f, 0.010f};
    glm::vec3 iris_color{0.42f, 0.24f, 0.08f};
    glm::vec3 sclera_color{0.90f, 0.86f, 0.80f};
    std::uint64_t seed = 1;               ///< iris fibres
};

/// One eyeball: its mesh (positions, normals, uvs), the sphere it is, its gaze.
struct eye_part {
    mesh ball_mesh;
    sphere ball;
    glm::vec3 gaze{0.0f, 0.0f, 1.0f};

    explicit eye_part(const context& ctx = default_context()) : ball_mesh(ctx) {}
};

namespace detail {
inline bool eye_finite(const glm::vec3& v) noexcept {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

inline status check_eye_options(const eye_options& o) {
    if (!eye_finite(o.forward) || !(glm::length(o.forward) > 1e-12f))
        return status::error(errc::invalid_argument, "eye forward direction must be finite and non-zero");
    if (!(o.gaze_forward >= 0.0f && o.gaze_forward <= 1.0f))
        return status::error(errc::invalid_argument, "gaze_forward must lie in [0, 1], got %g", double(o.gaze_forward));
    if (!(o.max_growth >= 1.0f && o.max_growth <= 4.0f))
        return status::error(errc::invalid_argument, "max_growth must lie in [1, 4], got %g", double(o.max_growth));
    if (o.subdivisions < 0 || o.subdivisions > 6)
        return status::error(errc::invalid_argument, "eye subdivisions must lie in [0, 6], got %d", o.subdivisions);
    if (o.texture_size < 16 || o.texture_size > 4096)
        return status::error(errc::invalid_argument, "eye texture size must lie in [16, 4096], got %u", o.texture_size);
    if (!(o.pupil_angle > 0.0f && o.pupil_angle < o.iris_angle && o.iris_angle <= 1.5707964f))
        return status::error(errc::invalid_argument,
                             "eye angles need 0 < pupil_angle (%g) < iris_angle (%g) <= pi/2", double(o.pupil_angle),
                             double(o.iris_angle));
    const glm::vec3 c[3] = {o.pupil_color, o.iris_color, o.sclera_color};
    for (const glm::vec3& v : c)
        if (!(v.x >= 0.0f && v.x <= 1.0f && v.y >= 0.0f && v.y <= 1.0f && v.z >= 0.0f && v.z <= 1.0f))
            return status::error(errc::invalid_argument, "eye colors must lie in [0, 1]");
    return status::success();
}

/// uv of a unit direction d around gaze g (azimuthal equidistant), with a
/// tangent frame (t, b) completing g.
inline glm::vec2 eye_uv(const glm::vec3& d, const glm::vec3& g, const glm::vec3& t, const glm::vec3& b) noexcept {
    const float cos_theta = std::min(1.0f, std::max(-1.0f, glm::dot(d, g)));
    const float theta = std::acos(cos_theta);
    const float x = glm::dot(d, t), y = glm::dot(d, b);
    const float l = std::sqrt(x * x + y * y);
    const float r = 0.5f * theta / 3.14159265f;
    if (!(l > 1e-12f)) return glm::vec2(0.5f + (cos_theta < 0.0f ? r : 0.0f), 0.5f);
    return glm::vec2(0.5f + r * x / l, 0.5f + r * y / l);
}

inline float eye_smoothstep(float e0, float e1, float x) noexcept {
    const float t = std::min(1.0f, std::max(0.0f, (x - e0) / (e1 - e0)));
    return t * t * (3.0f - 2.0f * t);
}
}  // namespace detail

/// The eyeball for the anatomy eye `eye` in the opening whose rim vertices are
/// `rim` (may be empty: the ball keeps the anatomy radius and looks forward).
inline result<eye_part> make_eye(const sphere& eye, const glm::vec3* rim, std::size_t rim_count,
                                 const eye_options& o = {}, const context& ctx = default_context()) {
    PELT_TRY(detail::check_eye_options(o));
    if (!detail::eye_finite(eye.center) || !std::isfinite(eye.radius) || !(eye.radius > 0.0f))
        return status::error(errc::invalid_argument, "eye sphere must have a finite centre and a radius > 0 (got %g)",
                             double(eye.radius));
    if (rim_count > 0 && !rim) return status::error(errc::invalid_argument, "eye rim points are null");
    const glm::vec3 forward = glm::normalize(o.forward);
    eye_part e(ctx);
    e.ball = eye;
    glm::vec3 gaze = forward;
    if (rim_count > 0) {
        vector<float> d = ctx.make_vector<float>(rim_count);
        glm::dvec3 sum(0.0);
        for (std::size_t i = 0; i < rim_count; ++i) {
            if (!detail::eye_finite(rim[i]))
                return status::error(errc::invalid_argument, "eye rim point %zu is not finite", i);
            d[i] = glm::length(rim[i] - eye.center);
            sum += glm::dvec3(rim[i]);
        }
        std::nth_element(d.begin(), d.begin() + std::ptrdiff_t((rim_count * 9) / 10), d.end());
        e.ball.radius = std::min(eye.radius * o.max_growth, std::max(eye.radius, d[(rim_count * 9) / 10]));
        const glm::vec3 out = glm::vec3(sum / double(rim_count)) - eye.center;
        const float ol = glm::length(out);
        if (ol > 1e-6f * eye.radius) {
            const glm::vec3 g = glm::normalize((1.0f - o.gaze_forward) * (out / ol) + o.gaze_forward * forward);
            if (detail::eye_finite(g)) gaze = g;
        }
    }
    e.gaze = gaze;
    auto ico = make_icosphere(o.subdivisions, ctx);
    if (!ico) return ico.error();
    e.ball_mesh = std::move(*ico);
    const glm::vec3 helper = std::fabs(gaze.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    const glm::vec3 t = glm::normalize(glm::cross(helper, gaze));
    const glm::vec3 b = glm::cross(gaze, t);
    e.ball_mesh.uvs.resize(e.ball_mesh.positions.size());
    for (std::size_t v = 0; v < e.ball_mesh.positions.size(); ++v) {
        const glm::vec3 n = e.ball_mesh.positions[v];  // unit
        e.ball_mesh.uvs[v] = detail::eye_uv(n, gaze, t, b);
        e.ball_mesh.normals[v] = n;
        e.ball_mesh.positions[v] = e.ball.center + e.ball.radius * n;
    }
    // The back pole's triangles would span the whole texture rim: give their
    // vertices the sclera at the rim instead (they are inside the head).
    for (std::size_t k = 0; k + 2 < e.ball_mesh.indices.size(); k += 3) {
        glm::vec2 uv[3];
        for (int j = 0; j < 3; ++j) uv[j] = e.ball_mesh.uvs[e.ball_mesh.indices[k + std::size_t(j)]];
        const float span = std::max({glm::length(uv[0] - uv[1]), glm::length(uv[1] - uv[2]), glm::length(uv[2] - uv[0])});
        if (span > 0.25f)
            for (int j = 0; j < 3; ++j) {
                glm::vec2& w = e.ball_mesh.uvs[e.ball_mesh.indices[k + std::size_t(j)]];
                const glm::vec2 r = w - glm::vec2(0.5f);
                const float l = glm::length(r);
                w = l > 1e-6f ? glm::vec2(0.5f) + r * (0.49f / l) : glm::vec2(0.99f, 0.5f);
            }
    }
    return e;
}

/// The eye texture (RGBA8, alpha 255) for the mapping above.
inline status make_eye_texture(image_rgba8& out, const eye_options& o = {}, const context& ctx = default_context()) {
    (void)ctx;
    PELT_TRY(detail::check_eye_options(o));
    PELT_TRY(resize_image(out, o.texture_size, o.texture_size, 4, std::uint8_t(255)));
    // Iris fibres: 96 azimuth bins of seeded brightness, interpolated.
    constexpr int bins = 96;
    float fibre[bins];
    splitmix64 rng(splitmix64_stream_seed(o.seed, 0xE7E));
    for (float& f : fibre) f = 0.7f + 0.6f * rng.next_float();
    const float s = float(o.texture_size);
    const float pi = 3.14159265f;
    for (std::uint32_t y = 0; y < o.texture_size; ++y)
        for (std::uint32_t x = 0; x < o.texture_size; ++x) {
            const float dx = (float(x) + 0.5f) / s - 0.5f, dy = (float(y) + 0.5f) / s - 0.5f;
            const float theta = 2.0f * pi * std::sqrt(dx * dx + dy * dy);
            const float phi = std::atan2(dy, dx);
            float a = (phi + pi) / (2.0f * pi) * float(bins);
            const int i0 = int(std::floor(a)) % bins;
            a -= std::floor(a);
            const float fib = fibre[i0] * (1.0f - a) + fibre[(i0 + 1) % bins] * a;
            const float radial = (theta - o.pupil_angle) / (o.iris_angle - o.pupil_angle);  // 0 at the pupil, 1 at the limbus
            glm::vec3 iris = o.iris_color * fib * (1.15f - 0.35f * radial);
            iris *= 1.0f - 0.55f * detail::eye_smoothstep(0.75f, 1.0f, radial);           // limbal ring
            iris += (o.iris_color * 1.6f - iris) * 0.25f * detail::eye_smoothstep(0.25f, 0.0f, radial);  // collarette
            const glm::vec3 back = o.sclera_color * glm::vec3(1.0f, 0.82f, 0.80f);
            const glm::vec3 sclera = o.sclera_color + (back - o.sclera_color) * detail::eye_smoothstep(1.2f, 2.6f, theta);
            const float to_iris = detail::eye_smoothstep(o.pupil_angle - 0.02f, o.pupil_angle + 0.02f, theta);
            const float to_sclera = detail::eye_smoothstep(o.iris_angle - 0.015f, o.iris_angle + 0.015f, theta);
            glm::vec3 c = o.pupil_color + (iris - o.pupil_color) * to_iris;
            c = c + (sclera - c) * to_sclera;
            std::uint8_t* p = out.at(x, y);
            for (int k = 0; k < 3; ++k) p[k] = std::uint8_t(std::min(255.0f, std::max(0.0f, c[k] * 255.0f + 0.5f)));
            p[3] = 255;
        }
    return status::success();
}

inline result<image_rgba8> make_eye_texture(const eye_options& o = {}, const context& ctx = default_context()) {
    image_rgba8 img(ctx);
    PELT_TRY(make_eye_texture(img, o, ctx));
    return img;
}

PELT_NAMESPACE_END

#endif  // PELT_SKIN_EYES_HPP
