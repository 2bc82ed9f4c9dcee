// towel_preview: the warm towel at work, as PNG previews - the starting skin
// (before inflation), the inflated skin and the fitted skin, each drawn whole
// and cut in half so the anatomy inside shows; for the built-in creature also
// its left eye up close, whole and cut open through the eye (towel_eye.png).
//
//   towel_preview [out_dir] [anatomy.off | analytic | bounds | remeshed | plain]
//
// Without a second argument it fits pelt's built-in creature (the dog head)
// from its own bottom-up skin as pelt-creature does (the fit remeshed and
// fitted again, skin/towel_remesh.hpp); "plain" draws the warm-towel fit
// alone ("remeshed" is the default spelled out); "bounds" starts the creature from a shrunken
// ellipsoid instead; "analytic" uses a small analytic anatomy; an OFF file a
// bone mesh. Exit code 0 on success, 1 on bad input or a fit that is not ok.
#include "pelt/anatomy/builtin_creature.hpp"
#include "pelt/io/off_obj.hpp"
#include "pelt/skin/bottom_up.hpp"
#include "pelt/skin/initial_skin.hpp"
#include "pelt/skin/towel_remesh.hpp"
#include "pelt/skin/warm_towel.hpp"

#include "common/png.hpp"
#include "common/raster.hpp"

#include <cstdio>
#include <string>
#include <vector>

