#include "pelt/core/status.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

namespace {

pelt::status fails_when(bool fail) {
    if (fail) return pelt::status::error(pelt::errc::invalid_argument, "value %d is out of range [%d, %d]", 7, 0, 5);
    return pelt::status::success();
}

pelt::status chained(bool fail) {
    PELT_TRY(fails_when(fail));
    return pelt::status::error(pelt::errc::io_error, "reached the end");
}

pelt::result<std::string> name_of(int i) {
    if (i < 0) return pelt::status::error(pelt::errc::invalid_argument, "negative id %d", i);
    return std::string("part.") + std::to_string(i);
}

}  // namespace

TEST(status, success_is_ok_and_empty) {
    const pelt::status s = pelt::status::success();
    EXPECT_TRUE(s.ok());
    EXPECT_TRUE(static_cast<bool>(s));
    EXPECT_EQ(s.code(), pelt::errc::ok);
    EXPECT_STREQ(s.message(), "");
}

TEST(status, error_formats_message) {
    const pelt::status s = fails_when(true);
    EXPECT_FALSE(s.ok());
    EXPECT_EQ(s.code(), pelt::errc::invalid_argument);
    EXPECT_STREQ(s.message(), "value 7 is out of range [0, 5]");
    EXPECT_STREQ(pelt::errc_name(s.code()), "invalid_argument");
}

TEST(status, long_messages_are_truncated_not_overflowed) {
    std::string big(5000, 'x');
    const pelt::status s = pelt::status::error(pelt::errc::parse_error, "%s", big.c_str());
    EXPECT_EQ(std::strlen(s.message()), static_cast<std::size_t>(PELT_STATUS_MESSAGE_CAPACITY - 1));
}

TEST(status, prepend_adds_context) {
    pelt::status s = pelt::status::error(pelt::errc::io_error, "cannot open");
    s.prepend("anatomy.glb: ");
    EXPECT_STREQ(s.message(), "anatomy.glb: cannot open");
}

TEST(status, try_returns_first_error) {
    EXPECT_EQ(chained(true).code(), pelt::errc::invalid_argument);
    EXPECT_EQ(chained(false).code(), pelt::errc::io_error);
}

TEST(result, holds_value_or_error) {
    auto ok = name_of(3);
    ASSERT_TRUE(ok.has_value());
    EXPECT_EQ(*ok, "part.3");
    EXPECT_EQ(ok->size(), 6u);
    EXPECT_TRUE(ok.error().ok());

    auto bad = name_of(-1);
    EXPECT_FALSE(bad.has_value());
    EXPECT_FALSE(static_cast<bool>(bad));
    EXPECT_STREQ(bad.error().message(), "negative id -1");
    EXPECT_EQ(bad.value_or("fallback"), "fallback");
}

TEST(result, copy_and_move_keep_state) {
    auto a = name_of(12);
    auto b = a;
    EXPECT_EQ(*b, "part.12");
    auto c = std::move(a);
    EXPECT_EQ(*c, "part.12");
    b = name_of(-2);
    EXPECT_FALSE(b.has_value());
    b = c;
    EXPECT_EQ(*b, "part.12");
    std::string moved = *std::move(c);
    EXPECT_EQ(moved, "part.12");
}
