#version 450
#extension GL_GOOGLE_include_directive : require
#include "interface.glsl"
#include "lighting.glsl"

layout(location = 0) out vec4 outColor;
layout(location = 1) out uint outId; // triangle + 1; 0 is the background

void main() {
#if PL_VERTEX_LIGHTING
    vec3 color = PL_RECEIVE(gl_FrontFacing ? vLitFront : vLitBack);
#else
    // Interpolation shortens normals; where opposing vertex normals cancel (only scenes whose effect set says
    // they can, or any scene under MSAA), fall back to the face normal.
    vec3 normal = PL_RECEIVE(vNormal);
    float len = length(normal);
    vec3 N = effect(PL_EFFECT_NORMAL_FALLBACK) && len < 1e-6 ? vFaceNormal : normal * (1.0 / len);
    // Only double-sided materials reach here: single-sided back faces are culled.
    if (effect(PL_EFFECT_DOUBLE_SIDED) && !gl_FrontFacing) N = -N;
    vec3 color = shadePoint(PL_RECEIVE(vPosition), N, PL_RECEIVE(vColor));
#endif
    if (any(isnan(color)) || any(isinf(color))) atomicAdd(diagnostics.counts.x, 1);
    outColor = vec4(color * frame.camera.w, 1.0); // w: the viewer's exposure; exactly 1 otherwise
    if (PL_WRITE_IDS) outId = vTriangle + 1u;
}
