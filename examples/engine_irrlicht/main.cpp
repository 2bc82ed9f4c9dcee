// engine_irrlicht: pelt inside a real engine. At start-up it grows pelt's
// built-in creature (skin, warm towel, lips, eyes, shell fur, wrinkle maps)
// through the engine's heap and job pool, writes the results straight into
// Irrlicht's own SMeshBuffers, and renders them with Irrlicht's software
// renderer (Burning's Video). Then it plays a named expression: pelt's
// wrinkle runtime recomputes only the texture tiles the expression's action
// units touch, and the example copies only those dirty rectangles into the
// locked skin texture. Frames go to PNG; per-frame times go to stdout.
//
//   engine_irrlicht [--seed N]... [--expression NAME (pelt::facs_expressions)]
//                   [--frames N] [--size WxH] [--subdiv L] [--fur-layers N]
//                   [--texture N] [--max-buffer-vertices N] [--out DIR] [--check]
//
// Every --seed grows another creature in the same running engine (same
// device, heap and pool). --check verifies what the tests ask: the creature
// covers a sensible part of the frame, expression frames differ from the rest
// frame only inside the face's wrinkle regions, a return to rest gives the
// rest frame back, and no pelt call allocated outside the engine's heap.
//
// Copies that remain, and why:
// - pelt::mesh -> SMeshBuffer (pelt::assign through mesh_traits): the stages
//   build the skin in pelt's own mesh (32-bit indices, region labels, welded
//   topology the towel and lips need); Irrlicht's buffers interleave a colour
//   and hold 16-bit indices, so the finished skin is written into them once.
//   A skin over 65536 vertices is first split into pelt meshes (one more copy)
//   that each fit a buffer.
// - shell positions are written by pelt straight into each layer's buffer
//   (write_shell_positions_at through a strided view); the layer's indices
//   and UVs are the skin's, copied by the engine because Irrlicht buffers do
//   not share vertex streams.
// - wrinkle texels: pelt owns the RGBA colour map; each frame only its dirty
//   rectangles are converted into Irrlicht's texture format. Irrlicht 1.8's
//   ITexture::lock() has no sub-rectangle form, so the texture is locked once
//   per frame and only the dirty rectangles' texels are written.
#include "engine_services.hpp"
#include "irrlicht_mesh.hpp"

#include <pelt/pelt.hpp>

#include <irrlicht/irrlicht.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

// ---------------------------------------------------------------------------
// The global heap, watched: while a pelt call runs, every global operator new
// is counted (pelt must use the engine's heap for everything).
namespace {
std::atomic<bool> g_watching{false};
std::atomic<std::size_t> g_global_news{0};

void* counted_new(std::size_t size, std::size_t alignment) {
    if (g_watching.load(std::memory_order_relaxed)) {
        g_global_news.fetch_add(1);
        if (std::getenv("ENGINE_IRRLICHT_TRAP_NEW")) __builtin_trap();  // find the caller in a debugger
    }
    if (size == 0) size = 1;
    if (alignment > alignof(std::max_align_t)) return std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
    return std::malloc(size);
}
}  // namespace

void* operator new(std::size_t size) {
    void* p = counted_new(size, 0);
    if (!p) std::abort();
    return p;
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return counted_new(size, 0); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return counted_new(size, 0); }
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

using clock_type = std::chrono::steady_clock;
double ms_since(clock_type::time_point t) {
    return std::chrono::duration<double, std::milli>(clock_type::now() - t).count();
}

/// Brackets every call into pelt.
struct pelt_call {
    pelt_call() { g_watching.store(true); }
    ~pelt_call() { g_watching.store(false); }
    pelt_call(const pelt_call&) = delete;
    pelt_call& operator=(const pelt_call&) = delete;
};

// ---------------------------------------------------------------------------
// Options

struct options {
    std::vector<std::uint64_t> seeds;
    std::string expression = "frown";
    int frames = 6;
    irr::u32 width = 320, height = 240;
    int subdiv = 2;
    int fur_layers = 8;
    std::uint32_t texture = 256;
    std::size_t max_buffer_vertices = 65536;
    std::string out = "frames";
    bool check = false;
    unsigned workers = 2;
};

bool parse(options& o, int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&](const char*& v) {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "engine_irrlicht: %s needs a value\n", a.c_str());
                return false;
            }
            v = argv[++i];
            return true;
        };
        const char* v = nullptr;
        char* end = nullptr;
        if (a == "--check") {
            o.check = true;
        } else if (a == "--seed" && next(v)) {
            o.seeds.push_back(std::strtoull(v, &end, 10));
        } else if (a == "--expression" && next(v)) {
            o.expression = v;
        } else if (a == "--frames" && next(v)) {
            o.frames = std::atoi(v);
        } else if (a == "--size" && next(v)) {
            unsigned w = 0, h = 0;
            if (std::sscanf(v, "%ux%u", &w, &h) != 2 || w < 32 || h < 32 || w > 4096 || h > 4096) {
                std::fprintf(stderr, "engine_irrlicht: --size is WIDTHxHEIGHT (32..4096)\n");
                return false;
            }
            o.width = w;
            o.height = h;
        } else if (a == "--subdiv" && next(v)) {
            o.subdiv = std::atoi(v);
        } else if (a == "--fur-layers" && next(v)) {
            o.fur_layers = std::atoi(v);
        } else if (a == "--texture" && next(v)) {
            o.texture = static_cast<std::uint32_t>(std::atoi(v));
        } else if (a == "--max-buffer-vertices" && next(v)) {
            o.max_buffer_vertices = static_cast<std::size_t>(std::strtoull(v, &end, 10));
        } else if (a == "--workers" && next(v)) {
            o.workers = static_cast<unsigned>(std::atoi(v));
        } else if (a == "--out" && next(v)) {
            o.out = v;
        } else {
            std::fprintf(stderr, "engine_irrlicht: unknown or incomplete option '%s'\n", a.c_str());
            return false;
        }
    }
    if (o.seeds.empty()) o.seeds.push_back(1);
    if (o.frames < 3 || o.frames > 1000) {
        std::fprintf(stderr, "engine_irrlicht: --frames must be 3..1000\n");
        return false;
    }
    if (o.subdiv < 0 || o.subdiv > 3 || o.fur_layers < 1 || o.fur_layers > 32 || o.texture < 64 || o.texture > 2048 ||
        o.max_buffer_vertices < 3 || o.max_buffer_vertices > 65536 || o.workers > 16) {
        std::fprintf(stderr, "engine_irrlicht: --subdiv 0..3, --fur-layers 1..32, --texture 64..2048, "
                             "--max-buffer-vertices 3..65536, --workers 0..16\n");
        return false;
    }
    return true;
}

