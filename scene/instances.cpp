#include "scene/instances.h"

#include <cmath>
#include <stdexcept>

namespace rtsim {

bool placeObject(Scene& scene, uint32_t object, const glm::dmat4& to_world,
                 const std::string& name) {
    if (object >= scene.objects.size())
        throw std::out_of_range("placeObject: object " + std::to_string(object) + " of " +
                                std::to_string(scene.objects.size()));
    const glm::dmat3 m3(to_world);
    const double det = glm::determinant(m3);
    const bool flip = det < 0.0;
    const bool singular = !(std::fabs(det) > 0.0);
    const glm::dmat3 normal_matrix =
        singular ? glm::dmat3(1.0) : glm::transpose(glm::inverse(m3));
    bool placeable = !singular;  // and its inverse finite in float

    SceneInstance inst;
    inst.name = name;
    inst.object = object;
    inst.first_triangle = uint32_t(scene.triangles.size());
    inst.mirrored = flip;
    if (!singular) {
        const glm::dmat4 inverse = glm::inverse(to_world);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) {
                inst.to_world.m[r][c] = float(to_world[c][r]);  // glm is column-major
                inst.to_object.m[r][c] = float(inverse[c][r]);
                if (!std::isfinite(inst.to_object.m[r][c])) placeable = false;
            }
        inst.identity = inst.to_world.isIdentity() && inst.to_object.isIdentity();
    }

    const std::vector<Triangle>& tris = scene.objects[object].triangles;
    scene.triangles.reserve(scene.triangles.size() + tris.size());
    for (const Triangle& src : tris) {
        Triangle tri;
        for (int k = 0; k < 3; ++k) {
            const int from = flip ? (k == 0 ? 0 : 3 - k) : k;
            tri.p[k] = glm::vec3(to_world * glm::dvec4(glm::dvec3(src.p[from]), 1.0));
            tri.n[k] = singular ? glm::vec3(0.0f)
                                : glm::vec3(normal_matrix * glm::dvec3(src.n[from]));
            tri.uv[k] = src.uv[from];
        }
        tri.material = src.material;
        scene.triangles.push_back(tri);
    }
    if (!placeable) return false;
    scene.instances.push_back(inst);
    return true;
}

}  // namespace rtsim
