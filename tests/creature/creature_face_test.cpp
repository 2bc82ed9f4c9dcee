// The built-in creature's face under its own patch muscles and pseudo-muscles.
#include "pelt/creature.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace {

struct face {
    pelt::anatomy anatomy;
    pelt::creature c;
    bool ok = false;
};

// One creature for every test (no fit: the bottom-up skin is enough, and
// cheap). It has the UV atlas, as by default: the tissue runs on the welded
// skin and hands out one value per vertex of the seam-split `skin`.
face& builtin_face() {
    static face f = [] {
        face r;
        const pelt::creature_params p;
        auto a = pelt::make_builtin_creature(p);
        if (!a) return r;
        r.anatomy = std::move(*a);
        pelt::creature_options o = pelt::builtin_creature_options(p);
        o.fit.enabled = false;
        o.fur = false;
        o.wrinkle.texture_size = 128;
        o.atlas.texture_size = 128;
        auto c = pelt::grow_creature(r.anatomy, pelt::builtin_creature_recipe(p), o);
        if (!c) return r;
        r.c = std::move(*c);
        r.ok = r.c.has_tissue && r.c.has_atlas;
        return r;
    }();
    return f;
}

// A region's longest boundary loop on the welded skin (the atlas's seams are
// no boundaries); its vertex ids are skin vertex ids too.
std::vector<std::uint32_t> loop_of(const pelt::creature& c, const char* region) {
    pelt::boundary_loops loops;
    std::vector<std::uint32_t> out;
    if (!pelt::find_region_loops(loops, c.welded_skin(), c.find_region(region)).ok()) return out;
    std::size_t best = 0;
    for (std::size_t l = 0; l < loops.size(); ++l)
        if (loops.loop_size(l) > loops.loop_size(best)) best = l;
    if (loops.size()) out.assign(loops.loop(best), loops.loop(best) + loops.loop_size(best));
    return out;
}

std::vector<glm::vec3> displacement(pelt::creature& c, int au) {
    pelt::vector<glm::vec3> d;
    EXPECT_TRUE(c.action_unit_displacement(d, au).ok());
    return std::vector<glm::vec3>(d.begin(), d.end());
}

TEST(creature_face, has_patch_muscles_and_pseudo_muscles) {
    face& f = builtin_face();
    ASSERT_TRUE(f.ok);
    // 23 chains per side: 20 linear sheets per side (frontalis as two
    // sub-muscles), the orbicularis oculi as two rings per side, one oris ring.
    EXPECT_GE(f.anatomy.muscles.size(), 40u);
    std::size_t rings = 0;
    for (const pelt::muscle_sheet& m : f.anatomy.muscles) rings += m.closed_v;
    EXPECT_EQ(rings, 5u);
    EXPECT_EQ(f.c.tissue.muscle_count(), f.anatomy.muscles.size());
    EXPECT_GE(f.c.tissue.pseudo_muscle_count(), 5u);  // jaw, four lids (and nose wings)
}

