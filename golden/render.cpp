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
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "datapath/ray_offset.h"
#include "datapath/secondary_rays.h"
#include "datapath/shading.h"
#include "datapath/texture_sample.h"
#include "golden/packet_footprint.h"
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
/// the 1st, (kTimingStride+1)-th, (2*kTimingStride+1)-th, ... are timed with steady_clock
/// (with the whole packet query when they are traced in a packet, which then counts as that
/// many sampled rays), and the total is estimated as the sampled time times traced / sampled.
/// Two clock reads for every ray (tens of nanoseconds) are a visible share of a primary ray's
/// trace time; timing one ray in kTimingStride cuts that cost by the stride. The result is an
/// estimate.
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
    /// GoldenOptions::chip_packet_side: the chip packets' work of the thread's tile
    std::optional<PacketFootprint> footprint;
    std::vector<KdNodeVisit> visits;  ///< scratch of the packet queries' node visits
    /// With the footprint: the pixel whose ray tree is being traced, and the path through it
    /// of the ray being traced (PacketFootprint::childPath).
    int pixel_x = 0, pixel_y = 0;
    uint64_t path = PacketFootprint::kPrimaryPath;

    /// With the footprint: the scratch for the next query's visits, cleared (else null).
    std::vector<KdNodeVisit>* startRecord() {
        if (!footprint) return nullptr;
        visits.clear();
        return &visits;
    }
    /// With the footprint: the query's visits, of the rays of `ray_path` and `light`
    /// (PacketFootprint::add) whose lane l is pixel (x + l % 4, y + l / 4), to it.
    void endRecord(uint64_t ray_path, uint32_t light, int x, int y) {
        if (footprint) footprint->add(ray_path, light, x, y, visits);
    }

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

