// pelt-creature output files and preview rendering (POSIX).
#include "files.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#ifndef PELT_CREATURE_TOOLS_DIR
#define PELT_CREATURE_TOOLS_DIR ""
#endif

namespace creature {

bool file_exists(const std::string& path) {
    struct stat st;
    return ::stat(path.c_str(), &st) == 0;
}

unsigned long long file_size(const std::string& path) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) return 0;
    return static_cast<unsigned long long>(st.st_size);
}

std::string directory_of(const std::string& path) {
    const std::size_t slash = path.rfind('/');
    if (slash == std::string::npos) return "";
    if (slash == 0) return "/";
    return path.substr(0, slash);
}

std::string strip_glb(const std::string& path) {
    if (path.size() >= 4) {
        std::string ext = path.substr(path.size() - 4);
        for (char& c : ext) c = static_cast<char>(c | 0x20);
        if (ext == ".glb") return path.substr(0, path.size() - 4);
    }
    return path;
}

namespace {

// The temporary file to remove if the run is interrupted (a fixed buffer:
// the signal handler may only call async-signal-safe functions).
char g_interrupt_path[4096];

extern "C" void on_interrupt(int sig) {
    if (g_interrupt_path[0]) ::unlink(g_interrupt_path);
    static const char msg[] = "\npelt-creature: interrupted, nothing written\n";
    ssize_t ignored = ::write(2, msg, sizeof(msg) - 1);
    (void)ignored;
    ::_exit(128 + sig);
}

void watch_interrupts(const std::string& path) {
    std::snprintf(g_interrupt_path, sizeof(g_interrupt_path), "%s", path.c_str());
    struct sigaction sa;
    std::memset(&sa, 0, sizeof(sa));
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, nullptr);
    ::sigaction(SIGTERM, &sa, nullptr);
    ::sigaction(SIGHUP, &sa, nullptr);
}

void unwatch_interrupts() { g_interrupt_path[0] = '\0'; }

}  // namespace

output_files::output_files(std::string final_glb) : final_(std::move(final_glb)) {
    const std::string dir = directory_of(final_);
    const std::string base = final_.substr(dir.empty() ? 0 : dir.size() + (dir == "/" ? 0 : 1));
    temp_ = (dir.empty() ? "" : (dir == "/" ? dir : dir + "/")) + "." + base + ".tmp-" + std::to_string(::getpid());
}

output_files::~output_files() { abandon(); }

bool output_files::prepare(std::string& error) {
    // Create missing parents, outermost first, remembering which we made.
    std::string dir = directory_of(final_);
    std::vector<std::string> missing;
    while (!dir.empty() && dir != "/" && dir != "." && !file_exists(dir)) {
        missing.push_back(dir);
        dir = directory_of(dir);
    }
    for (std::size_t i = missing.size(); i-- > 0;) {
        if (::mkdir(missing[i].c_str(), 0777) != 0 && errno != EEXIST) {
            error = "cannot create directory " + missing[i] + ": " + std::strerror(errno);
            abandon();
            return false;
        }
        created_dirs_.push_back(missing[i]);
    }
    struct stat st;
    if (::stat(final_.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
        error = final_ + " is a directory";
        abandon();
        return false;
    }
    const int fd = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0666);
    if (fd < 0) {
        error = "cannot write in " + (directory_of(final_).empty() ? std::string(".") : directory_of(final_)) + ": " +
                std::strerror(errno);
        abandon();
        return false;
    }
    ::close(fd);
    ::unlink(temp_.c_str());
    watch_interrupts(temp_);
    return true;
}

std::vector<std::string> output_files::preview_paths() const {
    const std::string p = preview_prefix();
    return {p + ".front.png", p + ".three-quarter.png"};
}

std::vector<std::string> output_files::existing_previews() const {
    std::vector<std::string> out;
    for (const std::string& p : preview_paths())
        if (file_exists(p)) out.push_back(p);
    return out;
}

bool output_files::commit(std::string& error) {
    if (::rename(temp_.c_str(), final_.c_str()) != 0) {
        error = "cannot move " + temp_ + " to " + final_ + ": " + std::strerror(errno);
        return false;
    }
    committed_ = true;
    unwatch_interrupts();
    return true;
}