namespace {

struct scene {
    pelt::anatomy anatomy;
    std::vector<pelt::mesh> shown;  // anatomy as meshes, for drawing
    float threshold = 0.004f, step = 0.002f;
};

pelt::mesh sphere_mesh(const pelt::sphere& s) {
    pelt::mesh m = *pelt::make_icosphere(3);
    for (glm::vec3& p : m.positions) p = s.center + s.radius * p;
    return m;
}

pelt::mesh capsule_mesh(const pelt::capsule& c) {
    // a stretched sphere is enough to show where the capsule is
    pelt::mesh m = *pelt::make_icosphere(3);
    const glm::vec3 axis = c.b - c.a, mid = 0.5f * (c.a + c.b);
    const float half = 0.5f * glm::length(axis);
    const glm::vec3 t = half > 0 ? axis / (2.0f * half) : glm::vec3(1, 0, 0);
    for (glm::vec3& p : m.positions) {
        const float along = glm::dot(p, t);
        const glm::vec3 radial = p - along * t;
        p = mid + c.radius * radial + (along * (half + c.radius)) * t;
    }
    return m;
}

bool analytic_scene(scene& sc) {
    auto add = [&](const char* name, pelt::part_kind kind, const char* region) -> pelt::anatomy_part& {
        pelt::anatomy_part p;
        p.name = name;
        p.kind = kind;
        p.region = region;
        sc.anatomy.parts.push_back(std::move(p));
        return sc.anatomy.parts.back();
    };
    add("bone.skull", pelt::part_kind::bone, "skull").spheres.push_back({{0, 0.02f, -0.02f}, 0.05f});
    add("bone.jaw", pelt::part_kind::bone, "jaw").capsules.push_back({{0, -0.015f, -0.03f}, {0, -0.02f, 0.07f}, 0.018f});
    add("bone.snout", pelt::part_kind::bone, "nose").capsules.push_back({{0, 0.015f, 0.0f}, {0, 0.005f, 0.08f}, 0.02f});
    add("organ.eye.L", pelt::part_kind::organ, "eye.L").spheres.push_back({{0.03f, 0.035f, 0.03f}, 0.012f});
    add("organ.eye.R", pelt::part_kind::organ, "eye.R").spheres.push_back({{-0.03f, 0.035f, 0.03f}, 0.012f});
    for (const pelt::anatomy_part& p : sc.anatomy.parts) {
        for (const pelt::sphere& s : p.spheres) sc.shown.push_back(sphere_mesh(s));
        for (const pelt::capsule& c : p.capsules) sc.shown.push_back(capsule_mesh(c));
    }
    return true;
}

bool creature_scene(scene& sc) {
    auto a = pelt::make_builtin_creature(pelt::creature_params{});
    if (!a) {
        std::fprintf(stderr, "towel_preview: %s\n", a.error().message());
        return false;
    }
    sc.anatomy = std::move(*a);
    for (const pelt::anatomy_part& p : sc.anatomy.parts) {
        if (p.kind == pelt::part_kind::marker) continue;
        if (!p.mesh.indices.empty()) sc.shown.push_back(p.mesh);
        for (const pelt::sphere& s : p.spheres) sc.shown.push_back(sphere_mesh(s));
        for (const pelt::capsule& c : p.capsules) sc.shown.push_back(capsule_mesh(c));
    }
    return true;
}

bool off_scene(scene& sc, const std::string& path) {
    pelt::anatomy_part p;
    p.name = "bone.mesh";
    p.region = "skull";
    auto mesh = pelt::read_off(path.c_str());
    if (!mesh) {
        std::fprintf(stderr, "towel_preview: %s\n", mesh.error().message());
        return false;
    }
    p.mesh = std::move(*mesh);
    const pelt::aabb box = pelt::bounds(p.mesh);
    const float size = glm::length(box.extent());
    sc.threshold = 0.01f * size;
    sc.step = 0.005f * size;
    sc.shown.push_back(p.mesh);
    sc.anatomy.parts.push_back(std::move(p));
    return true;
}

bool render(const std::string& path, const scene& sc, const pelt::mesh& skin, const pelt::aabb& box) {
    raster::canvas both(960, 480);
    raster::camera cam;
    const glm::vec3 c = box.center();
    const float r = 0.5f * glm::length(box.extent());
    cam.target = c;
    cam.eye = c + glm::normalize(glm::vec3(1.0f, 0.5f, 1.2f)) * (3.2f * r);
    raster::style bone, skin_style;
    bone.color = glm::vec3(0.93f, 0.88f, 0.74f);
    skin_style.color = glm::vec3(0.85f, 0.55f, 0.45f);
    // left: the skin as a whole; right: cut at the centre plane so the anatomy shows
    both.look(cam, 0, 480);
    both.draw(skin, skin_style);
    both.look(cam, 480, 480);
    for (const pelt::mesh& m : sc.shown) both.draw(m, bone);
    raster::style cut = skin_style;
    cut.cut = true;
    cut.cut_normal = glm::normalize(cam.eye - c);
    cut.cut_offset = glm::dot(cut.cut_normal, c);
    both.draw(skin, cut);
    return both.write_png(path.c_str());
}

// The left eye up close: the skin whole, seen from the front and the side
// (left), and cut open by the plane x = eye centre seen from outside that
// plane, anatomy cut by the same plane (right), so the eyelid rim, the
// eyeball and whatever shows through the opening are visible.
bool render_eye(const std::string& path, const scene& sc, const pelt::mesh& skin, const glm::vec3& eye, float radius) {
    raster::canvas both(960, 480);
    raster::camera front, side;
    front.target = side.target = eye;
    front.eye = eye + glm::normalize(glm::vec3(0.6f, 0.15f, 1.0f)) * (15.0f * radius);
    side.eye = eye + glm::vec3(15.0f * radius, 0.0f, 0.0f);
    raster::style bone, skin_style;
    bone.color = glm::vec3(0.93f, 0.88f, 0.74f);
    skin_style.color = glm::vec3(0.85f, 0.55f, 0.45f);
    both.look(front, 0, 480);
    for (const pelt::mesh& m : sc.shown) both.draw(m, bone);
    both.draw(skin, skin_style);
    // everything with x > eye.x (between the plane and the camera) is left out
    both.look(side, 480, 480);
    for (raster::style* st : {&bone, &skin_style}) {
        st->cut = true;
        st->cut_normal = glm::vec3(1.0f, 0.0f, 0.0f);
        st->cut_offset = eye.x;
    }
    for (const pelt::mesh& m : sc.shown) both.draw(m, bone);
    both.draw(skin, skin_style);
    return both.write_png(path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
    const std::string out = argc > 1 ? argv[1] : ".";
    scene sc;
    const std::string mode = argc > 2 ? argv[2] : "remeshed";
    const bool creature_mode = mode == "remeshed" || mode == "plain";
    if (creature_mode) {
        if (!creature_scene(sc)) return 1;
    } else if (argc > 2 && std::string(argv[2]) == "analytic") {
        analytic_scene(sc);
    } else if (argc > 2 && std::string(argv[2]) == "bounds") {
        if (!creature_scene(sc)) return 1;
    } else if (argc > 2) {
        if (!off_scene(sc, argv[2])) {
            std::fprintf(stderr, "towel_preview: cannot read an OFF mesh from %s\n", argv[2]);
            return 1;
        }
    } else if (!creature_scene(sc)) {
        return 1;
    }
    const bool bottom_up = creature_mode;
    auto bvh = pelt::build_anatomy_bvh(sc.anatomy);
    if (!bvh) {
        std::fprintf(stderr, "towel_preview: %s\n", bvh.error().message());
        return 1;
    }
    pelt::vector<glm::vec3> pts;
    pelt::anatomy_sampling_options so;
    so.spacing = sc.threshold;
    if (!pelt::sample_anatomy(pts, sc.anatomy, so).ok()) return 1;
    auto pv = *pelt::vec3_view::make(pts.data(), pts.size());
    pelt::mesh before;
    if (bottom_up) {
        // the creature's own skin: feature points, Delaunay, lift, mirror, Loop
        const pelt::creature_params cp;
        auto built = pelt::build_skin(sc.anatomy, pelt::builtin_creature_recipe(cp), pelt::skin_options{});
        if (!built) {
            std::fprintf(stderr, "towel_preview: %s\n", built.error().message());
            return 1;
        }
        before = std::move(built->mesh);
    } else {
        // Start too small (partly inside the anatomy) so that the towel must inflate first.
        auto start = pelt::initial_skin_from_bounds(pv, {4, 0.0f, true});
        if (!start) {
            std::fprintf(stderr, "towel_preview: %s\n", start.error().message());
            return 1;
        }
        before = std::move(*start);
        const pelt::aabb box = pelt::bounds(pv);
        for (glm::vec3& p : before.positions) p = box.center() + 0.45f * (p - box.center());
    }
    pelt::warm_towel_options o;
    o.threshold = sc.threshold;
    o.step = sc.step;
    o.mirror = &sc.anatomy.plane;  // symmetric anatomy: a symmetric fit
    o.keep_defective_fit = true;    // draw a fit that broke a guarantee too (the exit code says so)
    pelt::mesh inflated = before;
    o.inflate_only = true;
    auto ri = pelt::warm_towel_fit(inflated, *bvh, pv, o);
    pelt::mesh fitted = before;
    o.inflate_only = false;
    using result_type = pelt::result<pelt::warm_towel_report>;
    result_type rf = pelt::warm_towel_fit(fitted, *bvh, pv, o);
    if (rf && mode == "remeshed") {
        fitted = before;
        auto rr = pelt::warm_towel_fit_remeshed(fitted, *bvh, pv, o);
        if (!rr) {
            rf = rr.error();
        } else {
            std::printf("remeshed: %d rounds, %zu -> %zu triangles, min angle %.2f -> %.2f deg, max %.4g -> %.4g, "
                        "p95 %.4g -> %.4g\n",
                        rr->rounds, rr->first_triangles, fitted.triangle_count(), double(rr->first_min_angle_deg),
                        double(rr->towel.min_angle_deg), double(rr->first_max_distance), double(rr->towel.max_distance),
                        double(rr->first_p95_distance), double(rr->towel.p95_distance));
            rf = std::move(rr->towel);
        }
    }
    if (!ri || !rf) {
        std::fprintf(stderr, "towel_preview: %s\n", (!ri ? ri.error() : rf.error()).message());
        return 1;
    }
    std::printf("inflated: %d steps, offset %.4g; fitted: %d deflation steps, max %.4g mean %.4g p95 %.4g, "
                "unreachable %zu, penetrations %zu, self-intersections %zu, %.3f s\n",
                ri->inflate_iterations, double(ri->inflate_offset), rf->deflate_iterations, double(rf->max_distance),
                double(rf->mean_distance), double(rf->p95_distance), rf->unreachable_vertices, rf->penetrations,
                rf->self_intersections, rf->seconds);
    pelt::aabb view_box = pelt::bounds(inflated);
    const bool ok = render(out + "/towel_before.png", sc, before, view_box) &&
                    render(out + "/towel_inflated.png", sc, inflated, view_box) &&
                    render(out + "/towel_fitted.png", sc, fitted, view_box);
    if (!ok) {
        std::fprintf(stderr, "towel_preview: cannot write PNGs into %s\n", out.c_str());
        return 1;
    }
    std::printf("wrote %s/towel_before.png, towel_inflated.png, towel_fitted.png\n", out.c_str());
    for (const pelt::anatomy_part& p : sc.anatomy.parts)
        if (bottom_up && p.name == "organ.eye.L" && !p.spheres.empty()) {
            if (!render_eye(out + "/towel_eye.png", sc, fitted, p.spheres[0].center, p.spheres[0].radius)) return 1;
            std::printf("wrote %s/towel_eye.png\n", out.c_str());
        }
    return rf->ok() ? 0 : 1;
}
