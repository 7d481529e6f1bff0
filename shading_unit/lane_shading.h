// The function of the shading unit for one hit lane, without a clock: which records a hit
// needs (vertex, shading, material, texture header, texels), and what shading it computes
// from them (direct light per light with the shadow rays it needs, reflection and refraction
// rays). The shading unit (shading_unit.h) times the reads and the pipeline around these; the
// analytic fidelity mode (sim/fidelity/analytic/analytic_model.h) calls them directly. Bit-exact with
// golden/render.cpp's traceRadiance. SystemC-free.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "datapath/affine_transform.h"
#include "datapath/instance_record.h"
#include "datapath/intersect_triangle.h"
#include "datapath/ray.h"
#include "datapath/ray_offset.h"
#include "datapath/secondary_rays.h"
#include "datapath/shading.h"
#include "datapath/texture_sample.h"
#include "datapath/triangle_record.h"
#include "shading_unit/shading_unit_config.h"

namespace rtsim::rgs {

/// The material a triangle whose material index is out of range shades with: the values of
/// scene/scene.h's default Material (the golden model's kDefaultMaterial).
inline MaterialRecord defaultMaterialRecord() {
    MaterialRecord m{};
    m.diffuse = glm::vec3(0.8f);
    m.specular = glm::vec3(0.0f);
    m.emission = glm::vec3(0.0f);
    m.shininess = 0.0f;
    m.reflectivity = 0.0f;
    m.transmission = 0.0f;
    m.ior = 1.5f;
    m.diffuse_texture = -1;
    m.pad[0] = m.pad[1] = 0;
    return m;
}

/// Byte addresses and sizes of the records a hit lane reads.
inline uint64_t vertexRecordAddr(const ShadingFrame& f, uint32_t prim) {
    return f.vertices_base + 48ull * prim;
}
inline uint64_t shadingRecordAddr(const ShadingFrame& f, uint32_t prim) {
    return f.shading_base + 64ull * prim;
}
/// Two-level scenes: the hit's instance record, and the index of the hit triangle's records
/// (its object's records are stored once: record_base + the object's own triangle index).
inline uint64_t instanceRecordAddr(const ShadingFrame& f, uint32_t instance) {
    return f.instances_base + uint64_t(sizeof(InstanceRecord)) * instance;
}
inline uint32_t instancedRecordIndex(const InstanceRecord& in, uint32_t prim) {
    return in.record_base + (prim - in.first_triangle);
}
/// Take a hit's object-space vertex and shading records to world space as the golden model
/// does (InstancedTree::worldTriangle): corners by transformPoint with to_world, normals by
/// transformNormal with to_object, an identity instance unchanged.
inline void recordsToWorld(const InstanceRecord& in, TriangleRecord& tri, ShadingRecord& sh) {
    if (in.flags & kInstanceIdentity) return;
    tri.v0 = transformPoint(in.to_world, tri.v0);
    tri.v1 = transformPoint(in.to_world, tri.v1);
    tri.v2 = transformPoint(in.to_world, tri.v2);
    sh.n0 = transformNormal(in.to_object, sh.n0);
    sh.n1 = transformNormal(in.to_object, sh.n1);
    sh.n2 = transformNormal(in.to_object, sh.n2);
}
inline constexpr uint32_t kInstanceRecordBytes = uint32_t(sizeof(InstanceRecord));
inline constexpr uint32_t kVertexRecordBytes = 48;   ///< vertex record read (bytes)
inline constexpr uint32_t kShadingRecordBytes = 64;  ///< shading record read (bytes)
inline constexpr uint32_t kMaterialRecordBytes = 64;  ///< material record read (bytes)
inline constexpr uint32_t kTextureHeaderBytes = 16;   ///< texture header read (bytes)
inline constexpr uint32_t kTexelBytes = 4;            ///< one texel read (bytes)

/// True when the shading record's material is read from memory (else: the default material).
inline bool readsMaterial(const ShadingFrame& f, const ShadingRecord& sh) {
    return sh.material < f.material_count;
}
inline uint64_t materialRecordAddr(const ShadingFrame& f, uint32_t material) {
    return f.materials_base + 64ull * material;
}
/// True when the material's diffuse texture is sampled (its header is read).
inline bool readsTexture(const ShadingFrame& f, const MaterialRecord& m) {
    return f.textures && m.diffuse_texture >= 0 && uint32_t(m.diffuse_texture) < f.texture_count;
}
inline uint64_t textureHeaderAddr(const ShadingFrame& f, const MaterialRecord& m) {
    return f.textures_base + 16ull * uint32_t(m.diffuse_texture);
}
/// True when the texture header describes texels to sample.
inline bool samplesTexels(const TextureRecord& h) {
    return int(h.width) > 0 && int(h.height) > 0;
}
/// The hit's texture coordinates.
inline glm::vec2 hitUv(const ShadingRecord& sh, const Hit& hit) {
    return (1.0f - hit.u - hit.v) * sh.uv0 + hit.u * sh.uv1 + hit.v * sh.uv2;
}
inline uint64_t texelAddr(const ShadingFrame& f, const TextureRecord& h, int x, int y) {
    return f.textures_base + h.texel_offset + 4ull * (uint64_t(y) * uint64_t(h.width) + uint64_t(x));
}

/// Light verdicts of a shaded node.
enum class LightState : uint8_t { Unused, Pending, Lit, Occluded };

/// What shading one hit lane computes.
struct LaneShade {
    glm::vec3 emission{0.0f};    ///< the material's emission
    float reflectivity = 0.0f;   ///< the material's reflectivity
    float transmission = 0.0f;   ///< the material's transmission
    bool head = false;           ///< head-light frame: direct light is head_direct
    glm::vec3 head_direct{0.0f};  ///< head-light direct radiance
    std::vector<glm::vec3> contrib;       ///< per light: irradiance * f (zero when Unused)
    std::vector<LightState> light_state;  ///< per light: Unused, Lit, or Pending (shadow ray)
    std::vector<Ray> shadow;              ///< per light: the shadow ray when Pending
    bool reflect = false;  ///< a reflection ray is spawned
    Ray reflection;        ///< the reflection ray when reflect
    bool refract = false;  ///< a refraction ray is spawned
    Ray refraction;        ///< the refraction ray when refract
};

/// Shade the hit `hit` of a ray of direction `d` at tree depth `depth` (primary = 1) with the
/// lane's records and albedo, as traceRadiance does.
inline void shadeLane(const ShadingFrame& frame, const TriangleRecord& tri,
                      const ShadingRecord& sh, const MaterialRecord& mat, const glm::vec3& albedo,
                      const Hit& hit, const glm::vec3& d, int depth, LaneShade& out) {
    const size_t n_lights = frame.lights.size();
    const NumberFormat* fmt = frame.test_format ? &*frame.test_format : nullptr;
    const glm::vec3 ng = glm::normalize(glm::cross(tri.v1 - tri.v0, tri.v2 - tri.v0));
    const bool entering = glm::dot(d, ng) < 0.0f;
    const glm::vec3 ng_f = entering ? ng : -ng;
    const glm::vec3 p = (1.0f - hit.u - hit.v) * tri.v0 + hit.u * tri.v1 + hit.v * tri.v2;
    const glm::vec3 ns = shadingNormal(sh.n0, sh.n1, sh.n2, hit.u, hit.v, ng_f);
    const glm::vec3 wo = -d;
    out.emission = mat.emission;
    out.reflectivity = mat.reflectivity;
    out.transmission = mat.transmission;
    out.head = false;
    out.contrib.clear();
    out.light_state.clear();
    out.shadow.clear();
    if (frame.head_light) {
        out.head = true;
        out.head_direct = headLightRadiance(ns, d, albedo, mat.specular, mat.shininess);
    } else {
        out.contrib.assign(n_lights, glm::vec3(0.0f));
        out.light_state.assign(n_lights, LightState::Unused);
        if (frame.shadows) out.shadow.resize(n_lights);
        const glm::vec3 shadow_org = offsetRayOrigin(p, ng_f, fmt);
        for (size_t l = 0; l < n_lights; ++l) {
            LightSample s = illuminate(frame.lights[l], p);
            if (!(s.irradiance.x > 0.0f || s.irradiance.y > 0.0f || s.irradiance.z > 0.0f))
                continue;
            if (!(glm::dot(ng_f, s.wi) > 0.0f)) continue;
            glm::vec3 f = lambertBlinnPhong(ns, s.wi, wo, albedo, mat.specular, mat.shininess);
            if (!(f.x > 0.0f || f.y > 0.0f || f.z > 0.0f)) continue;
            out.contrib[l] = s.irradiance * f;
            if (frame.shadows) {
                Ray& sr = out.shadow[l];
                sr.org = shadow_org;
                sr.dir = s.wi;
                sr.tmin = 0.0f;
                sr.tmax = s.distance;
                out.light_state[l] = LightState::Pending;
            } else {
                out.light_state[l] = LightState::Lit;
            }
        }
    }
    const bool can_spawn = depth < frame.max_depth;
    out.reflect = can_spawn && frame.reflection && mat.reflectivity > 0.0f;
    if (out.reflect) out.reflection = reflectionRay(p, d, ns, ng_f, fmt);
    out.refract = can_spawn && frame.refraction && mat.transmission > 0.0f;
    if (out.refract) out.refraction = refractionRay(p, d, ns, ng_f, entering, mat.ior, fmt);
}

}  // namespace rtsim::rgs
