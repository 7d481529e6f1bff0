#include <algorithm>
#include <cmath>

#include "scene/scene.h"

namespace rtsim {

Camera frameBounds(const Aabb& bounds, int width, int height) {
    Camera c;
    c.width = width;
    c.height = height;
    c.fov_y_deg = 45.0f;
    if (bounds.empty()) {
        c.from = {0.0f, 0.0f, 1.0f};
        c.at = {0.0f, 0.0f, 0.0f};
        return c;
    }
    glm::vec3 center = bounds.center();
    glm::vec3 e = bounds.extent();
    // Distance at which the box's front face fills the view vertically and horizontally.
    float aspect = float(width) / float(height);
    float half_h = 0.5f * std::max(e.y, e.x / aspect);
    float dist = half_h / std::tan(glm::radians(c.fov_y_deg) * 0.5f);
    float radius = 0.5f * glm::length(e);
    c.at = center;
    c.from = center + glm::vec3(0.0f, 0.0f, 0.5f * e.z + std::max(dist * 1.1f, 1e-3f + radius * 0.1f));
    c.up = {0.0f, 1.0f, 0.0f};
    return c;
}

}  // namespace rtsim
