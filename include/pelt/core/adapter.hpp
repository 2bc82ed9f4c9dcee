// pelt/core/adapter.hpp - non-owning strided views of engine memory, and the
// `pelt::mesh_traits<EngineMesh>` customization point.
//
// Views read engine buffers component by component with memcpy (never by
// casting engine vertices to pelt types, which strict aliasing forbids), so
// any interleaved layout works: pointer to the first component, element count,
// byte stride. Building a view validates its layout and returns a status.
#ifndef PELT_CORE_ADAPTER_HPP
#define PELT_CORE_ADAPTER_HPP

#include "pelt/core/config.hpp"
#include "pelt/core/status.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>

PELT_NAMESPACE_BEGIN

namespace detail {
PELT_FORCE_INLINE bool finite3(const glm::vec3& p) noexcept {
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}
}  // namespace detail

/// N floats per element, read from `data + i * stride`.
template <int N>
class float_view {
    static_assert(N >= 1 && N <= 4, "float_view holds 1 to 4 components");

public:
    using value_type = glm::vec<N, float, glm::defaultp>;
    static constexpr std::size_t element_size = sizeof(float) * N;

    float_view() = default;

    /// stride 0 means tightly packed.
    static result<float_view> make(const void* data, std::size_t count, std::size_t stride = 0) {
        if (stride == 0) stride = element_size;
        if (count > 0 && data == nullptr)
            return status::error(errc::invalid_argument, "view of %zu elements has a null data pointer", count);
        if (stride < element_size)
            return status::error(errc::invalid_argument,
                                 "view stride %zu bytes is smaller than one element (%zu bytes): elements would overlap",
                                 stride, element_size);
        float_view v;
        v.data_ = static_cast<const unsigned char*>(data);
        v.count_ = count;
        v.stride_ = stride;
        return v;
    }

    std::size_t size() const noexcept { return count_; }
    bool empty() const noexcept { return count_ == 0; }
    std::size_t stride() const noexcept { return stride_; }
    const void* data() const noexcept { return data_; }

    value_type operator[](std::size_t i) const noexcept {
        PELT_ASSERT(i < count_, "float_view index out of range");
        float c[N];
        std::memcpy(c, data_ + i * stride_, sizeof(c));
        value_type v;
        for (int k = 0; k < N; ++k) v[k] = c[k];
        return v;
    }

private:
    const unsigned char* data_ = nullptr;
    std::size_t count_ = 0;
    std::size_t stride_ = element_size;
};

using vec2_view = float_view<2>;
using vec3_view = float_view<3>;

/// N writable floats per element, written into `data + i * stride`.
template <int N>
class float_out_view {
public:
    using value_type = glm::vec<N, float, glm::defaultp>;
    static constexpr std::size_t element_size = sizeof(float) * N;

    float_out_view() = default;

    static result<float_out_view> make(void* data, std::size_t count, std::size_t stride = 0) {
        if (stride == 0) stride = element_size;
        if (count > 0 && data == nullptr)
            return status::error(errc::invalid_argument, "output view of %zu elements has a null data pointer", count);
        if (stride < element_size)
            return status::error(errc::invalid_argument,
                                 "output view stride %zu bytes is smaller than one element (%zu bytes)", stride,
                                 element_size);
        float_out_view v;
        v.data_ = static_cast<unsigned char*>(data);
        v.count_ = count;
        v.stride_ = stride;
        return v;
    }

    std::size_t size() const noexcept { return count_; }
    bool empty() const noexcept { return count_ == 0; }

    void set(std::size_t i, const value_type& v) const noexcept {
        PELT_ASSERT(i < count_, "float_out_view index out of range");
        float c[N];
        for (int k = 0; k < N; ++k) c[k] = v[k];
        std::memcpy(data_ + i * stride_, c, sizeof(c));
    }

private:
    unsigned char* data_ = nullptr;
    std::size_t count_ = 0;
    std::size_t stride_ = element_size;
};

using vec2_out_view = float_out_view<2>;
using vec3_out_view = float_out_view<3>;

/// Triangle indices of 16 or 32 bits, read from `data + i * stride`.
class index_view {
public:
    index_view() = default;

    template <class I>
    static result<index_view> make(const I* data, std::size_t count, std::size_t stride = 0) {
        static_assert(std::is_same<I, std::uint16_t>::value || std::is_same<I, std::uint32_t>::value,
                      "indices are uint16_t or uint32_t");
        return make_raw(data, count, sizeof(I), stride);
    }

    /// width is 2 or 4 bytes.
    static result<index_view> make_raw(const void* data, std::size_t count, std::size_t width, std::size_t stride = 0) {
        if (width != 2 && width != 4)
            return status::error(errc::invalid_argument, "index width must be 2 or 4 bytes, got %zu", width);
        if (stride == 0) stride = width;
        if (count > 0 && data == nullptr)
            return status::error(errc::invalid_argument, "index view of %zu indices has a null data pointer", count);
        if (stride < width)
            return status::error(errc::invalid_argument, "index stride %zu bytes is smaller than one index (%zu bytes)",
                                 stride, width);
        index_view v;
        v.data_ = static_cast<const unsigned char*>(data);
        v.count_ = count;
        v.stride_ = stride;
        v.width_ = static_cast<std::uint8_t>(width);
        return v;
    }