// ---------------------------------------------------------------------------
// Named expressions: FACS action units and intensities.


// ---------------------------------------------------------------------------
// The creature, as pelt grows it (all memory in the engine's heap).

struct au_weight {
    int au;
    float intensity;
};
struct furrow_plan {
    pelt::name_string name;
    glm::vec3 points[5];
    int count;
    au_weight aus[4];
    int au_count;
    float depth, band;
};

struct creature {
    explicit creature(const pelt::context& ctx)
        : anatomy(ctx), skin(ctx), region_names(ctx.allocator_for<pelt::name_string>()), lips(ctx), eyes(ctx),
          bare(ctx.allocator_for<pelt::region_id>()), fur(ctx), base_color(ctx), micro(ctx),
          furrow_uvs(ctx.allocator_for<glm::vec2>()), furrows(ctx.allocator_for<pelt::runtime_furrow>()),
          regions(ctx.allocator_for<pelt::texture_region>()), au_furrows(ctx.allocator_for<pelt::au_furrow>()),
          bindings(ctx.allocator_for<pelt::action_unit_binding>()), runtime(ctx) {}
    pelt::anatomy anatomy;
    pelt::mesh skin;
    pelt::vector<pelt::name_string> region_names;
    bool fitted = false;
    pelt::mesh lips;
    pelt::mesh eyes;
    pelt::vector<pelt::region_id> bare;  // regions without fur
    pelt::fur_textures fur;
    pelt::image_rgba8 base_color;
    pelt::image_f32 micro;
    pelt::vector<glm::vec2> furrow_uvs;
    pelt::vector<pelt::runtime_furrow> furrows;
    pelt::vector<pelt::texture_region> regions;
    pelt::vector<pelt::au_furrow> au_furrows;
    pelt::vector<pelt::action_unit_binding> bindings;
    pelt::wrinkle_runtime runtime;
};

pelt::creature_params params_for_seed(std::uint64_t seed) {
    // Proportions from the seed, inside the ranges the built-in recipe grows cleanly.
    pelt::splitmix64 rng(seed * 0x9E3779B97F4A7C15ull + 0x5eedu);
    pelt::creature_params cp;
    cp.seed = seed;
    if (seed != 1) {
        cp.snout_length = 0.95f + 0.3f * rng.next_float();
        cp.ear_size = 0.8f + 0.5f * rng.next_float();
        cp.eye_spacing = 0.92f + 0.16f * rng.next_float();
    }
    return cp;
}

struct region_info {
    bool found = false;
    glm::vec3 center{0.0f};
    float radius = 0.0f;
};

region_info region_of(const creature& c, const char* name) {
    region_info r;
    pelt::region_id id = pelt::no_region;
    for (std::size_t i = 0; i < c.region_names.size(); ++i)
        if (c.region_names[i] == name) id = static_cast<pelt::region_id>(i);
    if (id == pelt::no_region) return r;
    glm::dvec3 sum(0.0);
    std::size_t n = 0;
    for (std::size_t v = 0; v < c.skin.vertex_count(); ++v)
        if (c.skin.regions[v] == id) sum += glm::dvec3(c.skin.positions[v]), ++n;
    if (n == 0) return r;
    r.center = glm::vec3(sum / double(n));
    double d = 0.0;
    for (std::size_t v = 0; v < c.skin.vertex_count(); ++v)
        if (c.skin.regions[v] == id) d += glm::length(glm::dvec3(c.skin.positions[v]) - glm::dvec3(r.center));
    r.radius = float(d / double(n));
    r.found = true;
    return r;
}

#define PELT_EXAMPLE_TRY(what, expr)                                                         \
    do {                                                                                     \
        const pelt::status s_ = (expr);                                                      \
        if (!s_.ok()) {                                                                      \
            std::fprintf(stderr, "engine_irrlicht: %s: %s\n", what, s_.message());           \
            return false;                                                                    \
        }                                                                                    \
    } while (0)

