// Effects: which kinds of rays and shader features a frame needs, decided from the scene
// alone (DESIGN.md, "Effects"). The golden model renders exactly these; the chip
// instantiates only the hardware they need.
#pragma once

#include <string>
#include <vector>

#include "scene/scene.h"

namespace rtsim {

struct Effects {
    bool primary = true;       ///< always: camera rays
    bool shadows = false;      ///< shadow rays, one per light per shaded hit: iff lights exist
    bool reflection = false;   ///< mirror rays: iff some material has reflectivity > 0
    bool refraction = false;   ///< refraction rays: iff some material has transmission > 0
    bool textures = false;     ///< texture fetches: iff some material has a diffuse texture
    bool emission = false;     ///< emissive materials present
    bool head_light = false;   ///< no lights: shade with a light at the eye (no shadow rays)
    int max_depth = 1;         ///< ray tree depth: 1 = primary only, more with secondary rays

    std::vector<std::string> names() const;  ///< e.g. {"primary", "shadows", "reflection"}
};

/// Decide the effects; `max_depth_limit` bounds the recursion depth (>= 1).
Effects analyzeEffects(const Scene& scene, int max_depth_limit = 5);

}  // namespace rtsim
