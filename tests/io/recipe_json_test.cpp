#include <gtest/gtest.h>

#include "pelt/io/recipe_json.hpp"
#include "pelt/anatomy/builtin_creature.hpp"

#include <cstring>
#include <string>
#include <initializer_list>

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

TEST(RecipeJson, ErrorsNameLineAndColumn) {
    // Duplicate keys, anywhere: the later one is named with its position.
    auto r = parse("{\"generators\": [{\"name\": \"a\",\n  \"kind\": \"points\", \"kind\": \"points\"}]}");
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(std::strstr(r.error().message(), "line 2 column 21"), nullptr) << r.error().message();
    EXPECT_NE(std::strstr(r.error().message(), "duplicate key \"kind\""), nullptr) << r.error().message();
    // A wrong type: the field's value is located.
    r = parse("{\"generators\": [\n  {\"name\": \"e\", \"kind\": \"eyelid_ring\", \"count\": \"ten\"}]}");
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(std::strstr(r.error().message(), "field 'count' (line 2 column 49) must be an integer"), nullptr)
        << r.error().message();
    // A syntax error: nlohmann-json's description, pelt's position.
    r = parse("{\"generators\": [\n\n   {\"name\": tru}]}");
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(std::strstr(r.error().message(), "JSON line 3 column"), nullptr) << r.error().message();
    EXPECT_EQ(std::strstr(r.error().message(), "json.exception"), nullptr) << r.error().message();
    // Wrong types everywhere a value is read never abort (the fuzzer checks the rest).
    for (const char* b : {"{\"generators\": {}}", "{\"generators\": [1]}", "{\"outline\": [1]}", "{\"rules\": [[]]}",
                          "{\"generators\": [{\"name\": \"x\", \"kind\": \"points\", \"points\": [[1, 2, \"3\"]]}]}",
                          "{\"generators\": [{\"name\": \"x\", \"kind\": \"points\", \"which\": [true]}]}",
                          "{\"generators\": [{\"name\": \"x\", \"kind\": \"marker_axis\", \"radii\": [1e39]}]}",
                          "{\"generators\": [{\"name\": \"x\", \"kind\": \"points\", \"direction\": [0, -4e38, 0]}]}", "[]", "3",
                          "null"}) {
        auto e = parse(b);
        ASSERT_FALSE(e.has_value()) << b;
        EXPECT_EQ(e.error().code(), pelt::errc::parse_error) << b;
    }
}

void expect_same_recipe(const pelt::skin_recipe& a, const pelt::skin_recipe& b) {
    ASSERT_EQ(a.generators.size(), b.generators.size());
    for (std::size_t i = 0; i < a.generators.size(); ++i) {
        const pelt::feature_generator &x = a.generators[i], &y = b.generators[i];
        EXPECT_EQ(x.name, y.name);
        EXPECT_EQ(x.kind, y.kind) << x.name.c_str();
        EXPECT_EQ(x.parts, y.parts) << x.name.c_str();
        EXPECT_EQ(x.source, y.source) << x.name.c_str();
        EXPECT_EQ(x.region, y.region) << x.name.c_str();
        EXPECT_EQ(x.ring_regions, y.ring_regions) << x.name.c_str();
        EXPECT_EQ(x.count, y.count) << x.name.c_str();
        EXPECT_EQ(x.threshold, y.threshold) << x.name.c_str();  // bit-exact: floats are written to round-trip
        EXPECT_EQ(x.distance, y.distance) << x.name.c_str();
        EXPECT_EQ(x.inclination_deg, y.inclination_deg) << x.name.c_str();
        EXPECT_EQ(x.direction, y.direction) << x.name.c_str();
        EXPECT_EQ(x.radii, y.radii) << x.name.c_str();
        EXPECT_EQ(x.angle_begin_deg, y.angle_begin_deg) << x.name.c_str();
        EXPECT_EQ(x.angle_end_deg, y.angle_end_deg) << x.name.c_str();
        EXPECT_EQ(x.t_begin, y.t_begin) << x.name.c_str();
        EXPECT_EQ(x.t_end, y.t_end) << x.name.c_str();
        EXPECT_EQ(x.which, y.which) << x.name.c_str();
        EXPECT_EQ(x.projected_rings, y.projected_rings) << x.name.c_str();
        EXPECT_EQ(x.ring_begin, y.ring_begin) << x.name.c_str();
        EXPECT_EQ(x.ring_end, y.ring_end) << x.name.c_str();
        EXPECT_EQ(x.hole, y.hole) << x.name.c_str();
        EXPECT_EQ(x.closed, y.closed) << x.name.c_str();
        EXPECT_EQ(x.midline, y.midline) << x.name.c_str();
        EXPECT_EQ(x.project, y.project) << x.name.c_str();
        EXPECT_EQ(x.points, y.points) << x.name.c_str();
    }
    EXPECT_EQ(a.outline, b.outline);
    ASSERT_EQ(a.rules.size(), b.rules.size());
    for (std::size_t i = 0; i < a.rules.size(); ++i) {
        EXPECT_EQ(a.rules[i].name, b.rules[i].name);
        EXPECT_EQ(a.rules[i].kind, b.rules[i].kind);
        EXPECT_EQ(a.rules[i].regions, b.rules[i].regions);
        EXPECT_EQ(a.rules[i].allowed, b.rules[i].allowed);
    }
}

