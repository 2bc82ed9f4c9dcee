#include <gtest/gtest.h>

#include "pelt/skin/topology_rules.hpp"

#include <cstring>

namespace {

TEST(TopologyRules, AtMostTwoAndJoinsOnly) {
    pelt::vector<pelt::name_string> names;
    for (const char* n : {"skull", "eye.L", "mouth", "neck", "neck.lower", "jaw"}) names.push_back(n);
    pelt::vector<pelt::topology_rule> rules;
    pelt::topology_rule holes;
    holes.name = "holes";
    holes.kind = pelt::rule_kind::at_most_two;
    holes.regions = {"eye.L", "mouth"};
    rules.push_back(holes);
    pelt::topology_rule neck;
    neck.name = "neck";
    neck.kind = pelt::rule_kind::joins_only;
    neck.regions = {"neck.lower"};
    neck.allowed = {"neck"};
    rules.push_back(neck);
    auto c = pelt::compiled_rules::compile(rules, names);
    ASSERT_TRUE(c.has_value()) << c.error().message();
    auto v = [&](pelt::region_id a, pelt::region_id b, pelt::region_id d) {
        const pelt::region_id l[3] = {a, b, d};
        return c->violated(l);
    };
    // Breaking cases.
    EXPECT_EQ(v(1, 1, 1), 0);  // three eye-ring points: the triangle would close the eye
    EXPECT_EQ(v(2, 2, 2), 0);  // three mouth points
    EXPECT_EQ(v(4, 3, 5), 1);  // lower neck joined to the jaw
    EXPECT_EQ(v(4, 0, 3), 1);  // lower neck joined to the skull
    // Allowed.
    EXPECT_EQ(v(1, 1, 0), -1);
    EXPECT_EQ(v(2, 2, 5), -1);
    EXPECT_EQ(v(0, 0, 0), -1);  // not a hole region
    EXPECT_EQ(v(4, 4, 3), -1);
    EXPECT_EQ(v(4, 4, 4), -1);
    EXPECT_EQ(v(3, 3, 5), -1);  // neck (not lower) may join the jaw
}

TEST(TopologyRules, MissingRegionIsAnError) {
    pelt::vector<pelt::name_string> names;
    names.push_back("skull");
    pelt::vector<pelt::topology_rule> rules;
    pelt::topology_rule r;
    r.name = "holes";
    r.regions = {"eye.X"};
    rules.push_back(r);
    auto c = pelt::compiled_rules::compile(rules, names);
    ASSERT_FALSE(c.has_value());
    EXPECT_NE(std::strstr(c.error().message(), "eye.X"), nullptr);
    EXPECT_TRUE(pelt::compiled_rules::compile(rules, names, true).has_value());
    rules[0].kind = pelt::rule_kind::joins_only;
    rules[0].regions = {"skull"};
    EXPECT_NE(std::strstr(pelt::compiled_rules::compile(rules, names).error().message(), "allowed"), nullptr);
}

}  // namespace
