// Grows the built-in creature with pelt::grow_creature and its default
// options and compares the skin hash with the one pelt-creature reported
// (summary.skin.hash of `pelt-creature --json`, run with no options).
//
// With the .glb it wrote as a second argument, it also reads the file back
// with pelt's reader (Draco decoded) and checks the morph targets against
// the library: the decoded skin is the creature's skin vertex for vertex, the
// skin's targets are creature::action_unit_displacement for their action
// units (deltas under the writer's epsilon left out), the decoded normals
// plus their deltas are the deformed skin's normals, the lips, shells, fins,
// mouth interior, teeth and tongue follow the skin, every mesh with targets
// has the same names, each target moves the skin mostly (>= 80% of its
// displacement magnitude) in the regions its muscles are bound to, AU12 moves
// the mouth corners most, and the expression animations go rest -> expression ->
// rest. Then, for each named expression, the error of the linear combination
// of the targets against the tissue model run with the combination (printed;
// the README quotes it).
#include <pelt/creature.hpp>

#if defined(PELT_CREATURE_CHECK_GLTF)
#include <pelt/io/gltf.hpp>
#endif

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

#if defined(PELT_CREATURE_CHECK_GLTF)
int failures = 0;
void check(bool ok, const std::string& what) {
    std::printf("%s %s\n", ok ? "ok  " : "FAIL", what.c_str());
    if (!ok) ++failures;
}
std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
    char buf[256];
    std::snprintf(buf, sizeof(buf), f, a, b, c);
    return buf;
}

const pelt::scene_mesh* find_mesh(const pelt::scene& s, const char* name) {
    for (const pelt::scene_mesh& m : s.meshes)
        if (m.name == name) return &m;
    return nullptr;
}

// The writer leaves out deltas shorter than pelt-creature's epsilon (morph.hpp).
constexpr float position_epsilon = 2e-5f;

// Largest difference between a written target and the expected deltas, where
// written deltas are the expected ones or zero when shorter than the epsilon.
float target_error(const pelt::vector<glm::vec3>& got, const std::vector<glm::vec3>& want) {
    float worst = 0.0f;
    for (std::size_t i = 0; i < want.size(); ++i) {
        const float e = got[i] == glm::vec3(0.0f) && glm::length(want[i]) < position_epsilon * 1.001f
                            ? 0.0f
                            : glm::length(got[i] - want[i]);
        worst = std::max(worst, e);
    }
    return worst;
}

// The welded skin vertices action unit `au` drives at full intensity: the
// vertices its muscles are bound to and its pseudo-muscles move (their anchor
// targets leave rest). The tissue is left with every unit released.
std::vector<std::uint8_t> driven_by(pelt::creature& c, int au) {
    const std::size_t welded = c.welded_skin().vertex_count();
    std::vector<std::uint8_t> out(welded, 0);
    if (!c.tissue.set_action_unit(au, 1.0f).ok()) return out;
    c.tissue.apply_muscles();
    const pelt::vector<glm::vec3>& target = c.tissue.membrane().targets();
    const pelt::vector<glm::vec3>& rest = c.tissue.membrane().rest_positions();
    for (std::size_t v = 0; v < welded; ++v) out[v] = target[v] != rest[v];
    (void)c.tissue.set_action_unit(au, 0.0f);
    c.tissue.apply_muscles();
    return out;
}

// The share of a target's displacement magnitude (sum of |delta| over the
// welded skin vertices) on the vertices marked in `in`.
double share_of(const pelt::vector<glm::vec3>& delta, const std::vector<std::uint8_t>& in) {
    double inside = 0.0, all = 0.0;
    for (std::size_t v = 0; v < in.size(); ++v) {
        const double l = double(glm::length(delta[v]));
        all += l;
        if (in[v]) inside += l;
    }
    return all > 0.0 ? inside / all : 0.0;
}

