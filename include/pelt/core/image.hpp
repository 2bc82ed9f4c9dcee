// pelt/core/image.hpp - plain pixel buffers shared by the fur, wrinkle and
// glTF modules: 8-bit RGBA (textures handed to engines) and 32-bit float
// single-channel images (height fields, densities). Row-major, top row first,
// tightly packed, allocated through the context.
#ifndef PELT_CORE_IMAGE_HPP
#define PELT_CORE_IMAGE_HPP

#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/status.hpp"

#include <cstddef>
#include <cstdint>

PELT_NAMESPACE_BEGIN

/// Largest width or height any pelt stage creates unless told otherwise.
constexpr std::uint32_t default_max_image_size = 8192;

struct image_rgba8 {
    std::uint32_t width = 0, height = 0;
    vector<std::uint8_t> pixels;  ///< width * height * 4 bytes

    explicit image_rgba8(const context& ctx = default_context()) : pixels(ctx.allocator_for<std::uint8_t>()) {}
    bool empty() const noexcept { return width == 0 || height == 0; }
    std::uint8_t* at(std::uint32_t x, std::uint32_t y) noexcept { return pixels.data() + (std::size_t(y) * width + x) * 4; }
    const std::uint8_t* at(std::uint32_t x, std::uint32_t y) const noexcept {
        return pixels.data() + (std::size_t(y) * width + x) * 4;
    }
};

struct image_f32 {
    std::uint32_t width = 0, height = 0;
    vector<float> pixels;  ///< width * height values

    explicit image_f32(const context& ctx = default_context()) : pixels(ctx.allocator_for<float>()) {}
    bool empty() const noexcept { return width == 0 || height == 0; }
    float& at(std::uint32_t x, std::uint32_t y) noexcept { return pixels[std::size_t(y) * width + x]; }
    float at(std::uint32_t x, std::uint32_t y) const noexcept { return pixels[std::size_t(y) * width + x]; }
};

/// Check a requested size against a limit before allocating it.
inline status check_image_size(std::uint32_t width, std::uint32_t height,
                               std::uint32_t max_size = default_max_image_size) noexcept {
    if (width == 0 || height == 0)
        return status::error(errc::invalid_argument, "image size %ux%u is empty: width and height must be at least 1",
                             width, height);
    if (width > max_size || height > max_size)
        return status::error(errc::out_of_memory, "image size %ux%u exceeds the limit of %u pixels per side", width,
                             height, max_size);
    return status::success();
}

/// Allocate an image of the given size (after check_image_size), filled with `fill`.
template <class Image, class Value>
status resize_image(Image& img, std::uint32_t width, std::uint32_t height, std::size_t channels, Value fill,
                    std::uint32_t max_size = default_max_image_size) {
    PELT_TRY(check_image_size(width, height, max_size));
    img.width = width;
    img.height = height;
    img.pixels.assign(std::size_t(width) * height * channels, fill);
    return status::success();
}

PELT_NAMESPACE_END

#endif  // PELT_CORE_IMAGE_HPP
