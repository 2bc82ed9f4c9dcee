// pelt-creature command line parsing and help.
#include "cli.hpp"

#include <pelt/anatomy/facs.hpp>
#include <pelt/wrinkles/runtime.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace creature {

const std::vector<action_unit_info>& action_units() {
    // pelt's own FACS table (the wrinkle runtime accepts exactly these).
    static const std::vector<action_unit_info> table = [] {
        std::vector<action_unit_info> t;
        std::size_t n = 0;
        const pelt::action_unit_info* aus = pelt::facs_action_units(&n);
        for (std::size_t i = 0; i < n; ++i) t.push_back({aus[i].number, aus[i].name});
        return t;
    }();
    return table;
}

const action_unit_info* find_action_unit(int number) {
    for (const action_unit_info& au : action_units())
        if (au.number == number) return &au;
    return nullptr;
}

namespace {

// "AU6=0.8,AU12=1": a named expression's units in --expression syntax.
std::string expression_units(const pelt::facs_expression& e) {
    std::string out;
    for (std::size_t i = 0; i < e.count; ++i) {
        char buf[32];
        std::snprintf(buf, sizeof(buf), "%sAU%u=%g", i ? "," : "", unsigned(e.units[i].au), double(e.units[i].intensity));
        out += buf;
    }
    return out;
}

std::string format(const char* fmt, const char* a = "", const char* b = "") {
    char buf[512];
    std::snprintf(buf, sizeof(buf), fmt, a, b);
    return buf;
}

bool parse_float(const char* s, float& out) {
    if (!s || !*s) return false;
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(s, &end);
    if (errno != 0 || end == s || *end != '\0' || !std::isfinite(v)) return false;
    out = static_cast<float>(v);
    return std::isfinite(out);
}

bool parse_int(const char* s, long long& out) {
    if (!s || !*s) return false;
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(s, &end, 10);
    if (errno != 0 || end == s || *end != '\0') return false;
    out = v;
    return true;
}

bool parse_u64(const char* s, std::uint64_t& out) {
    if (!s || !*s || *s == '-') return false;
    errno = 0;
    char* end = nullptr;
    const unsigned long long v = std::strtoull(s, &end, 0);
    if (errno != 0 || end == s || *end != '\0') return false;
    out = v;
    return true;
}

}  // namespace

std::string named_expressions_json() {
    std::string s = "{";
    std::size_t n = 0;
    const pelt::facs_expression* t = pelt::facs_expressions(&n);
    for (std::size_t k = 0; k < n; ++k) {
        if (t[k].count == 0) continue;  // neutral
        if (s.size() > 1) s += ',';
        s += std::string("\"") + t[k].name + "\":{";
        for (std::size_t i = 0; i < t[k].count; ++i) {
            char buf[48];
            std::snprintf(buf, sizeof(buf), "%s\"AU%u\":%.9g", i ? "," : "", unsigned(t[k].units[i].au),
                          double(t[k].units[i].intensity));
            s += buf;
        }
        s += '}';
    }
    return s + "}";
}

