// GoldenTracer's packet queries (intersectPacket, occludedPacket) against the single-ray
// queries they stand in for: every lane's hit (t, u, v and triangle, bit for bit) and every
// lane's counters (steps, leaves, tests) must be the same, on every shipped scene, with every
// triangle test, for primary rays in the packets' pixel blocks, shadow rays, and adversarial
// lanes (mixed direction signs, axis-parallel and signed-zero directions, origins on split
// planes, untraceable rays, rays outside the scene, partial lane masks).
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "datapath/camera.h"
#include "golden/tracer.h"
#include "scene/kdtree.h"
#include "scene/loader.h"
#include "scene/scene.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

constexpr int kLanes = GoldenTracer::kPacketLanes;

bool sameHit(const Hit& a, const Hit& b) {
    return std::memcmp(&a, &b, sizeof(Hit)) == 0;
}

/// The packet kernels this processor and build have (SSE2 and, where there is AVX2, AVX2).
std::vector<PacketKernel> availableKernels() {
    std::vector<PacketKernel> out;
    for (PacketKernel k : {PacketKernel::Sse2, PacketKernel::Avx2})
        if (packetKernelAvailable(k)) out.push_back(k);
    return out;
}

/// Sets a packet kernel for its lifetime, then the one before.
struct KernelScope {
    PacketKernel before = packetKernel();
    explicit KernelScope(PacketKernel k) { setPacketKernel(k); }
    ~KernelScope() { setPacketKernel(before); }
};

/// Compares intersectPacket / occludedPacket of `rays` (in packets of kLanes consecutive rays,
/// with every lane mask in `masks`, with and without counters) with the single-ray queries,
/// with the kernel in use (comparePackets: with every available kernel); returns the number of
/// lanes that differ and adds the lanes' work to `work` (so the caller can see the packets did
/// work).
size_t comparePacketsWithKernel(const GoldenTracer& tracer, const std::vector<Ray>& rays,
                                const std::vector<uint32_t>& masks, TraceCounters& work,
                                const std::string& what) {
    size_t differing = 0;
    for (size_t p = 0; p + kLanes <= rays.size(); p += kLanes) {
        for (uint32_t mask : masks) {
            Hit hits[kLanes];
            TraceCounters counters[kLanes];
            bool occluded[kLanes] = {};
            TraceCounters occluded_counters[kLanes];
            // Lanes outside the mask must be left alone.
            const Hit marker{1.5f, 0.25f, 0.5f, 12345u};
            for (int l = 0; l < kLanes; ++l) hits[l] = marker;
            tracer.intersectPacket(&rays[p], mask, hits, counters);
            tracer.occludedPacket(&rays[p], mask, occluded, occluded_counters);
            // Without counters (the work is then not counted at all): the same hits.
            Hit hits_uncounted[kLanes];
            bool occluded_uncounted[kLanes] = {};
            for (int l = 0; l < kLanes; ++l) hits_uncounted[l] = marker;
            tracer.intersectPacket(&rays[p], mask, hits_uncounted);
            tracer.occludedPacket(&rays[p], mask, occluded_uncounted);
            for (int l = 0; l < kLanes; ++l)
                if (!sameHit(hits[l], hits_uncounted[l]) ||
                    occluded[l] != occluded_uncounted[l]) {
                    if (++differing <= 5)
                        ADD_FAILURE() << what << ": ray " << p + l << " mask " << mask
                                      << ": the hit without counters differs";
                }
            for (int l = 0; l < kLanes; ++l) {
                if (!(mask >> l & 1u)) {
                    if (!sameHit(hits[l], marker) || counters[l] != TraceCounters{})
                        ++differing;
                    continue;
                }
                TraceCounters single, single_occluded;
                const Hit hit = tracer.intersect(rays[p + l], &single);
                const bool occ = tracer.occluded(rays[p + l], &single_occluded);
                const bool ok = sameHit(hit, hits[l]) && single == counters[l] &&
                                occ == occluded[l] &&
                                single_occluded == occluded_counters[l];
                if (!ok) {
                    if (++differing <= 5)
                        ADD_FAILURE() << what << ": ray " << p + l << " mask " << mask
                                      << ": single t " << hit.t << " prim " << hit.prim
                                      << " steps " << single.traversal_steps << " tests "
                                      << single.intersection_tests << "; packet t "
                                      << hits[l].t << " prim " << hits[l].prim << " steps "
                                      << counters[l].traversal_steps << " tests "
                                      << counters[l].intersection_tests << "; occluded "
                                      << occ << " / " << occluded[l] << ", steps "
                                      << single_occluded.traversal_steps << " / "
                                      << occluded_counters[l].traversal_steps;
                }
                work += counters[l];
            }
        }
    }
    return differing;
}

