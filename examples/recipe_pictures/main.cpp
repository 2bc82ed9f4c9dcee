// recipe_pictures: the pictures of docs/recipes.md. Each shows the built-in
// creature's anatomy (grey silhouettes) and the half skin grown from a recipe
// at subdivision level 0 (its triangles), in two views: across the mirror
// plane (left; the creature faces right) and from the front (right; the
// grown side on the right). One picture per generator kind, its points in red
// and each generator's chain joined; one for the outline (the half skin's
// boundary: outline and hole rings); one per topology rule with the
// triangles it removes in blue (the skin built without that rule, tested
// against it); one for the recipe pelt::default_recipe derives.
//
//   recipe_pictures OUT_DIR     writes OUT_DIR/*.png (docs/recipes/ holds them)
#include "common/png.hpp"

#include <pelt/pelt.hpp>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace {

struct rgb {
    std::uint8_t r, g, b;
};

constexpr rgb anatomy_fill{218, 218, 222}, skin_edge{150, 152, 165}, point_grey{70, 70, 75}, red{205, 35, 30},
    blue{60, 110, 220}, blue_fill{170, 195, 245};

// Drawn at 2x and averaged down to the final size.
constexpr int ss = 2;

class picture {
public:
    picture(int panel_w, int h) : pw_(panel_w), w_(2 * panel_w), h_(h), px_(std::size_t(w_ * ss) * std::size_t(h_ * ss) * 3, 255) {}

    // Fit panel `k` to the box [lo, hi] of its 2D coordinates.
    void frame(int k, glm::dvec2 lo, glm::dvec2 hi) {
        const double m = 14.0;
        const double s = std::min((pw_ - 2 * m) / std::max(hi.x - lo.x, 1e-9), (h_ - 2 * m) / std::max(hi.y - lo.y, 1e-9));
        scale_[k] = s * ss;
        off_[k] = glm::dvec2((k * pw_ + 0.5 * pw_) * ss - 0.5 * (lo.x + hi.x) * scale_[k], 0.5 * h_ * ss + 0.5 * (lo.y + hi.y) * scale_[k]);
    }
    glm::dvec2 map(int k, glm::dvec2 p) const { return glm::dvec2(off_[k].x + p.x * scale_[k], off_[k].y - p.y * scale_[k]); }

    void disc(int k, glm::dvec2 p, double r_px, rgb c) { disc_px(map(k, p), r_px * ss, c); }
    double pixels_per_unit(int k) const { return scale_[k] / ss; }
    void line(int k, glm::dvec2 a, glm::dvec2 b, double w_px, rgb c) {
        const glm::dvec2 p = map(k, a), q = map(k, b);
        const double len = glm::length(q - p), r = 0.5 * w_px * ss;
        const int n = std::max(1, int(len / std::max(0.5, 0.5 * r)));
        for (int i = 0; i <= n; ++i) disc_px(p + (q - p) * (double(i) / n), r, c);
    }
    void triangle(int k, glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, rgb col) {
        const glm::dvec2 p[3] = {map(k, a), map(k, b), map(k, c)};
        const double area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[1].y - p[0].y) * (p[2].x - p[0].x);
        if (std::fabs(area) < 1e-12) return;
        const int x0 = std::max(0, int(std::floor(std::min({p[0].x, p[1].x, p[2].x}))));
        const int x1 = std::min(w_ * ss - 1, int(std::ceil(std::max({p[0].x, p[1].x, p[2].x}))));
        const int y0 = std::max(0, int(std::floor(std::min({p[0].y, p[1].y, p[2].y}))));
        const int y1 = std::min(h_ * ss - 1, int(std::ceil(std::max({p[0].y, p[1].y, p[2].y}))));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const double X = x + 0.5, Y = y + 0.5;
                double s[3];
                for (int e = 0; e < 3; ++e) {
                    const glm::dvec2 &u = p[(e + 1) % 3], &v = p[(e + 2) % 3];
                    s[e] = ((v.x - u.x) * (Y - u.y) - (v.y - u.y) * (X - u.x)) / area;
                }
                if (s[0] >= 0 && s[1] >= 0 && s[2] >= 0) put(x, y, col);
            }
    }
    bool write(const std::string& path) const {
        std::vector<std::uint8_t> out(std::size_t(w_) * std::size_t(h_) * 3);
        for (int y = 0; y < h_; ++y)
            for (int x = 0; x < w_; ++x)
                for (int c = 0; c < 3; ++c) {
                    int sum = 0;
                    for (int j = 0; j < ss; ++j)
                        for (int i = 0; i < ss; ++i) sum += px_[(std::size_t(y * ss + j) * std::size_t(w_ * ss) + std::size_t(x * ss + i)) * 3 + c];
                    out[(std::size_t(y) * std::size_t(w_) + std::size_t(x)) * 3 + c] = std::uint8_t((sum + ss * ss / 2) / (ss * ss));
                }
        // The panels' divider.
        for (int y = 0; y < h_; ++y)
            for (int c = 0; c < 3; ++c) out[(std::size_t(y) * std::size_t(w_) + std::size_t(pw_)) * 3 + c] = 200;
        return example_png::write(path, std::uint32_t(w_), std::uint32_t(h_), 3, out.data());
    }