namespace {

bool parse_expression(const char* text, std::vector<action_unit_setting>& out, std::string& error) {
    if (const pelt::facs_expression* e = pelt::find_facs_expression(text)) {
        out.clear();
        if (e->count == 0) return true;
        return parse_expression(expression_units(*e).c_str(), out, error);
    }
    out.clear();
    std::string s(text);
    std::size_t start = 0;
    while (start <= s.size()) {
        std::size_t comma = s.find(',', start);
        if (comma == std::string::npos) comma = s.size();
        std::string item = s.substr(start, comma - start);
        start = comma + 1;
        if (item.empty()) {
            if (comma == s.size()) break;
            error = "--expression has an empty item (two commas in a row?)";
            return false;
        }
        std::string au = item, level;
        const std::size_t eq = item.find('=');
        if (eq != std::string::npos) {
            au = item.substr(0, eq);
            level = item.substr(eq + 1);
        }
        if (au.size() < 3 || (au[0] != 'A' && au[0] != 'a') || (au[1] != 'U' && au[1] != 'u')) {
            error = format("--expression item '%s' does not name an action unit: write AU<number>=<intensity>, e.g. AU12=0.8",
                           item.c_str());
            return false;
        }
        long long number = 0;
        if (!parse_int(au.c_str() + 2, number) || !find_action_unit(static_cast<int>(number))) {
            error = format("--expression: %s is not an action unit pelt models (see --help for the list)", au.c_str());
            return false;
        }
        float intensity = 1.0f;
        if (!level.empty()) {
            if (level.size() == 1 && ((level[0] >= 'A' && level[0] <= 'E') || (level[0] >= 'a' && level[0] <= 'e'))) {
                const char c = static_cast<char>(level[0] & ~0x20);
                intensity = 0.2f * static_cast<float>(c - 'A' + 1);
            } else if (!parse_float(level.c_str(), intensity) || intensity < 0.0f || intensity > 1.0f) {
                error = format("--expression: intensity '%s' of %s must be a number from 0 to 1 or a FACS letter A-E",
                               level.c_str(), au.c_str());
                return false;
            }
        }
        for (const action_unit_setting& e : out) {
            if (e.number == number) {
                error = format("--expression names %s twice", au.c_str());
                return false;
            }
        }
        out.push_back({static_cast<int>(number), intensity});
    }
    return true;
}

bool parse_vec3(const char* s, float out[3]) {
    if (!s) return false;
    std::string t(s);
    float v[3];
    std::size_t start = 0;
    for (int i = 0; i < 3; ++i) {
        std::size_t comma = t.find(',', start);
        if ((i < 2) != (comma != std::string::npos)) return false;
        if (comma == std::string::npos) comma = t.size();
        if (!parse_float(t.substr(start, comma - start).c_str(), v[i])) return false;
        start = comma + 1;
    }
    if (std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) < 1e-6f) return false;
    for (int i = 0; i < 3; ++i) out[i] = v[i];
    return true;
}

}  // namespace

