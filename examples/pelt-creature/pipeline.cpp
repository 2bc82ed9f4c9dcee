// pelt-creature stages.
#include "pipeline.hpp"

#include <pelt/pelt.hpp>

namespace creature {

int pipeline_stage_count(const options& o) {
    (void)o;
    return 1;
}

pipeline_outcome run_pipeline(const std::string& glb_path, const options& o, const pelt::context& ctx, progress& prog,
                              report& rep) {
    (void)glb_path;
    (void)o;
    (void)ctx;
    (void)rep;
    prog.begin("anatomy");
    prog.end("not available");
    pipeline_outcome r;
    r.exit_code = exit_pipeline;
    r.message = "this build of pelt-creature has no skin or glTF stage yet";
    return r;
}

}  // namespace creature
