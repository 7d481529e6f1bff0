#include "bench/embree_tracer.h"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

namespace rtsim {

namespace {

const char* embreeErrorName(RTCError e) {
    switch (e) {
        case RTC_ERROR_NONE:
            return "none";
        case RTC_ERROR_UNKNOWN:
            return "unknown error";
        case RTC_ERROR_INVALID_ARGUMENT:
            return "invalid argument";
        case RTC_ERROR_INVALID_OPERATION:
            return "invalid operation";
        case RTC_ERROR_OUT_OF_MEMORY:
            return "out of memory";
        case RTC_ERROR_UNSUPPORTED_CPU:
            return "unsupported CPU";
        case RTC_ERROR_CANCELLED:
            return "cancelled";
    }
    return "?";
}

/// Throws if the device recorded an error since the last check; `what` names the step.
void checkDevice(RTCDevice device, const char* what) {
    RTCError e = rtcGetDeviceError(device);
    if (e != RTC_ERROR_NONE)
        throw std::runtime_error(std::string("Embree: ") + what + " failed: " + embreeErrorName(e));
}

glm::vec3 unitNormal(float x, float y, float z) {
    glm::vec3 n(x, y, z);
    float len = glm::length(n);
    return len > 0.0f ? n / len : n;
}

/// Commits one Embree scene holding `triangles` as one triangle geometry (primID = index):
/// unshared vertices (each Triangle owns its three), so Embree sees exactly the coordinates
/// the golden model's records are made from.
RTCScene triangleScene(RTCDevice device, const std::vector<Triangle>& triangles) {
    RTCScene scene = rtcNewScene(device);
    checkDevice(device, "rtcNewScene");
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    checkDevice(device, "rtcNewGeometry");
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    const size_t n = triangles.size();
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
    auto* indices = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), n));
    checkDevice(device, "rtcSetNewGeometryBuffer");
    for (size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k) {
            const glm::vec3& p = triangles[i].p[k];
            vertices[9 * i + 3 * k + 0] = p.x;
            vertices[9 * i + 3 * k + 1] = p.y;
            vertices[9 * i + 3 * k + 2] = p.z;
            indices[3 * i + k] = uint32_t(3 * i + k);
        }
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene);
    checkDevice(device, "rtcCommitScene");
    return scene;
}

}  // namespace

EmbreeTracer::EmbreeTracer(const Scene& scene, bool instanced)
    : triangles_(scene.triangles.size()) {
    device_ = rtcNewDevice(nullptr);
    if (!device_)
        throw std::runtime_error(std::string("Embree: rtcNewDevice failed: ") +
                                 embreeErrorName(rtcGetDeviceError(nullptr)));
    try {
        auto start = std::chrono::steady_clock::now();
        if (!instanced || scene.instances.empty()) {
            scene_ = triangleScene(device_, scene.triangles);
        } else {
            for (const SceneObject& o : scene.objects)
                objects_.push_back(triangleScene(device_, o.triangles));
            scene_ = rtcNewScene(device_);
            checkDevice(device_, "rtcNewScene");
            rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
            rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
            for (size_t i = 0; i < scene.instances.size(); ++i) {
                const SceneInstance& in = scene.instances[i];
                RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
                checkDevice(device_, "rtcNewGeometry(instance)");
                rtcSetGeometryInstancedScene(geom, objects_[in.object]);
                rtcSetGeometryTransform(geom, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, &in.to_world.m[0][0]);
                rtcCommitGeometry(geom);
                rtcAttachGeometryByID(scene_, geom, unsigned(i));
                rtcReleaseGeometry(geom);
                instances_.push_back({in.first_triangle, in.to_object});
            }
            rtcCommitScene(scene_);
            checkDevice(device_, "rtcCommitScene");
        }
        build_seconds_ =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    } catch (...) {
        if (scene_) rtcReleaseScene(scene_);
        for (RTCScene o : objects_) rtcReleaseScene(o);
        rtcReleaseDevice(device_);
        throw;
    }
}

