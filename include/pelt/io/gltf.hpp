// pelt/io/gltf.hpp - glTF 2.0 writer and reader with KHR_draco_mesh_compression.
//
// Technique: the Khronos glTF 2.0 container (JSON + binary buffer, or GLB),
// meshes compressed with Google's Draco (Edgebreaker connectivity coding,
// quantized attributes with parallelogram / octahedral prediction), textures
// as PNG (stb_image_write). The writer encodes every triangle primitive, then
// decodes it again so that accessor counts and POSITION bounds describe the
// decoded data exactly, as the extension requires. The reader treats files as
// untrusted: size limits before allocating, every offset/stride/count checked
// against its buffer, JSON parsed without exceptions (nlohmann-json's
// non-throwing parser after a nesting-depth scan), Draco decoded through
// Draco's own decoder and every decoded index checked.
//
// Complexity: O(file size + vertices + triangles) for both directions, plus
// Draco's own O(V + T) coders. Allocates the output scene, one copy of the
// encoded file (writer) or of the file's bytes and buffers (reader), and Draco's
// scratch; pelt-owned results go through the context's allocator.
//
// This header declares the API; exactly one translation unit of a program
// defines PELT_GLTF_IMPLEMENTATION before including it (pelt's build does that
// in cmake/pelt_gltf_impl.cpp, the static library `pelt_gltf_impl`). The
// implementation needs Draco, nlohmann-json and stb (target pelt::gltf).
//
// Visibility: glTF has no per-node visibility flag. A scene_mesh with
// `hidden = true` becomes a node that is NOT listed in the default scene
// (scene 0, what viewers show); it is listed in a second scene named
// "pelt.hidden" and carries `"pelt_hidden": true` in its node extras. The
// reader marks a mesh hidden when that flag is set or when its node is not
// reachable from the default scene.
//
// Why not tinygltf's loader: under -fno-exceptions its GLB path calls
// `std::vector::at(0)` on an empty buffer when a buffer declares byteLength 0
// (std::out_of_range -> terminate), and its extras/extensions conversion
// recurses without a depth limit. pelt's reader therefore walks the
// nlohmann-json document itself; tinygltf is not needed at all.
#ifndef PELT_IO_GLTF_HPP
#define PELT_IO_GLTF_HPP

#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/image.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/mesh.hpp"
#include "pelt/core/status.hpp"

#include <glm/vec4.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

PELT_NAMESPACE_BEGIN

/// PBR metallic-roughness material. Texture fields index scene::textures
/// (-1: none).
struct material {
    std::string name;
    glm::vec4 base_color{1.0f};
    int base_color_texture = -1;
    int normal_texture = -1;
    enum class alpha { opaque, mask, blend } alpha_mode = alpha::opaque;
    float alpha_cutoff = 0.5f;  ///< used with alpha::mask
    bool double_sided = false;
    float metallic = 0.0f, roughness = 1.0f;
};

/// A morph target: per-vertex deltas, one per position of the mesh. The
/// writer stores only the vertices that move (sparse accessors) and lists the
/// names in the glTF mesh's `extras.targetNames` (what three.js and Blender
/// read); with Draco the mesh is sequentially encoded so that the decoded
/// vertex order is the targets' order (KHR_draco_mesh_compression, "Morph
/// targets"), and the writer checks the decoded order against the source.
struct morph_target {
    std::string name;
    pelt::vector<glm::vec3> positions;  ///< POSITION deltas (required)
    pelt::vector<glm::vec3> normals;    ///< NORMAL deltas: empty, or one per position (the mesh needs normals)

    explicit morph_target(const context& ctx = default_context())
        : positions(ctx.allocator_for<glm::vec3>()), normals(ctx.allocator_for<glm::vec3>()) {}
};

/// One node with one triangle primitive.
struct scene_mesh {
    std::string name;
    pelt::mesh mesh;                ///< positions, optional normals / uvs (one per position)
    pelt::vector<glm::vec4> tangents, colors;  ///< optional, one per position (tangent w = +-1)
    pelt::vector<morph_target> targets;  ///< optional; all with normals or all without
    int material = -1;              ///< index into scene::materials, -1: glTF default material
    bool hidden = false;            ///< see "Visibility" above
    std::string extras_json;        ///< a JSON object (or empty) stored as the node's extras

    explicit scene_mesh(const context& ctx = default_context())
        : mesh(ctx), tangents(ctx.allocator_for<glm::vec4>()), colors(ctx.allocator_for<glm::vec4>()),
          targets(ctx.allocator_for<morph_target>()) {}
};

/// Key frames of one mesh's morph target weights: at `times[k]` (seconds,
/// strictly increasing, from 0) the weights are `weights[k * targets ..
/// (k + 1) * targets)`, linearly interpolated between keys. Written as a glTF
/// animation channel with the path "weights" on the mesh's node; channels with
/// equal key frames share one sampler.
struct morph_channel {
    std::uint32_t mesh = 0;       ///< index into scene::meshes (a mesh with targets)
    pelt::vector<float> times;    ///< key times in seconds
    pelt::vector<float> weights;  ///< times.size() x the mesh's target count, key-major

    explicit morph_channel(const context& ctx = default_context())
        : times(ctx.allocator_for<float>()), weights(ctx.allocator_for<float>()) {}
};

/// A named animation of morph weights (a facial expression played on the skin
/// and on every part that carries the skin's targets).
struct morph_animation {
    std::string name;
    pelt::vector<morph_channel> channels;  ///< at most one per mesh

    explicit morph_animation(const context& ctx = default_context()) : channels(ctx.allocator_for<morph_channel>()) {}
};

struct scene {
    pelt::vector<scene_mesh> meshes;
    pelt::vector<material> materials;
    pelt::vector<image_rgba8> textures;  ///< written as PNG
    pelt::vector<morph_animation> animations;  ///< read: the "weights" channels of the file's animations
    std::string extras_json;             ///< a JSON object (or empty): generation parameters; pelt adds its version

    explicit scene(const context& ctx = default_context())
        : meshes(ctx.allocator_for<scene_mesh>()),
          materials(ctx.allocator_for<material>()),
          textures(ctx.allocator_for<image_rgba8>()),
          animations(ctx.allocator_for<morph_animation>()) {}
};

/// Writer settings. Quantization bits are Draco's (1..30); speeds 0..9
/// (0: smallest, 9: fastest; Draco uses the larger of the two). Speed 10
/// selects Draco's sequential coder (about 9x larger files) and is rejected.
///
/// Defaults, by measurement (benchmarks/gltf, README table): bits 14/10/12
/// are glTF Transform's defaults (0.06 mm steps on a 1 m creature); speed 3
/// (Draco's own default, compression level 7) gives files 8-19% smaller than
/// speed 5 for 10-30% more encode time and still decodes at over 10 million
/// triangles per second; speed 0 saves another 4-13% at twice the time.
struct write_options {
    bool draco = true;
    int position_bits = 14, normal_bits = 10, uv_bits = 12, color_bits = 8, tangent_bits = 10;
    int encode_speed = 3, decode_speed = 3;
    /// Paths ending in ".glb" are always GLB and ".gltf" always JSON + a
    /// sibling ".bin"; any other name follows this flag.
    bool binary = true;
};

struct write_report {
    std::size_t bytes = 0;            ///< total bytes written (.glb, or .gltf + .bin)
    std::size_t vertices = 0, triangles = 0;  ///< decoded counts, summed over meshes
    std::size_t geometry_bytes = 0;   ///< Draco (or raw attribute + index) bytes
    std::size_t texture_bytes = 0;    ///< PNG bytes
    std::size_t morph_bytes = 0;      ///< sparse morph target indices + deltas
    std::size_t repaired_normals = 0; ///< zero or non-finite normals written as (0,0,1)
    pelt::vector<std::uint32_t> mesh_vertices, mesh_triangles;  ///< per scene mesh, decoded

    explicit write_report(const context& ctx = default_context())
        : mesh_vertices(ctx.allocator_for<std::uint32_t>()), mesh_triangles(ctx.allocator_for<std::uint32_t>()) {}
};

/// Reader limits (untrusted input).
struct read_options {
    std::size_t max_file_bytes = std::size_t(1) << 30;      ///< the file and every external buffer
    std::size_t max_vertices = std::size_t(1) << 26;        ///< summed over the scene
    std::size_t max_triangles = std::size_t(1) << 26;
    std::size_t max_nodes = 1u << 20;
    int max_json_depth = 64;
    bool load_textures = true;        ///< decode PNG/JPEG images (stb_image) into scene::textures
    bool apply_transforms = true;     ///< bake node world transforms into positions/normals
    std::uint32_t max_texture_size = default_max_image_size;
    std::size_t max_morph_deltas = std::size_t(1) << 24;   ///< morph targets x vertices, summed over the scene
};

/// Write `s` to `path` atomically (temporary file in the same directory, then
/// rename): on failure no partial file is left and an existing file is kept.
[[nodiscard]] result<write_report> write_gltf(const char* path, const scene& s, const write_options& o = {},
                                              const context& ctx = default_context());

/// Encode `s` as GLB into `out` (no file system).
[[nodiscard]] result<write_report> write_glb_to_memory(pelt::vector<std::uint8_t>& out, const scene& s,
                                                       const write_options& o = {},
                                                       const context& ctx = default_context());

/// Read a .glb or .gltf (external buffers/images relative to the file's
/// directory; no absolute paths, no "..", no URL schemes other than data:).
[[nodiscard]] result<scene> read_gltf(const char* path, const read_options& o = {},
                                      const context& ctx = default_context());

/// Read GLB or glTF JSON bytes; only embedded (GLB BIN chunk, data: URI)
/// buffers are allowed.
[[nodiscard]] result<scene> read_gltf_from_memory(const void* data, std::size_t size, const read_options& o = {},
                                                  const context& ctx = default_context());

/// Write an RGBA8 image as PNG, atomically.
status write_png(const char* path, const image_rgba8& img);

/// Check `s` as the writer does before it encodes anything: counts, indices,
/// finite values, materials, textures, morph targets, animations, extras.
[[nodiscard]] status validate_scene(const scene& s);

/// Encode an RGBA8 image as PNG bytes into `out` (replaced).
[[nodiscard]] status encode_png(pelt::vector<std::uint8_t>& out, const image_rgba8& img);

PELT_NAMESPACE_END

#endif  // PELT_IO_GLTF_HPP

// ---------------------------------------------------------------------------
// Implementation: compiled once per program (see the top of this file).
#if defined(PELT_GLTF_IMPLEMENTATION) && !defined(PELT_IO_GLTF_IMPLEMENTED)
#define PELT_IO_GLTF_IMPLEMENTED

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/compression/expert_encode.h>
#include <draco/mesh/mesh.h>

#include <nlohmann/json.hpp>

#define STBI_ONLY_PNG
#define STBI_ONLY_JPEG
#define STBI_NO_STDIO
#define STBI_NO_LINEAR
#define STBI_NO_HDR
#define STBI_MAX_DIMENSIONS 16384
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#include <stb_image.h>
#define STBI_WRITE_NO_STDIO
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#if defined(_WIN32)
#include <io.h>
#include <windows.h>
#else
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#endif

