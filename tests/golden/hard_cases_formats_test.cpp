// The hard-case suite (golden/hard_cases.h) for every format and every triangle test: each
// combination's pass matrix is printed, every combination is free of NaN hits (and returns:
// nothing hangs), and every case documented as guaranteed for a combination passes.
#include <cctype>
#include <cstdio>
#include <optional>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "golden/hard_cases.h"

namespace rtsim {
namespace {

/// "float" is the chip's float datapath; the others run the emulated datapaths, both in the
/// named format (DatapathFormats::both: conservative traversal).
std::optional<DatapathFormats> formatsOf(const std::string& name) {
    if (name == "float") return std::nullopt;
    return DatapathFormats::both(parseNumberFormat(name));
}

/// One (format name, triangle test) combination.
using Combination = std::tuple<const char*, TriangleTestKind>;

class HardCasesInFormat : public testing::TestWithParam<Combination> {};

TEST_P(HardCasesInFormat, GuaranteesHoldAndNoNaN) {
    const char* name = std::get<0>(GetParam());
    const TriangleTestKind test = std::get<1>(GetParam());
    const std::optional<DatapathFormats> formats = formatsOf(name);
    const std::vector<HardCaseResult> results = runHardCases(formats, test);
    ASSERT_EQ(results.size(), hardCaseNames().size());
    std::string line;
    for (const HardCaseResult& r : results) {
        const bool guaranteed = hardCaseGuaranteed(r.name, formats, test);
        line += (r.pass ? "+" : guaranteed ? "!" : "-");
        EXPECT_GT(r.rays, 0u) << r.name;
        EXPECT_EQ(r.nan_hits, 0u) << r.name;
        if (guaranteed) {
            EXPECT_TRUE(r.pass) << r.name << ": " << r.failures << " of " << r.rays
                                << " rays broke a documented guarantee";
        }
    }
    std::printf("[ %-14s %-15s] %s\n", name, triangleTestName(test), line.c_str());
}

INSTANTIATE_TEST_SUITE_P(
    Formats, HardCasesInFormat,
    testing::Combine(testing::Values("float", "fp64", "fp32", "fp24", "fp16", "bf16",
                                     "float:e6m9:rz", "fixed:16.16"),
                     testing::Values(TriangleTestKind::Watertight,
                                     TriangleTestKind::MollerTrumbore,
                                     TriangleTestKind::UnitTriangle)),
    [](const testing::TestParamInfo<Combination>& info) {
        std::string n = std::string(std::get<0>(info.param)) + "_" +
                        triangleTestName(std::get<1>(info.param));
        for (char& c : n)
            if (!isalnum(static_cast<unsigned char>(c))) c = '_';
        return n;
    });

TEST(HardCasesInFormat, FloatDatapathAndFp32EmulationAgreeCaseByCase) {
    DatapathFormats exact = DatapathFormats::both(NumberFormat::fp32());
    exact.traversal.conservative = false;
    exact.traversal.slack = kTraversalSlack;
    const auto a = runHardCases(std::nullopt, TriangleTestKind::Watertight);
    const auto b = runHardCases(exact, TriangleTestKind::Watertight);
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].pass, b[i].pass) << a[i].name;
        EXPECT_EQ(a[i].failures, b[i].failures) << a[i].name;
        EXPECT_EQ(a[i].rays, b[i].rays) << a[i].name;
    }
}

TEST(HardCasesInFormat, GuaranteeTableSaysWhatTheHeaderSays) {
    const auto fp16 = formatsOf("fp16"), fp32 = formatsOf("fp32");
    EXPECT_TRUE(hardCaseGuaranteed("closed_mesh_near", fp16, TriangleTestKind::Watertight));
    EXPECT_FALSE(hardCaseGuaranteed("closed_mesh_far", fp16, TriangleTestKind::Watertight));
    EXPECT_TRUE(hardCaseGuaranteed("closed_mesh_far", fp32, TriangleTestKind::Watertight));
    EXPECT_FALSE(hardCaseGuaranteed("closed_mesh_near", fp32, TriangleTestKind::MollerTrumbore));
    EXPECT_TRUE(hardCaseGuaranteed("axis_parallel_rays", fp16, TriangleTestKind::UnitTriangle));
    EXPECT_FALSE(hardCaseGuaranteed("secondary_self_hit", fp16, TriangleTestKind::Watertight));
    // The format-scaled ray offset: guaranteed where the tests' products do not overflow.
    EXPECT_TRUE(hardCaseGuaranteed("secondary_self_hit", formatsOf("bf16"),
                                   TriangleTestKind::Watertight));
    EXPECT_TRUE(hardCaseGuaranteed("secondary_self_hit", formatsOf("fp24"),
                                   TriangleTestKind::Watertight));
    EXPECT_FALSE(hardCaseGuaranteed("secondary_self_hit", formatsOf("float:e6m9"),
                                    TriangleTestKind::Watertight));
    EXPECT_FALSE(hardCaseGuaranteed("secondary_self_hit", formatsOf("fixed:16.16"),
                                    TriangleTestKind::Watertight));
    EXPECT_TRUE(hardCaseGuaranteed("nan_inf_rays", formatsOf("fixed:16.16"),
                                   TriangleTestKind::MollerTrumbore));
    EXPECT_FALSE(hardCaseGuaranteed("no_such_case", fp32, TriangleTestKind::Watertight));
}

}  // namespace
}  // namespace rtsim
