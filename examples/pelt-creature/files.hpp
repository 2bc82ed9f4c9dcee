// pelt-creature output files: the output directory, a temporary .glb that
// becomes the real one only when everything worked, removal of everything on
// failure or interruption, and the preview renderer (tools/screenshot.mjs).
#ifndef PELT_CREATURE_FILES_HPP
#define PELT_CREATURE_FILES_HPP

#include <string>
#include <vector>

namespace creature {

bool file_exists(const std::string& path);
unsigned long long file_size(const std::string& path);
std::string directory_of(const std::string& path);  ///< "" for a bare file name
std::string strip_glb(const std::string& path);      ///< "out/creature.glb" -> "out/creature"

/// The files one run writes. prepare() creates missing parent directories and
/// checks they are writable; commit() renames the temporary .glb over the
/// final one; anything not committed is removed by abandon() (also called
/// from the destructor and, for the temporary file, on SIGINT/SIGTERM).
class output_files {
public:
    explicit output_files(std::string final_glb);
    ~output_files();
    output_files(const output_files&) = delete;
    output_files& operator=(const output_files&) = delete;

    /// false (with a message) when the directory cannot be made or written.
    bool prepare(std::string& error);
    const std::string& temp_glb() const { return temp_; }
    const std::string& final_glb() const { return final_; }
    std::string preview_prefix() const { return strip_glb(final_); }
    std::vector<std::string> preview_paths() const;
    /// Previews of an earlier run beside the output (stale once a new .glb is written).
    std::vector<std::string> existing_previews() const;
    void previews_written() { previews_ = true; }
    bool commit(std::string& error);
    void abandon();

private:
    std::string final_, temp_;
    std::vector<std::string> created_dirs_;
    bool committed_ = false, previews_ = false;
};

struct preview_outcome {
    enum kind_t { ok, skipped, failed } kind = skipped;
    std::string message;  ///< why skipped or failed
};

/// Render `glb` with node + tools/screenshot.mjs into PREFIX.front.png and
/// PREFIX.three-quarter.png, checking the viewer decodes `triangles`.
/// Skipped (with a reason) when node, the tools or chromium are missing.
preview_outcome render_previews(const std::string& glb, const std::string& prefix, unsigned long long triangles,
                                bool quiet);

}  // namespace creature

#endif  // PELT_CREATURE_FILES_HPP