PELT_NAMESPACE_BEGIN
namespace detail {
namespace gltf {

using json = nlohmann::json;
using bytes = std::vector<std::uint8_t>;

// glTF constants.
constexpr int ct_byte = 5120, ct_ubyte = 5121, ct_short = 5122, ct_ushort = 5123, ct_uint = 5125, ct_float = 5126;
constexpr int target_array_buffer = 34962, target_element_array_buffer = 34963;
constexpr const char* draco_ext = "KHR_draco_mesh_compression";
constexpr const char* hidden_key = "pelt_hidden";
constexpr const char* hidden_scene_name = "pelt.hidden";

// ---- strings and numbers ---------------------------------------------------

inline bool valid_utf8(const std::string& s) noexcept {
    const unsigned char* p = reinterpret_cast<const unsigned char*>(s.data());
    const std::size_t n = s.size();
    for (std::size_t i = 0; i < n;) {
        const unsigned char c = p[i];
        std::size_t len = 0;
        std::uint32_t cp = 0;
        if (c < 0x80) {
            ++i;
            continue;
        } else if ((c & 0xE0) == 0xC0) {
            len = 2, cp = c & 0x1F;
        } else if ((c & 0xF0) == 0xE0) {
            len = 3, cp = c & 0x0F;
        } else if ((c & 0xF8) == 0xF0) {
            len = 4, cp = c & 0x07;
        } else {
            return false;
        }
        if (i + len > n) return false;
        for (std::size_t k = 1; k < len; ++k) {
            if ((p[i + k] & 0xC0) != 0x80) return false;
            cp = (cp << 6) | (p[i + k] & 0x3F);
        }
        if ((len == 2 && cp < 0x80) || (len == 3 && cp < 0x800) || (len == 4 && cp < 0x10000) || cp > 0x10FFFF ||
            (cp >= 0xD800 && cp <= 0xDFFF))
            return false;
        i += len;
    }
    return true;
}

/// The shortest decimal that reads back as the same float, as a double (so
/// 0.8f is written "0.8", not "0.800000011920929").
inline double short_float(float f) noexcept {
    if (!std::isfinite(f)) return 0.0;
    char buf[32];
    for (int p = 6; p <= 9; ++p) {
        std::snprintf(buf, sizeof(buf), "%.*g", p, static_cast<double>(f));
        const double d = std::strtod(buf, nullptr);
        if (static_cast<float>(d) == f) return d;
    }
    return static_cast<double>(f);
}

/// Deepest [ / { nesting of a JSON text, strings skipped. Stops counting (and
/// returns limit + 1) as soon as the limit is passed.
inline int json_depth(const char* s, std::size_t n, int limit) noexcept {
    int depth = 0, deepest = 0;
    bool in_string = false;
    for (std::size_t i = 0; i < n; ++i) {
        const char c = s[i];
        if (in_string) {
            if (c == '\\') ++i;
            else if (c == '"') in_string = false;
            continue;
        }
        if (c == '"') in_string = true;
        else if (c == '[' || c == '{') {
            if (++depth > deepest) deepest = depth;
            if (deepest > limit) return limit + 1;
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return deepest;
}

/// Parse a JSON text without exceptions; discarded on any error (including
/// invalid UTF-8 and number overflow).
inline json parse_json(const char* s, std::size_t n) { return json::parse(s, s + n, nullptr, false); }

/// A user extras string: empty, or a JSON object.
inline status parse_extras(json& out, const std::string& text, const char* what) {
    out = json::object();
    if (text.empty()) return status::success();
    if (json_depth(text.data(), text.size(), 64) > 64)
        return status::error(errc::invalid_argument, "%s extras JSON nests deeper than 64 levels", what);
    json j = parse_json(text.data(), text.size());
    if (j.is_discarded())
        return status::error(errc::invalid_argument, "%s extras is not valid JSON (or not valid UTF-8): \"%.60s\"",
                             what, text.c_str());
    if (!j.is_object())
        return status::error(errc::invalid_argument, "%s extras must be a JSON object, got \"%.60s\"", what,
                             text.c_str());
    out = std::move(j);
    return status::success();
}

// ---- files -----------------------------------------------------------------

inline std::string dirname_of(const std::string& path) {
    const std::size_t slash = path.find_last_of("/\\");
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}
inline std::string basename_of(const std::string& path) {
    const std::size_t slash = path.find_last_of("/\\");
    return slash == std::string::npos ? path : path.substr(slash + 1);
}
inline bool ends_with_ci(const std::string& s, const char* suffix) {
    const std::size_t n = std::strlen(suffix);
    if (s.size() < n) return false;
    for (std::size_t i = 0; i < n; ++i) {
        char a = s[s.size() - n + i], b = suffix[i];
        if (a >= 'A' && a <= 'Z') a = static_cast<char>(a - 'A' + 'a');
        if (a != b) return false;
    }
    return true;
}

inline status read_file(bytes& out, const std::string& path, std::size_t max_bytes) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return status::error(errc::io_error, "cannot open '%s' for reading: %s", path.c_str(), std::strerror(errno));
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> guard(f, &std::fclose);
    if (std::fseek(f, 0, SEEK_END) != 0)
        return status::error(errc::io_error, "cannot seek in '%s' (not a regular file?)", path.c_str());
    const long size = std::ftell(f);
    if (size < 0) return status::error(errc::io_error, "cannot tell the size of '%s'", path.c_str());
    if (static_cast<unsigned long>(size) > max_bytes)
        return status::error(errc::out_of_memory, "'%s' is %ld bytes, more than the limit of %zu (read_options::max_file_bytes)",
                             path.c_str(), size, max_bytes);
    std::rewind(f);
    out.resize(static_cast<std::size_t>(size));
    if (size > 0 && std::fread(out.data(), 1, out.size(), f) != out.size())
        return status::error(errc::io_error, "could not read all %ld bytes of '%s'", size, path.c_str());
    return status::success();
}

/// One file to replace: its final path and its bytes (a list of pieces).
struct pending_file {
    std::string path;
    std::vector<std::pair<const void*, std::size_t>> pieces;
    std::string temp;
};

#if defined(_WIN32)
inline status write_files_atomically(std::vector<pending_file>& files) {
    for (std::size_t i = 0; i < files.size(); ++i) {
        pending_file& f = files[i];
        f.temp = f.path + ".pelt-tmp";
        std::FILE* out = std::fopen(f.temp.c_str(), "wb");
        bool ok = out != nullptr;
        for (const auto& p : f.pieces)
            if (ok && p.second) ok = std::fwrite(p.first, 1, p.second, out) == p.second;
        if (out) ok = (std::fclose(out) == 0) && ok;
        if (!ok) {
            for (std::size_t k = 0; k <= i; ++k) std::remove(files[k].temp.c_str());
            return status::error(errc::io_error, "cannot write '%s'", f.temp.c_str());
        }
    }
    for (const pending_file& f : files)
        if (!MoveFileExA(f.temp.c_str(), f.path.c_str(), MOVEFILE_REPLACE_EXISTING)) {
            for (const pending_file& g : files) std::remove(g.temp.c_str());
            return status::error(errc::io_error, "cannot rename '%s' to '%s'", f.temp.c_str(), f.path.c_str());
        }
    return status::success();
}
#else
inline status write_all(int fd, const void* data, std::size_t size) {
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t w = ::write(fd, p, size);
        if (w < 0) {
            if (errno == EINTR) continue;
            return status::error(errc::io_error, "%s", std::strerror(errno));
        }
        if (w == 0) return status::error(errc::io_error, "write returned 0");
        p += w;
        size -= static_cast<std::size_t>(w);
    }
    return status::success();
}

/// Every file goes to a temporary in its own directory (mkstemp), is flushed
/// to disk, and only when all were written are they renamed over their
/// targets. Any failure removes the temporaries and leaves targets untouched.
inline status write_files_atomically(std::vector<pending_file>& files) {
    auto cleanup = [&](std::size_t upto) {
        for (std::size_t k = 0; k < upto && k < files.size(); ++k)
            if (!files[k].temp.empty()) ::unlink(files[k].temp.c_str());
    };
    for (std::size_t i = 0; i < files.size(); ++i) {
        pending_file& f = files[i];
        std::string tmpl = dirname_of(f.path) + "." + basename_of(f.path) + ".pelt-XXXXXX";
        std::vector<char> name(tmpl.begin(), tmpl.end());
        name.push_back('\0');
        const int fd = ::mkstemp(name.data());
        if (fd < 0) {
            const int e = errno;
            cleanup(i);
            return status::error(errc::io_error, "cannot create a temporary file next to '%s': %s", f.path.c_str(),
                                 std::strerror(e));
        }
        f.temp = name.data();
        // Keep the permissions of the file being replaced; new files get 0644.
        struct stat st;
        const mode_t mode = ::stat(f.path.c_str(), &st) == 0 ? (st.st_mode & 07777) : 0644;
        status s = ::fchmod(fd, mode) == 0 ? status::success()
                                           : status::error(errc::io_error, "fchmod: %s", std::strerror(errno));
        for (const auto& p : f.pieces)
            if (s.ok()) s = write_all(fd, p.first, p.second);
        if (s.ok() && ::fsync(fd) != 0) s = status::error(errc::io_error, "fsync: %s", std::strerror(errno));
        if (::close(fd) != 0 && s.ok()) s = status::error(errc::io_error, "close: %s", std::strerror(errno));
        if (!s.ok()) {
            cleanup(i + 1);
            return s.prepend((std::string("writing '") + f.path + "': ").c_str());
        }
    }
    for (std::size_t i = 0; i < files.size(); ++i)
        if (std::rename(files[i].temp.c_str(), files[i].path.c_str()) != 0) {
            const int e = errno;
            cleanup(files.size());
            return status::error(errc::io_error, "cannot rename '%s' to '%s': %s", files[i].temp.c_str(),
                                 files[i].path.c_str(), std::strerror(e));
        }
    return status::success();
}
#endif

// ---- PNG -------------------------------------------------------------------

template <class Bytes>
void png_sink(void* user, void* data, int size) {
    Bytes* out = static_cast<Bytes*>(user);
    const std::uint8_t* p = static_cast<const std::uint8_t*>(data);
    out->insert(out->end(), p, p + size);
}

inline status check_image(const image_rgba8& img, const char* what, std::size_t index) {
    if (img.empty())
        return status::error(errc::invalid_argument, "%s %zu is empty (%ux%u)", what, index, img.width, img.height);
    if (img.width > 65535 || img.height > 65535)
        return status::error(errc::invalid_argument, "%s %zu is %ux%u, larger than PNG encoding here allows", what,
                             index, img.width, img.height);
    if (img.pixels.size() != std::size_t(img.width) * img.height * 4)
        return status::error(errc::invalid_argument, "%s %zu is %ux%u but holds %zu bytes, %zu expected", what, index,
                             img.width, img.height, img.pixels.size(), std::size_t(img.width) * img.height * 4);
    return status::success();
}

inline status encode_png(bytes& out, const image_rgba8& img, std::size_t index) {
    PELT_TRY(check_image(img, "texture", index));
    out.clear();
    if (!stbi_write_png_to_func(&png_sink<bytes>, &out, static_cast<int>(img.width), static_cast<int>(img.height), 4,
                                img.pixels.data(), static_cast<int>(img.width * 4)))
        return status::error(errc::out_of_memory, "PNG encoding of texture %zu (%ux%u) failed", index, img.width,
                             img.height);
    return status::success();
}

// ---- writer ----------------------------------------------------------------

/// One primitive's attributes as the writer stores them (normals unit, colors
/// clamped), in the order: POSITION, NORMAL, TEXCOORD_0, TANGENT, COLOR_0.
struct prepared_mesh {
    std::vector<float> normals;   // 3 per vertex, empty when absent
    std::vector<float> tangents;  // 4 per vertex
    std::vector<float> colors;    // 4 per vertex
    std::size_t repaired = 0;
};

inline void prepare(prepared_mesh& p, const scene_mesh& m) {
    const std::size_t n = m.mesh.vertex_count();
    if (!m.mesh.normals.empty()) {
        p.normals.resize(3 * n);
        for (std::size_t i = 0; i < n; ++i) {
            glm::vec3 v = m.mesh.normals[i];
            const float len = glm::length(v);
            if (!(len > 1e-20f) || !std::isfinite(len)) {
                v = glm::vec3(0, 0, 1);
                ++p.repaired;
            } else {
                v /= len;
            }
            p.normals[3 * i] = v.x, p.normals[3 * i + 1] = v.y, p.normals[3 * i + 2] = v.z;
        }
    }
    if (!m.tangents.empty()) {
        p.tangents.resize(4 * n);
        for (std::size_t i = 0; i < n; ++i) {
            glm::vec3 v(m.tangents[i]);
            const float len = glm::length(v);
            if (!(len > 1e-20f) || !std::isfinite(len)) {
                v = glm::vec3(1, 0, 0);
                ++p.repaired;
            } else {
                v /= len;
            }
            p.tangents[4 * i] = v.x, p.tangents[4 * i + 1] = v.y, p.tangents[4 * i + 2] = v.z;
            p.tangents[4 * i + 3] = m.tangents[i].w < 0.0f ? -1.0f : 1.0f;
        }
    }
    if (!m.colors.empty()) {
        p.colors.resize(4 * n);
        for (std::size_t i = 0; i < n; ++i)
            for (int k = 0; k < 4; ++k) {
                const float c = m.colors[i][k];
                p.colors[4 * i + k] = std::isfinite(c) ? std::min(1.0f, std::max(0.0f, c)) : 0.0f;
            }
    }
}

struct encoded_mesh {
    bytes draco;                         // Draco bitstream (draco mode)
    std::uint32_t points = 0, faces = 0; // decoded counts
    int ids[5] = {-1, -1, -1, -1, -1};   // unique ids: position, normal, uv, tangent, color
    glm::vec3 min{0.0f}, max{0.0f};      // decoded POSITION bounds
};

inline int add_draco_attribute(draco::Mesh& dm, draco::GeometryAttribute::Type type, int comps, const float* data,
                               std::size_t n) {
    draco::GeometryAttribute ga;
    ga.Init(type, nullptr, static_cast<std::uint8_t>(comps), draco::DT_FLOAT32, false,
            static_cast<std::int64_t>(sizeof(float) * comps), 0);
    const int id = dm.AddAttribute(ga, true, static_cast<draco::AttributeValueIndex::ValueType>(n));
    draco::PointAttribute* pa = dm.attribute(id);
    for (std::size_t i = 0; i < n; ++i)
        pa->SetAttributeValue(draco::AttributeValueIndex(static_cast<std::uint32_t>(i)), data + comps * i);
    return id;
}

/// Morph targets index the source vertices: the decoded mesh must have every
/// vertex, in the source order (each decoded position and uv within one
/// quantization step of its source vertex).
inline status check_decoded_order(const draco::Mesh& dm, const encoded_mesh& e, const scene_mesh& m,
                                  const write_options& o) {
    const std::size_t n = m.mesh.vertex_count();
    if (dm.num_points() != n)
        return status::error(errc::invalid_mesh,
                             "mesh '%s' has morph targets but Draco decodes %u of its %zu vertices (unused vertices are "
                             "dropped: remove them first)",
                             m.name.c_str(), dm.num_points(), n);
    const aabb box = bounds(m.mesh);
    const glm::vec3 ext = box.max - box.min;
    const float range = std::max(ext.x, std::max(ext.y, ext.z));
    const float pos_tol = 1.01f * range / float((1u << std::min(o.position_bits, 30)) - 1) + 1e-6f * (1.0f + range);
    const draco::PointAttribute* pos = dm.GetAttributeByUniqueId(static_cast<std::uint32_t>(e.ids[0]));
    const draco::PointAttribute* uv = e.ids[2] >= 0 ? dm.GetAttributeByUniqueId(static_cast<std::uint32_t>(e.ids[2])) : nullptr;
    float uv_range = 0.0f;
    for (const glm::vec2& t : m.mesh.uvs) uv_range = std::max(uv_range, std::max(std::fabs(t.x), std::fabs(t.y)));
    const float uv_tol = 2.02f * uv_range / float((1u << std::min(o.uv_bits, 30)) - 1) + 1e-6f;
    for (std::uint32_t i = 0; i < n; ++i) {
        float v[3] = {0, 0, 0};
        pos->ConvertValue<float>(pos->mapped_index(draco::PointIndex(i)), 3, v);
        const glm::vec3 d = glm::abs(glm::vec3(v[0], v[1], v[2]) - m.mesh.positions[i]);
        bool off = std::max(d.x, std::max(d.y, d.z)) > pos_tol;
        if (uv && !off) {
            float t[2] = {0, 0};
            uv->ConvertValue<float>(uv->mapped_index(draco::PointIndex(i)), 2, t);
            off = std::max(std::fabs(t[0] - m.mesh.uvs[i].x), std::fabs(t[1] - m.mesh.uvs[i].y)) > uv_tol;
        }
        if (off)
            return status::error(errc::invalid_mesh,
                                 "Draco changed the vertex order of mesh '%s' (decoded vertex %u is not source vertex %u): "
                                 "its morph targets would not line up",
                                 m.name.c_str(), i, i);
    }
    return status::success();
}

inline status draco_encode(encoded_mesh& out, const scene_mesh& m, const prepared_mesh& p, const write_options& o) {
    const std::size_t n = m.mesh.vertex_count(), t = m.mesh.triangle_count();
    draco::Mesh dm;
    dm.set_num_points(static_cast<draco::PointIndex::ValueType>(n));
    dm.SetNumFaces(t);
    for (std::size_t f = 0; f < t; ++f) {
        draco::Mesh::Face face;
        for (int k = 0; k < 3; ++k) face[k] = draco::PointIndex(m.mesh.indices[3 * f + k]);
        dm.SetFace(draco::FaceIndex(static_cast<std::uint32_t>(f)), face);
    }
    int att[5] = {-1, -1, -1, -1, -1};
    att[0] = add_draco_attribute(dm, draco::GeometryAttribute::POSITION, 3, &m.mesh.positions[0].x, n);
    if (!p.normals.empty()) att[1] = add_draco_attribute(dm, draco::GeometryAttribute::NORMAL, 3, p.normals.data(), n);
    if (!m.mesh.uvs.empty()) att[2] = add_draco_attribute(dm, draco::GeometryAttribute::TEX_COORD, 2, &m.mesh.uvs[0].x, n);
    if (!p.tangents.empty()) att[3] = add_draco_attribute(dm, draco::GeometryAttribute::GENERIC, 4, p.tangents.data(), n);
    if (!p.colors.empty()) att[4] = add_draco_attribute(dm, draco::GeometryAttribute::COLOR, 4, p.colors.data(), n);

    draco::ExpertEncoder enc(dm);
    const int bits[5] = {o.position_bits, o.normal_bits, o.uv_bits, o.tangent_bits, o.color_bits};
    for (int k = 0; k < 5; ++k)
        if (att[k] >= 0) enc.SetAttributeQuantization(att[k], bits[k]);
    enc.SetSpeedOptions(o.encode_speed, o.decode_speed);
    // Edgebreaker reorders vertices; morph targets (stored outside Draco) need the source order.
    enc.SetEncodingMethod(m.targets.empty() ? draco::MESH_EDGEBREAKER_ENCODING : draco::MESH_SEQUENTIAL_ENCODING);
    draco::EncoderBuffer buffer;
    const draco::Status es = enc.EncodeToBuffer(&buffer);
    if (!es.ok())
        return status::error(errc::invalid_mesh, "Draco could not encode mesh '%s': %s", m.name.c_str(),
                             es.error_msg());
    out.draco.assign(reinterpret_cast<const std::uint8_t*>(buffer.data()),
                     reinterpret_cast<const std::uint8_t*>(buffer.data()) + buffer.size());
    for (int k = 0; k < 5; ++k) out.ids[k] = att[k] >= 0 ? static_cast<int>(dm.attribute(att[k])->unique_id()) : -1;

    // Decode what was just encoded: counts and bounds must describe the
    // decoded mesh (Draco drops unreferenced points and splits non-manifold
    // ones; quantization moves positions).
    draco::DecoderBuffer in;
    in.Init(buffer.data(), buffer.size());
    draco::Decoder dec;
    auto decoded = dec.DecodeMeshFromBuffer(&in);
    if (!decoded.ok())
        return status::error(errc::invalid_mesh, "Draco could not decode its own encoding of mesh '%s': %s",
                             m.name.c_str(), decoded.status().error_msg());
    const std::unique_ptr<draco::Mesh> dmesh = std::move(decoded).value();
    out.points = dmesh->num_points();
    out.faces = dmesh->num_faces();
    const draco::PointAttribute* pos = dmesh->GetAttributeByUniqueId(static_cast<std::uint32_t>(out.ids[0]));
    if (!pos || out.points == 0 || out.faces == 0)
        return status::error(errc::invalid_mesh, "Draco encoding of mesh '%s' decodes to %u points and %u faces",
                             m.name.c_str(), out.points, out.faces);
    for (int k = 1; k < 5; ++k)
        if (out.ids[k] >= 0 && !dmesh->GetAttributeByUniqueId(static_cast<std::uint32_t>(out.ids[k])))
            return status::error(errc::invalid_mesh, "Draco encoding of mesh '%s' lost attribute %d", m.name.c_str(), k);
    out.min = glm::vec3(std::numeric_limits<float>::max());
    out.max = glm::vec3(-std::numeric_limits<float>::max());
    for (std::uint32_t i = 0; i < out.points; ++i) {
        float v[3] = {0, 0, 0};
        pos->ConvertValue<float>(pos->mapped_index(draco::PointIndex(i)), 3, v);
        const glm::vec3 q(v[0], v[1], v[2]);
        out.min = glm::min(out.min, q);
        out.max = glm::max(out.max, q);
    }
    if (!m.targets.empty()) PELT_TRY(check_decoded_order(*dmesh, out, m, o));
    return status::success();
}

inline status check_options(const write_options& o) {
    const int bits[5] = {o.position_bits, o.normal_bits, o.uv_bits, o.color_bits, o.tangent_bits};
    const char* names[5] = {"position_bits", "normal_bits", "uv_bits", "color_bits", "tangent_bits"};
    for (int k = 0; k < 5; ++k)
        if (bits[k] < 1 || bits[k] > 30)
            return status::error(errc::invalid_argument, "write_options::%s is %d; Draco quantization takes 1..30 bits",
                                 names[k], bits[k]);
    if (o.encode_speed < 0 || o.encode_speed > 9 || o.decode_speed < 0 || o.decode_speed > 9)
        return status::error(errc::invalid_argument,
                             "write_options speeds are %d/%d; use 0..9 (speed 10 switches Draco to its sequential "
                             "coder and makes files about 9x larger)",
                             o.encode_speed, o.decode_speed);
    return status::success();
}

inline status check_scene(const scene& s) {
    if (s.meshes.empty())
        return status::error(errc::invalid_argument, "the scene has no meshes: nothing to write");
    if (!valid_utf8(s.extras_json)) return status::error(errc::invalid_argument, "scene extras are not valid UTF-8");
    for (std::size_t i = 0; i < s.textures.size(); ++i) PELT_TRY(check_image(s.textures[i], "texture", i));
    for (std::size_t i = 0; i < s.materials.size(); ++i) {
        const material& m = s.materials[i];
        if (!valid_utf8(m.name)) return status::error(errc::invalid_argument, "material %zu's name is not valid UTF-8", i);
        const int tex[2] = {m.base_color_texture, m.normal_texture};
        for (int t : tex)
            if (t < -1 || t >= static_cast<int>(s.textures.size()))
                return status::error(errc::invalid_argument, "material %zu ('%s') uses texture %d, the scene has %zu", i,
                                     m.name.c_str(), t, s.textures.size());
        for (int k = 0; k < 4; ++k)
            if (!std::isfinite(m.base_color[k]) || m.base_color[k] < 0.0f || m.base_color[k] > 1.0f)
                return status::error(errc::invalid_argument, "material %zu ('%s') base color component %d is %g, not in [0,1]",
                                     i, m.name.c_str(), k, double(m.base_color[k]));
        if (!(m.metallic >= 0.0f && m.metallic <= 1.0f) || !(m.roughness >= 0.0f && m.roughness <= 1.0f) ||
            !(m.alpha_cutoff >= 0.0f))
            return status::error(errc::invalid_argument,
                                 "material %zu ('%s'): metallic %g and roughness %g must be in [0,1], alpha cutoff %g >= 0",
                                 i, m.name.c_str(), double(m.metallic), double(m.roughness), double(m.alpha_cutoff));
    }
    for (std::size_t i = 0; i < s.meshes.size(); ++i) {
        const scene_mesh& m = s.meshes[i];
        status v = validate(view_of(m.mesh));
        if (!v.ok()) return v.prepend((std::string("scene mesh '") + m.name + "': ").c_str());
        const std::size_t n = m.mesh.vertex_count();
        if (n > 0xFFFFFFFEu || m.mesh.indices.size() > 0xFFFFFFFFu)
            return status::error(errc::invalid_argument, "scene mesh '%s' is too large for glTF accessors", m.name.c_str());
        if (!valid_utf8(m.name) || !valid_utf8(m.extras_json))
            return status::error(errc::invalid_argument, "scene mesh %zu's name or extras are not valid UTF-8", i);
        if (!m.tangents.empty() && m.tangents.size() != n)
            return status::error(errc::invalid_mesh, "scene mesh '%s' has %zu tangents for %zu vertices", m.name.c_str(),
                                 m.tangents.size(), n);
        if (!m.colors.empty() && m.colors.size() != n)
            return status::error(errc::invalid_mesh, "scene mesh '%s' has %zu colors for %zu vertices", m.name.c_str(),
                                 m.colors.size(), n);
        if (!m.tangents.empty() && m.mesh.normals.empty())
            return status::error(errc::invalid_mesh, "scene mesh '%s' has tangents but no normals (glTF requires both)",
                                 m.name.c_str());
        for (std::size_t k = 0; k < m.mesh.uvs.size(); ++k)
            if (!std::isfinite(m.mesh.uvs[k].x) || !std::isfinite(m.mesh.uvs[k].y))
                return status::error(errc::invalid_mesh, "scene mesh '%s': uv %zu is not finite", m.name.c_str(), k);
        for (std::size_t k = 0; k < m.targets.size(); ++k) {
            const morph_target& tg = m.targets[k];
            if (tg.positions.size() != n)
                return status::error(errc::invalid_mesh, "scene mesh '%s' morph target %zu has %zu position deltas for %zu vertices",
                                     m.name.c_str(), k, tg.positions.size(), n);
            if (tg.normals.empty() != m.targets[0].normals.empty() || (!tg.normals.empty() && tg.normals.size() != n))
                return status::error(errc::invalid_mesh,
                                     "scene mesh '%s' morph target %zu has %zu normal deltas: every target needs none or "
                                     "one per vertex (%zu), the same for all targets",
                                     m.name.c_str(), k, tg.normals.size(), n);
            if (!tg.normals.empty() && m.mesh.normals.empty())
                return status::error(errc::invalid_mesh, "scene mesh '%s' morph target %zu has normal deltas but the mesh has no normals",
                                     m.name.c_str(), k);
            if (!valid_utf8(tg.name))
                return status::error(errc::invalid_argument, "scene mesh '%s' morph target %zu's name is not valid UTF-8",
                                     m.name.c_str(), k);
            for (std::size_t i = 0; i < n; ++i) {
                const glm::vec3 d = tg.positions[i], e = tg.normals.empty() ? glm::vec3(0.0f) : tg.normals[i];
                if (!std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.z) || !std::isfinite(e.x) ||
                    !std::isfinite(e.y) || !std::isfinite(e.z))
                    return status::error(errc::invalid_mesh, "scene mesh '%s' morph target %zu ('%s'): delta of vertex %zu is not finite",
                                         m.name.c_str(), k, tg.name.c_str(), i);
            }
        }
        if (m.material < -1 || m.material >= static_cast<int>(s.materials.size()))
            return status::error(errc::invalid_argument, "scene mesh '%s' uses material %d, the scene has %zu",
                                 m.name.c_str(), m.material, s.materials.size());
        if (m.material >= 0 && m.mesh.uvs.empty()) {
            const material& mat = s.materials[static_cast<std::size_t>(m.material)];
            if (mat.base_color_texture >= 0 || mat.normal_texture >= 0)
                return status::error(errc::invalid_mesh,
                                     "scene mesh '%s' uses textured material %d ('%s') but has no uvs", m.name.c_str(),
                                     m.material, mat.name.c_str());
        }
    }
    for (std::size_t a = 0; a < s.animations.size(); ++a) {
        const morph_animation& an = s.animations[a];
        if (!valid_utf8(an.name)) return status::error(errc::invalid_argument, "animation %zu's name is not valid UTF-8", a);
        if (an.channels.empty())
            return status::error(errc::invalid_argument, "animation %zu ('%s') has no channels", a, an.name.c_str());
        for (std::size_t c = 0; c < an.channels.size(); ++c) {
            const morph_channel& ch = an.channels[c];
            if (ch.mesh >= s.meshes.size())
                return status::error(errc::invalid_argument, "animation '%s' channel %zu drives mesh %u, the scene has %zu",
                                     an.name.c_str(), c, ch.mesh, s.meshes.size());
            const scene_mesh& m = s.meshes[ch.mesh];
            if (m.targets.empty())
                return status::error(errc::invalid_argument, "animation '%s' drives the weights of mesh '%s', which has no morph targets",
                                     an.name.c_str(), m.name.c_str());
            for (std::size_t d = 0; d < c; ++d)
                if (an.channels[d].mesh == ch.mesh)
                    return status::error(errc::invalid_argument, "animation '%s' has two channels for mesh '%s'", an.name.c_str(),
                                         m.name.c_str());
            if (ch.times.empty() || ch.weights.size() != ch.times.size() * m.targets.size())
                return status::error(errc::invalid_argument,
                                     "animation '%s' channel %zu (mesh '%s'): %zu weights for %zu keys x %zu targets",
                                     an.name.c_str(), c, m.name.c_str(), ch.weights.size(), ch.times.size(), m.targets.size());
            for (std::size_t k = 0; k < ch.times.size(); ++k)
                if (!std::isfinite(ch.times[k]) || ch.times[k] < 0.0f || (k > 0 && !(ch.times[k] > ch.times[k - 1])))
                    return status::error(errc::invalid_argument,
                                         "animation '%s' channel %zu: key time %zu (%g) is not finite, negative or not after the "
                                         "previous key",
                                         an.name.c_str(), c, k, double(ch.times[k]));
            for (std::size_t k = 0; k < ch.weights.size(); ++k)
                if (!std::isfinite(ch.weights[k]))
                    return status::error(errc::invalid_argument, "animation '%s' channel %zu: weight %zu is not finite",
                                         an.name.c_str(), c, k);
        }
    }
    return status::success();
}

/// The whole file as JSON text and one binary buffer.
struct encoded_file {
    std::string json_text;
    bytes bin;
};

inline void align4(bytes& b) {
    while (b.size() % 4) b.push_back(0);
}

inline std::size_t append(bytes& bin, const void* data, std::size_t size) {
    align4(bin);
    const std::size_t offset = bin.size();
    const std::uint8_t* p = static_cast<const std::uint8_t*>(data);
    bin.insert(bin.end(), p, p + size);
    return offset;
}

inline status encode_scene(encoded_file& out, write_report& report, const scene& s, const write_options& o,
                           const char* bin_uri) {
    PELT_TRY(check_options(o));
    PELT_TRY(check_scene(s));
    json root = json::object();
    json scene_extras;
    PELT_TRY(parse_extras(scene_extras, s.extras_json, "scene"));
    scene_extras["pelt_version"] = PELT_VERSION_STRING;
    root["asset"] = {{"version", "2.0"}, {"generator", "pelt " PELT_VERSION_STRING}};
    json accessors = json::array(), views = json::array(), meshes = json::array(), nodes = json::array();
    json visible = json::array(), hidden = json::array();
    bytes& bin = out.bin;

    auto add_view = [&](std::size_t offset, std::size_t length, int target) {
        json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
        if (target) v["target"] = target;
        views.push_back(std::move(v));
        return views.size() - 1;
    };
    auto vec_accessor = [&](int view, std::size_t count, const char* type) {
        json a = {{"componentType", ct_float}, {"count", count}, {"type", type}};
        if (view >= 0) a["bufferView"] = view;
        accessors.push_back(std::move(a));
        return accessors.size() - 1;
    };

    // A morph target attribute as a sparse accessor: only the vertices whose
    // delta is not exactly zero (none: an accessor of zeros without data).
    // Equal attributes (e.g. the normal deltas of fur shells, which are the
    // skin's) share one accessor.
    struct written_deltas {
        const pelt::vector<glm::vec3>* deltas;
        bool with_bounds;
        std::uint64_t hash;
        std::size_t accessor;
    };
    std::vector<written_deltas> written;
    auto sparse_deltas = [&](const pelt::vector<glm::vec3>& deltas, bool with_bounds) {
        const std::size_t n = deltas.size();
        std::uint64_t hash = 1469598103934665603ull;
        {
            const unsigned char* b = reinterpret_cast<const unsigned char*>(deltas.data());
            for (std::size_t i = 0; i < n * sizeof(glm::vec3); ++i) hash = (hash ^ b[i]) * 1099511628211ull;
        }
        for (const written_deltas& w : written)
            if (w.hash == hash && w.with_bounds == with_bounds && w.deltas->size() == n &&
                std::memcmp(w.deltas->data(), deltas.data(), n * sizeof(glm::vec3)) == 0)
                return w.accessor;
        std::vector<std::uint32_t> moved;
        std::vector<float> values;
        glm::vec3 lo(0.0f), hi(0.0f);
        for (std::size_t i = 0; i < n; ++i) {
            const glm::vec3 d = deltas[i];
            if (d.x == 0.0f && d.y == 0.0f && d.z == 0.0f) continue;
            moved.push_back(static_cast<std::uint32_t>(i));
            values.insert(values.end(), {d.x, d.y, d.z});
            lo = glm::min(lo, d);
            hi = glm::max(hi, d);
        }
        if (moved.size() == n) lo = hi = deltas[0];
        if (moved.size() == n)
            for (const glm::vec3& d : deltas) lo = glm::min(lo, d), hi = glm::max(hi, d);
        json a = {{"componentType", ct_float}, {"count", n}, {"type", "VEC3"}};
        if (!moved.empty()) {
            std::size_t index_bytes, off;
            const bool narrow = n <= 65536;
            if (narrow) {
                std::vector<std::uint16_t> idx(moved.begin(), moved.end());
                index_bytes = idx.size() * 2;
                off = append(bin, idx.data(), index_bytes);
            } else {
                index_bytes = moved.size() * 4;
                off = append(bin, moved.data(), index_bytes);
            }
            const std::size_t iv = add_view(off, index_bytes, 0);
            const std::size_t voff = append(bin, values.data(), values.size() * sizeof(float));
            const std::size_t vv = add_view(voff, values.size() * sizeof(float), 0);
            report.morph_bytes += index_bytes + values.size() * sizeof(float);
            a["sparse"] = {{"count", moved.size()},
                           {"indices", {{"bufferView", iv}, {"componentType", narrow ? ct_ushort : ct_uint}}},
                           {"values", {{"bufferView", vv}}}};
        }
        if (with_bounds) {
            a["min"] = {double(lo.x), double(lo.y), double(lo.z)};
            a["max"] = {double(hi.x), double(hi.y), double(hi.z)};
        }
        accessors.push_back(std::move(a));
        written.push_back({&deltas, with_bounds, hash, accessors.size() - 1});
        return accessors.size() - 1;
    };

    for (std::size_t mi = 0; mi < s.meshes.size(); ++mi) {
        const scene_mesh& m = s.meshes[mi];
        prepared_mesh p;
        prepare(p, m);
        report.repaired_normals += p.repaired;
        const std::size_t n = m.mesh.vertex_count(), t = m.mesh.triangle_count();
        json attributes = json::object(), prim = json::object();
        std::uint32_t points = static_cast<std::uint32_t>(n), faces = static_cast<std::uint32_t>(t);
        if (o.draco) {
            encoded_mesh e;
            PELT_TRY(draco_encode(e, m, p, o));
            points = e.points;
            faces = e.faces;
            const std::size_t off = append(bin, e.draco.data(), e.draco.size());
            report.geometry_bytes += e.draco.size();
            const std::size_t view = add_view(off, e.draco.size(), 0);
            json ext_attr = json::object();
            const char* sem[5] = {"POSITION", "NORMAL", "TEXCOORD_0", "TANGENT", "COLOR_0"};
            const char* types[5] = {"VEC3", "VEC3", "VEC2", "VEC4", "VEC4"};
            for (int k = 0; k < 5; ++k) {
                if (e.ids[k] < 0) continue;
                const std::size_t a = vec_accessor(-1, points, types[k]);
                if (k == 0) {
                    accessors[a]["min"] = {double(e.min.x), double(e.min.y), double(e.min.z)};
                    accessors[a]["max"] = {double(e.max.x), double(e.max.y), double(e.max.z)};
                }
                attributes[sem[k]] = a;
                ext_attr[sem[k]] = e.ids[k];
            }
            accessors.push_back({{"componentType", points <= 65535 ? ct_ushort : ct_uint},
                                 {"count", std::size_t(faces) * 3},
                                 {"type", "SCALAR"}});
            prim["indices"] = accessors.size() - 1;
            prim["extensions"] = {{draco_ext, {{"bufferView", view}, {"attributes", ext_attr}}}};
        } else {
            aabb box = bounds(m.mesh);
            std::size_t off = append(bin, m.mesh.positions.data(), n * 12);
            std::size_t a = vec_accessor(static_cast<int>(add_view(off, n * 12, target_array_buffer)), n, "VEC3");
            accessors[a]["min"] = {double(box.min.x), double(box.min.y), double(box.min.z)};
            accessors[a]["max"] = {double(box.max.x), double(box.max.y), double(box.max.z)};
            attributes["POSITION"] = a;
            auto add_attr = [&](const char* semantic, const float* data, int comps, const char* type) {
                const std::size_t size = n * comps * sizeof(float);
                const std::size_t o2 = append(bin, data, size);
                attributes[semantic] =
                    vec_accessor(static_cast<int>(add_view(o2, size, target_array_buffer)), n, type);
            };
            if (!p.normals.empty()) add_attr("NORMAL", p.normals.data(), 3, "VEC3");
            if (!m.mesh.uvs.empty()) add_attr("TEXCOORD_0", &m.mesh.uvs[0].x, 2, "VEC2");
            if (!p.tangents.empty()) add_attr("TANGENT", p.tangents.data(), 4, "VEC4");
            if (!p.colors.empty()) add_attr("COLOR_0", p.colors.data(), 4, "VEC4");
            std::size_t index_bytes;
            if (n <= 65535) {
                std::vector<std::uint16_t> idx(m.mesh.indices.begin(), m.mesh.indices.end());
                index_bytes = idx.size() * 2;
                off = append(bin, idx.data(), index_bytes);
            } else {
                index_bytes = m.mesh.indices.size() * 4;
                off = append(bin, m.mesh.indices.data(), index_bytes);
            }
            accessors.push_back({{"bufferView", add_view(off, index_bytes, target_element_array_buffer)},
                                 {"componentType", n <= 65535 ? ct_ushort : ct_uint},
                                 {"count", m.mesh.indices.size()},
                                 {"type", "SCALAR"}});
            prim["indices"] = accessors.size() - 1;
            report.geometry_bytes += index_bytes + n * 4 * (3 + (p.normals.empty() ? 0 : 3) +
                                                            (m.mesh.uvs.empty() ? 0 : 2) +
                                                            (p.tangents.empty() ? 0 : 4) + (p.colors.empty() ? 0 : 4));
        }
        prim["attributes"] = std::move(attributes);
        prim["mode"] = 4;
        if (m.material >= 0) prim["material"] = m.material;
        json target_names = json::array();
        if (!m.targets.empty()) {
            json targets = json::array();
            for (const morph_target& tg : m.targets) {
                json target = {{"POSITION", sparse_deltas(tg.positions, true)}};
                if (!tg.normals.empty()) target["NORMAL"] = sparse_deltas(tg.normals, false);
                targets.push_back(std::move(target));
                target_names.push_back(tg.name);
            }
            prim["targets"] = std::move(targets);
        }
        json mesh = {{"primitives", json::array({std::move(prim)})}};
        if (!m.name.empty()) mesh["name"] = m.name;
        if (!m.targets.empty()) {
            mesh["weights"] = json(std::vector<double>(m.targets.size(), 0.0));
            mesh["extras"] = {{"targetNames", std::move(target_names)}};
        }
        meshes.push_back(std::move(mesh));
        report.vertices += points;
        report.triangles += faces;
        report.mesh_vertices.push_back(points);
        report.mesh_triangles.push_back(faces);

        json node = {{"mesh", mi}};
        if (!m.name.empty()) node["name"] = m.name;
        json node_extras;
        PELT_TRY(parse_extras(node_extras, m.extras_json, "scene mesh"));
        node_extras.erase(hidden_key);
        if (m.hidden) node_extras[hidden_key] = true;
        if (!node_extras.empty()) node["extras"] = std::move(node_extras);
        nodes.push_back(std::move(node));
        (m.hidden ? hidden : visible).push_back(mi);
    }

    if (!s.textures.empty()) {
        json images = json::array(), textures = json::array();
        bytes png;
        for (std::size_t i = 0; i < s.textures.size(); ++i) {
            PELT_TRY(encode_png(png, s.textures[i], i));
            const std::size_t off = append(bin, png.data(), png.size());
            report.texture_bytes += png.size();
            images.push_back({{"bufferView", add_view(off, png.size(), 0)}, {"mimeType", "image/png"}});
            textures.push_back({{"source", i}, {"sampler", 0}});
        }
        root["images"] = std::move(images);
        root["textures"] = std::move(textures);
        root["samplers"] = json::array({{{"magFilter", 9729}, {"minFilter", 9987}, {"wrapS", 10497}, {"wrapT", 10497}}});
    }
    if (!s.materials.empty()) {
        json materials = json::array();
        for (const material& m : s.materials) {
            json pbr = {{"baseColorFactor",
                         {short_float(m.base_color.r), short_float(m.base_color.g), short_float(m.base_color.b),
                          short_float(m.base_color.a)}},
                        {"metallicFactor", short_float(m.metallic)},
                        {"roughnessFactor", short_float(m.roughness)}};
            if (m.base_color_texture >= 0) pbr["baseColorTexture"] = {{"index", m.base_color_texture}};
            json mat = {{"pbrMetallicRoughness", std::move(pbr)}};
            if (!m.name.empty()) mat["name"] = m.name;
            if (m.normal_texture >= 0) mat["normalTexture"] = {{"index", m.normal_texture}};
            if (m.alpha_mode == material::alpha::mask) {
                mat["alphaMode"] = "MASK";
                mat["alphaCutoff"] = short_float(m.alpha_cutoff);
            } else if (m.alpha_mode == material::alpha::blend) {
                mat["alphaMode"] = "BLEND";
            }
            if (m.double_sided) mat["doubleSided"] = true;
            materials.push_back(std::move(mat));
        }
        root["materials"] = std::move(materials);
    }

    if (!s.animations.empty()) {
        // Key times and weights as plain float accessors (times with the
        // min/max glTF requires); channels with equal key frames share a sampler.
        auto scalars = [&](const pelt::vector<float>& v, bool with_bounds) {
            const std::size_t off = append(bin, v.data(), v.size() * sizeof(float));
            report.morph_bytes += v.size() * sizeof(float);
            json a = {{"bufferView", add_view(off, v.size() * sizeof(float), 0)},
                      {"componentType", ct_float},
                      {"count", v.size()},
                      {"type", "SCALAR"}};
            if (with_bounds) {
                a["min"] = {double(v.front())};
                a["max"] = {double(v.back())};
            }
            accessors.push_back(std::move(a));
            return accessors.size() - 1;
        };
        json animations = json::array();
        for (const morph_animation& an : s.animations) {
            json samplers = json::array(), channels = json::array();
            for (std::size_t c = 0; c < an.channels.size(); ++c) {
                const morph_channel& ch = an.channels[c];
                std::size_t sampler = samplers.size();
                for (std::size_t d = 0; d < c; ++d)
                    if (an.channels[d].times == ch.times && an.channels[d].weights == ch.weights) {
                        sampler = channels[d]["sampler"].get<std::size_t>();
                        break;
                    }
                if (sampler == samplers.size())
                    samplers.push_back(
                        {{"input", scalars(ch.times, true)}, {"output", scalars(ch.weights, false)}, {"interpolation", "LINEAR"}});
                channels.push_back({{"sampler", sampler}, {"target", {{"node", ch.mesh}, {"path", "weights"}}}});
            }
            json a = {{"samplers", std::move(samplers)}, {"channels", std::move(channels)}};
            if (!an.name.empty()) a["name"] = an.name;
            animations.push_back(std::move(a));
        }
        root["animations"] = std::move(animations);
    }

    align4(bin);
    json buffer = {{"byteLength", bin.size()}};
    if (bin_uri) buffer["uri"] = bin_uri;
    root["buffers"] = json::array({std::move(buffer)});
    root["bufferViews"] = std::move(views);
    root["accessors"] = std::move(accessors);
    root["meshes"] = std::move(meshes);
    root["nodes"] = std::move(nodes);
    json scenes = json::array();
    json main_scene = {{"name", "pelt"}, {"extras", std::move(scene_extras)}};
    if (!visible.empty()) main_scene["nodes"] = std::move(visible);
    scenes.push_back(std::move(main_scene));
    if (!hidden.empty()) scenes.push_back({{"name", hidden_scene_name}, {"nodes", std::move(hidden)}});
    root["scenes"] = std::move(scenes);
    root["scene"] = 0;
    if (o.draco) {
        root["extensionsUsed"] = json::array({draco_ext});
        root["extensionsRequired"] = json::array({draco_ext});
    }
    // Every string was checked for UTF-8 above, so dump() cannot fail.
    out.json_text = root.dump();
    return status::success();
}

inline void glb_header(std::uint8_t* out, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    std::memcpy(out, &a, 4);
    std::memcpy(out + 4, &b, 4);
    std::memcpy(out + 8, &c, 4);
}

/// GLB pieces: 12-byte header, JSON chunk header, JSON (space padded), BIN
/// chunk header, BIN.
struct glb_layout {
    std::uint8_t header[12], json_header[8], bin_header[8];
    std::string json_text;
    std::size_t total = 0;
};

inline status make_glb(glb_layout& g, encoded_file& f) {
    g.json_text = std::move(f.json_text);
    while (g.json_text.size() % 4) g.json_text.push_back(' ');
    const std::uint64_t total = 12 + 8 + g.json_text.size() + (f.bin.empty() ? 0 : 8 + f.bin.size());
    if (total > 0xFFFFFFFFull)
        return status::error(errc::invalid_argument, "the GLB would be %llu bytes, more than GLB's 4 GiB limit",
                             static_cast<unsigned long long>(total));
    g.total = static_cast<std::size_t>(total);
    glb_header(g.header, 0x46546C67u, 2u, static_cast<std::uint32_t>(total));
    const std::uint32_t jl = static_cast<std::uint32_t>(g.json_text.size()), jt = 0x4E4F534Au;
    std::memcpy(g.json_header, &jl, 4);
    std::memcpy(g.json_header + 4, &jt, 4);
    const std::uint32_t bl = static_cast<std::uint32_t>(f.bin.size()), bt = 0x004E4942u;
    std::memcpy(g.bin_header, &bl, 4);
    std::memcpy(g.bin_header + 4, &bt, 4);
    return status::success();
}

// ---- reader ----------------------------------------------------------------

struct reader {
    const read_options& opt;
    const context& ctx;
    std::string base_dir;  // with a trailing slash, or empty
    bool from_memory = false;
    json doc;
    const std::uint8_t* glb_bin = nullptr;
    std::size_t glb_bin_size = 0;
    std::vector<bytes> buffers;
    std::size_t total_vertices = 0, total_triangles = 0, total_morph_deltas = 0;

