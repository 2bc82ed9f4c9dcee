#include "pelt/core/name.hpp"

#include <gtest/gtest.h>

#include <string>
#include <type_traits>

TEST(name_string, compares_with_every_string_type_and_converts_back) {
    const pelt::name_string n("muscle.masseter.L");
    const std::string s = "muscle.masseter.L";
    const std::string_view v = s;
    EXPECT_TRUE(n == s && s == n && n == v && v == n && n == "muscle.masseter.L" && "muscle.masseter.L" == n);
    EXPECT_TRUE(n != "muscle.masseter.R" && std::string("x") != n);
    const std::string back = n;
    EXPECT_EQ(back, s);
    EXPECT_EQ(n.size(), s.size());
    EXPECT_STREQ(n.c_str(), s.c_str());
    pelt::name_string m;
    EXPECT_TRUE(m.empty());
    m = s;
    EXPECT_EQ(m, n);
    m.clear();
    m.append("marker.ear.").append("L.").append_number(12);
    EXPECT_EQ(m, "marker.ear.L.12");
    EXPECT_LT(pelt::name_string("a"), pelt::name_string("b"));
}

TEST(name_string, holds_its_characters_in_place_and_flags_what_does_not_fit) {
    static_assert(std::is_trivially_copyable<pelt::name_string>::value, "names copy without allocating");
    const std::string longest(pelt::name_string::capacity, 'x');
    const pelt::name_string fits(longest);
    EXPECT_FALSE(fits.truncated());
    EXPECT_EQ(fits.size(), pelt::name_string::capacity);
    const pelt::name_string cut(longest + "y");
    EXPECT_TRUE(cut.truncated());
    EXPECT_EQ(cut.size(), pelt::name_string::capacity);
    EXPECT_EQ(cut, longest);
    pelt::name_string grown(longest);
    grown.push_back('z');
    EXPECT_TRUE(grown.truncated());
    grown = "short";
    EXPECT_FALSE(grown.truncated());
}
