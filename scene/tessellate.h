// Tessellation of the analytic primitives of NFF and of the built-in scenes into triangles
// (the chip intersects triangles only).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace rtsim {

/// Largest tessellation level accepted (an icosphere of 20 * 4^8 = 1.3M triangles).
inline constexpr int kMaxTessellationLevel = 8;

/// Triangles of one icosphere at `level`: 20 * 4^level.
uint64_t icosphereTriangleCount(int level);
/// Side segments of a cone or cylinder at `level`: 8 * 2^level.
int coneSegmentCount(int level);

/// Append a sphere as an icosphere (a subdivided icosahedron, vertices on the sphere, smooth
/// normals), 20 * 4^level triangles, wound counter-clockwise seen from outside. A negative
/// radius (NFF: only the inside is visible) turns the winding and the normals inward.
void appendIcosphere(std::vector<Triangle>& out, const glm::vec3& center, float radius, int level,
                     uint32_t material);

/// Append the side surface of a cone or cylinder from `base` (radius base_radius) to `apex`
/// (radius apex_radius) with 8 * 2^level segments, each two triangles (one where an end
/// radius is zero), smooth normals. NFF's cones are open: no end caps. Negative radii (both,
/// as NFF specifies) make the inside the visible side. Precondition: base != apex.
void appendCone(std::vector<Triangle>& out, const glm::vec3& base, float base_radius,
                const glm::vec3& apex, float apex_radius, int level, uint32_t material);

}  // namespace rtsim
