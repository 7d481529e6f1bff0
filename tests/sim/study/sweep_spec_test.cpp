// The sweep file: expansion of value lists, ranges, zips, deltas and samples into runs, and
// rejection of bad sweep files before any run (no processes are started here).
#include <string>

#include <gtest/gtest.h>

#include "rtl_model/params.h"
#include "sim/study/sweep_spec.h"

using rtsim::parseSweepText;
using rtsim::SweepSpec;

namespace {

SweepSpec parse(const std::string& text) { return parseSweepText(text, "test.toml", "."); }

/// The error message of parsing `text`, or "" if it parsed.
std::string errorOf(const std::string& text) {
    try {
        parse(text);
    } catch (const rtsim::rtl::ConfigError& e) {
        return e.what();
    }
    return "";
}

TEST(SweepSpec, CrossProductOfValueLists) {
    SweepSpec s = parse(R"(
base = "saarcor"
scenes = ["cornell", { scene = "terrain:8", width = 16, height = 12 }]
width = 8
height = 8
[axes]
"caches.node.size_kib" = [4, 8, 16]
"traversal.threads" = [4, 8]
)");
    EXPECT_EQ(s.base, "saarcor");
    ASSERT_EQ(s.runs.size(), 2u * 3u * 2u);
    EXPECT_EQ(s.product_size, 12u);
    EXPECT_EQ(s.swept_keys, (std::vector<std::string>{"caches.node.size_kib", "traversal.threads"}));
    // Scenes outermost, then axes in key order, the last stepping fastest.
    EXPECT_EQ(s.runs[0].scene.scene, "cornell");
    EXPECT_EQ(s.runs[0].scene.width, 8);
    EXPECT_EQ(s.runs[0].value("caches.node.size_kib"), "4");
    EXPECT_EQ(s.runs[0].value("traversal.threads"), "4");
    EXPECT_EQ(s.runs[1].value("traversal.threads"), "8");
    EXPECT_EQ(s.runs[2].value("caches.node.size_kib"), "8");
    EXPECT_EQ(s.runs[6].scene.scene, "terrain:8");
    EXPECT_EQ(s.runs[6].scene.width, 16);
    EXPECT_EQ(s.runs[6].scene.height, 12);
    for (size_t i = 0; i < s.runs.size(); ++i) EXPECT_EQ(s.runs[i].index, int(i));
    std::vector<std::string> args = rtsim::sweepRunArguments(s, s.runs[1]);
    EXPECT_EQ(args, (std::vector<std::string>{"cornell", "--width", "8", "--height", "8",
                                              "--config", "saarcor", "--set",
                                              "caches.node.size_kib=4", "--set",
                                              "traversal.threads=8"}));
}

TEST(SweepSpec, NestedTablesAreDottedKeys) {
    SweepSpec s = parse(R"(
scenes = ["cornell"]
[axes.caches.node]
size_kib = [2, 4]
)");
    ASSERT_EQ(s.runs.size(), 2u);
    EXPECT_EQ(s.runs[1].value("caches.node.size_kib"), "4");
}

TEST(SweepSpec, LinearAndLogRanges) {
    SweepSpec s = parse(R"(
scenes = ["cornell"]
[axes]
"traversal.threads" = { from = 1, to = 64, steps = 7, scale = "log" }
)");
    std::vector<std::string> v;
    for (const auto& r : s.runs) v.push_back(r.value("traversal.threads"));
    EXPECT_EQ(v, (std::vector<std::string>{"1", "2", "4", "8", "16", "32", "64"}));

    s = parse(R"(
scenes = ["cornell"]
[axes]
"dram.latency_ns" = { from = 10.0, to = 40, steps = 4 }
"traversal.step_latency" = { from = 1, to = 4, steps = 7, scale = "linear" }
)");
    // Integer keys are rounded and deduplicated: 1, 1.5, 2, 2.5, 3, 3.5, 4 -> 1 2 3 4
    // (llround: 1.5 -> 2, 2.5 -> 3, 3.5 -> 4).
    ASSERT_EQ(s.runs.size(), 4u * 4u);
    std::vector<std::string> lat, rays;
    for (const auto& r : s.runs) {
        if (r.value("traversal.step_latency") == "1") lat.push_back(r.value("dram.latency_ns"));
        if (r.value("dram.latency_ns") == "10.0") rays.push_back(r.value("traversal.step_latency"));
    }
    EXPECT_EQ(lat, (std::vector<std::string>{"10.0", "20.0", "30.0", "40.0"}));
    EXPECT_EQ(rays, (std::vector<std::string>{"1", "2", "3", "4"}));
}

TEST(SweepSpec, ZippedKeysStepTogether) {
    SweepSpec s = parse(R"(
scenes = ["cornell"]
[axes]
pipelines = [1, 2]
[[zip]]
"packet.rays" = [4, 16, 64]
"traversal.threads" = [64, 16, 4]
)");
    ASSERT_EQ(s.runs.size(), 6u);
    for (const auto& r : s.runs) {
        const int rays = std::stoi(r.value("packet.rays"));
        EXPECT_EQ(std::stoi(r.value("traversal.threads")), 256 / rays);
    }
    EXPECT_EQ(s.runs[0].value("pipelines"), "1");
    EXPECT_EQ(s.runs[3].value("pipelines"), "2");
}

TEST(SweepSpec, DeltasCombine) {
    SweepSpec s = parse(R"(
base = "saarcor"
scenes = ["cornell"]
combine = ["base", "small-caches", "saarcor-fpga + small-caches + fast", "small-caches + big-node"]
[deltas.small-caches]
"caches.node.size_kib" = 2
"caches.triangle.size_kib" = 2
[deltas.big-node.caches.node]
size_kib = 64
[deltas.fast]
"chip.clock_mhz" = 800.0
)");
    ASSERT_EQ(s.runs.size(), 4u);
    EXPECT_TRUE(s.has_combine);
    EXPECT_TRUE(s.runs[0].settings.empty());
    EXPECT_EQ(s.runs[0].base, "saarcor");
    EXPECT_EQ(s.runs[1].value("caches.triangle.size_kib"), "2");
    EXPECT_EQ(s.runs[2].base, "saarcor-fpga");
    EXPECT_EQ(s.runs[2].value("chip.clock_mhz"), "800.0");
    EXPECT_EQ(s.runs[2].combination, "saarcor-fpga + small-caches + fast");
    // A later delta overrides an earlier one's key.
    EXPECT_EQ(s.runs[3].value("caches.node.size_kib"), "64");
    EXPECT_EQ(s.runs[3].value("caches.triangle.size_kib"), "2");
    EXPECT_EQ(s.swept_keys, (std::vector<std::string>{"caches.node.size_kib",
                                                      "caches.triangle.size_kib",
                                                      "chip.clock_mhz"}));
}

TEST(SweepSpec, CombineAsAnAxisCrossesTheOthers) {
    SweepSpec s = parse(R"(
scenes = ["cornell"]
[axes]
combine = ["base", "slow"]
pipelines = [1, 2, 4]
[deltas.slow]
"dram.latency_ns" = 500.0
)");
    ASSERT_EQ(s.runs.size(), 6u);
    EXPECT_EQ(s.runs[0].combination, "base");
    EXPECT_EQ(s.runs[4].combination, "slow");
    EXPECT_EQ(s.runs[4].value("dram.latency_ns"), "500.0");
    EXPECT_EQ(s.runs[4].value("pipelines"), "2");
}

TEST(SweepSpec, SeededSampleIsAReproducibleSubset) {
    const std::string text = R"(
scenes = ["cornell"]
sample = { count = 10, seed = 7 }
[axes]
"caches.node.size_kib" = [1, 2, 4, 8, 16, 32]
"traversal.threads" = [1, 2, 4, 8, 16, 32]
pipelines = [1, 2, 4]
)";
    SweepSpec a = parse(text), b = parse(text);
    EXPECT_EQ(a.product_size, 108u);
    ASSERT_EQ(a.runs.size(), 10u);
    for (size_t i = 0; i < a.runs.size(); ++i) {
        EXPECT_EQ(a.runs[i].product_index, b.runs[i].product_index);
        EXPECT_EQ(a.runs[i].settings, b.runs[i].settings);
        EXPECT_EQ(a.runs[i].index, int(i));
        if (i > 0) {
            EXPECT_LT(a.runs[i - 1].product_index, a.runs[i].product_index);
        }
    }
    std::string other = text;
    other.replace(other.find("seed = 7"), 8, "seed = 8");
    SweepSpec c = parse(other);
    bool same = true;
    for (size_t i = 0; i < c.runs.size(); ++i)
        same = same && c.runs[i].product_index == a.runs[i].product_index;
    EXPECT_FALSE(same);
    // A sample larger than the product is the whole product.
    other = text;
    other.replace(other.find("count = 10"), 10, "count = 500");
    EXPECT_EQ(parse(other).runs.size(), 108u);
}

