#include "pelt/wrinkles/runtime.hpp"

#include "pelt/core/mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

constexpr std::uint32_t W = 256, H = 256;

// A face-like layout: forehead (AU1, AU2), brows (AU4), nasolabial (AU12).
struct scene {
    pelt::image_rgba8 base;
    std::vector<glm::vec2> pts;
    std::vector<pelt::runtime_furrow> furrows;
    std::vector<pelt::texture_region> regions;
    std::vector<std::uint32_t> forehead{0}, brows{1};
    std::vector<pelt::au_furrow> au12;
    std::vector<pelt::action_unit_binding> table;
    pelt::runtime_setup setup;

    scene() {
        EXPECT_TRUE(pelt::resize_image(base, W, H, 4, std::uint8_t(0)).ok());
        for (std::uint32_t y = 0; y < H; ++y)
            for (std::uint32_t x = 0; x < W; ++x) {
                std::uint8_t* p = base.at(x, y);
                p[0] = std::uint8_t(200 + (x * 7 + y * 3) % 40);
                p[1] = std::uint8_t(150 + (x * 5 + y * 11) % 30);
                p[2] = 130;
                p[3] = 255;
            }
        regions = {{"forehead", {0, 0, 256, 80}}, {"brows", {60, 80, 196, 120}}, {"cheeks", {0, 120, 256, 256}}};
        pts.reserve(64);
        auto add = [&](std::initializer_list<glm::vec2> p, std::uint32_t region, float band) {
            const std::size_t first = pts.size();
            for (auto q : p) pts.push_back(q);
            pelt::runtime_furrow f;
            f.points = pts.data() + first;
            f.point_count = p.size();
            f.params.band = band;
            f.params.depth = 2.0f;
            f.params.seed = furrows.size() + 1;
            f.region = region;
            furrows.push_back(f);
        };
        add({{0.15f, 0.10f}, {0.5f, 0.08f}, {0.85f, 0.11f}}, 0, 0.04f);   // 0 forehead
        add({{0.12f, 0.20f}, {0.5f, 0.18f}, {0.88f, 0.21f}}, 0, 0.04f);   // 1 forehead
        add({{0.42f, 0.34f}, {0.44f, 0.42f}}, 1, 0.03f);                  // 2 brows (glabella)
        add({{0.58f, 0.34f}, {0.56f, 0.42f}}, 1, 0.03f);                  // 3 brows
        add({{0.35f, 0.55f}, {0.30f, 0.68f}, {0.27f, 0.80f}}, 2, 0.05f);  // 4 nasolabial L
        add({{0.65f, 0.55f}, {0.70f, 0.68f}, {0.73f, 0.80f}}, 2, 0.05f);  // 5 nasolabial R
        furrows[4].rest = 0.3f;  // a permanent fold
        au12 = {{4, 1.0f}, {5, 0.8f}};
        table = {{1, forehead.data(), 1, nullptr, 0}, {4, brows.data(), 1, nullptr, 0},
                 {12, nullptr, 0, au12.data(), au12.size()}};
        setup.base_color = &base;
        setup.furrows = furrows.data();
        setup.furrow_count = furrows.size();
        setup.regions = regions.data();
        setup.region_count = regions.size();
        setup.action_units = table.data();
        setup.action_unit_count = table.size();
    }
};

bool same_outputs(const pelt::wrinkle_runtime& a, const pelt::wrinkle_runtime& b) {
    return a.color().pixels == b.color().pixels && a.normal_map().pixels == b.normal_map().pixels &&
           std::memcmp(a.height().pixels.data(), b.height().pixels.data(), a.height().pixels.size() * 4) == 0;
}

bool in_rects(const pelt::vector<pelt::pixel_rect>& rects, std::uint32_t x, std::uint32_t y) {
    for (const auto& r : rects)
        if (r.contains(x, y)) return true;
    return false;
}

}  // namespace

TEST(runtime, facs_table) {
    EXPECT_STREQ(pelt::action_unit_name(1), "Inner Brow Raiser");
    EXPECT_STREQ(pelt::action_unit_name(12), "Lip Corner Puller");
    EXPECT_STREQ(pelt::action_unit_name(26), "Jaw Drop");
    EXPECT_EQ(pelt::action_unit_name(3), nullptr);
    std::size_t n = 0;
    const auto* t = pelt::facs_action_units(&n);
    EXPECT_GE(n, 12u);
    for (std::size_t i = 1; i < n; ++i) EXPECT_LT(t[i - 1].number, t[i].number);
}

