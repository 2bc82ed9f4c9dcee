#version 300 es
// pelt's wrinkle maps, the reference fragment shader (GLSL ES 3.00 / WebGL 2):
// the colour map pelt's wrinkle runtime draws, from the textures pelt-creature
// writes into the .glb for engines that do not run pelt (scene extras
// {"pelt": {"wrinkles": {"maps": ...}}}, examples/common/wrinkle_description.hpp).
//
// It draws the colour map itself (a render-to-texture pass at the map's size,
// one fragment per texel; gl_FragCoord row 0 is the image's first row when the
// textures are uploaded without a flip, as glTF textures are), so the
// material keeps sampling one ordinary texture with mipmaps. To emboss in the
// material instead, take p = ivec2(uv * vec2(size)) in place of gl_FragCoord.
//
// Inputs, as the extras name them:
//   pelt_base      the rest base colour ("base_texture"), raw bytes (no sRGB decode)
//   pelt_heights   the height textures ("maps.heights"), 4 channels each, in order
//   pelt_weights   per channel k: w_k * scales[k] * 255 / 127, where w_rest = 1,
//                  w_age = age in [0, 1], w_AUn = the action unit's intensity in [0, 1]
//   pelt_masks     "maps.masks": bit k of R | G << 8 | B << 16 | A << 24 marks where
//                  action unit k (channel k + 2) changes the height here or next door
//   pelt_active    bit k set when action unit k's intensity is not 0
//   pelt_light, pelt_emboss, pelt_occlusion   "maps.light", "maps.emboss", "maps.occlusion"
//   pelt_normal_scale                         "maps.normal_scale"
//
// H = sum_k w_k * scales[k] * (byte_k - 128) / 127 is the runtime's height
// field while no plastic depth has built up (expressions held for seconds
// deepen the runtime's furrows further; this shader does not model that).
// The shade is Wu et al.'s emboss: 1 - emboss * (dH . light) + occlusion *
// min(H, 0), clamped to [0, 2], with central differences in texels.
//
// The normal (output 1, for engines that light the wrinkles rather than
// emboss them) is the tangent-space normal of the same combined H, from the
// same central differences: normalize(-normal_scale * dH/dx, normal_scale *
// dH/dy, 1) (+Y up as glTF's normal textures, image rows grow downward),
// stored as n * 0.5 + 0.5; it is pelt's runtime's normal map. The file holds
// no per-unit normal maps because normals do not add: the normal of
// rest + sum w_k d_k is not the sum of the units' normals (nor is it at half
// intensity), while heights do add, so the normal is taken after the sum.
// Attach a second colour buffer (drawBuffers) to keep it; without one it is
// discarded.
precision highp float;
precision highp int;

#ifndef PELT_HEIGHT_TEXTURES
#define PELT_HEIGHT_TEXTURES 5  // "maps.heights".length, 1..8
#endif

uniform sampler2D pelt_base;
uniform sampler2D pelt_heights[PELT_HEIGHT_TEXTURES];
uniform vec4 pelt_weights[PELT_HEIGHT_TEXTURES];
uniform sampler2D pelt_masks;
uniform uint pelt_active;
uniform vec2 pelt_light;
uniform float pelt_emboss;
uniform float pelt_occlusion;
uniform float pelt_normal_scale;

layout(location = 0) out vec4 pelt_color;
layout(location = 1) out vec4 pelt_normal;

const vec4 pelt_zero = vec4(128.0 / 255.0);

// The height at a texel (edges clamped); `units` false: rest and age only
// (no active action unit reaches this neighbourhood).
float pelt_height(ivec2 p, ivec2 size, bool units) {
    p = clamp(p, ivec2(0), size - 1);
    vec4 t0 = texelFetch(pelt_heights[0], p, 0) - pelt_zero;
    if (!units) return dot(pelt_weights[0].xy, t0.xy);
    float h = dot(pelt_weights[0], t0);
    // Sampler arrays take constant indices only (GLSL ES 3.00): one tap per texture, up to 8.
#define PELT_TAP(k) h += dot(pelt_weights[k], texelFetch(pelt_heights[k], p, 0) - pelt_zero)
#if PELT_HEIGHT_TEXTURES > 1
    PELT_TAP(1);
#endif
#if PELT_HEIGHT_TEXTURES > 2
    PELT_TAP(2);
#endif
#if PELT_HEIGHT_TEXTURES > 3
    PELT_TAP(3);
#endif
#if PELT_HEIGHT_TEXTURES > 4
    PELT_TAP(4);
#endif
#if PELT_HEIGHT_TEXTURES > 5
    PELT_TAP(5);
#endif
#if PELT_HEIGHT_TEXTURES > 6
    PELT_TAP(6);
#endif
#if PELT_HEIGHT_TEXTURES > 7
    PELT_TAP(7);
#endif
    return h;
}

uint pelt_mask(ivec2 p) {
    uvec4 b = uvec4(round(texelFetch(pelt_masks, p, 0) * 255.0));
    return b.r | (b.g << 8) | (b.b << 16) | (b.a << 24);
}

void main() {
    ivec2 size = textureSize(pelt_base, 0);
    ivec2 p = ivec2(gl_FragCoord.xy);
    bool units = (pelt_mask(p) & pelt_active) != 0u;
    float h = pelt_height(p, size, units);
    float gx = 0.5 * (pelt_height(p + ivec2(1, 0), size, units) - pelt_height(p - ivec2(1, 0), size, units));
    float gy = 0.5 * (pelt_height(p + ivec2(0, 1), size, units) - pelt_height(p - ivec2(0, 1), size, units));
    float shade = clamp(1.0 - pelt_emboss * (gx * pelt_light.x + gy * pelt_light.y) + pelt_occlusion * min(h, 0.0), 0.0, 2.0);
    vec4 base = texelFetch(pelt_base, p, 0);
    pelt_color = vec4(min(base.rgb * shade, vec3(1.0)), base.a);
    vec3 n = normalize(vec3(-pelt_normal_scale * gx, pelt_normal_scale * gy, 1.0));
    pelt_normal = vec4(n * 0.5 + 0.5, 1.0);
}
