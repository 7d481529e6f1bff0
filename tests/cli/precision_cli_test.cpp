// The command-line side of precision_test.cpp (tests that run the rtsim program).
// The precision study (sim/study/precision_study.h) and `rtsim precision`: the "float" row is the
// chip's datapath (its work equals a plain golden render's), reduced formats cost extra
// visits and image error against fp64, the work cap stops the rays of a format that blows up
// and says so, and the command writes its files or names a bad format. The long tier runs the
// command on every shared and built-in scene at 64x48.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/test_support.h"

#include "scene/loader.h"
#include "sim/study/precision_study.h"

namespace rtsim {
namespace {
/// The PSNR of every format of a written precision.json is a number or "inf" (a NaN would be
/// written as null), and the work cap flag agrees with the stopped rays.
void expectNoNanAndHonestCap(const nlohmann::json& j) {
    for (const auto& row : j["formats"]) {
        SCOPED_TRACE(row["format"].get<std::string>());
        EXPECT_TRUE(row["psnr_db"].is_number() || row["psnr_db"] == "inf") << row["psnr_db"];
        EXPECT_TRUE(row["extra_traversal_steps"].is_number());
        EXPECT_EQ(row["work_cap_hit"].get<bool>(), row["capped_rays"].get<uint64_t>() > 0);
        EXPECT_GT(row["rays"].get<uint64_t>(), 0u);
    }
}

/// Every shared scene file and every built-in scene.
std::vector<std::string> everyScene() {
    std::vector<std::string> scenes = test::allSharedScenes();
    for (const std::string& b : builtinSceneNames()) scenes.push_back(b);
    return scenes;
}

class LongPrecisionScenes : public testing::TestWithParam<std::string> {};

TEST(PrecisionCommand, BallsFinishesWithTheWorkCapReported) {
    // balls.nff blew up: bf16 took 38.6M traversal steps (5300x fp64's) at 8x6 before the cap.
    const std::string out = test::makeTempDir("precision_balls");
    const test::RunResult r = test::runRtsim(
        "precision " + test::sharedScene("nff/balls.nff") + " --tessellation 0 --width 8 "
        "--height 6 --max-depth 2 --threads 1 --no-hard-cases --formats float,bf16 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("work cap hit: bf16"), std::string::npos) << r.output;
    const auto j = test::readJsonFile(out + "/precision.json");
    EXPECT_EQ(j["work_cap"], kDefaultPrecisionWorkCap);
    EXPECT_TRUE(j["formats"][1]["work_cap_hit"]);
    expectNoNanAndHonestCap(j);
}

TEST(PrecisionCommand, WritesTheTableJsonCsvAndPlot) {
    const std::string out = test::makeTempDir("precision_cmd");
    const test::RunResult r = test::runRtsim(
        "precision cornell --tessellation 0 --width 16 --height 12 --max-depth 1 --threads 1 "
        "--formats float,fp16 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("hard-case matrix"), std::string::npos) << r.output;
    for (const char* f : {"precision.txt", "precision.json", "precision.csv", "precision.png"})
        EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f << "\n" << r.output;
    const auto j = test::readJsonFile(out + "/precision.json");
    EXPECT_EQ(j["formats"][1]["format"], "fp16");
    EXPECT_TRUE(j["formats"][1]["hard_cases"]["watertight"]["closed_mesh_near"]["pass"]);
}

TEST(PrecisionCommand, UnknownFormatIsAnErrorNamingIt) {
    const std::string out = test::makeTempDir("precision_bad");
    const test::RunResult r = test::runRtsim("precision --formats fp16,fp13 --out " + out);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("fp13"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out + "/precision.json"));
}

// The acceptance run of README's table: the default formats and work cap at 64x48.
TEST_P(LongPrecisionScenes, EveryFormatFinishesAt64x48) {
    const std::string out = test::makeTempDir("precision_scene");
    const test::RunResult r = test::runRtsim("precision " + GetParam() +
                                             " --width 64 --height 48 --threads 2 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    const auto j = test::readJsonFile(out + "/precision.json");
    EXPECT_EQ(j["formats"].size(), PrecisionOptions{}.formats.size());
    expectNoNanAndHonestCap(j);
}

INSTANTIATE_TEST_SUITE_P(
    AllScenes, LongPrecisionScenes, testing::ValuesIn(everyScene()),
    [](const testing::TestParamInfo<std::string>& info) {
        // ".../nff/balls.nff" -> "nff_balls"
        const std::filesystem::path p(info.param);
        std::string name = p.has_parent_path()
                               ? p.parent_path().filename().string() + "_" + p.stem().string()
                               : info.param;
        std::replace_if(name.begin(), name.end(),
                        [](char ch) { return !std::isalnum(static_cast<unsigned char>(ch)); },
                        '_');
        return name;
    });

}  // namespace
}  // namespace rtsim
