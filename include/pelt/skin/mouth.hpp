// pelt/skin/mouth.hpp - the inside of a closed mouth: a cavity mesh behind the
// skin's mouth opening, so that nothing looks through the head, and the
// teeth and tongue of the anatomy as meshes to draw in it.
//
// Cavity. A pouch swept from the mouth's boundary loop into the head. With c
// the loop's centroid and, for a loop vertex p, d = p - c, ring t in [0, 1]
// (t = 0 is the loop itself) holds
//     q(t) = c + g(t) d + H sin(pi t) s(p) up - D sin(pi t / 2) forward,
//     g(t) = cos(pi t / 2),
// where s(p) in [-1, 1] is how high p lies on the loop (upper lip +1, lower
// lip -1, saturating at half the loop's vertical half-extent), D = depth x the
// loop's extent along `forward` and H = height x its lateral half-extent: the
// rim follows the opening exactly, the pouch opens into a cavity as tall as
// 2H (palate and floor) and closes at the apex c - D forward. Normals point
// into the cavity (it is seen from inside, through the opening); draw it
// double sided. UV: u along the loop (ping-pong, continuous), v = t.
//
// Teeth and tongue. Anatomy parts are matched by name: a part whose name
// contains "teeth" or "tooth" gives the teeth, "tongue" the tongue; each
// part's triangle mesh is copied, its spheres and capsules are meshed (a
// capsule as a cylinder with hemispherical caps). They are rigid: an engine
// moves them with the jaw.
//
// Cost: O(L R) cavity vertices for L loop vertices and R rings; O(parts) to
// mesh the teeth and tongue. Allocates the meshes through the context.
#ifndef PELT_SKIN_MOUTH_HPP
#define PELT_SKIN_MOUTH_HPP

#include "pelt/anatomy/anatomy.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/shapes.hpp"
#include "pelt/core/status.hpp"
#include "pelt/skin/initial_skin.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

PELT_NAMESPACE_BEGIN

struct mouth_options {
    glm::vec3 up{0.0f, 1.0f, 0.0f};       ///< creature up (+y)
    glm::vec3 forward{0.0f, 0.0f, 1.0f};  ///< out of the snout (+z)
    float depth = 0.6f;    ///< D as a fraction of the loop's extent along forward, (0, 4]
    float height = 0.35f;  ///< H as a fraction of the loop's lateral half-extent, [0, 2]
    int rings = 8;         ///< R rings after the rim, 2..256
};