size_t comparePackets(const GoldenTracer& tracer, const std::vector<Ray>& rays,
                      const std::vector<uint32_t>& masks, TraceCounters& work,
                      const std::string& what) {
    size_t differing = 0;
    for (PacketKernel kernel : availableKernels()) {
        const KernelScope scope(kernel);
        differing += comparePacketsWithKernel(tracer, rays, masks, work,
                                              what + " (" + packetKernelName(kernel) + ")");
    }
    return differing;
}

/// The primary rays of a w x h frame of `scene`, in the packets' pixel blocks (kLanes
/// consecutive rays each).
std::vector<Ray> quadRays(const Scene& scene, int w, int h) {
    Camera cam = scene.camera.value_or(frameBounds(scene.bounds(), w, h));
    cam.width = w;
    cam.height = h;
    const CameraBasis basis = makeCameraBasis(cam);
    constexpr int kW = GoldenTracer::kPacketWidth, kH = GoldenTracer::kPacketHeight;
    std::vector<Ray> rays;
    for (int y = 0; y + kH <= h; y += kH)
        for (int x = 0; x + kW <= w; x += kW)
            for (int k = 0; k < kLanes; ++k)
                rays.push_back(primaryRay(basis, x + k % kW, y + k / kW));
    return rays;
}

/// Shadow-like rays: from the primary hits towards one point above the scene, in the same
/// quads (the misses' lanes get a ray from the camera's origin).
std::vector<Ray> shadowRays(const GoldenTracer& tracer, const Scene& scene,
                            const std::vector<Ray>& primary) {
    const Aabb b = scene.bounds();
    const glm::vec3 light = 0.5f * (b.lo + b.hi) + glm::vec3(0.0f, 2.0f * (b.hi.y - b.lo.y), 0.0f);
    std::vector<Ray> rays;
    for (const Ray& r : primary) {
        const Hit h = tracer.intersect(r);
        const glm::vec3 o = h.valid() ? r.org + h.t * r.dir * 0.999f : r.org;
        const glm::vec3 d = light - o;
        rays.push_back(makeRay(o, glm::normalize(d), 0.0f, glm::length(d)));
    }
    return rays;
}

constexpr uint32_t kFull = kLanes == 32 ? ~0u : (1u << kLanes) - 1u;
const std::vector<uint32_t> kAllLanes{kFull};
/// Every lane, one lane, a few lanes in one group of four, lanes across groups, none.
const std::vector<uint32_t> kSomeMasks{kFull, 1u, 6u, 0x9u | (kFull & 0x30u), kFull & ~1u, 0u};

class PacketsOnScene : public ::testing::TestWithParam<std::string> {};

