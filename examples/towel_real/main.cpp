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
#include "pelt/io/recipe_json.hpp"
#include "pelt/io/off_obj.hpp"
#include "pelt/skin/initial_skin.hpp"
#include "pelt/skin/warm_towel.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

// The strict JSON reader skin recipes go through (nlohmann-json's SAX
// parser): no exceptions, errors with line and column.
using pelt::detail::json_document;
using pelt::detail::json_node;
using pelt::detail::json_type;
constexpr std::uint32_t json_end = 0xFFFFFFFFu;

/// The member `key` of object `obj`, or nullptr.
const json_node* member(const json_document& doc, const json_node& obj, const char* key) {
    for (std::uint32_t c = obj.first; c != json_end; c = doc.node(c).next)
        if (doc.key_is(doc.node(c), key)) return &doc.node(c);
    return nullptr;
}

// Strict getters: absent fields keep their defaults, present ones must have the right type.
bool number(const json_document& doc, const json_node& obj, const char* key, float& out) {
    const json_node* n = member(doc, obj, key);
    if (!n) return true;  // optional
    if (n->type != json_type::number || std::fabs(n->number) > 3.0e38) {
        std::fprintf(stderr, "towel_real: \"%s\" must be a number\n", key);
        return false;
    }
    out = float(n->number);
    return true;
}
bool integer(const json_document& doc, const json_node& obj, const char* key, int& out) {
    const json_node* n = member(doc, obj, key);
    if (!n) return true;
    if (n->type != json_type::number || n->number != std::floor(n->number) || std::fabs(n->number) > 2147483647.0) {
        std::fprintf(stderr, "towel_real: \"%s\" must be an integer\n", key);
        return false;
    }
    out = int(n->number);
    return true;
}
bool text(const json_document& doc, const json_node& obj, const char* key, std::string& out, bool required) {
    const json_node* n = member(doc, obj, key);
    if (!n) {
        if (required) std::fprintf(stderr, "towel_real: a part needs \"%s\"\n", key);
        return !required;
    }
    if (n->type != json_type::string) {
        std::fprintf(stderr, "towel_real: \"%s\" must be a string\n", key);
        return false;
    }
    out = doc.string_of(*n);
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
    const std::string recipe_text = buf.str();
    json_document doc(pelt::default_context());
    const pelt::status parsed = doc.parse(recipe_text.data(), recipe_text.size());
    if (!parsed.ok()) {
        std::fprintf(stderr, "towel_real: %s: %s\n", argv[1], parsed.message());
        return 1;
    }
    const json_node& recipe = doc.node(doc.root());
    const json_node* parts = recipe.type == json_type::object ? member(doc, recipe, "parts") : nullptr;
    if (!parts || parts->type != json_type::array) {
        std::fprintf(stderr, "towel_real: %s is not a JSON object with a \"parts\" array\n", argv[1]);
        return 1;
    }
    pelt::anatomy a;
    std::vector<glm::vec3> points;
    for (std::uint32_t c = parts->first; c != json_end; c = doc.node(c).next) {
        const json_node& jp = doc.node(c);
        if (jp.type != json_type::object) {
            std::fprintf(stderr, "towel_real: every part must be an object\n");
            return 1;
        }
        pelt::anatomy_part p;
        std::string kind = "bone", off, name, region;
        if (!text(doc, jp, "name", name, true) || !text(doc, jp, "region", region, true) ||
            !text(doc, jp, "kind", kind, false) || !text(doc, jp, "off", off, true))
            return 1;
        p.name = name;
        p.region = region;
        if (kind == "bone") p.kind = pelt::part_kind::bone;
        else if (kind == "muscle") p.kind = pelt::part_kind::muscle;
        else if (kind == "organ") p.kind = pelt::part_kind::organ;
        else {
            std::fprintf(stderr, "towel_real: part %s has kind \"%s\" (bone, muscle or organ)\n", p.name.c_str(), kind.c_str());
            return 1;
        }
        const std::string path = std::string(argv[2]) + "/" + off;
        auto mesh = pelt::read_off(path.c_str());
        if (!mesh) {
            std::fprintf(stderr, "towel_real: cannot read the OFF mesh: %s\n", mesh.error().message());
            return 1;
        }
        p.mesh = std::move(*mesh);
        points.insert(points.end(), p.mesh.positions.begin(), p.mesh.positions.end());
        a.parts.push_back(std::move(p));
    }
    pelt::bounds_skin_options so;
    pelt::warm_towel_options o;
    std::vector<float> region_thresholds;
    if (const json_node* s = member(doc, recipe, "start")) {
        if (s->type != json_type::object || !integer(doc, *s, "subdivisions", so.subdivisions) ||
            !number(doc, *s, "margin", so.margin))
            return 1;
    }
    if (const json_node* t = member(doc, recipe, "towel")) {
        if (t->type != json_type::object || !number(doc, *t, "threshold", o.threshold) || !number(doc, *t, "step", o.step) ||
            !number(doc, *t, "smoothing", o.smoothing) || !number(doc, *t, "gap_radius", o.gap_radius) ||
            !integer(doc, *t, "max_iterations", o.max_iterations))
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