private:
    void put(int x, int y, rgb c) {
        std::uint8_t* q = &px_[(std::size_t(y) * std::size_t(w_ * ss) + std::size_t(x)) * 3];
        q[0] = c.r, q[1] = c.g, q[2] = c.b;
    }
    void disc_px(glm::dvec2 p, double r, rgb c) {
        const int x0 = std::max(0, int(std::floor(p.x - r))), x1 = std::min(w_ * ss - 1, int(std::ceil(p.x + r)));
        const int y0 = std::max(0, int(std::floor(p.y - r))), y1 = std::min(h_ * ss - 1, int(std::ceil(p.y + r)));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x)
                if ((x + 0.5 - p.x) * (x + 0.5 - p.x) + (y + 0.5 - p.y) * (y + 0.5 - p.y) <= r * r) put(x, y, c);
    }
    int pw_, w_, h_;
    std::vector<std::uint8_t> px_;
    double scale_[2] = {1, 1};
    glm::dvec2 off_[2];
};

// The two views: across the mirror plane (forward to the right, up is up)
// and from the front (the plane normal, the grown side, to the right).
struct views {
    pelt::plane_frame fr;
    glm::dvec2 at(int k, const glm::vec3& p) const {
        const double u = glm::dot(fr.up, p), f = glm::dot(fr.forward, p), n = fr.side_distance(p);
        return k == 0 ? glm::dvec2(f, u) : glm::dvec2(n, u);
    }
};

// What one picture marks on top of the anatomy and the half skin.
struct marks {
    std::vector<std::size_t> generators;          // their points in red, each chain joined
    std::vector<std::size_t> sources;             // displaced / mirrored: their sources' points in blue
    bool outline = false;                         // the half skin's boundary in red
    const pelt::mesh* removed_from = nullptr;     // a half skin built without the rule ...
    const pelt::compiled_rules* rule = nullptr;   // ... and the rule: what it removes in blue
};

using edge = std::pair<std::uint32_t, std::uint32_t>;

// Edges of one triangle only: the outline and the hole rings.
std::vector<edge> boundary_edges(const pelt::mesh& m) {
    std::vector<edge> all, out;
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3)
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t a = m.indices[t + e], b = m.indices[t + (e + 1) % 3];
            all.push_back(edge(std::min(a, b), std::max(a, b)));
        }
    std::sort(all.begin(), all.end());
    for (std::size_t i = 0; i < all.size();) {
        std::size_t j = i;
        while (j < all.size() && all[j] == all[i]) ++j;
        if (j - i == 1) out.push_back(all[i]);
        i = j;
    }
    return out;
}

