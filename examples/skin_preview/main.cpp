// skin_preview: grow the bottom-up skin of pelt's built-in dog head and
// write PNG previews: the anatomy, the half skin (seen across the mirror
// plane, i.e. the projected triangulation, and in 3D), and the whole
// subdivided skin from the side, the front and three-quarters.
//
//   skin_preview [out_dir] [--levels N] [--seed S] [--snout F] [--ears F] [--eyes F] [--size F]
#include "common/raster.hpp"

#include "pelt/anatomy/builtin_creature.hpp"
#include "pelt/skin/bottom_up.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <sys/stat.h>

namespace {

pelt::mesh anatomy_mesh(const pelt::anatomy& a, bool bones_only) {
    pelt::mesh m;
    for (const pelt::anatomy_part& p : a.parts) {
        if (bones_only && p.kind != pelt::part_kind::bone) continue;
        const std::uint32_t base = std::uint32_t(m.positions.size());
        m.positions.insert(m.positions.end(), p.mesh.positions.begin(), p.mesh.positions.end());
        for (std::uint32_t i : p.mesh.indices) m.indices.push_back(base + i);
        for (const pelt::sphere& s : p.spheres) raster::append_sphere(m, s.center, s.radius);
        for (const pelt::capsule& c : p.capsules) raster::append_capsule(m, c.a, c.b, c.radius);
    }
    return m;
}

}  // namespace