TEST(SweepSpec, RejectsUnknownKeyNamingIt) {
    const std::string e = errorOf("scenes = [\"cornell\"]\n[axes]\n\"caches.node.sise_kib\" = [4]\n");
    EXPECT_NE(e.find("test.toml:3"), std::string::npos) << e;
    EXPECT_NE(e.find("caches.node.sise_kib"), std::string::npos) << e;
    EXPECT_NE(e.find("not a configuration key"), std::string::npos) << e;
}

TEST(SweepSpec, RejectsEmptyAxis) {
    const std::string e = errorOf("scenes = [\"cornell\"]\n[axes]\npipelines = []\n");
    EXPECT_NE(e.find("pipelines"), std::string::npos) << e;
    EXPECT_NE(e.find("empty axis"), std::string::npos) << e;
}

TEST(SweepSpec, RejectsWrongTypesAndRanges) {
    std::string e = errorOf("scenes = [\"cornell\"]\n[axes]\npipelines = [1, \"many\"]\n");
    EXPECT_NE(e.find("pipelines"), std::string::npos) << e;
    EXPECT_NE(e.find("test.toml:3"), std::string::npos) << e;
    e = errorOf("scenes = [\"cornell\"]\n[axes]\npipelines = [0, 1]\n");  // out of 1..64
    EXPECT_NE(e.find("pipelines"), std::string::npos) << e;
    e = errorOf("scenes = [\"cornell\"]\n[axes]\n\"caches.node.replacement\" = [\"lru\", \"mru\"]\n");
    EXPECT_NE(e.find("caches.node.replacement"), std::string::npos) << e;
    EXPECT_NE(e.find("mru"), std::string::npos) << e;
    e = errorOf("scenes = [\"cornell\"]\n[axes]\npipelines = 4\n");
    EXPECT_NE(e.find("pipelines: an axis must be a list"), std::string::npos) << e;
    e = errorOf("scenes = [\"cornell\"]\n[axes]\n\"caches.node.replacement\" = { from = 1, to = 2, "
                "steps = 2 }\n");
    EXPECT_NE(e.find("numeric"), std::string::npos) << e;
    e = errorOf("scenes = [\"cornell\"]\n[axes]\n\"dram.latency_ns\" = { from = 0, to = 2, "
                "steps = 2, scale = \"log\" }\n");
    EXPECT_NE(e.find("dram.latency_ns: a log range"), std::string::npos) << e;
    e = errorOf("scenes = \"cornell\"\n");
    EXPECT_NE(e.find("scenes"), std::string::npos) << e;
    e = errorOf("scenes = [\"cornell\"]\nwidht = 8\n");
    EXPECT_NE(e.find("widht: unknown sweep field"), std::string::npos) << e;
}