TEST(runtime, depth_follows_action_unit_intensity) {
    scene s;
    auto rt = pelt::wrinkle_runtime::create(s.setup);
    ASSERT_TRUE(rt) << rt.error().message();
    EXPECT_EQ(rt->furrow_depth(0), 0.0f);
    EXPECT_NEAR(rt->furrow_depth(4), 0.6f, 1e-3f);  // rest 0.3 * depth 2
    float last = 0.0f;
    for (float i = 0.1f; i <= 1.0f; i += 0.1f) {
        ASSERT_TRUE(rt->set_action_unit(1, i).ok());
        ASSERT_TRUE(rt->update(0.0f).ok());
        EXPECT_NEAR(rt->furrow_depth(0), 2.0f * i, 1e-3f);
        EXPECT_GT(rt->furrow_depth(0), last);
        last = rt->furrow_depth(0);
        EXPECT_EQ(rt->furrow_depth(2), 0.0f);  // AU4's furrows stay flat
    }
    ASSERT_TRUE(rt->set_action_unit(12, 0.5f).ok());
    ASSERT_TRUE(rt->update(0.0f).ok());
    EXPECT_NEAR(rt->furrow_depth(4), 2.0f * (0.3f + 0.5f), 1e-3f);
    EXPECT_NEAR(rt->furrow_depth(5), 2.0f * (0.8f * 0.5f), 1e-3f);
    // Deeper furrows darken the color map in the groove.
    const std::uint32_t gx = std::uint32_t(0.5f * W), gy = std::uint32_t(0.08f * H);
    EXPECT_LT(rt->height().at(gx, gy), -1.5f);
}

TEST(runtime, incremental_update_equals_full_recompute_bit_exactly) {
    scene s;
    s.setup.params.aging.age = 0.4f;
    auto rt = pelt::wrinkle_runtime::create(s.setup);
    ASSERT_TRUE(rt) << rt.error().message();
    for (int frame = 0; frame < 40; ++frame) {
        const float t = frame * 0.1f;
        ASSERT_TRUE(rt->set_action_unit(1, 0.5f + 0.5f * std::sin(t)).ok());
        ASSERT_TRUE(rt->set_action_unit(4, frame % 7 < 3 ? 0.8f : 0.0f).ok());
        ASSERT_TRUE(rt->set_action_unit(12, frame > 20 ? 0.3f : 0.0f).ok());
        ASSERT_TRUE(rt->update(1.0f / 30.0f).ok());
        if (frame % 5 == 0 || frame == 39) {
            pelt::wrinkle_runtime full = *rt;
            full.recompute_all();
            ASSERT_TRUE(same_outputs(*rt, full)) << "frame " << frame;
        }
    }
}

