// Axis-aligned bounding boxes.
#pragma once

#include <algorithm>

#include <glm/glm.hpp>

#include "datapath/ray.h"

namespace rtsim {

/// An axis-aligned box [lo, hi]; empty when lo > hi on any axis (the default).
struct Aabb {
    glm::vec3 lo{kInfinity};
    glm::vec3 hi{-kInfinity};

    void extend(const glm::vec3& p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    void extend(const Aabb& b) {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    }
    bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
    glm::vec3 extent() const { return empty() ? glm::vec3(0.0f) : hi - lo; }
    glm::vec3 center() const { return 0.5f * (lo + hi); }
    float surfaceArea() const {
        glm::vec3 e = extent();
        return 2.0f * (e.x * e.y + e.y * e.z + e.z * e.x);
    }
};

}  // namespace rtsim
