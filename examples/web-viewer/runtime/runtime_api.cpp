// examples/web-viewer/runtime/runtime_api.cpp - see runtime_api.hpp.
#include "runtime_api.hpp"

#include "../../common/wrinkle_description.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

#if defined(PRT_WITH_PNG)
// PNG decoding for the WebAssembly build (the page hands over the file's PNG
// bytes; a browser's own decoder may premultiply alpha or convert colours).
#if defined(__clang__)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Weverything"
#endif
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_NO_STDIO
#define STBI_NO_LINEAR
#define STBI_NO_HDR
#include <stb/stb_image.h>
#if defined(__clang__)
#pragma clang diagnostic pop
#endif
#endif

struct prt_handle {
    wrinkle_desc::description desc;
    pelt::image_rgba8 images[2];  // base colour, stamps
    pelt::wrinkle_runtime runtime;
    bool created = false;
    std::vector<std::uint32_t> rects;
    std::uint64_t hash = 0;
    bool hash_fresh = false;
    char error[512] = "";

    void fail(const char* what) { std::snprintf(error, sizeof(error), "%s", what); }
    void sync_rects() {
        rects.clear();
        for (const pelt::pixel_rect& r : runtime.dirty_rects()) {
            rects.push_back(r.x0);
            rects.push_back(r.y0);
            rects.push_back(r.x1);
            rects.push_back(r.y1);
        }
        hash_fresh = false;
    }
};

namespace {

std::uint64_t join(std::uint32_t lo, std::uint32_t hi) { return (std::uint64_t(hi) << 32) | lo; }

int check_status(prt_handle* h, const pelt::status& s) {
    if (s.ok()) return 0;
    h->fail(s.message());
    return -1;
}

bool before_create(prt_handle* h, const char* what) {
    if (!h) return false;
    if (h->created) {
        std::snprintf(h->error, sizeof(h->error), "%s are given before prt_create", what);
        return false;
    }
    return true;
}

}  // namespace

PRT_API prt_handle* prt_new(std::uint32_t size, std::uint32_t tile, float micro_edge, std::uint32_t micro_seed_lo,
                            std::uint32_t micro_seed_hi, float micro_scale) {
    prt_handle* h = new (std::nothrow) prt_handle;
    if (!h) return nullptr;
    h->desc.size = size;
    h->desc.tile = tile;
    h->desc.micro_edge = micro_edge;
    h->desc.micro_seed = join(micro_seed_lo, micro_seed_hi);
    h->desc.micro_scale = micro_scale;
    return h;
}

PRT_API int prt_set_image(prt_handle* h, int which, const std::uint8_t* rgba, std::uint32_t width, std::uint32_t height) {
    if (!before_create(h, "images")) return -1;
    if (which < 0 || which > 1 || !rgba || width == 0 || height == 0 || width > 16384 || height > 16384) {
        std::snprintf(h->error, sizeof(h->error), "image %d: %ux%u is not an image of 1..16384 texels a side", which, width,
                      height);
        return -1;
    }
    pelt::image_rgba8& img = h->images[which];
    img.width = width;
    img.height = height;
    img.pixels.assign(rgba, rgba + std::size_t(width) * height * 4);
    return 0;
}

PRT_API int prt_set_png(prt_handle* h, int which, const std::uint8_t* png, std::uint32_t bytes) {
    if (!before_create(h, "images")) return -1;
#if defined(PRT_WITH_PNG)
    int w = 0, hh = 0, n = 0;
    if (!png || bytes == 0 || bytes > 0x7fffffffu) {
        std::snprintf(h->error, sizeof(h->error), "image %d: no PNG bytes", which);
        return -1;
    }
    stbi_uc* px = stbi_load_from_memory(png, static_cast<int>(bytes), &w, &hh, &n, 4);
    if (!px) {
        std::snprintf(h->error, sizeof(h->error), "image %d: not a PNG the runtime can read (%s)", which, stbi_failure_reason());
        return -1;
    }
    const int r = prt_set_image(h, which, px, static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(hh));
    stbi_image_free(px);
    return r;
#else
    (void)png;
    (void)bytes;
    std::snprintf(h->error, sizeof(h->error), "image %d: this build decodes no PNG (PRT_WITH_PNG)", which);
    return -1;
#endif
}

PRT_API int prt_add_furrow(prt_handle* h, float depth, float rest) {
    if (!before_create(h, "furrows")) return -1;
    if (h->desc.furrows.size() >= 65536) {
        h->fail("at most 65536 furrows");
        return -1;
    }
    wrinkle_desc::furrow f;
    f.depth = depth;
    f.rest = rest;
    h->desc.furrows.push_back(std::move(f));
    return 0;
}

