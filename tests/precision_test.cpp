// The precision study (sim/precision_study.h) and `rtsim precision`: the "float" row is the
// chip's datapath (its work equals a plain golden render's), reduced formats cost extra
// visits and image error against fp64, and the command writes its files or names a bad format.
#include <algorithm>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "test_support.h"

#include "scene/loader.h"
#include "sim/precision_study.h"

namespace rtsim {
namespace {

TEST(PrecisionStudy, FloatRowIsTheChipAndReducedFormatsCostWork) {
    LoadOptions lo;
    lo.tessellation = 0;
    const Scene scene = loadScene("cornell", lo);
    const KdTree tree = buildKdTree(scene.triangles);
    ASSERT_TRUE(scene.camera.has_value());
    Camera cam = *scene.camera;
    cam.width = 24;
    cam.height = 18;
    const Effects fx = analyzeEffects(scene, 2);
    PrecisionOptions o;
    o.formats = {"float", "fp16", "bf16"};
    o.max_depth = 2;
    o.threads = 1;
    o.hard_cases = false;
    const PrecisionStudy s = runPrecisionStudy(scene, tree, cam, fx, o);
    ASSERT_EQ(s.rows.size(), 3u);
    GoldenOptions g;
    g.threads = 1;
    g.max_depth = 2;
    const GoldenImage chip = renderGolden(scene, tree, cam, fx, g);
    EXPECT_EQ(s.rows[0].traversal_steps, chip.counters.traversal_steps);
    EXPECT_EQ(s.rows[0].intersection_tests, chip.counters.intersection_tests);
    EXPECT_EQ(s.rows[0].traversal_area, 1.0);
    EXPECT_GT(s.rows[0].psnr_db, s.rows[2].psnr_db);  // fp32 is closer to fp64 than bf16
    for (size_t i = 1; i < 3; ++i) {
        EXPECT_GT(s.rows[i].extra_steps, 0.0) << s.rows[i].format;  // conservative widening
        EXPECT_LT(s.rows[i].traversal_area, 1.0) << s.rows[i].format;
        EXPECT_LT(s.rows[i].intersection_area, 0.5) << s.rows[i].format;
    }
    const std::string table = precisionTable(s);
    for (const char* f : {"float", "fp16", "bf16"}) EXPECT_NE(table.find(f), std::string::npos);
    EXPECT_EQ(toJson(s)["formats"].size(), 3u);
    const std::string csv = precisionCsv(s);
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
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

}  // namespace
}  // namespace rtsim
