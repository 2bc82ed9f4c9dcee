// pelt/skin/lips.hpp - lips grown along the mouth opening of a skin.
//
// Technique (Navarro Newball et al., anatomy-guided bottom-up creature
// skinning): spheres are placed along the boundary loop of the mouth, their
// centres generated with the 3D parametric line equation
// P(t) = P_i + t (P_{i+1} - P_i) between consecutive boundary vertices, their
// radii varying along the mouth. pelt outputs those spheres as meshes (as the
// paper renders them) and, for engines, their envelope as one smooth, closed,
// manifold, UV-mapped tube: a circle of radius r(s) swept around a closed
// uniform cubic B-spline through the loop (C2 centreline). Each ring starts on
// the side away from the mouth's centre, so the tube's v runs from where the
// lip meets the skin (0) to the side facing into the mouth (1); a loop where
// that is undefined gets rotation-minimizing frames (Wang et al. 2008, double
// reflection) with the closing twist spread evenly along the loop.
// make_lip_texture paints that layout: pigmented lip skin with fine creases
// across the lip, turning into wet mucosa on the inner side.
//
// Radius profile (lips_options): four radii - upper/lower lip, frontal/lateral
// - blended bilinearly. With c the loop centroid, f in [0, 1] is how frontal a
// point is (its position along `forward`, 1 at the front-most loop vertex, 0
// at the back-most: the mouth corners) and b in [0, 1] how low it is (0.5 on
// the plane through c normal to `up`, saturating at half the loop's vertical
// half-extent). Frontal/lateral is blended with smoothstep(f), so the lateral
// lower lips (the flews of a dog) are the thickest and the frontal upper lip
// the thinnest by default. Radii are clamped to 0.8 times the centreline's
// radius of curvature and to 0.45 times the distance to non-adjacent parts of
// the centreline, so the tube never folds into itself.
//
// Complexity: O(L * s) spheres, O(M * K) tube vertices, O(M^2) for the
// clearance clamp (M centreline samples, about 4 per loop vertex). Allocates
// the outputs and O(M) scratch through the context.
#ifndef PELT_SKIN_LIPS_HPP
#define PELT_SKIN_LIPS_HPP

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
#include <cstdint>
#include <limits>

PELT_NAMESPACE_BEGIN

/// The tube's v runs over [lip_v_margin, 1 - lip_v_margin]: a repeating
/// sampler's bilinear filter then stays on its own side of the texture at
/// the skin side and the mouth side (they do not blend across the wrap).
constexpr float lip_v_margin = 1.0f / 32.0f;

struct lips_options {
    glm::vec3 up{0.0f, 1.0f, 0.0f};       ///< creature up (+y, the anatomy convention)
    glm::vec3 forward{0.0f, 0.0f, 1.0f};  ///< out of the snout (+z)
    /// Radii; when `relative` they are fractions of the mouth loop's perimeter,
    /// otherwise lengths in scene units.
    bool relative = true;
    float upper_frontal = 0.010f;
    float upper_lateral = 0.016f;
    float lower_frontal = 0.014f;
    float lower_lateral = 0.026f;
    int spheres_per_edge = 2;     ///< spheres at t = k / spheres_per_edge on every boundary edge
    int sphere_subdivisions = 1;  ///< icosphere level of each sphere mesh (1: 80 triangles)
    int tube_segments = 0;        ///< centreline samples; 0: 4 per loop vertex, at least 32
    int tube_sides = 12;          ///< vertices around the tube
};

/// The radius profile as a function of position, for a given mouth loop.
struct lips_profile {
    glm::vec3 center{0.0f}, up{0, 1, 0}, forward{0, 0, 1};
    float front_min = 0, front_max = 1, up_half = 1;
    float upper_frontal = 0, upper_lateral = 0, lower_frontal = 0, lower_lateral = 0;  // lengths

    /// Frontal-ness f and lowness b of a point, each in [0, 1].
    void weights(float& f, float& b, const glm::vec3& p) const noexcept {
        const glm::vec3 d = p - center;
        const float span = front_max - front_min;
        f = span > 0.0f ? (glm::dot(d, forward) - front_min) / span : 0.5f;
        f = std::min(1.0f, std::max(0.0f, f));
        const float u = up_half > 0.0f ? glm::dot(d, up) / up_half : 0.0f;
        b = 0.5f - 0.5f * std::min(1.0f, std::max(-1.0f, u));
    }
    float radius(const glm::vec3& p) const noexcept {
        float f, b;
        weights(f, b, p);
        const float s = f * f * (3.0f - 2.0f * f);  // smoothstep: 1 frontal, 0 lateral
        const float upper = s * upper_frontal + (1.0f - s) * upper_lateral;
        const float lower = s * lower_frontal + (1.0f - s) * lower_lateral;
        return (1.0f - b) * upper + b * lower;
    }
};