/// Runs the packet query `trace` of the rays `lanes` of one kind: counts them in `rays` and
/// times the query as `timed` does (one batch of that many rays).
template <class Fn>
void timedPacket(uint64_t& rays, KindTimer& timer, uint32_t lanes, Fn&& trace) {
    const uint64_t n = uint64_t(__builtin_popcount(lanes));
    rays += n;
    timed(
        timer,
        [&] {
            trace();
            return 0;
        },
        n);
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

/// A ray of the tree traced alone (a secondary ray, or a shadow ray of one, towards light
/// `light` - 1), its work added to tally.counters; kAnyHit: whether it is occluded (the hit's
/// validity). With the thread's footprint, its node visits go to the footprint as the pixel's
/// rays of tally.path and `light`.
template <bool kAnyHit>
Hit traceOne(const FrameContext& ctx, const Ray& ray, uint32_t light, ThreadTally& tally) {
    std::vector<KdNodeVisit>* visits = tally.startRecord();
    Hit hit;
    if constexpr (kAnyHit) {
        if (ctx.tracer.occluded(ray, &tally.counters, visits)) hit.prim = 0;  // valid: occluded
    } else {
        hit = ctx.tracer.intersect(ray, &tally.counters, visits);
    }
    tally.endRecord(tally.path, light, tally.pixel_x, tally.pixel_y);
    return hit;
}

/// What the shading of a hit reads of the surface: the material, the facing geometric normal,
/// the point, the shading normal and the albedo there.
struct Surface {
    const Material* mat = nullptr;
    glm::vec3 d{0.0f};     ///< the ray's direction
    glm::vec3 ng_f{0.0f};  ///< geometric normal, facing the ray
    glm::vec3 p{0.0f};
    glm::vec3 ns{0.0f};
    glm::vec3 wo{0.0f};
    glm::vec3 albedo{0.0f};
    bool entering = false;  ///< the ray meets the side the geometric normal points to
};

/// The surface `ray` met at `hit` (a valid hit).
Surface surfaceAt(const FrameContext& ctx, const Ray& ray, const Hit& hit) {
    static const Material kDefaultMaterial;
    // A two-level tracer's hit is on its instance's object triangle, taken to world space
    // here (the transformation unit's shading job); a flattened scene's triangle is as stored.
    Triangle instanced;
    const Triangle& tri = ctx.tracer.instanced()
                              ? (instanced = ctx.tracer.worldTriangle(hit.prim))
                              : ctx.scene.triangles[hit.prim];
    Surface s;
    s.mat = tri.material < ctx.scene.materials.size() ? &ctx.scene.materials[tri.material]
                                                      : &kDefaultMaterial;
    s.d = ray.dir;
    const glm::vec3 ng = glm::normalize(glm::cross(tri.p[1] - tri.p[0], tri.p[2] - tri.p[0]));
    s.entering = glm::dot(s.d, ng) < 0.0f;
    s.ng_f = s.entering ? ng : -ng;
    s.p = (1.0f - hit.u - hit.v) * tri.p[0] + hit.u * tri.p[1] + hit.v * tri.p[2];
    s.ns = shadingNormal(tri.n[0], tri.n[1], tri.n[2], hit.u, hit.v, s.ng_f);
    s.wo = -s.d;
    s.albedo = diffuseAlbedo(ctx, *s.mat, tri, hit.u, hit.v);
    return s;
}

/// What one light adds at a surface: `value` (irradiance times the BRDF) if the light can
/// reach the facing side with a non-zero contribution, and then the shadow ray that decides
/// whether it does (traced when effects.shadows).
struct LightTerm {
    bool reaches = false;
    glm::vec3 value{0.0f};
    Ray shadow;
};

LightTerm lightTerm(const Surface& s, const ShadingLight& light, const glm::vec3& shadow_org) {
    LightTerm t;
    const LightSample ls = illuminate(light, s.p);
    if (!(ls.irradiance.x > 0.0f || ls.irradiance.y > 0.0f || ls.irradiance.z > 0.0f)) return t;
    // A light behind the surface (geometrically) cannot reach the facing side.
    if (!(glm::dot(s.ng_f, ls.wi) > 0.0f)) return t;
    const glm::vec3 f =
        lambertBlinnPhong(s.ns, ls.wi, s.wo, s.albedo, s.mat->specular, s.mat->shininess);
    if (!(f.x > 0.0f || f.y > 0.0f || f.z > 0.0f)) return t;
    t.reaches = true;
    t.value = ls.irradiance * f;
    t.shadow.org = shadow_org;
    t.shadow.dir = ls.wi;
    t.shadow.tmin = 0.0f;
    t.shadow.tmax = ls.distance;
    return t;
}

/// The radiance of surface `s` at depth `depth` given its direct light: the reflection and
/// refraction rays it spawns, traced and shaded, combined with emission and `direct`.
glm::vec3 finishRadiance(const FrameContext& ctx, const Surface& s, const glm::vec3& direct,
                         int depth, ThreadTally& tally) {
    const Material& mat = *s.mat;
    glm::vec3 reflected(0.0f), refracted(0.0f);
    const bool can_spawn = depth < ctx.max_depth;
    if (can_spawn && ctx.effects.reflection && mat.reflectivity > 0.0f) {
        const Ray r = reflectionRay(s.p, s.d, s.ns, s.ng_f, ctx.test_format);
        ++tally.rays.reflection;
        const uint64_t parent = tally.path;
        tally.path = PacketFootprint::childPath(parent, 1);
        reflected = traceRadiance(ctx, r, depth + 1, RayKind::Reflection, tally);
        tally.path = parent;
    }
    if (can_spawn && ctx.effects.refraction && mat.transmission > 0.0f) {
        const Ray r = refractionRay(s.p, s.d, s.ns, s.ng_f, s.entering, mat.ior, ctx.test_format);
        ++tally.rays.refraction;
        const uint64_t parent = tally.path;
        tally.path = PacketFootprint::childPath(parent, 2);
        refracted = traceRadiance(ctx, r, depth + 1, RayKind::Refraction, tally);
        tally.path = parent;
    }
    return combineRadiance(mat.emission, direct, mat.reflectivity, mat.transmission, reflected,
                           refracted);
}

/// Radiance along `ray` (unit direction) that met `hit`, the ray being at depth `depth` of the
/// tree (primary = 1): the shading, with the shadow and secondary rays it spawns.
glm::vec3 shadeHit(const FrameContext& ctx, const Ray& ray, const Hit& hit, int depth,
                   ThreadTally& tally) {
    if (!hit.valid()) return missRadiance(ctx.scene.background);
    const Surface s = surfaceAt(ctx, ray, hit);
    glm::vec3 direct(0.0f);
    if (ctx.effects.head_light) {
        direct = headLightRadiance(s.ns, s.d, s.albedo, s.mat->specular, s.mat->shininess);
    } else {
        const glm::vec3 shadow_org = offsetRayOrigin(s.p, s.ng_f, ctx.test_format);
        for (size_t light_index = 0; light_index < ctx.lights.size(); ++light_index) {
            const LightTerm t = lightTerm(s, ctx.lights[light_index], shadow_org);
            if (!t.reaches) continue;
            if (ctx.effects.shadows) {
                ++tally.rays.shadow;
                if (timed(tally.shadow, [&] {
                        return traceOne<true>(ctx, t.shadow, 1 + uint32_t(light_index), tally)
                            .valid();
                    }))
                    continue;
            }
            direct += t.value;
        }
    }
    return finishRadiance(ctx, s, direct, depth, tally);
}

/// Lanes of the golden tracer's packet queries (a tile's primary rays go in blocks of this many).
constexpr int kLanes = GoldenTracer::kPacketLanes;

/// shadeHit of the primary rays of a packet (the lanes `lanes`, with hits `hits`), written to
/// rgb[l]: each pixel's shadow rays towards one light go as one packet query
/// (occludedPacket), so a lane's shading and its counts are shadeHit's. Lane l's primary and
/// shadow work is added to lane_work[l] (not to tally.counters); its secondary rays' work goes
/// to tally.counters, and secondary_work[l] gains its work (TraceCounters::work). If
/// `packet_share` is not null, packet_share[l] gains lane l's share of each shadow packet's
/// lock-step work (GoldenTracer::occludedPacket's packet_work, split evenly among its lanes).
/// Lane l is pixel (qx + l % kPacketWidth, qy + l / kPacketWidth) (the thread's footprint's).
void shadePrimaryPacket(const FrameContext& ctx, const Ray* rays, const Hit* hits,
                        uint32_t lanes, ThreadTally& tally, TraceCounters* lane_work,
                        uint64_t* secondary_work, double* packet_share, int qx, int qy,
                        glm::vec3* rgb) {
    Surface surf[kLanes];
    glm::vec3 direct[kLanes];
    glm::vec3 shadow_org[kLanes];
    uint32_t shaded = 0;
    for (int l = 0; l < kLanes; ++l) {
        if (!(lanes >> l & 1u)) continue;
        if (!hits[l].valid()) {
            rgb[l] = missRadiance(ctx.scene.background);
            continue;
        }
        shaded |= 1u << l;
        surf[l] = surfaceAt(ctx, rays[l], hits[l]);
        direct[l] = glm::vec3(0.0f);
        if (ctx.effects.head_light)
            direct[l] = headLightRadiance(surf[l].ns, surf[l].d, surf[l].albedo,
                                          surf[l].mat->specular, surf[l].mat->shininess);
        else
            shadow_org[l] = offsetRayOrigin(surf[l].p, surf[l].ng_f, ctx.test_format);
    }
    if (!ctx.effects.head_light) {
        for (size_t light_index = 0; light_index < ctx.lights.size(); ++light_index) {
            const ShadingLight& light = ctx.lights[light_index];
            LightTerm t[kLanes];
            uint32_t reach = 0;
            for (int l = 0; l < kLanes; ++l)
                if (shaded >> l & 1u) {
                    t[l] = lightTerm(surf[l], light, shadow_org[l]);
                    if (t[l].reaches) reach |= 1u << l;
                }
            if (ctx.effects.shadows && reach) {
                Ray shadow[kLanes];
                bool occluded[kLanes] = {};
                TraceCounters work[kLanes], packet_work;
                for (int l = 0; l < kLanes; ++l)
                    if (reach >> l & 1u) shadow[l] = t[l].shadow;
                std::vector<KdNodeVisit>* visits = tally.startRecord();
                timedPacket(tally.rays.shadow, tally.shadow, reach, [&] {
                    ctx.tracer.occludedPacket(shadow, reach, occluded, work,
                                              packet_share ? &packet_work : nullptr, visits);
                });
                tally.endRecord(PacketFootprint::kPrimaryPath, 1 + uint32_t(light_index), qx, qy);
                if (packet_share) {
                    const double share = double(packet_work.work()) / __builtin_popcount(reach);
                    for (int l = 0; l < kLanes; ++l)
                        if (reach >> l & 1u) packet_share[l] += share;
                }
                for (int l = 0; l < kLanes; ++l)
                    if (reach >> l & 1u) {
                        lane_work[l] += work[l];
                        if (occluded[l]) reach &= ~(1u << l);
                    }
            }
            for (int l = 0; l < kLanes; ++l)
                if (reach >> l & 1u) direct[l] += t[l].value;
        }
    }
    for (int l = 0; l < kLanes; ++l) {
        if (!(shaded >> l & 1u)) continue;
        const uint64_t before = tally.counters.work();
        if (tally.footprint) {
            tally.pixel_x = qx + l % GoldenTracer::kPacketWidth;
            tally.pixel_y = qy + l / GoldenTracer::kPacketWidth;
            tally.path = PacketFootprint::kPrimaryPath;
        }
        rgb[l] = finishRadiance(ctx, surf[l], direct[l], 1, tally);
        secondary_work[l] += tally.counters.work() - before;
    }
}

/// Radiance along the secondary ray `ray` of kind `kind` at depth `depth`: trace, then shade.
glm::vec3 traceRadiance(const FrameContext& ctx, const Ray& ray, int depth, RayKind kind,
                        ThreadTally& tally) {
    KindTimer& kind_timer = kind == RayKind::Reflection ? tally.reflection : tally.refraction;
    const Hit hit = timed(kind_timer, [&] { return traceOne<false>(ctx, ray, 0, tally); });
    return shadeHit(ctx, ray, hit, depth, tally);
}

/// The frame through `tracer` (single- or two-level).
GoldenImage renderWith(const GoldenTracer& tracer, const Camera& camera, const Effects& effects,
                       const GoldenOptions& options) {
    const Scene& scene = tracer.scene();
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
    if (options.work) {
        img.work.assign(pixels, 0);
        img.packet_work.assign(pixels, 0.0f);
        if (options.chip_packet_side > 0) {
            img.chip_packet_work.assign(pixels, 0.0f);
            const size_t side = size_t(options.chip_packet_side);
            img.chip_tile_nodes.assign(((size_t(img.width) + side - 1) / side) *
                                           ((size_t(img.height) + side - 1) / side),
                                       {});
        }
    }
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
    // alone), and so do the block's shadow rays towards each light (shadePrimaryPacket);
    // reflection and refraction rays, and their shadow rays, are traced one by one.
    constexpr int kPw = GoldenTracer::kPacketWidth, kPh = GoldenTracer::kPacketHeight;
    const bool footprints = options.work && options.chip_packet_side > 0;
    if (footprints && tile % options.chip_packet_side != 0)
        throw std::invalid_argument("golden: chip packets of side " +
                                    std::to_string(options.chip_packet_side) +
                                    " do not divide tiles of " + std::to_string(tile));
    auto renderTile = [&](int t, ThreadTally& tally) {
        const int x0 = (t % tiles_x) * tile, y0 = (t / tiles_x) * tile;
        const int x1 = std::min(img.width, x0 + tile), y1 = std::min(img.height, y0 + tile);
        if (footprints) {
            if (!tally.footprint)
                tally.footprint.emplace(options.chip_packet_side, options.chip_test_lanes);
            tally.footprint->beginTile(x0, y0, x1, y1);
        }
        for (int qy = y0; qy < y1; qy += kPh)
            for (int qx = x0; qx < x1; qx += kPw) {
                Ray rays[kLanes];
                Hit hits[kLanes];
                TraceCounters lane_work[kLanes];
                size_t pixel[kLanes] = {};
                uint32_t lanes = 0;
                for (int l = 0; l < kLanes; ++l) {
                    const int x = qx + l % kPw, y = qy + l / kPw;
                    if (x >= x1 || y >= y1) continue;
                    pixel[l] = size_t(y) * size_t(img.width) + size_t(x);
                    rays[l] = primaryRay(basis, x, y);
                    lanes |= 1u << l;
                }
                TraceCounters packet_work;
                std::vector<KdNodeVisit>* visits = tally.startRecord();
                timedPacket(tally.rays.primary, tally.primary, lanes, [&] {
                    ctx.tracer.intersectPacket(rays, lanes, hits, lane_work,
                                               options.work ? &packet_work : nullptr, visits);
                });
                tally.endRecord(PacketFootprint::kPrimaryPath, 0, qx, qy);
                glm::vec3 rgb[kLanes];
                uint64_t secondary_work[kLanes] = {};
                double packet_share[kLanes] = {};
                shadePrimaryPacket(ctx, rays, hits, lanes, tally, lane_work, secondary_work,
                                   options.work ? packet_share : nullptr, qx, qy, rgb);
                const double primary_share =
                    lanes ? double(packet_work.work()) / __builtin_popcount(lanes) : 0.0;
                for (int l = 0; l < kLanes; ++l) {
                    if (!(lanes >> l & 1u)) continue;
                    const size_t i = pixel[l];
                    const Hit& hit = hits[l];
                    img.rgb[i] = rgb[l];
                    tally.counters += lane_work[l];
                    if (options.work) {
                        img.work[i] = uint32_t(lane_work[l].work() + secondary_work[l]);
                        img.packet_work[i] = float(primary_share + packet_share[l] +
                                                   double(secondary_work[l]));
                    }
                    if (options.aov && hit.valid()) {
                        const Triangle tri = ctx.tracer.worldTriangle(hit.prim);
                        img.z[i] = hit.t;
                        img.normal[i] =
                            glm::normalize(glm::cross(tri.p[1] - tri.p[0], tri.p[2] - tri.p[0]));
                        img.primid[i] = hit.prim;
                    }
                }
            }
        if (footprints)
            tally.footprint->endTile(img.chip_packet_work.data(), img.width, &img.chip_tile_nodes);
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

}  // namespace

GoldenImage renderGolden(const Scene& scene, const KdTree& tree, const Camera& camera,
                         const Effects& effects, const GoldenOptions& options) {
    return renderWith(GoldenTracer(scene, tree, options.test, options.formats), camera, effects,
                      options);
}

GoldenImage renderGolden(const Scene& scene, const InstancedTree& instanced, const Camera& camera,
                         const Effects& effects, const GoldenOptions& options) {
    return renderWith(GoldenTracer(scene, instanced, options.test, options.formats), camera,
                      effects, options);
}

}  // namespace rtsim
