// The golden model: a Whitted-style reference tracer over the SAH kd-tree.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "datapath/camera.h"
#include "datapath/chip_formats.h"
#include "datapath/kd_packet_work.h"
#include "datapath/kd_traversal_format.h"
#include "datapath/number_format.h"
#include "datapath/ray.h"
#include "datapath/triangle_record.h"
#include "datapath/traversal_counters.h"
#include "datapath/triangle_test.h"
#include "scene/effects.h"
#include "scene/instanced_tree.h"
#include "scene/kdtree.h"
#include "scene/scene.h"

namespace rtsim {

/// Rays traced, by kind.
struct RayCounts {
    uint64_t primary = 0;
    uint64_t shadow = 0;
    uint64_t reflection = 0;
    uint64_t refraction = 0;
    uint64_t total() const { return primary + shadow + reflection + refraction; }
    RayCounts& operator+=(const RayCounts& o) {
        primary += o.primary; shadow += o.shadow; reflection += o.reflection; refraction += o.refraction;
        return *this;
    }
};

/// Time spent tracing rays (traversal + intersection, not shading), by kind, summed over the
/// worker threads: rays / seconds of a kind is that kind's rate on one thread. renderGolden
/// estimates it by sampling, to keep the clock out of the per-ray cost: in each thread every
/// 16th ray of a kind (the first included) is timed, with the packet it is traced in, and the
/// kind's time is the sampled time times rays traced / rays timed (golden/render.cpp,
/// KindTimer).
struct RayTimes {
    double primary = 0.0;
    double shadow = 0.0;
    double reflection = 0.0;
    double refraction = 0.0;
    RayTimes& operator+=(const RayTimes& o) {
        primary += o.primary; shadow += o.shadow; reflection += o.reflection; refraction += o.refraction;
        return *this;
    }
};

using TraceCounters = TraversalCounters;

/// The number formats of a reduced-precision render: the traversal datapath (ray/box clip and
/// traversal steps, datapath/kd_traversal_format.h) and the triangle test
/// (datapath/triangle_test_format.h), each operation rounded to its format.
struct DatapathFormats {
    TraversalPrecision traversal;                    ///< format, conservative rounding, slack
    NumberFormat intersection = NumberFormat::fp32();  ///< format of the triangle test
    /// Work cap per ray (0: none): a ray is stopped, with the best hit found so far, once its
    /// work (traversal steps + intersection tests) would exceed work_cap times the work of the
    /// chip's float datapath for the same ray (at least work_cap times the tree's depth);
    /// stopped rays count in TraceCounters::capped_rays. Bounds the time of formats whose
    /// conservative intervals visit most of the tree.
    double work_cap = 0.0;

    /// Both datapaths in `format`: traversal conservative, with the slack the triangle
    /// test in `format` needs (traversalSlackFor).
    static DatapathFormats both(const NumberFormat& format) {
        DatapathFormats f;
        f.traversal = conservativeTraversal(format, format);
        f.intersection = format;
        return f;
    }

    /// The formats of a chip configured with traversal.format = `traversal` and
    /// intersection.format = `intersection` (datapath/chip_formats.h), no work cap (the chip
    /// has none): std::nullopt when both are "float" (the float datapath). A "float" traversal
    /// is exact fp32 with the float slack (the float datapath bit for bit); a "float"
    /// intersection is fp32. Throws std::invalid_argument for a name parseChipFormat refuses.
    static std::optional<DatapathFormats> chip(const std::string& traversal,
                                               const std::string& intersection) {
        const std::optional<NumberFormat> i = parseChipFormat(intersection);
        const std::optional<TraversalPrecision> t = chipTraversalPrecision(traversal, intersection);
        if (!t && !i) return std::nullopt;
        DatapathFormats f;
        if (t) {
            f.traversal = *t;
        } else {
            f.traversal.format = NumberFormat::fp32();
            f.traversal.conservative = false;
            f.traversal.slack = kTraversalSlack;
        }
        f.intersection = i.value_or(NumberFormat::fp32());
        return f;
    }
};

/// Closest-hit and any-hit queries over a scene's kd-tree with one intersection test. Holds
/// the intersection records built by the same datapath functions the memory image uses.
/// Without `formats` the queries run the chip's float datapath; with them, the emulated
/// datapaths of those formats (golden/tracer_formats.cpp).
class GoldenTracer {
public:
    GoldenTracer(const Scene& scene, const KdTree& tree, TriangleTestKind test,
                 std::optional<DatapathFormats> formats = std::nullopt);

