// Grows the built-in creature with pelt::grow_creature and its default
// options and compares the skin hash with the one pelt-creature reported
// (summary.skin.hash of `pelt-creature --json`, run with no options).
#include <pelt/creature.hpp>

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <string>

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s creature-report.json\n", argv[0]);
        return 2;
    }
    std::FILE* f = std::fopen(argv[1], "rb");
    if (!f) {
        std::fprintf(stderr, "cannot open %s\n", argv[1]);
        return 2;
    }
    std::string json;
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), f)) > 0;) json.append(buf, n);
    std::fclose(f);
    const std::size_t key = json.find("\"hash\": \"");
    if (key == std::string::npos) {
        std::fprintf(stderr, "%s has no skin hash\n", argv[1]);
        return 1;
    }
    const std::string reported = json.substr(key + 9, 16);

    pelt::creature_params params;
    auto a = pelt::make_builtin_creature(params);
    if (!a) {
        std::fprintf(stderr, "built-in creature: %s\n", a.error().message());
        return 1;
    }
    auto c = pelt::grow_creature(*a, pelt::builtin_creature_recipe(params), pelt::builtin_creature_options(params));
    if (!c) {
        std::fprintf(stderr, "grow_creature: %s\n", c.error().message());
        return 1;
    }
    char mine[24];
    std::snprintf(mine, sizeof(mine), "%016" PRIx64, pelt::creature_skin_hash(c->skin));
    std::printf("pelt-creature skin hash %s, grow_creature %s\n", reported.c_str(), mine);
    return reported == mine ? 0 : 1;
}