TEST(runtime, untouched_regions_are_not_rewritten_and_dirty_rects_are_exact) {
    scene s;
    auto rt = pelt::wrinkle_runtime::create(s.setup);
    ASSERT_TRUE(rt);
    // No change: nothing to upload.
    ASSERT_TRUE(rt->update(0.016f).ok());
    EXPECT_TRUE(rt->dirty_rects().empty());
    // Only AU4 (brows): every dirty rect lies in tiles of furrows 2 and 3 and nowhere near the forehead
    // or cheeks; every changed texel is inside a dirty rect; texels outside are byte-identical.
    pelt::vector<std::uint8_t> before = rt->color().pixels;
    pelt::vector<float> hbefore = rt->height().pixels;
    ASSERT_TRUE(rt->set_action_unit(4, 1.0f).ok());
    ASSERT_TRUE(rt->update(0.016f).ok());
    const auto& rects = rt->dirty_rects();
    ASSERT_FALSE(rects.empty());
    const std::uint32_t ts = rt->tile_size();
    pelt::pixel_rect tiles_of_brows{UINT32_MAX, UINT32_MAX, 0, 0};
    for (std::uint32_t f : {2u, 3u}) {
        const auto r = rt->furrow_rect(f);
        tiles_of_brows.x0 = std::min(tiles_of_brows.x0, r.x0 / ts * ts);
        tiles_of_brows.y0 = std::min(tiles_of_brows.y0, r.y0 / ts * ts);
        tiles_of_brows.x1 = std::max(tiles_of_brows.x1, (r.x1 + ts - 1) / ts * ts);
        tiles_of_brows.y1 = std::max(tiles_of_brows.y1, (r.y1 + ts - 1) / ts * ts);
    }
    std::size_t area = 0;
    for (const auto& r : rects) {
        EXPECT_GE(r.x0, tiles_of_brows.x0);
        EXPECT_GE(r.y0, tiles_of_brows.y0);
        EXPECT_LE(r.x1, tiles_of_brows.x1);
        EXPECT_LE(r.y1, tiles_of_brows.y1);
        EXPECT_EQ(r.x0 % ts, 0u);
        EXPECT_EQ(r.y0 % ts, 0u);
        area += std::size_t(r.width()) * r.height();
        for (const auto& q : rects) EXPECT_TRUE(&q == &r || !q.overlaps(r));  // disjoint
    }
    EXPECT_LT(area, std::size_t(W) * H / 8);
    std::size_t changed = 0;
    for (std::uint32_t y = 0; y < H; ++y)
        for (std::uint32_t x = 0; x < W; ++x) {
            const std::size_t i = (std::size_t(y) * W + x) * 4;
            const bool diff = std::memcmp(&before[i], &rt->color().pixels[i], 4) != 0 ||
                              hbefore[i / 4] != rt->height().pixels[i / 4];
            changed += diff;
            if (diff) {
                EXPECT_TRUE(in_rects(rects, x, y)) << x << "," << y;
            }
        }
    EXPECT_GT(changed, 50u);
    // Every reported tile really holds a changed texel of one of the changed furrows' stencils
    // (tight: no tile is reported that no brow furrow touches).
    for (const auto& r : rects)
        for (std::uint32_t ty = r.y0; ty < r.y1; ty += ts)
            for (std::uint32_t tx = r.x0; tx < r.x1; tx += ts) {
                bool touched = false;
                for (std::uint32_t f : {2u, 3u})
                    for (std::uint32_t y = ty > 0 ? ty - 1 : 0; y < std::min(H, ty + ts + 1) && !touched; ++y)
                        for (std::uint32_t x = tx > 0 ? tx - 1 : 0; x < std::min(W, tx + ts + 1) && !touched; ++x)
                            touched = rt->stamp(f).at(x, y) != 0.0f;
                EXPECT_TRUE(touched) << tx << "," << ty;
            }
}

TEST(runtime, plastic_age_depth_grows_with_load_duration_and_stays) {
    scene s;
    s.setup.params.aging.plastic_rate = 0.05f;
    s.setup.params.aging.yield = 0.1f;
    s.setup.params.aging.age = 0.5f;
    s.setup.params.aging.age_depth = 0.0f;
    auto a = pelt::wrinkle_runtime::create(s.setup);
    auto b = pelt::wrinkle_runtime::create(s.setup);
    ASSERT_TRUE(a && b);
    auto hold = [](pelt::wrinkle_runtime& rt, float seconds) {
        EXPECT_TRUE(rt.set_action_unit(1, 1.0f).ok());
        for (int i = 0; i < int(seconds * 30 + 0.5f); ++i) EXPECT_TRUE(rt.update(1.0f / 30.0f).ok());
        EXPECT_TRUE(rt.set_action_unit(1, 0.0f).ok());
        EXPECT_TRUE(rt.update(1.0f / 30.0f).ok());
    };
    hold(*a, 1.0f);
    hold(*b, 3.0f);
    // Linear model: plastic = rate * (1 + age * gain) * (load - yield) * duration.
    const float rate = 0.05f * (1.0f + 0.5f * 4.0f) * 0.9f;
    EXPECT_NEAR(a->furrow_plastic(0), rate * 1.0f, 1e-3f);
    EXPECT_NEAR(b->furrow_plastic(0), rate * 3.0f, 1e-3f);
    EXPECT_GT(b->furrow_depth(0), a->furrow_depth(0));
    EXPECT_GT(a->furrow_depth(0), 0.0f);
    // Gone load: the depth stays (permanent), and AU4's furrows were never loaded.
    const float kept = b->furrow_depth(0);
    for (int i = 0; i < 100; ++i) ASSERT_TRUE(b->update(0.1f).ok());
    EXPECT_EQ(b->furrow_depth(0), kept);
    EXPECT_NEAR(kept, 2.0f * rate * 3.0f, 2e-3f);
    EXPECT_EQ(b->furrow_plastic(2), 0.0f);
    // Loads below the yield leave nothing.
    ASSERT_TRUE(a->set_action_unit(4, 0.05f).ok());
    for (int i = 0; i < 30; ++i) ASSERT_TRUE(a->update(0.1f).ok());
    EXPECT_EQ(a->furrow_plastic(2), 0.0f);
    // Older skin flows faster.
    EXPECT_GT(pelt::plastic_step(0.0f, 1.0f, 1.0f, {1.0f}), pelt::plastic_step(0.0f, 1.0f, 1.0f, {0.0f}));
    // Age alone deepens furrows.
    auto c = pelt::wrinkle_runtime::create(s.setup);
    ASSERT_TRUE(c);
    s.setup.params.aging.age_depth = 0.5f;
    auto d = pelt::wrinkle_runtime::create(s.setup);
    ASSERT_TRUE(d && d->set_age(1.0f).ok() && d->update(0.0f).ok());
    EXPECT_NEAR(d->furrow_depth(0), 2.0f * 0.5f, 1e-3f);
}

