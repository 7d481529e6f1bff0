// The checks every loader ends with, so that everything downstream (kd-tree, memory image,
// golden model, chip) may rely on the guarantees of loadScene (scene/loader.h).
#pragma once

#include <cmath>
#include <string>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace rtsim {

/// True when all three components are finite (no NaN, no Inf).
inline bool isFinite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// Throws SceneError("WHERE: non-finite WHAT (x y z)") unless `v` is finite. Loaders call it
/// as they read, so the message names the file and line or JSON path of the bad value.
void requireFinite(const glm::vec3& v, const std::string& where, const char* what);

/// Zero-area test: true for triangles whose vertices coincide or are collinear, judged
/// relative to the triangle's size (|e1 x e2| <= 1e-7 * longest edge^2) so that a tiny but
/// well-shaped triangle survives while a sliver of float-rounded collinear points is dropped.
bool isDegenerate(const Triangle& t);

/// Unit geometric normal following the winding (p0, p1, p2); zero for degenerate triangles.
glm::vec3 faceNormal(const Triangle& t);

/// The final pass of every loader: rejects non-finite vertices, lights and cameras (SceneError
/// naming `label` and the triangle/light index), drops degenerate triangles (counted in
/// stats.degenerate_dropped), replaces missing (zero or non-finite) normals by the face
/// normal and normalises the others, zeroes non-finite UVs, adds a default material when
/// there is none and rejects material indices out of range. Idempotent. In a scene with
/// instances the objects' triangles are checked in object space, and an instance's copy in
/// `triangles` keeps exactly the triangles its object keeps (ids stay the same in both forms,
/// SceneInstance::first_triangle is updated); triangles of no instance are judged on their own.
void validateScene(Scene& scene, const std::string& label);

}  // namespace rtsim