    std::size_t size() const noexcept { return count_; }
    bool empty() const noexcept { return count_ == 0; }
    std::size_t width() const noexcept { return width_; }

    std::uint32_t operator[](std::size_t i) const noexcept {
        PELT_ASSERT(i < count_, "index_view index out of range");
        const unsigned char* p = data_ + i * stride_;
        if (width_ == 2) {
            std::uint16_t v;
            std::memcpy(&v, p, 2);
            return v;
        }
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
    }

private:
    const unsigned char* data_ = nullptr;
    std::size_t count_ = 0;
    std::size_t stride_ = 4;
    std::uint8_t width_ = 4;
};

enum class color_format : std::uint8_t {
    rgba8,   ///< four bytes per colour, 0..255 (e.g. a packed vertex colour)
    float4,  ///< four floats per colour, nominally 0..1
};

/// Vertex colours in engine memory: RGBA8 or four floats per element, read
/// from `data + i * stride` as a glm::vec4 in [0, 1] (RGBA8) or as stored.
class color_view {
public:
    color_view() = default;

    static result<color_view> make(const void* data, std::size_t count, color_format format, std::size_t stride = 0) {
        const std::size_t size = format == color_format::rgba8 ? 4 : 16;
        if (format != color_format::rgba8 && format != color_format::float4)
            return status::error(errc::invalid_argument, "colour format %u is neither rgba8 nor float4", unsigned(format));
        if (stride == 0) stride = size;
        if (count > 0 && data == nullptr)
            return status::error(errc::invalid_argument, "colour view of %zu elements has a null data pointer", count);
        if (stride < size)
            return status::error(errc::invalid_argument, "colour stride %zu bytes is smaller than one colour (%zu bytes)",
                                 stride, size);
        color_view v;
        v.data_ = static_cast<const unsigned char*>(data);
        v.count_ = count;
        v.stride_ = stride;
        v.format_ = format;
        return v;
    }

    std::size_t size() const noexcept { return count_; }
    bool empty() const noexcept { return count_ == 0; }
    std::size_t stride() const noexcept { return stride_; }
    color_format format() const noexcept { return format_; }
    const void* data() const noexcept { return data_; }

    glm::vec4 operator[](std::size_t i) const noexcept {
        PELT_ASSERT(i < count_, "color_view index out of range");
        const unsigned char* p = data_ + i * stride_;
        if (format_ == color_format::rgba8)
            return glm::vec4(float(p[0]), float(p[1]), float(p[2]), float(p[3])) * (1.0f / 255.0f);
        float c[4];
        std::memcpy(c, p, sizeof(c));
        return glm::vec4(c[0], c[1], c[2], c[3]);
    }

private:
    const unsigned char* data_ = nullptr;
    std::size_t count_ = 0;
    std::size_t stride_ = 4;
    color_format format_ = color_format::rgba8;
};

/// A read-only triangle mesh in engine memory. Normals, UVs and colours are
/// optional (empty views); when present they have one element per position.
struct mesh_view {
    vec3_view positions;
    index_view indices;  ///< three per triangle, counter-clockwise seen from outside
    vec3_view normals;
    vec2_view uvs;
    color_view colors;

    std::size_t vertex_count() const noexcept { return positions.size(); }
    std::size_t triangle_count() const noexcept { return indices.size() / 3; }
    glm::uvec3 triangle(std::size_t t) const noexcept {
        return glm::uvec3(indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]);
    }
};

/// Checks what every pelt stage relies on: at least one triangle, an index
/// count that is a multiple of three, indices in range, finite positions, and
/// optional attributes of matching length.
inline status validate(const mesh_view& m) noexcept {
    if (m.positions.empty()) return status::error(errc::invalid_mesh, "mesh has no vertices");
    if (m.indices.empty()) return status::error(errc::invalid_mesh, "mesh has no triangles");
    if (m.indices.size() % 3 != 0)
        return status::error(errc::invalid_mesh, "mesh has %zu indices, which is not a multiple of 3",
                             m.indices.size());
    if (!m.normals.empty() && m.normals.size() != m.positions.size())
        return status::error(errc::invalid_mesh, "mesh has %zu normals for %zu positions", m.normals.size(),
                             m.positions.size());
    if (!m.uvs.empty() && m.uvs.size() != m.positions.size())
        return status::error(errc::invalid_mesh, "mesh has %zu uvs for %zu positions", m.uvs.size(),
                             m.positions.size());
    if (!m.colors.empty() && m.colors.size() != m.positions.size())
        return status::error(errc::invalid_mesh, "mesh has %zu colours for %zu positions", m.colors.size(),
                             m.positions.size());
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const glm::vec3 p = m.positions[i];
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(p[k]))
                return status::error(errc::invalid_mesh, "vertex %zu has a non-finite coordinate (NaN or Inf)", i);
    }
    const std::size_t n = m.positions.size();
    for (std::size_t i = 0; i < m.indices.size(); ++i)
        if (m.indices[i] >= n)
            return status::error(errc::invalid_mesh, "triangle %zu refers to vertex %u, but the mesh has %zu vertices",
                                 i / 3, m.indices[i], n);
    return status::success();
}

