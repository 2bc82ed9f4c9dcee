// pelt-creature command line: every option, its default, and the parser.
// The parser never exits or prints: it fills `options` or returns a message.
#ifndef PELT_CREATURE_CLI_HPP
#define PELT_CREATURE_CLI_HPP

#include <cstdint>
#include <string>
#include <vector>

namespace creature {

/// Exit codes (also listed in --help).
enum exit_code : int {
    exit_ok = 0,
    exit_usage = 1,      ///< unknown option, bad value
    exit_input = 2,      ///< anatomy or recipe file missing, unreadable or malformed
    exit_pipeline = 3,   ///< a stage failed: threshold unreachable, degenerate anatomy, preview check failed
    exit_write = 4,      ///< the .glb or a preview could not be written
};

/// One facial action unit of the Facial Action Coding System.
struct action_unit_info {
    int number;
    const char* name;
};
/// The action units --expression accepts, in FACS order.
const std::vector<action_unit_info>& action_units();
const action_unit_info* find_action_unit(int number);

struct action_unit_setting {
    int number = 0;
    float intensity = 1.0f;  ///< 0..1 (FACS letters A..E map to 0.2..1.0)
};

struct options {
    // output
    std::string out = "out/creature.glb";
    bool json = false;
    bool preview = true;
    bool browser_preview = false;  ///< previews from the web viewer in headless Chromium instead of the built-in renderer
    bool quiet = false;
    bool include_anatomy = false;
    bool draco = true;
    bool morph_targets = true;  ///< one morph target per action unit, expression animations
    bool morph_error = false;   ///< report the named expressions' linear-combination error
    int position_bits = 14, normal_bits = 10, uv_bits = 12, color_bits = 8;
    int texture_size = 512;
    bool planar_uvs = false;  ///< keep the bottom-up skin's planar UVs instead of the atlas
    // input
    std::string anatomy_file;  ///< empty: the built-in creature
    std::string recipe_file;   ///< empty: the built-in recipe, or one derived from the anatomy's part names
    std::string write_recipe;  ///< write the recipe used (read, built-in or derived) here as JSON
    float units = 0.0f;        ///< meters per unit of the anatomy file; 0: the file's own unit (else meters)
    // built-in creature variation
    std::uint64_t seed = 1;
    float size = 1.0f, snout_length = 1.0f, ear_size = 1.0f, eye_spacing = 1.0f;
    // skin
    int subdiv = 2;
    float threshold = 0.004f;  ///< meters (the built-in creature: times --size unless given)
    float step = 0.002f;       ///< meters (the built-in creature: times --size unless given)
    bool threshold_given = false, step_given = false;
    int max_iterations = 500;
    bool lips = true;
    bool allow_defects = false;  ///< write even when the fitted skin penetrates or intersects itself
    bool strict = false;         ///< fail (exit 3) instead of keeping the unfitted skin when the fit is rejected
    // fur
    bool fur = true;
    int fur_layers = 16;
    float fur_length = 0.012f;  ///< meters
    float fur_comb[3] = {0.0f, -0.6f, -1.0f};  ///< combing direction in the creature frame (+x left, +y up, +z forward)
    bool fur_comb_set = false;
    // wrinkles
    std::vector<action_unit_setting> expression;
    float age = -1.0f;  ///< years; < 0: no aging
    // machine
    int threads = 0;  ///< 0: all hardware threads
};

struct parse_outcome {
    enum kind_t { run, help, version, error } kind = run;
    std::string message;  ///< for error: what was wrong (one line, no usage)
};

/// The named expressions of --expression as a JSON object:
/// {"smile": {"AU6": 0.8, "AU12": 1}, ...} ("neutral" left out).
std::string named_expressions_json();

parse_outcome parse_command_line(options& out, int argc, const char* const* argv);
std::string help_text(const char* program);

}  // namespace creature

#endif  // PELT_CREATURE_CLI_HPP
