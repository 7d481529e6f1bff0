// The command-line side of trace_ray_test.cpp (tests that run the rtsim program).
// Ray traces (traces/ray_trace.h) and replay (rtsim replay, traces/ray_source.h): the binary
// format round trip and its error checks, the traversal image hash, and replay exactness —
// replaying a recorded run reproduces its traversal and intersection work counters exactly
// (per pipeline under the recording's configuration, in total when merged onto one pipeline,
// and at either pace); a trace of another scene is refused with exit status 2.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"
#include "traces/ray_trace.h"

namespace fs = std::filesystem;
using rtsim::test::makeRay;
using rtsim::test::makeTempDir;
using rtsim::test::readJsonFile;
using rtsim::test::runRtsim;
namespace tr = rtsim::traces;
namespace rtl = rtsim::rtl;

namespace {
/// The work counters a replay must reproduce, per pipeline.
const char* const kTuWork[] = {"packets", "rays", "results", "traversal_steps", "lane_steps",
                               "leaves_visited", "empty_leaves_visited", "lane_leaf_visits",
                               "intersection_results", "node_requests", "stack_pushes",
                               "stack_pops", "early_terminated_lanes", "max_stack_depth"};
const char* const kLuWork[] = {"leaf_requests", "ids", "line_requests", "list_bytes_requested"};
const char* const kIuWork[] = {"jobs", "results", "lane_tests", "hits", "record_requests",
                               "record_bytes_requested"};

uint64_t at(const nlohmann::json& j, const std::string& dotted) {
    const nlohmann::json* n = &j;
    size_t start = 0;
    for (size_t dot; (dot = dotted.find('.', start)) != std::string::npos; start = dot + 1) {
        n = &n->at(dotted.substr(start, dot - start));
    }
    return n->at(dotted.substr(start)).get<uint64_t>();
}

/// Every work counter of pipeline p of `run` equals that of pipeline q of `replay` (or, with
/// q < 0, the sum of the recording's pipelines equals `replay`'s pipeline 0).
void expectSameWork(const nlohmann::json& run, const nlohmann::json& replay, int pipelines,
                    bool per_pipeline) {
    auto compare = [&](const char* unit, const char* counter) {
        uint64_t want = 0;
        for (int p = 0; p < pipelines; ++p) {
            const std::string name =
                "pipeline" + std::to_string(p) + "." + unit + "." + counter;
            const uint64_t v = at(run["stats"], name);
            if (per_pipeline)
                EXPECT_EQ(at(replay["stats"], name), v) << name;
            else if (std::string(counter) == "max_stack_depth")
                want = std::max(want, v);
            else
                want += v;
        }
        if (!per_pipeline) {
            const std::string name = std::string("pipeline0.") + unit + "." + counter;
            EXPECT_EQ(at(replay["stats"], name), want) << name << " (all pipelines merged)";
        }
    };
    for (const char* c : kTuWork) compare("tu", c);
    for (const char* c : kLuWork) compare("lu", c);
    for (const char* c : kIuWork) compare("iu", c);
    for (const char* kind : {"primary", "shadow", "reflection", "refraction"}) {
        EXPECT_EQ(replay["rays"][kind], run["rays"][kind]) << kind;
        EXPECT_EQ(replay["packets"][kind], run["packets"][kind]) << kind;
    }
    for (const char* cache : {"node", "list", "triangle"})
        EXPECT_EQ(replay["caches"][cache]["accesses"], run["caches"][cache]["accesses"]) << cache;
    EXPECT_EQ(replay["traversal"]["steps_per_ray"], run["traversal"]["steps_per_ray"]);
    EXPECT_EQ(replay["traversal"]["tests_per_ray"], run["traversal"]["tests_per_ray"]);
}

/// Records cornell 32x32 on two pipelines with 16-ray packets (shadows, reflection and
/// refraction), then replays it three ways.
TEST(Replay, ReproducesTheRunsTraversalAndIntersectionWork) {
    const std::string dir = makeTempDir("replay_exact");
    const std::string rays = dir + "/cornell.rtrays";
    const std::string cfg = "--set pipelines=2 --set packet.rays=16 --set traversal.threads=4";
    auto run = runRtsim("run cornell --width 32 --height 32 " + cfg + " --record-rays " + rays +
                        " --out " + dir + "/run");
    ASSERT_EQ(run.status, 0) << run.output;
    const nlohmann::json r = readJsonFile(dir + "/run/stats.json");
    const tr::RayTrace trace = tr::readRayTrace(rays);
    EXPECT_EQ(trace.identity.width, 32u);
    EXPECT_EQ(trace.identity.pipelines, 2u);
    EXPECT_EQ(trace.identity.lanes, 16u);
    uint64_t packets = 0, rays_total = 0;
    for (const char* kind : {"primary", "shadow", "reflection", "refraction"}) {
        packets += r["packets"][kind].get<uint64_t>();
        rays_total += r["rays"][kind].get<uint64_t>();
    }
    EXPECT_EQ(trace.packets.size(), packets);
    EXPECT_EQ(trace.rays.size(), rays_total);
    EXPECT_GT(r["rays"]["shadow"].get<uint64_t>(), 0u);
    EXPECT_GT(r["rays"]["refraction"].get<uint64_t>(), 0u);
    for (size_t i = 1; i < trace.packets.size(); ++i)
        ASSERT_LE(trace.packets[i - 1].cycle, trace.packets[i].cycle) << "packet " << i;

    // As fast as the traversal units take them, on the recording's configuration.
    auto asap = runRtsim("replay " + rays + " cornell " + cfg + " --out " + dir + "/asap");
    ASSERT_EQ(asap.status, 0) << asap.output;
    const nlohmann::json a = readJsonFile(dir + "/asap/stats.json");
    EXPECT_EQ(a["command"], "replay");
    EXPECT_FALSE(a["caches"].contains("shading"));
    EXPECT_TRUE(a["units"].contains("source"));
    EXPECT_FALSE(a["units"].contains("rgs"));
    EXPECT_EQ(a["frame"]["pixels"], 0);
    expectSameWork(r, a, 2, true);
    // No shading traffic: the replay's DRAM reads are the traversal caches' fills only.
    uint64_t fills = 0;
    for (const char* cache : {"node", "list", "triangle"})
        fills += a["caches"][cache]["bytes_from_below"].get<uint64_t>();
    EXPECT_EQ(a["dram"]["bytes_read"].get<uint64_t>(), fills);
    EXPECT_EQ(a["dram"]["bytes_written"].get<uint64_t>(), 0u);

    // At the recorded cycles: never earlier than recorded, so the frame is no shorter than
    // the last packet's recorded entry.
    auto paced = runRtsim("replay " + rays + " cornell " + cfg + " --pace recorded --out " + dir +
                          "/paced");
    ASSERT_EQ(paced.status, 0) << paced.output;
    const nlohmann::json pc = readJsonFile(dir + "/paced/stats.json");
    expectSameWork(r, pc, 2, true);
    EXPECT_GT(pc["frame"]["cycles"].get<uint64_t>(), trace.packets.back().cycle);

    // Both recorded pipelines merged onto one (in recorded order): the same total work.
    auto merged = runRtsim("replay " + rays +
                           " cornell --set packet.rays=16 --set traversal.threads=4 --out " + dir +
                           "/merged");
    ASSERT_EQ(merged.status, 0) << merged.output;
    expectSameWork(r, readJsonFile(dir + "/merged/stats.json"), 2, false);
}

TEST(Replay, AnotherSceneOrTestOrNarrowerPacketsIsAnError) {
    const std::string dir = makeTempDir("replay_mismatch");
    const std::string rays = dir + "/c.rtrays";
    auto run = runRtsim("run cornell --width 8 --height 8 --max-depth 1 --record-rays " + rays +
                        " --out " + dir + "/run");
    ASSERT_EQ(run.status, 0) << run.output;
    auto other = runRtsim("replay " + rays + " terrain:8 --out " + dir + "/terrain");
    EXPECT_EQ(other.status, 2) << other.output;
    EXPECT_NE(other.output.find("recorded against another kd-tree"), std::string::npos)
        << other.output;
    EXPECT_FALSE(fs::exists(dir + "/terrain/stats.json"));
    auto test = runRtsim("replay " + rays + " cornell --set intersection.test=unit-triangle --out " +
                         dir + "/test");
    EXPECT_EQ(test.status, 2) << test.output;
    EXPECT_NE(test.output.find("intersection.test = unit-triangle"), std::string::npos)
        << test.output;
    auto narrow = runRtsim("replay " + rays + " cornell --set packet.rays=4 --out " + dir + "/n");
    EXPECT_EQ(narrow.status, 2) << narrow.output;
    EXPECT_NE(narrow.output.find("do not fit packet.rays = 4"), std::string::npos) << narrow.output;
    auto garbage = runRtsim("replay " + dir + "/run/stats.json --out " + dir + "/g");
    EXPECT_EQ(garbage.status, 2) << garbage.output;
    EXPECT_NE(garbage.output.find("not a valid rtsim ray trace"), std::string::npos)
        << garbage.output;
}

}  // namespace
