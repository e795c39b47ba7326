#pragma once
// What a scene gets when its file does not say: a camera that frames it and a key and fill light
// (docs/scenes.md, "Files without a camera or lights").
#include "scene/scene.h"

namespace pl {

// The center of the scene's bounding box and half its diagonal: what the framing camera looks at, and what
// the viewer's orbit turns around. The origin and 0 for a scene without triangles.
struct SceneBounds {
    glm::dvec3 center{0.0};
    double radius = 0.0;
};
SceneBounds sceneBounds(const Scene& scene);

// Near and far planes that bracket the bounding sphere as seen from the camera's position, so that a 1 mm
// part and a 500 m terrain keep their depth precision: 0.9 (d - r), at least r / 1000, and 1.1 (d + r).
void bracketBounds(Camera& camera, const SceneBounds& bounds);

// Seen from the front and a little above (+Z turned 30 degrees toward +X, 20 degrees up), looking at the
// center of the scene's bounding box, 45 degrees of vertical field of view, at the distance where every
// vertex lies inside 90% of a square frame; near and far planes bracket the bounding sphere. The lab's camera
// when the scene has no triangles.
Camera framingCamera(const Scene& scene);

// Two lights set from the camera's frame: a white point key, unattenuated, above left of the scene at twice
// the camera's distance from its center (intensity 0.6), and a directional fill from the right, a little
// below (0.25). With the ambient 0.25, a white diffuse surface facing the key is at 0.85: lit, shaded across
// even a flat face, and only the specular highlights saturate.
std::vector<Light> defaultLights(const Scene& scene, const Camera& camera);

// Whether any draw of the scene is lit (not KHR_materials_unlit): only then do default lights change
// anything.
bool drawsLitMaterials(const Scene& scene);

} // namespace pl