namespace detail {
inline bool mouth_finite(const glm::vec3& v) noexcept {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
}  // namespace detail

/// The cavity behind the mouth opening `loop` (indices into skin.positions, a
/// closed loop in order, e.g. the loop the lips were grown on).
inline result<mesh> make_mouth_cavity(const mesh& skin, const std::uint32_t* loop, std::size_t loop_size,
                                      const mouth_options& o = {}, const context& ctx = default_context()) {
    if (!loop && loop_size) return status::error(errc::invalid_argument, "mouth loop pointer is null");
    if (loop_size < 3)
        return status::error(errc::invalid_argument, "a mouth loop needs at least 3 vertices, got %zu", loop_size);
    if (!(o.depth > 0.0f && o.depth <= 4.0f))
        return status::error(errc::invalid_argument, "mouth depth must lie in (0, 4], got %g", double(o.depth));
    if (!(o.height >= 0.0f && o.height <= 2.0f))
        return status::error(errc::invalid_argument, "mouth height must lie in [0, 2], got %g", double(o.height));
    if (o.rings < 2 || o.rings > 256)
        return status::error(errc::invalid_argument, "mouth rings must lie in [2, 256], got %d", o.rings);
    if (!detail::mouth_finite(o.up) || !detail::mouth_finite(o.forward) || !(glm::length(o.up) > 1e-12f) ||
        !(glm::length(o.forward) > 1e-12f))
        return status::error(errc::invalid_argument, "mouth up and forward directions must be finite and non-zero");
    glm::vec3 fwd = glm::normalize(o.forward);
    glm::vec3 up = o.up - fwd * glm::dot(o.up, fwd);
    if (!(glm::length(up) > 1e-6f))
        return status::error(errc::invalid_argument, "mouth up and forward directions are parallel");
    up = glm::normalize(up);
    const glm::vec3 lat = glm::cross(up, fwd);

    vector<glm::vec3> p = ctx.make_vector<glm::vec3>(loop_size);
    glm::dvec3 sum(0.0);
    for (std::size_t i = 0; i < loop_size; ++i) {
        if (loop[i] >= skin.vertex_count())
            return status::error(errc::invalid_argument, "mouth loop entry %zu is vertex %u, the skin has %zu vertices", i,
                                 loop[i], skin.vertex_count());
        p[i] = skin.positions[loop[i]];
        if (!detail::mouth_finite(p[i]))
            return status::error(errc::invalid_mesh, "mouth loop vertex %u has a non-finite coordinate", loop[i]);
        sum += glm::dvec3(p[i]);
    }
    const glm::vec3 c = glm::vec3(sum / double(loop_size));
    float f0 = 1e30f, f1 = -1e30f, u_half = 0.0f, l_half = 0.0f;
    for (const glm::vec3& q : p) {
        const glm::vec3 d = q - c;
        f0 = std::min(f0, glm::dot(d, fwd));
        f1 = std::max(f1, glm::dot(d, fwd));
        u_half = std::max(u_half, std::fabs(glm::dot(d, up)));
        l_half = std::max(l_half, std::fabs(glm::dot(d, lat)));
    }
    const float extent = std::max(f1 - f0, std::max(u_half, l_half));
    if (!(extent > 0.0f)) return status::error(errc::degenerate_input, "the mouth loop's vertices coincide");
    const float depth = o.depth * std::max(f1 - f0, 0.5f * l_half);
    const float height = o.height * l_half;
    const float s_scale = u_half > 0.0f ? 2.0f / u_half : 0.0f;  // saturate at half the vertical half-extent

    const std::size_t n = loop_size, rings = std::size_t(o.rings);
    mesh m(ctx);
    m.positions.reserve(n * rings + 1);
    m.uvs.reserve(n * rings + 1);
    const float pi = 3.14159265f;
    for (std::size_t r = 0; r < rings; ++r) {
        const float t = float(r) / float(rings);
        const float g = std::cos(0.5f * pi * t), bulge = height * std::sin(pi * t), back = depth * std::sin(0.5f * pi * t);
        for (std::size_t i = 0; i < n; ++i) {
            const glm::vec3 d = p[i] - c;
            const float s = std::min(1.0f, std::max(-1.0f, glm::dot(d, up) * s_scale));
            m.positions.push_back(r == 0 ? p[i] : c + g * d + (bulge * s) * up - back * fwd);
            m.uvs.push_back(glm::vec2(1.0f - std::fabs(2.0f * float(i) / float(n) - 1.0f), t));
        }
    }
    const std::uint32_t apex = std::uint32_t(m.positions.size());
    m.positions.push_back(c - depth * fwd);
    m.uvs.push_back(glm::vec2(0.5f, 1.0f));
    for (std::size_t r = 0; r + 1 < rings; ++r)
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint32_t a = std::uint32_t(r * n + i), b = std::uint32_t(r * n + (i + 1) % n);
            const std::uint32_t a1 = a + std::uint32_t(n), b1 = b + std::uint32_t(n);
            const std::uint32_t tri[6] = {a, b, b1, a, b1, a1};
            m.indices.insert(m.indices.end(), tri, tri + 6);
        }
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t a = std::uint32_t((rings - 1) * n + i), b = std::uint32_t((rings - 1) * n + (i + 1) % n);
        const std::uint32_t tri[3] = {a, b, apex};
        m.indices.insert(m.indices.end(), tri, tri + 3);
    }
    // Normals into the cavity: flip the winding when the mean normal of the
    // triangles points away from the pouch's axis point.
    const glm::vec3 inside = c - 0.5f * depth * fwd;
    double facing = 0.0;
    for (std::size_t k = 0; k < m.indices.size(); k += 3) {
        const glm::vec3 a = m.positions[m.indices[k]], b = m.positions[m.indices[k + 1]], q = m.positions[m.indices[k + 2]];
        facing += double(glm::dot(glm::cross(b - a, q - a), inside - (a + b + q) / 3.0f));
    }
    if (facing < 0.0)
        for (std::size_t k = 0; k < m.indices.size(); k += 3) std::swap(m.indices[k + 1], m.indices[k + 2]);
    PELT_TRY(compute_vertex_normals(m, ctx));
    return m;
}

