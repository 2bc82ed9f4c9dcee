// pelt-creature's own preview renderer (see raster_preview.hpp).
#include "raster_preview.hpp"

#include "pelt/core/jobs.hpp"

#include "common/raster.hpp"

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <utility>

namespace creature {
namespace {

constexpr float pi = 3.14159265358979f;

float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }
float linear_to_srgb(float c) {
    c = std::min(std::max(c, 0.0f), 1.0f);
    return c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}
glm::vec3 hex_linear(std::uint32_t rgb) {
    return {srgb_to_linear(float((rgb >> 16) & 255) / 255.0f), srgb_to_linear(float((rgb >> 8) & 255) / 255.0f),
            srgb_to_linear(float(rgb & 255) / 255.0f)};
}

// The web viewer's look (examples/web-viewer/viewer.js): background, lights, camera.
constexpr std::uint32_t background_rgb = 0x20242a;
constexpr float fov_deg = 35.0f;

/// A base colour texture in linear RGB (alpha as stored), with its mip chain.
struct texture {
    std::vector<std::vector<glm::vec4>> levels;
    std::vector<int> w, h;

    void build(const pelt::image_rgba8& img) {
        float lut[256];
        for (int i = 0; i < 256; ++i) lut[i] = srgb_to_linear(float(i) / 255.0f);
        int cw = int(img.width), ch = int(img.height);
        std::vector<glm::vec4> base(std::size_t(cw) * std::size_t(ch));
        for (std::size_t i = 0; i < base.size(); ++i) {
            const std::uint8_t* p = img.pixels.data() + 4 * i;
            base[i] = glm::vec4(lut[p[0]], lut[p[1]], lut[p[2]], float(p[3]) / 255.0f);
        }
        levels.push_back(std::move(base));
        w.push_back(cw);
        h.push_back(ch);
        while (cw > 1 || ch > 1) {
            const int nw = std::max(1, cw / 2), nh = std::max(1, ch / 2);
            const std::vector<glm::vec4>& src = levels.back();
            std::vector<glm::vec4> dst(std::size_t(nw) * std::size_t(nh));
            for (int y = 0; y < nh; ++y)
                for (int x = 0; x < nw; ++x) {
                    glm::vec4 sum(0.0f);
                    for (int dy = 0; dy < 2; ++dy)
                        for (int dx = 0; dx < 2; ++dx) {
                            const int sx = std::min(cw - 1, 2 * x + dx), sy = std::min(ch - 1, 2 * y + dy);
                            sum += src[std::size_t(sy) * std::size_t(cw) + std::size_t(sx)];
                        }
                    dst[std::size_t(y) * std::size_t(nw) + std::size_t(x)] = sum * 0.25f;
                }
            levels.push_back(std::move(dst));
            w.push_back(nw);
            h.push_back(nh);
            cw = nw;
            ch = nh;
        }
    }

    /// The four texels around `uv` at one level and their weights (bilinear,
    /// glTF's default REPEAT wrapping, v down the image).
    struct taps {
        const glm::vec4 *t00, *t10, *t01, *t11;
        float ax, ay;
    };
    taps locate(int level, glm::vec2 uv) const {
        const int lw = w[std::size_t(level)], lh = h[std::size_t(level)];
        const glm::vec4* t = levels[std::size_t(level)].data();
        const float x = uv.x * float(lw) - 0.5f, y = uv.y * float(lh) - 0.5f;
        const float fx = std::floor(x), fy = std::floor(y);
        const long ix = long(fx), iy = long(fy);
        auto wrap = [](long i, int n) -> std::size_t {
            if (i >= 0 && i < n) return std::size_t(i);
            return std::size_t(((i % n) + n) % n);
        };
        const std::size_t x0 = wrap(ix, lw), x1 = wrap(ix + 1, lw), y0 = wrap(iy, lh), y1 = wrap(iy + 1, lh);
        const std::size_t row = std::size_t(lw);
        return {t + y0 * row + x0, t + y0 * row + x1, t + y1 * row + x0, t + y1 * row + x1, x - fx, y - fy};
    }
    static float alpha(const taps& k) {
        return (k.t00->a * (1.0f - k.ax) + k.t10->a * k.ax) * (1.0f - k.ay) + (k.t01->a * (1.0f - k.ax) + k.t11->a * k.ax) * k.ay;
    }
    static glm::vec4 rgba(const taps& k) {
        return (*k.t00 * (1.0f - k.ax) + *k.t10 * k.ax) * (1.0f - k.ay) + (*k.t01 * (1.0f - k.ax) + *k.t11 * k.ax) * k.ay;
    }
};

/// One mesh ready to draw in one view: screen positions and 1/w per vertex.
struct prepared {
    const pelt::scene_mesh* mesh = nullptr;
    glm::vec4 base_color{1.0f};
    const texture* tex = nullptr;
    enum { opaque, mask, blend } mode = opaque;
    float cutoff = 0.5f;
    bool double_sided = false;
    std::vector<glm::vec3> screen;  ///< x, y in samples, z = 1/w (larger is nearer)
    std::vector<float> lod;         ///< per triangle: the mip level of the texture
};

struct lights {
    glm::vec3 sky, ground, up{0.0f, 1.0f, 0.0f};
    glm::vec3 key_dir, key_color, rim_dir, rim_color;