TEST_P(PacketsOnScene, EveryLaneAsTheSingleRayQuery) {
    LoadOptions lo;
    lo.tessellation = 0;
    Scene scene = loadScene(GetParam(), lo);
    KdTree tree = buildKdTree(scene.triangles);
    for (TriangleTestKind test : {TriangleTestKind::Watertight, TriangleTestKind::MollerTrumbore,
                                  TriangleTestKind::UnitTriangle}) {
        GoldenTracer tracer(scene, tree, test);
        const std::string what = GetParam() + " " + triangleTestName(test);
        const std::vector<Ray> primary = quadRays(scene, 48, 36);
        TraceCounters work;
        EXPECT_EQ(comparePackets(tracer, primary, kAllLanes, work, what + " primary"), 0u);
        EXPECT_EQ(comparePackets(tracer, shadowRays(tracer, scene, primary), kAllLanes, work,
                                 what + " shadow"),
                  0u);
        // A few partial masks on the first quads.
        const size_t head_rays = std::min<size_t>(primary.size(), 16 * kLanes);
        const std::vector<Ray> head(primary.begin(), primary.begin() + head_rays);
        EXPECT_EQ(comparePackets(tracer, head, kSomeMasks, work, what + " masks"), 0u);
        EXPECT_GT(work.intersection_tests, 0u) << what;
    }
}

INSTANTIATE_TEST_SUITE_P(AllScenes, PacketsOnScene,
                         ::testing::ValuesIn(test::scenesAnd({"cornell", "terrain:48"})),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                             return test::sceneParamName(info.param, info.index);
                         });

/// Rays built to break a packet: random origins inside and outside the scene, directions of
/// mixed signs, axis-parallel with +0 and -0 components, origins exactly on split planes of
/// the tree, untraceable lanes, empty and reversed intervals.
std::vector<Ray> adversarialRays(const Scene& scene, const KdTree& tree, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    const Aabb b = scene.bounds();
    const glm::vec3 ext = b.hi - b.lo;
    auto inside = [&] {
        return b.lo + glm::vec3(unit(rng), unit(rng), unit(rng)) * ext;
    };
    std::vector<float> splits;
    for (const KdNode& n : tree.nodes)
        if (!n.isLeaf() && splits.size() < 256) splits.push_back(n.split());
    std::vector<Ray> rays;
    const glm::vec3 base_dir = glm::normalize(glm::vec3(0.3f, -0.5f, 0.8f));
    for (int p = 0; p < 600; ++p) {
        const glm::vec3 org = inside() - 0.6f * ext;  // many start outside the scene
        const int kind = p % 6;
        for (int l = 0; l < kLanes; ++l) {
            glm::vec3 o = org + 0.01f * ext * glm::vec3(unit(rng), unit(rng), unit(rng));
            glm::vec3 d = base_dir + 0.05f * glm::vec3(unit(rng), unit(rng), unit(rng));
            float tmin = 0.0f, tmax = kInfinity;
            switch (kind) {
                case 0:  // coherent
                    break;
                case 1:  // mixed signs in the packet
                    d = glm::vec3(unit(rng) - 0.5f, unit(rng) - 0.5f, unit(rng) - 0.5f);
                    o = inside();
                    break;
                case 2: {  // axis-parallel lanes with signed zeros
                    const int a = int(rng() % 3);
                    d = glm::vec3(0.0f);
                    d[a] = (rng() & 1) ? 1.0f : -1.0f;
                    d[(a + 1) % 3] = (rng() & 1) ? 0.0f : -0.0f;
                    d[(a + 2) % 3] = (l & 1) ? 0.0f : -0.0f;
                    o = inside();
                    break;
                }
                case 3:  // origins on split planes, one axis of the direction zero
                    o = inside();
                    if (!splits.empty()) {
                        const int a = int(rng() % 3);
                        o[a] = splits[rng() % splits.size()];
                        d[a] = (l & 1) ? 0.0f : -0.0f;
                    }
                    break;
                case 4:  // intervals: short, empty, reversed (untraceable)
                    o = inside();
                    tmin = unit(rng) * ext.x;
                    tmax = l == 3 ? tmin * 0.5f : tmin + unit(rng) * ext.x;
                    break;
                case 5:  // an untraceable lane beside good ones
                    o = inside();
                    if (l == 1) d = glm::vec3(0.0f);
                    if (l == 2) o.x = std::numeric_limits<float>::quiet_NaN();
                    break;
            }
            if (kind != 2 && kind != 3 && kind != 5) d = glm::normalize(d);
            rays.push_back(makeRay(o, d, tmin, tmax));
        }
    }
    return rays;
}

