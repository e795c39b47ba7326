// interface.glsl — resources and the varyings between the two stages, declared once for both.
// PL_INTERP is the variant's qualifier (flat, smooth or noperspective), applied to every varying that
// carries a shaded quantity; PL_VERTEX_LIGHTING picks Gouraud (1) or Phong (0) shading.
#include "shared_types.h"

layout(std140, set = 0, binding = PL_BINDING_FRAME) uniform FrameBlock { FrameData frame; };
layout(std140, set = 0, binding = PL_BINDING_LIGHTS) uniform LightBlock { LightData lights[PL_MAX_LIGHTS]; };
layout(push_constant) uniform MaterialBlock { MaterialPush material; };
// Per draw: [count, light index...] of the lights that can reach it; the others contribute exactly zero.
layout(std430, set = 0, binding = PL_BINDING_LIGHT_LISTS) readonly buffer LightListBlock { uint lightList[]; };
// Each triangle's geometric normal (scene order), the fallback where a normal vanishes: a triangle's own
// datum, so indexed vertices shared among triangles need not carry it.
layout(std430, set = 0, binding = PL_BINDING_FACE_NORMALS) readonly buffer FaceNormalBlock { float faceNormalData[]; };
vec3 faceNormal(uint triangle) {
    return vec3(faceNormalData[3u * triangle], faceNormalData[3u * triangle + 1u], faceNormalData[3u * triangle + 2u]);
}
// The device draws a scene's triangles grouped by material where that merges draws (docs/architecture.md,
// "Merged draws"); this names the scene's triangle behind each of the device's, for ids and face normals.
layout(std430, set = 0, binding = PL_BINDING_SCENE_TRIANGLES) readonly buffer SceneTriangleBlock { uint sceneTriangleData[]; };
uint sceneTriangle(uint deviceTriangle) {
    return PL_MATERIAL_REORDERED(material) != 0 ? sceneTriangleData[deviceTriangle] : deviceTriangle;
}
// The last check on every frame, on the GPU: the viewer warns when a frame had non-finite colors.
#ifdef PL_VERTEX_STAGE
layout(std430, set = 0, binding = PL_BINDING_DIAGNOSTICS) readonly buffer DiagnosticsBlock { DiagnosticsData diagnostics; };
#else
layout(std430, set = 0, binding = PL_BINDING_DIAGNOSTICS) buffer DiagnosticsBlock { DiagnosticsData diagnostics; };
#endif

// Specialization: a specialized pipeline sets these from the scene's effect set, and the driver compiles out
// every switch that is off and unrolls the light loop. The uber pipeline keeps the defaults and reads the same
// switches and the light count from the frame block at run time.
layout(constant_id = PL_CONSTANT_SPECIALIZED) const bool PL_SPECIALIZED = false;
layout(constant_id = PL_CONSTANT_LIGHT_COUNT) const int PL_SPECIALIZED_LIGHT_COUNT = 0;
layout(constant_id = PL_CONSTANT_EFFECTS) const int PL_SPECIALIZED_EFFECTS = PL_EFFECT_ALL;
// Analysis targets (headless, tests) carry a triangle-id attachment; display targets (viewer, timing) do not.
layout(constant_id = PL_CONSTANT_WRITE_IDS) const bool PL_WRITE_IDS = true;
// The specular model (PL_SPECULAR_*) of a specialized pipeline; the uber pipeline reads frame.options.y.
layout(constant_id = PL_CONSTANT_SPECULAR) const int PL_SPECIALIZED_SPECULAR_MODEL = PL_SPECULAR_BLINN;

#ifdef PL_VERTEX_STAGE
#define PL_VARYING out
#else
#define PL_VARYING in
#endif

// noperspective carried by smooth (docs/interpolation.md): the vertex stage writes q * w and w, perspective-
// correct interpolation of both gives (sum b_i q_i w_i / w_i) / (sum b_i w_i / w_i) over the screen-space
// barycentrics b_i, and the ratio is sum b_i q_i, noperspective's value, over the whole triangle however the
// clipper cuts it. PL_SEND wraps what the vertex stage writes, PL_RECEIVE what the fragment stage reads.
#if PL_NOPERSPECTIVE_BY_SMOOTH
layout(location = 5) smooth PL_VARYING float vClipW;
#define PL_SEND(q) ((q) * gl_Position.w)
#define PL_RECEIVE(q) ((q) * (1.0 / vClipW))
#else
#define PL_SEND(q) (q)
#define PL_RECEIVE(q) (q)
#endif

#if PL_VERTEX_LIGHTING
// Gouraud with textures (docs/interpolation.md): the lit color in two parts, so that a base color texel
// scales the part it multiplies (ambient and diffuse) per fragment, and the emission is added per fragment.
layout(location = 0) PL_INTERP PL_VARYING vec3 vLitFront;      // sum f I Kd max(N.L, 0), front face
layout(location = 1) PL_INTERP PL_VARYING vec3 vLitBack;       // and for the back face (double-sided)
layout(location = 2) PL_INTERP PL_VARYING vec3 vSpecularFront; // sum f I Ks lum spec
layout(location = 7) PL_INTERP PL_VARYING vec3 vSpecularBack;
layout(location = 8) PL_INTERP PL_VARYING vec3 vAmbient;       // Ia Ka, which an occlusion texel scales
#else
layout(location = 0) PL_INTERP PL_VARYING vec3 vPosition; // world position relative to the scene origin
layout(location = 1) PL_INTERP PL_VARYING vec3 vNormal;   // world normal, renormalized per fragment
layout(location = 2) PL_INTERP PL_VARYING vec3 vColor;    // COLOR_0
#endif
layout(location = 6) PL_INTERP PL_VARYING vec2 vTexCoord; // the material's texture coordinates
#if !PL_VERTEX_LIGHTING
layout(location = 9) PL_INTERP PL_VARYING vec4 vTangent; // the file's TANGENT (w: bitangent sign); 0: none
#endif

#ifndef PL_VERTEX_STAGE
#define PL_MATERIAL_SAMPLER(NAME, BINDING, EFFECT, INFO, UNLIT) \
    layout(set = 1, binding = BINDING) uniform sampler2D NAME##Texture;
PL_MATERIAL_TEXTURES(PL_MATERIAL_SAMPLER) // shared_types.h: baseColorTexture, emissiveTexture, ...
#endif
