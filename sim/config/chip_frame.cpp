#include "sim/config/chip_frame.h"

#include <algorithm>

#include "datapath/chip_formats.h"
#include "scene/shading_lights.h"

namespace rtsim {

rgs::ShadingFrame makeShadingFrame(const Scene& scene, const Camera& camera,
                                   const Effects& effects, int max_depth,
                                   const MemoryImage& image,
                                   const std::string& intersection_format) {
    rgs::ShadingFrame f;
    f.test_format = parseChipFormat(intersection_format);
    f.camera = camera;
    for (const Light& l : scene.lights) f.lights.push_back(toShadingLight(l));
    f.background = scene.background;
    f.shadows = effects.shadows;
    f.reflection = effects.reflection;
    f.refraction = effects.refraction;
    f.textures = effects.textures;
    f.head_light = effects.head_light;
    f.max_depth = std::max(1, std::min(max_depth, effects.max_depth));
    const bool unit = image.triangle_kind == TriangleRecordKind::UnitTriangle;
    f.vertices_base = image.section(unit ? "vertices" : "triangles").base;
    const MemorySection& shading = image.section("shading");
    f.shading_base = shading.base;
    const MemorySection& materials = image.section("materials");
    f.materials_base = materials.base;
    f.material_count = uint32_t(materials.size / sizeof(MaterialRecord));
    f.textures_base = image.section("textures").base;
    f.texture_count = uint32_t(scene.textures.size());
    f.framebuffer_base = image.section("framebuffer").base;
    if (image.twoLevel()) {
        f.two_level = true;
        f.instances_base = image.section("instances").base;
    }
    return f;
}

}  // namespace rtsim
