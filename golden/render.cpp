// renderGolden: the Whitted ray tree over GoldenTracer, tiled over threads.
//
// Choices beyond golden/tracer.h and datapath/shading.h:
//  - The head-light shines along every ray of the tree (primary and secondary), from the
//    ray's origin, without shadow rays.
//  - A light is evaluated only if it lies on the facing side of the geometric normal (and of
//    the shading normal); then one shadow ray per light is traced (and counted) if
//    effects.shadows, from the hit point offset along the facing geometric normal.
//  - A refraction ray that meets total internal reflection is reflected instead; it is still
//    counted as a refraction ray (the transmitted share of the tree spawned it).
//  - Entering vs leaving a transmissive surface follows the triangle's winding (the ray meets
//    the side its geometric normal points to: entering, eta = 1 / ior).
//  - A triangle whose material index is out of range shades with the default Material.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "datapath/ray_offset.h"
#include "datapath/secondary_rays.h"
#include "datapath/shading.h"
#include "datapath/texture_sample.h"
#include "golden/tracer.h"
#include "scene/shading_lights.h"

namespace rtsim {
namespace {

/// Everything the ray tree reads, fixed for the frame.
struct FrameContext {
    const GoldenTracer& tracer;
    const Scene& scene;
    const Effects& effects;
    int max_depth = 1;
    std::vector<ShadingLight> lights;
    /// The intersection format when the tracer computes in formats (secondary-ray offsets).
    const NumberFormat* test_format = nullptr;
};

/// Trace time of one ray kind on one thread, measured by sampling: of the kind's traced rays,
/// the 1st, (kTimingStride+1)-th, (2*kTimingStride+1)-th, ... are timed with steady_clock,
/// and the total is estimated as the sampled time times traced / sampled. Two clock reads for
/// every ray (tens of nanoseconds) are a visible share of a primary ray's trace time; timing
/// one ray in kTimingStride cuts that cost by the stride. The result is an estimate.
/// The sample is deterministic (every kTimingStride-th ray in each thread's tracing order, so
/// it spans the whole frame), and a kind with any traced ray has at least one timed ray.
inline constexpr uint64_t kTimingStride = 16;

struct KindTimer {
    uint64_t traced = 0;           ///< rays of the kind traced by this thread
    uint64_t sampled = 0;          ///< of which timed
    double sampled_seconds = 0.0;  ///< time of the timed ones

    /// The estimated time of all `traced` rays.
    double estimate() const {
        return sampled == 0 ? 0.0 : sampled_seconds * (double(traced) / double(sampled));
    }
};

/// Per-thread tallies, summed after the join (integers: the sum is order-independent).
struct ThreadTally {
    RayCounts rays;
    TraceCounters counters;
    KindTimer primary, shadow, reflection, refraction;