TEST(GoldenPackets, AdversarialLanesAsTheSingleRayQuery) {
    for (const std::string& name : {std::string("cornell"), test::sharedScene("nff/teapot.nff"),
                                    test::sharedScene("gltf/OrientationTest.gltf")}) {
        LoadOptions lo;
        lo.tessellation = 0;
        Scene scene = loadScene(name, lo);
        KdTree tree = buildKdTree(scene.triangles);
        for (TriangleTestKind test :
             {TriangleTestKind::Watertight, TriangleTestKind::MollerTrumbore}) {
            GoldenTracer tracer(scene, tree, test);
            TraceCounters work;
            EXPECT_EQ(comparePackets(tracer, adversarialRays(scene, tree, 7), kSomeMasks, work,
                                     name + " adversarial"),
                      0u);
            EXPECT_GT(work.intersection_tests, 0u);
        }
    }
}

/// The teapot (untessellated), its tree and a watertight tracer over them.
struct Teapot {
    Scene scene = [] {
        LoadOptions lo;
        lo.tessellation = 0;
        return loadScene(test::sharedScene("nff/teapot.nff"), lo);
    }();
    KdTree tree = buildKdTree(scene.triangles);
    GoldenTracer tracer{scene, tree, TriangleTestKind::Watertight};
};

// The lock-step packet work (intersectPacket's packet_work): a packet whose lanes are one ray
// walks as one ray, so it counts that ray's work once; any packet counts at least its dearest
// lane's work and at most the sum of its lanes', the same in both kernels; rays traced alone
// (emulated formats) count their own.
TEST(GoldenPackets, PacketWorkCountsEachStepOnceWhateverItsLanes) {
    const Teapot t;
    const Scene& scene = t.scene;
    const KdTree& tree = t.tree;
    const GoldenTracer& tracer = t.tracer;
    const std::vector<Ray> primary = quadRays(scene, 48, 36);
    {
        // The frame's dearest ray, eight times.
        size_t dearest = 0;
        uint64_t most = 0;
        for (size_t i = 0; i < primary.size(); ++i) {
            TraceCounters c;
            tracer.intersect(primary[i], &c);
            if (c.work() > most) most = c.work(), dearest = i;
        }
        Ray same[kLanes];
        for (Ray& r : same) r = primary[dearest];
        TraceCounters alone, lanes[kLanes], packet;
        tracer.intersect(same[0], &alone);
        Hit hits[kLanes];
        tracer.intersectPacket(same, kFull, hits, lanes, &packet);
        EXPECT_GT(alone.traversal_steps, 0u);
        EXPECT_EQ(packet, alone);
        for (const TraceCounters& c : lanes) EXPECT_EQ(c, alone);
    }
    auto packetWork = [&](const GoldenTracer& t) {
        std::vector<uint64_t> out;
        uint64_t shared = 0;
        for (size_t q = 0; q + kLanes <= primary.size(); q += kLanes) {
            TraceCounters lanes[kLanes], packet;
            Hit hits[kLanes];
            t.intersectPacket(primary.data() + q, kFull, hits, lanes, &packet);
            uint64_t sum = 0, dearest = 0;
            for (const TraceCounters& c : lanes) {
                sum += c.work();
                dearest = std::max(dearest, c.work());
            }
            EXPECT_GE(packet.work(), dearest) << "quad " << q / kLanes;
            EXPECT_LE(packet.work(), sum) << "quad " << q / kLanes;
            shared += sum - packet.work();
            out.push_back(packet.work());
        }
        EXPECT_GT(shared, 0u);  // coherent primary rays share most of their walk
        return out;
    };
    const std::vector<uint64_t> widest = packetWork(tracer);
    {
        const KernelScope scope(PacketKernel::Sse2);
        EXPECT_EQ(packetWork(tracer), widest);
    }
    GoldenTracer fp16(scene, tree, TriangleTestKind::Watertight,
                      DatapathFormats::both(NumberFormat::fp16()));
    TraceCounters lanes[kLanes], packet, sum;
    Hit hits[kLanes];
    fp16.intersectPacket(primary.data(), kFull, hits, lanes, &packet);
    for (const TraceCounters& c : lanes) sum += c;
    EXPECT_EQ(packet, sum);
}

