// pelt-creature report printing.
#include "report.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace creature {

std::string json_escape(const std::string& s) {
    std::string o = "\"";
    for (const char ch : s) {
        const unsigned char c = static_cast<unsigned char>(ch);
        if (c == '"') o += "\\\"";
        else if (c == '\\') o += "\\\\";
        else if (c == '\n') o += "\\n";
        else if (c == '\t') o += "\\t";
        else if (c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof(buf), "\\u%04x", c);
            o += buf;
        } else {
            o += ch;
        }
    }
    return o + "\"";
}

std::string format_count(unsigned long long n) {
    std::string digits = std::to_string(n), o;
    for (std::size_t i = 0; i < digits.size(); ++i) {
        if (i && (digits.size() - i) % 3 == 0) o += ',';
        o += digits[i];
    }
    return o;
}

std::string format_bytes(unsigned long long bytes) {
    char buf[64];
    if (bytes < 1024) std::snprintf(buf, sizeof(buf), "%llu B", bytes);
    else if (bytes < 1024ull * 1024) std::snprintf(buf, sizeof(buf), "%.1f KiB", double(bytes) / 1024.0);
    else std::snprintf(buf, sizeof(buf), "%.2f MiB", double(bytes) / (1024.0 * 1024.0));
    return std::string(buf) + " (" + format_count(bytes) + " bytes)";
}

namespace {
std::string json_number(double v, int decimals) {
    if (!std::isfinite(v)) return "null";
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
    return buf;
}
}  // namespace

void report::add(const char* section, const char* key, const char* label, std::string text, std::string json) {
    for (row& r : rows_) {
        if (r.section == section && r.key == key) {
            r.label = label;
            r.text = std::move(text);
            r.json = std::move(json);
            return;
        }
    }
    rows_.push_back({section, key, label, std::move(text), std::move(json)});
}

void report::count(const char* section, const char* key, const char* label, unsigned long long n) {
    add(section, key, label, format_count(n), std::to_string(n));
}

void report::number(const char* section, const char* key, const char* label, double v, const char* unit, int decimals) {
    char buf[64];
    if (std::isfinite(v)) std::snprintf(buf, sizeof(buf), "%.*f%s%s", decimals, v, *unit ? " " : "", unit);
    else std::snprintf(buf, sizeof(buf), "n/a");
    add(section, key, label, buf, json_number(v, decimals + 3));
}

void report::length_mm(const char* section, const char* key, const char* label, double meters) {
    char buf[64];
    if (std::isfinite(meters)) std::snprintf(buf, sizeof(buf), "%.3f mm", meters * 1000.0);
    else std::snprintf(buf, sizeof(buf), "n/a");
    add(section, key, label, buf, json_number(meters, 7));
}

void report::text(const char* section, const char* key, const char* label, const std::string& s) {
    add(section, key, label, s, json_escape(s));
}

void report::stage(const char* name, double seconds, std::string note) {
    stages_.push_back({name, seconds, std::move(note)});
}

double report::stage_seconds() const {
    double t = 0;
    for (const stage_row& s : stages_) t += s.seconds;
    return t;
}

void report::print_table(std::FILE* f) const {
    std::size_t label_w = 10;
    for (const row& r : rows_) label_w = std::max(label_w, r.label.size());
    for (const stage_row& s : stages_) label_w = std::max(label_w, s.name.size());
    std::size_t text_w = 10;
    for (const row& r : rows_) text_w = std::max(text_w, r.text.size());
    const std::size_t width = std::min<std::size_t>(label_w + text_w + 7, 78);
    const std::string rule(width, '-');
    std::fprintf(f, "%s\n", rule.c_str());
    std::vector<std::string> sections;
    for (const row& r : rows_)
        if (std::find(sections.begin(), sections.end(), r.section) == sections.end()) sections.push_back(r.section);
    for (const std::string& sec : sections) {
        std::fprintf(f, "%s\n", sec.c_str());
        for (const row& r : rows_)
            if (r.section == sec) std::fprintf(f, "  %-*s  %s\n", int(label_w), r.label.c_str(), r.text.c_str());
    }
    if (!stages_.empty()) {
        std::fprintf(f, "time per stage\n");
        for (const stage_row& s : stages_) {
            std::fprintf(f, "  %-*s  %8.3f s%s%s\n", int(label_w), s.name.c_str(), s.seconds, s.note.empty() ? "" : "  ",
                         s.note.c_str());
        }
        std::fprintf(f, "  %-*s  %8.3f s\n", int(label_w), "total", stage_seconds());
    }
    if (!previews_.empty()) {
        std::fprintf(f, "previews\n");
        for (const std::string& p : previews_) std::fprintf(f, "  %s\n", p.c_str());
    }
    for (const std::string& n : notes_) std::fprintf(f, "note: %s\n", n.c_str());
    std::fprintf(f, "%s\n", rule.c_str());
}

