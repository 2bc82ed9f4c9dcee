// png_check: examples/common/png.hpp writes what it is given. Each image is
// decoded again (stb_image) and compared byte for byte with its source; a
// smooth picture must come out smaller than its raw pixels (the writer
// compresses); bad arguments and unwritable paths return false and leave no
// file behind.
//
//   png_check OUT_DIR
#include "common/png.hpp"

#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb_image.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace {

int failures = 0;

void expect(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "png_check: %s\n", what);
        ++failures;
    }
}

bool exists(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (f) std::fclose(f);
    return f != nullptr;
}

long file_size(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return -1;
    std::fseek(f, 0, SEEK_END);
    const long n = std::ftell(f);
    std::fclose(f);
    return n;
}

// Decode `path` and compare with the pixels written.
void round_trip(const std::string& path, std::uint32_t w, std::uint32_t h, int channels, const std::vector<std::uint8_t>& px) {
    expect(example_png::write(path, w, h, channels, px.data()), "write failed");
    expect(!exists(path + ".tmp"), "the temporary file was left behind");
    int rw = 0, rh = 0, rc = 0;
    unsigned char* back = stbi_load(path.c_str(), &rw, &rh, &rc, channels);
    expect(back != nullptr, "the written file does not decode");
    if (!back) return;
    expect(rw == int(w) && rh == int(h) && rc == channels, "decoded size or channel count differs");
    bool same = rw == int(w) && rh == int(h);
    for (std::size_t i = 0; same && i < px.size(); ++i) same = back[i] == px[i];
    expect(same, "decoded pixels differ from the source");
    stbi_image_free(back);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: png_check OUT_DIR\n");
        return 2;
    }
    const std::string dir = argv[1];
    // A smooth RGB gradient with a few sharp squares, and an RGBA image of
    // pseudo-random bytes (incompressible, every byte value and alpha).
    const std::uint32_t w = 301, h = 157;
    std::vector<std::uint8_t> rgb(std::size_t(w) * h * 3);
    for (std::uint32_t y = 0; y < h; ++y)
        for (std::uint32_t x = 0; x < w; ++x) {
            std::uint8_t* p = &rgb[(std::size_t(y) * w + x) * 3];
            const bool square = (x / 40 + y / 40) % 3 == 0;
            p[0] = std::uint8_t(square ? 250 : x * 255 / w);
            p[1] = std::uint8_t(y * 255 / h);
            p[2] = std::uint8_t(square ? 10 : (x + y) & 0xFF);
        }
    round_trip(dir + "/gradient.png", w, h, 3, rgb);
    const long raw = long(rgb.size());
    const long png = file_size(dir + "/gradient.png");
    expect(png > 0 && png * 4 < raw, "a smooth picture is not compressed to under a quarter of its raw size");
    std::vector<std::uint8_t> rgba(std::size_t(64) * 48 * 4);
    std::uint32_t s = 12345;
    for (std::uint8_t& b : rgba) {
        s = s * 1664525u + 1013904223u;
        b = std::uint8_t(s >> 24);
    }
    round_trip(dir + "/noise.png", 64, 48, 4, rgba);
    round_trip(dir + "/one.png", 1, 1, 4, std::vector<std::uint8_t>{1, 2, 3, 4});

    expect(!example_png::write(dir + "/bad.png", 0, 4, 3, rgb.data()), "a zero width was accepted");
    expect(!example_png::write(dir + "/bad.png", 4, 4, 2, rgb.data()), "two channels were accepted");
    expect(!example_png::write(dir + "/bad.png", 4, 4, 3, nullptr), "no pixels were accepted");
    expect(!example_png::write(dir + "/bad.png", 1u << 16, 1, 3, rgb.data()), "a 65536 pixel wide image was accepted");
    expect(!exists(dir + "/bad.png"), "a refused image left a file");
    const std::string missing = dir + "/no-such-dir/x.png";
    expect(!example_png::write(missing, 4, 4, 3, rgb.data()), "a path in a missing folder was accepted");
    expect(!exists(missing) && !exists(missing + ".tmp"), "an unwritable path left a file");
    if (failures == 0) std::printf("png_check: %ld bytes raw, %ld as PNG; all checks passed\n", raw, png);
    return failures == 0 ? 0 : 1;
}
