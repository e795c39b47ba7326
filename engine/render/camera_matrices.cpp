#include "render/camera_matrices.h"

#include <cmath>

namespace pl {

glm::dmat4 cameraView(const Camera& camera, const glm::dvec3& worldOffset) {
    // The inverse of the camera's rigid frame, taken about the offset camera position.
    glm::dmat3 rt = glm::transpose(camera.rotation);
    glm::dmat4 view(rt);
    view[3] = glm::dvec4(-(rt * (camera.position - worldOffset)), 1.0);
    return view;
}

glm::dmat4 cameraProjection(const Camera& camera, double aspect) {
    // Vulkan clip space with y up (the viewport flips it) and reverse-Z: depth 1 at the near plane, 0 at the
    // far plane or at infinity, which spends float depth precision where perspective needs it.
    glm::dmat4 proj(0.0);
    double n = camera.znear, f = camera.zfar;
    if (camera.orthographic) {
        proj[0][0] = 1.0 / camera.xmag;
        proj[1][1] = 1.0 / camera.ymag;
        proj[2][2] = 1.0 / (f - n);
        proj[3][2] = f / (f - n);
        proj[3][3] = 1.0;
    } else {
        double t = std::tan(camera.yfov / 2);
        proj[0][0] = 1.0 / (aspect * t);
        proj[1][1] = 1.0 / t;
        proj[2][3] = -1.0;
        if (std::isinf(f)) {
            proj[3][2] = n;
        } else {
            proj[2][2] = n / (f - n);
            proj[3][2] = n * f / (f - n);
        }
    }
    return proj;
}

glm::dmat4 viewProjection(const Camera& camera, const glm::dvec3& worldOffset, double aspect) {
    return cameraProjection(camera, aspect) * cameraView(camera, worldOffset);
}

} // namespace pl
