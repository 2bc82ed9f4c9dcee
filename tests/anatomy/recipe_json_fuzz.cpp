// libFuzzer target: the JSON skin recipe reader must turn any bytes into a
// recipe or a clear parse error, never a crash, an abort or a hang.
#include "pelt/anatomy/recipe_json.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto r = pelt::read_skin_recipe_json(reinterpret_cast<const char*>(data), size);
    if (r.has_value()) {
        std::size_t n = 0;
        for (const pelt::feature_generator& g : r->generators) n += g.name.size() + g.parts.size();
        return n == std::size_t(-1) ? 1 : 0;
    }
    return r.error().message()[0] == '\0' ? 1 : 0;
}