PRT_API int prt_add_piece(prt_handle* h, std::uint32_t x0, std::uint32_t y0, std::uint32_t x1, std::uint32_t y1,
                          std::uint32_t ax, std::uint32_t ay) {
    if (!before_create(h, "pieces")) return -1;
    if (h->desc.furrows.empty()) {
        h->fail("a piece is given before its furrow");
        return -1;
    }
    wrinkle_desc::piece p;
    p.rect = {x0, y0, x1, y1};
    p.ax = ax;
    p.ay = ay;
    h->desc.furrows.back().pieces.push_back(p);
    return 0;
}

PRT_API int prt_add_binding(prt_handle* h, int au, std::uint32_t furrow, float weight) {
    if (!before_create(h, "bindings")) return -1;
    h->desc.bindings.push_back({au, furrow, weight});
    return 0;
}

PRT_API int prt_set_normal_map(prt_handle* h, int on) {
    if (!before_create(h, "the normal map choice")) return -1;
    h->desc.normal_map = on != 0;
    return 0;
}

PRT_API int prt_create(prt_handle* h) {
    if (!h) return -1;
    if (h->created) {
        h->fail("the runtime is created already");
        return -1;
    }
    auto rt = wrinkle_desc::make_runtime(h->desc, h->images[0], h->images[1]);
    if (!rt) return check_status(h, rt.error());
    h->runtime = std::move(*rt);
    h->created = true;
    h->images[0] = pelt::image_rgba8();  // the runtime keeps its own copy
    h->images[1] = pelt::image_rgba8();
    h->sync_rects();
    return 0;
}

PRT_API int prt_set_action_unit(prt_handle* h, int au, float intensity) {
    if (!h || !h->created) return -1;
    return check_status(h, h->runtime.set_action_unit(au, intensity));
}

PRT_API int prt_set_age(prt_handle* h, float age01) {
    if (!h || !h->created) return -1;
    return check_status(h, h->runtime.set_age(age01));
}

PRT_API int prt_update(prt_handle* h, float dt) {
    if (!h || !h->created) return -1;
    const int r = check_status(h, h->runtime.update(dt));
    h->sync_rects();
    return r;
}

PRT_API const std::uint8_t* prt_color(prt_handle* h) {
    return h && h->created ? h->runtime.color().pixels.data() : nullptr;
}
PRT_API const std::uint8_t* prt_normal(prt_handle* h) {
    return h && h->created && !h->runtime.normal_map().pixels.empty() ? h->runtime.normal_map().pixels.data() : nullptr;
}
PRT_API std::uint32_t prt_size(prt_handle* h) { return h && h->created ? h->runtime.color().width : 0; }
PRT_API std::uint32_t prt_dirty_count(prt_handle* h) {
    return h ? static_cast<std::uint32_t>(h->rects.size() / 4) : 0;
}
PRT_API const std::uint32_t* prt_dirty_rects(prt_handle* h) { return h ? h->rects.data() : nullptr; }
PRT_API std::uint32_t prt_dirty_texels(prt_handle* h) {
    std::uint32_t n = 0;
    if (h)
        for (std::size_t i = 0; i + 3 < h->rects.size(); i += 4)
            n += (h->rects[i + 2] - h->rects[i]) * (h->rects[i + 3] - h->rects[i + 1]);
    return n;
}

namespace {
std::uint64_t color_hash(prt_handle* h) {
    if (!h || !h->created) return 0;
    if (!h->hash_fresh) {
        const auto& px = h->runtime.color().pixels;
        h->hash = wrinkle_desc::fnv1a(px.data(), px.size());
        h->hash_fresh = true;
    }
    return h->hash;
}
}  // namespace

PRT_API std::uint32_t prt_color_hash_lo(prt_handle* h) { return static_cast<std::uint32_t>(color_hash(h)); }
PRT_API std::uint32_t prt_color_hash_hi(prt_handle* h) { return static_cast<std::uint32_t>(color_hash(h) >> 32); }
PRT_API const char* prt_error(prt_handle* h) { return h ? h->error : "no runtime handle"; }
PRT_API void* prt_alloc(std::uint32_t bytes) { return std::malloc(bytes ? bytes : 1); }
PRT_API void prt_release(void* p) { std::free(p); }
PRT_API void prt_free(prt_handle* h) { delete h; }
