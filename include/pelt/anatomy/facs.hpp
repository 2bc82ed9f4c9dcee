// pelt/anatomy/facs.hpp - the FACS action units pelt knows (numbers and names)
// and the named expressions built from them.
//
// The Facial Action Coding System (Ekman and Friesen, 1978) numbers the
// visible actions of the face. One table, shared data below every module that
// speaks of action units: the wrinkle runtime ties texture regions and
// furrows to them, the tissue model ties muscles to them, so one expression
// drives both.
//
// Complexity: O(units) per lookup (27 entries). Allocates nothing.
#ifndef PELT_ANATOMY_FACS_HPP
#define PELT_ANATOMY_FACS_HPP

#include "pelt/core/config.hpp"

#include <cstddef>
#include <cstdint>

PELT_NAMESPACE_BEGIN

/// A FACS action unit: its number and name.
struct action_unit_info {
    std::uint16_t number;
    const char* name;
};

/// The action units pelt knows (Ekman and Friesen's FACS), in number order.
inline const action_unit_info* facs_action_units(std::size_t* count) noexcept {
    static constexpr action_unit_info table[] = {
        {1, "Inner Brow Raiser"},     {2, "Outer Brow Raiser"},    {4, "Brow Lowerer"},
        {5, "Upper Lid Raiser"},      {6, "Cheek Raiser"},         {7, "Lid Tightener"},
        {9, "Nose Wrinkler"},         {10, "Upper Lip Raiser"},    {11, "Nasolabial Deepener"},
        {12, "Lip Corner Puller"},    {13, "Cheek Puffer"},        {14, "Dimpler"},
        {15, "Lip Corner Depressor"}, {16, "Lower Lip Depressor"}, {17, "Chin Raiser"},
        {18, "Lip Puckerer"},         {20, "Lip Stretcher"},       {22, "Lip Funneler"},
        {23, "Lip Tightener"},        {24, "Lip Pressor"},         {25, "Lips Part"},
        {26, "Jaw Drop"},             {27, "Mouth Stretch"},       {28, "Lip Suck"},
        {43, "Eyes Closed"},          {45, "Blink"},               {46, "Wink"},
    };
    if (count) *count = sizeof(table) / sizeof(table[0]);
    return table;
}

/// The FACS name of an action unit, or nullptr when pelt does not know it.
inline const char* action_unit_name(int au) noexcept {
    std::size_t n = 0;
    const action_unit_info* t = facs_action_units(&n);
    for (std::size_t i = 0; i < n; ++i)
        if (t[i].number == au) return t[i].name;
    return nullptr;
}

/// One action unit of a named expression, at an intensity in [0, 1].
struct expression_unit {
    std::uint16_t au;
    float intensity;
};

/// A named facial expression as a sum of action units (FACS-style coding of
/// the basic emotions, plus a blink), the set pelt's command, its morph-target
/// animations and the web viewer offer.
struct facs_expression {
    const char* name;
    const expression_unit* units;
    std::size_t count;
};

/// The named expressions, "neutral" first (no units).
inline const facs_expression* facs_expressions(std::size_t* count) noexcept {
    static constexpr expression_unit smile[] = {{6, 0.8f}, {12, 1.0f}};
    static constexpr expression_unit frown[] = {{4, 1.0f}, {15, 0.6f}};
    static constexpr expression_unit surprise[] = {{1, 1.0f}, {2, 1.0f}, {5, 0.6f}, {26, 0.5f}};
    static constexpr expression_unit anger[] = {{4, 1.0f}, {5, 0.5f}, {7, 0.8f}, {23, 0.7f}};
    static constexpr expression_unit disgust[] = {{9, 1.0f}, {10, 0.8f}, {15, 0.4f}};
    static constexpr expression_unit sadness[] = {{1, 0.8f}, {4, 0.6f}, {15, 0.8f}};
    static constexpr expression_unit snarl[] = {{9, 1.0f}, {10, 1.0f}, {25, 0.6f}};
    static constexpr expression_unit blink[] = {{45, 1.0f}};
    static constexpr facs_expression table[] = {
        {"neutral", nullptr, 0},   {"smile", smile, 2},     {"frown", frown, 2},     {"surprise", surprise, 4},
        {"anger", anger, 4},       {"disgust", disgust, 3}, {"sadness", sadness, 3}, {"snarl", snarl, 3},
        {"blink", blink, 1},
    };
    if (count) *count = sizeof(table) / sizeof(table[0]);
    return table;
}

/// The named expression `name` (exact, lower case), or nullptr.
inline const facs_expression* find_facs_expression(const char* name) noexcept {
    if (!name) return nullptr;
    std::size_t n = 0;
    const facs_expression* t = facs_expressions(&n);
    for (std::size_t i = 0; i < n; ++i) {
        const char *a = t[i].name, *b = name;
        while (*a && *a == *b) ++a, ++b;
        if (*a == 0 && *b == 0) return &t[i];
    }
    return nullptr;
}

PELT_NAMESPACE_END

#endif  // PELT_ANATOMY_FACS_HPP
