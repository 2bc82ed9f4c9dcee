// pelt/core/mesh.hpp - pelt's own indexed triangle mesh and the helpers every
// stage needs: bounds, area-weighted normals, edges, boundary loops,
// manifoldness, Euler characteristic.
//
// Topology analysis sorts the 3F half-edges once: O(F log F) time, O(F) memory
// through the context's allocator.
#ifndef PELT_CORE_MESH_HPP
#define PELT_CORE_MESH_HPP

#include "pelt/core/adapter.hpp"
#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/status.hpp"

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>

PELT_NAMESPACE_BEGIN

/// Region labels are small integers; what they mean is up to the stage that
/// assigns them (the skin module maps names such as "eye.L" to labels).
using region_id = std::uint16_t;
constexpr region_id no_region = 0xFFFF;

/// An indexed triangle mesh owned by pelt, allocated through a context.
/// Normals, UVs and regions are either empty or one per position.
struct mesh {
    vector<glm::vec3> positions;
    vector<glm::vec3> normals;
    vector<glm::vec2> uvs;
    vector<region_id> regions;
    vector<std::uint32_t> indices;  ///< three per triangle, counter-clockwise seen from outside

    explicit mesh(const context& ctx = default_context())
        : positions(ctx.allocator_for<glm::vec3>()),
          normals(ctx.allocator_for<glm::vec3>()),
          uvs(ctx.allocator_for<glm::vec2>()),
          regions(ctx.allocator_for<region_id>()),
          indices(ctx.allocator_for<std::uint32_t>()) {}

    std::size_t vertex_count() const noexcept { return positions.size(); }
    std::size_t triangle_count() const noexcept { return indices.size() / 3; }
    glm::uvec3 triangle(std::size_t t) const noexcept {
        return glm::uvec3(indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]);
    }
};

/// A view of a pelt mesh, for stages that take any mesh through a view.
inline mesh_view view_of(const mesh& m) noexcept {
    mesh_view v;
    v.positions = *vec3_view::make(m.positions.data(), m.positions.size());
    v.indices = *index_view::make(m.indices.data(), m.indices.size());
    if (!m.normals.empty()) v.normals = *vec3_view::make(m.normals.data(), m.normals.size());
    if (!m.uvs.empty()) v.uvs = *vec2_view::make(m.uvs.data(), m.uvs.size());
    return v;
}

template <>
struct mesh_traits<mesh> {
    static result<mesh_view> view(const mesh& m) { return view_of(m); }
};

/// Copy a view into a pelt mesh (for stages that must own their input).
inline status assign(mesh& out, const mesh_view& in) {
    PELT_TRY(validate(in));
    out.positions.resize(in.vertex_count());
    for (std::size_t i = 0; i < in.vertex_count(); ++i) out.positions[i] = in.positions[i];
    out.normals.resize(in.normals.size());
    for (std::size_t i = 0; i < in.normals.size(); ++i) out.normals[i] = in.normals[i];
    out.uvs.resize(in.uvs.size());
    for (std::size_t i = 0; i < in.uvs.size(); ++i) out.uvs[i] = in.uvs[i];
    out.regions.clear();
    out.indices.resize(in.indices.size());
    for (std::size_t i = 0; i < in.indices.size(); ++i) out.indices[i] = in.indices[i];
    return status::success();
}