int check_file(pelt::creature& c, const char* path) {
    auto sc = pelt::read_gltf(path);
    if (!sc) {
        std::fprintf(stderr, "%s: %s\n", path, sc.error().message());
        return 1;
    }
    const pelt::scene_mesh* skin = find_mesh(*sc, "skin");
    check(skin != nullptr, "the file has a skin");
    if (!skin) return 1;
    // Draco's decoded order is the creature's vertex order (the targets index it).
    float order = 0.0f;
    check(skin->mesh.vertex_count() == c.skin.vertex_count(), "decoded skin vertex count = the creature's");
    if (skin->mesh.vertex_count() != c.skin.vertex_count()) return 1;
    for (std::size_t v = 0; v < c.skin.vertex_count(); ++v)
        order = std::max(order, glm::length(skin->mesh.positions[v] - c.skin.positions[v]));
    check(order < 1e-4f, fmt("decoded skin vertices are the creature's, in order (max %.3f mm)", order * 1e3));

    // Names: one target per action unit that moves the face, in FACS order.
    std::vector<int> aus;
    std::size_t known = 0;
    const pelt::action_unit_info* info = pelt::facs_action_units(&known);
    for (std::size_t k = 0; k < known; ++k)
        if (c.supports_action_unit(info[k].number)) aus.push_back(info[k].number);
    check(skin->targets.size() == aus.size(), fmt("%.0f targets on the skin, one per supported action unit (%.0f)",
                                                  double(skin->targets.size()), double(aus.size())));
    if (skin->targets.size() != aus.size()) return 1;
    bool names = true;
    for (std::size_t k = 0; k < aus.size(); ++k) names = names && skin->targets[k].name == "AU" + std::to_string(aus[k]);
    check(names, "skin targets are named AU<n> in FACS order");
    std::size_t with_targets = 0;
    for (const pelt::scene_mesh& m : sc->meshes) {
        if (m.targets.empty()) continue;
        ++with_targets;
        bool same = m.targets.size() == skin->targets.size();
        for (std::size_t k = 0; same && k < m.targets.size(); ++k) same = m.targets[k].name == skin->targets[k].name;
        if (!same) check(false, m.name + ": same target names as the skin");
    }
    check(with_targets == sc->meshes.size(), fmt("every mesh carries the targets (%.0f of %.0f)", double(with_targets),
                                                 double(sc->meshes.size())));

    const pelt::scene_mesh* lips = find_mesh(*sc, "lips");
    const pelt::scene_mesh* fins = find_mesh(*sc, "fur.fins");
    const pelt::scene_mesh* cavity = find_mesh(*sc, "mouth.interior");
    const pelt::scene_mesh* teeth = find_mesh(*sc, "teeth");
    const pelt::scene_mesh* tongue = find_mesh(*sc, "tongue");
    const pelt::scene_mesh* eyes[2] = {find_mesh(*sc, "eye.L"), find_mesh(*sc, "eye.R")};
    std::vector<const pelt::scene_mesh*> shells;
    for (std::size_t l = 0; l < c.shells.layer_count(); ++l) {
        char name[32];
        std::snprintf(name, sizeof(name), "fur.shell.%02zu", l);
        shells.push_back(find_mesh(*sc, name));
    }
    check(lips && fins && cavity && teeth && tongue && eyes[0] && eyes[1] &&
              std::find(shells.begin(), shells.end(), nullptr) == shells.end(),
          "lips, fins, mouth interior, teeth, tongue, eyes and every shell are in the file");
    if (failures) return 1;
    float fur_order = 0.0f;
    for (std::size_t l = 0; l < shells.size(); ++l)
        for (std::size_t v = 0; v < c.skin.vertex_count(); ++v)
            fur_order = std::max(fur_order, glm::length(shells[l]->mesh.positions[v] -
                                                        c.shells.position(c.skin.positions[v], v, c.shells.layers[l].height)));
    check(fur_order < 1e-4f, fmt("decoded shells are the creature's shells, in order (max %.3f mm)", fur_order * 1e3));

    // The tissue, the lips' anchors, the fins and the mouth's loop index the
    // welded skin; welded vertex w is skin vertex w, the seam copies follow.
    const std::size_t welded = c.welded_skin().vertex_count();
    pelt::mesh deformed = c.welded_skin();
    std::vector<glm::vec3> want, want_lips, want_fins, want_rim;
    float skin_err = 0, seam_err = 0, lips_err = 0, fins_err = 0, shell_err = 0, rim_err = 0, normal_err = 0, eyes_moved = 0;
    bool lower_row_only = true;
    for (std::size_t k = 0; k < aus.size(); ++k) {
        pelt::vector<glm::vec3> d;
        if (!c.action_unit_displacement(d, aus[k]).ok()) {
            check(false, "AU" + std::to_string(aus[k]) + ": action_unit_displacement");
            return 1;
        }
        want.assign(d.begin(), d.end());
        skin_err = std::max(skin_err, target_error(skin->targets[k].positions, want));
        for (const pelt::scene_mesh* s : shells)
            shell_err = std::max(shell_err, target_error(s->targets[k].positions, want));
        want_lips.resize(c.lip_anchor.size());
        for (std::size_t i = 0; i < c.lip_anchor.size(); ++i) want_lips[i] = d[c.lip_anchor[i]];
        lips_err = std::max(lips_err, target_error(lips->targets[k].positions, want_lips));
        want_fins.resize(4 * c.fins.fin_count());
        for (std::size_t f = 0; f < c.fins.fin_count(); ++f)
            for (int q = 0; q < 4; ++q) want_fins[4 * f + std::size_t(q)] = d[c.fins.edges[2 * f + (q == 1 || q == 2)]];
        fins_err = std::max(fins_err, target_error(fins->targets[k].positions, want_fins));
        // The cavity's rim (ring 0) is the mouth opening: it moves with the skin.
        want_rim.resize(c.mouth_loop.size());
        for (std::size_t i = 0; i < c.mouth_loop.size(); ++i) want_rim[i] = d[c.mouth_loop[i]];
        pelt::vector<glm::vec3> rim(cavity->targets[k].positions.begin(),
                                    cavity->targets[k].positions.begin() + long(c.mouth_loop.size()));
        rim_err = std::max(rim_err, target_error(rim, want_rim));
        for (const pelt::scene_mesh* e : eyes)
            for (const glm::vec3& v : e->targets[k].positions) eyes_moved = std::max(eyes_moved, glm::length(v));
        // Normals: the decoded normal plus its delta is the deformed welded
        // skin's normal, on every seam copy too.
        for (std::size_t v = 0; v < welded; ++v) deformed.positions[v] = c.welded_skin().positions[v] + d[v];
        (void)pelt::compute_vertex_normals(deformed);
        for (std::size_t v = 0; v < d.size(); ++v) {
            const glm::vec3 n = skin->mesh.normals[v] + skin->targets[k].normals[v];
            const glm::vec3 m = deformed.normals[c.welded_index(v)];
            normal_err = std::max(normal_err, std::acos(std::max(-1.0f, std::min(1.0f, glm::dot(glm::normalize(n), m)))));
        }
        // A seam copy moves as its welded vertex.
        for (std::size_t v = welded; v < d.size(); ++v)
            seam_err = std::max(seam_err, glm::length(skin->targets[k].positions[v] -
                                                      skin->targets[k].positions[c.welded_index(v)]));
        // Teeth: only the lower row moves (the built-in dog has two rows of 12
        // teeth, 4 mm apart in height, each tooth the same mesh), and only for
        // the jaw's units.
        const int au = aus[k];
        const float one = 1.0f;
        const float angle = c.jaw_angle(&au, &one, 1);
        std::size_t moved = 0;
        float tongue_drop = 0.0f;
        double moved_y = 0.0, still_y = 0.0;
        for (std::size_t i = 0; i < teeth->mesh.vertex_count(); ++i) {
            const bool m = teeth->targets[k].positions[i] != glm::vec3(0.0f);
            moved += m;
            (m ? moved_y : still_y) += double(teeth->mesh.positions[i].y);
        }
        if (moved > 0 && moved < teeth->mesh.vertex_count()) {
            moved_y /= double(moved);
            still_y /= double(teeth->mesh.vertex_count() - moved);
            lower_row_only = lower_row_only && 2 * moved == teeth->mesh.vertex_count() && moved_y < still_y - 0.004;
        }
        for (const glm::vec3& v : tongue->targets[k].positions) tongue_drop = std::min(tongue_drop, v.y);
        if (angle > 0.0f)
            check(moved > 0 && moved < teeth->mesh.vertex_count() && tongue_drop < -1e-3f,
                  fmt("AU%.0f turns the jaw by %.3f rad: %.0f teeth vertices move, the upper teeth stay; the tongue drops",
                      au, angle, double(moved)) + fmt(" %.1f mm", -tongue_drop * 1e3));
        else if (moved || tongue_drop != 0.0f)
            check(false, "AU" + std::to_string(au) + " does not turn the jaw, but the teeth or tongue move");
        if (au == 12) {
            // AU12's largest displacements are at the mouth corners (the rim's
            // most lateral vertices): on each side of the face the vertex it
            // moves most is near that side's corner, and every vertex it moves
            // by 90% of its largest displacement or more is near a corner.
            float lo = 1e9f, hi = -1e9f;
            std::uint32_t corner[2] = {0, 0};  // +x side, -x side
            for (std::uint32_t v : c.mouth_loop) {
                const float x = c.skin.positions[v].x;
                if (x < lo) lo = x, corner[1] = v;
                if (x > hi) hi = x, corner[0] = v;
            }
            std::size_t top[2] = {0, 0};
            float peak[2] = {0.0f, 0.0f};
            for (std::size_t v = 0; v < d.size(); ++v) {
                const int side = c.skin.positions[v].x < 0.0f;
                if (glm::length(d[v]) > peak[side]) peak[side] = glm::length(d[v]), top[side] = v;
            }
            float to_corner[2];
            for (int side = 0; side < 2; ++side)
                to_corner[side] = glm::length(c.skin.positions[top[side]] - c.skin.positions[corner[side]]);
            const float largest = std::max(peak[0], peak[1]);
            float far_strong = 0.0f;
            std::size_t strong = 0;
            for (std::size_t v = 0; v < d.size(); ++v) {
                if (glm::length(d[v]) < 0.9f * largest) continue;
                ++strong;
                far_strong = std::max(far_strong, std::min(glm::length(c.skin.positions[v] - c.skin.positions[corner[0]]),
                                                           glm::length(c.skin.positions[v] - c.skin.positions[corner[1]])));
            }
            check(to_corner[0] < 0.015f && to_corner[1] < 0.015f,
                  fmt("AU12's largest displacement on each side (%.1f mm) is %.1f", double(largest) * 1e3,
                      double(to_corner[0]) * 1e3) +
                      fmt(" and %.1f mm from that side's mouth corner (< 15 mm)", double(to_corner[1]) * 1e3));
            check(strong > 0 && far_strong < 0.02f,
                  fmt("AU12: the %.0f skin vertices moved by 90%% of its largest displacement or more are within %.1f mm "
                      "of a mouth corner (< 20 mm; the corners are %.0f mm apart)",
                      double(strong), double(far_strong) * 1e3,
                      double(glm::length(c.skin.positions[corner[0]] - c.skin.positions[corner[1]])) * 1e3));
        }
    }
    const float tol = 1e-6f;
    check(skin_err <= tol, fmt("skin targets = action_unit_displacement (max %.2g m)", skin_err));
    check(seam_err == 0.0f && welded < c.skin.vertex_count(),
          fmt("the atlas's %.0f seam copies carry their welded vertex's targets (max %.2g m)",
              double(c.skin.vertex_count() - welded), seam_err));
    check(shell_err <= tol, fmt("every shell's targets = the skin's (max %.2g m)", shell_err));
    check(lips_err <= tol, fmt("lip targets = the displacement of their anchors on the mouth's rim (max %.2g m)", lips_err));
    check(fins_err <= tol, fmt("fin targets = the displacement of their skin vertices (max %.2g m)", fins_err));
    check(rim_err <= tol, fmt("the mouth interior's rim follows the opening (max %.2g m)", rim_err));
    check(eyes_moved == 0.0f, "the eyeballs' targets are zero");
    check(lower_row_only, "the lower row of teeth turns with the jaw, the upper row stays");
    check(normal_err < 0.05f, fmt("decoded normal + delta = the deformed skin's normal (max %.2f deg)",
                                  double(normal_err) * 180.0 / 3.14159265));

    // Each target moves vertices, mostly (>= 80% of its displacement
    // magnitude) in the skin regions its muscles and pseudo-muscles are bound
    // to. Two measures: the labelled skin regions (skull, muzzle, cheek, mouth,
    // jaw, neck, eye.L, eye.R) that hold a vertex the unit drives, and,
    // finer, the driven vertices themselves and the skin within 10 and 20 mm
    // of them. Controls: the same shares taken in the other units' regions and
    // bands, where a target spread over the whole head would score as high.
    {
        const pelt::mesh& wm = c.welded_skin();
        const std::size_t nv = wm.vertex_count(), region_count = c.region_names.size();
        std::vector<std::vector<std::uint8_t>> regions_of(aus.size(), std::vector<std::uint8_t>(region_count, 0));
        std::vector<std::vector<std::uint8_t>> driven(aus.size()), band10(aus.size()), band20(aus.size());
        std::vector<std::uint8_t> labelled(nv, 0);
        for (std::size_t k = 0; k < aus.size(); ++k) {
            driven[k] = driven_by(c, aus[k]);
            std::vector<std::uint32_t> list;
            for (std::size_t v = 0; v < nv; ++v)
                if (driven[k][v]) {
                    list.push_back(std::uint32_t(v));
                    if (wm.regions[v] < region_count) regions_of[k][wm.regions[v]] = 1;
                }
            band10[k].assign(nv, 0);
            band20[k].assign(nv, 0);
            for (std::size_t v = 0; v < nv; ++v) {
                float best = 1e9f;
                for (std::uint32_t u : list) best = std::min(best, glm::length(wm.positions[u] - wm.positions[v]));
                band10[k][v] = best <= 0.010f;
                band20[k][v] = best <= 0.020f;
            }
        }
        for (std::size_t v = 0; v < nv; ++v) labelled[v] = wm.regions[v] < region_count;
        check(std::count(labelled.begin(), labelled.end(), std::uint8_t(1)) == long(nv), "every skin vertex has a region");
        auto in_regions = [&](std::size_t k) {
            std::vector<std::uint8_t> m(nv, 0);
            for (std::size_t v = 0; v < nv; ++v) m[v] = labelled[v] && regions_of[k][wm.regions[v]];
            return m;
        };
        std::vector<std::vector<std::uint8_t>> region_mask(aus.size());
        for (std::size_t k = 0; k < aus.size(); ++k) region_mask[k] = in_regions(k);
        std::printf("\nshare of each target's displacement magnitude in the skin its unit drives\n");
        std::printf("%-5s %8s %8s %8s %8s %12s  %s\n", "unit", "regions", "driven", "10 mm", "20 mm", "largest (mm)",
                    "regions");
        double least_region = 1.0, least_band = 1.0, least_driven = 1.0, cross_region = 1.0, cross_band = 1.0;
        bool moves = true;
        for (std::size_t k = 0; k < aus.size(); ++k) {
            const pelt::vector<glm::vec3>& t = skin->targets[k].positions;
            float largest = 0.0f;
            for (std::size_t v = 0; v < nv; ++v) largest = std::max(largest, glm::length(t[v]));
            moves = moves && largest > 1e-4f;
            const double sr = share_of(t, region_mask[k]), sd = share_of(t, driven[k]);
            const double s10 = share_of(t, band10[k]), s20 = share_of(t, band20[k]);
            for (std::size_t j = 0; j < aus.size(); ++j)
                if (j != k) {
                    cross_region = std::min(cross_region, share_of(t, region_mask[j]));
                    cross_band = std::min(cross_band, share_of(t, band20[j]));
                }
            std::string names;
            for (std::size_t r = 0; r < region_count; ++r)
                if (regions_of[k][r]) names += (names.empty() ? "" : ",") + std::string(c.region_names[r].c_str());
            std::printf("AU%-3d %7.1f%% %7.1f%% %7.1f%% %7.1f%% %12.2f  %s\n", aus[k], sr * 100, sd * 100, s10 * 100, s20 * 100,
                        double(largest) * 1e3, names.c_str());
            least_region = std::min(least_region, sr);
            least_band = std::min(least_band, s20);
            least_driven = std::min(least_driven, sd);
            if (sr < 0.8 || s20 < 0.8)
                check(false, "AU" + std::to_string(aus[k]) +
                                 fmt(": %.1f%% of the target in its regions, %.1f%% within 20 mm of its driven skin (>= 80%%)",
                                     sr * 100, s20 * 100));
        }
        check(moves, "every target moves a vertex by more than 0.1 mm");
        check(least_region >= 0.8, fmt("every target moves the skin mostly in the regions its muscles are bound to "
                                       "(least %.1f%%, >= 80%%)", least_region * 100));
        check(least_band >= 0.8, fmt("... and within 20 mm of the skin its muscles drive (least %.1f%%, >= 80%%; on the "
                                     "driven vertices themselves least %.1f%%)", least_band * 100, least_driven * 100));
        check(cross_region < 0.2 && cross_band < 0.2,
              fmt("the measures discriminate: some target has %.1f%% of its displacement in another unit's regions, "
                  "%.1f%% within 20 mm of another unit's driven skin (< 20%%)", cross_region * 100, cross_band * 100));
    }

    // Animations: one per named expression with a supported unit, rest -> expression -> rest.
    std::size_t count = 0;
    const pelt::facs_expression* ex = pelt::facs_expressions(&count);
    std::size_t expected = 0;
    std::printf("\nlinear combination of the targets against the tissue model (skin vertices moving > 0.02 mm)\n");
    std::printf("%-10s %10s %10s %12s %9s\n", "expression", "max (mm)", "mean (mm)", "largest (mm)", "vertices");
    for (std::size_t e = 1; e < count; ++e) {
        std::vector<int> ids;
        std::vector<float> w;
        std::vector<float> peak(aus.size(), 0.0f);
        for (std::size_t u = 0; u < ex[e].count; ++u) {
            ids.push_back(ex[e].units[u].au);
            w.push_back(ex[e].units[u].intensity);
            for (std::size_t k = 0; k < aus.size(); ++k)
                if (aus[k] == ex[e].units[u].au) peak[k] = ex[e].units[u].intensity;
        }
        const bool playable = std::any_of(peak.begin(), peak.end(), [](float p) { return p > 0.0f; });
        const pelt::morph_animation* an = nullptr;
        for (const pelt::morph_animation& a : sc->animations)
            if (a.name == ex[e].name) an = &a;
        if (!playable) {
            check(an == nullptr, std::string(ex[e].name) + ": no supported action unit, no animation");
            continue;
        }
        ++expected;
        check(an != nullptr, std::string(ex[e].name) + ": an animation");
        if (!an) continue;
        bool keys = an->channels.size() == with_targets;
        for (const pelt::morph_channel& ch : an->channels) {
            const std::size_t n = sc->meshes[ch.mesh].targets.size();
            keys = keys && n == aus.size() && ch.times.size() == 3 && ch.times[0] == 0.0f &&
                   std::fabs(ch.times[2] - 1.0f) < 1e-6f && ch.weights.size() == 3 * n;
            for (std::size_t k = 0; keys && k < n; ++k)
                keys = ch.weights[k] == 0.0f && ch.weights[2 * n + k] == 0.0f && ch.weights[n + k] == peak[k];
        }
        check(keys, std::string(ex[e].name) + ": on every mesh with targets, 1 s, rest -> intensities -> rest");
        // The linear-combination error.
        pelt::vector<glm::vec3> tissue;
        if (!c.action_units_displacement(tissue, ids.data(), w.data(), ids.size()).ok()) {
            check(false, std::string(ex[e].name) + ": the tissue model with the combination");
            continue;
        }
        std::vector<glm::vec3> linear(tissue.size(), glm::vec3(0.0f));
        for (std::size_t k = 0; k < aus.size(); ++k)
            if (peak[k] > 0.0f)
                for (std::size_t v = 0; v < linear.size(); ++v)
                    linear[v] += peak[k] * (skin->targets[k].positions[v]);
        double worst = 0.0, sum = 0.0, largest = 0.0;
        std::size_t moving = 0;
        for (std::size_t v = 0; v < std::min(tissue.size(), welded); ++v) {  // seam copies repeat their welded vertex
            if (glm::length(tissue[v]) < position_epsilon && glm::length(linear[v]) < position_epsilon) continue;
            const double err = double(glm::length(tissue[v] - linear[v]));
            worst = std::max(worst, err);
            largest = std::max(largest, double(glm::length(tissue[v])));
            sum += err;
            ++moving;
        }
        const double mean = moving ? sum / double(moving) : 0.0;
        std::printf("%-10s %10.2f %10.3f %12.2f %9zu\n", ex[e].name, worst * 1e3, mean * 1e3, largest * 1e3, moving);
        // One unit at intensity 1 is its own target (exact up to the epsilon); a
        // combination differs by the tissue's non-linearity (the activation
        // clamp where two units drive one muscle, the membrane's springs).
        if (ids.size() == 1 && w[0] == 1.0f)
            check(largest > 1e-4 && worst <= position_epsilon,
                  std::string(ex[e].name) + fmt(": one action unit, the target is the tissue model (error %.2g mm)", worst * 1e3));
        else
            check(largest > 1e-4 && worst < 0.6 * largest,
                  std::string(ex[e].name) + fmt(": linear error %.2f mm is under 0.6 of the largest displacement %.2f mm",
                                                worst * 1e3, largest * 1e3));
    }
    check(sc->animations.size() == expected, fmt("%.0f expression animations (%.0f expected)",
                                                  double(sc->animations.size()), double(expected)));
    return failures ? 1 : 0;
}
#endif

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2 && argc != 3) {
        std::fprintf(stderr, "usage: %s creature-report.json [creature.glb]\n", argv[0]);
        return 2;
    }
    std::FILE* f = std::fopen(argv[1], "rb");
    if (!f) {
        std::fprintf(stderr, "cannot open %s\n", argv[1]);
        return 2;
    }
    std::string json;
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), f)) > 0;) json.append(buf, n);
    std::fclose(f);
    const std::size_t key = json.find("\"hash\": \"");
    if (key == std::string::npos) {
        std::fprintf(stderr, "%s has no skin hash\n", argv[1]);
        return 1;
    }
    const std::string reported = json.substr(key + 9, 16);

    pelt::creature_params params;
    auto a = pelt::make_builtin_creature(params);
    if (!a) {
        std::fprintf(stderr, "built-in creature: %s\n", a.error().message());
        return 1;
    }
    auto c = pelt::grow_creature(*a, pelt::builtin_creature_recipe(params), pelt::builtin_creature_options(params));
    if (!c) {
        std::fprintf(stderr, "grow_creature: %s\n", c.error().message());
        return 1;
    }
    char mine[24];
    std::snprintf(mine, sizeof(mine), "%016" PRIx64, pelt::creature_skin_hash(c->skin));
    std::printf("pelt-creature skin hash %s, grow_creature %s\n", reported.c_str(), mine);
    if (reported != mine) return 1;
    if (argc == 3) {
#if defined(PELT_CREATURE_CHECK_GLTF)
        return check_file(*c, argv[2]);
#else
        std::fprintf(stderr, "built without the glTF reader: cannot check %s\n", argv[2]);
        return 1;
#endif
    }
    return 0;
}