struct lips_result {
    vector<sphere> spheres;   ///< along the loop, in order
    mesh sphere_meshes;       ///< every sphere as an icosphere, concatenated
    mesh tube;                ///< the envelope: closed, manifold (a torus), normals and UVs
    vector<glm::vec3> centerline;  ///< tube ring centres, in order
    vector<float> radii;           ///< tube ring radii (after clamping)
    lips_profile profile;
    std::size_t clamped_rings = 0;  ///< rings whose profile radius was reduced to keep the tube clear of itself

    explicit lips_result(const context& ctx = default_context())
        : spheres(ctx.allocator_for<sphere>()),
          sphere_meshes(ctx),
          tube(ctx),
          centerline(ctx.allocator_for<glm::vec3>()),
          radii(ctx.allocator_for<float>()) {}
};

/// Build the profile for a loop of points (exposed for tests and tools).
inline result<lips_profile> make_lips_profile(const glm::vec3* loop, std::size_t n, const lips_options& o) {
    if (n < 3) return status::error(errc::invalid_argument, "a mouth loop needs at least 3 vertices, got %zu", n);
    const float radii[4] = {o.upper_frontal, o.upper_lateral, o.lower_frontal, o.lower_lateral};
    for (float r : radii)
        if (!(r > 0.0f) || !std::isfinite(r))
            return status::error(errc::invalid_argument, "lip radii must be positive and finite, got %g", double(r));
    const float ul = glm::length(o.up), fl = glm::length(o.forward);
    if (!(ul > 0.0f) || !(fl > 0.0f) || !std::isfinite(ul) || !std::isfinite(fl))
        return status::error(errc::invalid_argument, "lips up and forward directions must be finite and non-zero");
    lips_profile p;
    p.forward = o.forward / fl;
    glm::vec3 up = o.up / ul;
    up -= glm::dot(up, p.forward) * p.forward;
    if (glm::length(up) < 1e-3f)
        return status::error(errc::invalid_argument, "lips up and forward directions must not be parallel");
    p.up = glm::normalize(up);
    glm::dvec3 c(0.0);
    double perimeter = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        c += glm::dvec3(loop[i]);
        perimeter += glm::length(glm::dvec3(loop[(i + 1) % n]) - glm::dvec3(loop[i]));
    }
    p.center = glm::vec3(c / double(n));
    if (!(perimeter > 0.0))
        return status::error(errc::degenerate_input, "the mouth loop has zero length: all its vertices coincide");
    p.front_min = std::numeric_limits<float>::max();
    p.front_max = -std::numeric_limits<float>::max();
    float up_abs = 0.0f;
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec3 d = loop[i] - p.center;
        p.front_min = std::min(p.front_min, glm::dot(d, p.forward));
        p.front_max = std::max(p.front_max, glm::dot(d, p.forward));
        up_abs = std::max(up_abs, std::fabs(glm::dot(d, p.up)));
    }
    p.up_half = 0.5f * up_abs;
    const float scale = o.relative ? static_cast<float>(perimeter) : 1.0f;
    p.upper_frontal = o.upper_frontal * scale;
    p.upper_lateral = o.upper_lateral * scale;
    p.lower_frontal = o.lower_frontal * scale;
    p.lower_lateral = o.lower_lateral * scale;
    return p;
}