/// Write a pelt mesh into an engine mesh through its mesh_traits
/// (`resize` then `out_view`). Normals and UVs are written when both the
/// source has them and the engine view asks for them.
template <class EngineMesh>
status assign(EngineMesh& out, const mesh& in) {
    if (in.indices.size() % 3 != 0)
        return status::error(errc::invalid_mesh, "source mesh has %zu indices, not a multiple of 3", in.indices.size());
    PELT_TRY(mesh_traits<EngineMesh>::resize(out, in.vertex_count(), in.triangle_count()));
    const mesh_out_view o = mesh_traits<EngineMesh>::out_view(out);
    if (o.positions.size() < in.vertex_count() || o.index_count < in.indices.size())
        return status::error(errc::invalid_argument,
                             "engine buffers hold %zu vertices and %zu indices, %zu and %zu are needed",
                             o.positions.size(), o.index_count, in.vertex_count(), in.indices.size());
    if (o.index_width != 2 && o.index_width != 4)
        return status::error(errc::invalid_argument, "engine index width must be 2 or 4 bytes, got %zu",
                             o.index_width);
    if (o.index_width == 2 && in.vertex_count() > 65536)
        return status::error(errc::invalid_argument,
                             "mesh has %zu vertices, more than 16-bit indices can address (65536)", in.vertex_count());
    for (std::size_t i = 0; i < in.vertex_count(); ++i) o.positions.set(i, in.positions[i]);
    if (!o.normals.empty() && in.normals.size() == in.vertex_count())
        for (std::size_t i = 0; i < in.vertex_count(); ++i) o.normals.set(i, in.normals[i]);
    if (!o.uvs.empty() && in.uvs.size() == in.vertex_count())
        for (std::size_t i = 0; i < in.vertex_count(); ++i) o.uvs.set(i, in.uvs[i]);
    const std::size_t stride = o.index_stride ? o.index_stride : o.index_width;
    if (stride < o.index_width)
        return status::error(errc::invalid_argument, "engine index stride %zu is smaller than the index width %zu",
                             stride, o.index_width);
    unsigned char* dst = static_cast<unsigned char*>(o.indices);
    for (std::size_t i = 0; i < in.indices.size(); ++i) {
        if (o.index_width == 2) {
            const std::uint16_t v = static_cast<std::uint16_t>(in.indices[i]);
            std::memcpy(dst + i * stride, &v, 2);
        } else {
            std::memcpy(dst + i * stride, &in.indices[i], 4);
        }
    }
    return status::success();
}

/// Axis-aligned bounding box; empty() when min > max.
struct aabb {
    glm::vec3 min{std::numeric_limits<float>::max()};
    glm::vec3 max{-std::numeric_limits<float>::max()};

    bool empty() const noexcept { return min.x > max.x || min.y > max.y || min.z > max.z; }
    void expand(const glm::vec3& p) noexcept {
        min = glm::min(min, p);
        max = glm::max(max, p);
    }
    glm::vec3 center() const noexcept { return 0.5f * (min + max); }
    glm::vec3 extent() const noexcept { return max - min; }
};

inline aabb bounds(const vec3_view& points) noexcept {
    aabb box;
    for (std::size_t i = 0; i < points.size(); ++i) box.expand(points[i]);
    return box;
}

inline aabb bounds(const mesh& m) noexcept {
    aabb box;
    for (const glm::vec3& p : m.positions) box.expand(p);
    return box;
}

/// Area-weighted vertex normals (the cross product of two edges is twice the
/// triangle area times its unit normal, so summing raw cross products weights
/// by area). Vertices on no triangle, or only on zero-area ones, get (0,0,0).
/// `out` must hold one element per vertex.
inline status compute_vertex_normals(const vec3_out_view& out, const mesh_view& m, const context& ctx = default_context()) {
    PELT_TRY(validate(m));
    if (out.size() < m.vertex_count())
        return status::error(errc::invalid_argument, "normal output holds %zu elements, the mesh has %zu vertices",
                             out.size(), m.vertex_count());
    vector<glm::dvec3> acc = ctx.make_vector<glm::dvec3>(m.vertex_count(), glm::dvec3(0.0));
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const glm::uvec3 f = m.triangle(t);
        const glm::dvec3 a(m.positions[f.x]), b(m.positions[f.y]), c(m.positions[f.z]);
        const glm::dvec3 n = glm::cross(b - a, c - a);
        acc[f.x] += n;
        acc[f.y] += n;
        acc[f.z] += n;
    }
    for (std::size_t i = 0; i < m.vertex_count(); ++i) {
        const double len = glm::length(acc[i]);
        out.set(i, len > 0.0 ? glm::vec3(acc[i] / len) : glm::vec3(0.0f));
    }
    return status::success();
}

/// Fill m.normals with area-weighted vertex normals.
inline status compute_vertex_normals(mesh& m, const context& ctx = default_context()) {
    m.normals.resize(m.vertex_count());
    auto out = vec3_out_view::make(m.normals.data(), m.normals.size());
    if (!out) return out.error();
    return compute_vertex_normals(*out, view_of(m), ctx);
}

/// An undirected edge (a < b) and how many triangles use it.
struct edge {
    std::uint32_t a = 0, b = 0;
    std::uint32_t face_count = 0;
};

/// Everything the topology analysis finds.
struct topology_report {
    std::size_t vertices = 0;          ///< vertices referenced by at least one triangle
    std::size_t unreferenced_vertices = 0;
    std::size_t edges = 0;
    std::size_t faces = 0;
    std::size_t boundary_edges = 0;    ///< used by one triangle
    std::size_t nonmanifold_edges = 0; ///< used by three or more triangles
    std::size_t misoriented_edges = 0; ///< two triangles traverse it in the same direction
    std::size_t nonmanifold_vertices = 0; ///< triangle fan is not a single disk or half-disk
    std::size_t degenerate_faces = 0;  ///< repeat a vertex index
    std::ptrdiff_t euler_characteristic = 0;  ///< V - E + F over referenced vertices
    std::size_t boundary_loop_count = 0;

