#include "pelt/geometry/delaunay.hpp"
#include <cstdint>
#include <cstddef>
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t){return 0;}