TEST(RecipeJson, WrittenRecipesReadBackTheSame) {
    pelt::creature_params p;
    p.snout_length = 1.3f;
    p.size = 0.7f;
    const pelt::skin_recipe builtin = pelt::builtin_creature_recipe(p);
    const std::string text = pelt::write_skin_recipe_json(builtin);
    auto back = parse(text);
    ASSERT_TRUE(back.has_value()) << back.error().message();
    expect_same_recipe(builtin, *back);
    EXPECT_EQ(pelt::write_skin_recipe_json(*back), text);
    EXPECT_NE(text.find("\"distance\": 0.00105"), std::string::npos) << "floats print as their shortest decimals";

    // Every field away from its default, and names that need escapes.
    const std::string all = R"({"generators": [
      {"name": "m\"1\u00e9", "kind": "muscle_path", "parts": ["muscle.a", "muscle.b"], "region": "cheek", "count": 5,
       "threshold": 0.1, "direction": [0.25, -1, 3e-7], "t_begin": 0.125, "t_end": 0.875},
      {"name": "ax", "kind": "marker_axis", "parts": ["marker.a", "marker.b"], "ring_regions": ["r0", "r1"],
       "radii": [0.01, 0.02], "angle_begin_deg": -45, "angle_end_deg": 30, "projected_rings": 2, "ring_begin": 1,
       "ring_end": 3, "hole": true, "closed": true, "midline": true, "project": false},
      {"name": "eye", "kind": "eyelid_ring", "part": "organ.eye", "distance": 0.003, "inclination_deg": 50},
      {"name": "ext", "kind": "extremes", "part": "bone.skull", "which": ["left", "down", "front"]},
      {"name": "d", "kind": "displaced", "source": "ext", "direction": [0, 0.5, 0]},
      {"name": "pts", "kind": "points", "points": [[0.1, 0.2, 0.3], [-1e-3, 1e3, 0]]}],
     "outline": ["ext", "-pts"],
     "rules": [{"kind": "at_most_two", "regions": ["eye"]},
               {"name": "n", "kind": "joins_only", "regions": ["a"], "allowed": ["a", "b"]}]})";
    auto r = parse(all);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    const std::string all_text = pelt::write_skin_recipe_json(*r);
    auto all_back = parse(all_text);
    ASSERT_TRUE(all_back.has_value()) << all_back.error().message() << "\n" << all_text;
    expect_same_recipe(*r, *all_back);
    EXPECT_EQ(r->generators[1].which, 0);
    EXPECT_EQ(r->generators[3].which, pelt::extreme_left | pelt::extreme_down | pelt::extreme_front);
    EXPECT_FALSE(all_back->generators[1].project);
    EXPECT_EQ(all_back->generators[0].name, "m\"1\xc3\xa9");
    // A changed recipe writes different text (the comparison above can fail).
    r->generators[2].distance = 0.004f;
    EXPECT_NE(pelt::write_skin_recipe_json(*r), all_text);
}

TEST(RecipeJson, UnicodeEscapes) {
    auto r = parse(R"({"generators": [{"name": "\u00e9\ud83d\ude00\n", "kind": "points"}]})");
    ASSERT_TRUE(r.has_value()) << r.error().message();
    EXPECT_EQ(r->generators[0].name, "\xc3\xa9\xf0\x9f\x98\x80\n");
}

}  // namespace
