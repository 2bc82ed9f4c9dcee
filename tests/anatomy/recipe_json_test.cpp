#include <gtest/gtest.h>

#include "pelt/anatomy/recipe_json.hpp"

#include <cstring>
#include <string>

namespace {

pelt::result<pelt::skin_recipe> parse(const std::string& s) { return pelt::read_skin_recipe_json(s.data(), s.size()); }

TEST(RecipeJson, ReadsGeneratorsOutlineRules) {
    const std::string text = R"({
  "generators": [
    {"name": "eye.L", "kind": "eyelid_ring", "parts": ["organ.eye.L"], "count": 12, "distance": 0.003,
     "inclination_deg": 50, "hole": true, "closed": true, "direction": [1, 0, 0.5]},
    {"name": "nose", "kind": "nose_outline", "part": "organ.nose", "angle_begin_deg": -30, "angle_end_deg": 60},
    {"name": "ext", "kind": "extremes", "part": "bone.skull", "which": ["up", "back"], "threshold": 1e-3},
    {"name": "pts", "kind": "points", "region": "skull", "points": [[0, 1, 2], [3, 4, 5.5]]}
  ],
  "outline": ["nose", "-ext"],
  "rules": [{"name": "holes", "kind": "at_most_two", "regions": ["eye.L", "mouth"]},
            {"name": "neck", "kind": "joins_only", "regions": ["neck.lower"], "allowed": ["neck", "neck.lower"]}]
})";
    auto r = parse(text);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    ASSERT_EQ(r->generators.size(), 4u);
    EXPECT_EQ(r->generators[0].kind, pelt::generator_kind::eyelid_ring);
    EXPECT_EQ(r->generators[0].count, 12);
    EXPECT_FLOAT_EQ(r->generators[0].distance, 0.003f);
    EXPECT_TRUE(r->generators[0].closed);
    EXPECT_FLOAT_EQ(r->generators[0].direction.z, 0.5f);
    EXPECT_EQ(r->generators[1].kind, pelt::generator_kind::plane_outline);
    EXPECT_EQ(r->generators[1].parts[0], "organ.nose");
    EXPECT_EQ(r->generators[2].which, pelt::extreme_up | pelt::extreme_back);
    EXPECT_FLOAT_EQ(r->generators[3].points[1].z, 5.5f);
    ASSERT_EQ(r->outline.size(), 2u);
    EXPECT_EQ(r->outline[1], "-ext");
    ASSERT_EQ(r->rules.size(), 2u);
    EXPECT_EQ(r->rules[1].kind, pelt::rule_kind::joins_only);
    EXPECT_EQ(r->rules[1].allowed[1], "neck.lower");
}

TEST(RecipeJson, StrictJson) {
    const char* bad[] = {"", "{", "{\"generators\": [],}", "[1, 2", "{\"a\": 01}", "{\"a\": 1, \"a\": 2}", "{\"a\": tru}",
                         "{\"a\": \"x\ny\"}", "{\"a\": \"\\q\"}", "{\"a\": 1} x", "{\"a\": \"\\ud800\"}", "{/*c*/}",
                         "{\"a\": 1e999}", "{\"a\": -}", "{\"a\": .5}"};
    for (const char* b : bad) {
        auto r = parse(b);
        ASSERT_FALSE(r.has_value()) << b;
        EXPECT_EQ(r.error().code(), pelt::errc::parse_error) << b;
    }
    std::string deep(100, '[');
    EXPECT_NE(std::strstr(parse(deep).error().message(), "deeper"), nullptr);
    auto e = parse("{\n  \"generators\": [\n    {\"name\": \"a\" \"kind\": 1}]}");
    ASSERT_FALSE(e.has_value());
    EXPECT_NE(std::strstr(e.error().message(), "line 3"), nullptr) << e.error().message();
}

TEST(RecipeJson, FieldErrorsNameTheGeneratorAndField) {
    auto r = parse(R"({"generators": [{"name": "eye.L", "kind": "eyelid_ring", "count": 2.5}]})");
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(std::strstr(r.error().message(), "'eye.L'"), nullptr) << r.error().message();
    EXPECT_NE(std::strstr(r.error().message(), "'count'"), nullptr) << r.error().message();
    r = parse(R"({"generators": [{"name": "x", "kind": "points", "coutn": 2}]})");
    EXPECT_NE(std::strstr(r.error().message(), "'coutn'"), nullptr) << r.error().message();
    r = parse(R"({"generators": [{"name": "x", "kind": "spiral"}]})");
    EXPECT_NE(std::strstr(r.error().message(), "'kind'"), nullptr) << r.error().message();
    r = parse(R"({"generators": [{"kind": "points"}]})");
    EXPECT_NE(std::strstr(r.error().message(), "'name'"), nullptr) << r.error().message();
    r = parse(R"({"generators": [{"name": "x", "kind": "points", "direction": [1, 2]}]})");
    EXPECT_NE(std::strstr(r.error().message(), "three numbers"), nullptr) << r.error().message();
    r = parse(R"({"generators": [{"name": "x", "kind": "points"}], "rules": [{"kind": "joins_only", "regions": ["a"]}]})");
    EXPECT_NE(std::strstr(r.error().message(), "allowed"), nullptr) << r.error().message();
    r = parse(R"({"generator": []})");
    EXPECT_NE(std::strstr(r.error().message(), "'generator'"), nullptr) << r.error().message();
    EXPECT_EQ(pelt::read_skin_recipe_file("/nonexistent/recipe.json").error().code(), pelt::errc::io_error);
}

TEST(RecipeJson, UnicodeEscapes) {
    auto r = parse(R"({"generators": [{"name": "\u00e9\ud83d\ude00\n", "kind": "points"}]})");
    ASSERT_TRUE(r.has_value()) << r.error().message();
    EXPECT_EQ(r->generators[0].name, "\xc3\xa9\xf0\x9f\x98\x80\n");
}

}  // namespace