/// The wrinkle set-up: furrows laid out around the face's regions, mapped to
/// UV space, each clipped to its own texture region and bound to FACS units.
bool setup_wrinkles(creature& c, const options& o, std::uint64_t seed, const pelt::context& ctx) {
    const region_info eye_l = region_of(c, "eye.L"), eye_r = region_of(c, "eye.R");
    const region_info nose = region_of(c, "nose"), mouth = region_of(c, "mouth");
    if (!eye_l.found || !eye_r.found || !nose.found || !mouth.found) {
        std::fprintf(stderr, "engine_irrlicht: the skin lacks eye, nose or mouth regions\n");
        return false;
    }
    const glm::vec3 lateral(1, 0, 0), up(0, 1, 0), forward(0, 0, 1);
    const glm::vec3 mid = 0.5f * (eye_l.center + eye_r.center);
    const float spread = std::max(1e-6f, 0.5f * glm::length(eye_l.center - eye_r.center));
    const float er = std::max(eye_l.radius, eye_r.radius);
    furrow_plan plans[32];
    int n = 0;
    auto line = [](furrow_plan& p, const glm::vec3& a, const glm::vec3& b, int count) {
        p.count = count;
        for (int i = 0; i < count; ++i) p.points[i] = a + (b - a) * (float(i) / float(count - 1));
    };
    for (int side = -1; side <= 1; side += 2) {
        const glm::vec3 lat = float(side) * lateral;
        const region_info& eye = side > 0 ? eye_l : eye_r;
        for (int k = 0; k < 3; ++k) {  // forehead lines: brow raisers
            furrow_plan& p = plans[n++];
            p = furrow_plan{"forehead", {}, 0, {{1, 0.8f}, {2, 0.6f}}, 2, 0.8f, 0.02f};
            const float h = er * (1.9f + 0.7f * float(k));
            line(p, mid + up * h + lat * (0.08f * spread) - forward * (0.3f * er),
                 mid + up * h + lat * (0.9f * spread) - forward * (0.6f * er), 5);
        }
        {  // glabella: brow lowerer
            furrow_plan& p = plans[n++];
            p = furrow_plan{"glabella", {}, 0, {{4, 1.0f}, {9, 0.4f}}, 2, 1.0f, 0.018f};
            line(p, mid + lat * (0.22f * spread) + up * (0.6f * er) + forward * (0.2f * er),
                 mid + lat * (0.18f * spread) + up * (1.8f * er), 4);
        }
        for (int k = -1; k <= 1; ++k) {  // crow's feet: cheek raiser, lid tightener
            furrow_plan& p = plans[n++];
            p = furrow_plan{"crows_feet", {}, 0, {{6, 1.0f}, {7, 0.6f}, {12, 0.3f}}, 3, 0.9f, 0.014f};
            const glm::vec3 corner = eye.center + lat * (1.25f * eye.radius);
            const glm::vec3 dir = glm::normalize(lat + up * (0.45f * float(k)) - forward * 0.3f);
            line(p, corner, corner + dir * (1.1f * eye.radius), 3);
        }
        for (int k = 0; k < 2; ++k) {  // nose wrinkles
            furrow_plan& p = plans[n++];
            p = furrow_plan{"nose", {}, 0, {{9, 1.0f}, {10, 0.5f}}, 2, 0.9f, 0.016f};
            const glm::vec3 q = nose.center + (mid - nose.center) * (0.35f + 0.12f * float(k)) + up * (0.6f * nose.radius);
            line(p, q + lat * (0.05f * spread), q + lat * (0.5f * spread) - up * (0.2f * nose.radius), 4);
        }
        {  // nasolabial fold
            furrow_plan& p = plans[n++];
            p = furrow_plan{"nasolabial", {}, 0, {{10, 0.6f}, {11, 1.0f}, {12, 0.8f}, {13, 0.3f}}, 4, 1.1f, 0.024f};
            const glm::vec3 top = nose.center + lat * (1.2f * nose.radius) - forward * (0.4f * nose.radius);
            const glm::vec3 corner = mouth.center + lat * (1.1f * mouth.radius) - forward * (0.5f * mouth.radius) +
                                     up * (0.3f * mouth.radius);
            line(p, top, corner, 5);
        }
        {  // lip corner: depressor
            furrow_plan& p = plans[n++];
            p = furrow_plan{"mouth_corner", {}, 0, {{15, 1.0f}, {14, 0.7f}, {17, 0.5f}}, 3, 0.8f, 0.014f};
            const glm::vec3 corner = mouth.center + lat * (1.15f * mouth.radius) - forward * (0.5f * mouth.radius);
            line(p, corner, corner - up * (0.9f * mouth.radius) - forward * (0.2f * mouth.radius), 3);
        }
    }
    const pelt::mesh_view view = pelt::view_of(c.skin);
    const float size = float(o.texture);
    c.furrow_uvs.assign(std::size_t(n) * 5, glm::vec2(0.0f));
    c.furrows.clear();
    c.regions.clear();
    int kept[32];
    int kept_count = 0;
    for (int f = 0; f < n; ++f) {
        glm::vec2* uv = c.furrow_uvs.data() + 5 * f;
        {
            pelt_call call;
            PELT_EXAMPLE_TRY("mapping a furrow to UV", pelt::map_points_to_uv(uv, view, plans[f].points, std::size_t(plans[f].count)));
        }
        bool keep = true;
        float length = 0.0f;
        for (int i = 1; i < plans[f].count; ++i) {
            const float step = glm::length(uv[i] - uv[i - 1]);
            length += step;
            if (step > 0.12f) keep = false;  // jumps across a UV seam
        }
        if (!keep || length < 0.004f) continue;
        // The furrow's region: its points' box, one band wide around them.
        glm::vec2 lo(1e9f), hi(-1e9f);
        for (int i = 0; i < plans[f].count; ++i) lo = glm::min(lo, uv[i]), hi = glm::max(hi, uv[i]);
        const float pad = plans[f].band * size + 2.0f;
        pelt::texture_region r;
        r.name = plans[f].name.c_str();
        r.rect.x0 = std::uint32_t(std::max(0.0f, std::floor(lo.x * size - pad)));
        r.rect.y0 = std::uint32_t(std::max(0.0f, std::floor(lo.y * size - pad)));
        r.rect.x1 = std::uint32_t(std::min(size, std::ceil(hi.x * size + pad)));
        r.rect.y1 = std::uint32_t(std::min(size, std::ceil(hi.y * size + pad)));
        if (r.rect.empty()) continue;
        pelt::runtime_furrow rf;
        rf.points = uv;
        rf.point_count = std::size_t(plans[f].count);
        rf.params.band = plans[f].band;
        rf.params.depth = plans[f].depth;
        rf.params.seed = seed * 131u + std::uint64_t(f);
        rf.params.deviation = 0.002f;
        rf.region = static_cast<std::uint32_t>(c.regions.size());
        c.regions.push_back(r);
        c.furrows.push_back(rf);
        kept[kept_count++] = f;
    }
    // Action-unit table: every unit with the furrows it deepens.
    int units[32];
    int unit_count = 0;
    for (int k = 0; k < kept_count; ++k)
        for (int a = 0; a < plans[kept[k]].au_count; ++a) {
            const int au = plans[kept[k]].aus[a].au;
            if (std::find(units, units + unit_count, au) == units + unit_count) units[unit_count++] = au;
        }
    std::sort(units, units + unit_count);
    c.au_furrows.clear();
    c.bindings.clear();
    std::size_t starts[33];
    for (int u = 0; u < unit_count; ++u) {
        starts[u] = c.au_furrows.size();
        for (int k = 0; k < kept_count; ++k)
            for (int a = 0; a < plans[kept[k]].au_count; ++a)
                if (plans[kept[k]].aus[a].au == units[u])
                    c.au_furrows.push_back({static_cast<std::uint32_t>(k), plans[kept[k]].aus[a].intensity});
    }
    starts[unit_count] = c.au_furrows.size();
    for (int u = 0; u < unit_count; ++u) {
        pelt::action_unit_binding b;
        b.au = units[u];
        b.furrows = c.au_furrows.data() + starts[u];
        b.furrow_count = starts[u + 1] - starts[u];
        c.bindings.push_back(b);
    }

    pelt_call call;
    c.base_color.width = c.base_color.height = o.texture;
    c.base_color.pixels.assign(std::size_t(o.texture) * o.texture * 4, 255);
    for (std::size_t i = 0; i < std::size_t(o.texture) * o.texture; ++i) {
        c.base_color.pixels[4 * i + 0] = 196;
        c.base_color.pixels[4 * i + 1] = 150;
        c.base_color.pixels[4 * i + 2] = 126;
    }
    pelt::microstructure_params mp;
    mp.width = mp.height = o.texture;
    mp.edge_size = std::max(8.0f, float(o.texture) / 24.0f);
    mp.seed = seed;
    auto micro = pelt::make_microstructure(mp, nullptr, ctx);
    if (!micro) {
        std::fprintf(stderr, "engine_irrlicht: microstructure: %s\n", micro.error().message());
        return false;
    }
    c.micro = std::move(*micro);
    pelt::runtime_setup setup;
    setup.base_color = &c.base_color;
    setup.microstructure = &c.micro;
    setup.furrows = c.furrows.data();
    setup.furrow_count = c.furrows.size();
    setup.regions = c.regions.data();
    setup.region_count = c.regions.size();
    setup.action_units = c.bindings.data();
    setup.action_unit_count = c.bindings.size();
    setup.rest_mesh = view;
    setup.params.normal_map = false;
    setup.params.shading.micro_scale = 0.25f;
    setup.params.shading.emboss = 0.6f;
    // Expressions only: no plastic flow (aging), so going back to rest must
    // give the rest texture back bit for bit.
    setup.params.aging.plastic_rate = 0.0f;
    auto rt = pelt::wrinkle_runtime::create(setup, ctx);
    if (!rt) {
        std::fprintf(stderr, "engine_irrlicht: wrinkle runtime: %s\n", rt.error().message());
        return false;
    }
    c.runtime = std::move(*rt);
    return true;
}