int main(int argc, char** argv) {
    std::string out = ".";
    pelt::creature_params cp;
    pelt::skin_options so;
    for (int i = 1; i < argc; ++i) {
        auto num = [&](float& v) {
            if (i + 1 < argc) v = float(std::atof(argv[++i]));
        };
        if (!std::strcmp(argv[i], "--levels") && i + 1 < argc) so.subdivision_levels = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) cp.seed = std::strtoull(argv[++i], nullptr, 10);
        else if (!std::strcmp(argv[i], "--snout")) num(cp.snout_length);
        else if (!std::strcmp(argv[i], "--ears")) num(cp.ear_size);
        else if (!std::strcmp(argv[i], "--eyes")) num(cp.eye_spacing);
        else if (!std::strcmp(argv[i], "--size")) num(cp.size);
        else out = argv[i];
    }
    mkdir(out.c_str(), 0755);
    auto a = pelt::make_builtin_creature(cp);
    if (!a) {
        std::fprintf(stderr, "skin_preview: %s\n", a.error().message());
        return 1;
    }
    const pelt::skin_recipe recipe = pelt::builtin_creature_recipe(cp);
    {
        // The feature points over the anatomy, seen across the mirror plane.
        pelt::feature_set fs;
        if (pelt::generate_feature_points(fs, *a, recipe).ok()) {
            if (std::getenv("SKIN_PREVIEW_DUMP"))
                for (std::size_t i = 0; i < fs.points.size(); ++i)
                    std::printf("point %zu %s x %.4f y %.4f z %.4f\n", i, recipe.generators[fs.points[i].generator].name.c_str(),
                                double(fs.points[i].position.x), double(fs.points[i].position.y), double(fs.points[i].position.z));
            pelt::mesh pts;
            pelt::mesh anat = anatomy_mesh(*a, true);
            const float rad = 0.0015f * cp.size;
            for (const pelt::feature_point& p : fs.points) {
                if (!(p.flags & pelt::feature_projected)) continue;
                const std::uint32_t base = std::uint32_t(pts.positions.size());
                raster::append_sphere(pts, p.position + glm::vec3(0.1f * cp.size, 0, 0), rad, 4, 6);
                pts.regions.resize(pts.positions.size(), pelt::region_id(p.region + 100 * ((p.flags & pelt::feature_midline) != 0)));
                (void)base;
            }
            raster::view sv;
            sv.yaw_deg = -90.0f;
            sv.pitch_deg = 0.0f;
            raster::canvas c(1200, 800);
            const pelt::aabb b = pelt::bounds(anat);
            c.frame(b.min - glm::vec3(0.02f), b.max + glm::vec3(0.02f), sv);
            raster::style st;
            st.opacity = 0.3f;
            c.draw(anat, st);
            raster::style ps;
            ps.region_colors = true;
            c.draw(pts, ps);
            c.write_png((out + "/feature_points.png").c_str());
        }
    }
    auto skin = pelt::build_skin(*a, recipe, so);
    if (!skin) {
        std::fprintf(stderr, "skin_preview: %s\n", skin.error().message());
        return 1;
    }
    const pelt::skin_report& r = skin->report;
    std::printf("feature points %zu (projected %zu, unused %zu, duplicates %zu)\n", r.feature_points, r.projected_points,
                r.unused_points, r.duplicate_points);
    for (std::size_t i = 0; i < r.points_per_region.size(); ++i)
        std::printf("  region %-12s %zu points\n", skin->features.region_names[i].c_str(), r.points_per_region[i]);
    std::printf("delaunay triangles %zu, removed as holes %zu\n", r.delaunay_triangles, r.removed_as_hole);
    for (std::size_t i = 0; i < r.removed_per_rule.size(); ++i)
        std::printf("  rule '%s' removed %zu triangles\n", recipe.rules[i].name.c_str(), r.removed_per_rule[i]);
    std::printf("half %zu vertices %zu triangles (%zu midline); coarse %zu / %zu; final %zu / %zu\n", r.half_vertices,
                r.half_triangles, r.midline_vertices, r.coarse_vertices, r.coarse_triangles, r.vertices, r.triangles);
    std::printf("boundary loops %zu, euler %td, genus %d, manifold %d, oriented %d\n", r.boundary_loops,
                r.euler_characteristic, r.genus, int(r.manifold), int(r.oriented));
    std::printf("times: points %.3f ms, triangulate %.3f ms, stitch %.3f ms, subdivide %.3f ms, uv %.3f ms, total %.3f ms\n",
                1e3 * r.seconds_points, 1e3 * r.seconds_triangulate, 1e3 * r.seconds_stitch, 1e3 * r.seconds_subdivide,
                1e3 * r.seconds_uv, 1e3 * r.seconds_total);

    const pelt::mesh anat = anatomy_mesh(*a, false);
    const pelt::aabb box = pelt::bounds(skin->mesh);
    bool ok = true;
    raster::view side;
    side.yaw_deg = -90.0f;
    side.pitch_deg = 0.0f;
    raster::style wire;
    wire.wireframe = true;
    wire.region_colors = true;
    {
        raster::canvas c(900, 600);
        c.frame(box.min, box.max, side);
        c.draw(anat, raster::style{});
        ok &= c.write_png((out + "/anatomy_side.png").c_str());
    }
    {
        raster::canvas c(900, 600);
        c.frame(box.min, box.max, side);
        c.draw(skin->half, wire);
        ok &= c.write_png((out + "/skin_half_projection.png").c_str());
    }
    {
        raster::view v;
        v.yaw_deg = -35.0f;
        v.pitch_deg = 20.0f;
        raster::canvas c(900, 600);
        c.frame(box.min, box.max, v);
        c.draw(skin->half, wire);
        ok &= c.write_png((out + "/skin_half.png").c_str());
    }
    {
        raster::canvas c(1800, 600);
        raster::view v[3];
        v[0] = side;
        v[1].yaw_deg = 0.0f;
        v[1].pitch_deg = 10.0f;
        v[2].yaw_deg = -35.0f;
        v[2].pitch_deg = 20.0f;
        for (int k = 0; k < 3; ++k) {
            c.frame(box.min, box.max, v[k], 600 * k, 600);
            c.draw(skin->mesh, raster::style{});
        }
        ok &= c.write_png((out + "/skin_whole.png").c_str());
    }
    {
        raster::canvas c(1800, 600);
        raster::view v[3];
        v[0] = side;
        v[1].yaw_deg = 0.0f;
        v[2].yaw_deg = -35.0f;
        v[2].pitch_deg = 20.0f;
        for (int k = 0; k < 3; ++k) {
            c.frame(box.min, box.max, v[k], 600 * k, 600);
            c.draw(skin->coarse, wire);
        }
        ok &= c.write_png((out + "/skin_coarse.png").c_str());
    }
    if (!ok) {
        std::fprintf(stderr, "skin_preview: could not write the PNGs into '%s'\n", out.c_str());
        return 1;
    }
    std::printf("wrote %s/{anatomy_side,skin_half_projection,skin_half,skin_whole,skin_coarse}.png\n", out.c_str());
    return 0;
}