std::string help_text(const char* program) {
    std::string h;
    char line[1536];
    auto add = [&](const char* text) { h += text; };
    const options d;
    std::snprintf(line, sizeof(line),
                  "usage: %s [options]\n"
                  "\n"
                  "Grows a creature's skin from its anatomy (bones, muscles, organs, marker spheres),\n"
                  "fits it with the warm-towel method, grows lips along the mouth, covers it with shell\n"
                  "fur, paints expression and age wrinkles into its color map, and writes a\n"
                  "Draco-compressed glTF 2.0 binary with front and three-quarter preview PNGs beside it.\n"
                  "\n"
                  "With no options it builds pelt's built-in creature (a dog's head) into %s.\n"
                  "\n",
                  program, d.out.c_str());
    add(line);
    add("Output:\n");
    std::snprintf(line, sizeof(line), "  -o, --out FILE.glb        where to write the creature (default %s); the\n"
                                      "                            previews go beside it as FILE.front.png, FILE.three-quarter.png\n",
                  d.out.c_str());
    add(line);
    add("      --include-anatomy     also write every anatomy part as a node named after it\n"
        "                            (bone.skull, muscle.masseter.L, organ.eye.L, marker.neck.0, ...)\n"
        "      --no-draco            write plain (uncompressed) accessors instead of KHR_draco_mesh_compression\n"
        "      --no-morph-targets    leave out the morph targets (one per action unit, named AU1, AU2, ...\n"
        "                            on the skin and every part that follows it) and the expression animations\n"
        "      --morph-error         report, per named expression, how far the sum of its morph targets lies\n"
        "                            from the tissue model run with the combination (max and mean, mm)\n");
    std::snprintf(line, sizeof(line),
                  "      --quantize-position BITS  Draco position bits, 1-30 (default %d)\n"
                  "      --quantize-normal BITS    Draco normal bits, 1-30 (default %d)\n"
                  "      --quantize-uv BITS        Draco texture coordinate bits, 1-30 (default %d)\n"
                  "      --quantize-color BITS     Draco color bits, 1-30 (default %d)\n"
                  "      --texture-size N      fur and wrinkle texture size in pixels, 16-4096 (default %d)\n"
                  "      --planar-uvs          keep the skin's two planar UV charts instead of its atlas\n",
                  d.position_bits, d.normal_bits, d.uv_bits, d.color_bits, d.texture_size);
    add(line);
    add("      --no-preview          do not render preview PNGs\n"
        "      --browser-preview     render the previews in the web viewer (three.js in headless Chromium; needs\n"
        "                            node, chromium and tools/setup.sh) instead of pelt-creature's own renderer\n"
        "      --json                print the report as JSON on stdout instead of the table\n"
        "  -q, --quiet               no progress lines on stderr (errors are still printed)\n"
        "\n");
    add("Input (default: the built-in creature):\n"
        "      --anatomy FILE        anatomy from FILE: a .glb/.gltf whose node names follow the convention\n"
        "                            above, or a .json listing OFF/OBJ meshes, spheres and capsules per part\n"
        "      --recipe FILE         feature points and topology rules (.json); without it the recipe is\n"
        "                            derived from the anatomy's part names (docs/recipes.md; the built-in\n"
        "                            recipe for the built-in creature)\n"
        "      --write-recipe FILE   also write the recipe used as JSON (a starting point to edit)\n"
        "      --units M             meters per unit of the anatomy file, 1e-6-1e6 (default: the file's own\n"
        "                            unit: FBX UnitScaleFactor, Collada <unit>; else meters)\n");
    std::snprintf(line, sizeof(line),
                  "      --seed N              random seed of the built-in creature's variation (default %llu)\n"
                  "      --size F              overall size factor (1: a ~0.24 m head), 0.05-50 (default %g)\n"
                  "      --snout-length F      muzzle length factor, 0.5-2 (default %g)\n"
                  "      --ear-size F          ear size factor, 0.3-3 (default %g)\n"
                  "      --eye-spacing F       eye distance from the midline factor, 0.7-1.4 (default %g)\n"
                  "\n",
                  static_cast<unsigned long long>(d.seed), double(d.size), double(d.snout_length), double(d.ear_size),
                  double(d.eye_spacing));
    add(line);
    std::snprintf(line, sizeof(line),
                  "Skin:\n"
                  "      --subdiv N            Loop subdivision levels of the skin, 0-5 (default %d)\n"
                  "      --threshold METERS    the warm towel stops when every skin vertex is within this\n"
                  "                            distance of the anatomy (default %g, times --size for the\n"
                  "                            built-in creature)\n"
                  "      --step METERS         inflate/deflate step along the vertex normals (default %g,\n"
                  "                            times --size for the built-in creature)\n"
                  "      --max-iterations N    give up after N warm-towel iterations, 1-100000 (default %d)\n"
                  "      --no-lips             do not grow lips along the mouth opening\n"
                  "      --allow-defects       write the fitted skin even when it penetrates the anatomy,\n"
                  "                            intersects itself or leaves anatomy outside (they are reported)\n"
                  "      --strict              exit 3 when the warm-towel fit is rejected; by default the\n"
                  "                            unfitted bottom-up skin is written instead, with a note\n"
                  "\n",
                  d.subdiv, double(d.threshold), double(d.step), d.max_iterations);
    add(line);
    std::snprintf(line, sizeof(line),
                  "Fur:\n"
                  "      --fur-layers N        number of fur shells, 1-128 (default %d)\n"
                  "      --fur-length METERS   hair length (default %g)\n"
                  "      --fur-comb X,Y,Z      combing direction in the creature's frame: +x its left, +y up,\n"
                  "                            +z forward out of the snout (default %g,%g,%g: back and down)\n"
                  "      --no-fur              no fur shells\n"
                  "\n",
                  d.fur_layers, double(d.fur_length), double(d.fur_comb[0]), double(d.fur_comb[1]),
                  double(d.fur_comb[2]));
    add(line);
    add("Wrinkles (the skin's base color texture becomes the wrinkle color map):\n"
        "      --expression LIST     action units with intensities, AU<n>=<0..1 or FACS letter A-E>,\n"
        "                            comma separated (AU12=0.8,AU6=C), or one of the named expressions:\n"
        "                            ");
    std::size_t expression_count = 0;
    const pelt::facs_expression* expressions = pelt::facs_expressions(&expression_count);
    for (std::size_t i = 0; i < expression_count; ++i) {
        if (i) add(", ");
        add(expressions[i].name);
    }
    add("\n      --age YEARS           age the skin (plastic aging, age wrinkles, and the aged face shape: hollow\n"
        "                            cheeks, lowered nose tip, sagging jowls), 0-120 (default: not aged)\n"
        "\n"
        "  Action units (FACS):\n");
    const auto& aus = action_units();
    for (std::size_t i = 0; i < aus.size(); i += 2) {
        char left[64], right[64] = "";
        std::snprintf(left, sizeof(left), "AU%-3d %s", aus[i].number, aus[i].name);
        if (i + 1 < aus.size()) std::snprintf(right, sizeof(right), "AU%-3d %s", aus[i + 1].number, aus[i + 1].name);
        std::snprintf(line, sizeof(line), "    %-34s %s\n", left, right);
        add(line);
    }
    add("\n  Named expressions:\n");
    for (std::size_t i = 0; i < expression_count; ++i) {
        const std::string units = expression_units(expressions[i]);
        std::snprintf(line, sizeof(line), "    %-10s %s\n", expressions[i].name, units.empty() ? "(no action units)" : units.c_str());
        add(line);
    }
    add("\nOther:\n"
        "      --threads N           worker threads (default: all hardware threads; results do not depend on it)\n"
        "  -h, --help                this text\n"
        "      --version             pelt's version\n"
        "\n"
        "Progress goes to stderr (a line per stage with its time), the summary table to stdout.\n"
        "Nothing is left behind on failure: the .glb and previews appear only when every stage worked.\n"
        "\n"
        "Exit codes:\n"
        "  0  the creature and its previews were written\n"
        "  1  bad usage: unknown option or bad value\n"
        "  2  bad input: anatomy or recipe file missing, unreadable or malformed\n"
        "  3  the pipeline failed: threshold unreachable, degenerate anatomy, or the preview check failed\n"
        "  4  the output could not be written\n"
        "\n"
        "Examples:\n");
    std::snprintf(line, sizeof(line),
                  "  %s                                  the built-in creature into out/creature.glb\n"
                  "  %s --out out/dog.glb --seed 7 --snout-length 1.3 --fur-length 0.02\n"
                  "  %s --expression smile --age 70 --include-anatomy\n"
                  "  %s --anatomy head.glb --recipe head.json --no-fur --json\n"
                  "  node tools/serve.mjs out/creature.glb     look at it in a browser (127.0.0.1:8080)\n",
                  program, program, program, program);
    add(line);
    return h;
}

