#pragma once
// The camera as matrices, in double precision, for the renderer and the lab shaders' renderer alike.
#include "scene/scene.h"

#include <glm/glm.hpp>

namespace pl {

// Clip-space matrix of the camera (docs/scenes.md), reverse-Z, for a world less the renderer's worldOffset.
// Double precision.
glm::dmat4 viewProjection(const Camera& camera, const glm::dvec3& worldOffset, double aspect);
// Its two factors: world (less worldOffset) to camera, and camera to clip space. Lab shaders take them apart,
// as the framework's View and Projection.
glm::dmat4 cameraView(const Camera& camera, const glm::dvec3& worldOffset);
glm::dmat4 cameraProjection(const Camera& camera, double aspect);

} // namespace pl
