#pragma once
// The material textures as a table, made from their one list (PL_MATERIAL_TEXTURES in shared_types.h): each
// one's Material field, its binding in set 1, the GLSL sampler's name, the effect switch that draws it, and
// whether an unlit material uses it too. The set-1 layout and its descriptor writes (pipelines.cpp,
// renderer.cpp), the maps a draw says it has (PL_MATERIAL_MAPS, renderer.cpp), the effect set and `info`'s
// lines (effects.cpp) and the reflection test (tests/test_layout.cpp) all read this table.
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

#define PL_MATERIAL_TEXTURE_ROW(NAME, BINDING, EFFECT, INFO, UNLIT)                                          \
    {#NAME "Texture", BINDING, &Material::NAME##Texture, EFFECT, INFO[0] ? INFO : nullptr, UNLIT != 0},
inline constexpr MaterialTexture kMaterialTextures[] = {PL_MATERIAL_TEXTURES(PL_MATERIAL_TEXTURE_ROW)};
#undef PL_MATERIAL_TEXTURE_ROW

} // namespace pl
