#include "scene/scene_defaults.h"
#include "core/constants.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace pl {
namespace {

struct Box {
    glm::dvec3 lo{INFINITY}, hi{-INFINITY};
};

Box boundsOf(const Scene& scene) {
    Box b;
    for (const glm::dvec3& p : scene.positions) {
        b.lo = glm::min(b.lo, p);
        b.hi = glm::max(b.hi, p);
    }
    return b;
}
} // namespace

SceneBounds sceneBounds(const Scene& scene) {
    if (scene.positions.empty()) return {};
    const Box box = boundsOf(scene);
    return {0.5 * (box.lo + box.hi), 0.5 * glm::length(box.hi - box.lo)};
}

void bracketBounds(Camera& camera, const SceneBounds& bounds) {
    const double radius = std::max(bounds.radius, 1e-9);
    const double distance = glm::length(camera.position - bounds.center);
    camera.znear = std::max(distance - radius, radius * 1e-3) * 0.9;
    camera.zfar = (distance + radius) * 1.1;
}

Camera framingCamera(const Scene& scene) {
    if (scene.positions.empty()) return labCamera();
    const SceneBounds bounds = sceneBounds(scene);
    const glm::dvec3 center = bounds.center;
    const double radius = std::max(bounds.radius, 1e-9);

    Camera cam;
    cam.yfov = 45.0 * kRadiansPerDegree;
    // From the front (+Z) turned 30 degrees toward +X and 20 degrees above: a three-quarter view, so that a
    // model facing +Z, as exporters write them, shows its side as well as its front.
    const double azimuth = 30.0 * kRadiansPerDegree, elevation = 20.0 * kRadiansPerDegree;
    const glm::dvec3 back(std::sin(azimuth) * std::cos(elevation), std::sin(elevation),
                          std::cos(azimuth) * std::cos(elevation)); // from the center toward the camera
    const glm::dvec3 right = glm::normalize(glm::cross(glm::dvec3(0.0, 1.0, 0.0), back));
    const glm::dvec3 up = glm::cross(back, right);
    cam.rotation = glm::dmat3(right, up, back);

    // The nearest distance at which every vertex fits: |x| and |y| at most 0.9 tan(fov/2) of its depth, the
    // frame taken as square so that any aspect of 1 or wider shows it all.
    const double slope = std::tan(0.5 * cam.yfov) * 0.9;
    double distance = 0.0;
    for (const glm::dvec3& p : scene.positions) {
        glm::dvec3 d = p - center;
        double x = glm::dot(d, right), y = glm::dot(d, up), z = glm::dot(d, back);
        distance = std::max(distance, z + std::max(std::abs(x), std::abs(y)) / slope);
    }
    distance = std::max(distance, radius * 1.01);
    cam.position = center + back * distance;
    bracketBounds(cam, bounds);
    return cam;
}

std::vector<Light> defaultLights(const Scene& scene, const Camera& camera) {
    const glm::dvec3 right = camera.rotation[0], up = camera.rotation[1], back = camera.rotation[2];
    const glm::dvec3 center = sceneBounds(scene).center;
    const double reach = glm::length(camera.position - center) * 2.0;
    // The key is a point light, so that even one flat face is shaded across (N.L and the highlight vary);
    // unattenuated, so that its brightness does not depend on the scene's units.
    Light key;
    key.name = "default key";
    key.type = LightType::Point;
    key.position = center + reach * glm::normalize(-0.5 * right + 0.7 * up + 0.6 * back);
    key.attenuation = glm::dvec3(1.0, 0.0, 0.0);
    key.intensity = glm::dvec3(0.6);
    Light fill;
    fill.name = "default fill";
    fill.type = LightType::Directional;
    fill.direction = -glm::normalize(0.7 * right - 0.2 * up + 0.5 * back); // shines away from where it is
    fill.intensity = glm::dvec3(0.25);
    return {key, fill};
}

bool drawsLitMaterials(const Scene& scene) {
    return std::any_of(scene.draws.begin(), scene.draws.end(),
                       [&](const Draw& d) { return !scene.materials[d.material].unlit; });
}

} // namespace pl