TEST(creature_face, au12_pulls_the_mouth_corners_up_and_back_and_leaves_the_forehead) {
    face& f = builtin_face();
    ASSERT_TRUE(f.ok);
    const std::vector<glm::vec3> d = displacement(f.c, 12);
    ASSERT_EQ(d.size(), f.c.skin.vertex_count());
    // The tissue runs on the welded skin; each seam copy moves with its welded vertex.
    ASSERT_EQ(f.c.tissue.positions().size(), f.c.welded_skin().vertex_count());
    ASSERT_GT(f.c.skin.vertex_count(), f.c.welded_skin().vertex_count());
    for (std::size_t v = 0; v < d.size(); ++v) ASSERT_EQ(d[v], d[f.c.welded_index(v)]) << v;
    const std::vector<std::uint32_t> mouth = loop_of(f.c, "mouth");
    ASSERT_GT(mouth.size(), 8u);
    // The corners: the rim vertices furthest back on each side.
    for (int side = -1; side <= 1; side += 2) {
        std::uint32_t corner = mouth[0];
        float zmin = 1e9f;
        for (std::uint32_t v : mouth)
            if (f.c.skin.positions[v].x * float(side) > 0.0f && f.c.skin.positions[v].z < zmin) {
                zmin = f.c.skin.positions[v].z;
                corner = v;
            }
        EXPECT_GT(d[corner].y, 2e-4f) << "side " << side;   // up
        EXPECT_LT(d[corner].z, -2e-4f) << "side " << side;  // back
    }
    // The forehead: skin above the eyes, well above the cheek.
    const std::size_t eye = pelt::find_part(f.anatomy, "organ.eye.L");
    ASSERT_NE(eye, pelt::no_part);
    const glm::vec3 e = f.anatomy.parts[eye].spheres[0].center;
    std::size_t checked = 0;
    float worst = 0.0f;
    for (std::size_t v = 0; v < d.size(); ++v) {
        const glm::vec3 x = f.c.skin.positions[v];
        if (x.y > e.y + 0.03f && x.z > -0.03f) {
            worst = std::max(worst, glm::length(d[v]));
            ++checked;
        }
    }
    EXPECT_GT(checked, 20u);
    EXPECT_LE(worst, 1e-4f) << "forehead moved " << worst * 1000.0f << " mm";
}

TEST(creature_face, au26_opens_the_jaw) {
    face& f = builtin_face();
    ASSERT_TRUE(f.ok);
    const std::vector<glm::vec3> d = displacement(f.c, 26);
    const std::vector<std::uint32_t> mouth = loop_of(f.c, "mouth");
    ASSERT_GT(mouth.size(), 8u);
    // The front of the mouth: the lowest and highest rim vertices near the midline.
    float low = 0.0f, high = 0.0f;
    std::uint32_t lv = mouth[0], hv = mouth[0];
    float ly = 1e9f, hy = -1e9f;
    for (std::uint32_t v : mouth) {
        const glm::vec3 x = f.c.skin.positions[v];
        if (std::fabs(x.x) > 0.012f) continue;
        if (x.y < ly) { ly = x.y; lv = v; }
        if (x.y > hy) { hy = x.y; hv = v; }
    }
    low = d[lv].y;
    high = d[hv].y;
    EXPECT_LT(low, -0.005f) << "the lower lip dropped " << -low * 1000.0f << " mm";
    EXPECT_GT(high, -0.001f) << "the upper lip stays";
    const glm::vec3 gap_rest = f.c.skin.positions[hv] - f.c.skin.positions[lv];
    const glm::vec3 gap_open = gap_rest + d[hv] - d[lv];
    EXPECT_GT(glm::length(gap_open), glm::length(gap_rest) + 0.005f);
}

TEST(creature_face, au45_closes_the_eyelids_without_crossing_the_eyeball) {
    face& f = builtin_face();
    ASSERT_TRUE(f.ok);
    const std::vector<glm::vec3> d = displacement(f.c, 45);
    for (int side = 0; side < 2; ++side) {
        const char* region = side == 0 ? "eye.L" : "eye.R";
        const std::size_t part = pelt::find_part(f.anatomy, side == 0 ? "organ.eye.L" : "organ.eye.R");
        ASSERT_NE(part, pelt::no_part);
        const pelt::sphere eye = f.anatomy.parts[part].spheres[0];
        const std::vector<std::uint32_t> rim = loop_of(f.c, region);
        ASSERT_GT(rim.size(), 6u);
        // Opening height: highest minus lowest rim vertex, at rest and closed.
        float top0 = -1e9f, bot0 = 1e9f, top1 = -1e9f, bot1 = 1e9f;
        for (std::uint32_t v : rim) {
            const glm::vec3 x0 = f.c.skin.positions[v], x1 = x0 + d[v];
            top0 = std::max(top0, x0.y);
            bot0 = std::min(bot0, x0.y);
            top1 = std::max(top1, x1.y);
            bot1 = std::min(bot1, x1.y);
        }
        EXPECT_LT(top1 - bot1, 0.5f * (top0 - bot0)) << region << ": opening " << (top0 - bot0) * 1000.0f << " -> "
                                                      << (top1 - bot1) * 1000.0f << " mm";
        // No skin vertex near the eye ends inside the eyeball.
        for (std::size_t v = 0; v < d.size(); ++v) {
            const glm::vec3 x0 = f.c.skin.positions[v];
            if (glm::length(x0 - eye.center) > 2.5f * eye.radius) continue;
            const float r0 = glm::length(x0 - eye.center), r1 = glm::length(x0 + d[v] - eye.center);
            if (r0 >= eye.radius) {
                EXPECT_GE(r1, eye.radius) << region << " vertex " << v;
            }
        }
    }
}

