// towel_real: the warm towel on anatomy read from files.
//
//   towel_real recipe.json mesh_dir out.off
//
// The JSON recipe names the anatomy parts (OFF meshes under mesh_dir), the
// starting skin (an ellipsoid around the anatomy: subdivisions, margin) and
// the warm-towel options (threshold, step, smoothing, gap_radius,
// max_iterations, region_thresholds). Writes the fitted skin as OFF and
// prints the report. Exit code 0 when the fit keeps its guarantees, 1 on bad
// input or a failed fit.
#include "pelt/skin/initial_skin.hpp"
#include "pelt/skin/warm_towel.hpp"
#include "support/off_reader.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using json = nlohmann::json;

// Strict getters: the program runs without exceptions, so every access is checked first.
bool number(const json& j, const char* key, float& out) {
    if (!j.contains(key)) return true;  // optional
    if (!j[key].is_number()) {
        std::fprintf(stderr, "towel_real: \"%s\" must be a number\n", key);
        return false;
    }
    out = j[key].get<float>();
    return true;
}
bool integer(const json& j, const char* key, int& out) {
    if (!j.contains(key)) return true;
    if (!j[key].is_number_integer()) {
        std::fprintf(stderr, "towel_real: \"%s\" must be an integer\n", key);
        return false;
    }
    out = j[key].get<int>();
    return true;
}
bool text(const json& j, const char* key, std::string& out, bool required) {
    if (!j.contains(key)) {
        if (required) std::fprintf(stderr, "towel_real: a part needs \"%s\"\n", key);
        return !required;
    }
    if (!j[key].is_string()) {
        std::fprintf(stderr, "towel_real: \"%s\" must be a string\n", key);
        return false;
    }
    out = j[key].get<std::string>();
    return true;
}

bool write_off(const std::string& path, const pelt::mesh& m) {
    std::ofstream f(path);
    if (!f) return false;
    f << "OFF\n" << m.vertex_count() << ' ' << m.triangle_count() << " 0\n";
    for (const glm::vec3& p : m.positions) f << p.x << ' ' << p.y << ' ' << p.z << '\n';
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        f << "3 " << m.indices[3 * t] << ' ' << m.indices[3 * t + 1] << ' ' << m.indices[3 * t + 2] << '\n';
    return bool(f);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 4) {
        std::fprintf(stderr, "usage: towel_real recipe.json mesh_dir out.off\n");
        return 1;
    }
    std::ifstream rf(argv[1]);
    if (!rf) {
        std::fprintf(stderr, "towel_real: cannot open %s\n", argv[1]);
        return 1;
    }
    std::stringstream buf;
    buf << rf.rdbuf();
    const json recipe = json::parse(buf.str(), nullptr, false);
    if (recipe.is_discarded() || !recipe.is_object() || !recipe.contains("parts") || !recipe["parts"].is_array()) {
        std::fprintf(stderr, "towel_real: %s is not a JSON object with a \"parts\" array\n", argv[1]);
        return 1;
    }
    pelt::anatomy a;
    std::vector<glm::vec3> points;
    for (const json& jp : recipe["parts"]) {
        if (!jp.is_object()) {
            std::fprintf(stderr, "towel_real: every part must be an object\n");
            return 1;
        }
        pelt::anatomy_part p;
        std::string kind = "bone", off;
        if (!text(jp, "name", p.name, true) || !text(jp, "region", p.region, true) || !text(jp, "kind", kind, false) ||
            !text(jp, "off", off, true))
            return 1;
        if (kind == "bone") p.kind = pelt::part_kind::bone;
        else if (kind == "muscle") p.kind = pelt::part_kind::muscle;
        else if (kind == "organ") p.kind = pelt::part_kind::organ;
        else {
            std::fprintf(stderr, "towel_real: part %s has kind \"%s\" (bone, muscle or organ)\n", p.name.c_str(), kind.c_str());
            return 1;
        }
        const std::string path = std::string(argv[2]) + "/" + off;
        if (!pelt_test::read_off(p.mesh, path) || p.mesh.indices.empty()) {
            std::fprintf(stderr, "towel_real: cannot read the OFF mesh %s\n", path.c_str());
            return 1;
        }
        points.insert(points.end(), p.mesh.positions.begin(), p.mesh.positions.end());
        a.parts.push_back(std::move(p));
    }
    pelt::bounds_skin_options so;
    pelt::warm_towel_options o;
    std::vector<float> region_thresholds;
    if (recipe.contains("start")) {
        const json& s = recipe["start"];
        if (!s.is_object() || !integer(s, "subdivisions", so.subdivisions) || !number(s, "margin", so.margin)) return 1;
    }
    if (recipe.contains("towel")) {
        const json& t = recipe["towel"];
        if (!t.is_object() || !number(t, "threshold", o.threshold) || !number(t, "step", o.step) ||
            !number(t, "smoothing", o.smoothing) || !number(t, "gap_radius", o.gap_radius) ||
            !integer(t, "max_iterations", o.max_iterations))
            return 1;
    }
    auto bvh = pelt::build_anatomy_bvh(a);
    if (!bvh) {
        std::fprintf(stderr, "towel_real: %s\n", bvh.error().message());
        return 1;
    }
    auto pv = *pelt::vec3_view::make(points.data(), points.size());
    auto start = pelt::initial_skin_from_bounds(pv, so);
    if (!start) {
        std::fprintf(stderr, "towel_real: %s\n", start.error().message());
        return 1;
    }
    pelt::mesh skin = std::move(*start);
    auto rep = pelt::warm_towel_fit(skin, *bvh, pv, o);
    if (!rep) {
        std::fprintf(stderr, "towel_real: %s\n", rep.error().message());
        return 1;
    }
    std::printf("%zu skin triangles: inflate %d, deflate %d; distance max %.4g mean %.4g p95 %.4g; unreachable %zu "
                "(gap %zu, coarse %zu, self %zu, cap %zu); penetrations %zu, self-intersections %zu, uncontained %zu; "
                "min angle %.1f deg; %.3f s\n",
                skin.triangle_count(), rep->inflate_iterations, rep->deflate_iterations, double(rep->max_distance),
                double(rep->mean_distance), double(rep->p95_distance), rep->unreachable_vertices, rep->spans_gap,
                rep->too_coarse, rep->blocked_by_self_intersection, rep->iteration_cap, rep->penetrations,
                rep->self_intersections, rep->uncontained_points, double(rep->min_angle_deg), rep->seconds);
    if (!write_off(argv[3], skin)) {
        std::fprintf(stderr, "towel_real: cannot write %s\n", argv[3]);
        return 1;
    }
    return rep->ok() ? 0 : 1;
}