    reader(const read_options& o, const context& c) : opt(o), ctx(c) {}
};

inline const char* json_type(const json& j) { return j.type_name(); }

/// Optional unsigned integer member; `required` turns absence into an error.
inline status get_uint(std::uint64_t& out, const json& obj, const char* key, const char* where, std::size_t index,
                       bool required, std::uint64_t fallback = 0) {
    out = fallback;
    const auto it = obj.find(key);
    if (it == obj.end()) {
        if (required)
            return status::error(errc::parse_error, "%s[%zu] has no \"%s\" (required)", where, index, key);
        return status::success();
    }
    if (!it->is_number_unsigned())
        return status::error(errc::parse_error, "%s[%zu].%s must be a non-negative integer, got %s", where, index, key,
                             json_type(*it));
    out = it->get<std::uint64_t>();
    return status::success();
}

inline status get_index(std::size_t& out, const json& obj, const char* key, const char* where, std::size_t index,
                        std::size_t count, const char* target) {
    std::uint64_t v = 0;
    PELT_TRY(get_uint(v, obj, key, where, index, true));
    if (v >= count)
        return status::error(errc::parse_error, "%s[%zu].%s is %llu, but the file has %zu %s", where, index, key,
                             static_cast<unsigned long long>(v), count, target);
    out = static_cast<std::size_t>(v);
    return status::success();
}

inline status get_number(double& out, const json& obj, const char* key, const char* where, std::size_t index,
                         double fallback) {
    out = fallback;
    const auto it = obj.find(key);
    if (it == obj.end()) return status::success();
    if (!it->is_number())
        return status::error(errc::parse_error, "%s[%zu].%s must be a number, got %s", where, index, key, json_type(*it));
    out = it->get<double>();
    if (!std::isfinite(out))
        return status::error(errc::parse_error, "%s[%zu].%s is not finite", where, index, key);
    return status::success();
}

inline status get_string(std::string& out, const json& obj, const char* key, const char* where, std::size_t index) {
    out.clear();
    const auto it = obj.find(key);
    if (it == obj.end()) return status::success();
    if (!it->is_string())
        return status::error(errc::parse_error, "%s[%zu].%s must be a string, got %s", where, index, key, json_type(*it));
    out = it->get_ref<const std::string&>();
    return status::success();
}

/// The array member `key` of the root (empty when absent); objects only.
inline status get_array(const json*& out, const json& obj, const char* key) {
    static const json empty = json::array();
    out = &empty;
    const auto it = obj.find(key);
    if (it == obj.end()) return status::success();
    if (!it->is_array())
        return status::error(errc::parse_error, "\"%s\" must be an array, got %s", key, json_type(*it));
    for (std::size_t i = 0; i < it->size(); ++i)
        if (!(*it)[i].is_object())
            return status::error(errc::parse_error, "%s[%zu] must be an object, got %s", key, i, json_type((*it)[i]));
    out = &*it;
    return status::success();
}

inline int base64_value(char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+' || c == '-') return 62;
    if (c == '/' || c == '_') return 63;
    return -1;
}

inline status decode_data_uri(bytes& out, const std::string& uri, std::size_t max_bytes) {
    const std::size_t comma = uri.find(',');
    if (comma == std::string::npos || uri.compare(0, 5, "data:") != 0)
        return status::error(errc::parse_error, "malformed data URI (no comma)");
    const std::string header = uri.substr(5, comma - 5);
    if (header.size() < 7 || header.compare(header.size() - 7, 7, ";base64") != 0)
        return status::error(errc::unsupported, "data URI is not base64 (\"%.40s\")", header.c_str());
    const std::size_t n = uri.size() - comma - 1;
    if (n / 4 * 3 > max_bytes) return status::error(errc::out_of_memory, "data URI exceeds the size limit");
    out.clear();
    out.reserve(n / 4 * 3 + 3);
    std::uint32_t acc = 0;
    int bits = 0;
    for (std::size_t i = comma + 1; i < uri.size(); ++i) {
        const char c = uri[i];
        if (c == '=') break;
        const int v = base64_value(c);
        if (v < 0) return status::error(errc::parse_error, "data URI has a non-base64 character at offset %zu", i);
        acc = (acc << 6) | static_cast<std::uint32_t>(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xFF));
        }
    }
    return status::success();
}