TEST(creature_face, mirrored_muscles_act_mirror_symmetrically) {
    face& f = builtin_face();
    ASSERT_TRUE(f.ok);
    const std::vector<glm::vec3> d = displacement(f.c, 12);
    const pelt::mirror_plane& plane = f.anatomy.plane;
    float worst = 0.0f, largest = 0.0f;
    const std::size_t welded = f.c.welded_skin().vertex_count();  // the seam copies repeat welded vertices
    for (std::size_t v = 0; v < welded; v += 7) {
        const glm::vec3 m = plane.reflect(f.c.skin.positions[v]);
        std::size_t twin = v;
        float best = 1e9f;
        for (std::size_t w = 0; w < welded; ++w) {
            const float dd = glm::length(f.c.skin.positions[w] - m);
            if (dd < best) {
                best = dd;
                twin = w;
            }
        }
        if (best > 1e-5f) continue;  // no exact twin
        const glm::vec3 dm = plane.reflect(d[v]) - plane.reflect(glm::vec3(0.0f));  // reflect a vector
        worst = std::max(worst, glm::length(dm - d[twin]));
        largest = std::max(largest, glm::length(d[v]));
    }
    EXPECT_GT(largest, 1e-3f);
    EXPECT_LT(worst, 0.02f * largest) << worst;
}

TEST(creature_face, relaxed_face_returns_to_rest) {
    face& f = builtin_face();
    ASSERT_TRUE(f.ok);
    ASSERT_TRUE(f.c.set_action_unit(12, 1.0f).ok());
    ASSERT_TRUE(f.c.settle(10).ok());
    ASSERT_TRUE(f.c.set_action_unit(12, 0.0f).ok());
    ASSERT_TRUE(f.c.settle(200).ok());
    const pelt::vec3_view x = f.c.skin_positions();
    float worst = 0.0f;
    for (std::size_t v = 0; v < x.size(); ++v) worst = std::max(worst, glm::length(x[v] - f.c.skin.positions[v]));
    // Within 0.03 mm: the biaxial skin is 23 um off after 200 steps (the spring
    // network was under 20 um); with the paper's connective tissue
    // (8000 N/m^3) the last microns creep back slowly (21 um after 400).
    EXPECT_LT(worst, 3e-5f) << worst;
}

