// A tiny z-buffer rasterizer for previews: perspective camera, Lambert
// shading, an optional cut plane that removes the near half of a mesh so
// what is inside shows. Not part of the SDK.
#ifndef PELT_EXAMPLES_TOWEL_PREVIEW_RASTER_HPP
#define PELT_EXAMPLES_TOWEL_PREVIEW_RASTER_HPP

#include "pelt/core/image.hpp"
#include "pelt/core/mesh.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace towel_preview {

struct camera {
    glm::vec3 eye{0, 0, 1}, target{0, 0, 0}, up{0, 1, 0};
    float fov_deg = 35.0f;
};

struct canvas {
    pelt::image_rgba8 image;
    std::vector<float> depth;
    canvas(std::uint32_t w, std::uint32_t h) {
        image.width = w;
        image.height = h;
        image.pixels.assign(std::size_t(w) * h * 4, 0);
        for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
            image.pixels[4 * i + 0] = 235;
            image.pixels[4 * i + 1] = 235;
            image.pixels[4 * i + 2] = 240;
            image.pixels[4 * i + 3] = 255;
        }
        depth.assign(std::size_t(w) * h, std::numeric_limits<float>::infinity());
    }
};

/// Draw `m`; when `cut` is set, triangles with a vertex on the positive side
/// of the plane dot(cut_normal, p) > cut_offset are skipped.
inline void draw(canvas& c, const pelt::mesh& m, const camera& cam, glm::vec3 color, bool cut = false,
                 glm::vec3 cut_normal = glm::vec3(1, 0, 0), float cut_offset = 0.0f) {
    const glm::vec3 f = glm::normalize(cam.target - cam.eye);
    const glm::vec3 r = glm::normalize(glm::cross(f, cam.up));
    const glm::vec3 u = glm::cross(r, f);
    const float w = float(c.image.width), h = float(c.image.height);
    const float focal = 0.5f * h / std::tan(0.5f * cam.fov_deg * 3.14159265f / 180.0f);
    const glm::vec3 light = glm::normalize(-f + 0.6f * u + 0.4f * r);
    auto project = [&](const glm::vec3& p, glm::vec3& s) {
        const glm::vec3 d = p - cam.eye;
        const float z = glm::dot(d, f);
        if (z <= 1e-6f) return false;
        s = glm::vec3(0.5f * w + focal * glm::dot(d, r) / z, 0.5f * h - focal * glm::dot(d, u) / z, z);
        return true;
    };
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const glm::vec3 p[3] = {m.positions[m.indices[3 * t]], m.positions[m.indices[3 * t + 1]],
                                m.positions[m.indices[3 * t + 2]]};
        if (cut && (glm::dot(cut_normal, p[0]) > cut_offset || glm::dot(cut_normal, p[1]) > cut_offset ||
                    glm::dot(cut_normal, p[2]) > cut_offset))
            continue;
        glm::vec3 s[3];
        if (!project(p[0], s[0]) || !project(p[1], s[1]) || !project(p[2], s[2])) continue;
        glm::vec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
        const float nl = glm::length(n);
        if (!(nl > 0)) continue;
        n /= nl;
        const float facing = glm::dot(n, -f);
        const float lam = std::fabs(glm::dot(n, light));
        const float shade = (0.25f + 0.75f * lam) * (facing < 0 ? 0.6f : 1.0f);  // back faces darker
        const glm::vec3 col = glm::clamp(color * shade, glm::vec3(0), glm::vec3(1));
        const float area = (s[1].x - s[0].x) * (s[2].y - s[0].y) - (s[2].x - s[0].x) * (s[1].y - s[0].y);
        if (std::fabs(area) < 1e-12f) continue;
        const int x0 = std::max(0, int(std::floor(std::min({s[0].x, s[1].x, s[2].x}))));
        const int x1 = std::min(int(w) - 1, int(std::ceil(std::max({s[0].x, s[1].x, s[2].x}))));
        const int y0 = std::max(0, int(std::floor(std::min({s[0].y, s[1].y, s[2].y}))));
        const int y1 = std::min(int(h) - 1, int(std::ceil(std::max({s[0].y, s[1].y, s[2].y}))));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const float px = float(x) + 0.5f, py = float(y) + 0.5f;
                float b[3];
                for (int k = 0; k < 3; ++k) {
                    const glm::vec3& a = s[(k + 1) % 3];
                    const glm::vec3& bb = s[(k + 2) % 3];
                    b[k] = ((bb.x - a.x) * (py - a.y) - (px - a.x) * (bb.y - a.y)) / area;
                }
                if (b[0] < 0 || b[1] < 0 || b[2] < 0) continue;
                const float z = 1.0f / (b[0] / s[0].z + b[1] / s[1].z + b[2] / s[2].z);
                float& zb = c.depth[std::size_t(y) * c.image.width + std::size_t(x)];
                if (z >= zb) continue;
                zb = z;
                std::uint8_t* px8 = c.image.at(std::uint32_t(x), std::uint32_t(y));
                px8[0] = std::uint8_t(255.0f * col.r);
                px8[1] = std::uint8_t(255.0f * col.g);
                px8[2] = std::uint8_t(255.0f * col.b);
                px8[3] = 255;
            }
    }
}

}  // namespace towel_preview

#endif