TEST(SweepSpec, RefusesMoreThanAMillionRunsBeforeExpandingThem) {
    // A range of a billion steps and a sample of a billion runs (found by fuzzing: the range
    // was expanded value by value first) are refused at once, naming the bound.
    std::string e = errorOf("scenes = [\"cornell\"]\n[axes]\n\"dram.clock_mhz\" = { from = 100, "
                            "to = 800, steps = 1000000000 }\n");
    EXPECT_NE(e.find("dram.clock_mhz: range needs 'steps', an integer in 1..100000"), std::string::npos) << e;
    e = errorOf("scenes = [\"cornell\"]\nsample = { count = 1000000000, seed = 1 }\n[axes]\n"
                "pipelines = [1, 2]\n");
    EXPECT_NE(e.find("sample.count: expected an integer in 1..1000000"), std::string::npos) << e;
    e = errorOf("scenes = [\"cornell\"]\n[axes]\n\"dram.clock_mhz\" = { from = 100, to = 800, "
                "steps = 1000 }\n\"dram.latency_ns\" = { from = 10, to = 80, steps = 1001 }\n");
    // (Integer ranges drop values that round alike: 1000 and 1001 distinct MHz and ns here.)
    EXPECT_NE(e.find("the cross product has 1001000 runs"), std::string::npos) << e;
}

