// Structs shared by the C++ host and GLSL. Every member is a vec4/mat4 (or a packed group of four scalars) so
// that std140 and the C++ layout agree without padding rules; tests/test_layout.cpp proves it by reflection.
#ifndef PHONGLAB_SHARED_TYPES_H
#define PHONGLAB_SHARED_TYPES_H

#ifdef __cplusplus
#include <glm/glm.hpp>
#include <cstdint>
namespace pl::gpu {
using vec4 = glm::vec4;
using ivec4 = glm::ivec4;
using mat4 = glm::mat4;
#endif

#define PL_MAX_LIGHTS 256

// Vertex input locations (engine/vertex_format.h describes the vertex streams that feed them).
#define PL_ATTRIBUTE_POSITION 0
#define PL_ATTRIBUTE_NORMAL 1
#define PL_ATTRIBUTE_COLOR 2
#define PL_ATTRIBUTE_TEXCOORD 4
#define PL_ATTRIBUTE_TANGENT 5


// Descriptor set 0, declared once: interface.glsl binds these, engine/pipelines.cpp lays out the set from
// kSetBindings, and tests/test_layout.cpp checks the two by reflection.
#define PL_BINDING_FRAME 0       // uniform FrameBlock
#define PL_BINDING_LIGHTS 1      // uniform LightBlock
#define PL_BINDING_LIGHT_LISTS 2 // storage LightListBlock
#define PL_BINDING_DIAGNOSTICS 3 // storage DiagnosticsBlock: what the last check on a frame counts
#define PL_BINDING_FACE_NORMALS 4 // storage FaceNormalBlock: three floats per triangle
#define PL_BINDING_SCENE_TRIANGLES 5 // storage SceneTriangleBlock: the scene's index of each device triangle

// Descriptor set 1, one per material: its textures (a 1x1 white texture where it has none), bound per draw.
// (An array indexed by the draw would need shaderSampledImageArrayDynamicIndexing, which lavapipe lacks.)
#define PL_BINDING_BASE_COLOR_TEXTURE 0
#define PL_BINDING_EMISSIVE_TEXTURE 1
#define PL_BINDING_OCCLUSION_TEXTURE 2
#define PL_BINDING_NORMAL_TEXTURE 3
#define PL_BINDING_SPECULAR_TEXTURE 4
#define PL_BINDING_AMBIENT_TEXTURE 5

// The material textures, declared once (docs/scenes.md, "Textures"): the Material field (engine/scene/scene.h)
// and the GLSL sampler (interface.glsl) are NAME##Texture, the host's table (engine/render/material_textures.h)
// takes every column. X(NAME, BINDING, EFFECT, INFO, UNLIT): the binding in set 1; the PL_EFFECT_* switch that
// samples it; `info`'s line for that switch where it is this texture's alone, else ""; 1 where an unlit
// material draws it too (only its color is left). What each multiplies:
//   baseColor  sRGB; its rgb multiplies Kd and Ka as COLOR_0 does, its alpha the material's
//   emissive   sRGB; multiplies Ke
//   occlusion  linear; its red channel scales Ia Ka by 1 + strength (ao - 1)
//   normal     linear; tangent-space normals, xy times scale, per-fragment lighting only
//   specular   sRGB; multiplies Ks (OBJ map_Ks)
//   ambient    sRGB; multiplies Ka in the base color's place (OBJ map_Ka other than map_Kd)
#define PL_MATERIAL_TEXTURES(X)                                                                   \
    X(baseColor, PL_BINDING_BASE_COLOR_TEXTURE, PL_EFFECT_TEXTURES, "", 1)                        \
    X(emissive, PL_BINDING_EMISSIVE_TEXTURE, PL_EFFECT_TEXTURES, "", 0)                           \
    X(occlusion, PL_BINDING_OCCLUSION_TEXTURE, PL_EFFECT_OCCLUSION_MAP, "occlusion map", 0)       \
    X(normal, PL_BINDING_NORMAL_TEXTURE, PL_EFFECT_NORMAL_MAP, "normal map", 0)                   \
    X(specular, PL_BINDING_SPECULAR_TEXTURE, PL_EFFECT_SPECULAR_MAP, "specular map", 0)           \
    X(ambient, PL_BINDING_AMBIENT_TEXTURE, PL_EFFECT_AMBIENT_MAP, "ambient map", 0)

// Specialization constant ids, in the order of the host's specialization list (engine/pipelines.cpp).
#define PL_CONSTANT_SPECIALIZED 0
#define PL_CONSTANT_LIGHT_COUNT 1
#define PL_CONSTANT_EFFECTS 2
#define PL_CONSTANT_WRITE_IDS 3
#define PL_CONSTANT_SPECULAR 4

// The formula's guards (docs/lighting.md, "The formula"), written once for the shaders, the reference and
// the lab's reference: the least distance to a light (a light on the surface has L = 0), the least
// denominator of the attenuation and of the spot's cone width, the N.L above which specular is lit (lum: above
// rounding), and the |L + V| under which there is no half vector.
#define PL_GUARD_DISTANCE 1e-6
#define PL_GUARD_DENOMINATOR 1e-4
#define PL_GUARD_LUM 1e-5
#define PL_GUARD_HALF_VECTOR 1e-6
// The normal map's guards (docs/scenes.md, "Textures"), relative so that float and double fall on the same side:
// a tangent frame whose texture-coordinate derivatives are nearer parallel than this sine (a singular layout or
// transform), or whose tangent lies this near the normal, is no frame and keeps N. A texel's z (along N) is
// raised to at least PL_GUARD_MAPPED_NORMAL: a texel at or below the surface is no tangent-space normal, and
// with the floor the mapped normal is a continuous function of the filtered texel (no direction from a vector
// near zero, no flip from N to -N between opposite texels), so that float and double filtering agree.
#define PL_GUARD_TANGENT_SINE 1e-3
#define PL_GUARD_MAPPED_NORMAL 0.1

#define PL_LIGHT_POINT 0
#define PL_LIGHT_SPOT 1
#define PL_LIGHT_DIRECTIONAL 2

#define PL_SPECULAR_BLINN 0
#define PL_SPECULAR_PHONG 1

// Effect switches (Effects::switches in C++, FrameData.options.z for the uber pipeline).
#define PL_EFFECT_POINT 1
#define PL_EFFECT_SPOT 2
#define PL_EFFECT_DIRECTIONAL 4
#define PL_EFFECT_RANGE 8
#define PL_EFFECT_ATTENUATION 16
#define PL_EFFECT_SPECULAR 32
#define PL_EFFECT_EMISSIVE 64
#define PL_EFFECT_AMBIENT 128
#define PL_EFFECT_VERTEX_COLOR 256 // some COLOR_0 is not white; without it every vertex color is exactly 1
#define PL_EFFECT_DOUBLE_SIDED 512 // some material is double-sided; without it every back face is culled
#define PL_EFFECT_UNLIT 1024       // some material is unlit
#define PL_EFFECT_LIGHT_LISTS 2048 // some light cannot reach some draw; without it every list is every light
#define PL_EFFECT_ATTENUATION_KC_KL 4096 // some light has kc or kl other than 0; without it f_att = 1 / (kq d^2)
#define PL_EFFECT_NORMAL_FALLBACK 8192   // some interpolated normal can vanish: the face normal stands in
#define PL_EFFECT_TEXTURES 16384         // some material has a base color or emissive texture
#define PL_EFFECT_ALPHA_MASK 32768       // some material is alphaMode MASK: fragments below the cutoff go
#define PL_EFFECT_OCCLUSION_MAP 65536    // some material has an occlusionTexture (it scales the ambient term)
#define PL_EFFECT_NORMAL_MAP 131072      // some material has a normalTexture (per-fragment lighting only)
#define PL_EFFECT_SPECULAR_MAP 262144  // some material has a specular color map (OBJ map_Ks): it multiplies Ks
#define PL_EFFECT_AMBIENT_MAP 524288  // some material has an ambient color map of its own (OBJ map_Ka): it multiplies Ka
#define PL_EFFECT_LAST PL_EFFECT_AMBIENT_MAP // the highest bit: a new switch goes above it, and becomes the last
#define PL_EFFECT_ALL (2 * PL_EFFECT_LAST - 1)

// Material flags (MaterialPush.flags.x).
#define PL_MATERIAL_UNLIT 1
#define PL_MATERIAL_DOUBLE_SIDED 2
#define PL_MATERIAL_MASK 4  // alphaMode MASK
#define PL_MATERIAL_BLEND 8 // alphaMode BLEND: drawn after the opaque draws, back to front, blended

struct LightData {
    vec4 position;    // xyz: position relative to the scene origin; w: type (PL_LIGHT_*)
    vec4 direction;   // xyz: unit direction S the light shines along; w: range (0 = no range window)
    vec4 intensity;   // rgb: color * intensity; w: cos(outer cone)
    vec4 attenuation; // x: kc, y: kl, z: kq; w: 1 / max(cos(inner) - cos(outer), 1e-4), the spot's falloff scale
};

struct FrameData {
    mat4 viewProj;  // origin-relative world -> clip
    vec4 camera;    // xyz: camera position relative to the scene origin; w: display exposure scale (1 unless the viewer's)
    vec4 ambient;   // rgb: scene ambient intensity Ia
    ivec4 options;  // x: light count, y: specular model (PL_SPECULAR_*), z: effect switches (PL_EFFECT_*)
};

// Written by the fragment stage, read by the host after the frame: non-finite colors it produced.
struct DiagnosticsData {
    ivec4 counts; // x: fragments whose color was NaN or infinite
};

// Per recorded draw, in push constants (112 bytes, under the 128 every device offers). One recorded draw may
// cover many scene draws of the same material (docs/architecture.md, "Merged draws").
struct MaterialPush {
    vec4 emissive;  // rgb: Ke; w: alphaCutoff (MASK)
    vec4 ambient;   // rgb: Ka
    vec4 diffuse;   // rgb: Kd; w: alpha, baseColorFactor.a
    vec4 specular;  // rgb: Ks; w: shininess n
    ivec4 flags;    // x: PL_MATERIAL_* bits, y: where this draw's light list starts in LightListBlock; zw: 0
    vec4 maps;      // x: occlusion strength, y: normal scale; zw: 0
    ivec4 draw;     // x: the recorded draw's first triangle in the device's order, from which gl_PrimitiveID
                    // counts; y: the material's maps, bit 1 << PL_BINDING_*_TEXTURE for each texture it has;
                    // z: 1 where the device's triangles are in another order than the scene's; w: 0
};

// The packed members by name, the same in both languages: written and read through these, not by .w or .z.
#define PL_MATERIAL_ALPHA_CUTOFF(m) (m).emissive.w
#define PL_MATERIAL_ALPHA(m) (m).diffuse.w
#define PL_MATERIAL_SHININESS(m) (m).specular.w
#define PL_MATERIAL_FLAGS(m) (m).flags.x
#define PL_MATERIAL_LIGHT_LIST(m) (m).flags.y
#define PL_MATERIAL_OCCLUSION_STRENGTH(m) (m).maps.x
#define PL_MATERIAL_NORMAL_SCALE(m) (m).maps.y
#define PL_MATERIAL_FIRST_TRIANGLE(m) (m).draw.x
#define PL_MATERIAL_MAPS(m) (m).draw.y
#define PL_MATERIAL_REORDERED(m) (m).draw.z
#define PL_MATERIAL_HAS_MAP(m, binding) ((PL_MATERIAL_MAPS(m) & (1 << (binding))) != 0)
#define PL_LIGHT_TYPE(l) (l).position.w
#define PL_LIGHT_RANGE(l) (l).direction.w
#define PL_LIGHT_COS_OUTER(l) (l).intensity.w
#define PL_LIGHT_FALLOFF_SCALE(l) (l).attenuation.w

#ifdef __cplusplus
} // namespace pl::gpu
#endif
#endif
