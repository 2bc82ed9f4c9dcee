// Test entry point: pelt assertions become test failures with file and line,
// then abort (continuing past a broken precondition is not meaningful).
#include <gtest/gtest.h>

#include "pelt/core/config.hpp"

int pelt_odr_a();
int pelt_odr_b();

namespace {
void test_assert_handler(const char* condition, const char* message, const char* file, int line) {
    ADD_FAILURE_AT(file, line) << "pelt assertion failed: " << message << " (" << condition << ")";
    std::fprintf(stderr, "%s:%d: pelt assertion failed: %s (%s)\n", file, line, message, condition);
    std::abort();
}
}  // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    pelt::set_assert_handler(&test_assert_handler);
    if (pelt_odr_a() + pelt_odr_b() != 2) return 2;
    return RUN_ALL_TESTS();
}
