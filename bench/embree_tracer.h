// The independent reference tracer: Intel Embree 3 over the same triangles as the golden
// model. Used to check the golden model's visibility (tests/embree_compare_test.cpp) and to
// put its speed in context (bench/golden_vs_embree.cpp). Nothing of the chip depends on it.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "datapath/affine_transform.h"
#include "datapath/ray.h"
#include "scene/scene.h"

// Opaque Embree handles, so that users of this header need not see <embree3/rtcore.h>.
struct RTCDeviceTy;
struct RTCSceneTy;

namespace rtsim {

/// Closest hit reported by Embree, in the golden model's terms.
struct EmbreeHit {
    float t = kInfinity;     ///< distance along the ray (in units of |dir|), +inf on a miss
    float u = 0.0f;          ///< barycentric weight of vertex 1 (Embree's convention = ours)
    float v = 0.0f;          ///< barycentric weight of vertex 2
    uint32_t prim = kNoHit;  ///< index into Scene::triangles, kNoHit on a miss
    glm::vec3 normal{0.0f};  ///< unit geometric normal as Embree computes it (sign arbitrary)

    bool valid() const { return prim != kNoHit; }
};

/// Number of rays of one Embree packet query (rtcIntersect16).
inline constexpr int kEmbreePacketSize = 16;

/// One Embree device and one scene holding Scene::triangles as a single triangle geometry
/// (primID = triangle index), built with RTC_BUILD_QUALITY_HIGH and RTC_SCENE_FLAG_ROBUST
/// (Embree's watertight-leaning mode, the closest match to the golden Watertight test).
/// Queries are const and thread-safe; the object is movable only by not being copied.
class EmbreeTracer {
  public:
    /// Builds the BVH now; throws std::runtime_error naming the Embree error if it fails.
    /// `instanced` with a scene that has instances: Embree's own two-level form instead, one
    /// scene per object under instance geometries (RTC_GEOMETRY_TYPE_INSTANCE, geomID =
    /// instance index, the float to_world transform); hits are reported in the flattened
    /// numbering (first_triangle + primID) with the normal taken to world space.
    explicit EmbreeTracer(const Scene& scene, bool instanced = false);
    ~EmbreeTracer();
    EmbreeTracer(const EmbreeTracer&) = delete;
    EmbreeTracer& operator=(const EmbreeTracer&) = delete;

    /// Closest hit in [ray.tmin, ray.tmax] by rtcIntersect1. Untraceable rays (see
    /// isTraceable) miss without reaching Embree, exactly as in the golden model, because
    /// Embree's behaviour on such rays is undefined.
    EmbreeHit intersect1(const Ray& ray) const;

    /// Closest hits of up to 16 rays by one rtcIntersect16 call. Lane i takes part if bit i
    /// of `active_mask` is set and rays[i] is traceable; every other lane of `hits` is a miss.
    void intersect16(const Ray rays[kEmbreePacketSize], uint32_t active_mask,
                     EmbreeHit hits[kEmbreePacketSize]) const;

    /// Wall time of filling Embree's buffers and committing the scene (the BVH build), s.
    double buildSeconds() const { return build_seconds_; }
    /// Number of triangles handed to Embree.
    uint64_t triangleCount() const { return triangles_; }

  private:
    struct InstanceInfo {
        uint32_t first_triangle;
        AffineTransform to_object;
    };
    /// A hit in the golden model's terms from Embree's instance and primitive ids.
    EmbreeHit hitOf(unsigned inst, unsigned prim, float t, float u, float v, float nx, float ny,
                    float nz) const;

    RTCDeviceTy* device_ = nullptr;
    RTCSceneTy* scene_ = nullptr;
    std::vector<RTCSceneTy*> objects_;      ///< instanced: one scene per object
    std::vector<InstanceInfo> instances_;   ///< instanced: by geomID
    double build_seconds_ = 0.0;
    uint64_t triangles_ = 0;
};

}  // namespace rtsim