/// Grow lips along `mouth_loop` (indices into skin.positions, a closed loop in
/// order, e.g. one of analyze_topology's boundary loops).
inline result<lips_result> grow_lips(const mesh& skin, const std::uint32_t* mouth_loop, std::size_t loop_size,
                                     const lips_options& o = {}, const context& ctx = default_context()) {
    if (!mouth_loop && loop_size) return status::error(errc::invalid_argument, "mouth loop pointer is null");
    if (loop_size < 3)
        return status::error(errc::invalid_argument, "a mouth loop needs at least 3 vertices, got %zu", loop_size);
    if (o.spheres_per_edge < 1 || o.spheres_per_edge > 64)
        return status::error(errc::invalid_argument, "spheres_per_edge must be in [1, 64], got %d", o.spheres_per_edge);
    if (o.tube_sides < 3 || o.tube_sides > 256)
        return status::error(errc::invalid_argument, "tube_sides must be in [3, 256], got %d", o.tube_sides);
    if (o.tube_segments != 0 && (o.tube_segments < 8 || o.tube_segments > 100000))
        return status::error(errc::invalid_argument, "tube_segments must be 0 (automatic) or in [8, 100000], got %d",
                             o.tube_segments);
    vector<glm::vec3> loop = ctx.make_vector<glm::vec3>(loop_size);
    for (std::size_t i = 0; i < loop_size; ++i) {
        if (mouth_loop[i] >= skin.vertex_count())
            return status::error(errc::invalid_argument, "mouth loop entry %zu is vertex %u, the skin has %zu vertices",
                                 i, mouth_loop[i], skin.vertex_count());
        loop[i] = skin.positions[mouth_loop[i]];
        if (!std::isfinite(loop[i].x) || !std::isfinite(loop[i].y) || !std::isfinite(loop[i].z))
            return status::error(errc::invalid_mesh, "mouth loop vertex %u has a non-finite coordinate", mouth_loop[i]);
    }
    auto prof = make_lips_profile(loop.data(), loop_size, o);
    if (!prof) return prof.error();
    lips_result out(ctx);
    out.profile = *prof;

    // ---- spheres on the parametric lines between consecutive boundary vertices
    auto ico = make_icosphere(o.sphere_subdivisions, ctx);
    if (!ico) return ico.error();
    const std::size_t sphere_count = loop_size * static_cast<std::size_t>(o.spheres_per_edge);
    out.spheres.reserve(sphere_count);
    for (std::size_t i = 0; i < loop_size; ++i) {
        const glm::vec3 a = loop[i], b = loop[(i + 1) % loop_size];
        for (int k = 0; k < o.spheres_per_edge; ++k) {
            const float t = float(k) / float(o.spheres_per_edge);
            sphere s;
            s.center = a + t * (b - a);
            s.radius = out.profile.radius(s.center);
            out.spheres.push_back(s);
        }
    }
    {
        mesh& sm = out.sphere_meshes;
        const std::size_t nv = ico->vertex_count();
        sm.positions.reserve(nv * sphere_count);
        sm.normals.reserve(nv * sphere_count);
        sm.indices.reserve(ico->indices.size() * sphere_count);
        for (const sphere& s : out.spheres) {
            const std::uint32_t base = static_cast<std::uint32_t>(sm.positions.size());
            for (std::size_t v = 0; v < nv; ++v) {
                sm.positions.push_back(s.center + s.radius * ico->positions[v]);
                sm.normals.push_back(ico->normals[v]);
            }
            for (std::uint32_t idx : ico->indices) sm.indices.push_back(base + idx);
        }
    }

    // ---- centreline: closed uniform cubic B-spline with the loop as control polygon
    const std::size_t m = o.tube_segments ? static_cast<std::size_t>(o.tube_segments)
                                          : std::max<std::size_t>(32, 4 * loop_size);
    const std::size_t k = static_cast<std::size_t>(o.tube_sides);
    out.centerline.resize(m);
    vector<glm::vec3> tangent = ctx.make_vector<glm::vec3>(m);
    for (std::size_t i = 0; i < m; ++i) {
        const double u = double(i) * double(loop_size) / double(m);
        const std::size_t seg = std::min(static_cast<std::size_t>(u), loop_size - 1);
        const float t = static_cast<float>(u - double(seg));
        const glm::vec3 p0 = loop[(seg + loop_size - 1) % loop_size], p1 = loop[seg], p2 = loop[(seg + 1) % loop_size],
                        p3 = loop[(seg + 2) % loop_size];
        const float t2 = t * t, t3 = t2 * t;
        const float b0 = (1 - 3 * t + 3 * t2 - t3) / 6, b1 = (4 - 6 * t2 + 3 * t3) / 6,
                    b2 = (1 + 3 * t + 3 * t2 - 3 * t3) / 6, b3 = t3 / 6;
        out.centerline[i] = b0 * p0 + b1 * p1 + b2 * p2 + b3 * p3;
        const float d0 = -0.5f * (1 - t) * (1 - t), d1 = 1.5f * t2 - 2 * t, d2 = 0.5f + t - 1.5f * t2, d3 = 0.5f * t2;
        tangent[i] = d0 * p0 + d1 * p1 + d2 * p2 + d3 * p3;
    }
    for (std::size_t i = 0; i < m; ++i) {
        float len = glm::length(tangent[i]);
        if (!(len > 1e-20f)) {  // a stationary point: use the chord
            tangent[i] = out.centerline[(i + 1) % m] - out.centerline[(i + m - 1) % m];
            len = glm::length(tangent[i]);
        }
        if (!(len > 1e-20f))
            return status::error(errc::degenerate_input, "the mouth loop is degenerate: its centreline stops at sample %zu",
                                 i);
        tangent[i] /= len;
    }

    // ---- radii from the profile, clamped by curvature and by clearance
    out.radii.resize(m);
    double length = 0.0;
    vector<float> arc = ctx.make_vector<float>(m + 1, 0.0f);
    for (std::size_t i = 0; i < m; ++i) {
        length += glm::length(out.centerline[(i + 1) % m] - out.centerline[i]);
        arc[i + 1] = static_cast<float>(length);
    }
    float r_max = 0.0f;
    for (std::size_t i = 0; i < m; ++i) {
        out.radii[i] = out.profile.radius(out.centerline[i]);
        r_max = std::max(r_max, out.radii[i]);
    }
    const float total = static_cast<float>(length);
    for (std::size_t i = 0; i < m; ++i) {
        float r = out.radii[i];
        const glm::vec3 prev = out.centerline[(i + m - 1) % m], cur = out.centerline[i], nxt = out.centerline[(i + 1) % m];
        // circumradius of three consecutive samples
        const float a = glm::length(cur - prev), b = glm::length(nxt - cur), c = glm::length(nxt - prev);
        const float area2 = glm::length(glm::cross(cur - prev, nxt - prev));
        if (area2 > 0.0f) r = std::min(r, 0.8f * (a * b * c) / (2.0f * area2));
        const float window = 3.0f * r_max;
        float clear = std::numeric_limits<float>::max();
        for (std::size_t j = 0; j < m; ++j) {
            float s = std::fabs(arc[j] - arc[i]);
            s = std::min(s, total - s);
            if (s <= window) continue;
            clear = std::min(clear, glm::length(out.centerline[j] - cur));
        }
        if (clear < std::numeric_limits<float>::max()) r = std::min(r, 0.45f * clear);
        if (r < out.radii[i]) ++out.clamped_rings;
        out.radii[i] = r;
    }

    // ---- rotation-minimizing frames (double reflection), closing twist spread evenly
    vector<glm::vec3> normal = ctx.make_vector<glm::vec3>(m + 1);
    {
        glm::vec3 t0 = tangent[0];
        glm::vec3 ref = std::fabs(t0.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
        normal[0] = glm::normalize(ref - glm::dot(ref, t0) * t0);
    }
    for (std::size_t i = 0; i < m; ++i) {
        const std::size_t j = (i + 1) % m;
        const glm::vec3 v1 = out.centerline[j] - out.centerline[i];
        const float c1 = glm::dot(v1, v1);
        glm::vec3 rl = normal[i], tl = tangent[i];
        if (c1 > 0.0f) {
            rl -= (2.0f / c1) * glm::dot(v1, rl) * v1;
            tl -= (2.0f / c1) * glm::dot(v1, tl) * v1;
        }
        const glm::vec3 v2 = tangent[j] - tl;
        const float c2 = glm::dot(v2, v2);
        glm::vec3 r = rl;
        if (c2 > 0.0f) r -= (2.0f / c2) * glm::dot(v2, rl) * v2;
        r -= glm::dot(r, tangent[j]) * tangent[j];
        normal[i + 1] = glm::normalize(r);
    }
    // twist between the transported frame back at sample 0 and the start frame
    const glm::vec3 binormal0 = glm::cross(tangent[0], normal[0]);
    const float twist = std::atan2(glm::dot(normal[m], binormal0), glm::dot(normal[m], normal[0]));

    // ---- ring frames: the side away from the mouth's centre first (outward,
    // where the lip meets the skin; v = 0), so the texture's v says which side
    // of the lip a texel is on; where that direction is undefined (a ring
    // centre on the axis through the mouth's centre along the tangent), the
    // rotation-minimizing frames for every ring.
    vector<glm::vec3> out_dir = ctx.make_vector<glm::vec3>(m);
    bool outward = true;
    {
        float extent = 0.0f;
        for (std::size_t i = 0; i < m; ++i) extent = std::max(extent, glm::length(out.centerline[i] - out.profile.center));
        for (std::size_t i = 0; i < m && outward; ++i) {
            glm::vec3 d = out.centerline[i] - out.profile.center;
            d -= glm::dot(d, tangent[i]) * tangent[i];
            const float l = glm::length(d);
            if (!(l > 1e-3f * extent)) outward = false;
            else out_dir[i] = d / l;
        }
    }
    for (std::size_t i = 0; i < m && !outward; ++i) {
        const float correction = -twist * float(i) / float(m);
        const glm::vec3 n0 = normal[i], b0 = glm::cross(tangent[i], n0);
        out_dir[i] = std::cos(correction) * n0 + std::sin(correction) * b0;
    }

    // ---- the tube: m rings of k vertices, welded into a torus; ping-pong UVs
    // (u along the mouth, 0 at the first ring and 1 halfway; v around the lip,
    // lip_v_margin facing away from the mouth's centre and 1 - lip_v_margin
    // facing into it)
    mesh& tube = out.tube;
    tube.positions.resize(m * k);
    tube.normals.resize(m * k);
    tube.uvs.resize(m * k);
    const float two_pi = 6.28318530717958647692f;
    for (std::size_t i = 0; i < m; ++i) {
        const glm::vec3 t = tangent[i];
        const glm::vec3 nn = out_dir[i];
        const glm::vec3 bb = glm::cross(t, nn);
        const float u = 1.0f - std::fabs(2.0f * float(i) / float(m) - 1.0f);
        for (std::size_t j = 0; j < k; ++j) {
            const float th = two_pi * float(j) / float(k);
            const glm::vec3 d = std::cos(th) * nn + std::sin(th) * bb;
            tube.positions[i * k + j] = out.centerline[i] + out.radii[i] * d;
            tube.normals[i * k + j] = d;
            const float v = 1.0f - std::fabs(2.0f * float(j) / float(k) - 1.0f);
            tube.uvs[i * k + j] = glm::vec2(u, lip_v_margin + (1.0f - 2.0f * lip_v_margin) * v);
        }
    }
    tube.indices.reserve(6 * m * k);
    for (std::size_t i = 0; i < m; ++i) {
        const std::size_t i1 = (i + 1) % m;
        for (std::size_t j = 0; j < k; ++j) {
            const std::size_t j1 = (j + 1) % k;
            const std::uint32_t a = static_cast<std::uint32_t>(i * k + j), b = static_cast<std::uint32_t>(i1 * k + j),
                                c = static_cast<std::uint32_t>(i1 * k + j1), d = static_cast<std::uint32_t>(i * k + j1);
            // counter-clockwise seen from outside (the ring direction d points out)
            const std::uint32_t tri[6] = {a, d, c, a, c, b};
            tube.indices.insert(tube.indices.end(), tri, tri + 6);
        }
    }
    return out;
}

/// The lip texture for the tube's uv layout (u along the mouth, v from the
/// skin side, lip_v_margin, to the side facing into the mouth,
/// 1 - lip_v_margin). Colours are the texture's own (sRGB) values in [0, 1].
struct lip_texture_options {
    std::uint32_t width = 512;   ///< texels along the mouth (u), 16..4096
    std::uint32_t height = 64;   ///< texels around the lip (v), 8..4096
    glm::vec3 rim_color{0.19f, 0.13f, 0.12f};    ///< where the lip meets the skin
    glm::vec3 lip_color{0.16f, 0.10f, 0.10f};    ///< the lip's outer surface (pigmented)
    glm::vec3 inner_color{0.66f, 0.36f, 0.38f};  ///< the wet inner side
    int creases = 40;            ///< fine creases across the lip over u in [0, 1], 0..512
    float crease_depth = 0.45f;  ///< how much a crease darkens the lip, [0, 1]
    float mottling = 0.10f;      ///< low-frequency brightness variation, [0, 0.5]
    std::uint64_t seed = 1;
};

namespace detail {
inline float lip_smoothstep(float a, float b, float x) noexcept {
    float t = (x - a) / (b - a);
    t = std::min(1.0f, std::max(0.0f, t));
    return t * t * (3.0f - 2.0f * t);
}
}  // namespace detail

/// Paint the lip texture (RGBA8, alpha 255). Every crease is a thin dark line
/// across the lip's outer surface at a seeded position and width, fading out
/// toward the rim and the inner side; the mottling is a seeded smooth noise
/// along u. Deterministic for a seed. O(width * height).
inline status make_lip_texture(image_rgba8& out, const lip_texture_options& o = {},
                               const context& ctx = default_context()) {
    if (o.width < 16 || o.width > 4096 || o.height < 8 || o.height > 4096)
        return status::error(errc::invalid_argument, "lip texture must be 16..4096 x 8..4096 texels, got %u x %u",
                             o.width, o.height);
    if (o.creases < 0 || o.creases > 512)
        return status::error(errc::invalid_argument, "lip creases must lie in [0, 512], got %d", o.creases);
    if (!(o.crease_depth >= 0.0f && o.crease_depth <= 1.0f))
        return status::error(errc::invalid_argument, "lip crease_depth must lie in [0, 1], got %g",
                             double(o.crease_depth));
    if (!(o.mottling >= 0.0f && o.mottling <= 0.5f))
        return status::error(errc::invalid_argument, "lip mottling must lie in [0, 0.5], got %g", double(o.mottling));
    for (const glm::vec3* c : {&o.rim_color, &o.lip_color, &o.inner_color})
        for (int k = 0; k < 3; ++k)
            if (!((*c)[k] >= 0.0f && (*c)[k] <= 1.0f))
                return status::error(errc::invalid_argument, "lip colours must lie in [0, 1], got %g", double((*c)[k]));
    PELT_TRY(resize_image(out, o.width, o.height, 4, std::uint8_t(255)));
    splitmix64 rng(splitmix64_stream_seed(o.seed, 0x11B5));
    // Crease centres (jittered around an even spacing), half widths and depths.
    vector<float> centre = ctx.make_vector<float>(std::size_t(o.creases)),
                  half = ctx.make_vector<float>(std::size_t(o.creases)),
                  depth = ctx.make_vector<float>(std::size_t(o.creases));
    for (int i = 0; i < o.creases; ++i) {
        centre[std::size_t(i)] = (float(i) + 0.5f + 0.35f * (2.0f * rng.next_float() - 1.0f)) / float(o.creases);
        half[std::size_t(i)] = (0.12f + 0.10f * rng.next_float()) / float(o.creases);
        depth[std::size_t(i)] = o.crease_depth * (0.6f + 0.4f * rng.next_float());
    }
    constexpr int knots = 17;  // mottling: a smooth periodic curve through seeded knots
    float knot[knots];
    for (float& k : knot) k = 2.0f * rng.next_float() - 1.0f;
    const float W = float(o.width), H = float(o.height);
    for (std::uint32_t x = 0; x < o.width; ++x) {
        const float u = (float(x) + 0.5f) / W;
        float crease = 0.0f;  // the deepest crease at u
        for (int i = 0; i < o.creases; ++i) {
            float d = std::fabs(u - centre[std::size_t(i)]);
            d = std::min(d, 1.0f - d);
            const float h = half[std::size_t(i)];
            if (d < h) crease = std::max(crease, depth[std::size_t(i)] * (1.0f - (d / h) * (d / h)));
        }
        float a = u * float(knots);
        const int k0 = int(std::floor(a)) % knots;
        a -= std::floor(a);
        const float sm = a * a * (3.0f - 2.0f * a);
        const float mottle = 1.0f + o.mottling * (knot[k0] * (1.0f - sm) + knot[(k0 + 1) % knots] * sm);
        for (std::uint32_t y = 0; y < o.height; ++y) {
            const float v = ((float(y) + 0.5f) / H - lip_v_margin) / (1.0f - 2.0f * lip_v_margin);
            const float to_lip = detail::lip_smoothstep(0.0f, 0.22f, v);
            const float to_inner = detail::lip_smoothstep(0.62f, 0.86f, v);
            glm::vec3 c = o.rim_color + (o.lip_color - o.rim_color) * to_lip;
            const float across = to_lip * (1.0f - to_inner);  // creases only on the outer surface
            c *= mottle * (1.0f - crease * across);
            c = c + (o.inner_color * (0.92f + 0.08f * mottle) - c) * to_inner;
            std::uint8_t* p = out.at(x, y);
            for (int k = 0; k < 3; ++k) p[k] = std::uint8_t(std::min(255.0f, std::max(0.0f, c[k] * 255.0f + 0.5f)));
            p[3] = 255;
        }
    }
    return status::success();
}

inline result<image_rgba8> make_lip_texture(const lip_texture_options& o = {}, const context& ctx = default_context()) {
    image_rgba8 img(ctx);
    PELT_TRY(make_lip_texture(img, o, ctx));
    return img;
}

PELT_NAMESPACE_END

#endif  // PELT_SKIN_LIPS_HPP
