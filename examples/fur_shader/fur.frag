// pelt shell fur, fragment side. Samples pelt's strand map (RGB = strand color,
// A = strand height as a fraction of the fur length; make_strand_map +
// apply_fur_mask) and keeps the fragment iff the strand reaches this layer:
//   alpha >= u_threshold                                (fur_layer::threshold)
// Shadows as pelt bakes them into layer textures: the layer color is scaled by
// u_shadow (fur_layer::shadow: darker lower layers times the AO ramp), and a
// fragment with no strand of its own becomes a translucent shadow when the
// strand map shifted by u_shadow_offset reaches the next layer (the displaced
// copy). Draw the skin first, then the layers innermost first with depth test
// and depth write; blend (src alpha, 1 - src alpha) for the shadow texels.
// A renderer that uses pelt's baked per-layer textures instead (make_layer_textures)
// sets u_threshold = 0.5, u_shadow = 1 and u_shadow_offset = 0, u_next_threshold = 2.
#version 330 core
in vec2 v_uv;
in vec3 v_normal;
in vec3 v_tangent;
in vec3 v_world;

uniform sampler2D u_strands;       // strand map, GL_REPEAT, linear filtering
uniform float u_threshold;         // fur_layer::threshold of this layer
uniform float u_next_threshold;    // threshold of the layer above (> 1 on the top layer)
uniform float u_shadow;            // fur_layer::shadow
uniform vec2 u_shadow_offset;      // layer_texture_options::shadow_offset / texture size
uniform float u_shadow_opacity;    // layer_texture_options::shadow_opacity
uniform vec3 u_light_dir;          // unit, toward the light
uniform vec3 u_eye;

out vec4 frag_color;

void main() {
    vec4 s = texture(u_strands, v_uv);
    if (s.a < u_threshold) {
        float above = texture(u_strands, v_uv + u_shadow_offset).a;
        if (above < u_next_threshold || u_shadow_opacity <= 0.0) discard;
        frag_color = vec4(0.0, 0.0, 0.0, u_shadow_opacity);
        return;
    }
    // Kajiya-Kay style: diffuse from the strand tangent, wrapped by the skin normal.
    vec3 t = normalize(v_tangent);
    vec3 n = normalize(v_normal);
    vec3 v = normalize(u_eye - v_world);
    float tl = dot(t, u_light_dir);
    float diffuse = sqrt(max(0.0, 1.0 - tl * tl)) * clamp(0.5 + 0.5 * dot(n, u_light_dir), 0.0, 1.0);
    vec3 h = normalize(u_light_dir + v);
    float th = dot(t, h);
    float specular = pow(sqrt(max(0.0, 1.0 - th * th)), 48.0) * 0.25;
    vec3 color = s.rgb * u_shadow * (0.25 + 0.75 * diffuse) + vec3(specular * u_shadow);
    frag_color = vec4(color, 1.0);
}