/// Each lane's work as its walk records give it (KdNodeVisit): the inner nodes, leaves and
/// triangles tested with the lane's bit set; kAloneWork records add their work as steps.
TraceCounters recordedWork(const std::vector<KdNodeVisit>& visits, int lane) {
    TraceCounters c;
    for (const KdNodeVisit& v : visits) {
        if (!(v.lanes >> lane & 1u)) continue;
        if (v.node == kAloneWork)
            c.traversal_steps += v.tests;
        else if (v.leaf)
            ++c.leaves_visited, c.intersection_tests += v.tests;
        else
            ++c.traversal_steps;
    }
    return c;
}

// Recording the walk (the visits argument; golden/packet_footprint.h reads it) changes no hit
// and no counter, in both kernels, for packets and single rays, closest and any hit; and the
// records are each lane's walk: its steps, leaves and (closest hit, where every lane tests a
// leaf's every triangle) its tests, exactly. Adversarial lanes included (those traced alone
// record their own walk).
TEST(GoldenPackets, RecordingTheWalkChangesNothingAndRecordsEachLanesWalk) {
    const Teapot t;
    const Scene& scene = t.scene;
    const KdTree& tree = t.tree;
    const GoldenTracer& tracer = t.tracer;
    std::vector<Ray> rays = quadRays(scene, 32, 24);
    const std::vector<Ray> adversarial = adversarialRays(scene, tree, 3);
    rays.insert(rays.end(), adversarial.begin(), adversarial.begin() + 40 * kLanes);
    for (PacketKernel k : availableKernels()) {
        const KernelScope scope(k);
        uint64_t recorded_steps = 0;
        for (size_t p = 0; p + kLanes <= rays.size(); p += kLanes) {
            for (uint32_t mask : kSomeMasks) {
                Hit plain[kLanes], logged[kLanes];
                TraceCounters plain_c[kLanes], logged_c[kLanes];
                std::vector<KdNodeVisit> visits;
                tracer.intersectPacket(&rays[p], mask, plain, plain_c);
                tracer.intersectPacket(&rays[p], mask, logged, logged_c, nullptr, &visits);
                for (const KdNodeVisit& v : visits) EXPECT_EQ(v.lanes & ~mask, 0u);
                for (int l = 0; l < kLanes; ++l) {
                    if (!(mask >> l & 1u)) continue;
                    EXPECT_TRUE(sameHit(plain[l], logged[l])) << "packet " << p << " lane " << l;
                    EXPECT_EQ(plain_c[l], logged_c[l]) << "packet " << p << " lane " << l;
                    const TraceCounters r = recordedWork(visits, l);
                    EXPECT_EQ(r.traversal_steps, plain_c[l].traversal_steps) << p << " " << l;
                    EXPECT_EQ(r.leaves_visited, plain_c[l].leaves_visited) << p << " " << l;
                    EXPECT_EQ(r.intersection_tests, plain_c[l].intersection_tests) << p << " " << l;
                    recorded_steps += r.traversal_steps;
                }
                bool occ_plain[kLanes] = {}, occ_logged[kLanes] = {};
                TraceCounters op[kLanes], ol[kLanes];
                std::vector<KdNodeVisit> shadow_visits;
                tracer.occludedPacket(&rays[p], mask, occ_plain, op);
                tracer.occludedPacket(&rays[p], mask, occ_logged, ol, nullptr, &shadow_visits);
                for (int l = 0; l < kLanes; ++l) {
                    if (!(mask >> l & 1u)) continue;
                    EXPECT_EQ(occ_plain[l], occ_logged[l]) << "packet " << p << " lane " << l;
                    EXPECT_EQ(op[l], ol[l]) << "packet " << p << " lane " << l;
                    // Any hit: the packet tests on until every lane has hit, so a lane's
                    // recorded tests are at least its own; its steps and leaves are its own.
                    const TraceCounters r = recordedWork(shadow_visits, l);
                    EXPECT_EQ(r.traversal_steps, op[l].traversal_steps) << p << " " << l;
                    EXPECT_EQ(r.leaves_visited, op[l].leaves_visited) << p << " " << l;
                    EXPECT_GE(r.intersection_tests, op[l].intersection_tests) << p << " " << l;
                }
            }
            // A single ray: the same through intersect and occluded.
            for (int l = 0; l < kLanes; ++l) {
                TraceCounters a, b, c, d;
                std::vector<KdNodeVisit> v1, v2;
                EXPECT_TRUE(sameHit(tracer.intersect(rays[p + l], &a),
                                    tracer.intersect(rays[p + l], &b, &v1)));
                EXPECT_EQ(a, b);
                EXPECT_EQ(recordedWork(v1, 0), b);
                EXPECT_EQ(tracer.occluded(rays[p + l], &c), tracer.occluded(rays[p + l], &d, &v2));
                EXPECT_EQ(c, d);
                EXPECT_EQ(recordedWork(v2, 0), d);
            }
        }
        EXPECT_GT(recorded_steps, 0u);
    }
    // Emulated formats leave no record of the walk: one record of the ray's work.
    GoldenTracer fp16(scene, tree, TriangleTestKind::Watertight,
                      DatapathFormats::both(NumberFormat::fp16()));
    TraceCounters c;
    std::vector<KdNodeVisit> v;
    fp16.intersect(rays[5], &c, &v);
    ASSERT_EQ(v.size(), 1u);
    EXPECT_EQ(v[0].node, kAloneWork);
    EXPECT_EQ(uint64_t(v[0].tests), c.work());
}

