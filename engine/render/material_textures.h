#pragma once
// The material textures, once (docs/scenes.md, "Textures"): each one's Material field, its binding in set 1,
// the GLSL sampler's name, the effect switch that draws it, and whether an unlit material uses it too. The
// set-1 layout and its descriptor writes (pipelines.cpp, renderer.cpp), the maps a draw says it has
// (PL_MATERIAL_MAPS, renderer.cpp), the effect set and `info`'s lines (effects.cpp) and the reflection test
// (tests/test_layout.cpp) all read this table.
#include "scene/scene.h"

#include "../../shaders/shared_types.h"

#include <cstdint>

namespace pl {

struct MaterialTexture {
    const char* sampler; // the combined image sampler in shaders/interface.glsl
    uint32_t binding;    // in set 1 (PL_BINDING_*_TEXTURE)
    int Material::*index;
    uint32_t effect;        // the PL_EFFECT_* switch that samples it
    const char* effectName; // that switch's line in `info` where it is this texture's alone, else null
    bool unlitToo;          // an unlit material draws it (only its color is left)
};

inline constexpr MaterialTexture kMaterialTextures[] = {
    {"baseColorTexture", PL_BINDING_BASE_COLOR_TEXTURE, &Material::baseColorTexture, PL_EFFECT_TEXTURES,
     nullptr, true},
    {"emissiveTexture", PL_BINDING_EMISSIVE_TEXTURE, &Material::emissiveTexture, PL_EFFECT_TEXTURES, nullptr,
     false},
    {"occlusionTexture", PL_BINDING_OCCLUSION_TEXTURE, &Material::occlusionTexture, PL_EFFECT_OCCLUSION_MAP,
     "occlusion map", false},
    {"normalTexture", PL_BINDING_NORMAL_TEXTURE, &Material::normalTexture, PL_EFFECT_NORMAL_MAP, "normal map",
     false},
    {"specularTexture", PL_BINDING_SPECULAR_TEXTURE, &Material::specularTexture, PL_EFFECT_SPECULAR_MAP,
     "specular map", false},
    {"ambientTexture", PL_BINDING_AMBIENT_TEXTURE, &Material::ambientTexture, PL_EFFECT_AMBIENT_MAP,
     "ambient map", false},
};

} // namespace pl
