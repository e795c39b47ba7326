#pragma once
// What the fuzz targets do with a scene that loaded: read what the renderers read, so that bad data cannot
// hide behind an unused field.
#include "scene.h"

inline void touchScene(const pl::Scene& scene) {
    volatile double sink = 0;
    for (const auto& p : scene.positions)
        sink = sink + p.x + p.y + p.z;
    for (const auto& d : scene.draws)
        sink = sink + double(scene.materials.at(d.material).shininess);
}