/// Relative file references only: no scheme, no absolute path, no "..".
inline status resolve_uri(std::string& path, const reader& r, const std::string& uri) {
    if (r.from_memory)
        return status::error(errc::unsupported, "external file '%.80s' referenced while reading from memory", uri.c_str());
    std::string decoded;
    for (std::size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
            std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
            decoded.push_back(static_cast<char>(std::strtol(uri.substr(i + 1, 2).c_str(), nullptr, 16)));
            i += 2;
        } else {
            decoded.push_back(uri[i]);
        }
    }
    if (decoded.empty() || decoded.find('\0') != std::string::npos || decoded[0] == '/' || decoded[0] == '\\' ||
        decoded.find(':') != std::string::npos)
        return status::error(errc::unsupported, "external reference '%.80s' must be a relative path", uri.c_str());
    std::size_t start = 0;
    while (start <= decoded.size()) {
        std::size_t end = decoded.find_first_of("/\\", start);
        if (end == std::string::npos) end = decoded.size();
        if (decoded.compare(start, end - start, "..") == 0)
            return status::error(errc::unsupported, "external reference '%.80s' leaves the file's directory", uri.c_str());
        start = end + 1;
    }
    path = r.base_dir + decoded;
    return status::success();
}

inline status load_uri(bytes& out, const reader& r, const std::string& uri) {
    if (uri.compare(0, 5, "data:") == 0) return decode_data_uri(out, uri, r.opt.max_file_bytes);
    std::string path;
    PELT_TRY(resolve_uri(path, r, uri));
    return read_file(out, path, r.opt.max_file_bytes);
}