parse_outcome parse_command_line(options& o, int argc, const char* const* argv) {
    parse_outcome r;
    auto fail = [&](std::string message) {
        r.kind = parse_outcome::error;
        r.message = std::move(message);
        return r;
    };
    bool out_set = false, anatomy_set = false, recipe_set = false;
    for (int i = 1; i < argc; ++i) {
        std::string arg = argv[i];
        std::string value;
        bool has_inline = false;
        if (arg.size() > 2 && arg[0] == '-' && arg[1] == '-') {
            const std::size_t eq = arg.find('=');
            if (eq != std::string::npos) {
                value = arg.substr(eq + 1);
                arg = arg.substr(0, eq);
                has_inline = true;
            }
        }
        auto next = [&](const char*& v) -> bool {
            if (has_inline) {
                v = value.c_str();
                return true;
            }
            if (i + 1 >= argc) return false;
            v = argv[++i];
            return true;
        };
        auto flag = [&]() -> bool { return !has_inline; };
        const char* v = nullptr;
        auto need = [&](const char* what) {
            return fail(format("%s needs a value (%s)", arg.c_str(), what));
        };
        auto int_opt = [&](int& dst, long long lo, long long hi, bool& ok) -> parse_outcome {
            ok = false;
            if (!next(v)) return need("a whole number");
            long long n = 0;
            if (!parse_int(v, n) || n < lo || n > hi) {
                char buf[256];
                std::snprintf(buf, sizeof(buf), "%s %s: expected a whole number from %lld to %lld", arg.c_str(), v, lo, hi);
                return fail(buf);
            }
            dst = static_cast<int>(n);
            ok = true;
            return r;
        };
        auto float_opt = [&](float& dst, float lo, float hi, bool lo_open, bool& ok) -> parse_outcome {
            ok = false;
            if (!next(v)) return need("a number");
            float f = 0;
            if (!parse_float(v, f) || f > hi || (lo_open ? f <= lo : f < lo)) {
                char buf[256];
                std::snprintf(buf, sizeof(buf), "%s %s: expected a number %s %g and <= %g", arg.c_str(), v,
                              lo_open ? ">" : ">=", double(lo), double(hi));
                return fail(buf);
            }
            dst = f;
            ok = true;
            return r;
        };
        bool ok = true;
        if (arg == "-h" || arg == "--help") {
            r.kind = parse_outcome::help;
            return r;
        } else if (arg == "--version") {
            r.kind = parse_outcome::version;
            return r;
        } else if (arg == "-o" || arg == "--out") {
            if (!next(v) || !*v) return need("a .glb path");
            o.out = v;
            out_set = true;
        } else if (arg == "--json" && flag()) {
            o.json = true;
        } else if (arg == "--no-preview" && flag()) {
            o.preview = false;
        } else if (arg == "--browser-preview" && flag()) {
            o.browser_preview = true;
        } else if ((arg == "-q" || arg == "--quiet") && flag()) {
            o.quiet = true;
        } else if (arg == "--include-anatomy" && flag()) {
            o.include_anatomy = true;
        } else if (arg == "--no-draco" && flag()) {
            o.draco = false;
        } else if (arg == "--no-morph-targets" && flag()) {
            o.morph_targets = false;
        } else if (arg == "--morph-error" && flag()) {
            o.morph_error = true;
        } else if (arg == "--quantize-position") {
            r = int_opt(o.position_bits, 1, 30, ok);
        } else if (arg == "--quantize-normal") {
            r = int_opt(o.normal_bits, 1, 30, ok);
        } else if (arg == "--quantize-uv") {
            r = int_opt(o.uv_bits, 1, 30, ok);
        } else if (arg == "--quantize-color") {
            r = int_opt(o.color_bits, 1, 30, ok);
        } else if (arg == "--texture-size") {
            r = int_opt(o.texture_size, 16, 4096, ok);
        } else if (arg == "--anatomy") {
            if (!next(v) || !*v) return need("a .glb, .gltf, .fbx, .dae, .obj, .ply, .stl or .json file");
            o.anatomy_file = v;
            anatomy_set = true;
        } else if (arg == "--recipe") {
            if (!next(v) || !*v) return need("a .json file");
            o.recipe_file = v;
            recipe_set = true;
        } else if (arg == "--units") {
            r = float_opt(o.units, 1e-6f, 1e6f, false, ok);
        } else if (arg == "--write-recipe") {
            if (!next(v) || !*v) return need("a .json file");
            o.write_recipe = v;
        } else if (arg == "--seed") {
            if (!next(v)) return need("a whole number >= 0");
            if (!parse_u64(v, o.seed)) return fail(format("--seed %s: expected a whole number from 0 to 2^64-1", v));
        } else if (arg == "--size") {
            r = float_opt(o.size, 0.05f, 50.0f, false, ok);
        } else if (arg == "--snout-length") {
            r = float_opt(o.snout_length, 0.5f, 2.0f, false, ok);
        } else if (arg == "--ear-size") {
            r = float_opt(o.ear_size, 0.3f, 3.0f, false, ok);
        } else if (arg == "--eye-spacing") {
            r = float_opt(o.eye_spacing, 0.7f, 1.4f, false, ok);
        } else if (arg == "--subdiv") {
            r = int_opt(o.subdiv, 0, 5, ok);
        } else if (arg == "--threshold") {
            r = float_opt(o.threshold, 0.0f, 1.0f, true, ok);
            o.threshold_given = true;
        } else if (arg == "--step") {
            r = float_opt(o.step, 0.0f, 1.0f, true, ok);
            o.step_given = true;
        } else if (arg == "--max-iterations") {
            r = int_opt(o.max_iterations, 1, 100000, ok);
        } else if (arg == "--no-lips" && flag()) {
            o.lips = false;
        } else if (arg == "--allow-defects" && flag()) {
            o.allow_defects = true;
        } else if (arg == "--strict" && flag()) {
            o.strict = true;
        } else if (arg == "--fur-layers") {
            r = int_opt(o.fur_layers, 1, 128, ok);
        } else if (arg == "--fur-length") {
            r = float_opt(o.fur_length, 0.0f, 1.0f, true, ok);
        } else if (arg == "--fur-comb") {
            if (!next(v)) return need("X,Y,Z");
            if (!parse_vec3(v, o.fur_comb))
                return fail(format("--fur-comb %s: expected three comma-separated numbers, not all zero, e.g. 0,-0.6,-1", v));
            o.fur_comb_set = true;
        } else if (arg == "--no-fur" && flag()) {
            o.fur = false;
        } else if (arg == "--planar-uvs" && flag()) {
            o.planar_uvs = true;
        } else if (arg == "--expression") {
            if (!next(v)) return need("AU<n>=<intensity>,... or a named expression");
            std::string error;
            if (!parse_expression(v, o.expression, error)) return fail(error);
        } else if (arg == "--age") {
            r = float_opt(o.age, 0.0f, 120.0f, false, ok);
        } else if (arg == "--threads") {
            r = int_opt(o.threads, 1, 256, ok);
        } else if (arg.size() > 1 && arg[0] == '-') {
            const bool known_flag = arg == "--json" || arg == "--no-preview" || arg == "--browser-preview" || arg == "--quiet" ||
                                    arg == "--include-anatomy" || arg == "--no-draco" || arg == "--no-morph-targets" || arg == "--morph-error" || arg == "--no-lips" || arg == "--allow-defects" || arg == "--strict" ||
                                    arg == "--no-fur" || arg == "--planar-uvs";
            if (known_flag) return fail(format("%s takes no value", arg.c_str()));
            return fail(format("unknown option %s", arg.c_str()));
        } else {
            return fail(format("unexpected argument '%s' (pelt-creature takes options only; the output is --out FILE.glb)",
                               arg.c_str()));
        }
        if (!ok) return r;
    }
    (void)out_set;
    if (anatomy_set && o.anatomy_file == o.out) return fail("--anatomy and --out name the same file");
    if (recipe_set && o.recipe_file == o.out) return fail("--recipe and --out name the same file");
    if (!o.write_recipe.empty() && (o.write_recipe == o.out || o.write_recipe == o.anatomy_file ||
                                    o.write_recipe == o.recipe_file))
        return fail("--write-recipe must name a file of its own (not --out, --anatomy or --recipe)");
    const std::string& p = o.out;
    if (p.size() < 5 || (p.compare(p.size() - 4, 4, ".glb") != 0 && p.compare(p.size() - 4, 4, ".GLB") != 0))
        return fail(format("--out %s: the output must be a .glb file", p.c_str()));
    if (p.back() == '/') return fail(format("--out %s names a directory, not a .glb file", p.c_str()));
    r.kind = parse_outcome::run;
    return r;
}

}  // namespace creature