/// Every pelt stage, from the built-in anatomy to the wrinkle runtime.
bool grow(creature& c, const options& o, std::uint64_t seed, const pelt::context& ctx) {
    const pelt::creature_params cp = params_for_seed(seed);
    {
        pelt_call call;
        auto a = pelt::make_builtin_creature(cp, ctx);
        if (!a) {
            std::fprintf(stderr, "engine_irrlicht: built-in creature: %s\n", a.error().message());
            return false;
        }
        c.anatomy = std::move(*a);
        pelt::skin_options so;
        so.subdivision_levels = o.subdiv;
        auto s = pelt::build_skin(c.anatomy, pelt::builtin_creature_recipe(cp, ctx), so, ctx);
        if (!s) {
            std::fprintf(stderr, "engine_irrlicht: skin: %s\n", s.error().message());
            return false;
        }
        c.skin = std::move(s->mesh);
        c.region_names = std::move(s->region_names);
        // The warm towel; a fit that fails or whose report shows defects
        // leaves the bottom-up skin as it was (no copy to fall back to).
        pelt::warm_towel_options wo;
        wo.step *= cp.size;
        wo.threshold *= cp.size;
        auto r = pelt::warm_towel_fit(c.skin, c.anatomy, wo, ctx);
        c.fitted = r && r->applied;
        PELT_EXAMPLE_TRY("normals", pelt::compute_vertex_normals(c.skin, ctx));

        // Lips along the mouth opening.
        pelt::region_id mouth = pelt::no_region;
        for (std::size_t i = 0; i < c.region_names.size(); ++i)
            if (c.region_names[i] == "mouth") mouth = static_cast<pelt::region_id>(i);
        pelt::boundary_loops loops(ctx);
        if (mouth != pelt::no_region) PELT_EXAMPLE_TRY("mouth loops", pelt::find_region_loops(loops, c.skin, mouth, ctx));
        c.lips = pelt::mesh(ctx);
        if (loops.size() > 0) {
            std::size_t best = 0;
            for (std::size_t l = 1; l < loops.size(); ++l)
                if (loops.loop_size(l) > loops.loop_size(best)) best = l;
            auto lr = pelt::grow_lips(c.skin, loops.loop(best), loops.loop_size(best), pelt::lips_options{}, ctx);
            if (lr) c.lips = std::move(lr->tube);
        }

        // Eyes: the anatomy's eyeballs as geodesic spheres.
        c.eyes = pelt::mesh(ctx);
        auto ico = pelt::make_icosphere(3, ctx);
        if (!ico) {
            std::fprintf(stderr, "engine_irrlicht: eyes: %s\n", ico.error().message());
            return false;
        }
        for (const char* name : {"organ.eye.L", "organ.eye.R"}) {
            const std::size_t pi = pelt::find_part(c.anatomy, name);
            if (pi == pelt::no_part || c.anatomy.parts[pi].spheres.empty()) continue;
            const pelt::sphere& s = c.anatomy.parts[pi].spheres[0];
            const std::uint32_t base = static_cast<std::uint32_t>(c.eyes.positions.size());
            for (std::size_t v = 0; v < ico->vertex_count(); ++v) {
                c.eyes.positions.push_back(s.center + s.radius * ico->positions[v]);
                c.eyes.normals.push_back(ico->positions[v]);
            }
            for (std::uint32_t i : ico->indices) c.eyes.indices.push_back(base + i);
        }

        // Fur: bare on eyes, lips, nose, mouth.
        PELT_EXAMPLE_TRY("bare regions", pelt::bare_regions_from_names(c.bare, c.region_names.data(), c.region_names.size()));
        pelt::fur_texture_options to;
        to.strands.width = to.strands.height = o.texture;
        to.strands.seed = seed;
        to.bare_regions = c.bare.data();
        to.bare_region_count = c.bare.size();
        to.layer_textures = true;  // a fixed-function engine alpha-tests one texture per shell
        pelt::vector<pelt::fur_layer> layers = ctx.make_vector<pelt::fur_layer>();
        pelt::shell_options sho;
        sho.layers = std::size_t(o.fur_layers);
        PELT_EXAMPLE_TRY("fur layers", pelt::make_fur_layers(layers, sho));
        auto tex = pelt::make_fur_textures(c.skin, layers, to, ctx);
        if (!tex) {
            std::fprintf(stderr, "engine_irrlicht: fur textures: %s\n", tex.error().message());
            return false;
        }
        c.fur = std::move(*tex);
    }
    return setup_wrinkles(c, o, seed, ctx);
}

// ---------------------------------------------------------------------------
// Irrlicht side