inline status load_buffers(reader& r) {
    const json* arr = nullptr;
    PELT_TRY(get_array(arr, r.doc, "buffers"));
    std::size_t total = 0;
    for (std::size_t i = 0; i < arr->size(); ++i) {
        const json& b = (*arr)[i];
        std::uint64_t length = 0;
        PELT_TRY(get_uint(length, b, "byteLength", "buffers", i, true));
        if (length < 1) return status::error(errc::parse_error, "buffers[%zu].byteLength is 0 (must be at least 1)", i);
        if (length > r.opt.max_file_bytes)
            return status::error(errc::out_of_memory, "buffers[%zu].byteLength %llu exceeds the size limit", i,
                                 static_cast<unsigned long long>(length));
        std::string uri;
        PELT_TRY(get_string(uri, b, "uri", "buffers", i));
        bytes data;
        if (uri.empty()) {
            if (i != 0 || !r.glb_bin)
                return status::error(errc::parse_error, "buffers[%zu] has no uri and is not the GLB BIN chunk", i);
            if (length > r.glb_bin_size)
                return status::error(errc::parse_error, "buffers[0].byteLength is %llu but the GLB BIN chunk holds %zu bytes",
                                     static_cast<unsigned long long>(length), r.glb_bin_size);
            data.assign(r.glb_bin, r.glb_bin + length);
        } else {
            status s = load_uri(data, r, uri);
            if (!s.ok()) return s.prepend(("buffers[" + std::to_string(i) + "]: ").c_str());
            if (data.size() < length)
                return status::error(errc::parse_error, "buffers[%zu] declares %llu bytes but holds %zu", i,
                                     static_cast<unsigned long long>(length), data.size());
            data.resize(static_cast<std::size_t>(length));
        }
        total += data.size();
        if (total > r.opt.max_file_bytes)
            return status::error(errc::out_of_memory, "buffers exceed the size limit of %zu bytes", r.opt.max_file_bytes);
        r.buffers.push_back(std::move(data));
    }
    return status::success();
}

/// A bounds-checked byte range: bufferViews[view] as (pointer, size, stride).
struct view_range {
    const std::uint8_t* data = nullptr;
    std::size_t size = 0, stride = 0;
};

inline status get_view(view_range& out, const reader& r, std::size_t view) {
    const json* views = nullptr;
    PELT_TRY(get_array(views, r.doc, "bufferViews"));
    if (view >= views->size())
        return status::error(errc::parse_error, "bufferView %zu does not exist (the file has %zu)", view, views->size());
    const json& v = (*views)[view];
    std::size_t buffer = 0;
    PELT_TRY(get_index(buffer, v, "buffer", "bufferViews", view, r.buffers.size(), "buffers"));
    std::uint64_t offset = 0, length = 0, stride = 0;
    PELT_TRY(get_uint(offset, v, "byteOffset", "bufferViews", view, false));
    PELT_TRY(get_uint(length, v, "byteLength", "bufferViews", view, true));
    PELT_TRY(get_uint(stride, v, "byteStride", "bufferViews", view, false));
    const std::size_t size = r.buffers[buffer].size();
    if (length < 1 || offset > size || length > size - offset)
        return status::error(errc::parse_error, "bufferViews[%zu] (offset %llu, length %llu) lies outside buffer %zu (%zu bytes)",
                             view, static_cast<unsigned long long>(offset), static_cast<unsigned long long>(length), buffer,
                             size);
    if (stride != 0 && (stride < 4 || stride > 252 || stride % 4 != 0))
        return status::error(errc::parse_error, "bufferViews[%zu].byteStride %llu is not a multiple of 4 in [4, 252]", view,
                             static_cast<unsigned long long>(stride));
    out.data = r.buffers[buffer].data() + offset;
    out.size = static_cast<std::size_t>(length);
    out.stride = static_cast<std::size_t>(stride);
    return status::success();
}

inline int type_components(const std::string& t) {
    if (t == "SCALAR") return 1;
    if (t == "VEC2") return 2;
    if (t == "VEC3") return 3;
    if (t == "VEC4") return 4;
    if (t == "MAT2") return 4;
    if (t == "MAT3") return 9;
    if (t == "MAT4") return 16;
    return 0;
}
inline int component_size(std::uint64_t ct) {
    switch (ct) {
        case ct_byte: case ct_ubyte: return 1;
        case ct_short: case ct_ushort: return 2;
        case ct_uint: case ct_float: return 4;
        default: return 0;
    }
}

struct accessor_info {
    std::uint64_t count = 0;
    int comps = 0, component_type = 0;
    bool normalized = false;
    std::uint64_t view = 0;
    bool has_view = false;
    std::uint64_t offset = 0;
};

inline status get_accessor(accessor_info& a, const reader& r, std::size_t index, bool allow_sparse = false) {
    const json* arr = nullptr;
    PELT_TRY(get_array(arr, r.doc, "accessors"));
    if (index >= arr->size())
        return status::error(errc::parse_error, "accessor %zu does not exist (the file has %zu)", index, arr->size());
    const json& j = (*arr)[index];
    std::uint64_t ct = 0;
    PELT_TRY(get_uint(ct, j, "componentType", "accessors", index, true));
    PELT_TRY(get_uint(a.count, j, "count", "accessors", index, true));
    std::string type;
    PELT_TRY(get_string(type, j, "type", "accessors", index));
    a.comps = type_components(type);
    if (!component_size(ct) || !a.comps)
        return status::error(errc::parse_error, "accessors[%zu] has componentType %llu and type \"%.16s\": not a valid pair",
                             index, static_cast<unsigned long long>(ct), type.c_str());
    a.component_type = static_cast<int>(ct);
    const auto norm = j.find("normalized");
    if (norm != j.end()) {
        if (!norm->is_boolean()) return status::error(errc::parse_error, "accessors[%zu].normalized must be a boolean", index);
        a.normalized = norm->get<bool>();
    }
    if (!allow_sparse && j.find("sparse") != j.end())
        return status::error(errc::unsupported, "accessors[%zu] is sparse; pelt reads sparse accessors in morph targets only",
                             index);
    a.has_view = j.find("bufferView") != j.end();
    if (a.has_view) PELT_TRY(get_uint(a.view, j, "bufferView", "accessors", index, true));
    PELT_TRY(get_uint(a.offset, j, "byteOffset", "accessors", index, false));
    if (a.count < 1) return status::error(errc::parse_error, "accessors[%zu].count is 0", index);
    if (a.count > r.opt.max_vertices * 3 + 3)
        return status::error(errc::out_of_memory, "accessors[%zu].count %llu exceeds the limits", index,
                             static_cast<unsigned long long>(a.count));
    return status::success();
}

inline float component_value(const std::uint8_t* p, int ct, bool normalized) {
    switch (ct) {
        case ct_float: { float f; std::memcpy(&f, p, 4); return f; }
        case ct_ubyte: return normalized ? p[0] / 255.0f : float(p[0]);
        case ct_byte: { std::int8_t v; std::memcpy(&v, p, 1); return normalized ? std::max(v / 127.0f, -1.0f) : float(v); }
        case ct_ushort: { std::uint16_t v; std::memcpy(&v, p, 2); return normalized ? v / 65535.0f : float(v); }
        case ct_short: { std::int16_t v; std::memcpy(&v, p, 2); return normalized ? std::max(v / 32767.0f, -1.0f) : float(v); }
        case ct_uint: { std::uint32_t v; std::memcpy(&v, p, 4); return normalized ? float(v / 4294967295.0) : float(v); }
        default: return 0.0f;
    }
}

/// Read accessor `index` as `comps` floats per element; the file may store
/// min_comps..comps components (missing ones become `pad`, e.g. RGB colors
/// get alpha 1). Every offset is checked before anything is allocated.
inline status read_floats(std::vector<float>& out, const reader& r, std::size_t index, int comps, int min_comps,
                          const char* semantic, std::uint64_t expected_count, float pad = 1.0f) {
    accessor_info a;
    PELT_TRY(get_accessor(a, r, index));
    if (a.comps < min_comps || a.comps > comps)
        return status::error(errc::parse_error, "%s accessor %zu has %d components per element, %d..%d expected", semantic,
                             index, a.comps, min_comps, comps);
    if (expected_count && a.count != expected_count)
        return status::error(errc::parse_error, "%s accessor %zu has %llu elements, POSITION has %llu", semantic, index,
                             static_cast<unsigned long long>(a.count), static_cast<unsigned long long>(expected_count));
    if (a.component_type != ct_float && !a.normalized && std::strcmp(semantic, "POSITION") != 0)
        return status::error(errc::parse_error, "%s accessor %zu is an integer type but not normalized", semantic, index);
    if (a.component_type == ct_uint)
        return status::error(errc::parse_error, "%s accessor %zu uses 32-bit integers, which glTF forbids for attributes",
                             semantic, index);
    const std::size_t n = static_cast<std::size_t>(a.count);
    // An accessor without a bufferView is all zeros (or sparse): a tiny file
    // could ask for gigabytes that way, and no real mesh needs it.
    if (!a.has_view)
        return status::error(errc::unsupported, "%s accessor %zu has no bufferView (zero-filled accessors are not supported)",
                             semantic, index);
    view_range v;
    PELT_TRY(get_view(v, r, static_cast<std::size_t>(a.view)));
    const int cs = component_size(static_cast<std::uint64_t>(a.component_type));
    const std::size_t elem = std::size_t(cs) * a.comps;
    const std::size_t stride = v.stride ? v.stride : elem;
    if (stride < elem)
        return status::error(errc::parse_error, "%s accessor %zu: byteStride %zu is smaller than an element (%zu bytes)",
                             semantic, index, stride, elem);
    if (a.offset % cs != 0)
        return status::error(errc::parse_error, "%s accessor %zu: byteOffset %llu is not a multiple of the component size",
                             semantic, index, static_cast<unsigned long long>(a.offset));
    const std::uint64_t need = a.offset + std::uint64_t(stride) * (a.count - 1) + elem;
    if (a.offset > v.size || need > v.size)
        return status::error(errc::parse_error,
                             "%s accessor %zu needs %llu bytes of bufferView %llu, which holds %zu", semantic, index,
                             static_cast<unsigned long long>(need), static_cast<unsigned long long>(a.view), v.size);
    out.assign(n * comps, pad);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint8_t* p = v.data + a.offset + i * stride;
        for (int k = 0; k < a.comps; ++k) {
            const float f = component_value(p + k * cs, a.component_type, a.normalized);
            if (!std::isfinite(f))
                return status::error(errc::invalid_mesh, "%s accessor %zu element %zu is not finite (NaN or Inf)", semantic,
                                     index, i);
            out[i * comps + k] = f;
        }
    }
    return status::success();
}

inline status read_indices(std::vector<std::uint32_t>& out, const reader& r, std::size_t index, std::size_t vertices) {
    accessor_info a;
    PELT_TRY(get_accessor(a, r, index));
    if (a.comps != 1 || (a.component_type != ct_ubyte && a.component_type != ct_ushort && a.component_type != ct_uint))
        return status::error(errc::parse_error, "index accessor %zu must be SCALAR of unsigned byte/short/int", index);
    if (!a.has_view) return status::error(errc::parse_error, "index accessor %zu has no bufferView", index);
    view_range v;
    PELT_TRY(get_view(v, r, static_cast<std::size_t>(a.view)));
    const int cs = component_size(static_cast<std::uint64_t>(a.component_type));
    const std::uint64_t need = a.offset + std::uint64_t(cs) * a.count;
    if (v.stride != 0 && v.stride != std::size_t(cs))
        return status::error(errc::parse_error, "index accessor %zu: its bufferView has a byteStride", index);
    if (a.offset % cs != 0 || a.offset > v.size || need > v.size)
        return status::error(errc::parse_error, "index accessor %zu needs %llu bytes of a bufferView holding %zu", index,
                             static_cast<unsigned long long>(need), v.size);
    out.resize(static_cast<std::size_t>(a.count));
    for (std::size_t i = 0; i < out.size(); ++i) {
        const std::uint8_t* p = v.data + a.offset + i * cs;
        std::uint32_t x = 0;
        if (cs == 1) x = p[0];
        else if (cs == 2) { std::uint16_t s; std::memcpy(&s, p, 2); x = s; }
        else std::memcpy(&x, p, 4);
        if (x >= vertices)
            return status::error(errc::invalid_mesh, "index accessor %zu: index %zu is %u, the primitive has %zu vertices",
                                 index, i, x, vertices);
        out[i] = x;
    }
    return status::success();
}

/// One decoded primitive before it becomes a scene_mesh.
struct primitive_data {
    std::vector<float> positions, normals, uvs, tangents, colors;
    std::vector<std::uint32_t> indices;
    int material = -1;
    std::vector<std::vector<float>> target_positions, target_normals;  // 3 floats per vertex each
};

/// One morph target attribute: `n` VEC3 float deltas, dense, zero (no
/// bufferView) or sparse (indices strictly increasing, below n).
inline status read_target_deltas(std::vector<float>& out, const reader& r, const json& target, const char* semantic,
                                 std::size_t n, std::size_t target_index, std::size_t mesh_index) {
    const auto it = target.find(semantic);
    if (it == target.end()) return status::success();
    if (!it->is_number_unsigned())
        return status::error(errc::parse_error, "meshes[%zu] morph target %zu: %s is not an accessor index", mesh_index,
                             target_index, semantic);
    const std::size_t index = static_cast<std::size_t>(it->get<std::uint64_t>());
    accessor_info a;
    PELT_TRY(get_accessor(a, r, index, true));
    if (a.count != n)
        return status::error(errc::invalid_mesh, "meshes[%zu] morph target %zu: %s has %llu deltas, the primitive has %zu vertices",
                             mesh_index, target_index, semantic, static_cast<unsigned long long>(a.count), n);
    if (a.comps != 3 || a.component_type != ct_float)
        return status::error(errc::unsupported, "meshes[%zu] morph target %zu: %s deltas must be float VEC3", mesh_index,
                             target_index, semantic);
    const json& acc = r.doc["accessors"][index];
    const auto sp = acc.find("sparse");
    if (a.has_view && sp != acc.end())
        return status::error(errc::unsupported, "meshes[%zu] morph target %zu: %s is sparse over a bufferView (not supported)",
                             mesh_index, target_index, semantic);
    if (a.has_view) {
        PELT_TRY(read_floats(out, r, index, 3, 3, semantic, n));
    } else {
        out.assign(3 * n, 0.0f);
    }
    if (sp != acc.end()) {
        if (!sp->is_object()) return status::error(errc::parse_error, "accessors[%zu].sparse is not an object", index);
        std::uint64_t count = 0, iview = 0, ioff = 0, ict = 0, vview = 0, voff = 0;
        PELT_TRY(get_uint(count, *sp, "count", "accessors", index, true));
        const auto ij = sp->find("indices"), vj = sp->find("values");
        if (ij == sp->end() || !ij->is_object() || vj == sp->end() || !vj->is_object())
            return status::error(errc::parse_error, "accessors[%zu].sparse needs indices and values objects", index);
        PELT_TRY(get_uint(iview, *ij, "bufferView", "accessors", index, true));
        PELT_TRY(get_uint(ioff, *ij, "byteOffset", "accessors", index, false));
        PELT_TRY(get_uint(ict, *ij, "componentType", "accessors", index, true));
        PELT_TRY(get_uint(vview, *vj, "bufferView", "accessors", index, true));
        PELT_TRY(get_uint(voff, *vj, "byteOffset", "accessors", index, false));
        if (count < 1 || count > n)
            return status::error(errc::invalid_mesh, "meshes[%zu] morph target %zu: %s has %llu sparse values for %zu vertices",
                                 mesh_index, target_index, semantic, static_cast<unsigned long long>(count), n);
        const int cs = ict == ct_ubyte ? 1 : ict == ct_ushort ? 2 : ict == ct_uint ? 4 : 0;
        if (!cs) return status::error(errc::parse_error, "accessors[%zu].sparse.indices has componentType %llu", index,
                                      static_cast<unsigned long long>(ict));
        view_range iv, vv;
        PELT_TRY(get_view(iv, r, static_cast<std::size_t>(iview)));
        PELT_TRY(get_view(vv, r, static_cast<std::size_t>(vview)));
        if (ioff > iv.size || count * std::uint64_t(cs) > iv.size - ioff || voff > vv.size ||
            count * 12u > vv.size - voff || ioff % std::uint64_t(cs) || voff % 4)
            return status::error(errc::parse_error, "accessors[%zu].sparse: %llu values do not fit their bufferViews", index,
                                 static_cast<unsigned long long>(count));
        std::uint64_t previous = 0;
        for (std::size_t k = 0; k < count; ++k) {
            const std::uint8_t* ip = iv.data + ioff + k * std::size_t(cs);
            std::uint32_t x = 0;
            if (cs == 1) x = ip[0];
            else if (cs == 2) { std::uint16_t v16; std::memcpy(&v16, ip, 2); x = v16; }
            else std::memcpy(&x, ip, 4);
            if (x >= n || (k > 0 && x <= previous))
                return status::error(errc::invalid_mesh,
                                     "meshes[%zu] morph target %zu: %s sparse index %zu is %u (indices must increase and stay "
                                     "below %zu)",
                                     mesh_index, target_index, semantic, k, x, n);
            previous = x;
            float d[3];
            std::memcpy(d, vv.data + voff + 12 * k, 12);
            for (int q = 0; q < 3; ++q) out[3 * std::size_t(x) + q] = d[q];
        }
    }
    for (std::size_t i = 0; i < out.size(); ++i)
        if (!std::isfinite(out[i]))
            return status::error(errc::invalid_mesh, "meshes[%zu] morph target %zu: %s delta of vertex %zu is not finite",
                                 mesh_index, target_index, semantic, i / 3);
    return status::success();
}

