// The pinhole camera of DESIGN.md ("Camera and pixels"): primary ray generation.
#pragma once

#include <cmath>

#include <glm/glm.hpp>

#include "datapath/ray.h"

namespace rtsim {

/// A pinhole camera: eye `from`, target `at`, `up`, vertical field of view in degrees, and
/// the image size in pixels.
struct Camera {
    glm::vec3 from{0.0f, 0.0f, 1.0f};
    glm::vec3 at{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float fov_y_deg = 45.0f;  ///< vertical field of view between the top and bottom image edges
    int width = 512;
    int height = 384;
};

/// Per-frame constants of ray generation, computed once (the chip keeps them in registers).
struct CameraBasis {
    glm::vec3 origin, f, r, u;
    float tan_half_y = 0.0f, tan_half_x = 0.0f;
    float inv_width = 0.0f, inv_height = 0.0f;
};

inline CameraBasis makeCameraBasis(const Camera& c) {
    CameraBasis b;
    b.origin = c.from;
    b.f = glm::normalize(c.at - c.from);
    b.r = glm::normalize(glm::cross(b.f, c.up));
    b.u = glm::cross(b.r, b.f);
    b.tan_half_y = std::tan(glm::radians(c.fov_y_deg) * 0.5f);
    b.tan_half_x = b.tan_half_y * float(c.width) / float(c.height);
    b.inv_width = 1.0f / float(c.width);
    b.inv_height = 1.0f / float(c.height);
    return b;
}

/// The primary ray through the centre of pixel (x, y); y = 0 is the top row. The direction
/// is normalised, so hit distances are distances along the view ray (the Z AOV).
inline Ray primaryRay(const CameraBasis& b, int x, int y) {
    float sx = (2.0f * (float(x) + 0.5f) * b.inv_width - 1.0f) * b.tan_half_x;
    float sy = (1.0f - 2.0f * (float(y) + 0.5f) * b.inv_height) * b.tan_half_y;
    Ray ray;
    ray.org = b.origin;
    ray.dir = glm::normalize(b.f + sx * b.r + sy * b.u);
    ray.tmin = 0.0f;
    ray.tmax = kInfinity;
    return ray;
}

}  // namespace rtsim