TEST(GoldenPackets, EmulatedFormatsTakeTheSingleRayPath) {
    Scene scene = loadScene("cornell", LoadOptions{});
    KdTree tree = buildKdTree(scene.triangles);
    GoldenTracer tracer(scene, tree, TriangleTestKind::Watertight,
                        DatapathFormats::both(NumberFormat::fp16()));
    TraceCounters work;
    EXPECT_EQ(comparePackets(tracer, quadRays(scene, 16, 12), kSomeMasks, work, "fp16"), 0u);
    EXPECT_GT(work.traversal_steps, 0u);
}

TEST(GoldenPackets, KernelsAreChosenAndReported) {
    // SSE2 is the x86-64 baseline; the default is the widest kernel available.
    ASSERT_TRUE(packetKernelAvailable(PacketKernel::Sse2));
    const PacketKernel widest = packetKernelAvailable(PacketKernel::Avx2) ? PacketKernel::Avx2
                                                                          : PacketKernel::Sse2;
    EXPECT_EQ(packetKernel(), widest);
    {
        const KernelScope scope(PacketKernel::Sse2);
        EXPECT_EQ(packetKernel(), PacketKernel::Sse2);
        EXPECT_STREQ(packetKernelName(packetKernel()), "sse2");
    }
    EXPECT_EQ(packetKernel(), widest);
    if (!packetKernelAvailable(PacketKernel::Avx2)) {
        EXPECT_THROW(setPacketKernel(PacketKernel::Avx2), std::invalid_argument);
    }
}

}  // namespace
}  // namespace rtsim