/// The primitive's morph targets (POSITION and NORMAL deltas; TANGENT deltas are ignored).
inline status read_targets(primitive_data& p, const reader& r, const json& prim, std::size_t mesh_index) {
    const auto it = prim.find("targets");
    if (it == prim.end()) return status::success();
    if (!it->is_array() || it->empty())
        return status::error(errc::parse_error, "meshes[%zu]: primitive targets must be a non-empty array", mesh_index);
    const std::size_t n = p.positions.size() / 3;
    if (it->size() > 4096 || it->size() * n > r.opt.max_morph_deltas - std::min(r.opt.max_morph_deltas, r.total_morph_deltas))
        return status::error(errc::out_of_memory, "meshes[%zu]: %zu morph targets of %zu vertices exceed read_options::max_morph_deltas",
                             mesh_index, it->size(), n);
    p.target_positions.resize(it->size());
    p.target_normals.resize(it->size());
    for (std::size_t k = 0; k < it->size(); ++k) {
        const json& t = (*it)[k];
        if (!t.is_object())
            return status::error(errc::parse_error, "meshes[%zu]: morph target %zu is not an object", mesh_index, k);
        PELT_TRY(read_target_deltas(p.target_positions[k], r, t, "POSITION", n, k, mesh_index));
        PELT_TRY(read_target_deltas(p.target_normals[k], r, t, "NORMAL", n, k, mesh_index));
        if (p.target_positions[k].empty()) p.target_positions[k].assign(3 * n, 0.0f);
        if (!p.target_normals[k].empty() && p.normals.empty())
            return status::error(errc::invalid_mesh, "meshes[%zu]: morph target %zu has NORMAL deltas but the primitive has no normals",
                                 mesh_index, k);
    }
    return status::success();
}

inline status decode_draco_primitive(primitive_data& p, const reader& r, const json& ext, const json& attributes,
                                     std::size_t mesh_index) {
    if (!ext.is_object()) return status::error(errc::parse_error, "meshes[%zu]: the Draco extension is not an object", mesh_index);
    std::uint64_t view_index = 0;
    PELT_TRY(get_uint(view_index, ext, "bufferView", "meshes", mesh_index, true));
    const auto attr_it = ext.find("attributes");
    if (attr_it == ext.end() || !attr_it->is_object())
        return status::error(errc::parse_error, "meshes[%zu]: the Draco extension has no attributes object", mesh_index);
    view_range v;
    PELT_TRY(get_view(v, r, static_cast<std::size_t>(view_index)));
    draco::DecoderBuffer in;
    in.Init(reinterpret_cast<const char*>(v.data), v.size);
    auto type = draco::Decoder::GetEncodedGeometryType(&in);
    if (!type.ok() || type.value() != draco::TRIANGULAR_MESH)
        return status::error(errc::parse_error, "meshes[%zu]: the Draco buffer is not a triangle mesh (%s)", mesh_index,
                             type.ok() ? "point cloud" : type.status().error_msg());
    draco::Decoder dec;
    auto decoded = dec.DecodeMeshFromBuffer(&in);
    if (!decoded.ok())
        return status::error(errc::parse_error, "meshes[%zu]: Draco decoding failed: %s", mesh_index,
                             decoded.status().error_msg());
    const std::unique_ptr<draco::Mesh> dm = std::move(decoded).value();
    const std::size_t n = dm->num_points(), t = dm->num_faces();
    if (n == 0 || t == 0) return status::error(errc::parse_error, "meshes[%zu]: the Draco mesh is empty", mesh_index);
    if (n > r.opt.max_vertices || t > r.opt.max_triangles)
        return status::error(errc::out_of_memory, "meshes[%zu]: the Draco mesh has %zu points and %zu faces, over the limits",
                             mesh_index, n, t);
    const char* sem[5] = {"POSITION", "NORMAL", "TEXCOORD_0", "TANGENT", "COLOR_0"};
    std::vector<float>* dst[5] = {&p.positions, &p.normals, &p.uvs, &p.tangents, &p.colors};
    const int comps[5] = {3, 3, 2, 4, 4};
    for (int k = 0; k < 5; ++k) {
        const auto id_it = attr_it->find(sem[k]);
        if (id_it == attr_it->end()) {
            if (k == 0) return status::error(errc::parse_error, "meshes[%zu]: the Draco extension has no POSITION", mesh_index);
            continue;
        }
        if (!id_it->is_number_unsigned() || id_it->get<std::uint64_t>() > 0xFFFFFFFFull)
            return status::error(errc::parse_error, "meshes[%zu]: Draco attribute id of %s is not an unsigned integer",
                                 mesh_index, sem[k]);
        const draco::PointAttribute* pa = dm->GetAttributeByUniqueId(static_cast<std::uint32_t>(id_it->get<std::uint64_t>()));
        if (!pa)
            return status::error(errc::parse_error, "meshes[%zu]: the Draco buffer has no attribute with id %llu (%s)",
                                 mesh_index, static_cast<unsigned long long>(id_it->get<std::uint64_t>()), sem[k]);
        const int c = pa->num_components();
        if (c < 1 || c > comps[k] || (k == 0 && c != 3) || (k == 2 && c != 2) || (k == 1 && c != 3) || (k == 3 && c != 4) ||
            (k == 4 && c < 3))
            return status::error(errc::parse_error, "meshes[%zu]: Draco %s has %d components", mesh_index, sem[k], c);
        if (!pa->is_mapping_identity() && pa->indices_map_size() < n)
            return status::error(errc::parse_error, "meshes[%zu]: Draco %s maps fewer points than the mesh has", mesh_index,
                                 sem[k]);
        // A glTF accessor must describe the decoded data; check its count.
        const auto acc_it = attributes.find(sem[k]);
        if (acc_it != attributes.end() && acc_it->is_number_unsigned()) {
            accessor_info a;
            PELT_TRY(get_accessor(a, r, static_cast<std::size_t>(acc_it->get<std::uint64_t>())));
            if (a.count != n)
                return status::error(errc::parse_error, "meshes[%zu]: %s accessor count %llu differs from the %zu decoded points",
                                     mesh_index, sem[k], static_cast<unsigned long long>(a.count), n);
        }
        dst[k]->assign(n * comps[k], 1.0f);
        for (std::size_t i = 0; i < n; ++i) {
            const draco::AttributeValueIndex avi = pa->mapped_index(draco::PointIndex(static_cast<std::uint32_t>(i)));
            if (avi.value() >= pa->size())
                return status::error(errc::parse_error, "meshes[%zu]: Draco %s value index out of range", mesh_index, sem[k]);
            float val[4] = {0, 0, 0, 1};
            if (!pa->ConvertValue<float>(avi, static_cast<std::int8_t>(c), val))
                return status::error(errc::parse_error, "meshes[%zu]: Draco %s cannot be read as floats", mesh_index, sem[k]);
            for (int q = 0; q < comps[k]; ++q) {
                if (!std::isfinite(val[q]))
                    return status::error(errc::invalid_mesh, "meshes[%zu]: Draco %s value %zu is not finite", mesh_index,
                                         sem[k], i);
                (*dst[k])[i * comps[k] + q] = q < c ? val[q] : 1.0f;
            }
        }
    }
    p.indices.resize(3 * t);
    for (std::size_t f = 0; f < t; ++f) {
        const draco::Mesh::Face& face = dm->face(draco::FaceIndex(static_cast<std::uint32_t>(f)));
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t x = face[k].value();
            if (x >= n)
                return status::error(errc::parse_error, "meshes[%zu]: Draco face %zu refers to point %u of %zu", mesh_index,
                                     f, x, n);
            p.indices[3 * f + k] = x;
        }
    }
    return status::success();
}

inline status read_primitive(primitive_data& p, bool& skipped, const reader& r, const json& prim, std::size_t mesh_index) {
    skipped = false;
    if (!prim.is_object()) return status::error(errc::parse_error, "meshes[%zu]: a primitive is not an object", mesh_index);
    std::uint64_t mode = 4;
    PELT_TRY(get_uint(mode, prim, "mode", "meshes", mesh_index, false, 4));
    if (mode > 6) return status::error(errc::parse_error, "meshes[%zu]: primitive mode %llu is not 0..6", mesh_index,
                                       static_cast<unsigned long long>(mode));
    if (mode < 4) {  // points and lines carry no surface
        skipped = true;
        return status::success();
    }
    const auto attr_it = prim.find("attributes");
    if (attr_it == prim.end() || !attr_it->is_object())
        return status::error(errc::parse_error, "meshes[%zu]: a primitive has no attributes object", mesh_index);
    const json& attributes = *attr_it;
    const json* materials = nullptr;
    PELT_TRY(get_array(materials, r.doc, "materials"));
    if (prim.find("material") != prim.end()) {
        std::size_t m = 0;
        PELT_TRY(get_index(m, prim, "material", "meshes", mesh_index, materials->size(), "materials"));
        p.material = static_cast<int>(m);
    }
    const auto ext_it = prim.find("extensions");
    const json* draco_json = nullptr;
    if (ext_it != prim.end()) {
        if (!ext_it->is_object()) return status::error(errc::parse_error, "meshes[%zu]: primitive extensions is not an object", mesh_index);
        const auto d = ext_it->find(draco_ext);
        if (d != ext_it->end()) draco_json = &*d;
    }
    if (draco_json) {
        if (mode != 4)
            return status::error(errc::parse_error, "meshes[%zu]: Draco primitives must be triangles (mode 4)", mesh_index);
        PELT_TRY(decode_draco_primitive(p, r, *draco_json, attributes, mesh_index));
        return read_targets(p, r, prim, mesh_index);
    }
    const auto pos_it = attributes.find("POSITION");
    if (pos_it == attributes.end() || !pos_it->is_number_unsigned())
        return status::error(errc::parse_error, "meshes[%zu]: a primitive has no POSITION accessor", mesh_index);
    PELT_TRY(read_floats(p.positions, r, static_cast<std::size_t>(pos_it->get<std::uint64_t>()), 3, 3, "POSITION", 0));
    const std::size_t n = p.positions.size() / 3;
    if (n > r.opt.max_vertices)
        return status::error(errc::out_of_memory, "meshes[%zu] has %zu vertices, over the limit", mesh_index, n);
    const char* sem[4] = {"NORMAL", "TEXCOORD_0", "TANGENT", "COLOR_0"};
    std::vector<float>* dst[4] = {&p.normals, &p.uvs, &p.tangents, &p.colors};
    const int comps[4] = {3, 2, 4, 4}, min_comps[4] = {3, 2, 4, 3};
    for (int k = 0; k < 4; ++k) {
        const auto it = attributes.find(sem[k]);
        if (it == attributes.end()) continue;
        if (!it->is_number_unsigned())
            return status::error(errc::parse_error, "meshes[%zu]: attribute %s is not an accessor index", mesh_index, sem[k]);
        PELT_TRY(read_floats(*dst[k], r, static_cast<std::size_t>(it->get<std::uint64_t>()), comps[k], min_comps[k], sem[k],
                             n));
    }
    std::vector<std::uint32_t> idx;
    if (prim.find("indices") != prim.end()) {
        std::uint64_t ia = 0;
        PELT_TRY(get_uint(ia, prim, "indices", "meshes", mesh_index, true));
        PELT_TRY(read_indices(idx, r, static_cast<std::size_t>(ia), n));
    } else {
        idx.resize(n);
        for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<std::uint32_t>(i);
    }
    if (mode == 4) {
        if (idx.size() % 3 != 0)
            return status::error(errc::invalid_mesh, "meshes[%zu]: %zu triangle indices, not a multiple of 3", mesh_index,
                                 idx.size());
        p.indices = std::move(idx);
    } else {  // strips (5) and fans (6) as triangle lists
        for (std::size_t i = 2; i < idx.size(); ++i) {
            std::uint32_t a = mode == 5 ? idx[i - 2] : idx[0], b = idx[i - 1], c = idx[i];
            if (mode == 5 && (i % 2) == 1) std::swap(a, b);
            p.indices.insert(p.indices.end(), {a, b, c});
        }
    }
    if (p.indices.empty()) skipped = true;
    return read_targets(p, r, prim, mesh_index);
}

inline status node_matrix(glm::mat4& out, const json& node, std::size_t index) {
    out = glm::mat4(1.0f);
    const auto m = node.find("matrix");
    if (m != node.end()) {
        if (!m->is_array() || m->size() != 16)
            return status::error(errc::parse_error, "nodes[%zu].matrix must hold 16 numbers", index);
        for (std::size_t i = 0; i < 16; ++i) {
            if (!(*m)[i].is_number()) return status::error(errc::parse_error, "nodes[%zu].matrix holds a non-number", index);
            const double d = (*m)[i].get<double>();
            if (!std::isfinite(d)) return status::error(errc::parse_error, "nodes[%zu].matrix is not finite", index);
            out[static_cast<int>(i / 4)][static_cast<int>(i % 4)] = static_cast<float>(d);
        }
        return status::success();
    }
    auto vec = [&](const char* key, int n, float* dst) -> status {
        const auto it = node.find(key);
        if (it == node.end()) return status::success();
        if (!it->is_array() || it->size() != std::size_t(n))
            return status::error(errc::parse_error, "nodes[%zu].%s must hold %d numbers", index, key, n);
        for (int i = 0; i < n; ++i) {
            const json& e = (*it)[static_cast<std::size_t>(i)];
            if (!e.is_number() || !std::isfinite(e.get<double>()))
                return status::error(errc::parse_error, "nodes[%zu].%s holds a non-finite or non-number value", index, key);
            dst[i] = static_cast<float>(e.get<double>());
        }
        return status::success();
    };
    float t[3] = {0, 0, 0}, r[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
    PELT_TRY(vec("translation", 3, t));
    PELT_TRY(vec("rotation", 4, r));
    PELT_TRY(vec("scale", 3, s));
    glm::quat q(r[3], r[0], r[1], r[2]);
    const float len = glm::length(q);
    q = len > 0.0f ? q / len : glm::quat(1, 0, 0, 0);
    out = glm::translate(glm::mat4(1.0f), glm::vec3(t[0], t[1], t[2])) * glm::mat4_cast(q) *
          glm::scale(glm::mat4(1.0f), glm::vec3(s[0], s[1], s[2]));
    return status::success();
}

inline status decode_image(image_rgba8& img, const reader& r, const json& image, std::size_t index) {
    bytes storage;
    const std::uint8_t* data = nullptr;
    std::size_t size = 0;
    std::string uri;
    PELT_TRY(get_string(uri, image, "uri", "images", index));
    if (image.find("bufferView") != image.end()) {
        std::uint64_t v = 0;
        PELT_TRY(get_uint(v, image, "bufferView", "images", index, true));
        view_range range;
        PELT_TRY(get_view(range, r, static_cast<std::size_t>(v)));
        data = range.data;
        size = range.size;
    } else if (!uri.empty()) {
        status s = load_uri(storage, r, uri);
        if (!s.ok()) return s.prepend(("images[" + std::to_string(index) + "]: ").c_str());
        data = storage.data();
        size = storage.size();
    } else {
        return status::error(errc::parse_error, "images[%zu] has neither a uri nor a bufferView", index);
    }
    if (size == 0 || size > 0x7FFFFFFF) return status::error(errc::parse_error, "images[%zu] is empty or too large", index);
    int w = 0, h = 0, c = 0;
    if (!stbi_info_from_memory(data, static_cast<int>(size), &w, &h, &c))
        return status::error(errc::parse_error, "images[%zu] is not a PNG or JPEG image pelt can decode (%s)", index,
                             stbi_failure_reason());
    PELT_TRY(check_image_size(static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h), r.opt.max_texture_size));
    unsigned char* pixels = stbi_load_from_memory(data, static_cast<int>(size), &w, &h, &c, 4);
    if (!pixels)
        return status::error(errc::parse_error, "images[%zu] could not be decoded: %s", index, stbi_failure_reason());
    img.width = static_cast<std::uint32_t>(w);
    img.height = static_cast<std::uint32_t>(h);
    img.pixels.assign(pixels, pixels + std::size_t(w) * h * 4);
    stbi_image_free(pixels);
    return status::success();
}

