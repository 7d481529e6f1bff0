// Tests of the transformation unit (transformation_unit/transformation_unit.h): the cycle of a
// single job's result against the contract (list entry, record pieces, beats, latency), its
// object-space rays bit for bit those of datapath transformRay with the instance's record, and
// the cycles it claims from the intersection unit when shared. Records come from the
// two-level memory image of the built-in "orbit" scene through a fixed-latency test memory.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include <systemc>

#include "datapath/affine_transform.h"
#include "rtl_model/shared_issue.h"
#include "scene/animation.h"
#include "scene/instanced_tree.h"
#include "scene/loader.h"
#include "scene/memory_image.h"
#include "support/mem_cache_testbench.h"
#include "support/rtl_test_util.h"
#include "transformation_unit/transformation_unit.h"

namespace rtsim::xu {
namespace {

struct Outcome {
    uint64_t visible = UINT64_MAX;  ///< first cycle the result was visible
    rtl::TransformResult result;
    std::vector<mem::testbench::TestMemory::Taken> taken;
    std::vector<uint64_t> claimed;  ///< cycles the shared issue stage was claimed in
    TransformationUnitStats stats;
    bool idle_at_end = false;
};

/// One job of `k` lanes for top-level list entry `entry`, pushed at cycle 0.
Outcome runOne(MemoryImage& image, const rtl::TransformJob& job, uint32_t lanes,
               uint32_t latency, uint32_t M, bool shared) {
    TransformationUnitConfig cfg;
    cfg.lanes = lanes;
    cfg.latency = latency;
    cfg.shared = shared;
    cfg.jobs_in_flight = 2;
    cfg.line_bytes = 64;
    cfg.top_lists_base = image.section("top_lists").base;
    cfg.instances_base = image.section("instances").base;
    cfg.instance_count = uint32_t(image.section("instances").size / sizeof(InstanceRecord));
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    rtl::Channel<rtl::TransformJob> job_ch("jobs", 2);
    rtl::Channel<rtl::TransformResult> result_ch("results", 2);
    rtl::Channel<rtl::MemRequest> req_ch("req", 4);
    rtl::Channel<rtl::MemResponse> resp_ch("resp", 4);
    rtl::SharedIssue stage;
    TransformationUnit xu("xu", cfg, &stage);
    xu.clk(clock);
    xu.bind(job_ch, result_ch, req_ch, resp_ch);
    mem::testbench::TestMemory memory("mem", image.bytes, M, M);
    memory.clk(clock);
    memory.req_in = &req_ch;
    memory.resp_out = &resp_ch;
    Outcome out;
    bool pushed = false;
    test::EdgeProcess source("source", [&](uint64_t) {
        if (!pushed && job_ch.canPush()) {
            job_ch.push(job);
            pushed = true;
        }
    });
    source.clk(clock);
    test::EdgeProcess sink("sink", [&](uint64_t c) {
        if (stage.claimed(c)) out.claimed.push_back(c);
        if (result_ch.canPop() && out.visible == UINT64_MAX) {
            out.visible = c;
            out.result = result_ch.pop();
        }
    });
    sink.clk(clock);
    test::runCycles(300, 1.0);
    out.taken = memory.taken();
    out.stats = xu.stats();
    out.idle_at_end = xu.idle();
    return out;
}

/// The orbit scene's two-level image, its instance table and a job of `k` lanes entering the
/// instance of top-level list entry `entry` with random world rays.
struct Fixture {
    Scene scene;
    InstancedTree tree;
    MemoryImage image;
    std::vector<InstanceRecord> table;
    KdTree top;

    Fixture() {
        LoadOptions opt;
        scene = poseScene(loadScene("orbit:6", opt), 0.8);
        tree = buildInstancedTree(scene);
        image = buildInstancedMemoryImage(scene, tree, TriangleRecordKind::Vertices, 8, 8);
        table = decodeInstances(image);
        top = decodeKdTree(image, "top_nodes", "top_lists");
    }