TEST(creature_face, supported_action_units_and_the_jaw_hinge) {
    face& f = builtin_face();
    ASSERT_TRUE(f.ok);
    // The built-in dog has zygomatics and a jaw, but no corrugator or depressor anguli oris.
    EXPECT_TRUE(f.c.supports_action_unit(12));
    EXPECT_TRUE(f.c.supports_action_unit(26));
    EXPECT_TRUE(f.c.supports_action_unit(45));
    EXPECT_FALSE(f.c.supports_action_unit(4));
    EXPECT_FALSE(f.c.supports_action_unit(15));
    EXPECT_FALSE(f.c.supports_action_unit(99));
    ASSERT_GT(f.c.jaw.angle, 0.0f);
    const int au26 = 26, both[2] = {26, 27}, au12 = 12;
    const float one = 1.0f, ones[2] = {1.0f, 1.0f};
    EXPECT_FLOAT_EQ(f.c.jaw_angle(&au26, &one, 1), 0.6f * f.c.jaw.angle);
    EXPECT_FLOAT_EQ(f.c.jaw_angle(both, ones, 2), f.c.jaw.angle) << "the activation saturates at 1";
    EXPECT_EQ(f.c.jaw_angle(&au12, &one, 1), 0.0f);
    // The skin on the chin turns about the hinge as the hinge says: the
    // displacement of a rigid point there matches the tissue's direction.
    const std::vector<glm::vec3> d = displacement(f.c, 26);
    std::size_t chin = 0;
    float largest = 0.0f;
    for (std::size_t v = 0; v < d.size(); ++v)
        if (glm::length(d[v]) > largest) largest = glm::length(d[chin = v]);
    ASSERT_GT(largest, 0.005f);
    EXPECT_TRUE(f.c.jaw.below(f.c.skin.positions[chin]));
    const glm::vec3 rigid = f.c.jaw.displacement(f.c.skin.positions[chin], f.c.jaw_angle(&au26, &one, 1));
    EXPECT_GT(glm::dot(glm::normalize(rigid), d[chin] / largest), 0.8f);
    // The mouth loop is the cavity's rim (ring 0).
    ASSERT_TRUE(f.c.has_mouth);
    ASSERT_GT(f.c.mouth_loop.size(), 8u);
    for (std::size_t i = 0; i < f.c.mouth_loop.size(); ++i)
        ASSERT_EQ(f.c.mouth_cavity.positions[i], f.c.skin.positions[f.c.mouth_loop[i]]) << i;
}

TEST(creature_face, combined_action_units_are_close_to_the_sum_of_single_ones) {
    face& f = builtin_face();
    ASSERT_TRUE(f.ok);
    // Smile: AU6 at 0.8 and AU12 at 1, settled together, against the sum of
    // the two morph targets at those weights.
    const std::vector<glm::vec3> d6 = displacement(f.c, 6), d12 = displacement(f.c, 12);
    const int aus[2] = {6, 12};
    const float w[2] = {0.8f, 1.0f};
    pelt::vector<glm::vec3> both;
    ASSERT_TRUE(f.c.action_units_displacement(both, aus, w, 2).ok());
    ASSERT_EQ(both.size(), d12.size());
    float largest = 0.0f, worst = 0.0f, sum_w = 0.0f;
    for (std::size_t v = 0; v < both.size(); ++v) {
        const glm::vec3 linear = 0.8f * d6[v] + d12[v];
        largest = std::max(largest, glm::length(both[v]));
        worst = std::max(worst, glm::length(both[v] - linear));
        sum_w += glm::length(both[v] - d12[v]);
    }
    EXPECT_GT(largest, 1e-3f);
    EXPECT_GT(sum_w, 0.0f) << "AU6 adds to AU12";
    EXPECT_LT(worst, 0.25f * largest) << "linear-combination error " << worst * 1000.0f << " mm of " << largest * 1000.0f;
    // Bad lists are errors, and the tissue is left at rest.
    const int bad[2] = {12, 99};
    const float too_much[2] = {1.0f, 1.5f};
    EXPECT_FALSE(f.c.action_units_displacement(both, bad, w, 2).ok());
    EXPECT_FALSE(f.c.action_units_displacement(both, aus, too_much, 2).ok());
    EXPECT_FALSE(f.c.action_units_displacement(both, nullptr, w, 2).ok());
    const pelt::vec3_view x = f.c.skin_positions();
    for (std::size_t v = 0; v < x.size(); ++v) ASSERT_EQ(x[v], f.c.skin.positions[v]) << v;
}

