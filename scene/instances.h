// Placing objects: the one way a loader or a built-in scene adds an instance, so the
// flattened triangles and the two-level form (scene/scene.h) always describe the same world.
#pragma once

#include <string>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace rtsim {

/// Place Scene::objects[object] by the object-to-world matrix `to_world` (glm, column-major,
/// double; its last row must be 0 0 0 1): append its flattened copy to scene.triangles —
/// corners by `to_world` in double, normals by the inverse transpose in double (zero where
/// missing or when the matrix is singular), both rounded to float, corners 1 and 2 swapped
/// when the matrix mirrors — and, when the linear part is invertible with a float inverse, the
/// SceneInstance `name` that holds both transforms in float. Returns false (the copy is still
/// appended, as a flattened scene would have it) for a singular matrix.
bool placeObject(Scene& scene, uint32_t object, const glm::dmat4& to_world,
                 const std::string& name);

}  // namespace rtsim
