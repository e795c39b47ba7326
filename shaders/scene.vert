#version 450
#extension GL_GOOGLE_include_directive : require
#define PL_VERTEX_STAGE
#include "interface.glsl"
#include "lighting.glsl"

// Positions arrive in world space relative to the scene origin (subtracted in double on the host), and normals
// already transformed by the inverse transpose of each node's matrix: the scene is static, so that is done once.
layout(location = PL_ATTRIBUTE_POSITION) in vec3 inPosition;
layout(location = PL_ATTRIBUTE_NORMAL) in vec3 inNormal;
layout(location = PL_ATTRIBUTE_COLOR) in vec3 inColor;
layout(location = PL_ATTRIBUTE_TEXCOORD) in vec2 inTexCoord;
layout(location = PL_ATTRIBUTE_TANGENT) in vec4 inTangent;

void main() {
    gl_Position = frame.viewProj * vec4(inPosition, 1.0);
#if PL_NOPERSPECTIVE_BY_SMOOTH
    vClipW = gl_Position.w;
#endif
    vTexCoord = PL_SEND(inTexCoord);
#if PL_VERTEX_LIGHTING
    // A vertex normal vanishes only in scenes the renderer draws de-indexed (engine/renderer.cpp), where vertex
    // 3t + k is corner k of the device's triangle t.
    vec3 N = length(inNormal) < 1e-6 ? faceNormal(sceneTriangle(uint(gl_VertexIndex) / 3u)) : normalize(inNormal);
    vec3 ambient, lit, specular;
    shadeParts(inPosition, N, inColor, ambient, lit, specular);
    vAmbient = PL_SEND(ambient);
    vLitFront = PL_SEND(lit);
    vSpecularFront = PL_SEND(specular);
    bool twoSided = effect(PL_EFFECT_DOUBLE_SIDED) && (PL_MATERIAL_FLAGS(material) & PL_MATERIAL_DOUBLE_SIDED) != 0;
    if (twoSided) shadeParts(inPosition, -N, inColor, ambient, lit, specular);
    vLitBack = PL_SEND(lit);
    vSpecularBack = PL_SEND(specular);
#else
    vPosition = PL_SEND(inPosition);
    vNormal = PL_SEND(inNormal);
    vColor = PL_SEND(inColor);
    vTangent = PL_SEND(inTangent);
#endif
}