TEST(creature_face, aged_face_shape_hollows_the_cheeks_lowers_the_nose_and_returns_to_rest) {
    face& f = builtin_face();
    ASSERT_TRUE(f.ok);
    pelt::creature& c = f.c;
    const pelt::mesh& welded = c.welded_skin();
    ASSERT_EQ(c.report.aged_features, 5u);  // two cheeks, two jowls, the nose tip
    ASSERT_EQ(c.aged_offset.size(), welded.vertex_count());
    ASSERT_EQ(c.age(), 0.0f);
    const std::vector<glm::vec3> au12 = displacement(c, 12);  // leaves the tissue at rest
    std::vector<glm::vec3> young(c.skin.vertex_count()), young_lips(c.lip_positions.begin(), c.lip_positions.end());
    for (std::size_t v = 0; v < young.size(); ++v) young[v] = c.skin_positions()[v];

    ASSERT_TRUE(c.set_age(1.0f).ok());
    EXPECT_EQ(c.age(), 1.0f);
    if (c.has_wrinkles) {
        EXPECT_EQ(c.wrinkles.age(), 1.0f);
    }
    // Every skin vertex (seam copies too) moved by its welded vertex's offset.
    for (std::size_t v = 0; v < young.size(); ++v)
        ASSERT_LT(glm::length(c.skin_positions()[v] - young[v] - c.aged_offset[c.welded_index(v)]), 1e-6f) << v;
    // Mean moves by region: the cheeks sink (against their normals), the nose drops.
    auto mean_of = [&](const char* region, bool along_normal) {
        const pelt::region_id id = c.find_region(region);
        double sum = 0.0;
        std::size_t n = 0;
        for (std::size_t v = 0; v < welded.vertex_count(); ++v)
            if (welded.regions[v] == id) {
                sum += along_normal ? glm::dot(c.aged_offset[v], welded.normals[v]) : c.aged_offset[v].y;
                ++n;
            }
        EXPECT_GT(n, 5u) << region;
        return n ? sum / double(n) : 0.0;
    };
    EXPECT_LT(mean_of("cheek", true), -1e-3);  // over a millimetre inward
    EXPECT_LT(mean_of("nose", false), -1e-3);  // and down
    // The forehead and the crown keep their shape.
    const std::size_t eye = pelt::find_part(f.anatomy, "organ.eye.L");
    ASSERT_NE(eye, pelt::no_part);
    const glm::vec3 e = f.anatomy.parts[eye].spheres[0].center;
    std::size_t still = 0;
    for (std::size_t v = 0; v < welded.vertex_count(); ++v)
        if (welded.positions[v].y > e.y + 0.03f) {
            ASSERT_EQ(c.aged_offset[v], glm::vec3(0.0f)) << v;
            ++still;
        }
    EXPECT_GT(still, 20u);
    // The sunken cheeks stay out of the eyeballs.
    for (int k = 0; k < 2; ++k) {
        if (c.eyes[k].radius <= 0.0f) continue;
        for (std::size_t v = 0; v < young.size(); ++v)
            if (glm::length(young[v] - c.eyes[k].center) >= c.eyes[k].radius) {
                ASSERT_GE(glm::length(c.skin_positions()[v] - c.eyes[k].center), c.eyes[k].radius) << k << " " << v;
            }
    }
    // The lips follow the sagging mouth corners.
    if (c.has_lips) {
        ASSERT_EQ(c.lip_positions.size(), young_lips.size());
        float lowest = 0.0f;
        for (std::size_t i = 0; i < young_lips.size(); ++i) lowest = std::min(lowest, c.lip_positions[i].y - young_lips[i].y);
        EXPECT_LT(lowest, -5e-4f);
    }
    // The morph targets are the tissue's alone: the same at any age.
    const std::vector<glm::vec3> au12_old = displacement(c, 12);
    ASSERT_EQ(au12_old.size(), au12.size());
    for (std::size_t v = 0; v < au12.size(); ++v) ASSERT_EQ(au12_old[v], au12[v]) << v;
    for (std::size_t v = 0; v < young.size(); ++v)
        ASSERT_LT(glm::length(c.skin_positions()[v] - young[v] - c.aged_offset[c.welded_index(v)]), 1e-6f) << v;

    // A bad age changes nothing; age 0 is the young face again, bit for bit.
    EXPECT_FALSE(c.set_age(std::nanf("")).ok());
    EXPECT_FALSE(c.set_age(1.5f).ok());
    EXPECT_FALSE(c.set_age(-0.1f).ok());
    EXPECT_EQ(c.age(), 1.0f);
    ASSERT_TRUE(c.set_age(0.0f).ok());
    for (std::size_t v = 0; v < young.size(); ++v) ASSERT_EQ(c.skin_positions()[v], young[v]) << v;
    for (std::size_t i = 0; i < young_lips.size(); ++i) ASSERT_EQ(c.lip_positions[i], young_lips[i]) << i;
}