void report::print_json(std::FILE* f, const char* out_path, double total_seconds) const {
    std::fprintf(f, "{\n  \"ok\": true,\n  \"out\": %s,\n  \"summary\": {", json_escape(out_path).c_str());
    std::vector<std::string> sections;
    for (const row& r : rows_)
        if (std::find(sections.begin(), sections.end(), r.section) == sections.end()) sections.push_back(r.section);
    for (std::size_t s = 0; s < sections.size(); ++s) {
        std::string key = sections[s];
        std::replace(key.begin(), key.end(), ' ', '_');
        std::fprintf(f, "%s\n    %s: {", s ? "," : "", json_escape(key).c_str());
        bool first = true;
        for (const row& r : rows_) {
            if (r.section != sections[s]) continue;
            std::fprintf(f, "%s\n      %s: %s", first ? "" : ",", json_escape(r.key).c_str(), r.json.c_str());
            first = false;
        }
        std::fprintf(f, "\n    }");
    }
    std::fprintf(f, "\n  },\n  \"stages\": [");
    for (std::size_t i = 0; i < stages_.size(); ++i) {
        std::fprintf(f, "%s\n    {\"name\": %s, \"seconds\": %.4f, \"note\": %s}", i ? "," : "",
                     json_escape(stages_[i].name).c_str(), stages_[i].seconds, json_escape(stages_[i].note).c_str());
    }
    std::fprintf(f, "\n  ],\n  \"total_seconds\": %.4f,\n  \"previews\": [", total_seconds);
    for (std::size_t i = 0; i < previews_.size(); ++i)
        std::fprintf(f, "%s%s", i ? ", " : "", json_escape(previews_[i]).c_str());
    std::fprintf(f, "],\n  \"notes\": [");
    for (std::size_t i = 0; i < notes_.size(); ++i) std::fprintf(f, "%s%s", i ? ", " : "", json_escape(notes_[i]).c_str());
    std::fprintf(f, "]\n}\n");
}

progress::progress(bool quiet, int stage_count)
    : quiet_(quiet), tty_(!quiet && isatty(fileno(stderr)) != 0), count_(stage_count) {}

void progress::begin(const char* name) {
    name_ = name;
    ++index_;
    start_ = clock::now();
    if (quiet_) return;
    if (tty_) {
        std::fprintf(stderr, "[%d/%d] %s ...", index_, count_, name);
        std::fflush(stderr);
        dirty_ = true;
    }
}

void progress::update(const char* text) {
    if (quiet_ || !tty_) return;
    std::fprintf(stderr, "\r\033[K[%d/%d] %s ... %s", index_, count_, name_.c_str(), text);
    std::fflush(stderr);
    dirty_ = true;
}

double progress::end(const std::string& note) {
    const double s = std::chrono::duration<double>(clock::now() - start_).count();
    if (quiet_) return s;
    if (dirty_) std::fprintf(stderr, "\r\033[K");
    dirty_ = false;
    std::string dots(name_.size() < 18 ? 18 - name_.size() : 1, '.');
    std::fprintf(stderr, "[%d/%d] %s %s %8.3f s%s%s\n", index_, count_, name_.c_str(), dots.c_str(), s,
                 note.empty() ? "" : "  ", note.c_str());
    std::fflush(stderr);
    return s;
}

void progress::skip(const char* name, const std::string& why) {
    ++index_;
    if (quiet_) return;
    std::string dots(std::string(name).size() < 18 ? 18 - std::string(name).size() : 1, '.');
    std::fprintf(stderr, "[%d/%d] %s %s  skipped   %s\n", index_, count_, name, dots.c_str(), why.c_str());
}

void progress::message(const char* text) {
    if (quiet_) return;
    if (dirty_) std::fprintf(stderr, "\r\033[K");
    dirty_ = false;
    std::fprintf(stderr, "%s\n", text);
}

}  // namespace creature