void output_files::abandon() {
    if (committed_) return;
    ::unlink(temp_.c_str());
    if (previews_) {
        for (const std::string& p : preview_paths()) ::unlink(p.c_str());
        previews_ = false;
    }
    for (std::size_t i = created_dirs_.size(); i-- > 0;) ::rmdir(created_dirs_[i].c_str());  // only if empty
    created_dirs_.clear();
    unwatch_interrupts();
}

namespace {

std::string find_on_path(const char* name) {
    const char* path = std::getenv("PATH");
    if (!path) return "";
    std::string p(path);
    std::size_t start = 0;
    while (start <= p.size()) {
        std::size_t colon = p.find(':', start);
        if (colon == std::string::npos) colon = p.size();
        std::string dir = p.substr(start, colon - start);
        start = colon + 1;
        if (dir.empty()) continue;
        const std::string candidate = dir + "/" + name;
        if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    }
    return "";
}

std::string tools_dir() {
    const char* env = std::getenv("PELT_TOOLS_DIR");
    if (env && *env) return env;
    return PELT_CREATURE_TOOLS_DIR;
}

}  // namespace

preview_outcome render_previews(const std::string& glb, const std::string& prefix, unsigned long long triangles,
                                bool quiet) {
    (void)quiet;
    preview_outcome r;
    const std::string tools = tools_dir();
    const std::string script = tools + "/screenshot.mjs";
    if (tools.empty() || !file_exists(script)) {
        r.message = "previews skipped: tools/screenshot.mjs not found (set PELT_TOOLS_DIR to pelt's tools/ directory)";
        return r;
    }
    if (!file_exists(tools + "/node_modules/playwright-core")) {
        r.message = "previews skipped: playwright-core is not installed (run tools/setup.sh, or cd tools && npm ci)";
        return r;
    }
    const std::string node = find_on_path("node");
    if (node.empty()) {
        r.message = "previews skipped: node is not on PATH (install nodejs, or pass --no-preview)";
        return r;
    }
    const char* chromium_env = std::getenv("PELT_CHROMIUM");
    std::string chromium = chromium_env && *chromium_env ? chromium_env : "";
    if (chromium.empty() && ::access("/usr/bin/chromium", X_OK) == 0) chromium = "/usr/bin/chromium";
    if (chromium.empty()) chromium = find_on_path("chromium");
    if (chromium.empty()) {
        r.message = "previews skipped: chromium is not installed (apt-get install chromium, or pass --no-preview)";
        return r;
    }

    const std::string tri = std::to_string(triangles);
    std::vector<std::string> args = {node, script, glb, "--out-prefix", prefix, "--expect-triangles", tri,
                                     "--chromium", chromium};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(&a[0]);
    argv.push_back(nullptr);

    int pipefd[2];
    if (::pipe(pipefd) != 0) {
        r.kind = preview_outcome::failed;
        r.message = std::string("cannot start the preview renderer: ") + std::strerror(errno);
        return r;
    }
    const pid_t pid = ::fork();
    if (pid < 0) {
        ::close(pipefd[0]);
        ::close(pipefd[1]);
        r.kind = preview_outcome::failed;
        r.message = std::string("cannot start the preview renderer: ") + std::strerror(errno);
        return r;
    }
    if (pid == 0) {
        ::dup2(pipefd[1], 1);
        ::dup2(pipefd[1], 2);
        ::close(pipefd[0]);
        ::close(pipefd[1]);
        const int devnull = ::open("/dev/null", O_RDONLY);
        if (devnull >= 0) ::dup2(devnull, 0);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    ::close(pipefd[1]);
    std::string output;
    char buf[4096];
    for (;;) {
        const ssize_t n = ::read(pipefd[0], buf, sizeof(buf));
        if (n > 0) output.append(buf, static_cast<std::size_t>(n));
        else if (n == 0 || errno != EINTR) break;
    }
    ::close(pipefd[0]);
    int st = 0;
    while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
    }
    const int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
    while (!output.empty() && (output.back() == '\n' || output.back() == ' ')) output.pop_back();
    if (code == 0) {
        r.kind = preview_outcome::ok;
    } else if (code == 3) {
        r.kind = preview_outcome::skipped;
        r.message = "previews skipped: the browser could not start: " + output;
    } else {
        r.kind = preview_outcome::failed;
        r.message = "the preview check failed (exit " + std::to_string(code) + "): " + output;
    }
    return r;
}

}  // namespace creature
