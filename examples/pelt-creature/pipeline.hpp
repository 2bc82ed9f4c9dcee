// pelt-creature stages: anatomy -> skin -> warm towel -> lips -> fur ->
// wrinkles -> glTF, each timed and reported.
#ifndef PELT_CREATURE_PIPELINE_HPP
#define PELT_CREATURE_PIPELINE_HPP

#include "cli.hpp"
#include "report.hpp"

#include <pelt/core/context.hpp>

#include <string>

namespace creature {

struct pipeline_outcome {
    int exit_code = exit_ok;
    std::string message;
    unsigned long long triangles = 0;  ///< triangles in the written file (decoded counts)
    std::string recipe_json;           ///< --write-recipe: the recipe used, as JSON
};

int pipeline_stage_count(const options& o);

/// Runs every stage and writes the .glb to `glb_path`.
pipeline_outcome run_pipeline(const std::string& glb_path, const options& o, const pelt::context& ctx, progress& prog,
                              report& rep);

}  // namespace creature

#endif  // PELT_CREATURE_PIPELINE_HPP