EmbreeHit EmbreeTracer::hitOf(unsigned inst, unsigned prim, float t, float u, float v, float nx,
                              float ny, float nz) const {
    EmbreeHit h;
    h.t = t;
    h.u = u;
    h.v = v;
    glm::vec3 n(nx, ny, nz);
    if (instances_.empty() || inst == RTC_INVALID_GEOMETRY_ID) {
        h.prim = prim;
    } else {
        // An instance's hit: the primitive of its object, the normal in object space.
        h.prim = instances_[inst].first_triangle + prim;
        n = transformNormal(instances_[inst].to_object, n);
    }
    h.normal = unitNormal(n.x, n.y, n.z);
    return h;
}

EmbreeTracer::~EmbreeTracer() {
    if (scene_) rtcReleaseScene(scene_);
    for (RTCScene o : objects_) rtcReleaseScene(o);
    if (device_) rtcReleaseDevice(device_);
}

EmbreeHit EmbreeTracer::intersect1(const Ray& ray) const {
    EmbreeHit out;
    if (!isTraceable(ray)) return out;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray.org_x = ray.org.x;
    rh.ray.org_y = ray.org.y;
    rh.ray.org_z = ray.org.z;
    rh.ray.dir_x = ray.dir.x;
    rh.ray.dir_y = ray.dir.y;
    rh.ray.dir_z = ray.dir.z;
    rh.ray.tnear = ray.tmin;
    rh.ray.tfar = ray.tmax;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
    return hitOf(rh.hit.instID[0], rh.hit.primID, rh.ray.tfar, rh.hit.u, rh.hit.v, rh.hit.Ng_x,
                 rh.hit.Ng_y, rh.hit.Ng_z);
}

void EmbreeTracer::intersect16(const Ray rays[kEmbreePacketSize], uint32_t active_mask,
                               EmbreeHit hits[kEmbreePacketSize]) const {
    static_assert(kEmbreePacketSize == 16, "rtcIntersect16 takes 16 lanes");
    alignas(64) int valid[kEmbreePacketSize];
    RTCRayHit16 rh;  // RTC_ALIGN(64) by declaration
    bool any = false;
    for (int i = 0; i < kEmbreePacketSize; ++i) {
        const Ray& r = rays[i];
        bool on = ((active_mask >> i) & 1u) != 0 && isTraceable(r);
        valid[i] = on ? -1 : 0;
        any = any || on;
        // Inactive lanes still get finite values: Embree reads whole SIMD vectors.
        rh.ray.org_x[i] = on ? r.org.x : 0.0f;
        rh.ray.org_y[i] = on ? r.org.y : 0.0f;
        rh.ray.org_z[i] = on ? r.org.z : 0.0f;
        rh.ray.dir_x[i] = on ? r.dir.x : 0.0f;
        rh.ray.dir_y[i] = on ? r.dir.y : 0.0f;
        rh.ray.dir_z[i] = on ? r.dir.z : 1.0f;
        rh.ray.tnear[i] = on ? r.tmin : 0.0f;
        rh.ray.tfar[i] = on ? r.tmax : 0.0f;
        rh.ray.time[i] = 0.0f;
        rh.ray.mask[i] = 0xFFFFFFFFu;
        rh.ray.id[i] = unsigned(i);
        rh.ray.flags[i] = 0;
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    if (any) {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        rtcIntersect16(valid, scene_, &context, &rh);
    }
    for (int i = 0; i < kEmbreePacketSize; ++i) {
        EmbreeHit& h = hits[i];
        h = EmbreeHit{};
        if (valid[i] == 0 || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
        h = hitOf(rh.hit.instID[0][i], rh.hit.primID[i], rh.ray.tfar[i], rh.hit.u[i],
                  rh.hit.v[i], rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]);
    }
}

}  // namespace rtsim
