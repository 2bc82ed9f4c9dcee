// examples/web-viewer/runtime/runtime_api.hpp - a C interface to
// pelt::wrinkle_runtime set up from a wrinkle description
// (examples/common/wrinkle_description.hpp), one call per number, so that
// JavaScript can feed it from the .glb's extras and textures. The same source
// is compiled to WebAssembly for the web viewer (pelt_runtime.js) and natively
// for the check that both draw the same bytes (runtime_check.cpp).
//
//   h = prt_new(size, tile, micro_edge, seed_lo, seed_hi, micro_scale)
//   prt_set_image(h, which, rgba, width, height)   which: 0 base colour, 1 stamps (RGBA8 rows, top first)
//   prt_set_png(h, which, bytes, count)            the same from PNG bytes (builds with PRT_WITH_PNG: WebAssembly)
//   prt_add_furrow(h, depth, rest); prt_add_piece(h, x0, y0, x1, y1, ax, ay)   (pieces of the last furrow)
//   prt_add_binding(h, au, furrow, weight)
//   prt_set_normal_map(h, on)           also keep the runtime's tangent-space normal map (off by default)
//   prt_create(h)                       -> 0, or -1 (prt_error(h) says why)
//   prt_set_action_unit(h, au, v); prt_set_age(h, age01); prt_update(h, dt)
//   prt_color(h): RGBA8 rows, top first; prt_normal(h): the normal map (RGBA8, glTF convention) or null; prt_dirty_count(h), prt_dirty_rects(h): x0 y0 x1 y1 per rectangle
//   prt_free(h)
#ifndef PELT_WEB_VIEWER_RUNTIME_API_HPP
#define PELT_WEB_VIEWER_RUNTIME_API_HPP

#include <cstdint>

#if defined(__EMSCRIPTEN__)
#include <emscripten/emscripten.h>
#define PRT_API extern "C" EMSCRIPTEN_KEEPALIVE
#else
#define PRT_API extern "C"
#endif

struct prt_handle;

PRT_API prt_handle* prt_new(std::uint32_t size, std::uint32_t tile, float micro_edge, std::uint32_t micro_seed_lo,
                            std::uint32_t micro_seed_hi, float micro_scale);
PRT_API int prt_set_image(prt_handle* h, int which, const std::uint8_t* rgba, std::uint32_t width, std::uint32_t height);
PRT_API int prt_set_png(prt_handle* h, int which, const std::uint8_t* png, std::uint32_t bytes);
PRT_API int prt_add_furrow(prt_handle* h, float depth, float rest);
PRT_API int prt_add_piece(prt_handle* h, std::uint32_t x0, std::uint32_t y0, std::uint32_t x1, std::uint32_t y1,
                          std::uint32_t ax, std::uint32_t ay);
PRT_API int prt_add_binding(prt_handle* h, int au, std::uint32_t furrow, float weight);
PRT_API int prt_set_normal_map(prt_handle* h, int on);
PRT_API int prt_create(prt_handle* h);
PRT_API int prt_set_action_unit(prt_handle* h, int au, float intensity);
PRT_API int prt_set_age(prt_handle* h, float age01);
PRT_API int prt_update(prt_handle* h, float dt);
PRT_API const std::uint8_t* prt_color(prt_handle* h);
PRT_API const std::uint8_t* prt_normal(prt_handle* h);
PRT_API std::uint32_t prt_size(prt_handle* h);
PRT_API std::uint32_t prt_dirty_count(prt_handle* h);
PRT_API const std::uint32_t* prt_dirty_rects(prt_handle* h);
PRT_API std::uint32_t prt_dirty_texels(prt_handle* h);
/// FNV-1a 64 of the color map, as two 32-bit halves (low, high).
PRT_API std::uint32_t prt_color_hash_lo(prt_handle* h);
PRT_API std::uint32_t prt_color_hash_hi(prt_handle* h);
PRT_API const char* prt_error(prt_handle* h);
PRT_API void* prt_alloc(std::uint32_t bytes);
PRT_API void prt_release(void* p);
PRT_API void prt_free(prt_handle* h);

#endif  // PELT_WEB_VIEWER_RUNTIME_API_HPP
