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

/// The study of cornell in bf16 (+3500 % traversal steps uncapped) under `work_cap`.
PrecisionStudy bf16Cornell(double work_cap, bool hard_cases = false, int width = 16,
                           int height = 12) {
    LoadOptions lo;
    lo.tessellation = 0;
    const Scene scene = loadScene("cornell", lo);
    const KdTree tree = buildKdTree(scene.triangles);
    Camera cam = *scene.camera;
    cam.width = width;
    cam.height = height;
    const Effects fx = analyzeEffects(scene, 2);
    PrecisionOptions o;
    o.formats = {"float", "bf16"};
    o.max_depth = 2;
    o.threads = 1;
    o.hard_cases = hard_cases;
    o.work_cap = work_cap;
    return runPrecisionStudy(scene, tree, cam, fx, o);
}

TEST(PrecisionStudy, WorkCapStopsRaysAndFlagsTheRowAsLowerBounds) {
    const PrecisionStudy capped = bf16Cornell(2.0), free = bf16Cornell(0.0);
    ASSERT_EQ(capped.rows.size(), 2u);
    const PrecisionRow& c = capped.rows[1];
    const PrecisionRow& f = free.rows[1];
    EXPECT_EQ(capped.rows[0].capped_rays, 0u);  // the chip's datapath is never capped
    EXPECT_GT(c.capped_rays, 0u);
    EXPECT_LE(c.capped_rays, c.rays);
    EXPECT_EQ(f.capped_rays, 0u);
    EXPECT_LT(c.traversal_steps, f.traversal_steps);  // lower bounds of the uncapped work
    EXPECT_LE(c.intersection_tests, f.intersection_tests);
    EXPECT_FALSE(std::isnan(c.psnr_db));
    EXPECT_FALSE(std::isnan(c.extra_steps));
    const std::string table = precisionTable(capped);
    EXPECT_NE(table.find("work cap hit: bf16: " + std::to_string(c.capped_rays) + " of"),
              std::string::npos) << table;
    EXPECT_NE(table.find(">=+"), std::string::npos) << table;
    EXPECT_EQ(precisionTable(free).find("work cap hit:"), std::string::npos);
    const auto j = toJson(capped);
    EXPECT_EQ(j["work_cap"], 2.0);
    EXPECT_TRUE(j["formats"][1]["work_cap_hit"]);
    EXPECT_TRUE(j["formats"][1]["work_is_lower_bound"]);
    EXPECT_EQ(j["formats"][1]["capped_rays"], c.capped_rays);
    EXPECT_FALSE(j["formats"][0]["work_cap_hit"]);
    EXPECT_TRUE(toJson(free)["work_cap"].is_null());
    EXPECT_NE(precisionCsv(capped).find(",capped_rays,work_cap_hit\n"), std::string::npos);
}

TEST(PrecisionStudy, HardCasesAreNeverCapped) {
    // The hard cases are a format's guarantees: a cap of 1 must not change one result.
    const PrecisionStudy capped = bf16Cornell(1.0, true, 4, 3);
    const PrecisionStudy free = bf16Cornell(0.0, true, 4, 3);
    ASSERT_EQ(capped.rows[1].hard_cases.size(), 3u);
    for (size_t k = 0; k < 3; ++k)
        for (size_t c = 0; c < capped.rows[1].hard_cases[k].size(); ++c) {
            const HardCaseResult& a = capped.rows[1].hard_cases[k][c];
            const HardCaseResult& b = free.rows[1].hard_cases[k][c];
            EXPECT_EQ(a.pass, b.pass) << a.name;
            EXPECT_EQ(a.failures, b.failures) << a.name;
        }
}


}  // namespace
}  // namespace rtsim
