#pragma once
// A bounding volume hierarchy over a scene's triangles, for the reference's nearest-hit queries, and the one
// ray-triangle test the reference uses.
#include "scene/scene.h"

#include <glm/glm.hpp>

#include <algorithm>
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

// Where a ray meets a triangle's plane (Moller-Trumbore): the barycentric weights u and v of vertices 1 and
// 2, and the ray parameter t. False where the ray is parallel to the plane (det = 0) and, with `inside`, as
// soon as the point is known to lie outside the triangle (then u, v and t are not all set).
struct PlaneHit {
    double u = 0, v = 0, t = 0;
};

// Whether the ray origin + t dir, 0 <= t <= tMax, meets the box (invDir = 1 / dir). Inline, as rayTriangle:
// both run in the tracer's innermost loop.
inline bool hitsBox(const Box& b, const glm::dvec3& origin, const glm::dvec3& invDir, double tMax) {
    double t0 = 0.0, t1 = tMax;
    for (int a = 0; a < 3; ++a) {
        double n = (b.lo[a] - origin[a]) * invDir[a];
        double f = (b.hi[a] - origin[a]) * invDir[a];
        if (std::isnan(n) || std::isnan(f)) { // ray parallel to and on a slab plane
            if (origin[a] < b.lo[a] || origin[a] > b.hi[a]) return false;
            continue;
        }
        if (n > f) std::swap(n, f);
        t0 = std::max(t0, n);
        t1 = std::min(t1, f);
        if (t0 > t1) return false;
    }
    return true;
}

inline bool rayTriangle(const glm::dvec3& origin, const glm::dvec3& dir, const glm::dvec3& p0,
                        const glm::dvec3& p1, const glm::dvec3& p2, bool inside, PlaneHit& hit) {
    const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0;
    const glm::dvec3 pv = glm::cross(dir, e2);
    const double det = glm::dot(e1, pv);
    if (det == 0.0) return false;
    const glm::dvec3 tv = origin - p0;
    hit.u = glm::dot(tv, pv) / det;
    if (inside && (hit.u < 0 || hit.u > 1)) return false;
    const glm::dvec3 qv = glm::cross(tv, e1);
    hit.v = glm::dot(dir, qv) / det;
    if (inside && (hit.v < 0 || hit.u + hit.v > 1)) return false;
    hit.t = glm::dot(e2, qv) / det;
    return true;
}

} // namespace pl
