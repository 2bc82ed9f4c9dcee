// Every public stage allocates only through the context it is given: global
// operator new is replaced in this binary by a counting one, and each stage
// runs between two reads of the counter with a context whose allocator counts
// separately (and must see the stage's memory).
#include <pelt/creature.hpp>
#include <pelt/pelt.hpp>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <new>

namespace {
// Counted only while `armed`, so GoogleTest's own allocations do not count.
bool armed = false;
std::size_t global_news = 0;

void* counted_new(std::size_t size, std::size_t alignment = 0) {
    if (armed) ++global_news;
    if (size == 0) size = 1;
    if (alignment > alignof(std::max_align_t)) return std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
    return std::malloc(size);
}
}  // namespace

void* operator new(std::size_t size) {
    void* p = counted_new(size);
    if (!p) std::abort();
    return p;
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return counted_new(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return counted_new(size); }
void* operator new(std::size_t size, std::align_val_t a) {
    void* p = counted_new(size, static_cast<std::size_t>(a));
    if (!p) std::abort();
    return p;
}
void* operator new[](std::size_t size, std::align_val_t a) { return operator new(size, a); }
void* operator new(std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
    return counted_new(size, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
    return counted_new(size, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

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

void two_chunks_at_a_time(void*, std::size_t chunks, void (*task)(void*, std::size_t), void* data) {
    for (std::size_t c = 0; c < chunks; c += 2) {
        if (c + 1 < chunks) task(data, c + 1);
        task(data, c);
    }
}

class allocation : public ::testing::Test {
protected:
    counting_heap heap;
    pelt::allocator table{&counting_heap::allocate, &counting_heap::deallocate, &heap};
    pelt::context ctx;
    allocation() {
        ctx.alloc = &table;
        ctx.jobs.parallel_for = &two_chunks_at_a_time;
    }

    // Runs `stage` with the counter armed; the stage's results are destroyed
    // inside the window too (a destructor must not free into the wrong heap).
    template <class Stage>
    void expect_context_only(const char* name, Stage&& stage) {
        const std::size_t before = heap.allocations;
        global_news = 0;
        armed = true;
        stage();
        armed = false;
        EXPECT_EQ(global_news, 0u) << name << " called global operator new " << global_news << " times";
        EXPECT_GT(heap.allocations, before) << name << " allocated nothing through the context";
    }
};

TEST_F(allocation, the_allocator_follows_moves_and_copies) {
    expect_context_only("vector move assignment", [&] {
        pelt::vector<int> v;
        v = ctx.make_vector<int>(100, 1);
        v.push_back(2);  // reallocates through the context, not the global heap
        pelt::vector<int> w;
        w = v;
        w.resize(1000);
        EXPECT_EQ(w.get_allocator(), ctx.allocator_for<int>());
        pelt::vector<int> x;
        std::swap(x, w);
        x.resize(2000);
    });
}

TEST_F(allocation, the_whole_creature_pipeline) {
    pelt::creature_params cp;
    expect_context_only("pipeline", [&] {
        pelt::anatomy a(ctx);
        expect_context_only("make_builtin_creature", [&] {
            auto r = pelt::make_builtin_creature(cp, ctx);
            ASSERT_TRUE(r.has_value()) << r.error().message();
            a = std::move(*r);
        });
        EXPECT_EQ(pelt::validate(a).ok(), true);
        pelt::skin_recipe recipe(ctx);
        expect_context_only("builtin_creature_recipe", [&] { recipe = pelt::builtin_creature_recipe(cp, ctx); });

        pelt::mesh skin(ctx);
        pelt::vector<pelt::name_string> region_names(ctx.allocator_for<pelt::name_string>());
        expect_context_only("build_skin", [&] {
            pelt::skin_options so;
            so.subdivision_levels = 1;
            auto s = pelt::build_skin(a, recipe, so, ctx);
            ASSERT_TRUE(s.has_value()) << s.error().message();
            skin = std::move(s->mesh);
            region_names = std::move(s->region_names);
        });
        ASSERT_GT(skin.vertex_count(), 0u);
        expect_context_only("build_anatomy_bvh", [&] {
            auto b = pelt::build_anatomy_bvh(a, ctx);
            ASSERT_TRUE(b.has_value()) << b.error().message();
        });
        expect_context_only("warm_towel_fit", [&] {
            pelt::warm_towel_options wo;
            wo.max_iterations = 12;
            auto r = pelt::warm_towel_fit(skin, a, wo, ctx);
            ASSERT_TRUE(r.has_value()) << r.error().message();
        });
        expect_context_only("compute_vertex_normals", [&] {
            pelt::mesh copy = skin;
            ASSERT_TRUE(pelt::compute_vertex_normals(copy, ctx).ok());
        });
        pelt::boundary_loops loops(ctx);
        expect_context_only("analyze_topology", [&] {
            auto t = pelt::analyze_topology(pelt::view_of(skin), &loops, ctx);
            ASSERT_TRUE(t.has_value()) << t.error().message();
        });
        pelt::region_id mouth = pelt::no_region;
        for (std::size_t r = 0; r < region_names.size(); ++r)
            if (region_names[r] == "mouth") mouth = static_cast<pelt::region_id>(r);
        ASSERT_NE(mouth, pelt::no_region);
        pelt::boundary_loops mouth_loops(ctx);
        expect_context_only("find_region_loops", [&] {
            ASSERT_TRUE(pelt::find_region_loops(mouth_loops, skin, mouth, ctx).ok());
        });
        ASSERT_GT(mouth_loops.size(), 0u);
        expect_context_only("grow_lips", [&] {
            auto l = pelt::grow_lips(skin, mouth_loops.loop(0), mouth_loops.loop_size(0), pelt::lips_options{}, ctx);
            ASSERT_TRUE(l.has_value()) << l.error().message();
        });
        pelt::shell_set shells(ctx);
        expect_context_only("build_shells", [&] {
            pelt::shell_options so;
            so.layers = 8;
            auto s = pelt::build_shells(skin, so, ctx);
            ASSERT_TRUE(s.has_value()) << s.error().message();
            shells = std::move(*s);
        });
        expect_context_only("build_fins", [&] {
            auto f = pelt::build_fins(skin, shells, pelt::fin_options{}, ctx);
            ASSERT_TRUE(f.has_value()) << f.error().message();
        });
        expect_context_only("make_fur_textures", [&] {
            pelt::fur_texture_options to;
            to.strands.width = to.strands.height = 64;
            auto t = pelt::make_fur_textures(skin, shells.layers, to, ctx);
            ASSERT_TRUE(t.has_value()) << t.error().message();
        });
        expect_context_only("loop_subdivide", [&] {
            auto s = pelt::loop_subdivide(skin, 1, pelt::loop_options{}, ctx);
            ASSERT_TRUE(s.has_value()) << s.error().message();
        });
        expect_context_only("triangle_bvh::build", [&] {
            auto b = pelt::triangle_bvh::build(pelt::view_of(skin), pelt::bvh_build_options{}, ctx);
            ASSERT_TRUE(b.has_value()) << b.error().message();
        });
    });
}

TEST_F(allocation, grow_creature) {
    pelt::creature_params cp;
    expect_context_only("grow_creature", [&] {
        auto a = pelt::make_builtin_creature(cp, ctx);
        ASSERT_TRUE(a.has_value()) << a.error().message();
        pelt::creature_options co = pelt::builtin_creature_options(cp);
        co.skin.subdivision_levels = 1;
        co.towel.max_iterations = 12;
        co.shells.layers = 4;
        co.fur_textures.strands.width = co.fur_textures.strands.height = 64;
        co.wrinkle.texture_size = 64;
        auto c = pelt::grow_creature(*a, pelt::builtin_creature_recipe(cp, ctx), co, ctx);
        ASSERT_TRUE(c.has_value()) << c.error().message();
    });
}

TEST_F(allocation, wrinkles) {
    pelt::image_f32 micro(ctx);
    expect_context_only("make_microstructure", [&] {
        pelt::microstructure_params mp;
        mp.width = mp.height = 64;
        mp.edge_size = 8.0f;
        auto m = pelt::make_microstructure(mp, nullptr, ctx);
        ASSERT_TRUE(m.has_value()) << m.error().message();
        micro = std::move(*m);
    });
    expect_context_only("wrinkle_runtime", [&] {
        pelt::image_rgba8 base(ctx);
        base.width = base.height = 64;
        base.pixels.assign(64 * 64 * 4, 200);
        const glm::vec2 pts[3] = {{0.2f, 0.5f}, {0.5f, 0.45f}, {0.8f, 0.5f}};
        pelt::runtime_furrow f;
        f.points = pts;
        f.point_count = 3;
        const pelt::au_furrow af{0, 1.0f};
        pelt::action_unit_binding b;
        b.au = 4;
        b.furrows = &af;
        b.furrow_count = 1;
        pelt::runtime_setup setup;
        setup.base_color = &base;
        setup.microstructure = &micro;
        setup.furrows = &f;
        setup.furrow_count = 1;
        setup.action_units = &b;
        setup.action_unit_count = 1;
        auto rt = pelt::wrinkle_runtime::create(setup, ctx);
        ASSERT_TRUE(rt.has_value()) << rt.error().message();
        const std::size_t at_create = heap.allocations;
        ASSERT_TRUE(rt->set_action_unit(4, 1.0f).ok());
        ASSERT_TRUE(rt->update(0.1f).ok());
        EXPECT_FALSE(rt->dirty_rects().empty());
        EXPECT_EQ(heap.allocations, at_create) << "update() allocates nothing";
    });
}

}  // namespace