bool draw(const std::string& path, const pelt::anatomy& a, const pelt::skin_recipe& r, const pelt::skin_result& skin,
          const marks& mk) {
    const views v{pelt::plane_frame::of(a.plane)};
    picture pic(300, 270);
    for (int k = 0; k < 2; ++k) {
        glm::dvec2 lo(1e300), hi(-1e300);
        auto grow = [&](const glm::vec3& p) {
            lo = glm::min(lo, v.at(k, p));
            hi = glm::max(hi, v.at(k, p));
        };
        for (const pelt::anatomy_part& part : a.parts) {
            for (const glm::vec3& p : part.mesh.positions) grow(p);
            for (const pelt::sphere& s : part.spheres) grow(s.center + glm::vec3(s.radius)), grow(s.center - glm::vec3(s.radius));
        }
        for (const pelt::feature_point& p : skin.features.points) grow(p.position);
        // Both sides in the front view, so a mirrored generator shows.
        if (k == 1) lo.x = std::min(lo.x, -hi.x), hi.x = std::max(hi.x, -lo.x);
        pic.frame(k, lo, hi);
    }
    const pelt::feature_set& fs = skin.features;
    for (int k = 0; k < 2; ++k) {
        for (const pelt::anatomy_part& part : a.parts) {
            const pelt::mesh& m = part.mesh;
            for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3)
                pic.triangle(k, v.at(k, m.positions[m.indices[t]]), v.at(k, m.positions[m.indices[t + 1]]),
                             v.at(k, m.positions[m.indices[t + 2]]), anatomy_fill);
            for (const pelt::sphere& s : part.spheres) {
                // The sphere's outline in this view, as a fan of 64 triangles.
                const glm::vec3 h = k == 0 ? v.fr.forward : v.fr.n;
                auto rim = [&](int i) {
                    const float t = 6.2831853f * float(i) / 64.0f;
                    return v.at(k, s.center + s.radius * (std::cos(t) * h + std::sin(t) * v.fr.up));
                };
                for (int i = 0; i < 64; ++i) pic.triangle(k, v.at(k, s.center), rim(i), rim(i + 1), anatomy_fill);
            }
            for (const pelt::capsule& c : part.capsules) {
                const glm::dvec2 p = v.at(k, c.a), q = v.at(k, c.b);
                pic.line(k, p, q, 2.0 * double(c.radius) * pic.pixels_per_unit(k), anatomy_fill);
            }
        }
        const pelt::mesh& half = skin.half;
        if (mk.removed_from && mk.rule && k == 0) {
            const pelt::mesh& m = *mk.removed_from;
            for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
                const pelt::region_id lab[3] = {m.regions[m.indices[t]], m.regions[m.indices[t + 1]], m.regions[m.indices[t + 2]]};
                if (mk.rule->violated(lab) < 0) continue;
                pic.triangle(k, v.at(k, m.positions[m.indices[t]]), v.at(k, m.positions[m.indices[t + 1]]),
                             v.at(k, m.positions[m.indices[t + 2]]), blue_fill);
                for (int e = 0; e < 3; ++e)
                    pic.line(k, v.at(k, m.positions[m.indices[t + e]]), v.at(k, m.positions[m.indices[t + (e + 1) % 3]]), 1.0, blue);
            }
        }
        for (std::size_t t = 0; t + 2 < half.indices.size(); t += 3)
            for (int e = 0; e < 3; ++e)
                pic.line(k, v.at(k, half.positions[half.indices[t + e]]), v.at(k, half.positions[half.indices[t + (e + 1) % 3]]), 0.8,
                         skin_edge);
        if (mk.outline)
            for (const edge& e : boundary_edges(half))
                pic.line(k, v.at(k, half.positions[e.first]), v.at(k, half.positions[e.second]), 2.5, red);
        for (const pelt::feature_point& p : fs.points)
            if (p.flags & pelt::feature_projected) pic.disc(k, v.at(k, p.position), 1.3, point_grey);
        auto chain = [&](std::size_t g, rgb c, double rad) {
            const std::uint32_t b = fs.generator_begin[g], e = fs.generator_begin[g + 1];
            // points and extremes are sets, not chains.
            const bool joined = r.generators[g].kind != pelt::generator_kind::points && r.generators[g].kind != pelt::generator_kind::extremes;
            for (std::uint32_t i = b; joined && i + 1 < e; ++i) pic.line(k, v.at(k, fs.points[i].position), v.at(k, fs.points[i + 1].position), 1.5, c);
            if (joined && r.generators[g].closed && e - b > 2)
                pic.line(k, v.at(k, fs.points[e - 1].position), v.at(k, fs.points[b].position), 1.5, c);
            for (std::uint32_t i = b; i < e; ++i) pic.disc(k, v.at(k, fs.points[i].position), rad, c);
        };
        for (std::size_t g : mk.sources) chain(g, blue, 2.6);
        for (std::size_t g : mk.generators) chain(g, red, 3.2);
    }
    return pic.write(path);
}

std::size_t find_generator(const pelt::skin_recipe& r, const char* name) {
    for (std::size_t g = 0; g < r.generators.size(); ++g)
        if (r.generators[g].name == name) return g;
    return r.generators.size();
}

pelt::result<pelt::skin_result> half_skin(const pelt::anatomy& a, const pelt::skin_recipe& r) {
    pelt::skin_options o;
    o.subdivision_levels = 0;
    return pelt::build_skin(a, r, o);
}