    bool manifold() const noexcept {
        return nonmanifold_edges == 0 && nonmanifold_vertices == 0 && degenerate_faces == 0;
    }
    bool oriented() const noexcept { return misoriented_edges == 0; }
    bool closed() const noexcept { return boundary_edges == 0; }
};

/// Boundary loops as vertex sequences, each traversed in the direction of its
/// triangles' edges (so a hole in a counter-clockwise mesh runs clockwise seen
/// from outside). `offsets` has loop_count + 1 entries into `vertices`.
struct boundary_loops {
    vector<std::uint32_t> vertices;
    vector<std::size_t> offsets;

    explicit boundary_loops(const context& ctx = default_context())
        : vertices(ctx.allocator_for<std::uint32_t>()), offsets(ctx.allocator_for<std::size_t>()) {}
    std::size_t size() const noexcept { return offsets.empty() ? 0 : offsets.size() - 1; }
    std::size_t loop_size(std::size_t i) const noexcept { return offsets[i + 1] - offsets[i]; }
    const std::uint32_t* loop(std::size_t i) const noexcept { return vertices.data() + offsets[i]; }
};

namespace detail {
struct half_edge_key {
    std::uint32_t lo, hi;  // sorted endpoints
    std::uint32_t half_edge;
    bool operator<(const half_edge_key& o) const noexcept {
        if (lo != o.lo) return lo < o.lo;
        if (hi != o.hi) return hi < o.hi;
        return half_edge < o.half_edge;
    }
};
constexpr std::uint32_t no_twin = std::numeric_limits<std::uint32_t>::max();
}  // namespace detail

/// Unique undirected edges with their face counts, sorted by (a, b).
inline status extract_edges(vector<edge>& out, const mesh_view& m, const context& ctx = default_context()) {
    PELT_TRY(validate(m));
    const std::size_t h = m.indices.size();
    if (h >= detail::no_twin) return status::error(errc::out_of_memory, "mesh has too many triangles for 32-bit edge ids");
    vector<detail::half_edge_key> keys = ctx.make_vector<detail::half_edge_key>();
    keys.reserve(h);
    for (std::size_t i = 0; i < h; ++i) {
        const std::uint32_t a = m.indices[i], b = m.indices[(i / 3) * 3 + (i + 1) % 3];
        keys.push_back({std::min(a, b), std::max(a, b), static_cast<std::uint32_t>(i)});
    }
    std::sort(keys.begin(), keys.end());
    out.clear();
    for (std::size_t i = 0; i < keys.size();) {
        std::size_t j = i;
        while (j < keys.size() && keys[j].lo == keys[i].lo && keys[j].hi == keys[i].hi) ++j;
        if (keys[i].lo != keys[i].hi) out.push_back({keys[i].lo, keys[i].hi, static_cast<std::uint32_t>(j - i)});
        i = j;
    }
    return status::success();
}