    /// The two-level tracer (golden/tracer_instances.cpp): the same queries over `instanced`'s
    /// top-level tree and object trees, each instance entered with the ray in its object's
    /// space (transformRay). Hits carry the triangle's id in the flattened scene (instance's
    /// first_triangle + the object's triangle), so the tie-break "smaller t, then smaller
    /// id" is "smaller t, then instance, then triangle"; (u, v) are of the object's corners.
    /// The packet queries trace such rays one by one. Throws std::invalid_argument with
    /// emulated formats (the two-level datapath is fp32 only).
    GoldenTracer(const Scene& scene, const InstancedTree& instanced, TriangleTestKind test,
                 std::optional<DatapathFormats> formats = std::nullopt);

    /// Closest hit in [ray.tmin, ray.tmax] with the deterministic tie-break (smaller t, then
    /// smaller triangle id). Untraceable rays (NaN/Inf, zero direction) miss. If `visits` is not
    /// null, it gains the nodes the ray visited (KdNodeVisit, lane 0), or where the walk has no
    /// such record (the two-level form, emulated formats) one kAloneWork record of its work.
    Hit intersect(const Ray& ray, TraceCounters* counters = nullptr,
                  std::vector<KdNodeVisit>* visits = nullptr) const;
    /// Any hit in [ray.tmin, ray.tmax] (shadow rays); `visits` as for intersect.
    bool occluded(const Ray& ray, TraceCounters* counters = nullptr,
                  std::vector<KdNodeVisit>* visits = nullptr) const;
    /// The packet queries' pixel block: kPacketWidth x kPacketHeight primary rays, lane
    /// l = x + kPacketWidth * y (the shape that traced fastest, bench/golden_vs_embree).
    static constexpr int kPacketWidth = 4;
    static constexpr int kPacketHeight = 2;
    static constexpr int kPacketLanes = kPacketWidth * kPacketHeight;
    /// Closest hits of up to kPacketLanes rays: for each lane l set in `lanes`, hits[l] is
    /// intersect(rays[l]) and lane l's work is added to counters[l], bit for bit what
    /// intersect(rays[l], &counters[l]) gives (golden/tracer_packets.cpp). Coherent rays (one
    /// sign of the direction per axis) are traced together in SIMD (packetKernel()); the
    /// others one by one. `rays`, `hits` and (if not null) `counters` have kPacketLanes
    /// entries; lanes not in `lanes` are left alone. `packet_work` (with `counters` only)
    /// gains the packet's lock-step work: each step, leaf and test the SIMD packet takes once,
    /// however many of its lanes take it, and each lane traced alone its own (the measure a
    /// chip that traverses packets in lock-step pays; the sample design's auxiliary).
    /// `visits` (with `counters` only) gains the nodes the packet visited with the lanes that
    /// took each, in order, those of the lanes traced alone after (KdNodeVisit, as intersect
    /// gives them; golden/packet_footprint.h turns them into the lock-step work of wider
    /// packets).
    void intersectPacket(const Ray* rays, uint32_t lanes, Hit* hits,
                         TraceCounters* counters = nullptr, TraceCounters* packet_work = nullptr,
                         std::vector<KdNodeVisit>* visits = nullptr) const;
    /// occluded() of up to kPacketLanes rays, as intersectPacket is intersect() of each.
    void occludedPacket(const Ray* rays, uint32_t lanes, bool* occluded,
                        TraceCounters* counters = nullptr, TraceCounters* packet_work = nullptr,
                        std::vector<KdNodeVisit>* visits = nullptr) const;
    /// Closest hit by testing every triangle (the reference for tree tests).
    Hit intersectBruteForce(const Ray& ray) const;

