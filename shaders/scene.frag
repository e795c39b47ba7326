#version 450
#extension GL_GOOGLE_include_directive : require
#include "interface.glsl"
#include "lighting.glsl"

layout(location = 0) out vec4 outColor;
layout(location = 1) out uint outId; // triangle + 1; 0 is the background

// The scene's index of this fragment's triangle: gl_PrimitiveID counts the recorded draw's triangles from 0,
// indexed or not, the draw says where its first one is in the device's order, and sceneTriangle maps that.
// Display frames that neither write ids nor may fall back to the face normal never ask, and their variant
// leaves gl_PrimitiveID out (ShaderKey::primitiveId).
#if PL_PRIMITIVE_ID
uint triangle() { return sceneTriangle(uint(PL_MATERIAL_FIRST_TRIANGLE(material)) + uint(gl_PrimitiveID)); }
#else
uint triangle() { return 0u; }
#endif

// The normal map's normal (docs/scenes.md, "Textures"): tangent space from the screen-space derivatives of the
// position and the texture coordinates, T = dP/du projected off N and B = N x T, as glTF's sample viewer derives
// it; the texel's xy scaled by the material's normalTexture.scale. Unchanged where the coordinates do not vary.
// The derivatives and the texel are taken before any discard, where every fragment of the quad still runs.
struct NormalMapInput {
    vec3 dpx, dpy;
    vec2 dux, duy;
    vec3 texel; // in [-1, 1]
};

// With the file's TANGENT (interpolated, w the bitangent's sign) the frame is the file's; without it, derived.
// Degenerate frames keep N, by the relative guards the reference uses too (shared_types.h).
vec3 mappedNormal(vec3 N, NormalMapInput m, vec4 tangent) {
    vec3 T, B;
    if (dot(tangent.xyz, tangent.xyz) > 1e-12) {
        T = tangent.xyz - N * dot(N, tangent.xyz);
        if (length(T) <= PL_GUARD_TANGENT_SINE * length(tangent.xyz)) return N;
        T = normalize(T);
        B = cross(N, T) * (tangent.w < 0.0 ? -1.0 : 1.0);
    } else {
        float det = m.dux.x * m.duy.y - m.duy.x * m.dux.y;
        if (!(abs(det) > PL_GUARD_TANGENT_SINE * length(m.dux) * length(m.duy))) return N;
        vec3 dPdu = (m.duy.y * m.dpx - m.dux.y * m.dpy) / det;
        T = dPdu - N * dot(N, dPdu);
        if (!(length(T) > PL_GUARD_TANGENT_SINE * length(dPdu))) return N;
        T = normalize(T);
        B = cross(N, T);
    }
    vec3 t = vec3(m.texel.xy * PL_MATERIAL_NORMAL_SCALE(material), max(abs(m.texel.z), PL_GUARD_MAPPED_NORMAL));
    return normalize(T * t.x + B * t.y + N * t.z);
}

