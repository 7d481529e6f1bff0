// The secondary rays a shaded hit spawns, shared by the golden model and the shading unit so
// that both trace exactly the same rays: the mirror ray and the transmitted ray (which turns
// into a mirror ray on total internal reflection). Origins are offset off the surface
// (datapath/ray_offset.h) along the facing geometric normal, or against it for transmission.
#pragma once

#include <glm/glm.hpp>

#include "datapath/ray.h"
#include "datapath/ray_offset.h"
#include "datapath/shading.h"

namespace rtsim {

/// The mirror ray at hit point `p` of a ray with unit direction `d`: shading normal `ns`,
/// geometric normal `ng_f` facing the incoming ray; `test_format` as for offsetRayOrigin.
inline Ray reflectionRay(const glm::vec3& p, const glm::vec3& d, const glm::vec3& ns,
                         const glm::vec3& ng_f, const NumberFormat* test_format = nullptr) {
    Ray r;
    r.org = offsetRayOrigin(p, ng_f, test_format);
    r.dir = glm::normalize(reflectDirection(d, ns));
    return r;
}

/// The transmitted ray through a surface of index of refraction `ior`, `entering` when the ray
/// meets the side the geometric normal points to; on total internal reflection the mirror
/// ray instead (the transmitted share is reflected).
inline Ray refractionRay(const glm::vec3& p, const glm::vec3& d, const glm::vec3& ns,
                         const glm::vec3& ng_f, bool entering, float ior,
                         const NumberFormat* test_format = nullptr) {
    glm::vec3 t_dir;
    if (!refractDirection(d, ns, refractionEta(entering, ior), t_dir))
        return reflectionRay(p, d, ns, ng_f, test_format);
    Ray r;
    r.org = offsetRayOrigin(p, -ng_f, test_format);
    r.dir = t_dir;
    return r;
}

}  // namespace rtsim
