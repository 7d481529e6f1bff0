#include "scene/effects.h"

#include <algorithm>

namespace rtsim {

std::vector<std::string> Effects::names() const {
    std::vector<std::string> out;
    if (primary) out.push_back("primary");
    if (shadows) out.push_back("shadows");
    if (head_light) out.push_back("head-light");
    if (reflection) out.push_back("reflection");
    if (refraction) out.push_back("refraction");
    if (textures) out.push_back("textures");
    if (emission) out.push_back("emission");
    return out;
}

Effects analyzeEffects(const Scene& scene, int max_depth_limit) {
    Effects e;
    // A material that no triangle uses calls for nothing.
    std::vector<bool> used(scene.materials.size(), false);
    for (const Triangle& t : scene.triangles)
        if (t.material < used.size()) used[t.material] = true;
    for (size_t i = 0; i < scene.materials.size(); ++i) {
        if (!used[i]) continue;
        const Material& m = scene.materials[i];
        e.reflection |= m.reflectivity > 0.0f;
        e.refraction |= m.transmission > 0.0f;
        e.textures |= m.diffuse_texture >= 0;
        e.emission |= m.emission.x > 0.0f || m.emission.y > 0.0f || m.emission.z > 0.0f;
    }
    e.shadows = !scene.lights.empty() && !scene.triangles.empty();
    e.head_light = scene.lights.empty();
    e.max_depth = (e.reflection || e.refraction) ? std::max(1, max_depth_limit) : 1;
    return e;
}

}  // namespace rtsim