int fail(const char* what, const pelt::status& s) {
    std::fprintf(stderr, "recipe_pictures: %s: %s\n", what, s.message());
    return 1;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: recipe_pictures OUT_DIR\n");
        return 1;
    }
    const std::string dir = argv[1];
    pelt::creature_params cp;
    auto anatomy = pelt::make_builtin_creature(cp);
    if (!anatomy) return fail("built-in creature", anatomy.error());
    const pelt::anatomy& a = *anatomy;
    pelt::skin_recipe recipe = pelt::builtin_creature_recipe(cp);
    // The built-in recipe has no displaced or mirrored generator: two that
    // only shape the fit (not projected) show what they do.
    const std::size_t lip = find_generator(recipe, "mouth.upper"), eye = find_generator(recipe, "eye.L.outer");
    if (lip == recipe.generators.size() || eye == recipe.generators.size()) {
        std::fprintf(stderr, "recipe_pictures: the built-in recipe lost 'mouth.upper' or 'eye.L.outer'\n");
        return 1;
    }
    {
        pelt::feature_generator g;
        g.name = "lip.below";
        g.kind = pelt::generator_kind::displaced;
        g.source = "mouth.upper";
        g.direction = glm::vec3(0.0f, -0.012f, 0.006f) * cp.size;
        g.project = false;
        recipe.generators.push_back(std::move(g));
        pelt::feature_generator m;
        m.name = "eye.R.outer";
        m.kind = pelt::generator_kind::mirrored;
        m.source = "eye.L.outer";
        m.project = false;
        recipe.generators.push_back(std::move(m));
    }
    auto skin = half_skin(a, recipe);
    if (!skin) return fail("half skin", skin.error());

    bool ok = true;
    for (int k = 0; k < 8; ++k) {
        const auto kind = static_cast<pelt::generator_kind>(k);
        marks mk;
        for (std::size_t g = 0; g < recipe.generators.size(); ++g)
            if (recipe.generators[g].kind == kind) {
                mk.generators.push_back(g);
                if (!recipe.generators[g].source.empty()) mk.sources.push_back(find_generator(recipe, recipe.generators[g].source.c_str()));
            }
        if (mk.generators.empty()) {
            std::fprintf(stderr, "recipe_pictures: no '%s' generator to draw\n", pelt::generator_kind_name(kind));
            return 1;
        }
        ok &= draw(dir + "/" + pelt::generator_kind_name(kind) + ".png", a, recipe, *skin, mk);
    }
    {
        marks mk;
        mk.outline = true;
        ok &= draw(dir + "/outline.png", a, recipe, *skin, mk);
    }
    // The built-in recipe's rules remove nothing from its own skin (its hole
    // seeds and its outline already keep those triangles out), so each kind
    // is drawn with a rule that has work to do on it: at_most_two over the
    // neck (every triangle with all three points in the neck goes) and
    // joins_only on the jaw (allowed to join only the mouth and the neck).
    // Blue: the triangles the rule removes from the skin built without it.
    for (int which = 0; which < 2; ++which) {
        pelt::skin_recipe without = recipe;
        pelt::topology_rule rule;
        if (which == 0) {
            rule.name = "neck";
            rule.kind = pelt::rule_kind::at_most_two;
            rule.regions = {"neck"};
        } else {
            rule.name = "jaw";
            rule.kind = pelt::rule_kind::joins_only;
            rule.regions = {"jaw"};
            rule.allowed = {"mouth", "neck"};
        }
        auto loose = half_skin(a, without);
        if (!loose) return fail("half skin without the rule", loose.error());
        pelt::vector<pelt::topology_rule> one;
        one.push_back(rule);
        auto compiled = pelt::compiled_rules::compile(one, loose->features.region_names);
        if (!compiled) return fail("rule", compiled.error());
        std::size_t removed = 0;
        const pelt::mesh& h = loose->half;
        for (std::size_t t = 0; t + 2 < h.indices.size(); t += 3) {
            const pelt::region_id lab[3] = {h.regions[h.indices[t]], h.regions[h.indices[t + 1]], h.regions[h.indices[t + 2]]};
            removed += compiled->violated(lab) >= 0;
        }
        std::printf("recipe_pictures: rule '%s' (%s) removes %zu of %zu triangles\n", rule.name.c_str(),
                    which == 0 ? "at_most_two" : "joins_only", removed, h.indices.size() / 3);
        if (removed == 0) {
            std::fprintf(stderr, "recipe_pictures: rule '%s' removes nothing to draw\n", rule.name.c_str());
            return 1;
        }
        marks mk;
        mk.removed_from = &loose->half;
        mk.rule = &*compiled;
        ok &= draw(dir + "/rule_" + (which == 0 ? "at_most_two" : "joins_only") + ".png", a, without, *loose, mk);
    }
    auto derived = pelt::default_recipe(a);
    if (!derived) return fail("derived recipe", derived.error());
    auto dskin = half_skin(a, *derived);
    if (!dskin) return fail("half skin of the derived recipe", dskin.error());
    {
        marks mk;
        mk.outline = true;
        ok &= draw(dir + "/derived.png", a, *derived, *dskin, mk);
    }
    if (!ok) {
        std::fprintf(stderr, "recipe_pictures: cannot write into %s\n", dir.c_str());
        return 1;
    }
    std::printf("recipe_pictures: %zu generators, %zu rules; pictures in %s\n", recipe.generators.size(), recipe.rules.size(),
                dir.c_str());
    return 0;
}
