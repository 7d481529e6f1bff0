// The memory budget (sim/run/memory_budget.h): sizes parse or are refused by name, the
// estimate follows the figures it documents and tracks a real run's peak, and a run estimated
// above --max-memory is refused before anything is allocated or written.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "sim/run/memory_budget.h"
#include "support/test_support.h"

namespace fs = std::filesystem;

namespace rtsim {
namespace {

constexpr double kMiB = 1024.0 * 1024.0, kGiB = 1024.0 * kMiB;

TEST(MemoryBudget, ByteSizesParse) {
    EXPECT_EQ(parseByteSize("123456", "--max-memory"), 123456u);
    EXPECT_EQ(parseByteSize("512M", "--max-memory"), 512ull << 20);
    EXPECT_EQ(parseByteSize("8G", "--max-memory"), 8ull << 30);
    EXPECT_EQ(parseByteSize("8g", "--max-memory"), 8ull << 30);
    EXPECT_EQ(parseByteSize("1.5GiB", "--max-memory"), 3ull << 29);
    EXPECT_EQ(parseByteSize("64KB", "--max-memory"), 64ull << 10);
    EXPECT_EQ(parseByteSize("2T", "--max-memory"), 2ull << 40);
}

TEST(MemoryBudget, BadByteSizesAreRefusedByName) {
    for (const char* bad : {"", "abc", "-1G", "0", "12X", "8GG", "nan", "inf", "1e30", "G"}) {
        try {
            parseByteSize(bad, "--max-memory");
            ADD_FAILURE() << "'" << bad << "' was accepted";
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find("--max-memory: expected a size"), std::string::npos)
                << e.what();
        }
    }
}

TEST(MemoryBudget, EstimateFollowsItsFigures) {
    // Cornell at 16384 x 16384, a golden render: 16 bytes per pixel, 4 GiB, plus the tree,
    // records and what the process holds (the measured peak was 4.3 GB).
    const uint64_t px = 16384ull * 16384ull;
    const MemoryEstimate g = estimateAfterBuild(10252, px, 30000, 15000, FrameUse::Golden);
    EXPECT_GT(g.total(), 4.0 * kGiB);
    EXPECT_LT(g.total() - g.resident, 4.01 * kGiB);
    // The chip's run adds the framebuffer and the second image.
    const MemoryEstimate c = estimateAfterBuild(10252, px, 30000, 15000, FrameUse::Chip);
    EXPECT_NEAR(c.host_images + c.memory_image - g.host_images - g.memory_image,
                (16.0 + 24.0) * double(px), 1.0);
    // Before the build, a large scene's build phase dominates and grows with the threads.
    const MemoryEstimate b1 = estimateBeforeBuild(10'000'000, 64 * 64, 1, FrameUse::Golden);
    const MemoryEstimate b8 = estimateBeforeBuild(10'000'000, 64 * 64, 8, FrameUse::Golden);
    EXPECT_NEAR(b1.kd_build, 149e7, 1.0);
    EXPECT_NEAR(b8.kd_build - b1.kd_build, 35e7, 1.0);
    EXPECT_GT(b1.total(), b1.resident + b1.kd_tree + b1.memory_image + b1.host_images - 1.0);
    EXPECT_GT(residentBytes(), 0u);
    EXPECT_GT(availableMemoryBytes(), 0u);
}

TEST(MemoryBudget, CheckNamesTheFigureTheStageAndTheLimit) {
    const MemoryEstimate e = estimateAfterBuild(1000, 4096ull * 4096ull, 3000, 1500, FrameUse::Chip);
    EXPECT_NO_THROW(checkMemoryBudget(e, uint64_t(e.total()) + 1, "laying out the memory image"));
    try {
        checkMemoryBudget(e, 10 << 20, "laying out the memory image");
        ADD_FAILURE() << "an estimate above the limit passed";
    } catch (const std::runtime_error& ex) {
        const std::string m = ex.what();
        EXPECT_NE(m.find("memory: this run needs about"), std::string::npos) << m;
        EXPECT_NE(m.find("before laying out the memory image"), std::string::npos) << m;
        EXPECT_NE(m.find("--max-memory is 0.01 GiB"), std::string::npos) << m;
    }
}

TEST(MemoryBudget, RunsAboveTheLimitAreRefusedBeforeWritingAnything) {
    const std::string dir = test::makeTempDir("memory_budget");
    for (const std::string cmd : {"golden", "run"}) {
        const std::string out = dir + "/" + cmd;
        const auto r = test::runRtsim(cmd + " cornell --width 256 --height 256 --no-cache "
                                      "--max-memory 10M --out " + out);
        EXPECT_EQ(r.status, 2) << r.output;
        EXPECT_NE(r.output.find("memory: this run needs about"), std::string::npos) << r.output;
        EXPECT_NE(r.output.find("before building the kd-tree"), std::string::npos) << r.output;
        EXPECT_FALSE(fs::exists(out)) << cmd << " left " << out;
    }
    const auto bad = test::runRtsim("golden cornell --max-memory 12X --out " + dir + "/bad");
    EXPECT_EQ(bad.status, 2) << bad.output;
    EXPECT_NE(bad.output.find("--max-memory: expected a size"), std::string::npos) << bad.output;
    const auto ok = test::runRtsim("golden cornell --width 32 --height 32 --max-memory 4G --out " +
                                   dir + "/ok");
    EXPECT_EQ(ok.status, 0) << ok.output;
    EXPECT_TRUE(fs::exists(dir + "/ok/golden.json"));
}

/// The largest resident set of the children waited for so far, in bytes.
double childrenPeakBytes() {
    rusage u{};
    getrusage(RUSAGE_CHILDREN, &u);
    return double(u.ru_maxrss) * 1024.0;
}

TEST(MemoryBudget, EstimateTracksTheMeasuredPeakOfAFrame) {
    // The frame phase of a golden render grows by 16 bytes per pixel; the measured growth of
    // the peak from a tiny frame to a large one is within a factor of 1.5 of the estimate's.
    const std::string dir = test::makeTempDir("memory_budget_peak");
    const auto tiny = test::runRtsim("golden cornell --width 16 --height 16 --threads 1 --out " + dir + "/tiny");
    ASSERT_EQ(tiny.status, 0) << tiny.output;
    const double tiny_peak = childrenPeakBytes();
    const int side = 2048;
    const auto big = test::runRtsim("golden cornell --width " + std::to_string(side) + " --height " +
                                    std::to_string(side) + " --max-depth 1 --out " + dir + "/big");
    ASSERT_EQ(big.status, 0) << big.output;
    const double growth = childrenPeakBytes() - tiny_peak;
    const double px = double(side) * side;
    const double estimated = estimateAfterBuild(0, uint64_t(px), 0, 0, FrameUse::Golden).host_images -
                             estimateAfterBuild(0, 256, 0, 0, FrameUse::Golden).host_images;
    EXPECT_GT(growth, estimated / 1.5) << "measured " << growth / kMiB << " MiB, estimated " << estimated / kMiB;
    EXPECT_LT(growth, estimated * 1.5) << "measured " << growth / kMiB << " MiB, estimated " << estimated / kMiB;
}

}  // namespace
}  // namespace rtsim