    TriangleTestKind test() const { return test_; }
    const Scene& scene() const { return scene_; }
    const KdTree& tree() const { return tree_; }
    /// The emulated formats, if any.
    const std::optional<DatapathFormats>& formats() const { return formats_; }
    /// The two-level structure of a two-level tracer, else null.
    const InstancedTree* instanced() const { return instanced_; }
    /// Triangle `prim` (a hit's id) in world space: the scene's flattened triangle, or for a
    /// two-level tracer the instance's object triangle taken to world space
    /// (InstancedTree::worldTriangle), which its (u, v) refer to.
    Triangle worldTriangle(uint32_t prim) const {
        return instanced_ ? instanced_->worldTriangle(prim) : scene_.triangles[prim];
    }

private:
    /// The packet queries (golden/tracer_packets.cpp); kAnyHit: occludedPacket.
    template <bool kAnyHit>
    void tracePacket(const Ray* rays, uint32_t lanes, Hit* hits, TraceCounters* counters,
                     TraceCounters* packet_work, std::vector<KdNodeVisit>* visits) const;
    /// intersect (kAnyHit false) and occluded (true): the hit, or any hit.
    template <bool kAnyHit>
    Hit traceRay(const Ray& ray, TraceCounters* counters, std::vector<KdNodeVisit>* visits) const;
    /// The queries in formats_ (golden/tracer_formats.cpp).
    Hit traceInFormats(const Ray& ray, bool any_hit, TraceCounters* counters) const;
    /// Traversal steps + intersection tests of the chip's float datapath for `ray` (the work
    /// cap's reference).
    uint64_t floatTraversalWork(const Ray& ray, bool any_hit) const;
    Hit bruteForceInFormats(const Ray& ray) const;
    /// The two-level queries (golden/tracer_instances.cpp).
    template <bool kAnyHit>
    Hit traceInstanced(const Ray& ray, TraceCounters* counters) const;
    /// Append the records of `triangles` (vertex_records_ or unit_records_ per the test; a
    /// vertex record's id is its index in `triangles`).
    void appendRecords(const std::vector<Triangle>& triangles);
    /// Records of every object's triangles, laid out object after object; object k's start
    /// at object_record_base_[k].
    void buildObjectRecords();
    /// Brute force over `count` records from `record_base`, record i naming triangle
    /// first_id + i: each tested against `ray` (nothing if untraceable), updating `hit`.
    void testEvery(const Ray& ray, uint32_t record_base, size_t count, uint32_t first_id,
                   Hit& hit) const;

