#pragma once
// A bounding volume hierarchy over a scene's triangles, for the reference's nearest-hit queries, and the one
// ray-triangle test the reference uses.
#include "scene/scene.h"

#include <glm/glm.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

namespace pl {

struct Box {
    glm::dvec3 lo{INFINITY}, hi{-INFINITY};
    void grow(const glm::dvec3& p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    void grow(const Box& b) {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    }
};

struct BvhNode {
    Box box;
    uint32_t first = 0, count = 0; // leaf: triangles order[first, first + count)
    uint32_t left = 0, right = 0;  // inner: children
};

struct Bvh {
    std::vector<BvhNode> nodes;
    std::vector<uint32_t> order;
};

// Over the scene's triangles but those marked in skip; median splits along the widest axis of the centers.
Bvh buildBvh(const Scene& scene, const std::vector<bool>& skip);

// Whether the ray origin + t dir, 0 <= t <= tMax, meets the box (invDir = 1 / dir).
bool hitsBox(const Box& box, const glm::dvec3& origin, const glm::dvec3& invDir, double tMax);

// Where a ray meets a triangle's plane (Moller-Trumbore): the barycentric weights u and v of vertices 1 and
// 2, and the ray parameter t. False where the ray is parallel to the plane (det = 0) and, with `inside`, as
// soon as the point is known to lie outside the triangle (then u, v and t are not all set).
struct PlaneHit {
    double u = 0, v = 0, t = 0;
};
bool rayTriangle(const glm::dvec3& origin, const glm::dvec3& dir, const glm::dvec3& p0, const glm::dvec3& p1,
                 const glm::dvec3& p2, bool inside, PlaneHit& hit);

} // namespace pl