/// Append a capsule (cylinder with hemispherical caps) to `m`.
inline void append_capsule_mesh(mesh& m, const capsule& c, int sides = 12, int cap_rings = 4) {
    const glm::vec3 axis = c.b - c.a;
    const float len = glm::length(axis);
    const glm::vec3 z = len > 1e-12f ? axis / len : glm::vec3(0, 1, 0);
    const glm::vec3 x = glm::normalize(std::fabs(z.x) < 0.9f ? glm::cross(z, glm::vec3(1, 0, 0)) : glm::cross(z, glm::vec3(0, 1, 0)));
    const glm::vec3 y = glm::cross(z, x);
    const std::uint32_t base = std::uint32_t(m.positions.size());
    const int rows = 2 * cap_rings + 2;  // cap at a (cap_rings + 1 rows), cap at b (cap_rings + 1 rows)
    const float pi = 3.14159265f;
    for (int r = 0; r < rows; ++r) {
        const bool top = r > cap_rings;
        const int k = top ? r - 1 : r;
        const float phi = -0.5f * pi + pi * float(k) / float(2 * cap_rings);
        const glm::vec3 centre = top ? c.b : c.a;
        for (int s = 0; s < sides; ++s) {
            const float th = 2.0f * pi * float(s) / float(sides);
            const glm::vec3 n = std::cos(phi) * (std::cos(th) * x + std::sin(th) * y) + std::sin(phi) * z;
            m.positions.push_back(centre + c.radius * n);
            m.normals.push_back(n);
        }
    }
    for (int r = 0; r + 1 < rows; ++r)
        for (int s = 0; s < sides; ++s) {
            const std::uint32_t a0 = base + std::uint32_t(r * sides + s), a1 = base + std::uint32_t(r * sides + (s + 1) % sides);
            const std::uint32_t b0 = a0 + std::uint32_t(sides), b1 = a1 + std::uint32_t(sides);
            const std::uint32_t t[6] = {a0, a1, b1, a0, b1, b0};
            m.indices.insert(m.indices.end(), t, t + 6);
        }
}

/// The meshes of every anatomy part whose name contains `key` (meshes copied,
/// spheres and capsules meshed), as one mesh with normals. Empty when no
/// part matches.
inline result<mesh> anatomy_parts_mesh(const anatomy& a, const char* key, const context& ctx = default_context()) {
    if (!key || !*key) return status::error(errc::invalid_argument, "no part name to look for");
    mesh out(ctx);
    auto ico = make_icosphere(2, ctx);
    if (!ico) return ico.error();
    for (const anatomy_part& part : a.parts) {
        if (!std::strstr(part.name.c_str(), key)) continue;
        if (!part.mesh.indices.empty()) {
            mesh pm = part.mesh;
            if (pm.normals.size() != pm.positions.size()) PELT_TRY(compute_vertex_normals(pm, ctx));
            const std::uint32_t base = std::uint32_t(out.positions.size());
            out.positions.insert(out.positions.end(), pm.positions.begin(), pm.positions.end());
            out.normals.insert(out.normals.end(), pm.normals.begin(), pm.normals.end());
            for (std::uint32_t i : pm.indices) out.indices.push_back(base + i);
        }
        for (const sphere& s : part.spheres) {
            const std::uint32_t base = std::uint32_t(out.positions.size());
            for (std::size_t v = 0; v < ico->vertex_count(); ++v) {
                out.positions.push_back(s.center + s.radius * ico->positions[v]);
                out.normals.push_back(ico->normals[v]);
            }
            for (std::uint32_t i : ico->indices) out.indices.push_back(base + i);
        }
        for (const capsule& c : part.capsules) append_capsule_mesh(out, c);
    }
    for (const glm::vec3& q : out.positions)
        if (!detail::mouth_finite(q))
            return status::error(errc::invalid_mesh, "a part named like '%s' has a non-finite coordinate", key);
    return out;
}

PELT_NAMESPACE_END

#endif  // PELT_SKIN_MOUTH_HPP
