// `rtsim golden --two-level` and `--frames N --frame-time T`: the two-level form's report and
// a frame sequence of an animated scene, with its per-frame rebuild cost.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace fs = std::filesystem;

namespace rtsim {
namespace {

const std::string kAnimated = std::string(RTSIM_TEST_DATA) + "/gltf/animated_instances.gltf";

TEST(CliTwoLevel, GoldenReportsTheTwoLevelForm) {
    const std::string out = test::makeTempDir("cli_two_level");
    const test::RunResult r = test::runRtsim("golden " + test::sharedScene("gltf/SimpleMeshes.gltf") +
                                             " --two-level --width 48 --height 32 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("two-level        1 objects, 2 instances"), std::string::npos)
        << r.output;
    const nlohmann::json j = test::readJsonFile(out + "/golden.json");
    EXPECT_EQ(j["two_level"]["instances"], 2);
    EXPECT_EQ(j["two_level"]["stored_triangles"], 1);
    EXPECT_EQ(j["two_level"]["flattened_triangles"], 2);
    EXPECT_GT(j["traversal"]["instance_visits"].get<uint64_t>(), 0u);
    EXPECT_GT(j["two_level"]["memory_image"]["total_bytes"].get<uint64_t>(), 0u);
    EXPECT_NE(r.output.find("memory image"), std::string::npos);
    // Without the flag golden.json is as before: no two-level keys.
    const std::string flat = test::makeTempDir("cli_two_level_flat");
    ASSERT_EQ(test::runRtsim("golden " + test::sharedScene("gltf/SimpleMeshes.gltf") +
                             " --width 48 --height 32 --out " + flat).status, 0);
    const nlohmann::json f = test::readJsonFile(flat + "/golden.json");
    EXPECT_FALSE(f.contains("two_level"));
    EXPECT_FALSE(f["traversal"].contains("instance_visits"));
}

TEST(CliTwoLevel, FrameSequenceOfAnAnimatedScene) {
    for (const char* form : {"--two-level", ""}) {
        const std::string out = test::makeTempDir("cli_sequence");
        const test::RunResult r = test::runRtsim("golden " + kAnimated + " " + form +
                                                 " --frames 3 --frame-time 0.75 --width 40 "
                                                 "--height 30 --threads 1 --out " + out);
        ASSERT_EQ(r.status, 0) << r.output;
        for (const char* f : {"frame_0000.png", "frame_0002.exr", "sequence.json", "summary.txt"})
            EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
        const nlohmann::json j = test::readJsonFile(out + "/sequence.json");
        const auto& frames = j["sequence"]["per_frame"];
        ASSERT_EQ(frames.size(), 3u);
        EXPECT_DOUBLE_EQ(frames[2]["time"].get<double>(), 1.5);
        EXPECT_EQ(frames[1]["instances"], 5);
        EXPECT_EQ(frames[0]["rays"]["primary"], 40 * 30);
        for (const auto& fr : frames) EXPECT_GE(fr["rebuild_seconds"].get<double>(), 0.0);
        EXPECT_EQ(j["sequence"]["totals"]["rays"]["primary"], 3 * 40 * 30);
        EXPECT_EQ(j["two_level"].get<bool>(), std::string(form) == "--two-level");
        EXPECT_EQ(j["scene"]["animation_channels"], 3);
    }
    // The built-in dynamic scene runs as a sequence too.
    const std::string out = test::makeTempDir("cli_orbit");
    const test::RunResult r = test::runRtsim("golden orbit:3 --two-level --frames 2 --width 32 "
                                             "--height 24 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("2 frames"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace rtsim

namespace rtsim {
namespace {

// `--time T` poses the scene: the same frame as the golden sequence's frame at T.
TEST(CliTwoLevel, TimeOptionPosesTheScene) {
    const std::string seq = test::makeTempDir("cli_time_seq");
    ASSERT_EQ(test::runRtsim("golden " + kAnimated + " --frames 2 --frame-time 1.25 --width 40 "
                             "--height 30 --out " + seq).status, 0);
    const std::string one = test::makeTempDir("cli_time_one");
    ASSERT_EQ(test::runRtsim("golden " + kAnimated + " --time 1.25 --width 40 --height 30 --out " +
                             one).status, 0);
    // Pixel for pixel (the files' headers may differ: compare the images, not the bytes).
    const test::RunResult same =
        test::runRtsim("compare " + seq + "/frame_0001.exr " + one + "/image.exr");
    EXPECT_NE(same.output.find("result            match"), std::string::npos) << same.output;
    const test::RunResult bad = test::runRtsim("golden " + kAnimated + " --time nan --out " + one);
    EXPECT_NE(bad.status, 0);
    EXPECT_NE(bad.output.find("--time"), std::string::npos) << bad.output;
}

// `rtsim run --frames`: the chip over a sequence, one child run per frame, each bit-exact
// against the golden model of its pose.
TEST(CliTwoLevel, RunSimulatesTheChipOverASequence) {
    const std::string out = test::makeTempDir("cli_run_frames");
    const test::RunResult r = test::runRtsim("run " + kAnimated + " --frames 3 --frame-time 0.8 "
                                             "--width 32 --height 24 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = test::readJsonFile(out + "/sequence.json");
    const auto& frames = j["sequence"]["per_frame"];
    ASSERT_EQ(frames.size(), 3u);
    uint64_t cycles = 0;
    for (const auto& f : frames) {
        EXPECT_TRUE(f["image_exact"].get<bool>()) << f.dump();
        EXPECT_GT(f["cycles"].get<uint64_t>(), 0u);
        EXPECT_TRUE(fs::exists(out + "/" + f["dir"].get<std::string>() + "/stats.json"));
        cycles += f["cycles"].get<uint64_t>();
    }
    EXPECT_DOUBLE_EQ(frames[2]["time"].get<double>(), 1.6);
    EXPECT_EQ(j["sequence"]["totals"]["cycles"].get<uint64_t>(), cycles);
    // The mover is elsewhere in each frame: the frames are not all the same.
    EXPECT_FALSE(frames[0]["cycles"] == frames[1]["cycles"] && frames[1]["cycles"] == frames[2]["cycles"]);
    const test::RunResult bad = test::runRtsim("run " + kAnimated + " --frames 2 --vcd x.vcd --out " + out);
    EXPECT_EQ(bad.status, 2) << bad.output;
}

}  // namespace
}  // namespace rtsim