TEST(creature_face, bad_input_gives_a_status_and_changes_nothing) {
    face& f = builtin_face();
    ASSERT_TRUE(f.ok);
    ASSERT_TRUE(f.c.set_action_unit(26, 0.5f).ok());
    ASSERT_TRUE(f.c.settle(5).ok());
    std::vector<glm::vec3> before(f.c.skin.vertex_count());
    for (std::size_t v = 0; v < before.size(); ++v) before[v] = f.c.skin_positions()[v];
    EXPECT_FALSE(f.c.set_action_unit(99, 0.5f).ok());
    EXPECT_FALSE(f.c.set_action_unit(12, 1.5f).ok());
    EXPECT_FALSE(f.c.set_action_unit(12, -0.1f).ok());
    EXPECT_FALSE(f.c.set_action_unit(12, std::nanf("")).ok());
    EXPECT_FALSE(f.c.update(std::nanf("")).ok());
    EXPECT_FALSE(f.c.update(-1.0f).ok());
    pelt::vector<glm::vec3> d;
    EXPECT_FALSE(f.c.action_unit_displacement(d, 99).ok());
    EXPECT_TRUE(d.empty());
    EXPECT_EQ(f.c.tissue.action_units().intensity(12), 0.0f);
    EXPECT_EQ(f.c.tissue.action_units().intensity(26), 0.5f);
    for (std::size_t v = 0; v < before.size(); ++v) ASSERT_EQ(f.c.skin_positions()[v], before[v]) << v;
    ASSERT_TRUE(f.c.set_action_unit(26, 0.0f).ok());

    // A muscle sheet with a NaN or degenerate control grid.
    pelt::anatomy a = f.anatomy;
    a.muscles[0].control[3].x = std::nanf("");
    pelt::creature c2 = pelt::creature();
    c2.skin = f.c.welded_skin();
    c2.region_names = f.c.region_names;
    pelt::status s = pelt::grow_creature_tissue(c2, a, pelt::creature_options{});
    EXPECT_FALSE(s.ok());
    EXPECT_FALSE(c2.has_tissue);
    a.muscles[0].control.assign(a.muscles[0].control.size(), glm::vec3(0.01f, 0.02f, 0.03f));
    s = pelt::grow_creature_tissue(c2, a, pelt::creature_options{});
    EXPECT_FALSE(s.ok());
    EXPECT_NE(std::string(s.message()).find("degenerate"), std::string::npos) << s.message();
    EXPECT_FALSE(c2.has_tissue);
}

