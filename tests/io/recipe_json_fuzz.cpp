// libFuzzer target: the JSON skin recipe reader must turn any bytes into a
// recipe or a clear parse error, never a crash, an abort or a hang; a recipe
// it reads, written again, reads back and writes to the same text.
#include "pelt/io/recipe_json.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto r = pelt::read_skin_recipe_json(reinterpret_cast<const char*>(data), size);
    if (!r.has_value()) return r.error().message()[0] == '\0' ? 1 : 0;
    const std::string text = pelt::write_skin_recipe_json(*r);
    auto back = pelt::read_skin_recipe_json(text.data(), text.size());
    if (!back.has_value()) {
        std::fprintf(stderr, "a written recipe does not read back: %s\n%s\n", back.error().message(), text.c_str());
        std::abort();
    }
    if (pelt::write_skin_recipe_json(*back) != text) {
        std::fprintf(stderr, "a recipe read back writes different text:\n%s\n", text.c_str());
        std::abort();
    }
    return 0;
}