/// The triangles of `m` in pieces of at most `max_vertices` vertices each.
/// One piece is the mesh itself; more are copies (pelt meshes, engine heap).
bool split_mesh(pelt::vector<pelt::mesh>& pieces, const pelt::mesh& m, std::size_t max_vertices, const pelt::context& ctx) {
    pieces.clear();
    pelt_call call;
    pelt::vector<std::uint32_t> remap = ctx.make_vector<std::uint32_t>(m.vertex_count(), 0xFFFFFFFFu);
    pelt::vector<std::uint32_t> touched = ctx.make_vector<std::uint32_t>();
    std::size_t t = 0;
    const std::size_t triangles = m.triangle_count();
    while (t < triangles) {
        pelt::mesh piece(ctx);
        for (std::uint32_t v : touched) remap[v] = 0xFFFFFFFFu;
        touched.clear();
        for (; t < triangles; ++t) {
            std::size_t fresh = 0;
            for (int k = 0; k < 3; ++k) fresh += remap[m.indices[3 * t + k]] == 0xFFFFFFFFu;
            if (piece.vertex_count() + fresh > max_vertices) break;
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t v = m.indices[3 * t + k];
                if (remap[v] == 0xFFFFFFFFu) {
                    remap[v] = static_cast<std::uint32_t>(piece.positions.size());
                    touched.push_back(v);
                    piece.positions.push_back(m.positions[v]);
                    if (!m.normals.empty()) piece.normals.push_back(m.normals[v]);
                    if (!m.uvs.empty()) piece.uvs.push_back(m.uvs[v]);
                    if (!m.regions.empty()) piece.regions.push_back(m.regions[v]);
                }
                piece.indices.push_back(remap[v]);
            }
        }
        if (piece.indices.empty()) return false;  // max_vertices < 3
        pieces.push_back(std::move(piece));
    }
    return true;
}

/// A directional light baked into the vertex colours (the engine's choice:
/// unlit materials keep the wrinkle texture's own shading visible).
irr::video::SColor shade(const glm::vec3& n, const glm::vec3& tint) {
    const glm::vec3 light = glm::normalize(glm::vec3(0.35f, 0.6f, 0.75f));
    const float l = 0.3f + 0.7f * std::max(0.0f, glm::dot(glm::normalize(n), light));
    const glm::vec3 c = glm::clamp(tint * l, glm::vec3(0.0f), glm::vec3(1.0f));
    return irr::video::SColor(255, irr::u32(c.x * 255.0f), irr::u32(c.y * 255.0f), irr::u32(c.z * 255.0f));
}

/// Writes `m` into a new Irrlicht buffer through mesh_traits (pelt::assign).
irr::scene::SMeshBuffer* make_buffer(const pelt::mesh& m, const glm::vec3& tint) {
    auto* b = new irr::scene::SMeshBuffer();
    // The engine sizes its arrays (Irrlicht's allocator); pelt fills them.
    b->Vertices.set_used(static_cast<irr::u32>(m.vertex_count()));
    b->Indices.set_used(static_cast<irr::u32>(m.indices.size()));
    pelt::status s;
    {
        pelt_call call;
        s = pelt::assign(*b, m);
    }
    if (!s.ok()) {
        std::fprintf(stderr, "engine_irrlicht: writing an Irrlicht buffer: %s\n", s.message());
        b->drop();
        return nullptr;
    }
    for (irr::u32 v = 0; v < b->Vertices.size(); ++v) {
        const irr::core::vector3df& n = b->Vertices[v].Normal;
        b->Vertices[v].Color = shade(glm::vec3(n.X, n.Y, n.Z), tint);
    }
    b->recalculateBoundingBox();
    b->Material.Lighting = false;
    b->Material.BackfaceCulling = false;
    return b;
}

/// How a fur layer texture is converted for a fixed-function alpha test:
/// strands tinted (Burning's Video does not modulate alpha-tested textures
/// by the vertex colour) and alpha made binary at 128, with the colour of
/// cut texels set to the hair's so nothing stray shows at strand edges.
struct alpha_cut {
    float tint[3];
};

/// RGBA8 texels of `img` inside `r` into a locked Irrlicht texture.
void copy_rect(void* dst, irr::u32 pitch, irr::video::ECOLOR_FORMAT format, const pelt::image_rgba8& img,
               const pelt::pixel_rect& r, const alpha_cut* cut = nullptr) {
    for (std::uint32_t y = r.y0; y < r.y1; ++y) {
        unsigned char* row = static_cast<unsigned char*>(dst) + std::size_t(y) * pitch;
        const std::uint8_t* src = img.at(r.x0, y);
        for (std::uint32_t x = r.x0; x < r.x1; ++x, src += 4) {
            irr::video::SColor c(src[3], src[0], src[1], src[2]);
            if (cut) {
                const bool keep = src[3] >= 128;
                const float k = keep ? 1.0f : 0.6f;
                c = irr::video::SColor(keep ? 255 : 0, irr::u32(float(keep ? src[0] : 200) * cut->tint[0] * k),
                                       irr::u32(float(keep ? src[1] : 200) * cut->tint[1] * k),
                                       irr::u32(float(keep ? src[2] : 200) * cut->tint[2] * k));
            }
            if (format == irr::video::ECF_A8R8G8B8) {
                const irr::u32 argb = c.color;
                std::memcpy(row + 4 * x, &argb, 4);
            } else {  // ECF_A1R5G5B5 (Burning's Video built for 16 bits)
                const irr::u16 w = irr::video::A8R8G8B8toA1R5G5B5(c.color);
                std::memcpy(row + 2 * x, &w, 2);
            }
        }
    }
}

irr::video::ITexture* make_texture(irr::video::IVideoDriver* driver, const char* name, const pelt::image_rgba8& img,
                                   const alpha_cut* cut = nullptr) {
    irr::video::ITexture* t =
        driver->addTexture(irr::core::dimension2d<irr::u32>(img.width, img.height), name, irr::video::ECF_A8R8G8B8);
    if (!t) return nullptr;
    if (t->getSize().Width != img.width || t->getSize().Height != img.height) {
        std::fprintf(stderr, "engine_irrlicht: the driver made texture %s %ux%u, not %ux%u\n", name,
                     t->getSize().Width, t->getSize().Height, img.width, img.height);
        return nullptr;
    }
    void* p = t->lock(irr::video::ETLM_WRITE_ONLY);
    pelt::pixel_rect all;
    all.x1 = img.width;
    all.y1 = img.height;
    copy_rect(p, t->getPitch(), t->getColorFormat(), img, all, cut);
    t->unlock();
    return t;
}

struct scene_nodes {
    irr::scene::IMeshSceneNode* skin = nullptr;
    irr::scene::IMeshSceneNode* fur = nullptr;
    irr::scene::IMeshSceneNode* lips = nullptr;
    irr::scene::IMeshSceneNode* eyes = nullptr;
    irr::video::ITexture* skin_texture = nullptr;
    std::vector<irr::video::ITexture*> textures;
    std::size_t skin_buffers = 0, fur_buffers = 0, triangles = 0;
};

irr::scene::IMeshSceneNode* add_node(irr::scene::ISceneManager* smgr, irr::scene::SMesh* mesh) {
    mesh->recalculateBoundingBox();
    irr::scene::IMeshSceneNode* node = smgr->addMeshSceneNode(mesh);
    mesh->drop();
    // pelt is right-handed (+z out of the snout), Irrlicht left-handed: mirror z.
    node->setScale(irr::core::vector3df(1.0f, 1.0f, -1.0f));
    return node;
}

