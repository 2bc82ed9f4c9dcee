// triangulate - constrained Delaunay triangulation of a text point file.
//
//   triangulate POINTS [--constraints SEGMENTS] [--out FILE] [--split]
//               [--hole X Y]... [--outside]
//
// POINTS: one "x y" per line; SEGMENTS: one "i j" per line (0-based point
// indices). Blank lines and lines starting with '#' are skipped. Output: one
// triangle per line, three 0-based input indices, counter-clockwise
// (duplicate points refer to the first copy). Written to stdout unless --out.
// --split splits crossing constraints at new points (appended after the input
// points, listed as "# steiner INDEX X Y" lines); otherwise crossing
// constraints are an error. --hole removes the region around (X, Y) bounded
// by constraints; --outside removes everything outside the constraint loops.
//
// Exit codes: 0 success, 1 usage, 2 file not readable/writable, 3 malformed
// input (file:line: message), 4 the triangulation failed (its status message).
#include "pelt/geometry/delaunay.hpp"

#include <glm/vec2.hpp>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

enum exit_code { ok = 0, usage = 1, io = 2, parse = 3, failed = 4 };

int usage_error(const char* msg) {
    std::fprintf(stderr,
                 "triangulate: %s\nusage: triangulate POINTS [--constraints SEGMENTS] [--out FILE] [--split] "
                 "[--hole X Y]... [--outside]\n",
                 msg);
    return usage;
}

// Reads the lines of a file; returns false (with a message printed) when it cannot be read.
bool read_lines(const char* path, std::vector<std::string>& lines) {
    std::FILE* f = std::fopen(path, "rb");
    if (!f) {
        std::fprintf(stderr, "triangulate: cannot open %s: %s\n", path, std::strerror(errno));
        return false;
    }
    std::string cur;
    int c;
    while ((c = std::fgetc(f)) != EOF) {
        if (c == '\n') {
            lines.push_back(cur);
            cur.clear();
        } else if (c != '\r') {
            cur.push_back(static_cast<char>(c));
        }
    }
    const bool error = std::ferror(f) != 0;
    std::fclose(f);
    if (!cur.empty()) lines.push_back(cur);
    if (error) {
        std::fprintf(stderr, "triangulate: error reading %s\n", path);
        return false;
    }
    return true;
}

bool skip(const std::string& line) {
    for (char ch : line) {
        if (ch == '#') return true;
        if (ch != ' ' && ch != '\t') return false;
    }
    return true;
}

