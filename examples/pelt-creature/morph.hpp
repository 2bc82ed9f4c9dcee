// pelt-creature morph targets and expression animations.
//
// One morph target per FACS action unit the creature's tissue model supports
// (creature::supports_action_unit), named AU1, AU2, ... in FACS order: the
// skin's displacement with that unit alone at full intensity
// (creature::action_unit_displacement) as POSITION deltas, and the change of
// the skin's vertex normals (computed on the welded skin, so the atlas's
// seam copies get their welded vertex's delta and no seam shows) as NORMAL
// deltas. Every part that moves with the skin carries the same targets, in
// the same order (lips, fins and the mouth's loop index the welded skin):
//   * lips: each tube vertex moves with the rim vertex it follows (creature::lip_anchor),
//   * fur shells and fins (fins: POSITION deltas only): a strand point at height h over
//     skin vertex v sits at x_v + h offset_v + h^2 droop_v and moves with x_v (offset and
//     droop kept, as creature::skin_positions has it), so every shell's targets equal the
//     skin's and the writer stores them once,
//   * mouth interior: the cavity rebuilt from the deformed mouth opening (same topology),
//   * teeth and tongue: the lower teeth (below the mouth's line) and the tongue turn
//     rigidly about the jaw's hinge by the jaw's angle for that unit (AU25/26/27);
//     the upper teeth stay,
//   * eyes: zero targets (no supported action unit turns the eyeballs).
// Deltas shorter than an epsilon are left out, so the sparse accessors hold
// only what visibly moves.
#ifndef PELT_CREATURE_MORPH_HPP
#define PELT_CREATURE_MORPH_HPP

#include <pelt/creature.hpp>
#include <pelt/io/gltf.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace creature {

struct morph_options {
    float position_epsilon = 2e-5f;  ///< meters: shorter POSITION deltas are written as zero
    float normal_epsilon = 2e-3f;    ///< NORMAL deltas (unit normals) shorter than this are written as zero
    float animation_seconds = 1.0f;  ///< rest -> expression -> rest
};

/// The skin's displacement for each supported action unit, per exported skin
/// vertex (creature::action_unit_displacement: a seam copy of the atlas has
/// its welded vertex's displacement; computed once, used for the targets and
/// the linear-combination error).
struct action_unit_displacements {
    std::vector<int> aus;                      ///< FACS order
    std::vector<pelt::vector<glm::vec3>> skin; ///< one per action unit, one delta per exported skin vertex
    std::vector<int> unsupported_moving_nothing;  ///< supported by the table but moving no vertex past the epsilon
};

/// Per exported skin vertex: the welded skin vertex it moves with (the
/// tissue model's vertex, creature::welded_index; exported vertex v below
/// the welded count is welded vertex v, the atlas's seam copies follow).
/// Checks that the creature's tables agree before anything indexes them.
bool exported_skin_vertices(std::vector<std::uint32_t>& out, const pelt::creature& c, std::string& error);

bool compute_action_unit_displacements(action_unit_displacements& out, pelt::creature& c, const morph_options& o,
                                       float unit_scale, std::string& error);

struct morph_summary {
    std::size_t targets = 0;          ///< per mesh
    std::size_t meshes = 0;           ///< meshes carrying them
    std::size_t skin_deltas = 0;      ///< non-zero POSITION deltas on the skin, summed over targets
    std::size_t all_deltas = 0;       ///< non-zero POSITION deltas on every mesh
    std::size_t lower_jaw_teeth = 0;  ///< teeth vertices turning with the jaw
    std::size_t animations = 0;
};

/// Adds the targets to the scene's meshes (found by name: skin, lips,
/// eye.L/R, mouth.interior, teeth, tongue, fur.shell.NN, fur.fins).
bool add_morph_targets(pelt::scene& sc, const pelt::creature& c, const action_unit_displacements& d,
                       const pelt::creature_options& co, const morph_options& o, float unit_scale, morph_summary& sum,
                       const pelt::context& ctx, std::string& error);

/// One animation per named expression (pelt::facs_expressions(), neutral
/// left out) on every mesh with targets: weights 0 -> the expression's
/// intensities -> 0 over animation_seconds.
bool add_expression_animations(pelt::scene& sc, const action_unit_displacements& d, const morph_options& o,
                               morph_summary& sum, const pelt::context& ctx, std::string& error);

/// The linear-combination error of one named expression: the sum of the
/// skin's targets at its intensities against the tissue model settled with
/// the combination (creature::action_units_displacement), over the welded
/// skin vertices either moves by at least the position epsilon.
struct expression_error {
    std::string name;
    double max_m = 0.0, mean_m = 0.0;  ///< per vertex
    double largest_m = 0.0;            ///< the tissue model's largest displacement
    std::size_t vertices = 0;
};

bool linear_combination_errors(std::vector<expression_error>& out, pelt::creature& c, const action_unit_displacements& d,
                               const morph_options& o, float unit_scale, std::string& error);

}  // namespace creature

#endif  // PELT_CREATURE_MORPH_HPP
