// pelt-creature: grows a creature (the built-in dog's head, or an anatomy
// from a file), fits its skin, grows lips and fur, paints wrinkles, and
// writes a Draco-compressed .glb with preview PNGs beside it.
//
// The stages are in pipeline.cpp; this file is the driver: options, the
// output files (nothing left behind on failure), previews, the report.
#include "cli.hpp"
#include "files.hpp"
#include "pipeline.hpp"
#include "raster_preview.hpp"
#include "report.hpp"
#include "thread_pool.hpp"

#include <pelt/pelt.hpp>

#include <cstdio>
#include <string>
#include <thread>

namespace {

const char* program_name(const char* argv0) {
    (void)argv0;
    return "pelt-creature";
}

int fail(const creature::options& o, int code, const std::string& message) {
    std::fprintf(stderr, "pelt-creature: error: %s\n", message.c_str());
    if (code == creature::exit_usage) std::fprintf(stderr, "Run 'pelt-creature --help' to see every option.\n");
    if (o.json) {
        std::printf("{\n  \"ok\": false,\n  \"exit_code\": %d,\n  \"error\": %s\n}\n", code,
                    creature::json_escape(message).c_str());
    }
    return code;
}

}  // namespace

int main(int argc, char** argv) {
    creature::options o;
    const creature::parse_outcome parsed = creature::parse_command_line(o, argc, argv);
    switch (parsed.kind) {
        case creature::parse_outcome::help:
            std::fputs(creature::help_text(program_name(argv[0])).c_str(), stdout);
            return creature::exit_ok;
        case creature::parse_outcome::version:
            std::printf("pelt-creature (pelt %s)\n", PELT_VERSION_STRING);
            return creature::exit_ok;
        case creature::parse_outcome::error:
            return fail(o, creature::exit_usage, parsed.message);
        case creature::parse_outcome::run:
            break;
    }

    // Inputs are checked before any work (and before the output directory is made).
    if (!o.anatomy_file.empty() && !creature::file_exists(o.anatomy_file))
        return fail(o, creature::exit_input, "--anatomy " + o.anatomy_file + ": no such file");
    if (!o.recipe_file.empty() && !creature::file_exists(o.recipe_file))
        return fail(o, creature::exit_input, "--recipe " + o.recipe_file + ": no such file");

    unsigned threads = o.threads > 0 ? static_cast<unsigned>(o.threads) : std::thread::hardware_concurrency();
    if (threads == 0) threads = 1;
    creature::thread_pool pool(threads - 1);
    pelt::context ctx;
    ctx.jobs = pool.job_system();

    creature::output_files files(o.out);
    std::string error;
    if (!files.prepare(error)) return fail(o, creature::exit_write, error);

    const int stage_count = creature::pipeline_stage_count(o) + (o.preview ? 1 : 0);
    creature::progress prog(o.quiet, stage_count);
    creature::report rep;
    creature::pipeline_outcome run = creature::run_pipeline(files.temp_glb(), o, ctx, prog, rep);
    if (run.exit_code != creature::exit_ok) {
        files.abandon();
        return fail(o, run.exit_code, run.message);
    }

    const std::string prefix = files.preview_prefix();
    const std::vector<std::string> stale = files.existing_previews();
    bool previews_fresh = false;
    if (o.preview) {
        prog.begin("preview");
        creature::preview_outcome pv =
            o.browser_preview ? creature::render_previews(files.temp_glb(), prefix, run.triangles, o.quiet)
                              : creature::render_previews_native(files.temp_glb(), prefix, run.triangles, ctx);
        if (pv.kind == creature::preview_outcome::failed) {
            prog.end("failed");
            files.abandon();
            return fail(o, creature::exit_pipeline,
                        pv.message + "\n(the .glb was not kept; rerun with --no-preview to keep it anyway)");
        }
        if (pv.kind == creature::preview_outcome::ok) {
            files.previews_written();
            previews_fresh = true;
            rep.stage("preview", prog.end("front, three-quarter"),
                      o.browser_preview ? "web viewer, headless chromium" : "built-in renderer");
            for (const std::string& p : files.preview_paths()) rep.preview(p);
        } else {
            rep.stage("preview", prog.end("skipped"), "skipped");
            rep.note(pv.message);
        }
    }
    // --write-recipe: written beside the .glb, kept only when the .glb is.
    const std::string recipe_tmp = o.write_recipe.empty() ? std::string() : o.write_recipe + ".tmp";
    if (!recipe_tmp.empty()) {
        std::FILE* f = std::fopen(recipe_tmp.c_str(), "wb");
        const bool wrote = f && std::fwrite(run.recipe_json.data(), 1, run.recipe_json.size(), f) == run.recipe_json.size();
        const bool closed = f && std::fclose(f) == 0;
        if (!wrote || !closed) {
            std::remove(recipe_tmp.c_str());
            files.abandon();
            return fail(o, creature::exit_write, "--write-recipe " + o.write_recipe + ": cannot write the file");
        }
    }
    if (!files.commit(error)) {
        if (!recipe_tmp.empty()) std::remove(recipe_tmp.c_str());
        files.abandon();
        return fail(o, creature::exit_write, error);
    }
    if (!recipe_tmp.empty()) {
        if (std::rename(recipe_tmp.c_str(), o.write_recipe.c_str()) != 0) {
            std::remove(recipe_tmp.c_str());
            return fail(o, creature::exit_write, "--write-recipe " + o.write_recipe + ": cannot rename the file into place");
        }
        rep.text("output", "recipe", "recipe", o.write_recipe);
    }
    // Previews of an earlier run beside the file no longer show it.
    if (!previews_fresh) {
        for (const std::string& p : stale) {
            if (std::remove(p.c_str()) == 0) rep.note("removed the stale preview " + p);
        }
    }

    rep.text("output", "file", "file", o.out);
    const unsigned long long bytes = creature::file_size(o.out);
    rep.add("output", "bytes", "file size", creature::format_bytes(bytes), std::to_string(bytes));
    if (o.json) {
        rep.print_json(stdout, o.out.c_str(), rep.stage_seconds());
    } else {
        rep.print_table(stdout);
    }
    return creature::exit_ok;
}