    RayTimes seconds() const {
        RayTimes t;
        t.primary = primary.estimate();
        t.shadow = shadow.estimate();
        t.reflection = reflection.estimate();
        t.refraction = refraction.estimate();
        return t;
    }
};

/// Runs `trace`, which traces `rays` rays of `timer`'s kind at once (1, or a packet), timing
/// it if one of them is a sampled ray (see KindTimer): the batch holding the 1st,
/// (kTimingStride+1)-th, ... ray of the kind is timed, and counts as `rays` sampled rays.
template <class Fn>
auto timed(KindTimer& timer, Fn&& trace, uint64_t rays = 1) {
    const uint64_t first = timer.traced;
    timer.traced += rays;
    const uint64_t last = timer.traced - 1;
    if ((last / kTimingStride) * kTimingStride < first) return trace();
    const auto t0 = std::chrono::steady_clock::now();
    auto result = trace();
    timer.sampled_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    timer.sampled += rays;
    return result;
}

/// The kind of a secondary ray (its trace-time accumulator).
enum class RayKind { Reflection, Refraction };

glm::vec3 diffuseAlbedo(const FrameContext& ctx, const Material& m, const Triangle& tri, float u,
                        float v) {
    if (!ctx.effects.textures || m.diffuse_texture < 0 ||
        size_t(m.diffuse_texture) >= ctx.scene.textures.size())
        return m.diffuse;
    const Texture& tex = ctx.scene.textures[size_t(m.diffuse_texture)];
    if (tex.width <= 0 || tex.height <= 0 ||
        tex.rgba8.size() < size_t(tex.width) * size_t(tex.height) * 4)
        return m.diffuse;
    glm::vec2 uv = (1.0f - u - v) * tri.uv[0] + u * tri.uv[1] + v * tri.uv[2];
    glm::vec4 texel = sampleBilinear(tex.width, tex.height, uv, [&](int x, int y) {
        const uint8_t* p = &tex.rgba8[(size_t(y) * size_t(tex.width) + size_t(x)) * 4];
        return std::array<uint8_t, 4>{p[0], p[1], p[2], p[3]};
    });
    return m.diffuse * glm::vec3(texel);
}

glm::vec3 traceRadiance(const FrameContext& ctx, const Ray& ray, int depth, RayKind kind,
                        ThreadTally& tally);

/// Radiance along `ray` (unit direction) that met `hit`, the ray being at depth `depth` of the
/// tree (primary = 1): the shading, with the shadow and secondary rays it spawns.
glm::vec3 shadeHit(const FrameContext& ctx, const Ray& ray, const Hit& hit, int depth,
                   ThreadTally& tally) {
    if (!hit.valid()) return missRadiance(ctx.scene.background);

    static const Material kDefaultMaterial;
    const Triangle& tri = ctx.scene.triangles[hit.prim];
    const Material& mat = tri.material < ctx.scene.materials.size()
                              ? ctx.scene.materials[tri.material]
                              : kDefaultMaterial;
    const glm::vec3 d = ray.dir;
    const glm::vec3 ng = glm::normalize(glm::cross(tri.p[1] - tri.p[0], tri.p[2] - tri.p[0]));
    const bool entering = glm::dot(d, ng) < 0.0f;
    const glm::vec3 ng_f = entering ? ng : -ng;
    const glm::vec3 p = (1.0f - hit.u - hit.v) * tri.p[0] + hit.u * tri.p[1] + hit.v * tri.p[2];
    const glm::vec3 ns = shadingNormal(tri.n[0], tri.n[1], tri.n[2], hit.u, hit.v, ng_f);
    const glm::vec3 wo = -d;
    const glm::vec3 albedo = diffuseAlbedo(ctx, mat, tri, hit.u, hit.v);

    glm::vec3 direct(0.0f);
    if (ctx.effects.head_light) {
        direct = headLightRadiance(ns, d, albedo, mat.specular, mat.shininess);
    } else {
        const glm::vec3 shadow_org = offsetRayOrigin(p, ng_f, ctx.test_format);
        for (const ShadingLight& light : ctx.lights) {
            LightSample s = illuminate(light, p);
            if (!(s.irradiance.x > 0.0f || s.irradiance.y > 0.0f || s.irradiance.z > 0.0f))
                continue;
            // A light behind the surface (geometrically) cannot reach the facing side.
            if (!(glm::dot(ng_f, s.wi) > 0.0f)) continue;
            glm::vec3 f = lambertBlinnPhong(ns, s.wi, wo, albedo, mat.specular, mat.shininess);
            if (!(f.x > 0.0f || f.y > 0.0f || f.z > 0.0f)) continue;
            if (ctx.effects.shadows) {
                Ray shadow;
                shadow.org = shadow_org;
                shadow.dir = s.wi;
                shadow.tmin = 0.0f;
                shadow.tmax = s.distance;
                ++tally.rays.shadow;
                if (timed(tally.shadow,
                          [&] { return ctx.tracer.occluded(shadow, &tally.counters); }))
                    continue;
            }
            direct += s.irradiance * f;
        }
    }

    glm::vec3 reflected(0.0f), refracted(0.0f);
    const bool can_spawn = depth < ctx.max_depth;
    if (can_spawn && ctx.effects.reflection && mat.reflectivity > 0.0f) {
        const Ray r = reflectionRay(p, d, ns, ng_f, ctx.test_format);
        ++tally.rays.reflection;
        reflected = traceRadiance(ctx, r, depth + 1, RayKind::Reflection, tally);
    }
    if (can_spawn && ctx.effects.refraction && mat.transmission > 0.0f) {
        const Ray r = refractionRay(p, d, ns, ng_f, entering, mat.ior, ctx.test_format);
        ++tally.rays.refraction;
        refracted = traceRadiance(ctx, r, depth + 1, RayKind::Refraction, tally);
    }
    return combineRadiance(mat.emission, direct, mat.reflectivity, mat.transmission, reflected,
                           refracted);
}

/// Radiance along the secondary ray `ray` of kind `kind` at depth `depth`: trace, then shade.
glm::vec3 traceRadiance(const FrameContext& ctx, const Ray& ray, int depth, RayKind kind,
                        ThreadTally& tally) {
    KindTimer& kind_timer = kind == RayKind::Reflection ? tally.reflection : tally.refraction;
    const Hit hit = timed(kind_timer, [&] { return ctx.tracer.intersect(ray, &tally.counters); });
    return shadeHit(ctx, ray, hit, depth, tally);
}

}  // namespace

GoldenImage renderGolden(const Scene& scene, const KdTree& tree, const Camera& camera,
                         const Effects& effects, const GoldenOptions& options) {
    GoldenTracer tracer(scene, tree, options.test, options.formats);
    FrameContext ctx{
        tracer, scene, effects, std::max(1, std::min(options.max_depth, effects.max_depth)), {}};
    for (const Light& l : scene.lights) ctx.lights.push_back(toShadingLight(l));
    if (options.formats) ctx.test_format = &options.formats->intersection;

    GoldenImage img;
    img.width = std::max(0, camera.width);
    img.height = std::max(0, camera.height);
    const size_t pixels = size_t(img.width) * size_t(img.height);
    img.rgb.assign(pixels, glm::vec3(0.0f));
    if (options.aov) {
        img.z.assign(pixels, kInfinity);
        img.normal.assign(pixels, glm::vec3(0.0f));
        img.primid.assign(pixels, kNoHit);
    }
    if (options.work) img.work.assign(pixels, 0);
    const CameraBasis basis = makeCameraBasis(camera);
    const int tile = std::max(1, options.tile_size);
    const int tiles_x = (img.width + tile - 1) / tile;
    const int tiles_y = (img.height + tile - 1) / tile;
    const int tiles = tiles_x * tiles_y;
    int threads = options.threads > 0 ? options.threads : int(std::thread::hardware_concurrency());
    threads = std::max(1, std::min(threads, std::max(1, tiles)));
    img.threads_used = threads;

    std::vector<ThreadTally> tallies(static_cast<size_t>(threads));
    std::atomic<int> next_tile{0};
    std::atomic<int> tiles_done{0};
    std::mutex mutex;
    std::condition_variable done_cv;

    // A tile's primary rays go in blocks of kPacketWidth x kPacketHeight pixels, one packet
    // query each (GoldenTracer::intersectPacket: each ray's hit and counters as if traced
    // alone); each pixel's hit is then shaded on its own.
    constexpr int kPw = GoldenTracer::kPacketWidth, kPh = GoldenTracer::kPacketHeight;
    auto renderTile = [&](int t, ThreadTally& tally) {
        const int x0 = (t % tiles_x) * tile, y0 = (t / tiles_x) * tile;
        const int x1 = std::min(img.width, x0 + tile), y1 = std::min(img.height, y0 + tile);
        for (int qy = y0; qy < y1; qy += kPh)
            for (int qx = x0; qx < x1; qx += kPw) {
                Ray rays[GoldenTracer::kPacketLanes];
                Hit hits[GoldenTracer::kPacketLanes];
                TraceCounters lane_work[GoldenTracer::kPacketLanes];
                size_t pixel[GoldenTracer::kPacketLanes] = {};
                uint32_t lanes = 0;
                for (int l = 0; l < GoldenTracer::kPacketLanes; ++l) {
                    const int x = qx + l % kPw, y = qy + l / kPw;
                    if (x >= x1 || y >= y1) continue;
                    pixel[l] = size_t(y) * size_t(img.width) + size_t(x);
                    rays[l] = primaryRay(basis, x, y);
                    lanes |= 1u << l;
                }
                const uint64_t quad_rays = uint64_t(__builtin_popcount(lanes));
                tally.rays.primary += quad_rays;
                timed(
                    tally.primary,
                    [&] {
                        ctx.tracer.intersectPacket(rays, lanes, hits, lane_work);
                        return 0;
                    },
                    quad_rays);
                for (int l = 0; l < GoldenTracer::kPacketLanes; ++l) {
                    if (!(lanes >> l & 1u)) continue;
                    const size_t i = pixel[l];
                    const Hit& hit = hits[l];
                    tally.counters += lane_work[l];
                    const TraceCounters before = tally.counters;
                    img.rgb[i] = shadeHit(ctx, rays[l], hit, 1, tally);
                    if (options.work) {
                        const TraceCounters& w = lane_work[l];
                        img.work[i] = uint32_t(
                            w.traversal_steps + w.leaves_visited + w.intersection_tests +
                            (tally.counters.traversal_steps - before.traversal_steps) +
                            (tally.counters.leaves_visited - before.leaves_visited) +
                            (tally.counters.intersection_tests - before.intersection_tests));
                    }
                    if (options.aov && hit.valid()) {
                        const Triangle& tri = scene.triangles[hit.prim];
                        img.z[i] = hit.t;
                        img.normal[i] =
                            glm::normalize(glm::cross(tri.p[1] - tri.p[0], tri.p[2] - tri.p[0]));
                        img.primid[i] = hit.prim;
                    }
                }
            }
    };
    auto worker = [&](int w) {
        for (int t = next_tile++; t < tiles; t = next_tile++) {
            renderTile(t, tallies[size_t(w)]);
            if (++tiles_done == tiles) {
                std::lock_guard<std::mutex> lock(mutex);
                done_cv.notify_all();
            }
        }
    };

    const auto start = std::chrono::steady_clock::now();
    std::vector<std::thread> pool;
    pool.reserve(size_t(threads));
    for (int w = 0; w < threads; ++w) pool.emplace_back(worker, w);
    {
        std::unique_lock<std::mutex> lock(mutex);
        while (tiles_done.load() < tiles) {
            done_cv.wait_for(lock, std::chrono::milliseconds(100));
            if (options.progress && tiles_done.load() < tiles) {
                lock.unlock();
                options.progress(double(tiles_done.load()) / double(tiles));
                lock.lock();
            }
        }
    }
    for (std::thread& th : pool) th.join();
    img.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (options.progress) options.progress(1.0);

    for (const ThreadTally& t : tallies) {
        img.rays += t.rays;
        img.counters += t.counters;
        img.trace_seconds += t.seconds();
    }
    return img;
}

}  // namespace rtsim