    const Scene& scene_;
    const KdTree& tree_;
    TriangleTestKind test_;
    std::optional<DatapathFormats> formats_;
    std::vector<TriangleRecord> vertex_records_;
    std::vector<UnitTriangleRecord> unit_records_;
    const InstancedTree* instanced_ = nullptr;
    std::vector<uint32_t> object_record_base_;
};

/// The SIMD kernel of GoldenTracer's packet queries (golden/tracer_packets.cpp): SSE2, which
/// every x86-64 has, or AVX2 (eight lanes in one register; golden/tracer_packets_avx2.cpp,
/// built by GCC), taken when the processor has it. Both give every lane's hit and counts bit
/// for bit; tests and benchmarks choose with setPacketKernel.
enum class PacketKernel { Sse2, Avx2 };
/// Whether the processor and the build have kernel `k`.
bool packetKernelAvailable(PacketKernel k);
/// The kernel the packet queries use (process-wide).
PacketKernel packetKernel();
/// Use kernel `k` from now on; std::invalid_argument if it is not available.
void setPacketKernel(PacketKernel k);
/// "sse2" or "avx2".
const char* packetKernelName(PacketKernel k);

struct GoldenOptions {
    int threads = 0;          ///< 0 = all hardware threads
    int max_depth = 5;        ///< bound on the ray tree depth (primary = 1)
    int tile_size = 16;       ///< pixels per tile side (work unit of the threads)
    bool aov = false;         ///< also produce Z, N and primid
    bool work = false;        ///< also produce the per-pixel work (GoldenImage::work)
    /// With `work`: also GoldenImage::chip_packet_work for the chip's square packets of this
    /// side in pixels (1, 2, 4 or 8, a divisor of tile_size; 0: not produced).
    int chip_packet_side = 0;
    /// The chip's ray-triangle tests a beat, for GoldenImage::chip_packet_work (>= 1).
    int chip_test_lanes = 1;
    TriangleTestKind test = TriangleTestKind::Watertight;
    /// Render with the emulated datapaths of these formats instead of the chip's float ones.
    std::optional<DatapathFormats> formats;
    std::function<void(double fraction_done)> progress;  ///< called from the main thread
};

/// A rendered frame. Pixel (x, y) is at index y * width + x, y = 0 the top row.
struct GoldenImage {
    int width = 0, height = 0;
    std::vector<glm::vec3> rgb;       ///< linear radiance
    std::vector<float> z;             ///< AOV: hit distance along the normalised primary ray, +inf on a miss
    std::vector<glm::vec3> normal;    ///< AOV: geometric normal (unit, world space), 0 on a miss
    std::vector<uint32_t> primid;     ///< AOV: triangle index (flattened scene's), kNoHit on a miss
    /// Per pixel (GoldenOptions::work): TraceCounters::work (traversal steps + leaves visited
    /// + intersection tests, both levels) of the pixel's whole ray tree, the work a sampled
    /// simulation extrapolates by.
    std::vector<uint32_t> work;
    /// Per pixel (GoldenOptions::work): the pixel's share of the lock-step work of the packets
    /// its primary and shadow rays went in (each packet's steps, leaves and tests counted once,
    /// split evenly among its lanes; GoldenTracer::intersectPacket), plus its secondary rays'
    /// own work: what a chip that traverses packets in lock-step pays for the pixel, the
    /// sample design's auxiliary (sim/fidelity/sampling/sampling.h).
    std::vector<float> packet_work;
    /// Per pixel (GoldenOptions::chip_packet_side): the pixel's share of the lock-step work of
    /// the chip's packets of that side (golden/packet_footprint.h: each distinct node its
    /// primary rays visit, and its shadow rays towards each light, once, a triangle test in
    /// the beats of chip_test_lanes), plus its secondary rays' own work; the sample design's
    /// auxiliary.
    std::vector<float> chip_packet_work;
    /// Per chip tile (GoldenOptions::chip_packet_side; scanline order, ceil(width / side) a
    /// row): the distinct kd-tree nodes its packets visit, every kind of ray, in the order first
    /// visited (PacketFootprint::endTile); the sample design's estimate of each tile's DRAM
    /// reads starts from them (sim/fidelity/sampling/footprint_reads.h).
    std::vector<std::vector<uint32_t>> chip_tile_nodes;
    RayCounts rays;
    TraceCounters counters;
    RayTimes trace_seconds;           ///< per kind, summed over threads
    double seconds = 0.0;             ///< wall time of the render (excluding setup)
    int threads_used = 1;
};

/// Render the frame seen by `camera` with exactly the given effects. The image is identical
/// for any thread count.
GoldenImage renderGolden(const Scene& scene, const KdTree& tree, const Camera& camera,
                         const Effects& effects, const GoldenOptions& options);

/// The same frame over the two-level form (scene/instanced_tree.h): every ray through the
/// two-level GoldenTracer, every hit shaded on its object triangle taken to world space. The
/// image equals the flattened one wherever the instance transforms are the identity; elsewhere
/// it differs by the rounding of transforming rays instead of triangles.
GoldenImage renderGolden(const Scene& scene, const InstancedTree& instanced, const Camera& camera,
                         const Effects& effects, const GoldenOptions& options);

}  // namespace rtsim