inline status read_materials(scene& out, const reader& r) {
    const json *materials = nullptr, *textures = nullptr, *images = nullptr;
    PELT_TRY(get_array(materials, r.doc, "materials"));
    PELT_TRY(get_array(textures, r.doc, "textures"));
    PELT_TRY(get_array(images, r.doc, "images"));
    if (r.opt.load_textures) {
        for (std::size_t i = 0; i < textures->size(); ++i) {
            const json& t = (*textures)[i];
            image_rgba8 img(r.ctx);
            if (t.find("source") != t.end()) {
                std::size_t src = 0;
                PELT_TRY(get_index(src, t, "source", "textures", i, images->size(), "images"));
                PELT_TRY(decode_image(img, r, (*images)[src], src));
            }
            out.textures.push_back(std::move(img));
        }
    }
    for (std::size_t i = 0; i < materials->size(); ++i) {
        const json& j = (*materials)[i];
        material m;
        PELT_TRY(get_string(m.name, j, "name", "materials", i));
        auto texture_ref = [&](int& dst, const json& holder, const char* key) -> status {
            const auto it = holder.find(key);
            if (it == holder.end()) return status::success();
            if (!it->is_object()) return status::error(errc::parse_error, "materials[%zu].%s is not an object", i, key);
            std::size_t t = 0;
            PELT_TRY(get_index(t, *it, "index", "materials", i, textures->size(), "textures"));
            dst = r.opt.load_textures ? static_cast<int>(t) : -1;
            return status::success();
        };
        const auto pbr = j.find("pbrMetallicRoughness");
        if (pbr != j.end()) {
            if (!pbr->is_object()) return status::error(errc::parse_error, "materials[%zu].pbrMetallicRoughness is not an object", i);
            const auto bc = pbr->find("baseColorFactor");
            if (bc != pbr->end()) {
                if (!bc->is_array() || bc->size() != 4)
                    return status::error(errc::parse_error, "materials[%zu].baseColorFactor must hold 4 numbers", i);
                for (int k = 0; k < 4; ++k) {
                    const json& e = (*bc)[static_cast<std::size_t>(k)];
                    if (!e.is_number()) return status::error(errc::parse_error, "materials[%zu].baseColorFactor holds a non-number", i);
                    m.base_color[k] = static_cast<float>(std::min(1.0, std::max(0.0, e.get<double>())));
                }
            }
            double d = 0;
            PELT_TRY(get_number(d, *pbr, "metallicFactor", "materials", i, 1.0));
            m.metallic = static_cast<float>(std::min(1.0, std::max(0.0, d)));
            PELT_TRY(get_number(d, *pbr, "roughnessFactor", "materials", i, 1.0));
            m.roughness = static_cast<float>(std::min(1.0, std::max(0.0, d)));
            PELT_TRY(texture_ref(m.base_color_texture, *pbr, "baseColorTexture"));
        } else {
            m.metallic = 1.0f;  // glTF defaults
        }
        PELT_TRY(texture_ref(m.normal_texture, j, "normalTexture"));
        std::string mode;
        PELT_TRY(get_string(mode, j, "alphaMode", "materials", i));
        if (mode == "MASK") m.alpha_mode = material::alpha::mask;
        else if (mode == "BLEND") m.alpha_mode = material::alpha::blend;
        else if (!mode.empty() && mode != "OPAQUE")
            return status::error(errc::parse_error, "materials[%zu].alphaMode \"%.20s\" is not OPAQUE, MASK or BLEND", i,
                                 mode.c_str());
        double cutoff = 0.5;
        PELT_TRY(get_number(cutoff, j, "alphaCutoff", "materials", i, 0.5));
        m.alpha_cutoff = static_cast<float>(std::max(0.0, cutoff));
        const auto ds = j.find("doubleSided");
        if (ds != j.end()) {
            if (!ds->is_boolean()) return status::error(errc::parse_error, "materials[%zu].doubleSided must be a boolean", i);
            m.double_sided = ds->get<bool>();
        }
        out.materials.push_back(std::move(m));
    }
    return status::success();
}

/// Two rules of glTF's schema that hold everywhere: every "extensions" member
/// is an object of objects and every "name" is a string. Checked over the
/// whole document (its depth is already bounded), extras excluded.
inline status check_extensions(const json& j, std::string& where) {
    if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it) {
            if (it.key() == "extras") continue;
            if (it.key() == "name" && !it->is_string())
                return status::error(errc::parse_error, "%.120s.name must be a string, got %s", where.c_str(),
                                     json_type(*it));
            if (it.key() == "extensions") {
                if (!it->is_object())
                    return status::error(errc::parse_error, "%.120s.extensions must be an object, got %s", where.c_str(),
                                         json_type(*it));
                for (auto e = it->begin(); e != it->end(); ++e)
                    if (!e->is_object())
                        return status::error(errc::parse_error, "%.120s.extensions.%.60s must be an object, got %s",
                                             where.c_str(), e.key().c_str(), json_type(*e));
            }
            const std::size_t n = where.size();
            where += "." + it.key();
            PELT_TRY(check_extensions(*it, where));
            where.resize(n);
        }
    } else if (j.is_array()) {
        for (std::size_t i = 0; i < j.size(); ++i) {
            const std::size_t n = where.size();
            where += "[" + std::to_string(i) + "]";
            PELT_TRY(check_extensions(j[i], where));
            where.resize(n);
        }
    }
    return status::success();
}

/// The "weights" channels of the file's animations, on the scene meshes read
/// from each channel's node (a node's primitives share its weights). Node
/// transform channels are not read (pelt bakes transforms); a CUBICSPLINE
/// channel is read as its key values, linearly interpolated. An animation with
/// no weight channel on a read mesh is left out.
inline status read_animations(scene& out, const reader& r, const std::vector<std::size_t>& node_first,
                              const std::vector<std::size_t>& node_meshes) {
    const auto it = r.doc.find("animations");
    if (it == r.doc.end()) return status::success();
    if (!it->is_array()) return status::error(errc::parse_error, "\"animations\" must be an array");
    for (std::size_t ai = 0; ai < it->size(); ++ai) {
        const json& an = (*it)[ai];
        if (!an.is_object()) return status::error(errc::parse_error, "animations[%zu] is not an object", ai);
        const auto samplers = an.find("samplers"), channels = an.find("channels");
        if (samplers == an.end() || !samplers->is_array() || channels == an.end() || !channels->is_array())
            return status::error(errc::parse_error, "animations[%zu] needs samplers and channels arrays", ai);
        morph_animation ma(r.ctx);
        PELT_TRY(get_string(ma.name, an, "name", "animations", ai));
        for (std::size_t ci = 0; ci < channels->size(); ++ci) {
            const json& ch = (*channels)[ci];
            const auto target = ch.is_object() ? ch.find("target") : ch.end();
            if (!ch.is_object() || target == ch.end() || !target->is_object())
                return status::error(errc::parse_error, "animations[%zu].channels[%zu] needs a target object", ai, ci);
            const auto path = target->find("path");
            if (path == target->end() || !path->is_string())
                return status::error(errc::parse_error, "animations[%zu].channels[%zu].target.path must be a string", ai, ci);
            if (path->get<std::string>() != "weights" || target->find("node") == target->end()) continue;
            std::size_t node = 0, si = 0;
            PELT_TRY(get_index(node, *target, "node", "animations", ai, node_first.size(), "nodes"));
            PELT_TRY(get_index(si, ch, "sampler", "animations", ai, samplers->size(), "samplers"));
            if (node_meshes[node] == 0) continue;
            const json& sp = (*samplers)[si];
            if (!sp.is_object()) return status::error(errc::parse_error, "animations[%zu].samplers[%zu] is not an object", ai, si);
            std::string interp = "LINEAR";
            PELT_TRY(get_string(interp, sp, "interpolation", "animations", ai));
            if (interp.empty()) interp = "LINEAR";
            if (interp != "LINEAR" && interp != "STEP" && interp != "CUBICSPLINE")
                return status::error(errc::parse_error, "animations[%zu].samplers[%zu]: unknown interpolation '%s'", ai, si,
                                     interp.c_str());
            std::size_t in = 0, outi = 0;
            const std::size_t accessor_count = r.doc.find("accessors") != r.doc.end() && r.doc["accessors"].is_array()
                                                   ? r.doc["accessors"].size()
                                                   : 0;
            PELT_TRY(get_index(in, sp, "input", "animations", ai, accessor_count, "accessors"));
            PELT_TRY(get_index(outi, sp, "output", "animations", ai, accessor_count, "accessors"));
            std::vector<float> times, values;
            PELT_TRY(read_floats(times, r, in, 1, 1, "animation input", 0));
            PELT_TRY(read_floats(values, r, outi, 1, 1, "animation output", 0));
            for (std::size_t k = 0; k < times.size(); ++k)
                if (!std::isfinite(times[k]) || times[k] < 0.0f || (k > 0 && !(times[k] > times[k - 1])))
                    return status::error(errc::parse_error,
                                         "animations[%zu].samplers[%zu]: key time %zu is not finite, negative or increasing", ai,
                                         si, k);
            for (std::size_t q = 0; q < node_meshes[node]; ++q) {
                const std::size_t mesh = node_first[node] + q;
                const std::size_t targets = out.meshes[mesh].targets.size();
                const std::size_t per_key = interp == "CUBICSPLINE" ? 3 * targets : targets;
                if (targets == 0 || values.size() != times.size() * per_key)
                    return status::error(errc::invalid_mesh,
                                         "animations[%zu].channels[%zu]: %zu weights for %zu keys, but mesh '%s' has %zu morph "
                                         "targets",
                                         ai, ci, values.size(), times.size(), out.meshes[mesh].name.c_str(), targets);
                morph_channel mc(r.ctx);
                mc.mesh = static_cast<std::uint32_t>(mesh);
                mc.times.assign(times.begin(), times.end());
                mc.weights.resize(times.size() * targets);
                for (std::size_t k = 0; k < times.size(); ++k)
                    for (std::size_t t = 0; t < targets; ++t) {
                        const float w = values[k * per_key + (per_key == targets ? t : targets + t)];
                        if (!std::isfinite(w))
                            return status::error(errc::parse_error, "animations[%zu].channels[%zu]: weight is not finite", ai, ci);
                        mc.weights[k * targets + t] = w;
                    }
                for (const morph_channel& other : ma.channels)
                    if (other.mesh == mc.mesh)
                        return status::error(errc::parse_error, "animations[%zu] drives the weights of node %zu twice", ai, node);
                ma.channels.push_back(std::move(mc));
            }
        }
        if (!ma.channels.empty()) out.animations.push_back(std::move(ma));
    }
    return status::success();
}