    glm::vec3 irradiance(const glm::vec3& n) const {
        const float hemi = 0.5f * glm::dot(n, up) + 0.5f;
        glm::vec3 e = ground + (sky - ground) * hemi;
        e += key_color * std::max(0.0f, glm::dot(n, key_dir));
        e += rim_color * std::max(0.0f, glm::dot(n, rim_dir));
        return e;
    }
};

struct frame_buffer {
    int w = 0, h = 0;
    std::vector<glm::vec3> color;  ///< linear
    std::vector<float> depth;      ///< 1/w, 0 = far
};

struct band_job {
    const std::vector<prepared>* meshes = nullptr;
    const std::vector<std::size_t>* order = nullptr;
    const lights* light = nullptr;
    frame_buffer* fb = nullptr;
    int band_rows = 0;
};

void draw_triangle(const prepared& p, std::size_t t, const lights& L, frame_buffer& fb, int row0, int row1) {
    const pelt::mesh& m = p.mesh->mesh;
    const std::uint32_t i0 = m.indices[3 * t], i1 = m.indices[3 * t + 1], i2 = m.indices[3 * t + 2];
    const glm::vec3 &a = p.screen[i0], &b = p.screen[i1], &c = p.screen[i2];
    if (!(a.z > 0.0f && b.z > 0.0f && c.z > 0.0f)) return;  // behind the camera or at the near plane
    const float area = raster::signed_area(a, b, c);
    if (!(std::fabs(area) > 1e-12f)) return;
    const bool front = area < 0.0f;  // counter-clockwise in the view is clockwise with y down
    if (!front && !p.double_sided) return;

    const bool has_n = !m.normals.empty(), has_uv = !m.uvs.empty() && p.tex != nullptr;
    const bool has_col = !p.mesh->colors.empty();
    glm::vec3 face_n(0.0f);
    if (!has_n) {
        face_n = glm::cross(m.positions[i1] - m.positions[i0], m.positions[i2] - m.positions[i0]);
        const float len = glm::length(face_n);
        face_n = len > 0.0f ? face_n / len : glm::vec3(0.0f, 0.0f, 1.0f);
    }
    const int level = int(p.lod.empty() ? 0.0f : p.lod[t]);
    raster::scan_triangle(a, b, c, 0, fb.w, row0, row1, [&](const raster::fragment& f) {
        const std::size_t k = std::size_t(f.y) * std::size_t(fb.w) + std::size_t(f.x);
        if (f.inv_w <= fb.depth[k]) return;
        const float q0 = f.q0, q1 = f.q1, q2 = f.q2;
        glm::vec4 albedo = p.base_color;
        if (has_col) albedo *= p.mesh->colors[i0] * q0 + p.mesh->colors[i1] * q1 + p.mesh->colors[i2] * q2;
        if (has_uv) {
            const texture::taps tk = p.tex->locate(level, m.uvs[i0] * q0 + m.uvs[i1] * q1 + m.uvs[i2] * q2);
            // An alpha-tested fragment is mostly discarded (fur shells): test alpha first.
            if (p.mode == prepared::mask && albedo.a * texture::alpha(tk) < p.cutoff) return;
            albedo *= texture::rgba(tk);
        }
        if (p.mode == prepared::mask && albedo.a < p.cutoff) return;
        glm::vec3 n = has_n ? m.normals[i0] * q0 + m.normals[i1] * q1 + m.normals[i2] * q2 : face_n;
        const float len = glm::length(n);
        n = len > 0.0f ? n / len : face_n;
        if (!front) n = -n;
        const glm::vec3 lit = glm::vec3(albedo) * L.irradiance(n) * (1.0f / pi);
        if (p.mode == prepared::blend) {
            const float alpha = std::min(std::max(albedo.a, 0.0f), 1.0f);
            fb.color[k] = lit * alpha + fb.color[k] * (1.0f - alpha);
        } else {
            fb.color[k] = lit;
            fb.depth[k] = f.inv_w;
        }
    });
}

void draw_band(void* data, std::size_t band) {
    const band_job& j = *static_cast<const band_job*>(data);
    const int row0 = int(band) * j.band_rows, row1 = std::min(j.fb->h, row0 + j.band_rows);
    for (std::size_t mi : *j.order) {
        const prepared& p = (*j.meshes)[mi];
        const std::size_t n = p.mesh->mesh.triangle_count();
        for (std::size_t t = 0; t < n; ++t) draw_triangle(p, t, *j.light, *j.fb, row0, row1);
    }
}

struct camera {
    glm::vec3 eye, target, up;
    glm::mat4 view_proj;
    float aspect = 1.0f;