namespace {
struct counting_heap {
    std::size_t allocations = 0;
    static void* allocate(std::size_t size, std::size_t alignment, void* user) {
        ++static_cast<counting_heap*>(user)->allocations;
        const std::size_t a = alignment < sizeof(void*) ? sizeof(void*) : alignment;
        return std::aligned_alloc(a, (size + a - 1) / a * a);
    }
    static void deallocate(void* p, std::size_t, std::size_t, void*) { std::free(p); }
};

pelt::mesh face_grid(int n) {
    pelt::mesh m;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const float u = float(i) / n, v = float(j) / n;
            m.positions.push_back({u, -v, 0.1f * std::cos(2 * u)});
            m.uvs.push_back({u, v});
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            for (std::uint32_t x : {a, c, d, a, d, b}) m.indices.push_back(x);
        }
    return m;
}
}  // namespace

TEST(runtime, no_allocation_per_frame) {
    counting_heap heap;
    pelt::allocator table{&counting_heap::allocate, &counting_heap::deallocate, &heap};
    pelt::context ctx;
    ctx.alloc = &table;
    scene s;
    pelt::mesh m = face_grid(40);
    s.setup.rest_mesh = pelt::view_of(m);
    for (auto drive : {pelt::wrinkle_drive::action_units, pelt::wrinkle_drive::strain}) {
        s.setup.params.drive = drive;
        auto rt = pelt::wrinkle_runtime::create(s.setup, ctx);
        ASSERT_TRUE(rt) << rt.error().message();
        EXPECT_GT(heap.allocations, 0u);
        std::vector<glm::vec3> cur(m.positions.begin(), m.positions.end());
        const auto view = *pelt::vec3_view::make(cur.data(), cur.size());
        const std::size_t before = heap.allocations;
        for (int frame = 0; frame < 60; ++frame) {
            ASSERT_TRUE(rt->set_action_unit(1, 0.5f + 0.5f * std::sin(frame * 0.2f)).ok());
            ASSERT_TRUE(rt->set_action_unit(12, frame % 2 ? 1.0f : 0.2f).ok());
            for (std::size_t i = 0; i < cur.size(); ++i)
                cur[i].x = m.positions[i].x * (1.0f - 0.2f * std::sin(frame * 0.1f) * (m.positions[i].y > -0.3f));
            ASSERT_TRUE(rt->update(1.0f / 60.0f, view).ok());
        }
        rt->recompute_all();
        EXPECT_EQ(heap.allocations, before);
    }
}

