#pragma once
// What the fuzz targets do with a scene that loaded: read what the renderers read, so that bad data cannot
// hide behind an unused field.
#include "scene/scene.h"

inline void touchScene(const pl::Scene& scene) {
    volatile double sink = 0;
    for (const auto& p : scene.positions)
        sink = sink + p.x + p.y + p.z;
    for (uint32_t v : scene.indices)
        sink = sink + scene.positions.at(v).x + scene.normals.at(v).y;
    for (const auto& d : scene.draws)
        sink = sink + double(scene.materials.at(d.material).shininess) +
               scene.faceNormals.at((size_t(d.firstIndex) + d.indexCount) / 3 - 1).z;
}
