// A failed result keeps its status in a block from PELT_ERROR_ALLOCATE: this
// binary installs a counting hook that can refuse, and checks that values
// never allocate, errors allocate one block each, moves hand the block over,
// every block is freed, and a refused block still leaves the right code.
#include <cstddef>
#include <cstdlib>

namespace {
int g_blocks_live = 0;
int g_blocks_made = 0;
bool g_refuse = false;
void* counting_allocate(std::size_t size) {
    if (g_refuse) return nullptr;
    ++g_blocks_live;
    ++g_blocks_made;
    return std::malloc(size);
}
void counting_deallocate(void* pointer, std::size_t) {
    --g_blocks_live;
    std::free(pointer);
}
}  // namespace

#define PELT_ERROR_ALLOCATE(size) counting_allocate(size)
#define PELT_ERROR_DEALLOCATE(pointer, size) counting_deallocate((pointer), (size))
#ifdef PELT_STATUS_BLOCK_SINGLE_HEADER
#include "pelt/pelt.hpp"  // single_include/: the whole SDK, with the hook above
#else
#include "pelt/core/status.hpp"
#endif

#include <gtest/gtest.h>

#include <string>
#include <utility>

namespace {

pelt::result<float> parse_ratio(float x) {
    if (!(x >= 0.0f && x <= 1.0f)) return pelt::status::error(pelt::errc::invalid_argument, "ratio %g is outside [0, 1]", x);
    return x;
}

}  // namespace

TEST(result_size, small_values_give_small_results) {
    static_assert(sizeof(pelt::result<float>) <= 16, "result<float> must stay small");
    static_assert(sizeof(pelt::result<double>) <= 16, "result<double> must stay small");
    static_assert(sizeof(pelt::result<void*>) <= 16, "result<void*> must stay small");
    static_assert(sizeof(pelt::result<std::string>) <= sizeof(std::string) + 8, "the error adds one tag, not a message");
    EXPECT_LT(sizeof(pelt::result<float>), sizeof(pelt::status) / 8);
}

TEST(result_block, values_never_allocate_errors_allocate_once) {
    g_blocks_made = 0;
    {
        auto good = parse_ratio(0.25f);
        ASSERT_TRUE(good.has_value());
        EXPECT_EQ(*good, 0.25f);
        auto copy = good;
        auto moved = std::move(copy);
        EXPECT_EQ(*moved, 0.25f);
        EXPECT_TRUE(good.error().ok());
        EXPECT_EQ(g_blocks_made, 0);

        auto bad = parse_ratio(2.0f);
        EXPECT_EQ(g_blocks_made, 1);
        EXPECT_EQ(g_blocks_live, 1);
        EXPECT_EQ(bad.error().code(), pelt::errc::invalid_argument);
        EXPECT_STREQ(bad.error().message(), "ratio 2 is outside [0, 1]");

        auto bad_copy = bad;  // a copy owns a block of its own
        EXPECT_EQ(g_blocks_live, 2);
        EXPECT_STREQ(bad_copy.error().message(), "ratio 2 is outside [0, 1]");

        auto bad_moved = std::move(bad_copy);  // a move hands the block over
        EXPECT_EQ(g_blocks_live, 2);
        EXPECT_STREQ(bad_moved.error().message(), "ratio 2 is outside [0, 1]");
        EXPECT_FALSE(bad_copy.has_value());

        bad_moved = good;  // assigning a value frees the block
        EXPECT_EQ(g_blocks_live, 1);
        EXPECT_EQ(*bad_moved, 0.25f);
        good = bad;  // assigning an error copies it
        EXPECT_EQ(g_blocks_live, 2);
        EXPECT_FALSE(good.has_value());
        EXPECT_STREQ(good.error().message(), "ratio 2 is outside [0, 1]");
    }
    EXPECT_EQ(g_blocks_live, 0);
}

TEST(result_block, refused_block_keeps_the_code) {
    g_refuse = true;
    auto bad = parse_ratio(-1.0f);
    g_refuse = false;
    ASSERT_FALSE(bad.has_value());
    EXPECT_EQ(bad.error().code(), pelt::errc::invalid_argument);
    EXPECT_NE(std::string(bad.error().message()).find("lost"), std::string::npos);
    auto copy = bad;  // a lost message stays lost, the code stays
    EXPECT_EQ(copy.error().code(), pelt::errc::invalid_argument);
    EXPECT_EQ(g_blocks_live, 0);
}
