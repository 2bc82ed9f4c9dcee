// Every pelt header in this TU and in odr_a.cpp: an inline function or
// variable defined differently, or a missing `inline`, fails to link.
#include "pelt/pelt.hpp"

int pelt_odr_b() { return static_cast<int>(pelt::default_context().alloc != nullptr); }