    rtl::TransformJob job(uint32_t entry, int k, uint32_t seed) const {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> u(-10.0f, 10.0f);
        rtl::TransformJob j;
        j.list_index = entry;
        j.lane_mask = k >= 64 ? ~uint64_t(0) : (uint64_t(1) << k) - 1;
        for (int l = 0; l < k; ++l) {
            j.rays[size_t(l)].org = glm::vec3(u(rng), u(rng), u(rng));
            j.rays[size_t(l)].dir = glm::vec3(u(rng), u(rng), u(rng) + 0.5f);
        }
        return j;
    }
};

/// The contract: taken at 1 with its list entry request pushed then; the memory takes it at 2
/// and makes it visible at 2 + M, when the record's p pieces are requested; they are taken at
/// 3 + M ... 2 + M + p and the last is visible at D = 2 + 2M + p; beats D + 1 .. D + n
/// (n = ceil(k / lanes)); the result is visible at D + n + latency.
void checkSingleJob(uint32_t entry, int k, uint32_t lanes, uint32_t latency, uint32_t M,
                    bool shared) {
    Fixture f;
    ASSERT_LT(entry, f.top.tri_ids.size());
    const uint32_t instance = f.top.tri_ids[entry];
    const rtl::TransformJob job = f.job(entry, k, 11 + entry);
    const Outcome o = runOne(f.image, job, lanes, latency, M, shared);
    ASSERT_GE(o.taken.size(), 3u);
    EXPECT_EQ(o.taken[0].cycle, 2u);
    EXPECT_EQ(o.taken[0].req.size, 4u);
    const uint64_t pieces = o.taken.size() - 1;
    for (uint64_t i = 1; i <= pieces; ++i) EXPECT_EQ(o.taken[i].cycle, 2 + M + i);
    const uint64_t D = 2 + 2 * uint64_t(M) + pieces;
    const uint64_t n = (uint64_t(k) + lanes - 1) / lanes;
    EXPECT_EQ(o.visible, D + n + latency) << "visible one cycle early or late";
    EXPECT_EQ(o.stats.beats, n);
    EXPECT_EQ(o.stats.transforms, uint64_t(k));
    EXPECT_EQ(o.stats.record_bytes_requested, 4u + sizeof(InstanceRecord));
    EXPECT_TRUE(o.idle_at_end);
    // The unit claims exactly its beat cycles from the IU when shared, none otherwise.
    std::vector<uint64_t> beats;
    if (shared)
        for (uint64_t c = D + 1; c <= D + n; ++c) beats.push_back(c);
    EXPECT_EQ(o.claimed, beats);
    // Every lane's object ray is the datapath's transform with the instance's record.
    EXPECT_EQ(o.result.instance, instance);
    const InstanceRecord& rec = f.table[instance];
    EXPECT_EQ(std::memcmp(&o.result.record, &rec, sizeof rec), 0);
    for (int l = 0; l < k; ++l) {
        const Ray want = transformRay(rec.to_object, (rec.flags & kInstanceIdentity) != 0,
                                      job.rays[size_t(l)]);
        EXPECT_EQ(std::memcmp(&o.result.rays[size_t(l)], &want, sizeof want), 0) << "lane " << l;
    }
}

TEST(XuCycle, OneBeatOwnDatapath) { checkSingleJob(0, 3, 4, 4, 5, false); }
TEST(XuCycle, ManyBeatsOwnDatapath) { checkSingleJob(1, 37, 4, 6, 3, false); }
TEST(XuCycle, SharedClaimsItsBeats) { checkSingleJob(2, 10, 4, 20, 4, true); }
TEST(XuCycle, LatencyOneLaneOne) { checkSingleJob(0, 5, 1, 1, 2, true); }

TEST(XuConfig, RejectsASharedUnitWithoutAnIssueStage) {
    TransformationUnitConfig cfg;
    cfg.shared = true;
    EXPECT_THROW(TransformationUnit("xu_alone", cfg, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace rtsim::xu
