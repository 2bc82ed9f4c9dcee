// pelt::mesh_traits for Irrlicht's own mesh buffers (irr::scene::SMeshBuffer:
// S3DVertex = position, normal, SColor, texture coordinates; 16-bit indices).
// pelt reads the buffers in place through views and writes results straight
// into them (pelt::assign, pelt::write_shell_positions_at).
#ifndef PELT_ENGINE_IRRLICHT_MESH_HPP
#define PELT_ENGINE_IRRLICHT_MESH_HPP

#include <pelt/core/adapter.hpp>
#include <pelt/core/mesh.hpp>

#include <irrlicht/irrlicht.h>

#include <cstddef>

template <>
struct pelt::mesh_traits<irr::scene::SMeshBuffer> {
    using vertex = irr::video::S3DVertex;
    static constexpr std::size_t max_vertices = 65536;  // 16-bit indices

    static result<mesh_view> view(const irr::scene::SMeshBuffer& b) {
        // SColor is a packed ARGB word (BGRA bytes on little-endian machines),
        // which is neither of pelt's colour formats: the view leaves it out.
        return make_interleaved_view(b.Vertices.const_pointer(), b.Vertices.size(), b.Indices.const_pointer(),
                                     b.Indices.size(), offsetof(vertex, Pos), offsetof(vertex, Normal),
                                     offsetof(vertex, TCoords));
    }
    static status resize(irr::scene::SMeshBuffer& b, std::size_t vertices, std::size_t triangles) {
        if (vertices > max_vertices)
            return status::error(errc::invalid_argument,
                                 "an Irrlicht mesh buffer holds at most %zu vertices (16-bit indices), %zu asked: split the mesh",
                                 max_vertices, vertices);
        b.Vertices.set_used(static_cast<irr::u32>(vertices));
        b.Indices.set_used(static_cast<irr::u32>(3 * triangles));
        b.setDirty();
        return status::success();
    }
    static vec3_out_view positions_of(irr::scene::SMeshBuffer& b) {
        return *vec3_out_view::make(field(b, offsetof(vertex, Pos)), b.Vertices.size(), sizeof(vertex));
    }
    static mesh_out_view out_view(irr::scene::SMeshBuffer& b) {
        mesh_out_view o;
        o.positions = positions_of(b);
        o.normals = *vec3_out_view::make(field(b, offsetof(vertex, Normal)), b.Vertices.size(), sizeof(vertex));
        o.uvs = *vec2_out_view::make(field(b, offsetof(vertex, TCoords)), b.Vertices.size(), sizeof(vertex));
        o.indices = b.Indices.pointer();
        o.index_count = b.Indices.size();
        o.index_width = 2;
        return o;
    }

private:
    static void* field(irr::scene::SMeshBuffer& b, std::size_t offset) {
        // Byte addressing into the engine's vertex array; pelt writes each
        // float with memcpy, never through an S3DVertex pointer.
        return b.Vertices.size() ? static_cast<void*>(reinterpret_cast<unsigned char*>(b.Vertices.pointer()) + offset)
                                 : nullptr;
    }
};

#endif  // PELT_ENGINE_IRRLICHT_MESH_HPP
