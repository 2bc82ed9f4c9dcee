// pelt-creature report: stage timings and progress on stderr, the summary
// table (or JSON) on stdout.
#ifndef PELT_CREATURE_REPORT_HPP
#define PELT_CREATURE_REPORT_HPP

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

namespace creature {

std::string json_escape(const std::string& s);
std::string format_bytes(unsigned long long bytes);
std::string format_count(unsigned long long n);  ///< 12,345

class report {
public:
    // A row of the summary: shown as "label  text" under its section, and in
    // JSON as summary.<section>.<key> = json (a JSON literal).
    void add(const char* section, const char* key, const char* label, std::string text, std::string json);
    void count(const char* section, const char* key, const char* label, unsigned long long n);
    void number(const char* section, const char* key, const char* label, double v, const char* unit, int decimals);
    /// A length in meters, shown in millimeters.
    void length_mm(const char* section, const char* key, const char* label, double meters);
    void text(const char* section, const char* key, const char* label, const std::string& s);

    void stage(const char* name, double seconds, std::string note);
    void note(std::string n) { notes_.push_back(std::move(n)); }
    void preview(std::string path) { previews_.push_back(std::move(path)); }

    void print_table(std::FILE* f) const;
    void print_json(std::FILE* f, const char* out_path, double total_seconds) const;
    double stage_seconds() const;

private:
    struct row {
        std::string section, key, label, text, json;
    };
    struct stage_row {
        std::string name;
        double seconds;
        std::string note;
    };
    std::vector<row> rows_;
    std::vector<stage_row> stages_;
    std::vector<std::string> notes_;
    std::vector<std::string> previews_;
};

/// Progress on stderr: "[3/9] warm towel ......... 1.23 s  note". On a
/// terminal, update() redraws the current stage's line in place.
class progress {
public:
    progress(bool quiet, int stage_count);
    void begin(const char* name);
    void update(const char* text);
    /// Ends the current stage; returns its duration in seconds.
    double end(const std::string& note);
    void skip(const char* name, const std::string& why);
    void message(const char* text);

private:
    using clock = std::chrono::steady_clock;
    bool quiet_, tty_;
    int count_, index_ = 0;
    std::string name_;
    clock::time_point start_{};
    bool dirty_ = false;
};

}  // namespace creature

#endif  // PELT_CREATURE_REPORT_HPP