TEST(muscle_sheet, design_operations) {
    face& f = builtin_face();
    ASSERT_TRUE(f.ok);
    const pelt::muscle_sheet* zyg = nullptr;
    for (const pelt::muscle_sheet& m : f.anatomy.muscles)
        if (m.name == "zygomaticus_major.L") zyg = &m;
    ASSERT_NE(zyg, nullptr);
    // Symmetry copy: twice is the identity; once reflects every patch point.
    pelt::muscle_sheet r, rr;
    ASSERT_TRUE(pelt::mirror_muscle_sheet(r, *zyg, f.anatomy.plane, "zygomaticus_major.R").ok());
    ASSERT_TRUE(pelt::mirror_muscle_sheet(rr, r, f.anatomy.plane, "zygomaticus_major.L").ok());
    for (std::size_t k = 0; k < zyg->control.size(); ++k) EXPECT_LT(glm::length(rr.control[k] - zyg->control[k]), 1e-7f);
    for (double u : {0.1, 0.5, 0.9})
        for (double v : {0.0, 0.3, 1.0}) {
            const glm::vec3 p = *pelt::muscle_sheet_point(*zyg, u, v);
            const glm::vec3 q = *pelt::muscle_sheet_point(r, u, 1.0 - v);
            EXPECT_LT(glm::length(f.anatomy.plane.reflect(p) - q), 1e-6f);
        }
    // Sub-muscle: its corners are the parent's points at the range's corners.
    pelt::muscle_sheet sub;
    ASSERT_TRUE(pelt::sub_muscle_sheet(sub, *zyg, 0.2f, 0.8f, 0.0f, 0.5f, 6, 4, "zyg.sub").ok());
    EXPECT_LT(glm::length(*pelt::muscle_sheet_point(sub, 0.0, 0.0) - *pelt::muscle_sheet_point(*zyg, 0.2, 0.0)), 1e-6f);
    EXPECT_LT(glm::length(*pelt::muscle_sheet_point(sub, 1.0, 1.0) - *pelt::muscle_sheet_point(*zyg, 0.8, 0.5)), 1e-6f);
    EXPECT_FALSE(pelt::sub_muscle_sheet(sub, *zyg, 0.8f, 0.2f, 0.0f, 1.0f, 4, 4, "bad").ok());
    // Key points picked on the skin: the sheet's centre fibre lies `offset` under it.
    glm::vec3 keys[3];
    for (int k = 0; k < 3; ++k) {
        const glm::vec3 target = *pelt::muscle_sheet_point(*zyg, 0.5 * k, 0.5);
        float best = 1e9f;
        for (const glm::vec3& x : f.c.skin.positions)
            if (glm::length(x - target) < best) {
                best = glm::length(x - target);
                keys[k] = x;
            }
    }
    pelt::muscle_sheet k;
    pelt::muscle_design_options o;
    o.offset = 0.003f;
    ASSERT_TRUE(pelt::muscle_sheet_from_key_points(k, f.c.skin, keys, 3, o).ok());
    EXPECT_NEAR(glm::length(*pelt::muscle_sheet_point(k, 0.0, 0.5) - keys[0]), 0.003f, 2e-4f);
    EXPECT_NEAR(glm::length(*pelt::muscle_sheet_point(k, 1.0, 0.5) - keys[2]), 0.003f, 2e-4f);
    const glm::vec3 nan_keys[2] = {glm::vec3(std::nanf("")), glm::vec3(0.0f)};
    EXPECT_FALSE(pelt::muscle_sheet_from_key_points(k, f.c.skin, nan_keys, 2, o).ok());
    // Potential wrinkle lines run across the fibres.
    pelt::vector<glm::vec3> lines;
    ASSERT_TRUE(pelt::potential_wrinkle_lines(lines, *zyg, 1, 5, 0.5f, 0.5f).ok());
    const glm::vec3 fibre = *pelt::muscle_sheet_point(*zyg, 0.6, 0.5) - *pelt::muscle_sheet_point(*zyg, 0.4, 0.5);
    const glm::vec3 across = lines[4] - lines[0];
    EXPECT_LT(std::fabs(glm::dot(glm::normalize(fibre), glm::normalize(across))), 0.2f);
}

}  // namespace
