#include "reference/bvh.h"

#include <algorithm>

namespace pl {

using glm::dvec3;

Bvh buildBvh(const Scene& scene, const std::vector<bool>& skip) {
    Bvh bvh;
    size_t n = scene.triangleCount();
    std::vector<Box> boxes(n);
    std::vector<dvec3> centers(n);
    for (size_t t = 0; t < n; ++t) {
        if (skip[t]) continue;
        for (int k = 0; k < 3; ++k)
            boxes[t].grow(scene.positions[scene.indices[3 * t + size_t(k)]]);
        centers[t] = (boxes[t].lo + boxes[t].hi) * 0.5;
        bvh.order.push_back(uint32_t(t));
    }
    struct Task {
        uint32_t node, first, count;
    };
    bvh.nodes.push_back({});
    std::vector<Task> stack{{0, 0, uint32_t(bvh.order.size())}};
    while (!stack.empty()) {
        Task task = stack.back();
        stack.pop_back();
        Box box, centerBox;
        for (uint32_t i = task.first; i < task.first + task.count; ++i) {
            box.grow(boxes[bvh.order[i]]);
            centerBox.grow(centers[bvh.order[i]]);
        }
        bvh.nodes[task.node].box = box;
        dvec3 extent = centerBox.hi - centerBox.lo;
        int axis = extent.x > extent.y ? (extent.x > extent.z ? 0 : 2) : (extent.y > extent.z ? 1 : 2);
        if (task.count <= 4 || !(extent[axis] > 0)) {
            bvh.nodes[task.node].first = task.first;
            bvh.nodes[task.node].count = task.count;
            continue;
        }
        uint32_t mid = task.first + task.count / 2;
        std::nth_element(bvh.order.begin() + task.first, bvh.order.begin() + mid,
                         bvh.order.begin() + task.first + task.count,
                         [&](uint32_t a, uint32_t b) { return centers[a][axis] < centers[b][axis]; });
        uint32_t left = uint32_t(bvh.nodes.size());
        bvh.nodes.push_back({});
        bvh.nodes.push_back({});
        bvh.nodes[task.node].left = left;
        bvh.nodes[task.node].right = left + 1;
        stack.push_back({left, task.first, mid - task.first});
        stack.push_back({left + 1, mid, task.first + task.count - mid});
    }
    return bvh;
}

} // namespace pl