TEST(SweepSpec, RejectsBadDeltasZipsAndScenes) {
    std::string e = errorOf("scenes = [\"cornell\"]\ncombine = [\"base + tiny\"]\n");
    EXPECT_NE(e.find("'tiny' is not a delta"), std::string::npos) << e;
    e = errorOf("scenes = [\"cornell\"]\n[deltas.tiny]\n\"caches.nod.size_kib\" = 1\n");
    EXPECT_NE(e.find("caches.nod.size_kib"), std::string::npos) << e;
    e = errorOf("scenes = [\"cornell\"]\n[[zip]]\npipelines = [1, 2]\n\"packet.rays\" = [16]\n");
    EXPECT_NE(e.find("pipelines: zip of 2 values, but the zip's first key has 1"), std::string::npos) << e;
    e = errorOf("scenes = [\"cornell\"]\n[axes]\npipelines = [1]\n[[zip]]\npipelines = [1, 2]\n");
    EXPECT_NE(e.find("pipelines: swept by more than one"), std::string::npos) << e;
    e = errorOf("scenes = [\"no-such-scene.obj\"]\n");
    EXPECT_NE(e.find("no-such-scene.obj"), std::string::npos) << e;
    e = errorOf("base = \"saarcore\"\nscenes = [\"cornell\"]\n");
    EXPECT_NE(e.find("base: 'saarcore' is neither a preset nor a file"), std::string::npos) << e;
    e = errorOf("scenes = [\"cornell\"]\n[axes]\npipelines = [1, 2\n");  // TOML syntax
    EXPECT_NE(e.find("test.toml:"), std::string::npos) << e;
    e = errorOf("scenes = [\"cornell\"]\nsample = { count = 0 }\n");
    EXPECT_NE(e.find("sample.count"), std::string::npos) << e;
}

TEST(SweepSpec, RejectsRunsThatFailTheCrossUnitChecks) {
    // 1 KiB of 64-byte lines in 32 ways: 0.5 sets, which the cache's validate refuses.
    const std::string e = errorOf(
        "scenes = [\"cornell\"]\n[axes]\n\"caches.node.size_kib\" = [1, 16]\n"
        "\"caches.node.ways\" = [32]\n");
    EXPECT_NE(e.find("run 0"), std::string::npos) << e;
    EXPECT_NE(e.find("caches.node.size_kib=1"), std::string::npos) << e;
}

}  // namespace