    void update() {
        const glm::vec3 f = glm::normalize(target - eye);
        const glm::vec3 s = glm::normalize(glm::cross(f, up));
        const glm::vec3 u = glm::cross(s, f);
        glm::mat4 v(1.0f);
        v[0][0] = s.x; v[1][0] = s.y; v[2][0] = s.z;
        v[0][1] = u.x; v[1][1] = u.y; v[2][1] = u.z;
        v[0][2] = -f.x; v[1][2] = -f.y; v[2][2] = -f.z;
        v[3][0] = -glm::dot(s, eye); v[3][1] = -glm::dot(u, eye); v[3][2] = glm::dot(f, eye);
        const float t = std::tan(fov_deg * pi / 360.0f);
        glm::mat4 p(0.0f);
        p[0][0] = 1.0f / (aspect * t);
        p[1][1] = 1.0f / t;
        p[2][3] = -1.0f;  // w = distance in front of the camera; depth comes from 1/w
        view_proj = p * v;
    }
    glm::vec3 right() const { return glm::normalize(glm::cross(target - eye, up)); }
    glm::vec3 true_up() const { return glm::cross(right(), glm::normalize(target - eye)); }
};

glm::vec3 rotate(const glm::vec3& v, const glm::vec3& axis, float angle) {
    const glm::vec3 k = glm::normalize(axis);
    return v * std::cos(angle) + glm::cross(k, v) * std::sin(angle) + k * glm::dot(k, v) * (1.0f - std::cos(angle));
}

bool view_angles(const char* name, float& az, float& el) {
    struct named { const char* name; float az, el; };
    static const named views[] = {{"front", 0, 5}, {"three-quarter", 40, 18}, {"side", 90, 5}, {"back", 180, 10}, {"top", 0, 80}};
    for (const named& v : views)
        if (std::strcmp(v.name, name) == 0) {
            az = v.az * pi / 180.0f;
            el = v.el * pi / 180.0f;
            return true;
        }
    return false;
}

}  // namespace