bool build_scene(scene_nodes& sn, const creature& c, const options& o, irr::IrrlichtDevice* device,
                 const pelt::context& ctx, std::uint64_t seed) {
    irr::video::IVideoDriver* driver = device->getVideoDriver();
    irr::scene::ISceneManager* smgr = device->getSceneManager();
    pelt::vector<pelt::mesh> pieces = ctx.make_vector<pelt::mesh>();
    if (!split_mesh(pieces, c.skin, o.max_buffer_vertices, ctx)) return false;
    char name[64];
    std::snprintf(name, sizeof(name), "skin-%llu", static_cast<unsigned long long>(seed));
    sn.skin_texture = make_texture(driver, name, c.runtime.color());
    if (!sn.skin_texture) return false;
    sn.textures.push_back(sn.skin_texture);

    auto* skin_mesh = new irr::scene::SMesh();
    auto* fur_mesh = new irr::scene::SMesh();
    std::vector<irr::video::ITexture*> layer_tex;
    for (std::size_t l = 0; l < c.fur.layers.size(); ++l) {
        std::snprintf(name, sizeof(name), "fur-%llu-%zu", static_cast<unsigned long long>(seed), l);
        const float shade = 0.55f + 0.45f * float(l + 1) / float(c.fur.layers.size());  // darker near the roots
        const alpha_cut hair{{0.62f * shade, 0.46f * shade, 0.32f * shade}};
        irr::video::ITexture* t = make_texture(driver, name, c.fur.layers[l], &hair);
        if (std::getenv("ENGINE_IRRLICHT_DUMP") && t) {
            irr::video::IImage* img = driver->createImage(t, irr::core::position2d<irr::s32>(0, 0), t->getSize());
            std::string p = o.out + "/" + name + ".png";
            if (img) driver->writeImageToFile(img, p.c_str()), img->drop();
        }
        if (!t) return false;
        layer_tex.push_back(t);
        sn.textures.push_back(t);
    }
    for (const pelt::mesh& piece : pieces) {
        irr::scene::SMeshBuffer* b = make_buffer(piece, glm::vec3(1.0f));
        if (!b) return false;
        b->Material.setTexture(0, sn.skin_texture);
        skin_mesh->addMeshBuffer(b);
        b->drop();
        ++sn.skin_buffers;
        sn.triangles += piece.triangle_count();

        // Shells over this piece: pelt writes their positions into the buffers.
        pelt::shell_set shells(ctx);
        {
            pelt_call call;
            pelt::vector<float> scale = ctx.make_vector<float>(piece.vertex_count(), 1.0f);  // bare regions: no fur
            for (std::size_t v = 0; v < piece.vertex_count() && !piece.regions.empty(); ++v)
                for (pelt::region_id b : c.bare)
                    if (piece.regions[v] == b) scale[v] = 0.0f;
            pelt::shell_options so;
            so.layers = std::size_t(o.fur_layers);
            so.length = 0.006f;
            so.comb_direction = glm::vec3(0.0f, -0.3f, -1.0f);
            so.comb_strength = 0.6f;
            so.gravity_strength = 0.15f;
            so.length_scale = scale.data();
            auto s = pelt::build_shells(piece, so, ctx);
            if (!s) {
                std::fprintf(stderr, "engine_irrlicht: shells: %s\n", s.error().message());
                return false;
            }
            shells = std::move(*s);
        }
        for (std::size_t l = 0; l < shells.layer_count() && l < layer_tex.size(); ++l) {
            irr::scene::SMeshBuffer* fb = make_buffer(piece, glm::vec3(1.0f));
            if (!fb) return false;
            pelt::status s;
            {
                pelt_call call;
                s = pelt::write_shell_positions_at(pelt::mesh_traits<irr::scene::SMeshBuffer>::positions_of(*fb),
                                                   pelt::view_of(piece), shells, shells.layers[l].height);
            }
            if (!s.ok()) {
                std::fprintf(stderr, "engine_irrlicht: shell positions: %s\n", s.message());
                return false;
            }
            fb->recalculateBoundingBox();
            fb->Material.MaterialType = irr::video::EMT_TRANSPARENT_ALPHA_CHANNEL_REF;
            fb->Material.TextureLayer[0].BilinearFilter = false;
            fb->Material.setTexture(0, layer_tex[l]);
            fur_mesh->addMeshBuffer(fb);
            fb->drop();
            ++sn.fur_buffers;
            sn.triangles += piece.triangle_count();
        }
    }
    sn.skin = add_node(smgr, skin_mesh);
    sn.fur = add_node(smgr, fur_mesh);
    if (c.lips.vertex_count() > 0) {
        auto* m = new irr::scene::SMesh();
        irr::scene::SMeshBuffer* b = make_buffer(c.lips, glm::vec3(0.55f, 0.22f, 0.24f));
        if (!b) return false;
        m->addMeshBuffer(b);
        b->drop();
        sn.lips = add_node(smgr, m);
        sn.triangles += c.lips.triangle_count();
    }
    if (c.eyes.vertex_count() > 0) {
        auto* m = new irr::scene::SMesh();
        irr::scene::SMeshBuffer* b = make_buffer(c.eyes, glm::vec3(0.16f, 0.1f, 0.06f));
        if (!b) return false;
        m->addMeshBuffer(b);
        b->drop();
        sn.eyes = add_node(smgr, m);
        sn.triangles += c.eyes.triangle_count();
    }
    return true;
}

void clear_scene(scene_nodes& sn, irr::IrrlichtDevice* device) {
    for (irr::scene::IMeshSceneNode* n : {sn.skin, sn.fur, sn.lips, sn.eyes})
        if (n) n->remove();
    for (irr::video::ITexture* t : sn.textures) device->getVideoDriver()->removeTexture(t);
    sn = scene_nodes();
}

/// Copies the runtime's dirty rectangles into the skin texture.
std::size_t upload_dirty(irr::video::ITexture* t, const pelt::wrinkle_runtime& rt) {
    if (rt.dirty_rects().empty()) return 0;
    void* p = t->lock(irr::video::ETLM_READ_WRITE);
    std::size_t texels = 0;
    for (const pelt::pixel_rect& r : rt.dirty_rects()) {
        copy_rect(p, t->getPitch(), t->getColorFormat(), rt.color(), r);
        texels += std::size_t(r.width()) * r.height();
    }
    t->unlock();
    return texels;
}

struct frame {
    std::vector<irr::u32> pixels;  // ARGB
};