TEST(runtime, compressed_region_deepens_only_its_own_furrows) {
    scene s;
    pelt::mesh m = face_grid(48);
    s.setup.rest_mesh = pelt::view_of(m);
    s.setup.params.drive = pelt::wrinkle_drive::strain;
    auto rt = pelt::wrinkle_runtime::create(s.setup);
    ASSERT_TRUE(rt) << rt.error().message();
    std::vector<glm::vec3> cur(m.positions.begin(), m.positions.end());
    // Squeeze the forehead vertically (v < 0.3): forehead furrows run along u, so they are
    // compressed across; the cheeks (v > 0.5) are untouched.
    for (std::size_t i = 0; i < cur.size(); ++i) {
        const float v = m.uvs[i].y;
        const float vv = v < 0.3f ? 0.7f * v : v - 0.09f;
        cur[i].y = -vv;
    }
    ASSERT_TRUE(rt->update(0.0f, *pelt::vec3_view::make(cur.data(), cur.size())).ok());
    EXPECT_NEAR(rt->furrow_load(0), 0.3f / 0.2f, 0.05f);
    EXPECT_NEAR(rt->furrow_load(1), 0.3f / 0.2f, 0.05f);
    EXPECT_GT(rt->furrow_depth(0), 2.5f);
    for (std::size_t f = 2; f < rt->furrow_count(); ++f) EXPECT_NEAR(rt->furrow_load(f), 0.0f, 1e-3f) << f;
    EXPECT_EQ(rt->furrow_depth(5), 0.0f);
    // Squeezing along the furrows (u) does not fold them.
    for (std::size_t i = 0; i < cur.size(); ++i) cur[i] = glm::vec3(0.7f * m.positions[i].x, m.positions[i].y, m.positions[i].z);
    ASSERT_TRUE(rt->update(0.0f, *pelt::vec3_view::make(cur.data(), cur.size())).ok());
    EXPECT_NEAR(rt->furrow_load(0), 0.0f, 0.05f);
    EXPECT_GT(rt->furrow_load(2), 0.5f);  // the glabella lines run along v: squeezed across
    // Wrong position count.
    EXPECT_EQ(rt->update(0.0f, *pelt::vec3_view::make(cur.data(), 10)).code(), pelt::errc::invalid_argument);
}

TEST(runtime, bad_input) {
    {
        scene s;
        auto rt = pelt::wrinkle_runtime::create(s.setup);
        ASSERT_TRUE(rt);
        auto st = rt->set_action_unit(3, 0.5f);
        EXPECT_EQ(st.code(), pelt::errc::invalid_argument);
        EXPECT_NE(std::strstr(st.message(), "unknown action unit AU3"), nullptr);
        EXPECT_TRUE(rt->set_action_unit(26, 0.5f).ok());  // known, unbound: ignored
        EXPECT_FALSE(rt->set_action_unit(1, 1.5f).ok());
        EXPECT_FALSE(rt->set_action_unit(1, std::nanf("")).ok());
        EXPECT_FALSE(rt->update(-1.0f).ok());
        EXPECT_FALSE(rt->set_age(2.0f).ok());
    }
    {  // unknown action unit in the table
        scene s;
        s.table[1].au = 3;
        auto rt = pelt::wrinkle_runtime::create(s.setup);
        ASSERT_FALSE(rt);
        EXPECT_NE(std::strstr(rt.error().message(), "AU3"), nullptr);
    }
    {  // zero-size texture
        scene s;
        pelt::image_rgba8 empty;
        s.setup.base_color = &empty;
        auto rt = pelt::wrinkle_runtime::create(s.setup);
        ASSERT_FALSE(rt);
        EXPECT_EQ(rt.error().code(), pelt::errc::invalid_argument);
    }
    {  // furrow point outside UV
        scene s;
        s.pts[1] = {1.3f, 0.5f};
        auto rt = pelt::wrinkle_runtime::create(s.setup);
        ASSERT_FALSE(rt);
        EXPECT_NE(std::strstr(rt.error().message(), "furrow 0"), nullptr);
        EXPECT_NE(std::strstr(rt.error().message(), "outside the UV range"), nullptr);
    }
    {  // strain drive with a mesh without UVs, or no mesh
        scene s;
        s.setup.params.drive = pelt::wrinkle_drive::strain;
        EXPECT_FALSE(pelt::wrinkle_runtime::create(s.setup));
        pelt::mesh m = face_grid(8);
        m.uvs.clear();
        s.setup.rest_mesh = pelt::view_of(m);
        auto rt = pelt::wrinkle_runtime::create(s.setup);
        ASSERT_FALSE(rt);
        EXPECT_EQ(rt.error().code(), pelt::errc::invalid_mesh);
    }
    {  // bad region / furrow references, duplicate AU
        scene s;
        s.furrows[0].region = 9;
        EXPECT_FALSE(pelt::wrinkle_runtime::create(s.setup));
        scene t;
        t.au12[0].furrow = 99;
        EXPECT_FALSE(pelt::wrinkle_runtime::create(t.setup));
        scene u;
        u.table[2].au = 1;
        EXPECT_FALSE(pelt::wrinkle_runtime::create(u.setup));
        scene v;
        v.regions[0].rect = {0, 0, 300, 10};
        EXPECT_FALSE(pelt::wrinkle_runtime::create(v.setup));
    }
}
