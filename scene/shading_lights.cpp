// Scene lights -> shading lights (see shading_lights.h).
#include "scene/shading_lights.h"

#include <glm/glm.hpp>

namespace rtsim {

ShadingLight toShadingLight(const Light& l) {
    ShadingLight s;
    switch (l.type) {
        case LightType::Point:
            s.type = ShadingLightType::Point;
            break;
        case LightType::Spot:
            s.type = ShadingLightType::Spot;
            break;
        case LightType::Directional:
            s.type = ShadingLightType::Directional;
            break;
    }
    s.position = l.position;
    float len = glm::length(l.direction);
    s.direction = len > 0.0f ? l.direction / len : glm::vec3(0.0f, 0.0f, -1.0f);
    s.intensity = l.intensity;
    s.inner_cone_cos = l.inner_cone_cos;
    s.outer_cone_cos = l.outer_cone_cos;
    s.inverse_square = l.inverse_square;
    return s;
}

}  // namespace rtsim