bool render_scene_view(const pelt::scene& s, const char* view, const raster_preview_options& o,
                       const pelt::context& ctx, pelt::image_rgba8& out, raster_view_stats& stats,
                       std::string& error) {
    float az = 0, el = 0;
    if (!view_angles(view, az, el)) {
        error = std::string("unknown view '") + view + "' (one of front, three-quarter, side, back, top)";
        return false;
    }
    if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192 || o.supersample < 1 || o.supersample > 4 ||
        !(o.fill > 0.1f && o.fill < 1.0f)) {
        error = "preview size must be 16..8192 pixels, supersampling 1..4 and fill in (0.1, 1)";
        return false;
    }
    // Bounds and framing points of what is drawn.
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    std::vector<glm::vec3> frame_points;
    std::size_t visible = 0;
    for (const pelt::scene_mesh& sm : s.meshes) {
        if (sm.hidden || sm.mesh.positions.empty() || sm.mesh.indices.empty()) continue;
        ++visible;
        const std::size_t step = std::max<std::size_t>(1, sm.mesh.positions.size() / 6000);
        for (std::size_t i = 0; i < sm.mesh.positions.size(); ++i) {
            const glm::vec3& p = sm.mesh.positions[i];
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
            if (i % step == 0) frame_points.push_back(p);
        }
    }
    if (visible == 0) {
        error = "the scene has no visible mesh to draw";
        return false;
    }
    const glm::vec3 centre = 0.5f * (lo + hi);
    const float radius = std::max(0.5f * glm::length(hi - lo), 1e-6f);

    // Camera: the viewer's front (+z) turned about up (+y), then raised; the
    // drawn points' rectangle centred and scaled to `fill` of the frame.
    camera cam;
    cam.aspect = float(o.width) / float(o.height);
    cam.up = glm::vec3(0.0f, 1.0f, 0.0f);
    glm::vec3 dir = rotate(glm::vec3(0.0f, 0.0f, 1.0f), cam.up, az);
    dir = rotate(dir, glm::cross(dir, cam.up), el);
    const float fov = fov_deg * pi / 180.0f;
    const float fit = std::min(fov, 2.0f * std::atan(std::tan(fov / 2.0f) * cam.aspect));
    float dist = radius / std::sin(fit / 2.0f);
    glm::vec3 target = centre;
    for (int pass = 0; pass < 6; ++pass) {
        cam.eye = target + dir * dist;
        cam.target = target;
        cam.update();
        float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
        bool behind = false;
        for (const glm::vec3& p : frame_points) {
            const glm::vec4 c = cam.view_proj * glm::vec4(p, 1.0f);
            if (c.w <= 1e-6f) { behind = true; continue; }
            x0 = std::min(x0, c.x / c.w); x1 = std::max(x1, c.x / c.w);
            y0 = std::min(y0, c.y / c.w); y1 = std::max(y1, c.y / c.w);
        }
        if (behind) { dist *= 1.5f; continue; }
        const float extent = std::max(x1 - x0, y1 - y0) / 2.0f;
        if (!(extent > 0.0f)) break;
        const float half_h = dist * std::tan(fov / 2.0f);
        target += cam.right() * (0.5f * (x0 + x1) * half_h * cam.aspect) + cam.true_up() * (0.5f * (y0 + y1) * half_h);
        dist = std::max(dist * extent / o.fill, radius * 0.05f);
    }
    cam.eye = target + dir * dist;
    cam.target = target;
    cam.update();

    // Lights as the viewer has them: a hemisphere light, and a key and a rim
    // light parented to the camera, shining at the world origin.
    lights L;
    L.sky = hex_linear(0xf2f0ff) * 1.6f;
    L.ground = hex_linear(0x3a3026) * 1.6f;
    const glm::vec3 cr = cam.right(), cu = cam.true_up(), cb = -glm::normalize(cam.target - cam.eye);
    const glm::vec3 key_pos = cam.eye + cr * 0.6f + cu * 0.8f + cb * 1.0f;
    const glm::vec3 rim_pos = cam.eye + cr * -1.0f + cu * 0.4f + cb * -0.8f;
    L.key_dir = glm::normalize(key_pos);
    L.rim_dir = glm::normalize(rim_pos);
    L.key_color = glm::vec3(2.2f);
    L.rim_color = hex_linear(0xc8d8ff) * 0.8f;

    // Textures used as base colour, each prepared once.
    std::vector<texture> textures(s.textures.size());
    std::vector<char> built(s.textures.size(), 0);
    const int ss = o.supersample;
    frame_buffer fb;
    fb.w = o.width * ss;
    fb.h = o.height * ss;
    fb.color.assign(std::size_t(fb.w) * std::size_t(fb.h), hex_linear(background_rgb));
    fb.depth.assign(fb.color.size(), 0.0f);

    std::vector<prepared> meshes;
    meshes.reserve(visible);
    for (const pelt::scene_mesh& sm : s.meshes) {
        if (sm.hidden || sm.mesh.positions.empty() || sm.mesh.indices.empty()) continue;
        prepared p;
        p.mesh = &sm;
        if (sm.material >= 0 && std::size_t(sm.material) < s.materials.size()) {
            const pelt::material& mat = s.materials[std::size_t(sm.material)];
            p.base_color = mat.base_color;
            p.double_sided = mat.double_sided;
            p.cutoff = mat.alpha_cutoff;
            p.mode = mat.alpha_mode == pelt::material::alpha::mask    ? prepared::mask
                     : mat.alpha_mode == pelt::material::alpha::blend ? prepared::blend
                                                                      : prepared::opaque;
            const int t = mat.base_color_texture;
            if (t >= 0 && std::size_t(t) < s.textures.size() && !s.textures[std::size_t(t)].empty()) {
                if (!built[std::size_t(t)]) {
                    textures[std::size_t(t)].build(s.textures[std::size_t(t)]);
                    built[std::size_t(t)] = 1;
                }
                p.tex = &textures[std::size_t(t)];
            }
        }
        const pelt::mesh& m = sm.mesh;
        p.screen.resize(m.positions.size());
        for (std::size_t i = 0; i < m.positions.size(); ++i) {
            const glm::vec4 c = cam.view_proj * glm::vec4(m.positions[i], 1.0f);
            if (c.w <= radius * 1e-3f) {
                p.screen[i] = glm::vec3(0.0f, 0.0f, -1.0f);
                continue;
            }
            const float iw = 1.0f / c.w;
            p.screen[i] = glm::vec3((c.x * iw * 0.5f + 0.5f) * float(fb.w), (0.5f - c.y * iw * 0.5f) * float(fb.h), iw);
        }
        if (p.tex && !m.uvs.empty()) {
            // One mip level per triangle: texels per sample from the areas.
            const float tw = float(p.tex->w[0]), th = float(p.tex->h[0]);
            const float top = float(p.tex->levels.size() - 1);
            p.lod.resize(m.triangle_count());
            for (std::size_t t = 0; t < m.triangle_count(); ++t) {
                const std::uint32_t a = m.indices[3 * t], b = m.indices[3 * t + 1], c = m.indices[3 * t + 2];
                const glm::vec2 e1 = m.uvs[b] - m.uvs[a], e2 = m.uvs[c] - m.uvs[a];
                const float uv_area = std::fabs(e1.x * e2.y - e1.y * e2.x) * tw * th;
                const glm::vec3 &A = p.screen[a], &B = p.screen[b], &C = p.screen[c];
                const float px_area = std::fabs((B.x - A.x) * (C.y - A.y) - (C.x - A.x) * (B.y - A.y));
                float lod = px_area > 0.0f && uv_area > 0.0f ? 0.5f * std::log2(uv_area / px_area) : 0.0f;
                p.lod[t] = std::min(std::max(std::round(lod), 0.0f), top);
            }
        }
        meshes.push_back(std::move(p));
    }

    // Opaque, then alpha-tested, then blended far to near (as three.js sorts).
    std::vector<std::size_t> order;
    for (int pass = 0; pass < 2; ++pass)
        for (std::size_t i = 0; i < meshes.size(); ++i)
            if ((pass == 0 && meshes[i].mode == prepared::opaque) || (pass == 1 && meshes[i].mode == prepared::mask))
                order.push_back(i);
    std::vector<std::pair<float, std::size_t>> blended;
    for (std::size_t i = 0; i < meshes.size(); ++i) {
        if (meshes[i].mode != prepared::blend) continue;
        glm::vec3 c(0.0f);
        for (const glm::vec3& q : meshes[i].mesh->mesh.positions) c += q;
        c /= float(meshes[i].mesh->mesh.positions.size());
        blended.push_back({glm::length(c - cam.eye), i});
    }
    std::sort(blended.begin(), blended.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& b : blended) order.push_back(b.second);

    band_job job;
    job.meshes = &meshes;
    job.order = &order;
    job.light = &L;
    job.fb = &fb;
    job.band_rows = 32 * ss;
    const std::size_t bands = std::size_t((fb.h + job.band_rows - 1) / job.band_rows);
    if (ctx.jobs.parallel_for)
        ctx.jobs.parallel_for(ctx.jobs.user, bands, &draw_band, &job);
    else
        for (std::size_t b = 0; b < bands; ++b) draw_band(&job, b);

    // Resolve: box filter in linear light, then sRGB.
    out.width = std::uint32_t(o.width);
    out.height = std::uint32_t(o.height);
    out.pixels.assign(std::size_t(o.width) * std::size_t(o.height) * 4, 0);
    const glm::vec3 bg = hex_linear(background_rgb);
    const int bg8[3] = {int(std::lround(linear_to_srgb(bg.x) * 255.0f)), int(std::lround(linear_to_srgb(bg.y) * 255.0f)),
                        int(std::lround(linear_to_srgb(bg.z) * 255.0f))};
    double sum = 0, sum2 = 0;
    std::size_t covered = 0, border = 0;
    const float inv = 1.0f / float(ss * ss);
    for (int y = 0; y < o.height; ++y)
        for (int x = 0; x < o.width; ++x) {
            glm::vec3 c(0.0f);
            for (int dy = 0; dy < ss; ++dy)
                for (int dx = 0; dx < ss; ++dx)
                    c += fb.color[std::size_t(y * ss + dy) * std::size_t(fb.w) + std::size_t(x * ss + dx)];
            c *= inv;
            std::uint8_t* px = out.at(std::uint32_t(x), std::uint32_t(y));
            int v[3];
            for (int k = 0; k < 3; ++k) {
                v[k] = int(std::lround(linear_to_srgb(c[k]) * 255.0f));
                px[k] = std::uint8_t(v[k]);
            }
            px[3] = 255;
            const double lum = 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
            sum += lum;
            sum2 += lum * lum;
            if (std::abs(v[0] - bg8[0]) + std::abs(v[1] - bg8[1]) + std::abs(v[2] - bg8[2]) > 12) {
                ++covered;
                if (x == 0 || y == 0 || x == o.width - 1 || y == o.height - 1) ++border;
            }
        }
    const double n = double(o.width) * double(o.height);
    const double mean = sum / n;
    stats.coverage = double(covered) / n;
    stats.stddev = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
    stats.border = border;
    return true;
}

