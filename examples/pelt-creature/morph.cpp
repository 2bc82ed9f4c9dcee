// pelt-creature morph targets and expression animations (see morph.hpp).
#include "morph.hpp"

#include <pelt/anatomy/facs.hpp>
#include <pelt/skin/mouth.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>

namespace creature {

namespace {

glm::vec3 clipped(const glm::vec3& d, float eps) { return glm::dot(d, d) < eps * eps ? glm::vec3(0.0f) : d; }

int find_mesh(const pelt::scene& sc, const char* name) {
    for (std::size_t i = 0; i < sc.meshes.size(); ++i)
        if (sc.meshes[i].name == name) return int(i);
    return -1;
}

bool normals_of(pelt::vector<glm::vec3>& out, const pelt::mesh& m, const pelt::context& ctx, const char* what,
                std::string& error) {
    out.resize(m.positions.size());
    auto ov = pelt::vec3_out_view::make(out.data(), out.size());
    pelt::status s = ov ? pelt::compute_vertex_normals(*ov, pelt::view_of(m), ctx) : ov.error();
    if (!s.ok()) {
        error = std::string(what) + " normals: " + s.message();
        return false;
    }
    return true;
}

// Connected components of a mesh's triangles (one label per vertex).
std::vector<std::uint32_t> components(const pelt::mesh& m) {
    std::vector<std::uint32_t> parent(m.positions.size());
    std::iota(parent.begin(), parent.end(), 0u);
    auto root = [&](std::uint32_t v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    };
    for (std::size_t k = 0; k + 2 < m.indices.size(); k += 3) {
        const std::uint32_t a = root(m.indices[k]);
        parent[root(m.indices[k + 1])] = a;
        parent[root(m.indices[k + 2])] = a;
    }
    for (std::size_t v = 0; v < parent.size(); ++v) parent[v] = root(std::uint32_t(v));
    return parent;
}

// Per vertex of a rigid mouth part: whether it turns with the lower jaw
// (`all`: the whole part, else each connected piece by its centre's side of
// the mouth's line).
std::vector<std::uint8_t> on_lower_jaw(const pelt::mesh& m, const pelt::jaw_hinge& jaw, bool all) {
    std::vector<std::uint8_t> out(m.positions.size(), all ? 1 : 0);
    if (all) return out;
    const std::vector<std::uint32_t> comp = components(m);
    std::vector<glm::dvec3> sum(m.positions.size(), glm::dvec3(0.0));
    std::vector<std::size_t> count(m.positions.size(), 0);
    for (std::size_t v = 0; v < comp.size(); ++v) {
        sum[comp[v]] += glm::dvec3(m.positions[v]);
        ++count[comp[v]];
    }
    for (std::size_t v = 0; v < comp.size(); ++v)
        out[v] = jaw.below(glm::vec3(sum[comp[v]] / double(count[comp[v]]))) ? 1 : 0;
    return out;
}

std::string target_name(int au) { return "AU" + std::to_string(au); }

}  // namespace

bool exported_skin_vertices(std::vector<std::uint32_t>& out, const pelt::creature& c, std::string& error) {
    // The exported skin is split at the atlas's seams; the tissue runs on the
    // welded skin. Exported vertex v < welded count is welded vertex v, the
    // seam copies after map through creature::welded_index.
    const std::size_t exported = c.skin.vertex_count(), posed = c.skin_positions().size();
    const std::size_t welded = c.welded_skin().vertex_count();
    if (exported != posed || welded > exported) {
        error = "the exported skin has " + std::to_string(exported) + " vertices, the posed skin " +
                std::to_string(posed) + " and the welded skin " + std::to_string(welded) + ": no map between them";
        return false;
    }
    out.resize(exported);
    for (std::size_t v = 0; v < exported; ++v) {
        out[v] = c.welded_index(v);
        if (out[v] >= welded || (v < welded && out[v] != v)) {
            error = "exported skin vertex " + std::to_string(v) + " maps to welded vertex " + std::to_string(out[v]) +
                    " of " + std::to_string(welded);
            return false;
        }
    }
    return true;
}

bool compute_action_unit_displacements(action_unit_displacements& out, pelt::creature& c, const morph_options& o,
                                       float unit_scale, std::string& error) {
    out = action_unit_displacements{};
    if (!c.has_tissue) return true;
    const float eps = o.position_epsilon / unit_scale;
    std::size_t known = 0;
    const pelt::action_unit_info* info = pelt::facs_action_units(&known);
    for (std::size_t k = 0; k < known; ++k) {
        const int au = info[k].number;
        if (!c.supports_action_unit(au)) continue;
        pelt::vector<glm::vec3> d;
        pelt::status s = c.action_unit_displacement(d, au);
        if (!s.ok()) {
            error = "AU" + std::to_string(au) + ": " + s.message();
            return false;
        }
        float most = 0.0f;
        for (const glm::vec3& v : d) most = std::max(most, glm::length(v));
        if (!(most >= eps)) {
            out.unsupported_moving_nothing.push_back(au);
            continue;
        }
        out.aus.push_back(au);
        out.skin.push_back(std::move(d));
    }
    return true;
}

bool add_morph_targets(pelt::scene& sc, const pelt::creature& c, const action_unit_displacements& d,
                       const pelt::creature_options& co, const morph_options& o, float unit_scale, morph_summary& sum,
                       const pelt::context& ctx, std::string& error) {
    sum = morph_summary{};
    if (d.aus.empty()) return true;
    const float peps = o.position_epsilon / unit_scale, neps = o.normal_epsilon;
    std::vector<std::uint32_t> tissue_of;
    if (!exported_skin_vertices(tissue_of, c, error)) return false;
    // Normals, the mouth interior and everything anchored to the skin (lips,
    // fins, the mouth's loop) live on the welded skin; welded vertex w is
    // exported vertex w, so dx[w] is its displacement.
    const pelt::mesh& rest = c.welded_skin();
    const std::size_t nt = rest.vertex_count();
    for (std::size_t k = 0; k < d.skin.size(); ++k)
        if (d.skin[k].size() != tissue_of.size()) {
            error = "AU" + std::to_string(d.aus[k]) + ": " + std::to_string(d.skin[k].size()) +
                    " displacements for " + std::to_string(tissue_of.size()) + " skin vertices";
            return false;
        }

    const int skin_i = find_mesh(sc, "skin");
    if (skin_i < 0) {
        error = "the scene has no skin mesh";
        return false;
    }
    const int lips_i = find_mesh(sc, "lips"), cavity_i = find_mesh(sc, "mouth.interior");
    const int teeth_i = find_mesh(sc, "teeth"), tongue_i = find_mesh(sc, "tongue"), fins_i = find_mesh(sc, "fur.fins");
    const int eyes_i[2] = {find_mesh(sc, "eye.L"), find_mesh(sc, "eye.R")};
    std::vector<int> shell_i;
    for (std::size_t l = 0; c.has_fur && l < c.shells.layer_count(); ++l) {
        char name[32];
        std::snprintf(name, sizeof(name), "fur.shell.%02zu", l);
        shell_i.push_back(find_mesh(sc, name));
        if (shell_i.back() >= 0 && sc.meshes[std::size_t(shell_i.back())].mesh.vertex_count() != tissue_of.size()) {
            error = std::string(name) + " does not have one vertex per skin vertex";
            return false;
        }
    }
    if (sc.meshes[std::size_t(skin_i)].mesh.vertex_count() != tissue_of.size()) {
        error = "the scene's skin is not the creature's skin";
        return false;
    }
    const bool lips = lips_i >= 0 && c.has_lips && c.lip_anchor.size() == sc.meshes[std::size_t(lips_i)].mesh.vertex_count();
    if (lips_i >= 0 && !lips) {
        error = "the lips have no anchors on the skin";
        return false;
    }
    const bool cavity = cavity_i >= 0 && c.has_mouth && !c.mouth_loop.empty();

    pelt::vector<glm::vec3> n0(ctx.allocator_for<glm::vec3>()), n1(ctx.allocator_for<glm::vec3>());
    pelt::vector<glm::vec3> lips_n0(ctx.allocator_for<glm::vec3>()), lips_n1(ctx.allocator_for<glm::vec3>());
    if (!normals_of(n0, rest, ctx, "rest skin", error)) return false;
    if (lips && !normals_of(lips_n0, c.lips.tube, ctx, "rest lips", error)) return false;
    std::vector<std::uint8_t> teeth_lower, tongue_lower;
    if (teeth_i >= 0) teeth_lower = on_lower_jaw(sc.meshes[std::size_t(teeth_i)].mesh, c.jaw, false);
    if (tongue_i >= 0) tongue_lower = on_lower_jaw(sc.meshes[std::size_t(tongue_i)].mesh, c.jaw, true);
    for (std::uint8_t b : teeth_lower) sum.lower_jaw_teeth += b;

    pelt::mesh deformed = rest;
    pelt::mesh lips_deformed(ctx);
    if (lips) lips_deformed = c.lips.tube;
    auto new_target = [&](int mesh_index, int au, bool normals = true) -> pelt::morph_target& {
        pelt::scene_mesh& sm = sc.meshes[std::size_t(mesh_index)];
        sm.targets.emplace_back(ctx);
        pelt::morph_target& t = sm.targets.back();
        t.name = target_name(au);
        t.positions.assign(sm.mesh.vertex_count(), glm::vec3(0.0f));
        if (normals && !sm.mesh.normals.empty()) t.normals.assign(sm.mesh.vertex_count(), glm::vec3(0.0f));
        return t;
    };
    auto count_moved = [](const pelt::morph_target& t) {
        std::size_t n = 0;
        for (const glm::vec3& v : t.positions) n += v != glm::vec3(0.0f);
        return n;
    };
    for (std::size_t k = 0; k < d.aus.size(); ++k) {
        const int au = d.aus[k];
        const pelt::vector<glm::vec3>& dx = d.skin[k];
        for (std::size_t t = 0; t < nt; ++t) deformed.positions[t] = rest.positions[t] + dx[t];
        if (!normals_of(n1, deformed, ctx, "deformed skin", error)) return false;
        {  // skin
            pelt::morph_target& t = new_target(skin_i, au);
            for (std::size_t e = 0; e < tissue_of.size(); ++e) {
                const std::uint32_t v = tissue_of[e];
                t.positions[e] = clipped(dx[e], peps);
                if (!t.normals.empty()) t.normals[e] = clipped(n1[v] - n0[v], neps);
            }
            const std::size_t moved = count_moved(t);
            sum.skin_deltas += moved;
            sum.all_deltas += moved;
        }
        if (lips) {
            for (std::size_t i = 0; i < c.lip_anchor.size(); ++i)
                lips_deformed.positions[i] = c.lips.tube.positions[i] + dx[c.lip_anchor[i]];
            if (!normals_of(lips_n1, lips_deformed, ctx, "deformed lips", error)) return false;
            pelt::morph_target& t = new_target(lips_i, au);
            for (std::size_t i = 0; i < c.lip_anchor.size(); ++i) {
                t.positions[i] = clipped(dx[c.lip_anchor[i]], peps);
                if (!t.normals.empty()) t.normals[i] = clipped(lips_n1[i] - lips_n0[i], neps);
            }
            sum.all_deltas += count_moved(t);
        }
        // Fur: every strand point moves with the skin vertex it grows on
        // (creature::skin_positions: x + h offset + h^2 droop, offset and droop
        // kept), so a shell's targets are the skin's and share its accessors.
        for (std::size_t l = 0; l < shell_i.size(); ++l) {
            if (shell_i[l] < 0) continue;
            pelt::morph_target& t = new_target(shell_i[l], au);
            for (std::size_t e = 0; e < tissue_of.size(); ++e) {
                const std::uint32_t v = tissue_of[e];
                t.positions[e] = clipped(dx[e], peps);
                if (!t.normals.empty()) t.normals[e] = clipped(n1[v] - n0[v], neps);
            }
            sum.all_deltas += count_moved(t);
        }
        if (fins_i >= 0) {
            pelt::morph_target& t = new_target(fins_i, au, false);  // cards seen edge-on: positions only
            if (t.positions.size() != 4 * c.fins.fin_count()) {
                error = "the fins mesh is not the creature's fins";
                return false;
            }
            for (std::size_t f = 0; f < c.fins.fin_count(); ++f)
                for (int q = 0; q < 4; ++q) {
                    const std::uint32_t v = c.fins.edges[2 * f + (q == 1 || q == 2 ? 1 : 0)];
                    const std::size_t i = 4 * f + std::size_t(q);
                    t.positions[i] = clipped(dx[v], peps);
                }
            sum.all_deltas += count_moved(t);
        }
        for (int e : eyes_i)
            if (e >= 0) new_target(e, au);  // the eyeballs stay
        if (cavity) {
            auto rebuilt = pelt::make_mouth_cavity(deformed, c.mouth_loop.data(), c.mouth_loop.size(), co.mouth, ctx);
            if (!rebuilt) {
                error = std::string("AU") + std::to_string(au) + " mouth interior: " + rebuilt.error().message();
                return false;
            }
            const pelt::mesh& was = sc.meshes[std::size_t(cavity_i)].mesh;
            if (rebuilt->vertex_count() != was.vertex_count() || rebuilt->indices != c.mouth_cavity.indices) {
                error = "AU" + std::to_string(au) + ": the mouth interior rebuilt on the deformed opening changed its topology";
                return false;
            }
            pelt::morph_target& t = new_target(cavity_i, au);
            for (std::size_t i = 0; i < was.vertex_count(); ++i) {
                t.positions[i] = clipped(rebuilt->positions[i] - was.positions[i], peps);
                if (!t.normals.empty()) t.normals[i] = clipped(rebuilt->normals[i] - was.normals[i], neps);
            }
            sum.all_deltas += count_moved(t);
        }
        const float one = 1.0f;
        const float angle = c.jaw_angle(&au, &one, 1);
        for (int part : {teeth_i, tongue_i}) {
            if (part < 0) continue;
            const std::vector<std::uint8_t>& lower = part == teeth_i ? teeth_lower : tongue_lower;
            const pelt::mesh& m = sc.meshes[std::size_t(part)].mesh;
            pelt::morph_target& t = new_target(part, au);
            if (angle == 0.0f) continue;
            for (std::size_t i = 0; i < m.vertex_count(); ++i) {
                if (!lower[i]) continue;
                t.positions[i] = clipped(c.jaw.displacement(m.positions[i], angle), peps);
                if (!t.normals.empty())
                    t.normals[i] = clipped(c.jaw.displacement(c.jaw.pivot + m.normals[i], angle), neps);
            }
            sum.all_deltas += count_moved(t);
        }
    }
    sum.targets = d.aus.size();
    for (const pelt::scene_mesh& sm : sc.meshes) sum.meshes += !sm.targets.empty();
    return true;
}

bool add_expression_animations(pelt::scene& sc, const action_unit_displacements& d, const morph_options& o,
                               morph_summary& sum, const pelt::context& ctx, std::string& error) {
    if (d.aus.empty()) return true;
    if (!(o.animation_seconds > 0.0f)) {
        error = "the expression animations need a positive duration";
        return false;
    }
    std::size_t count = 0;
    const pelt::facs_expression* ex = pelt::facs_expressions(&count);
    const std::size_t n = d.aus.size();
    for (std::size_t e = 0; e < count; ++e) {
        if (ex[e].count == 0) continue;  // neutral
        std::vector<float> peak(n, 0.0f);
        bool any = false;
        for (std::size_t u = 0; u < ex[e].count; ++u)
            for (std::size_t k = 0; k < n; ++k)
                if (d.aus[k] == int(ex[e].units[u].au)) {
                    peak[k] = ex[e].units[u].intensity;
                    any = true;
                }
        if (!any) continue;  // none of its action units moves this creature
        pelt::morph_animation an(ctx);
        an.name = ex[e].name;
        for (std::size_t m = 0; m < sc.meshes.size(); ++m) {
            if (sc.meshes[m].targets.size() != n) continue;
            pelt::morph_channel ch(ctx);
            ch.mesh = std::uint32_t(m);
            const float t[3] = {0.0f, 0.5f * o.animation_seconds, o.animation_seconds};
            ch.times.assign(t, t + 3);
            ch.weights.assign(3 * n, 0.0f);
            for (std::size_t k = 0; k < n; ++k) ch.weights[n + k] = peak[k];
            an.channels.push_back(std::move(ch));
        }
        sc.animations.push_back(std::move(an));
        ++sum.animations;
    }
    return true;
}

bool linear_combination_errors(std::vector<expression_error>& out, pelt::creature& c, const action_unit_displacements& d,
                               const morph_options& o, float unit_scale, std::string& error) {
    out.clear();
    if (d.aus.empty()) return true;
    const float eps = o.position_epsilon / unit_scale;
    std::size_t count = 0;
    const pelt::facs_expression* ex = pelt::facs_expressions(&count);
    for (std::size_t e = 0; e < count; ++e) {
        if (ex[e].count == 0) continue;
        std::vector<int> ids;
        std::vector<float> w;
        for (std::size_t u = 0; u < ex[e].count; ++u) {
            ids.push_back(int(ex[e].units[u].au));
            w.push_back(ex[e].units[u].intensity);
        }
        pelt::vector<glm::vec3> tissue;
        pelt::status s = c.action_units_displacement(tissue, ids.data(), w.data(), ids.size());
        if (!s.ok()) {
            error = std::string(ex[e].name) + ": " + s.message();
            return false;
        }
        std::vector<glm::vec3> linear(tissue.size(), glm::vec3(0.0f));
        bool any = false;
        for (std::size_t u = 0; u < ids.size(); ++u)
            for (std::size_t k = 0; k < d.aus.size(); ++k)
                if (d.aus[k] == ids[u]) {
                    any = true;
                    for (std::size_t v = 0; v < linear.size(); ++v) linear[v] += w[u] * clipped(d.skin[k][v], eps);
                }
        if (!any) continue;  // no target: no animation either
        expression_error r;
        r.name = ex[e].name;
        double sum = 0.0;
        // Over the welded skin (one vertex per surface point: seam copies repeat their welded vertex).
        const std::size_t nw = std::min(tissue.size(), c.welded_skin().vertex_count());
        for (std::size_t v = 0; v < nw; ++v) {
            if (glm::length(tissue[v]) < eps && glm::length(linear[v]) < eps) continue;
            const double err = double(glm::length(tissue[v] - linear[v]));
            r.max_m = std::max(r.max_m, err);
            r.largest_m = std::max(r.largest_m, double(glm::length(tissue[v])));
            sum += err;
            ++r.vertices;
        }
        r.mean_m = r.vertices ? sum / double(r.vertices) : 0.0;
        out.push_back(r);
    }
    return true;
}

}  // namespace creature
