// examples/common/png.hpp - the one PNG writer of the examples: 8-bit RGB or
// RGBA through stb_image_write (Debian's libstb-dev: deflate-compressed, with
// PNG row filters; the CMake target pelt_example_png adds its include folder).
// Writes to PATH.tmp and renames, so a reader never sees half a file.
//
// Usage:
//   example_png::write("out.png", width, height, 4, rgba_bytes);
#ifndef PELT_EXAMPLES_COMMON_PNG_HPP
#define PELT_EXAMPLES_COMMON_PNG_HPP

// Each translation unit that includes this gets its own static copy of the
// encoder, so an example may also link pelt_gltf_impl (which holds the
// library's copy, built with STBI_WRITE_NO_STDIO).
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>
#undef STB_IMAGE_WRITE_IMPLEMENTATION

#include <cstdint>
#include <cstdio>
#include <string>

namespace example_png {

/// Write width x height pixels of `channels` bytes (3: RGB, 4: RGBA), row
/// major, top row first. Returns false on bad arguments (zero or over 32768
/// pixels a side) or an I/O failure, and then leaves no file behind.
inline bool write(const std::string& path, std::uint32_t width, std::uint32_t height, int channels,
                  const std::uint8_t* pixels) {
    if ((channels != 3 && channels != 4) || width == 0 || height == 0 || pixels == nullptr) return false;
    if (width > 1u << 15 || height > 1u << 15) return false;
    const std::string tmp = path + ".tmp";
    const int stride = static_cast<int>(width) * channels;
    if (!stbi_write_png(tmp.c_str(), static_cast<int>(width), static_cast<int>(height), channels, pixels, stride)) {
        std::remove(tmp.c_str());
        return false;
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        return false;
    }
    return true;
}

}  // namespace example_png

#endif  // PELT_EXAMPLES_COMMON_PNG_HPP
