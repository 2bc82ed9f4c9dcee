// pelt shell fur: one draw per shell layer, all from the skin's vertex and
// index buffers. Per vertex: the skin position, normal, uv, and pelt's
// shell_set::offsets / droops; per draw: the layer's height fraction h.
//   p(h) = position + h * offset + h^2 * droop      (pelt/fur/shells.hpp)
#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec3 a_offset;   // shell_set::offsets[v]
layout(location = 4) in vec3 a_droop;    // shell_set::droops[v]

uniform mat4 u_model;
uniform mat4 u_view_projection;
uniform float u_height;                  // fur_layer::height

out vec2 v_uv;
out vec3 v_normal;
out vec3 v_tangent;                      // strand direction dp/dh, for hair lighting
out vec3 v_world;

void main() {
    vec3 p = a_position + u_height * a_offset + (u_height * u_height) * a_droop;
    vec4 world = u_model * vec4(p, 1.0);
    mat3 normal_matrix = mat3(u_model);  // assumes no non-uniform scale
    v_uv = a_uv;
    v_normal = normalize(normal_matrix * a_normal);
    v_tangent = normal_matrix * (a_offset + (2.0 * u_height) * a_droop);
    v_world = world.xyz;
    gl_Position = u_view_projection * world;
}
