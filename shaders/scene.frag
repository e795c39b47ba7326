#version 450
#extension GL_GOOGLE_include_directive : require
#include "interface.glsl"
#include "lighting.glsl"

layout(location = 0) out vec4 outColor;
layout(location = 1) out uint outId; // triangle + 1; 0 is the background

void main() {
    // The material's textures (docs/scenes.md): the base color texel multiplies Kd and Ka as COLOR_0 does and
    // its alpha the material's; the emissive texel multiplies Ke. Indices come from the draw's push constants.
    vec4 base = vec4(1.0);
    vec3 emissiveTexel = vec3(1.0);
    if (effect(PL_EFFECT_TEXTURES)) {
        vec2 uv = PL_RECEIVE(vTexCoord);
        if (material.flags.z >= 0) base = texture(baseColorTexture, uv);
        if (material.flags.w >= 0) emissiveTexel = texture(emissiveTexture, uv).rgb;
    }
    float alpha = material.diffuse.w * base.a;
    if (effect(PL_EFFECT_ALPHA_MASK) && (material.flags.x & PL_MATERIAL_MASK) != 0 && alpha < material.emissive.w)
        discard;
    vec3 lit, specular;
#if PL_VERTEX_LIGHTING
    lit = PL_RECEIVE(gl_FrontFacing ? vLitFront : vLitBack);
    specular = PL_RECEIVE(gl_FrontFacing ? vSpecularFront : vSpecularBack);
#else
    // Interpolation shortens normals; where opposing vertex normals cancel (only scenes whose effect set says
    // they can, or any scene under MSAA), fall back to the face normal.
    vec3 normal = PL_RECEIVE(vNormal);
    float len = length(normal);
    vec3 N = effect(PL_EFFECT_NORMAL_FALLBACK) && len < 1e-6 ? vFaceNormal : normal * (1.0 / len);
    // Only double-sided materials reach here: single-sided back faces are culled.
    if (effect(PL_EFFECT_DOUBLE_SIDED) && !gl_FrontFacing) N = -N;
    shadeParts(PL_RECEIVE(vPosition), N, PL_RECEIVE(vColor), lit, specular);
#endif
    // precise: no fused multiply-add here, so that pipelines that fold a switched-off term (emission 0, texel 1)
    // and the uber pipeline round this sum alike (tests/test_specialization.cpp).
    precise vec3 color = emission() * emissiveTexel + base.rgb * lit + specular;
    if (any(isnan(color)) || any(isinf(color))) atomicAdd(diagnostics.counts.x, 1);
    // Blended materials (drawn by the blend pipeline) carry their alpha; everything else is opaque.
    float coverage = (material.flags.x & PL_MATERIAL_BLEND) != 0 ? alpha : 1.0;
    outColor = vec4(color * frame.camera.w, coverage); // w: the viewer's exposure; exactly 1 otherwise
    if (PL_WRITE_IDS) outId = vTriangle + 1u;
}