frame grab(irr::video::IVideoDriver* driver, const options& o, const std::string& png) {
    frame f;
    irr::video::IImage* img = driver->createScreenShot();
    if (!img) return f;
    f.pixels.resize(std::size_t(o.width) * o.height);
    for (irr::u32 y = 0; y < o.height; ++y)
        for (irr::u32 x = 0; x < o.width; ++x) f.pixels[std::size_t(y) * o.width + x] = img->getPixel(x, y).color & 0x00FFFFFFu;
    if (!png.empty() && !driver->writeImageToFile(img, png.c_str()))
        std::fprintf(stderr, "engine_irrlicht: could not write %s\n", png.c_str());
    img->drop();
    return f;
}

const irr::video::SColor background(255, 38, 46, 60);

double draw(irr::IrrlichtDevice* device) {
    const clock_type::time_point t0 = clock_type::now();
    device->run();
    irr::video::IVideoDriver* driver = device->getVideoDriver();
    driver->beginScene(true, true, background);
    device->getSceneManager()->drawAll();
    driver->endScene();
    return ms_since(t0);
}

}  // namespace

int main(int argc, char** argv) {
    options o;
    if (!parse(o, argc, argv)) return 2;
    const pelt::facs_expression* expr = pelt::find_facs_expression(o.expression.c_str());
    if (!expr || expr->count == 0) {
        std::string names;
        std::size_t n = 0;
        const pelt::facs_expression* all = pelt::facs_expressions(&n);
        for (std::size_t i = 1; i < n; ++i) names += std::string(i > 1 ? ", " : "") + all[i].name;
        std::fprintf(stderr, "engine_irrlicht: unknown expression '%s' (%s)\n", o.expression.c_str(), names.c_str());
        return 2;
    }
    std::string mkdir = "mkdir -p '" + o.out + "'";
    if (std::system(mkdir.c_str()) != 0) {
        std::fprintf(stderr, "engine_irrlicht: cannot create %s\n", o.out.c_str());
        return 1;
    }

    // The engine's services, handed to pelt once.
    engine::heap heap;
    const pelt::allocator heap_table = heap.table();
    engine::job_pool pool(o.workers);
    pelt::context ctx;
    ctx.alloc = &heap_table;
    ctx.jobs = pool.job_system();

    irr::SIrrlichtCreationParameters dp;
    dp.DriverType = irr::video::EDT_BURNINGSVIDEO;
    dp.WindowSize = irr::core::dimension2d<irr::u32>(o.width, o.height);
    dp.Bits = 32;
    irr::IrrlichtDevice* device = irr::createDeviceEx(dp);
    if (!device) {
        std::fprintf(stderr, "engine_irrlicht: no Irrlicht device (is DISPLAY set? run under Xvfb)\n");
        return 1;
    }
    device->getLogger()->setLogLevel(irr::ELL_WARNING);
    irr::video::IVideoDriver* driver = device->getVideoDriver();
    driver->setTextureCreationFlag(irr::video::ETCF_CREATE_MIP_MAPS, false);
    driver->setTextureCreationFlag(irr::video::ETCF_ALWAYS_32_BIT, true);
    irr::scene::ISceneManager* smgr = device->getSceneManager();

    int failures = 0;
    auto fail = [&](const char* what, std::uint64_t seed) {
        std::printf("CHECK FAILED (seed %llu): %s\n", static_cast<unsigned long long>(seed), what);
        ++failures;
    };
    std::vector<irr::u32> first_rest;
    for (std::uint64_t seed : o.seeds) {
        // ---------------------------------------------------------- grow
        const clock_type::time_point t_grow = clock_type::now();
        creature c(ctx);
        if (!grow(c, o, seed, ctx)) return 1;
        const double grow_ms = ms_since(t_grow);
        scene_nodes sn;
        const clock_type::time_point t_scene = clock_type::now();
        if (!build_scene(sn, c, o, device, ctx, seed)) return 1;
        const double scene_ms = ms_since(t_scene);
        std::printf("seed %llu: grew in %.0f ms (skin %zu vertices, %zu triangles, towel %s; lips %zu triangles; %zu fur "
                    "layers; %zu wrinkle furrows in %zu regions), scene in %.0f ms (%zu skin + %zu fur buffers, %zu "
                    "triangles)\n",
                    static_cast<unsigned long long>(seed), grow_ms, c.skin.vertex_count(), c.skin.triangle_count(),
                    c.fitted ? "fitted" : "rejected, bottom-up skin kept", c.lips.triangle_count(), c.fur.layers.size(),
                    c.furrows.size(), c.regions.size(), scene_ms, sn.skin_buffers, sn.fur_buffers, sn.triangles);

        // ---------------------------------------------------------- camera
        const pelt::aabb box = pelt::bounds(c.skin);
        const glm::vec3 center = 0.5f * (box.min + box.max);
        const float radius = 0.5f * glm::length(box.max - box.min);
        const irr::core::vector3df target(center.x, center.y, -center.z);
        const irr::core::vector3df eye = target + irr::core::vector3df(0.55f, 0.25f, -1.0f).normalize() * (1.45f * radius);
        irr::scene::ICameraSceneNode* camera = smgr->addCameraSceneNode(nullptr, eye, target);
        camera->setNearValue(0.01f * radius);
        camera->setFarValue(10.0f * radius);
        camera->setAspectRatio(float(o.width) / float(o.height));

        // ---------------------------------------------------------- frames
        char path[512];
        std::vector<frame> frames;
        const int hold = o.frames - 1;  // frames 1..hold ramp the expression up; one more returns to rest
        for (int k = 0; k <= o.frames; ++k) {
            const bool back_to_rest = k == o.frames;
            const float t = back_to_rest ? 0.0f : float(k) / float(hold);
            const float w = t * t * (3.0f - 2.0f * t);
            const clock_type::time_point t_update = clock_type::now();
            {
                pelt_call call;
                for (std::size_t a = 0; a < expr->count; ++a) {
                    const pelt::status s = c.runtime.set_action_unit(expr->units[a].au, w * expr->units[a].intensity);
                    if (!s.ok()) {
                        std::fprintf(stderr, "engine_irrlicht: %s\n", s.message());
                        return 1;
                    }
                }
                const pelt::status s = c.runtime.update(1.0f / 30.0f);
                if (!s.ok()) {
                    std::fprintf(stderr, "engine_irrlicht: wrinkle update: %s\n", s.message());
                    return 1;
                }
            }
            const double update_ms = ms_since(t_update);
            const clock_type::time_point t_upload = clock_type::now();
            const std::size_t rects = c.runtime.dirty_rects().size();
            const std::size_t texels = upload_dirty(sn.skin_texture, c.runtime);
            const double upload_ms = ms_since(t_upload);
            const double draw_ms = draw(device);
            std::snprintf(path, sizeof(path), "%s/seed%llu_frame%02d.png", o.out.c_str(), static_cast<unsigned long long>(seed), k);
            frames.push_back(grab(driver, o, path));
            std::printf("  frame %2d  %-8s w=%.2f  wrinkles %6.2f ms (%3zu dirty rects, %6zu texels)  upload %5.2f ms  "
                        "draw %6.1f ms  total %6.1f ms\n",
                        k, back_to_rest ? "rest" : o.expression.c_str(), double(w), update_ms, rects, texels, upload_ms,
                        draw_ms, update_ms + upload_ms + draw_ms);
        }

        if (o.check) {
            // Coverage: the creature fills a sensible part of the frame.
            const std::vector<irr::u32>& rest = frames[0].pixels;
            const irr::u32 bg = background.color & 0x00FFFFFFu;
            std::size_t covered = 0;
            for (irr::u32 p : rest) covered += p != bg;
            const double coverage = double(covered) / double(rest.size());
            std::printf("  check: creature covers %.1f%% of the frame\n", 100.0 * coverage);
            if (coverage < 0.08 || coverage > 0.9) fail("coverage outside 8%..90%", seed);
            if (rest.empty()) fail("no screenshot", seed);

            // Where the wrinkle regions are on screen: draw the skin with a
            // texture that is white inside the regions (and black elsewhere),
            // everything else hidden (a superset of what the skin shows).
            pelt::image_rgba8 mask_img(pelt::default_context());
            mask_img.width = mask_img.height = o.texture;
            mask_img.pixels.assign(std::size_t(o.texture) * o.texture * 4, 0);
            for (const pelt::texture_region& r : c.regions)
                for (std::uint32_t y = r.rect.y0 > 0 ? r.rect.y0 - 1 : 0; y < std::min(o.texture, r.rect.y1 + 1); ++y)
                    for (std::uint32_t x = r.rect.x0 > 0 ? r.rect.x0 - 1 : 0; x < std::min(o.texture, r.rect.x1 + 1); ++x)
                        std::memset(mask_img.at(x, y), 255, 4);
            irr::video::ITexture* mask_tex = make_texture(driver, "wrinkle-region-mask", mask_img);
            for (irr::u32 b = 0; b < sn.skin->getMaterialCount(); ++b) sn.skin->getMaterial(b).setTexture(0, mask_tex);
            for (irr::scene::IMeshSceneNode* n : {sn.fur, sn.lips, sn.eyes})
                if (n) n->setVisible(false);
            draw(device);
            std::snprintf(path, sizeof(path), "%s/seed%llu_regions.png", o.out.c_str(), static_cast<unsigned long long>(seed));
            const frame mask = grab(driver, o, path);
            for (irr::u32 b = 0; b < sn.skin->getMaterialCount(); ++b) sn.skin->getMaterial(b).setTexture(0, sn.skin_texture);
            for (irr::scene::IMeshSceneNode* n : {sn.fur, sn.lips, sn.eyes})
                if (n) n->setVisible(true);
            driver->removeTexture(mask_tex);
            // A screen pixel is inside when any pixel within 2 of it shows a region.
            std::vector<unsigned char> inside(rest.size(), 0);
            const int W = int(o.width), H = int(o.height);
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    const irr::u32 p = mask.pixels[std::size_t(y) * W + x];
                    if (p == bg || ((p >> 16) & 0xFF) < 24) continue;  // black skin texel or background
                    for (int dy = -2; dy <= 2; ++dy)
                        for (int dx = -2; dx <= 2; ++dx) {
                            const int xx = x + dx, yy = y + dy;
                            if (xx >= 0 && yy >= 0 && xx < W && yy < H) inside[std::size_t(yy) * W + xx] = 1;
                        }
                }
            std::size_t changed_most = 0;
            for (int k = 1; k < o.frames; ++k) {
                std::size_t changed = 0, outside = 0;
                for (std::size_t i = 0; i < rest.size(); ++i)
                    if (frames[k].pixels[i] != rest[i]) {
                        ++changed;
                        outside += !inside[i];
                    }
                changed_most = std::max(changed_most, changed);
                if (outside) {
                    std::printf("  check: frame %d differs from rest in %zu pixels, %zu outside the wrinkle regions\n", k,
                                changed, outside);
                    fail("expression changed pixels outside the wrinkle regions", seed);
                }
            }
            std::size_t region_pixels = 0;
            for (unsigned char b : inside) region_pixels += b;
            std::printf("  check: the expression changed up to %zu pixels, all inside the wrinkle regions (%zu pixels)\n",
                        changed_most, region_pixels);
            if (changed_most < 20) fail("the expression changed (almost) nothing on screen", seed);
            std::size_t back = 0;
            for (std::size_t i = 0; i < rest.size(); ++i) back += frames[o.frames].pixels[i] != rest[i];
            if (back) {
                std::printf("  check: back at rest, %zu pixels differ from the rest frame\n", back);
                fail("returning to rest did not give the rest frame back", seed);
            }
            if (!first_rest.empty() && first_rest == rest) fail("another seed grew the same creature", seed);
            if (first_rest.empty()) first_rest = rest;
        }
        camera->remove();
        {
            pelt_call call;  // the creature's memory goes back to the engine heap
            c = creature(ctx);
        }
        clear_scene(sn, device);
    }
    device->drop();

    std::printf("pelt memory: %zu allocations through the engine heap (peak %.1f MB, %zu bytes still live); %zu global "
                "operator new calls during pelt calls\n",
                heap.allocations(), double(heap.peak_bytes()) / (1024.0 * 1024.0), heap.live_bytes(), g_global_news.load());
    std::printf("job pool: %u workers, %zu parallel loops, %zu chunks run on workers\n", pool.workers(), pool.loops(),
                pool.chunks_on_workers());
    if (o.check) {
        if (g_global_news.load() != 0) fail("a pelt call allocated on the global heap", 0);
        if (heap.allocations() == 0) fail("pelt allocated nothing through the engine heap", 0);
        if (pool.loops() == 0) fail("no pelt loop ran on the job pool", 0);
        if (heap.live_bytes() != 0) fail("pelt memory was still held after every creature was destroyed", 0);
        std::printf(failures ? "engine_irrlicht: %d checks failed\n" : "engine_irrlicht: all checks passed\n", failures);
    }
    return failures ? 1 : 0;
}
