#include <gtest/gtest.h>

#include <pelt/tissue/action_units.hpp>

#include <cmath>

TEST(action_units, facs_table_uses_known_action_units) {
    std::size_t n = 0;
    const pelt::facs_muscle_row* t = pelt::facs_muscle_table(&n);
    ASSERT_GT(n, 20u);
    for (std::size_t i = 0; i < n; ++i) EXPECT_NE(pelt::action_unit_name(t[i].au), nullptr) << t[i].au;
}

TEST(action_units, activations_from_names_and_intensities) {
    const char* names[] = {"frontalis.medial.L", "frontalis.medial.R", "corrugator.L", "procerus",
                           "zygomaticus_major.L", "orbicularis_oris", "frontalis.medialis", "something_else"};
    auto m = pelt::action_unit_map::from_names(names, 8);
    ASSERT_TRUE(m) << m.error().message();
    EXPECT_TRUE(m->drives(0) && m->drives(1) && m->drives(2) && m->drives(3) && m->drives(4) && m->drives(5));
    EXPECT_FALSE(m->drives(6));  // "frontalis.medialis" is not "frontalis.medial"
    EXPECT_FALSE(m->drives(7));
    ASSERT_TRUE(m->set(1, 0.7f).ok());
    EXPECT_FLOAT_EQ(m->activation(0), 0.7f);
    EXPECT_FLOAT_EQ(m->activation(1), 0.7f);
    EXPECT_FLOAT_EQ(m->activation(2), 0.0f);
    ASSERT_TRUE(m->set(4, 0.5f).ok());
    EXPECT_FLOAT_EQ(m->activation(2), 0.5f);
    EXPECT_FLOAT_EQ(m->activation(3), 0.5f);
    // Several units on one muscle add up and clamp at 1.
    ASSERT_TRUE(m->set(23, 1.0f).ok());
    ASSERT_TRUE(m->set(24, 1.0f).ok());
    EXPECT_FLOAT_EQ(m->activation(5), 1.0f);
    ASSERT_TRUE(m->set(24, 0.0f).ok());
    EXPECT_FLOAT_EQ(m->activation(5), 0.8f);
    // Jaw units are valid and move no skin muscle.
    EXPECT_TRUE(m->set(26, 1.0f).ok());
}

TEST(action_units, bad_input_is_reported) {
    const pelt::au_muscle rows[] = {{12, 0, 1.0f}};
    EXPECT_TRUE(pelt::action_unit_map::make(rows, 1, 1));
    const pelt::au_muscle unknown[] = {{3, 0, 1.0f}};
    EXPECT_FALSE(pelt::action_unit_map::make(unknown, 1, 1));
    const pelt::au_muscle out_of_range[] = {{12, 4, 1.0f}};
    EXPECT_FALSE(pelt::action_unit_map::make(out_of_range, 1, 2));
    const pelt::au_muscle negative[] = {{12, 0, -1.0f}};
    EXPECT_FALSE(pelt::action_unit_map::make(negative, 1, 1));
    EXPECT_FALSE(pelt::action_unit_map::make(nullptr, 3, 1));
    auto m = pelt::action_unit_map::make(rows, 1, 1);
    ASSERT_TRUE(m);
    EXPECT_FALSE(m->set(99, 0.5f).ok());
    EXPECT_FALSE(m->set(12, 1.5f).ok());
    EXPECT_FALSE(m->set(12, -0.1f).ok());
    EXPECT_FALSE(m->set(12, std::nanf("")).ok());
}

TEST(action_units, named_expressions_use_known_units_once_each) {
    std::size_t n = 0;
    const pelt::facs_expression* e = pelt::facs_expressions(&n);
    ASSERT_GE(n, 9u);
    EXPECT_STREQ(e[0].name, "neutral");
    EXPECT_EQ(e[0].count, 0u);
    for (std::size_t i = 0; i < n; ++i) {
        SCOPED_TRACE(e[i].name);
        EXPECT_EQ(pelt::find_facs_expression(e[i].name), &e[i]);
        for (std::size_t j = 0; j < i; ++j) EXPECT_STRNE(e[i].name, e[j].name);
        if (i > 0) {
            EXPECT_GT(e[i].count, 0u);
        }
        for (std::size_t k = 0; k < e[i].count; ++k) {
            EXPECT_NE(pelt::action_unit_name(e[i].units[k].au), nullptr) << "AU" << e[i].units[k].au;
            EXPECT_GT(e[i].units[k].intensity, 0.0f);
            EXPECT_LE(e[i].units[k].intensity, 1.0f);
            for (std::size_t q = 0; q < k; ++q) EXPECT_NE(e[i].units[k].au, e[i].units[q].au);
        }
    }
    for (const char* name : {"smile", "frown", "surprise", "anger", "disgust", "sadness", "snarl", "blink"})
        EXPECT_NE(pelt::find_facs_expression(name), nullptr) << name;
    EXPECT_EQ(pelt::find_facs_expression("Smile"), nullptr);
    EXPECT_EQ(pelt::find_facs_expression("smil"), nullptr);
    EXPECT_EQ(pelt::find_facs_expression("smiles"), nullptr);
    EXPECT_EQ(pelt::find_facs_expression(""), nullptr);
    EXPECT_EQ(pelt::find_facs_expression(nullptr), nullptr);
}
