// pelt-creature wrinkle color map: furrows placed on the creature's face
// from its skin regions (eyes, nose, mouth), bound to FACS action units, with
// a Delaunay microstructure, embossed into the skin's base color by
// pelt::wrinkle_runtime for the --expression and --age asked for.
//
// Furrows are laid out in 3D around the region centres (forehead lines above
// the eyes, glabella lines between them, crow's feet at the outer eye
// corners, nose wrinkles across the snout, nasolabial folds from the nose to
// the mouth corners) and mapped to texture space through the skin's UVs.
// A furrow whose mapped points jump across a UV seam is dropped (and noted).
#include "anatomy_io.hpp"

#include <pelt/wrinkles/microstructure.hpp>
#include <pelt/wrinkles/runtime.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace creature {

namespace {

struct region_info {
    bool found = false;
    glm::vec3 center{0.0f};
    float radius = 0.0f;
};

region_info region_of(const pelt::mesh& skin, const pelt::vector<std::string>& names, const char* name) {
    region_info r;
    const pelt::region_id id = find_region(names, name);
    if (id == pelt::no_region || skin.regions.size() != skin.vertex_count()) return r;
    glm::dvec3 sum(0.0);
    std::size_t n = 0;
    for (std::size_t v = 0; v < skin.vertex_count(); ++v)
        if (skin.regions[v] == id) {
            sum += glm::dvec3(skin.positions[v]);
            ++n;
        }
    if (n == 0) return r;
    r.center = glm::vec3(sum / double(n));
    double d = 0.0;
    for (std::size_t v = 0; v < skin.vertex_count(); ++v)
        if (skin.regions[v] == id) d += glm::length(glm::dvec3(skin.positions[v]) - glm::dvec3(r.center));
    r.radius = float(d / double(n));
    r.found = true;
    return r;
}

struct furrow_plan {
    std::string name;
    std::vector<glm::vec3> points;  // 3D, near the skin
    std::vector<std::pair<int, float>> aus;  // action unit, weight
    float depth = 1.0f;
    float band = 0.02f;
};

}  // namespace

