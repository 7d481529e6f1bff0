// Ear-clipping triangulation of planar polygons in 3D (NFF `p`/`pp`, OBJ `f`), which may be
// concave (the 144-vertex gear faces of SPD gears.nff): a triangle fan would cover area
// outside such a polygon.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace rtsim {

/// Triangulate the simple polygon `poly` (vertices in order, either orientation, planar up to
/// rounding) by ear clipping on its projection to the plane of its Newell normal. Returns
/// index triples into `poly`, each wound like the polygon, n - 2 of them for a simple polygon
/// without repeated or collinear vertices (fewer when such vertices are skipped). Never fails
/// and terminates on any input: a self-intersecting or degenerate polygon still yields
/// triangles (possibly overlapping or degenerate, which validation then drops).
std::vector<std::array<uint32_t, 3>> triangulatePolygon(const std::vector<glm::vec3>& poly);

/// Newell normal of a polygon: its direction is the polygon's normal (right-handed with the
/// vertex order), its length twice the polygon's area. Robust for concave polygons.
glm::dvec3 newellNormal(const std::vector<glm::vec3>& poly);

}  // namespace rtsim
