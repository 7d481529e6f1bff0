// The instance record of a two-level memory image (scene/memory_image.h, section
// "instances"): what the transformation unit reads to take a ray into an object's space and
// to find the object's tree and records.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "datapath/affine_transform.h"

namespace rtsim {

/// One instance, 144 bytes: both transforms, the object tree's root cell (object space), the
/// object's root node and node count in section "nodes", its first entry in "lists", its
/// first record in "triangles" (and "shading", "vertices"), and the instance's first triangle
/// id (a hit's id is first_triangle + the object's triangle index, which is what the object's
/// lists hold).
struct InstanceRecord {
    AffineTransform to_object;   ///< world -> object: rays entering the instance
    AffineTransform to_world;    ///< object -> world: hit points and vertices for shading
    glm::vec3 bounds_lo, bounds_hi;
    uint32_t root_node = 0;
    uint32_t node_count = 0;
    uint32_t list_base = 0;
    uint32_t record_base = 0;
    uint32_t first_triangle = 0;
    uint32_t flags = 0;          ///< kInstanceIdentity | kInstanceMirrored
};
static_assert(sizeof(InstanceRecord) == 144, "instance records are 144 bytes");

inline constexpr uint32_t kInstanceIdentity = 1u;  ///< both transforms are the identity
inline constexpr uint32_t kInstanceMirrored = 2u;  ///< negative determinant

}  // namespace rtsim