bool paint_skin_color(pelt::image_rgba8& out, const pelt::mesh& skin, const pelt::vector<std::string>& region_names,
                      const options& o, const pelt::context& ctx, std::string& note, std::string& error) {
    out = pelt::image_rgba8(ctx);
    const bool asked = !o.expression.empty() || o.age >= 0.0f;
    if (skin.uvs.size() != skin.vertex_count()) {
        note = "the skin has no UVs: no color map";
        return true;
    }
    const region_info eye_l = region_of(skin, region_names, "eye.L"), eye_r = region_of(skin, region_names, "eye.R");
    const region_info nose = region_of(skin, region_names, "nose"), mouth = region_of(skin, region_names, "mouth");
    if (!eye_l.found || !eye_r.found) {
        note = asked ? "no eye regions on the skin: wrinkles skipped" : "plain skin tone";
        return true;
    }

    // Face frame: lateral (+x, the creature's left), up (+y), forward (+z).
    const glm::vec3 lateral(1, 0, 0), up(0, 1, 0), forward(0, 0, 1);
    const glm::vec3 mid = 0.5f * (eye_l.center + eye_r.center);
    const float spread = std::max(1e-6f, 0.5f * glm::length(eye_l.center - eye_r.center));
    const float er = std::max(eye_l.radius, eye_r.radius);

    std::vector<furrow_plan> plans;
    auto line = [](const glm::vec3& a, const glm::vec3& b, int n) {
        std::vector<glm::vec3> p;
        for (int i = 0; i < n; ++i) p.push_back(a + (b - a) * (float(i) / float(n - 1)));
        return p;
    };
    for (int side = -1; side <= 1; side += 2) {
        const char* s = side > 0 ? "L" : "R";
        const region_info& eye = side > 0 ? eye_l : eye_r;
        const glm::vec3 lat = float(side) * lateral;
        // Forehead lines (brow raisers), per side so no furrow crosses the midline seam.
        for (int k = 0; k < 3; ++k) {
            const float h = er * (1.9f + 0.7f * float(k));
            plans.push_back({std::string("forehead.") + std::to_string(k) + "." + s,
                             line(mid + up * h + lat * (0.08f * spread) - forward * (0.3f * er),
                                  mid + up * h + lat * (0.9f * spread) - forward * (0.6f * er), 5),
                             {{1, side > 0 ? 0.8f : 0.8f}, {2, 0.6f}},
                             0.8f, 0.018f});
        }
        // Glabella (brow lowerer): short vertical lines between the eyes.
        plans.push_back({std::string("glabella.") + s,
                         line(mid + lat * (0.22f * spread) + up * (0.6f * er) + forward * (0.2f * er),
                              mid + lat * (0.18f * spread) + up * (1.8f * er), 4),
                         {{4, 1.0f}, {9, 0.4f}},
                         1.0f, 0.016f});
        // Crow's feet (cheek raiser, lid tightener): three short rays at the outer corner.
        for (int k = -1; k <= 1; ++k) {
            const glm::vec3 corner = eye.center + lat * (1.25f * eye.radius);
            const glm::vec3 dir = glm::normalize(lat + up * (0.45f * float(k)) - forward * 0.3f);
            plans.push_back({std::string("crows_feet.") + std::to_string(k + 1) + "." + s,
                             line(corner, corner + dir * (1.1f * eye.radius), 3),
                             {{6, 1.0f}, {7, 0.6f}, {12, 0.3f}},
                             0.9f, 0.012f});
        }
        if (nose.found) {
            // Nose wrinkles: across the top of the snout, behind the nose.
            for (int k = 0; k < 2; ++k) {
                const glm::vec3 c = nose.center + (mid - nose.center) * (0.35f + 0.12f * float(k)) + up * (0.6f * nose.radius);
                plans.push_back({std::string("nose.") + std::to_string(k) + "." + s,
                                 line(c + lat * (0.05f * spread), c + lat * (0.5f * spread) - up * (0.2f * nose.radius), 4),
                                 {{9, 1.0f}, {10, 0.5f}},
                                 0.9f, 0.014f});
            }
        }
        if (nose.found && mouth.found) {
            // Nasolabial fold: from beside the nose down to the mouth corner.
            const glm::vec3 top = nose.center + lat * (1.2f * nose.radius) - forward * (0.4f * nose.radius);
            const glm::vec3 corner = mouth.center + lat * (1.1f * mouth.radius) - forward * (0.5f * mouth.radius) +
                                     up * (0.3f * mouth.radius);
            plans.push_back({std::string("nasolabial.") + s, line(top, corner, 5),
                             {{10, 0.6f}, {11, 1.0f}, {12, 0.8f}, {13, 0.3f}},
                             1.1f, 0.022f});
        }
        if (mouth.found) {
            // Lip corner line (depressor, dimpler).
            const glm::vec3 corner = mouth.center + lat * (1.15f * mouth.radius) - forward * (0.5f * mouth.radius);
            plans.push_back({std::string("mouth_corner.") + s,
                             line(corner, corner - up * (0.9f * mouth.radius) - forward * (0.2f * mouth.radius), 3),
                             {{14, 0.7f}, {15, 1.0f}, {17, 0.5f}},
                             0.8f, 0.012f});
        }
    }

    // Map to texture space; drop furrows that jump across a seam.
    const pelt::mesh_view view = pelt::view_of(skin);
    std::vector<std::vector<glm::vec2>> uv(plans.size());
    std::vector<bool> keep(plans.size(), true);
    std::size_t dropped = 0;
    for (std::size_t f = 0; f < plans.size(); ++f) {
        uv[f].resize(plans[f].points.size());
        pelt::status s = pelt::map_points_to_uv(uv[f].data(), view, plans[f].points.data(), plans[f].points.size());
        if (!s.ok()) {
            error = std::string("mapping furrow ") + plans[f].name + " to UV: " + s.message();
            return false;
        }
        float length = 0.0f;
        for (std::size_t i = 1; i < uv[f].size(); ++i) {
            const float step = glm::length(uv[f][i] - uv[f][i - 1]);
            length += step;
            if (step > 0.12f) keep[f] = false;
        }
        if (length < 0.004f) keep[f] = false;  // collapsed onto one point
        if (!keep[f]) ++dropped;
    }

    const std::uint32_t size = static_cast<std::uint32_t>(o.texture_size);
    pelt::image_rgba8 base(ctx);
    base.width = base.height = size;
    base.pixels.assign(std::size_t(size) * size * 4, 0);
    for (std::size_t i = 0; i < std::size_t(size) * size; ++i) {
        base.pixels[4 * i + 0] = 205;
        base.pixels[4 * i + 1] = 160;
        base.pixels[4 * i + 2] = 138;
        base.pixels[4 * i + 3] = 255;
    }
    pelt::microstructure_params mp;
    mp.width = mp.height = size;
    mp.edge_size = std::max(8.0f, float(size) / 24.0f);
    mp.seed = o.seed;
    auto micro = pelt::make_microstructure(mp, nullptr, ctx);
    if (!micro) {
        error = std::string("microstructure: ") + micro.error().message();
        return false;
    }

    std::vector<pelt::runtime_furrow> furrows;
    std::vector<std::size_t> plan_of;
    for (std::size_t f = 0; f < plans.size(); ++f) {
        if (!keep[f]) continue;
        pelt::runtime_furrow rf;
        rf.points = uv[f].data();
        rf.point_count = uv[f].size();
        rf.params.band = plans[f].band;
        rf.params.depth = plans[f].depth;
        rf.params.seed = o.seed + f;
        rf.params.deviation = 0.002f;
        rf.rest = 0.0f;
        furrows.push_back(rf);
        plan_of.push_back(f);
    }
    // Action unit table: each AU with the furrows it deepens.
    std::vector<int> au_numbers;
    for (std::size_t k = 0; k < plan_of.size(); ++k)
        for (const auto& a : plans[plan_of[k]].aus)
            if (std::find(au_numbers.begin(), au_numbers.end(), a.first) == au_numbers.end()) au_numbers.push_back(a.first);
    std::sort(au_numbers.begin(), au_numbers.end());
    std::vector<std::vector<pelt::au_furrow>> au_furrows(au_numbers.size());
    for (std::size_t k = 0; k < plan_of.size(); ++k)
        for (const auto& a : plans[plan_of[k]].aus) {
            const std::size_t i = std::size_t(std::find(au_numbers.begin(), au_numbers.end(), a.first) - au_numbers.begin());
            au_furrows[i].push_back({static_cast<std::uint32_t>(k), a.second});
        }
    std::vector<pelt::action_unit_binding> bindings(au_numbers.size());
    for (std::size_t i = 0; i < au_numbers.size(); ++i) {
        bindings[i].au = au_numbers[i];
        bindings[i].furrows = au_furrows[i].data();
        bindings[i].furrow_count = au_furrows[i].size();
    }

    pelt::runtime_setup setup;
    setup.base_color = &base;
    setup.microstructure = &*micro;
    setup.furrows = furrows.data();
    setup.furrow_count = furrows.size();
    setup.action_units = bindings.data();
    setup.action_unit_count = bindings.size();
    setup.rest_mesh = view;
    setup.params.normal_map = false;
    setup.params.shading.micro_scale = 0.25f;
    auto rt = pelt::wrinkle_runtime::create(setup, ctx);
    if (!rt) {
        error = std::string("wrinkle runtime: ") + rt.error().message();
        return false;
    }
    std::string aus;
    for (const action_unit_setting& e : o.expression) {
        pelt::status s = rt->set_action_unit(e.number, e.intensity);
        if (!s.ok()) {
            error = s.message();
            return false;
        }
        char buf[32];
        std::snprintf(buf, sizeof(buf), "%sAU%d=%.2g", aus.empty() ? "" : ",", e.number, double(e.intensity));
        aus += buf;
    }
    // Years to pelt's age in [0, 1]: no age wrinkles before 20, fully aged at 90.
    const float age01 = o.age < 0.0f ? 0.0f : std::min(1.0f, std::max(0.0f, (o.age - 20.0f) / 70.0f));
    pelt::status s = rt->set_age(age01);
    if (!s.ok()) {
        error = s.message();
        return false;
    }
    // Hold the expression for a second so the plastic model sees it.
    s = rt->update(1.0f);
    if (!s.ok()) {
        error = s.message();
        return false;
    }
    out = rt->color();
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%zu furrows%s, %s, age %s", furrows.size(),
                  dropped ? (", " + std::to_string(dropped) + " dropped at UV seams").c_str() : "",
                  aus.empty() ? "neutral" : aus.c_str(), o.age < 0.0f ? "not set" : std::to_string(int(o.age)).c_str());
    note = buf;
    return true;
}

}  // namespace creature