// Exactly `n` whitespace-separated numbers on a line.
bool parse_numbers(const std::string& line, double* out, int n, std::string& why) {
    const char* s = line.c_str();
    for (int k = 0; k < n; ++k) {
        while (*s == ' ' || *s == '\t') ++s;
        if (!*s) {
            why = "expected " + std::to_string(n) + " numbers, found " + std::to_string(k);
            return false;
        }
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(s, &end);
        if (end == s || (*end && *end != ' ' && *end != '\t')) {
            const char* tok_end = s;
            while (*tok_end && *tok_end != ' ' && *tok_end != '\t') ++tok_end;
            why = "'" + std::string(s, tok_end) + "' is not a number";
            return false;
        }
        if (!std::isfinite(v) || errno == ERANGE) {
            why = "'" + std::string(s, static_cast<std::size_t>(end - s)) + "' is not a finite number";
            return false;
        }
        out[k] = v;
        s = end;
    }
    while (*s == ' ' || *s == '\t') ++s;
    if (*s && *s != '#') {
        why = "unexpected text after " + std::to_string(n) + " numbers: '" + std::string(s) + "'";
        return false;
    }
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    const char* points_path = nullptr;
    const char* segments_path = nullptr;
    const char* out_path = nullptr;
    bool split = false, outside = false;
    std::vector<glm::dvec2> holes;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--constraints" || a == "--out") {
            if (i + 1 >= argc) return usage_error((a + " needs a file name").c_str());
            (a == "--out" ? out_path : segments_path) = argv[++i];
        } else if (a == "--split") {
            split = true;
        } else if (a == "--outside") {
            outside = true;
        } else if (a == "--hole") {
            if (i + 2 >= argc) return usage_error("--hole needs two numbers X Y");
            double xy[2];
            std::string why;
            if (!parse_numbers(std::string(argv[i + 1]) + " " + argv[i + 2], xy, 2, why))
                return usage_error(("--hole: " + why).c_str());
            holes.push_back({xy[0], xy[1]});
            i += 2;
        } else if (a == "-h" || a == "--help") {
            usage_error("constrained Delaunay triangulation of a point file");
            return ok;
        } else if (!a.empty() && a[0] == '-') {
            return usage_error(("unknown option " + a).c_str());
        } else if (!points_path) {
            points_path = argv[i];
        } else {
            return usage_error(("unexpected argument " + a).c_str());
        }
    }
    if (!points_path) return usage_error("no POINTS file given");

    std::vector<std::string> lines;
    if (!read_lines(points_path, lines)) return io;
    std::vector<glm::dvec2> points;
    for (std::size_t l = 0; l < lines.size(); ++l) {
        if (skip(lines[l])) continue;
        double xy[2];
        std::string why;
        if (!parse_numbers(lines[l], xy, 2, why)) {
            std::fprintf(stderr, "%s:%zu: %s\n", points_path, l + 1, why.c_str());
            return parse;
        }
        points.push_back({xy[0], xy[1]});
    }
    std::vector<std::uint32_t> segments;
    if (segments_path) {
        lines.clear();
        if (!read_lines(segments_path, lines)) return io;
        for (std::size_t l = 0; l < lines.size(); ++l) {
            if (skip(lines[l])) continue;
            double ij[2];
            std::string why;
            if (!parse_numbers(lines[l], ij, 2, why)) {
                std::fprintf(stderr, "%s:%zu: %s\n", segments_path, l + 1, why.c_str());
                return parse;
            }
            for (double v : ij) {
                if (v < 0 || v != std::floor(v) || v >= static_cast<double>(points.size())) {
                    std::fprintf(stderr, "%s:%zu: point index %g is out of range (the points file has %zu points)\n",
                                 segments_path, l + 1, v, points.size());
                    return parse;
                }
                segments.push_back(static_cast<std::uint32_t>(v));
            }
        }
    }

    pelt::delaunay_options o;
    o.constraints = segments.empty() ? nullptr : segments.data();
    o.constraint_count = segments.size() / 2;
    if (split) o.on_intersection = pelt::delaunay_options::intersection_policy::split;
    o.hole_seeds = holes.empty() ? nullptr : holes.data();
    o.hole_seed_count = holes.size();
    o.remove_outside_constraints = outside;
    auto t = pelt::delaunay_2d(points.data(), points.size(), o);
    if (!t) {
        std::fprintf(stderr, "triangulate: %s: %s\n", pelt::errc_name(t.error().code()), t.error().message());
        return failed;
    }

    std::FILE* out = stdout;
    if (out_path) {
        out = std::fopen(out_path, "wb");
        if (!out) {
            std::fprintf(stderr, "triangulate: cannot write %s: %s\n", out_path, std::strerror(errno));
            return io;
        }
    }
    for (std::size_t s = 0; s < t->steiner_points.size(); ++s)
        std::fprintf(out, "# steiner %zu %.17g %.17g\n", points.size() + s, t->steiner_points[s].x,
                     t->steiner_points[s].y);
    for (std::size_t k = 0; k < t->triangles.size(); k += 3)
        std::fprintf(out, "%u %u %u\n", t->triangles[k], t->triangles[k + 1], t->triangles[k + 2]);
    const bool write_error = std::ferror(out) != 0;
    if (out_path && std::fclose(out) != 0) {
        std::fprintf(stderr, "triangulate: error writing %s\n", out_path);
        return io;
    }
    if (write_error) {
        std::fprintf(stderr, "triangulate: error writing the output\n");
        return io;
    }
    std::fprintf(stderr, "triangulate: %zu points (%zu duplicates), %zu constraints, %zu Steiner points: wrote %zu triangles\n",
                 points.size(), t->duplicate_count, segments.size() / 2, t->steiner_points.size(),
                 t->triangles.size() / 3);
    return ok;
}