void main() {
    // The material's textures (docs/scenes.md): the base color texel multiplies Kd and Ka as COLOR_0 does and
    // its alpha the material's; the emissive texel multiplies Ke; the occlusion texel's red scales Ia Ka; the
    // specular texel multiplies Ks; an ambient texel, where the material has a map of its own for Ka, takes
    // the base color's place in the ambient term.
    vec4 base = vec4(1.0);
    vec3 emissiveTexel = vec3(1.0);
    float occlusion = 1.0;
    vec2 uv = PL_RECEIVE(vTexCoord);
    if (effect(PL_EFFECT_TEXTURES)) {
        if (PL_MATERIAL_HAS_MAP(material, PL_BINDING_BASE_COLOR_TEXTURE)) base = texture(baseColorTexture, uv);
        if (PL_MATERIAL_HAS_MAP(material, PL_BINDING_EMISSIVE_TEXTURE))
            emissiveTexel = texture(emissiveTexture, uv).rgb;
    }
    vec3 specularTexel = vec3(1.0);
    if (effect(PL_EFFECT_SPECULAR_MAP) && PL_MATERIAL_HAS_MAP(material, PL_BINDING_SPECULAR_TEXTURE))
        specularTexel = texture(specularTexture, uv).rgb;
    bool ambientMapped = effect(PL_EFFECT_AMBIENT_MAP) && PL_MATERIAL_HAS_MAP(material, PL_BINDING_AMBIENT_TEXTURE);
    vec3 ambientTexel = ambientMapped ? texture(ambientTexture, uv).rgb : vec3(1.0);
    if (effect(PL_EFFECT_OCCLUSION_MAP) && PL_MATERIAL_HAS_MAP(material, PL_BINDING_OCCLUSION_TEXTURE))
        occlusion = 1.0 + PL_MATERIAL_OCCLUSION_STRENGTH(material) * (texture(occlusionTexture, uv).r - 1.0);
#if !PL_VERTEX_LIGHTING
    vec3 position = PL_RECEIVE(vPosition);
    NormalMapInput normalMap;
    if (effect(PL_EFFECT_NORMAL_MAP) && PL_MATERIAL_HAS_MAP(material, PL_BINDING_NORMAL_TEXTURE))
        normalMap = NormalMapInput(dFdx(position), dFdy(position), dFdx(uv), dFdy(uv),
                                   texture(normalTexture, uv).xyz * 2.0 - 1.0);
#endif
    float alpha = PL_MATERIAL_ALPHA(material) * base.a;
    if (effect(PL_EFFECT_ALPHA_MASK) && (PL_MATERIAL_FLAGS(material) & PL_MATERIAL_MASK) != 0 && alpha < PL_MATERIAL_ALPHA_CUTOFF(material))
        discard;
    vec3 ambient, lit, specular;
#if PL_VERTEX_LIGHTING
    // Gouraud: the lighting came from the vertices; a normal map, which needs a normal per fragment, is not used.
    ambient = PL_RECEIVE(vAmbient);
    lit = PL_RECEIVE(gl_FrontFacing ? vLitFront : vLitBack);
    specular = PL_RECEIVE(gl_FrontFacing ? vSpecularFront : vSpecularBack);
#else
    // Interpolation shortens normals; where opposing vertex normals cancel (only scenes whose effect set says
    // they can, or any scene under MSAA), fall back to the face normal.
    vec3 normal = PL_RECEIVE(vNormal);
    float len = length(normal);
    vec3 N = effect(PL_EFFECT_NORMAL_FALLBACK) && len < 1e-6 ? faceNormal(triangle()) : normal * (1.0 / len);
    // Only double-sided materials reach here: single-sided back faces are culled.
    if (effect(PL_EFFECT_DOUBLE_SIDED) && !gl_FrontFacing) N = -N;
    if (effect(PL_EFFECT_NORMAL_MAP) && PL_MATERIAL_HAS_MAP(material, PL_BINDING_NORMAL_TEXTURE)) N = mappedNormal(N, normalMap, PL_RECEIVE(vTangent));
    shadeParts(position, N, PL_RECEIVE(vColor), ambient, lit, specular);
#endif
    // precise: no fused multiply-add here, so that pipelines that fold a switched-off term (emission 0, texel 1)
    // and the uber pipeline round this sum alike (tests/test_specialization.cpp).
    precise vec3 color = ambientMapped
        ? emission() * emissiveTexel + ambientTexel * (occlusion * ambient) + base.rgb * lit + specularTexel * specular
        : emission() * emissiveTexel + base.rgb * (occlusion * ambient + lit) + specularTexel * specular;
    if (any(isnan(color)) || any(isinf(color))) atomicAdd(diagnostics.counts.x, 1);
    // Blended materials (drawn by the blend pipeline) carry their alpha; everything else is opaque.
    float coverage = (PL_MATERIAL_FLAGS(material) & PL_MATERIAL_BLEND) != 0 ? alpha : 1.0;
    outColor = vec4(color * frame.camera.w, coverage); // w: the viewer's exposure; exactly 1 otherwise
    if (PL_WRITE_IDS) outId = triangle() + 1u;
}