inline status read_document(scene& out, reader& r) {
    if (!r.doc.is_object()) return status::error(errc::parse_error, "the glTF JSON root is not an object");
    {
        std::string where = "root";
        PELT_TRY(check_extensions(r.doc, where));
    }
    const auto asset = r.doc.find("asset");
    if (asset == r.doc.end() || !asset->is_object())
        return status::error(errc::parse_error, "the file has no \"asset\" object: not glTF");
    std::string version;
    PELT_TRY(get_string(version, *asset, "version", "asset", 0));
    if (version.empty() || version[0] != '2')
        return status::error(errc::unsupported, "glTF version \"%.16s\" is not supported (2.x only)", version.c_str());
    const auto required = r.doc.find("extensionsRequired");
    if (required != r.doc.end()) {
        if (!required->is_array()) return status::error(errc::parse_error, "extensionsRequired must be an array");
        for (const json& e : *required) {
            if (!e.is_string()) return status::error(errc::parse_error, "extensionsRequired holds a non-string");
            const std::string& name = e.get_ref<const std::string&>();
            if (name != draco_ext && name != "KHR_mesh_quantization" && name != "KHR_materials_unlit")
                return status::error(errc::unsupported, "the file requires extension %.60s, which pelt cannot read",
                                     name.c_str());
        }
    }
    PELT_TRY(load_buffers(r));
    PELT_TRY(read_materials(out, r));

    const json *nodes = nullptr, *meshes = nullptr, *scenes = nullptr;
    PELT_TRY(get_array(nodes, r.doc, "nodes"));
    PELT_TRY(get_array(meshes, r.doc, "meshes"));
    PELT_TRY(get_array(scenes, r.doc, "scenes"));
    const std::size_t node_count = nodes->size();
    if (node_count > r.opt.max_nodes)
        return status::error(errc::out_of_memory, "the file has %zu nodes, more than the limit of %zu", node_count,
                             r.opt.max_nodes);
    // Parents from children lists: each node has at most one parent, and the
    // forest must be acyclic.
    constexpr std::size_t none = std::numeric_limits<std::size_t>::max();
    std::vector<std::size_t> parent(node_count, none);
    for (std::size_t i = 0; i < node_count; ++i) {
        const auto ch = (*nodes)[i].find("children");
        if (ch == (*nodes)[i].end()) continue;
        if (!ch->is_array()) return status::error(errc::parse_error, "nodes[%zu].children must be an array", i);
        for (const json& c : *ch) {
            if (!c.is_number_unsigned() || c.get<std::uint64_t>() >= node_count)
                return status::error(errc::parse_error, "nodes[%zu].children holds an invalid node index", i);
            const std::size_t k = static_cast<std::size_t>(c.get<std::uint64_t>());
            if (parent[k] != none || k == i)
                return status::error(errc::parse_error, "node %zu has more than one parent (or is its own child)", k);
            parent[k] = i;
        }
    }
    // Topological order from the roots; nodes never reached lie on a cycle.
    std::vector<std::size_t> order;
    order.reserve(node_count);
    for (std::size_t i = 0; i < node_count; ++i)
        if (parent[i] == none) order.push_back(i);
    for (std::size_t head = 0; head < order.size(); ++head) {
        const auto ch = (*nodes)[order[head]].find("children");
        if (ch == (*nodes)[order[head]].end()) continue;
        for (const json& c : *ch) order.push_back(static_cast<std::size_t>(c.get<std::uint64_t>()));
    }
    if (order.size() != node_count) return status::error(errc::parse_error, "the node hierarchy has a cycle");
    std::vector<glm::mat4> world(node_count, glm::mat4(1.0f));
    for (std::size_t i : order) {
        glm::mat4 local;
        PELT_TRY(node_matrix(local, (*nodes)[i], i));
        world[i] = parent[i] == none ? local : world[parent[i]] * local;
    }
    // Visible: reachable from the default scene.
    std::vector<char> in_default(node_count, 0);
    std::uint64_t default_scene = 0;
    PELT_TRY(get_uint(default_scene, r.doc, "scene", "root", 0, false, 0));
    if (!scenes->empty()) {
        if (default_scene >= scenes->size())
            return status::error(errc::parse_error, "\"scene\" is %llu but the file has %zu scenes",
                                 static_cast<unsigned long long>(default_scene), scenes->size());
        const json& sc = (*scenes)[static_cast<std::size_t>(default_scene)];
        const auto roots = sc.find("nodes");
        if (roots != sc.end()) {
            if (!roots->is_array()) return status::error(errc::parse_error, "scenes[%llu].nodes must be an array",
                                                         static_cast<unsigned long long>(default_scene));
            for (const json& n : *roots) {
                if (!n.is_number_unsigned() || n.get<std::uint64_t>() >= node_count)
                    return status::error(errc::parse_error, "a scene lists an invalid node index");
                in_default[static_cast<std::size_t>(n.get<std::uint64_t>())] = 1;
            }
        }
        for (std::size_t i : order)
            if (parent[i] != none && in_default[parent[i]]) in_default[i] = 1;
        const auto extras = sc.find("extras");
        if (extras != sc.end()) out.extras_json = extras->dump();
    } else {
        std::fill(in_default.begin(), in_default.end(), 1);
    }

    std::vector<char> mesh_used(meshes->size(), 0);
    std::vector<std::size_t> node_first(node_count, 0), node_meshes(node_count, 0);  // scene meshes read from each node
    for (std::size_t ni = 0; ni < node_count; ++ni) {
        const json& node = (*nodes)[ni];
        node_first[ni] = out.meshes.size();
        if (node.find("mesh") == node.end()) continue;
        std::size_t mi = 0;
        PELT_TRY(get_index(mi, node, "mesh", "nodes", ni, meshes->size(), "meshes"));
        mesh_used[mi] = 1;
        const json& mesh = (*meshes)[mi];
        const auto prims = mesh.find("primitives");
        if (prims == mesh.end() || !prims->is_array() || prims->empty())
            return status::error(errc::parse_error, "meshes[%zu] has no primitives array", mi);
        std::string name, mesh_name;
        PELT_TRY(get_string(name, node, "name", "nodes", ni));
        PELT_TRY(get_string(mesh_name, mesh, "name", "meshes", mi));
        if (name.empty()) name = mesh_name.empty() ? "node." + std::to_string(ni) : mesh_name;
        json extras = json::object();
        bool hidden_flag = false;
        const auto ex = node.find("extras");
        if (ex != node.end()) {
            if (ex->is_object()) {
                extras = *ex;
                const auto h = extras.find(hidden_key);
                if (h != extras.end()) {
                    hidden_flag = h->is_boolean() && h->get<bool>();
                    extras.erase(hidden_key);
                }
            } else {
                extras = json::object({{"value", *ex}});
            }
        }
        // Morph target names (extras.targetNames, the three.js / Blender convention) and default weights.
        std::vector<std::string> target_names;
        std::size_t declared_targets = 0;
        {
            const auto mex = mesh.find("extras");
            if (mex != mesh.end() && mex->is_object()) {
                const auto tn = mex->find("targetNames");
                if (tn != mex->end()) {
                    if (!tn->is_array())
                        return status::error(errc::parse_error, "meshes[%zu].extras.targetNames is not an array", mi);
                    for (const json& nm : *tn) {
                        if (!nm.is_string())
                            return status::error(errc::parse_error, "meshes[%zu].extras.targetNames holds a non-string", mi);
                        target_names.push_back(nm.get<std::string>());
                    }
                    declared_targets = target_names.size() + 1;
                }
            }
            const auto wt = mesh.find("weights");
            if (wt != mesh.end()) {
                if (!wt->is_array()) return status::error(errc::parse_error, "meshes[%zu].weights is not an array", mi);
                for (const json& x : *wt)
                    if (!x.is_number() || !std::isfinite(x.get<double>()))
                        return status::error(errc::parse_error, "meshes[%zu].weights holds a non-finite value", mi);
                if (declared_targets && wt->size() + 1 != declared_targets)
                    return status::error(errc::invalid_mesh, "meshes[%zu] has %zu weights and %zu targetNames", mi, wt->size(),
                                         target_names.size());
                declared_targets = wt->size() + 1;
            }
        }
        const glm::mat4& w = world[ni];
        const glm::mat3 normal_matrix = glm::transpose(glm::inverse(glm::mat3(w)));
        const bool flip = glm::determinant(glm::mat3(w)) < 0.0f;
        std::size_t written = 0;
        for (std::size_t pi = 0; pi < prims->size(); ++pi) {
            primitive_data p;
            bool skipped = false;
            PELT_TRY(read_primitive(p, skipped, r, (*prims)[pi], mi));
            if (skipped) continue;
            const std::size_t n = p.positions.size() / 3, t = p.indices.size() / 3;
            r.total_vertices += n;
            r.total_triangles += t;
            if (r.total_vertices > r.opt.max_vertices || r.total_triangles > r.opt.max_triangles)
                return status::error(errc::out_of_memory,
                                     "the scene has more than %zu vertices or %zu triangles (read_options limits)",
                                     r.opt.max_vertices, r.opt.max_triangles);
            scene_mesh sm(r.ctx);
            sm.name = written == 0 ? name : name + "#" + std::to_string(written);
            sm.material = p.material;
            sm.hidden = hidden_flag || !in_default[ni];
            if (!extras.empty()) sm.extras_json = extras.dump();
            sm.mesh.positions.resize(n);
            for (std::size_t i = 0; i < n; ++i) {
                glm::vec3 q(p.positions[3 * i], p.positions[3 * i + 1], p.positions[3 * i + 2]);
                if (r.opt.apply_transforms) q = glm::vec3(w * glm::vec4(q, 1.0f));
                if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
                    return status::error(errc::invalid_mesh, "mesh '%s' vertex %zu is not finite after its node transform",
                                         sm.name.c_str(), i);
                sm.mesh.positions[i] = q;
            }
            if (!p.normals.empty()) {
                sm.mesh.normals.resize(n);
                for (std::size_t i = 0; i < n; ++i) {
                    glm::vec3 v(p.normals[3 * i], p.normals[3 * i + 1], p.normals[3 * i + 2]);
                    if (r.opt.apply_transforms) {
                        v = normal_matrix * v;
                        const float len = glm::length(v);
                        v = len > 0.0f && std::isfinite(len) ? v / len : glm::vec3(0.0f);
                    }
                    sm.mesh.normals[i] = v;
                }
            }
            if (!p.uvs.empty()) {
                sm.mesh.uvs.resize(n);
                for (std::size_t i = 0; i < n; ++i) sm.mesh.uvs[i] = glm::vec2(p.uvs[2 * i], p.uvs[2 * i + 1]);
            }
            if (!p.tangents.empty()) {
                sm.tangents.resize(n);
                for (std::size_t i = 0; i < n; ++i) {
                    glm::vec3 v(p.tangents[4 * i], p.tangents[4 * i + 1], p.tangents[4 * i + 2]);
                    if (r.opt.apply_transforms) v = glm::mat3(w) * v;
                    sm.tangents[i] = glm::vec4(v, p.tangents[4 * i + 3]);
                }
            }
            if (!p.colors.empty()) {
                sm.colors.resize(n);
                for (std::size_t i = 0; i < n; ++i)
                    sm.colors[i] = glm::vec4(p.colors[4 * i], p.colors[4 * i + 1], p.colors[4 * i + 2], p.colors[4 * i + 3]);
            }
            if (declared_targets && p.target_positions.size() + 1 != declared_targets)
                return status::error(errc::invalid_mesh,
                                     "mesh '%s' has %zu morph targets but its weights / targetNames count %zu",
                                     sm.name.c_str(), p.target_positions.size(), declared_targets - 1);
            r.total_morph_deltas += p.target_positions.size() * n;
            for (std::size_t k = 0; k < p.target_positions.size(); ++k) {
                morph_target tg(r.ctx);
                tg.name = k < target_names.size() ? target_names[k] : std::string();
                const glm::mat3 lin(w);
                tg.positions.resize(n);
                for (std::size_t i = 0; i < n; ++i) {
                    glm::vec3 d(p.target_positions[k][3 * i], p.target_positions[k][3 * i + 1], p.target_positions[k][3 * i + 2]);
                    tg.positions[i] = r.opt.apply_transforms ? lin * d : d;
                }
                if (!p.target_normals[k].empty()) {
                    tg.normals.resize(n);
                    for (std::size_t i = 0; i < n; ++i) {
                        glm::vec3 d(p.target_normals[k][3 * i], p.target_normals[k][3 * i + 1], p.target_normals[k][3 * i + 2]);
                        tg.normals[i] = r.opt.apply_transforms ? normal_matrix * d : d;
                    }
                }
                sm.targets.push_back(std::move(tg));
            }
            sm.mesh.indices.assign(p.indices.begin(), p.indices.end());
            if (flip && r.opt.apply_transforms)
                for (std::size_t f = 0; f < t; ++f) std::swap(sm.mesh.indices[3 * f + 1], sm.mesh.indices[3 * f + 2]);
            out.meshes.push_back(std::move(sm));
            ++written;
        }
        node_meshes[ni] = written;
    }
    if (out.meshes.empty()) return status::error(errc::invalid_mesh, "the file holds no triangle meshes on any node");
    return read_animations(out, r, node_first, node_meshes);
}

inline std::uint32_t le32(const std::uint8_t* p) {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

inline status read_memory(scene& out, reader& r, const std::uint8_t* data, std::size_t size) {
    if (size > r.opt.max_file_bytes)
        return status::error(errc::out_of_memory, "the file is %zu bytes, more than the limit of %zu", size, r.opt.max_file_bytes);
    const char* json_text = reinterpret_cast<const char*>(data);
    std::size_t json_size = size;
    if (size >= 4 && std::memcmp(data, "glTF", 4) == 0) {
        if (size < 20) return status::error(errc::parse_error, "GLB is %zu bytes, shorter than its headers (20)", size);
        const std::uint32_t version = le32(data + 4), length = le32(data + 8);
        if (version != 2) return status::error(errc::unsupported, "GLB version %u is not supported (2 only)", version);
        if (length > size)
            return status::error(errc::parse_error, "GLB header declares %u bytes but the file has %zu (truncated?)", length, size);
        if (length < 20) return status::error(errc::parse_error, "GLB header declares only %u bytes", length);
        std::size_t pos = 12;
        bool have_json = false;
        for (int chunk = 0; pos + 8 <= length; ++chunk) {
            const std::uint32_t clen = le32(data + pos), ctype = le32(data + pos + 4);
            if (clen > length - pos - 8)
                return status::error(errc::parse_error, "GLB chunk %d declares %u bytes, past the end of the file (truncated?)",
                                     chunk, clen);
            const std::uint8_t* cdata = data + pos + 8;
            if (chunk == 0) {
                if (ctype != 0x4E4F534Au) return status::error(errc::parse_error, "the first GLB chunk is not JSON");
                json_text = reinterpret_cast<const char*>(cdata);
                json_size = clen;
                have_json = true;
            } else if (chunk == 1 && ctype == 0x004E4942u) {
                r.glb_bin = cdata;
                r.glb_bin_size = clen;
            }
            pos += 8 + std::size_t(clen);
            pos = (pos + 3) & ~std::size_t(3);
        }
        if (!have_json) return status::error(errc::parse_error, "GLB has no JSON chunk");
    } else if (size >= 3 && data[0] == 0xEF && data[1] == 0xBB && data[2] == 0xBF) {
        json_text += 3;  // tolerate a UTF-8 byte order mark
        json_size -= 3;
    }
    if (json_size == 0) return status::error(errc::parse_error, "the file is empty");
    if (json_depth(json_text, json_size, r.opt.max_json_depth) > r.opt.max_json_depth)
        return status::error(errc::parse_error, "the glTF JSON nests deeper than %d levels (read_options::max_json_depth)",
                             r.opt.max_json_depth);
    r.doc = parse_json(json_text, json_size);
    if (r.doc.is_discarded())
        return status::error(errc::parse_error, "the glTF JSON is malformed (syntax, invalid UTF-8 or number overflow)");
    return read_document(out, r);
}

}  // namespace gltf
}  // namespace detail

result<write_report> write_glb_to_memory(pelt::vector<std::uint8_t>& out, const scene& s, const write_options& o,
                                                const context& ctx) {
    write_report report(ctx);
    detail::gltf::encoded_file f;
    PELT_TRY(detail::gltf::encode_scene(f, report, s, o, nullptr));
    detail::gltf::glb_layout g;
    PELT_TRY(detail::gltf::make_glb(g, f));
    out.clear();
    out.reserve(g.total);
    out.insert(out.end(), g.header, g.header + 12);
    out.insert(out.end(), g.json_header, g.json_header + 8);
    out.insert(out.end(), g.json_text.begin(), g.json_text.end());
    if (!f.bin.empty()) {
        out.insert(out.end(), g.bin_header, g.bin_header + 8);
        out.insert(out.end(), f.bin.begin(), f.bin.end());
    }
    report.bytes = out.size();
    return report;
}

result<write_report> write_gltf(const char* path, const scene& s, const write_options& o, const context& ctx) {
    if (!path || !*path) return status::error(errc::invalid_argument, "write_gltf: empty path");
    const std::string p(path);
    const bool binary = detail::gltf::ends_with_ci(p, ".glb") ? true
                        : detail::gltf::ends_with_ci(p, ".gltf") ? false
                                                                 : o.binary;
    write_report report(ctx);
    detail::gltf::encoded_file f;
    std::vector<detail::gltf::pending_file> files;
    std::string bin_name;
    if (!binary) {
        std::string stem = detail::gltf::basename_of(p);
        if (detail::gltf::ends_with_ci(stem, ".gltf")) stem.resize(stem.size() - 5);
        bin_name = stem + ".bin";
    }
    status st = detail::gltf::encode_scene(f, report, s, o, binary ? nullptr : bin_name.c_str());
    if (!st.ok()) return st.prepend((p + ": ").c_str());
    detail::gltf::glb_layout g;
    if (binary) {
        PELT_TRY(detail::gltf::make_glb(g, f));
        detail::gltf::pending_file file;
        file.path = p;
        file.pieces = {{g.header, 12}, {g.json_header, 8}, {g.json_text.data(), g.json_text.size()}};
        if (!f.bin.empty()) {
            file.pieces.push_back({g.bin_header, 8});
            file.pieces.push_back({f.bin.data(), f.bin.size()});
        }
        report.bytes = g.total;
        files.push_back(std::move(file));
    } else {
        detail::gltf::pending_file bin, text;
        bin.path = detail::gltf::dirname_of(p) + bin_name;
        bin.pieces = {{f.bin.data(), f.bin.size()}};
        text.path = p;
        text.pieces = {{f.json_text.data(), f.json_text.size()}};
        report.bytes = f.bin.size() + f.json_text.size();
        files.push_back(std::move(bin));
        files.push_back(std::move(text));
    }
    PELT_TRY(detail::gltf::write_files_atomically(files));
    return report;
}

result<scene> read_gltf_from_memory(const void* data, std::size_t size, const read_options& o, const context& ctx) {
    if (!data && size) return status::error(errc::invalid_argument, "read_gltf_from_memory: null data");
    scene out(ctx);
    detail::gltf::reader r(o, ctx);
    r.from_memory = true;
    PELT_TRY(detail::gltf::read_memory(out, r, static_cast<const std::uint8_t*>(data), size));
    return out;
}

result<scene> read_gltf(const char* path, const read_options& o, const context& ctx) {
    if (!path || !*path) return status::error(errc::invalid_argument, "read_gltf: empty path");
    detail::gltf::bytes data;
    PELT_TRY(detail::gltf::read_file(data, path, o.max_file_bytes));
    scene out(ctx);
    detail::gltf::reader r(o, ctx);
    r.base_dir = detail::gltf::dirname_of(path);
    status s = detail::gltf::read_memory(out, r, data.data(), data.size());
    if (!s.ok()) return s.prepend((std::string("reading '") + path + "': ").c_str());
    return out;
}

status write_png(const char* path, const image_rgba8& img) {
    if (!path || !*path) return status::error(errc::invalid_argument, "write_png: empty path");
    detail::gltf::bytes png;
    PELT_TRY(detail::gltf::encode_png(png, img, 0));
    std::vector<detail::gltf::pending_file> files(1);
    files[0].path = path;
    files[0].pieces = {{png.data(), png.size()}};
    return detail::gltf::write_files_atomically(files);
}

status validate_scene(const scene& s) { return detail::gltf::check_scene(s); }

status encode_png(pelt::vector<std::uint8_t>& out, const image_rgba8& img) {
    PELT_TRY(detail::gltf::check_image(img, "image", 0));
    out.clear();
    if (!stbi_write_png_to_func(&detail::gltf::png_sink<pelt::vector<std::uint8_t>>, &out, static_cast<int>(img.width),
                                static_cast<int>(img.height), 4, img.pixels.data(), static_cast<int>(img.width * 4)))
        return status::error(errc::out_of_memory, "PNG encoding of a %ux%u image failed", img.width, img.height);
    return status::success();
}

PELT_NAMESPACE_END

#endif  // PELT_GLTF_IMPLEMENTATION
