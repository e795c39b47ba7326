#pragma once
// The interpolation-qualifier comparison sheet of `phonglab compare`.
#include "render/renderer.h"

namespace pl {

// Top row: flat, smooth, noperspective, each labelled; bottom row: |flat - smooth| and |noperspective -
// smooth| as heat maps with their scale, and a note of the settings. settings.width/height are one panel's
// size.
Image compareSheet(Renderer& renderer, const Scene& scene, const FrameSettings& settings);

// Black -> red -> yellow -> white for t in [0, 1].
glm::vec3 heat(float t);

} // namespace pl