/// Analyze manifoldness, orientation, boundary and Euler characteristic; when
/// `loops` is given, also extract the boundary loops.
inline result<topology_report> analyze_topology(const mesh_view& m, boundary_loops* loops = nullptr,
                                                const context& ctx = default_context()) {
    PELT_TRY(validate(m));
    const std::size_t h_count = m.indices.size();
    if (h_count >= detail::no_twin)
        return status::error(errc::out_of_memory, "mesh has too many triangles for 32-bit half-edge ids");
    auto from = [&](std::size_t h) { return m.indices[h]; };
    auto to = [&](std::size_t h) { return m.indices[(h / 3) * 3 + (h + 1) % 3]; };

    topology_report r;
    r.faces = m.triangle_count();
    vector<std::uint32_t> corners = ctx.make_vector<std::uint32_t>(m.vertex_count(), 0u);
    for (std::size_t t = 0; t < r.faces; ++t) {
        const glm::uvec3 f = m.triangle(t);
        if (f.x == f.y || f.y == f.z || f.x == f.z) ++r.degenerate_faces;
        ++corners[f.x];
        ++corners[f.y];
        ++corners[f.z];
    }
    for (std::size_t v = 0; v < m.vertex_count(); ++v) (corners[v] ? r.vertices : r.unreferenced_vertices)++;

    vector<detail::half_edge_key> keys = ctx.make_vector<detail::half_edge_key>();
    keys.reserve(h_count);
    for (std::size_t i = 0; i < h_count; ++i) {
        const std::uint32_t a = from(i), b = to(i);
        keys.push_back({std::min(a, b), std::max(a, b), static_cast<std::uint32_t>(i)});
    }
    std::sort(keys.begin(), keys.end());

    // twin[h]: the opposite half-edge across a manifold, consistently oriented edge.
    vector<std::uint32_t> twin = ctx.make_vector<std::uint32_t>(h_count, detail::no_twin);
    vector<unsigned char> boundary = ctx.make_vector<unsigned char>(h_count, 0);
    for (std::size_t i = 0; i < keys.size();) {
        std::size_t j = i;
        while (j < keys.size() && keys[j].lo == keys[i].lo && keys[j].hi == keys[i].hi) ++j;
        const std::size_t uses = j - i;
        if (keys[i].lo != keys[i].hi) {
            ++r.edges;
            if (uses == 1) {
                ++r.boundary_edges;
                boundary[keys[i].half_edge] = 1;
            } else if (uses == 2) {
                const std::uint32_t h0 = keys[i].half_edge, h1 = keys[i + 1].half_edge;
                if (from(h0) == from(h1)) {
                    ++r.misoriented_edges;
                } else {
                    twin[h0] = h1;
                    twin[h1] = h0;
                }
            } else {
                ++r.nonmanifold_edges;
            }
        }
        i = j;
    }
    r.euler_characteristic = static_cast<std::ptrdiff_t>(r.vertices) - static_cast<std::ptrdiff_t>(r.edges) +
                             static_cast<std::ptrdiff_t>(r.faces);

    // Vertex fans: rotate around each vertex through twins; a manifold vertex
    // reaches all of its corners from any one of them (walking both ways when
    // the fan is open).
    auto prev = [](std::size_t h) { return (h / 3) * 3 + (h + 2) % 3; };
    auto next = [](std::size_t h) { return (h / 3) * 3 + (h + 1) % 3; };
    vector<std::uint32_t> first_out = ctx.make_vector<std::uint32_t>(m.vertex_count(), detail::no_twin);
    for (std::size_t hh = 0; hh < h_count; ++hh)
        if (first_out[from(hh)] == detail::no_twin) first_out[from(hh)] = static_cast<std::uint32_t>(hh);
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        if (!corners[v]) continue;
        const std::size_t start = first_out[v];
        std::size_t seen = 1;
        bool open = false;
        std::size_t hh = start;
        for (std::size_t guard = 0; guard <= corners[v]; ++guard) {  // clockwise: out -> twin(prev)
            const std::uint32_t t = twin[prev(hh)];
            if (t == detail::no_twin) {
                open = true;
                break;
            }
            hh = t;
            if (hh == start) break;
            ++seen;
        }
        if (open) {
            hh = start;
            for (std::size_t guard = 0; guard <= corners[v]; ++guard) {  // other way: twin(out) -> next
                const std::uint32_t t = twin[hh];
                if (t == detail::no_twin) break;
                hh = next(t);
                ++seen;
            }
        }
        if (seen != corners[v]) ++r.nonmanifold_vertices;
    }

    // Boundary loops: follow boundary half-edges head to tail.
    vector<std::uint32_t> out_boundary = ctx.make_vector<std::uint32_t>(m.vertex_count(), detail::no_twin);
    for (std::size_t hh = 0; hh < h_count; ++hh)
        if (boundary[hh]) out_boundary[from(hh)] = static_cast<std::uint32_t>(hh);
    vector<unsigned char> used = ctx.make_vector<unsigned char>(h_count, 0);
    if (loops) {
        loops->vertices.clear();
        loops->offsets.assign(1, 0);
    }
    for (std::size_t hh = 0; hh < h_count; ++hh) {
        if (!boundary[hh] || used[hh]) continue;
        std::size_t cur = hh;
        while (true) {
            used[cur] = 1;
            if (loops) loops->vertices.push_back(from(cur));
            const std::uint32_t nx = out_boundary[to(cur)];
            if (nx == detail::no_twin || used[nx]) break;
            cur = nx;
        }
        ++r.boundary_loop_count;
        if (loops) loops->offsets.push_back(loops->vertices.size());
    }
    return r;
}

PELT_NAMESPACE_END

#endif  // PELT_CORE_MESH_HPP