preview_outcome render_previews_native(const std::string& glb, const std::string& prefix, unsigned long long triangles,
                                       const pelt::context& ctx, const raster_preview_options& o) {
    preview_outcome r;
    r.kind = preview_outcome::failed;
    auto sc = pelt::read_gltf(glb.c_str(), {}, ctx);
    if (!sc) {
        r.message = "preview: reading back " + glb + ": " + sc.error().message();
        return r;
    }
    unsigned long long decoded = 0;
    for (const pelt::scene_mesh& m : sc->meshes) decoded += m.mesh.triangle_count();
    if (decoded != triangles) {
        r.message = "preview: the file decodes to " + std::to_string(decoded) + " triangles, the writer reported " +
                    std::to_string(triangles);
        return r;
    }
    std::vector<std::string> written;
    auto cleanup = [&] {
        for (const std::string& f : written) std::remove(f.c_str());
    };
    for (const char* view : {"front", "three-quarter"}) {
        pelt::image_rgba8 img(ctx);
        raster_view_stats st;
        std::string error;
        if (!render_scene_view(*sc, view, o, ctx, img, st, error)) {
            cleanup();
            r.message = std::string("preview: ") + view + " view: " + error;
            return r;
        }
        char what[160] = "";
        if (st.coverage < 0.02)
            std::snprintf(what, sizeof(what), "is blank (%.2f%% of pixels differ from the background)", st.coverage * 100.0);
        else if (st.stddev < 2.0)
            std::snprintf(what, sizeof(what), "is uniform (luminance stddev %.2f)", st.stddev);
        if (what[0]) {
            cleanup();
            r.message = std::string("preview: the ") + view + " view " + what;
            return r;
        }
        const std::string file = prefix + "." + view + ".png";
        const pelt::status w = pelt::write_png(file.c_str(), img);
        if (!w.ok()) {
            cleanup();
            r.message = "preview: writing " + file + ": " + w.message();
            return r;
        }
        written.push_back(file);
    }
    r.kind = preview_outcome::ok;
    return r;
}

}  // namespace creature