/// Writable engine buffers that pelt fills with a result mesh.
struct mesh_out_view {
    vec3_out_view positions;
    vec3_out_view normals;  ///< optional (empty: not written)
    vec2_out_view uvs;      ///< optional
    void* indices = nullptr;
    std::size_t index_count = 0;
    std::size_t index_width = 4;   ///< 2 or 4 bytes
    std::size_t index_stride = 0;  ///< 0: tightly packed
};

/// Customization point for engine meshes. A specialization provides
///
///   static result<mesh_view> view(const EngineMesh&);  // read without copying;
///                                                      // a bad layout is an error here
///   static status resize(EngineMesh&, std::size_t vertices, std::size_t triangles);
///   static mesh_out_view out_view(EngineMesh&);        // after resize
///
/// `pelt::view_of` and `pelt::assign` (in mesh.hpp) use it.
template <class EngineMesh, class Enable = void>
struct mesh_traits;

namespace detail {
template <class M, class = void>
struct has_mesh_traits_view : std::false_type {};
template <class M>
struct has_mesh_traits_view<M, decltype((void)mesh_traits<M>::view(std::declval<const M&>()))> : std::true_type {};
}  // namespace detail

namespace detail {
inline result<mesh_view> as_view_result(result<mesh_view>&& v) { return std::move(v); }
inline result<mesh_view> as_view_result(const mesh_view& v) { return v; }
}  // namespace detail

/// A read-only view of any mesh with a `mesh_traits` specialization. The
/// traits' own layout errors come back here, where the layout is made (a
/// specialization written for an older pelt may still return a plain
/// mesh_view).
template <class EngineMesh>
result<mesh_view> view_of(const EngineMesh& m) {
    static_assert(detail::has_mesh_traits_view<EngineMesh>::value,
                  "specialize pelt::mesh_traits<EngineMesh> with a static view() function");
    return detail::as_view_result(mesh_traits<EngineMesh>::view(m));
}

/// A view of an interleaved vertex array (e.g. struct { float pos[3], normal[3], uv[2]; uint8_t rgba[4]; })
/// plus 16- or 32-bit indices. Offsets are byte offsets inside the vertex
/// struct (use offsetof); a negative offset leaves that attribute out.
template <class Vertex, class Index>
result<mesh_view> make_interleaved_view(const Vertex* vertices, std::size_t vertex_count, const Index* indices,
                                        std::size_t index_count, std::ptrdiff_t position_offset,
                                        std::ptrdiff_t normal_offset = -1, std::ptrdiff_t uv_offset = -1,
                                        std::ptrdiff_t color_offset = -1, color_format colors = color_format::rgba8) {
    const unsigned char* base = reinterpret_cast<const unsigned char*>(vertices);  // byte access only
    auto in_vertex = [](std::ptrdiff_t offset, std::size_t bytes) {
        return offset >= 0 && static_cast<std::size_t>(offset) + bytes <= sizeof(Vertex);
    };
    if (!in_vertex(position_offset, 12))
        return status::error(errc::invalid_argument, "position offset %td does not fit a vertex of %zu bytes",
                             position_offset, sizeof(Vertex));
    mesh_view v;
    auto p = vec3_view::make(base ? base + position_offset : nullptr, vertex_count, sizeof(Vertex));
    if (!p) return p.error();
    v.positions = *p;
    if (normal_offset >= 0) {
        if (!in_vertex(normal_offset, 12))
            return status::error(errc::invalid_argument, "normal offset %td does not fit a vertex of %zu bytes",
                                 normal_offset, sizeof(Vertex));
        auto n = vec3_view::make(base ? base + normal_offset : nullptr, vertex_count, sizeof(Vertex));
        if (!n) return n.error();
        v.normals = *n;
    }
    if (uv_offset >= 0) {
        if (!in_vertex(uv_offset, 8))
            return status::error(errc::invalid_argument, "uv offset %td does not fit a vertex of %zu bytes", uv_offset,
                                 sizeof(Vertex));
        auto t = vec2_view::make(base ? base + uv_offset : nullptr, vertex_count, sizeof(Vertex));
        if (!t) return t.error();
        v.uvs = *t;
    }
    if (color_offset >= 0) {
        if (!in_vertex(color_offset, colors == color_format::rgba8 ? 4 : 16))
            return status::error(errc::invalid_argument, "colour offset %td does not fit a vertex of %zu bytes",
                                 color_offset, sizeof(Vertex));
        auto c = color_view::make(base ? base + color_offset : nullptr, vertex_count, colors, sizeof(Vertex));
        if (!c) return c.error();
        v.colors = *c;
    }
    auto i = index_view::make(indices, index_count);
    if (!i) return i.error();
    v.indices = *i;
    return v;
}

PELT_NAMESPACE_END

#endif  // PELT_CORE_ADAPTER_HPP
