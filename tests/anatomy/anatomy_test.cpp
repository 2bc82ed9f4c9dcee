#include <gtest/gtest.h>

#include "pelt/anatomy/anatomy.hpp"

#include <cmath>
#include <cstring>
#include <string>

namespace {

pelt::anatomy_part eye(const char* name, float x) {
    pelt::anatomy_part p;
    p.name = name;
    p.kind = pelt::part_kind::organ;
    p.region = name + 6;  // "organ.eye.L" -> "eye.L"
    p.spheres.push_back({glm::vec3(x, 0.0f, 0.1f), 0.02f});
    return p;
}

TEST(Anatomy, ValidTwoEyes) {
    pelt::anatomy a;
    a.parts.push_back(eye("organ.eye.L", 0.05f));
    a.parts.push_back(eye("organ.eye.R", -0.05f));
    EXPECT_TRUE(pelt::validate(a).ok()) << pelt::validate(a).message();
    EXPECT_EQ(pelt::find_part(a, "organ.eye.R"), 1u);
    EXPECT_EQ(pelt::find_part(a, "organ.eye.X"), pelt::no_part);
}

TEST(Anatomy, ANameLongerThanANameStringIsAnError) {
    pelt::anatomy a;
    a.parts.push_back(eye("organ.eye.L", 0.05f));
    a.parts.push_back(eye("organ.eye.R", -0.05f));
    a.parts[1].name = std::string("organ.eye.R.") + std::string(pelt::name_string::capacity, 'x');
    ASSERT_TRUE(a.parts[1].name.truncated());
    const pelt::status s = pelt::validate(a);
    EXPECT_EQ(s.code(), pelt::errc::invalid_argument);
    EXPECT_NE(std::strstr(s.message(), "longer than 63 characters"), nullptr) << s.message();
}

TEST(Anatomy, EmptyIsAnError) {
    pelt::anatomy a;
    pelt::status s = pelt::validate(a);
    EXPECT_EQ(s.code(), pelt::errc::invalid_argument);
    EXPECT_NE(std::strstr(s.message(), "no parts"), nullptr);
}

TEST(Anatomy, WrongSideNamesThePart) {
    pelt::anatomy a;
    a.parts.push_back(eye("organ.eye.L", -0.05f));
    pelt::status s = pelt::validate(a);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(std::strstr(s.message(), "organ.eye.L"), nullptr) << s.message();
    EXPECT_NE(std::strstr(s.message(), "wrong side"), nullptr) << s.message();
}

TEST(Anatomy, BadValues) {
    pelt::anatomy a;
    a.parts.push_back(eye("organ.eye.L", 0.05f));
    a.parts[0].spheres[0].radius = 0.0f;
    EXPECT_NE(std::strstr(pelt::validate(a).message(), "radius"), nullptr);
    a.parts[0].spheres[0].radius = NAN;
    EXPECT_NE(std::strstr(pelt::validate(a).message(), "NaN"), nullptr);
    a.parts[0].spheres.clear();
    EXPECT_NE(std::strstr(pelt::validate(a).message(), "no geometry"), nullptr);
    a.parts[0].kind = pelt::part_kind::marker;
    EXPECT_NE(std::strstr(pelt::validate(a).message(), "marker"), nullptr);
    a.parts.clear();
    a.parts.push_back(eye("organ.eye.L", 0.05f));
    a.parts.push_back(eye("organ.eye.L", 0.05f));
    EXPECT_NE(std::strstr(pelt::validate(a).message(), "both named"), nullptr);
    a.parts.pop_back();
    a.parts[0].mesh.positions.push_back(glm::vec3(0.1f));
    a.parts[0].mesh.indices = {0, 0, 1};
    EXPECT_FALSE(pelt::validate(a).ok());
    a.parts[0].mesh.indices.clear();
    a.parts[0].mesh.positions.clear();
    a.plane.normal = glm::vec3(0.0f);
    EXPECT_NE(std::strstr(pelt::validate(a).message(), "mirror plane"), nullptr);
    a.plane.normal = glm::vec3(2.0f, 0.0f, 0.0f);
    EXPECT_TRUE(pelt::validate(a).ok());
    EXPECT_NEAR(a.plane.signed_distance(glm::vec3(3.0f, 1.0f, 1.0f)), 3.0f, 1e-6f);
    EXPECT_NEAR(a.plane.reflect(glm::vec3(3.0f, 1.0f, 1.0f)).x, -3.0f, 1e-6f);
    a.unit_scale = -1.0f;
    EXPECT_NE(std::strstr(pelt::validate(a).message(), "unit_scale"), nullptr);
}

}  // namespace
