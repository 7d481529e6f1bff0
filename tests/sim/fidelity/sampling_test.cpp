// Sampled simulation (sim/fidelity/sampling/sampling.h, rtsim run --sample) and rtsim fidelity:
// the design stratifies blocks by work (equal-work strata, two blocks each, the last block and
// outsized blocks certain) with each measured block's warm-up before it; the estimator is
// exact when cost is an affine function of work or every tile is measured, unbiased on noisy
// synthetic frames with intervals that cover the truth at their level; a sampled chip run
// renders its tiles bit-exact, and sampling every tile reproduces the full frame's cycles,
// DRAM bytes and hit rates; bad input is an error.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "support/test_support.h"

#include "sim/study/fidelity_table.h"
#include "sim/fidelity/sampling/sampling.h"
#include "sim/fidelity/sampling/sequential_run.h"

namespace rtsim {
namespace {

TEST(SampleSpec, ParsesFractionsAndCountsAndRejectsTheRest) {
    EXPECT_DOUBLE_EQ(parseSampleSpec("1/16").fraction, 1.0 / 16.0);
    EXPECT_DOUBLE_EQ(parseSampleSpec("0.25").fraction, 0.25);
    EXPECT_EQ(parseSampleSpec("256").tiles, 256u);
    EXPECT_EQ(parseSampleSpec("256").fraction, 0.0);
    for (const char* bad : {"0", "2/1", "1/0", "abc", "-3", "1.5", "", "1/", "3.5e9x"})
        EXPECT_THROW(parseSampleSpec(bad), std::invalid_argument) << bad;
}

/// A frame's tiles' work: lumpy, like an image's (runs of cheap background, bursts of costly
/// geometry), from a seeded generator.
std::vector<double> lumpyWork(uint32_t tiles, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::vector<double> w(tiles);
    double level = 100;
    for (uint32_t t = 0; t < tiles; ++t) {
        if (rng() % 16 == 0) level = double(rng() % 2000);
        w[t] = level * (0.5 + double(rng() % 1000) / 1000.0);
    }
    return w;
}

TEST(SamplePlan, StrataOfEqualWorkTwoBlocksEachTheFirstAndLastBlocksCertain) {
    const std::vector<double> work = lumpyWork(4096, 5);
    SampleSpec spec = parseSampleSpec("1/16");
    spec.seed = 7;
    const SamplePlan p = planSample(work, spec, 4, 16);
    EXPECT_EQ(p.chunk, 16u);   // the tiles in flight
    EXPECT_EQ(p.warmup, 8u);   // half a block before
    EXPECT_EQ(p.cooldown, 8u); // and after
    EXPECT_EQ(p.measuredTiles(), 256u);
    ASSERT_GE(p.strata.size(), 2u);
    EXPECT_TRUE(p.strata[0].certain);
    // The frame's tail (its last 16 tiles, in flight when it drains) is measured, with
    // certainty.
    ASSERT_GE(p.measured.size(), 2u);
    EXPECT_EQ(p.tail_tiles, 16u);
    EXPECT_EQ(p.measured.back().block, 4096u / 16 - 1);
    EXPECT_EQ(p.measured.back().stratum, 0u);
    // So is its head (its first 16 tiles, in flight while the chip's schedule settles): the
    // sampled run starts as the frame does.
    EXPECT_EQ(p.head_tiles, 16u);
    EXPECT_EQ(p.measured.front().block, 0u);
    EXPECT_EQ(p.measured.front().stratum, 0u);
    EXPECT_EQ(p.strata[0].blocks, 2u);
    EXPECT_EQ(p.drawn_rendered, p.positions.size());
    // Strata: at least two blocks, two or more measured; about equal totals of work.
    uint32_t blocks = 0;
    double lo = 1e300, hi = 0;
    for (size_t h = 0; h < p.strata.size(); ++h) {
        blocks += p.strata[h].blocks;
        if (h == 0) continue;
        EXPECT_GE(p.strata[h].blocks, 2u);
        EXPECT_GE(p.strata[h].sampled, 2u);
        lo = std::min(lo, p.strata[h].aux);
        hi = std::max(hi, p.strata[h].aux);
    }
    EXPECT_EQ(blocks, 4096u / 16);
    EXPECT_LT(hi, 2.5 * lo) << "strata of very unequal work";
    std::vector<uint32_t> per_stratum(p.strata.size(), 0);
    for (const SampleBlock& b : p.measured) ++per_stratum[b.stratum];
    for (size_t h = 0; h < p.strata.size(); ++h) EXPECT_EQ(per_stratum[h], p.strata[h].sampled);
    // Each measured block is rendered between its warm-up and cool-down tiles; nothing else is.
    std::set<uint32_t> rendered(p.positions.begin(), p.positions.end());
    EXPECT_EQ(rendered.size(), p.positions.size());
    std::set<uint32_t> expect;
    for (const SampleBlock& b : p.measured) {
        EXPECT_EQ(b.first, b.block * 16);
        for (uint32_t t = b.first >= 8 ? b.first - 8 : 0; t < std::min(4096u, b.first + b.tiles + 8); ++t)
            expect.insert(t);
    }
    EXPECT_EQ(rendered, expect);
    EXPECT_TRUE(std::is_sorted(p.positions.begin(), p.positions.end()));
    // The draw is the seed's.
    EXPECT_EQ(planSample(work, spec, 4, 16).positions, p.positions);
    spec.seed = 8;
    EXPECT_NE(planSample(work, spec, 4, 16).positions, p.positions);
}

TEST(SamplePlan, SmallSamplesWholeFramesAndErrors) {
    const std::vector<double> work = lumpyWork(100, 1);
    // A tiny sample still gets the frame's head and tail (its first and last 14 tiles in
    // flight: blocks of 4, the frame's last one partial) and 8 blocks drawn at random (4
    // strata of 2), so that the interval means something.
    SampleSpec tiny_spec = parseSampleSpec("1");
    tiny_spec.chunk = 4;
    const SamplePlan tiny = planSample(lumpyWork(398, 1), tiny_spec, 1, 14);
    EXPECT_GE(tiny.strata.size(), 5u);
    EXPECT_EQ(tiny.tail_tiles, 14u);
    EXPECT_EQ(tiny.head_tiles, 16u);
    EXPECT_EQ(tiny.strata[0].blocks, 8u);
    EXPECT_EQ(tiny.measured.size(), 8u + 8u);
    EXPECT_LT(tiny.positions.size(), 398u / 2);
    // The same sample of a frame a quarter that size would render more than half of it:
    // it saves less than half the time, so the frame is simulated whole (exact figures).
    const SamplePlan most = planSample(lumpyWork(98, 1), tiny_spec, 1, 14);
    EXPECT_GT(most.drawn_rendered, 98u / 2);
    EXPECT_EQ(most.positions.size(), 98u);
    EXPECT_EQ(most.measuredTiles(), 98u);
    EXPECT_EQ(most.strata.size(), 1u);
    // The whole frame: every block certain.
    const SamplePlan all = planSample(work, parseSampleSpec("1/1"), 1, 16);
    EXPECT_EQ(all.strata.size(), 1u);
    EXPECT_EQ(all.measuredTiles(), 100u);
    EXPECT_EQ(all.positions.size(), 100u);
    // A block far costlier than a stratum's share is measured with certainty.
    std::vector<double> spike(400, 10.0);
    for (uint32_t t = 80; t < 82; ++t) spike[t] = 1e6;
    const SamplePlan sp = planSample(spike, parseSampleSpec("1/10"), 1, 16);
    bool spike_certain = false;
    for (const SampleBlock& b : sp.measured) spike_certain |= b.first == 80 && b.stratum == 0;
    EXPECT_TRUE(spike_certain);
    EXPECT_THROW(planSample(work, parseSampleSpec("101"), 1, 16), std::invalid_argument);
    EXPECT_THROW(planSample({}, parseSampleSpec("1/2"), 1, 16), std::invalid_argument);
}

/// The pixels of tile t of a frame: every 8th tile is a partial one at the image's edge.
double tilePixels(size_t t) { return t % 8 == 7 ? 16.0 : 64.0; }

/// tilePixels of each of `tiles` tiles.
std::vector<double> framePixels(size_t tiles) {
    std::vector<double> pixels(tiles);
    for (size_t t = 0; t < pixels.size(); ++t) pixels[t] = tilePixels(t);
    return pixels;
}

/// A sampled run on one pipeline whose tiles run one after the other (rtsim::sequentialRun),
/// tile k costing cost[k] cycles, reading 10 bytes per cycle and writing 16 bytes per pixel.
SequentialRun sequentialRun(const SamplePlan& p, const std::vector<double>& cost) {
    std::vector<double> written = framePixels(cost.size());
    for (double& w : written) w *= 16;
    return rtsim::sequentialRun(p, cost, written, 10.0);
}

SampleEstimate estimateSequential(const SamplePlan& p, const SequentialRun& r,
                                  const std::vector<double>& work) {
    return estimateFrame(p, r.sampledRun(), work, framePixels(work.size()));
}

/// One seeded draw of a 1/16 sample of `work`'s frame in blocks of `chunk` tiles (0: the
/// default), on one pipeline of 16 trees in flight, and its shares estimate from a sequential
/// run of tiles costing `cost`.
SampleEstimate drawAndEstimate(const std::vector<double>& work, const std::vector<double>& cost,
                               uint64_t seed, uint32_t chunk) {
    SampleSpec spec = parseSampleSpec("1/16");
    spec.seed = seed;
    spec.chunk = chunk;
    const SamplePlan p = planSample(work, spec, 1, 16);
    return estimateSequential(p, sequentialRun(p, cost), work);
}

// Costs that follow the work exactly (an affine law: a fixed cost per tile plus one per unit of
// work) are estimated exactly, with an interval of no width.
TEST(SampleEstimate, ExactWhenCostIsAnAffineFunctionOfWork) {
    const std::vector<double> work = lumpyWork(2048, 3);
    std::vector<double> cost(work.size());
    for (size_t t = 0; t < work.size(); ++t) cost[t] = 40.0 + 3.0 * work[t];
    const double truth = std::accumulate(cost.begin(), cost.end(), 0.0);
    SampleSpec spec = parseSampleSpec("1/16");
    spec.chunk = 4;  // many blocks: the estimator, not the default design, is under test
    const SamplePlan p = planSample(work, spec, 1, 16);
    const SequentialRun r = sequentialRun(p, cost);
    const SampleEstimate e = estimateSequential(p, r, work);
    EXPECT_NEAR(e.cycles.value / truth, 1.0, 1e-3);
    EXPECT_LT(e.cycles.relativeHalfWidth(), 1e-3);
    EXPECT_GT(e.degrees_of_freedom, 10u);
    EXPECT_NEAR(e.dram_bytes_read.value / (10 * truth), 1.0, 1e-3);
    EXPECT_NEAR(e.dram_read_gbps.value, 10.0 * 100e6 / 1e9, 1e-2);
    // The framebuffer writes follow the pixels, not the work: exact against them.
    double pixels = 0;
    for (size_t t = 0; t < work.size(); ++t) pixels += tilePixels(t);
    EXPECT_NEAR(e.dram_bytes_written.value / (16 * pixels), 1.0, 1e-9);
    EXPECT_NEAR(e.dram_write_gbps.value, e.dram_bytes_written.value / e.cycles.value * 100e6 / 1e9, 1e-6);
    EXPECT_NEAR(e.fps.value, 100e6 / e.cycles.value, 1e-9);
    // Sampling all of it: the sampled run's own totals.
    const SamplePlan all = planSample(work, parseSampleSpec("1/1"), 1, 16);
    const SequentialRun ra = sequentialRun(all, cost);
    const SampleEstimate ea = estimateSequential(all, ra, work);
    EXPECT_DOUBLE_EQ(ea.cycles.value, double(ra.final_snapshot.cycle));
    EXPECT_DOUBLE_EQ(ea.cycles.low, ea.cycles.high);
    // Shares that do not cover the plan are a logic error, not an estimate.
    SampledRun bad;
    bad.cache_names = {"node"};
    EXPECT_THROW(estimateFrame(p, bad, work, work), std::logic_error);
}

// Costs with a part the work does not explain but a second auxiliary does (a tile's DRAM
// reads, lumpy in their own way): the one slope on the work misses them; with the footprint
// reads as a second regressor (estimateFrame's tile_reads) the estimate is exact, and says it
// fitted two slopes, its interval the wider of the two fits'. Too small a sample for two
// slopes keeps the ratio.
TEST(SampleEstimate, TwoSlopesWhenTheReadsExplainWhatTheWorkDoesNot) {
    const std::vector<double> work = lumpyWork(2048, 3);
    const std::vector<double> reads = lumpyWork(2048, 11);
    std::vector<double> cost(work.size());
    for (size_t t = 0; t < work.size(); ++t) cost[t] = 40.0 + 3.0 * work[t] + 0.5 * reads[t];
    const double truth = std::accumulate(cost.begin(), cost.end(), 0.0);
    SampleSpec spec = parseSampleSpec("1/16");
    spec.chunk = 4;
    double worst_one = 0;
    for (uint64_t seed = 1; seed <= 5; ++seed) {
        spec.seed = seed;
        const SamplePlan p = planSample(work, spec, 1, 16);
        const SequentialRun r = sequentialRun(p, cost);
        const SampleEstimate one = estimateSequential(p, r, work);
        EXPECT_EQ(one.slopes, "auxiliary");
        worst_one = std::max(worst_one, std::fabs(one.cycles.value / truth - 1.0));
        const SampleEstimate two =
            estimateFrame(p, r.sampledRun(), work, framePixels(work.size()), reads);
        EXPECT_EQ(two.slopes, "auxiliary+footprint_reads");
        EXPECT_EQ(two.degrees_of_freedom + 1, one.degrees_of_freedom);
        EXPECT_NEAR(two.cycles.value / truth, 1.0, 1e-6) << "seed " << seed;
        // Its interval is the wider of the two fits' (the one slope's here), with one degree
        // of freedom less: at least as wide as the one slope's, and it holds the truth.
        EXPECT_GE(two.cycles.high - two.cycles.low, one.cycles.high - one.cycles.low);
        EXPECT_LE(two.cycles.low, truth);
        EXPECT_GE(two.cycles.high, truth);
        EXPECT_EQ(two.toJson(p)["slopes"], "auxiliary+footprint_reads");
    }
    EXPECT_GT(worst_one, 1e-3);  // the work alone does not explain these costs
    // Reads that are all zero (a walk that left no node lists) are no second slope.
    {
        spec.seed = 1;
        const SamplePlan p = planSample(work, spec, 1, 16);
        const SequentialRun r = sequentialRun(p, cost);
        const SampleEstimate zero = estimateFrame(p, r.sampledRun(), work, framePixels(work.size()),
                                                  std::vector<double>(work.size(), 0.0));
        EXPECT_EQ(zero.slopes, "auxiliary");
        EXPECT_EQ(zero.cycles.value, estimateSequential(p, r, work).cycles.value);
    }
    // The default blocks of a small frame: too few degrees of freedom for two slopes.
    const std::vector<double> small(work.begin(), work.begin() + 1024);
    const std::vector<double> small_reads(reads.begin(), reads.begin() + 1024);
    const std::vector<double> small_cost(cost.begin(), cost.begin() + 1024);
    SampleSpec d = parseSampleSpec("1/16");
    const SamplePlan p = planSample(small, d, 1, 16);
    const SequentialRun r = sequentialRun(p, small_cost);
    const SampleEstimate e = estimateFrame(p, r.sampledRun(), small, framePixels(1024), small_reads);
    EXPECT_EQ(e.slopes, "ratio");
    EXPECT_EQ(e.cycles.value, estimateSequential(p, r, small).cycles.value);
    // Reads of another frame are a logic error.
    EXPECT_THROW(estimateFrame(p, r.sampledRun(), small, framePixels(1024), reads),
                 std::logic_error);
}

// A small sample (the default blocks of a 256x256 frame: 8 drawn blocks in 4 strata, too few
// degrees of freedom to fit a slope) still uses the auxiliary, by the combined ratio estimate:
// costs proportional to the work are estimated exactly on every draw, where the stratified
// expansion alone missed them by several percent.
TEST(SampleEstimate, SmallSamplesEstimateCostsProportionalToTheWorkExactly) {
    const std::vector<double> work = lumpyWork(1024, 5);
    std::vector<double> cost(work.size());
    for (size_t t = 0; t < work.size(); ++t) cost[t] = 3.0 * work[t];
    const double truth = std::accumulate(cost.begin(), cost.end(), 0.0);
    double worst = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        const SampleEstimate e = drawAndEstimate(work, cost, seed, 0);
        ASSERT_GT(e.degrees_of_freedom, 0u);  // a sample, not the whole frame
        ASSERT_LT(e.degrees_of_freedom, 8u);  // the case under test: no fitted slope
        worst = std::max(worst, std::fabs(e.cycles.value / truth - 1.0));
        EXPECT_LE(e.cycles.low, e.cycles.high);
    }
    EXPECT_LT(worst, 1e-6);
}

// Work in a few levels, as a flat-shaded frame's (a run of tiles that see nothing, the rest
// nearly equal, a unit more here and there): the strata cut along the work hold blocks of
// almost equal work, so a slope fitted within them is the noise's and extrapolated the lowest,
// widest stratum by +75 % (cornell_box.obj under rpu, bench/sample_design). The slope across
// the drawn blocks keeps every draw close.
TEST(SampleEstimate, WorkInFewLevelsKeepsTheSlopeSane) {
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::vector<double> work(4096), cost(work.size());
    for (size_t t = 0; t < work.size(); ++t) {
        const size_t run = t / 256;
        work[t] = run % 4 == 0 ? 0.0 : 1000.0 + 100.0 * double(run % 3) + double(rng() % 8 == 0);
        cost[t] = std::max(1.0, 240.0 + 0.3 * work[t] + 40.0 * noise(rng));
    }
    const double truth = std::accumulate(cost.begin(), cost.end(), 0.0);
    double worst = 0;
    int covered = 0;
    const int draws = 100;
    for (int seed = 1; seed <= draws; ++seed) {
        const SampleEstimate e = drawAndEstimate(work, cost, uint64_t(seed), 4);
        ASSERT_GE(e.degrees_of_freedom, 8u);  // the case under test: a fitted slope
        worst = std::max(worst, std::fabs(e.cycles.value / truth - 1.0));
        covered += e.cycles.low <= truth && truth <= e.cycles.high;
    }
    EXPECT_LT(worst, 0.03);
    EXPECT_GE(covered, int(0.85 * draws)) << "coverage " << covered << "/" << draws;
}

// Noisy costs: over many draws the estimate is unbiased, and its 95% interval covers the
// truth in about 95% of them (at least 90%).
TEST(SampleEstimate, IntervalsCoverTheTruthAtTheirLevel) {
    const std::vector<double> work = lumpyWork(4096, 11);
    std::mt19937_64 rng(99);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::vector<double> cost(work.size());
    for (size_t t = 0; t < work.size(); ++t)
        cost[t] = std::max(1.0, 40.0 + 3.0 * work[t] * (1.0 + 0.25 * noise(rng)) + 30 * noise(rng));
    const double truth = std::accumulate(cost.begin(), cost.end(), 0.0);
    int covered = 0;
    const int draws = 300;
    double mean_error = 0, worst = 0;
    for (int seed = 1; seed <= draws; ++seed) {
        const SampleEstimate e = drawAndEstimate(work, cost, uint64_t(seed), 4);
        covered += e.cycles.low <= truth && truth <= e.cycles.high;
        const double err = e.cycles.value / truth - 1.0;
        mean_error += err / draws;
        worst = std::max(worst, std::fabs(err));
    }
    EXPECT_GE(covered, int(0.90 * draws)) << "coverage " << covered << "/" << draws;
    EXPECT_LT(std::fabs(mean_error), 0.005);  // a draw's own error is ~1.6%
    EXPECT_LT(worst, 0.08);
}

/// The calibration of a sampled run whose tiles' costs are `cost`, by a model that puts
/// `model_cost` on them (both run one tile after another, as sequentialRun does): the model on
/// the sample and on the whole frame.
struct FakeCalibration {
    SequentialRun sample, frame;
    Calibration cal;
};
std::unique_ptr<FakeCalibration> fakeCalibration(const SamplePlan& p, const std::vector<double>& work,
                                                 const std::vector<double>& model_cost) {
    auto c = std::make_unique<FakeCalibration>();
    c->sample = sequentialRun(p, model_cost);
    const SamplePlan all = planSample(work, parseSampleSpec("1/1"), 1, 16);
    c->frame = sequentialRun(all, model_cost);
    c->cal.model = "fake";
    c->cal.sample = c->sample.sampledRun();
    c->cal.frame = c->frame.final_snapshot;
    return c;
}

SampleEstimate estimateCalibratedSequential(const SamplePlan& p, const std::vector<double>& cost,
                                            const std::vector<double>& model_cost,
                                            const std::vector<double>& work) {
    const SequentialRun r = sequentialRun(p, cost);
    const std::unique_ptr<FakeCalibration> c = fakeCalibration(p, work, model_cost);
    return estimateCalibrated(p, r.sampledRun(), c->cal, work, framePixels(work.size()));
}

// Two-phase sampling: a chip whose every tile costs k times what the model says is estimated
// exactly (k x the model's frame) with an interval of no width, however the costs vary and
// whatever the golden work says; the DRAM bytes, which follow the cost, too.
TEST(SampleEstimate, CalibratedIsExactWhenTheChipScalesAsTheModel) {
    const std::vector<double> work = lumpyWork(2048, 3);
    std::mt19937_64 rng(5);
    std::vector<double> cost(work.size()), model(work.size());
    for (size_t t = 0; t < work.size(); ++t) {
        model[t] = 10.0 + double(rng() % 5000);  // unrelated to the work
        cost[t] = 4.0 * model[t];
    }
    const double truth = std::accumulate(cost.begin(), cost.end(), 0.0);
    SampleSpec spec = parseSampleSpec("1/16");
    spec.chunk = 4;
    const SamplePlan p = planSample(work, spec, 1, 16);
    const SampleEstimate e = estimateCalibratedSequential(p, cost, model, work);
    EXPECT_EQ(e.estimator, "ratio");
    EXPECT_NEAR(e.cycles.value / truth, 1.0, 1e-6);
    EXPECT_LT(e.cycles.relativeHalfWidth(), 1e-6);
    EXPECT_NEAR(e.dram_bytes_read.value / (10 * truth), 1.0, 1e-3);
    EXPECT_NEAR(e.dram_read_gbps.value, 10.0 * 100e6 / 1e9, 1e-2);
    EXPECT_NEAR(e.calibration["factor"].get<double>(), 4.0, 1e-6);
    // The shares estimator, which extrapolates by the work, is not exact on these costs.
    const SampleEstimate shares = estimateSequential(p, sequentialRun(p, cost), work);
    EXPECT_GT(std::fabs(shares.cycles.value / truth - 1.0), 1e-3);
    // A calibration of another layout is a logic error, not an estimate.
    const std::unique_ptr<FakeCalibration> c = fakeCalibration(p, work, model);
    c->cal.sample.cache_names = {"list"};
    const SequentialRun r = sequentialRun(p, cost);
    EXPECT_THROW(estimateCalibrated(p, r.sampledRun(), c->cal, work, work), std::logic_error);
}

// Two-phase sampling with a model that is only correlated with the chip (each tile's cost off
// the model's by 30% at random, and the chip 2x as slow): unbiased over many draws, the 95%
// interval covering the truth in at least 90% of them, and closer than the shares estimator.
TEST(SampleEstimate, CalibratedIntervalsCoverTheTruthAtTheirLevel) {
    const std::vector<double> work = lumpyWork(4096, 11);
    std::mt19937_64 rng(99);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::vector<double> cost(work.size()), model(work.size());
    for (size_t t = 0; t < work.size(); ++t) {
        model[t] = std::max(1.0, 40.0 + 3.0 * work[t] * (1.0 + 0.5 * noise(rng)));
        cost[t] = std::max(1.0, 2.0 * model[t] * (1.0 + 0.3 * noise(rng)));
    }
    const double truth = std::accumulate(cost.begin(), cost.end(), 0.0);
    int covered = 0;
    const int draws = 300;
    double mean_error = 0, worst = 0, worst_shares = 0;
    for (int seed = 1; seed <= draws; ++seed) {
        SampleSpec spec = parseSampleSpec("1/16");
        spec.seed = uint64_t(seed);
        spec.chunk = 4;
        const SamplePlan p = planSample(work, spec, 1, 16);
        const SampleEstimate e = estimateCalibratedSequential(p, cost, model, work);
        covered += e.cycles.low <= truth && truth <= e.cycles.high;
        const double err = e.cycles.value / truth - 1.0;
        mean_error += err / draws;
        worst = std::max(worst, std::fabs(err));
        const SampleEstimate s = estimateSequential(p, sequentialRun(p, cost), work);
        worst_shares = std::max(worst_shares, std::fabs(s.cycles.value / truth - 1.0));
    }
    EXPECT_GE(covered, int(0.90 * draws)) << "coverage " << covered << "/" << draws;
    EXPECT_LT(std::fabs(mean_error), 0.005);
    EXPECT_LT(worst, worst_shares);
}

TEST(SampleEstimate, StudentT) {
    EXPECT_DOUBLE_EQ(studentT95(1), 12.706);
    EXPECT_DOUBLE_EQ(studentT95(30), 2.042);
    EXPECT_NEAR(studentT95(100000), 1.96, 1e-3);
    EXPECT_THROW(studentT95(0), std::invalid_argument);
}

/// `rtsim run` of cornell at 64x48 (`size`: other --width and --height) with `extra` arguments;
/// its stats.json.
nlohmann::json runCornell(const std::string& tag, const std::string& extra, int expect = 0,
                          const std::string& size = "--width 64 --height 48") {
    const std::string out = test::makeTempDir(tag);
    const test::RunResult r = test::runRtsim(
        "run cornell --tessellation 0 " + size + " --max-depth 3 --sample-every 0 "
        "--set shading.packets_in_flight=4 " + extra + " --out " + out);
    EXPECT_EQ(r.status, expect) << r.output;
    return r.status == 0 ? test::readJsonFile(out + "/stats.json") : nlohmann::json();
}

TEST(SampledRun, EveryTileSampledReproducesTheFullFrame) {
    for (const std::string pipes : {"1", "3"}) {
        const std::string set = " --set pipelines=" + pipes;
        const nlohmann::json full = runCornell("sampled_full" + pipes, set);
        const nlohmann::json all =
            runCornell("sampled_all" + pipes, set + " --sample 1/1 --sample-chunk 8");
        ASSERT_TRUE(full.is_object() && all.is_object());
        EXPECT_EQ(all["sampling"]["measured_tiles"], all["sampling"]["frame_tiles"]);
        EXPECT_EQ(all["frame"]["cycles"], full["frame"]["cycles"]) << pipes << " pipelines";
        EXPECT_EQ(all["dram"]["bytes_read"], full["dram"]["bytes_read"]);
        EXPECT_EQ(all["dram"]["bytes_written"], full["dram"]["bytes_written"]);
        for (const char* c : {"node", "list", "triangle", "shading"})
            EXPECT_DOUBLE_EQ(all["caches"][c]["hit_rate"].get<double>(),
                             full["caches"][c]["hit_rate"].get<double>()) << c;
        // Every tile measured: nothing is left to extrapolate, the interval is the value.
        const auto& est = all["sampling"]["estimates"]["cycles"];
        EXPECT_DOUBLE_EQ(est["ci95_low"].get<double>(), est["value"].get<double>());
        EXPECT_DOUBLE_EQ(est["ci95_high"].get<double>(), est["value"].get<double>());
    }
}

TEST(SampledRun, RendersItsTilesExactlyAndGivesIntervals) {
    // 192 tiles: a quarter is 24 blocks of 2 (the tail of 4 tiles and 22 drawn).
    const std::string size = "--width 128 --height 96";
    const nlohmann::json full = runCornell("sampled_ref", "", 0, size);
    const nlohmann::json s = runCornell("sampled_quarter", "--sample 1/4 --seed 3", 0, size);
    ASSERT_TRUE(full.is_object() && s.is_object());
    EXPECT_TRUE(s["comparison"]["bit_exact"].get<bool>());
    const auto& sm = s["sampling"];
    EXPECT_GE(sm["blocks_measured"].get<int>(), 5);
    EXPECT_GT(sm["degrees_of_freedom"].get<int>(), 0);
    EXPECT_LT(sm["simulated_cycles"].get<uint64_t>(), full["frame"]["cycles"].get<uint64_t>());
    EXPECT_LT(sm["rendered_tiles"].get<uint64_t>(), sm["frame_tiles"].get<uint64_t>());
    const auto& c = sm["estimates"]["cycles"];
    EXPECT_LE(c["ci95_low"].get<double>(), c["value"].get<double>());
    EXPECT_GE(c["ci95_high"].get<double>(), c["value"].get<double>());
    EXPECT_EQ(s["frame"]["cycles"].get<double>(), std::llround(c["value"].get<double>()));
    // The estimate is of the frame, not of the tiles simulated.
    const double ratio = s["frame"]["cycles"].get<double>() / full["frame"]["cycles"].get<double>();
    EXPECT_GT(ratio, 0.5);
    EXPECT_LT(ratio, 2.0);
    EXPECT_EQ(s["fidelity"]["mode"], "cycle-sampled");
}

// The default cycle-sampled estimate is two-phase: the tlm model of the whole frame and of the
// sample calibrates the sampled run; --sample-calibrate none keeps the shares estimator.
TEST(SampledRun, CalibratedByTheTlmModel) {
    const std::string size = "--width 256 --height 192";
    const nlohmann::json full = runCornell("calibrated_ref", "", 0, size);
    const nlohmann::json s = runCornell("calibrated", "--sample 1/8 --seed 2", 0, size);
    const nlohmann::json n =
        runCornell("uncalibrated", "--sample 1/8 --seed 2 --sample-calibrate none", 0, size);
    ASSERT_TRUE(full.is_object() && s.is_object() && n.is_object());
    EXPECT_TRUE(s["comparison"]["bit_exact"].get<bool>());
    const auto& sm = s["sampling"];
    ASSERT_LT(sm["rendered_tiles"].get<uint64_t>(), sm["frame_tiles"].get<uint64_t>());
    EXPECT_EQ(sm["estimator"], "ratio");
    EXPECT_EQ(sm["calibration"]["model"], "tlm");
    EXPECT_GT(sm["calibration"]["frame_cycles"].get<uint64_t>(),
              sm["calibration"]["sample_cycles"].get<uint64_t>());
    EXPECT_NEAR(sm["calibration"]["factor"].get<double>(),
                double(sm["simulated_cycles"].get<uint64_t>()) /
                    sm["calibration"]["sample_cycles"].get<double>(), 1e-9);
    // Its time is the chip's and the calibration's.
    const double cal_s = s["fidelity"]["calibration_seconds"].get<double>();
    EXPECT_GT(cal_s, 0.0);
    EXPECT_GE(s["fidelity"]["wall_seconds"].get<double>(), cal_s);
    const auto& c = sm["estimates"]["cycles"];
    EXPECT_LE(c["ci95_low"].get<double>(), c["value"].get<double>());
    EXPECT_GE(c["ci95_high"].get<double>(), c["value"].get<double>());
    const double ratio = s["frame"]["cycles"].get<double>() / full["frame"]["cycles"].get<double>();
    EXPECT_GT(ratio, 0.9);
    EXPECT_LT(ratio, 1.1);
    // The calibration runs beside the chip on a thread of its own (the default, every core)
    // or before it (one model thread): the same estimate either way.
    const nlohmann::json one =
        runCornell("calibrated_one", "--sample 1/8 --seed 2 --model-threads 1", 0, size);
    ASSERT_TRUE(one.is_object());
    EXPECT_FALSE(one["fidelity"]["calibration_beside_chip"].get<bool>());
    EXPECT_EQ(s["fidelity"]["calibration_beside_chip"].get<bool>(),
              std::thread::hardware_concurrency() > 1);
    EXPECT_EQ(one["sampling"]["estimates"], sm["estimates"]);
    EXPECT_EQ(n["sampling"]["estimator"], "shares");
    EXPECT_TRUE(n["sampling"]["calibration"].is_null());
    // The calibrated plan is drawn from the phase one's tiles' shares, the other from the
    // lock-step work of the chip's packets, which the golden render measures; both in stats.
    EXPECT_EQ(sm["auxiliary"], "tlm_share_cycles");
    EXPECT_EQ(n["sampling"]["auxiliary"], "chip_packet_work");
    ASSERT_TRUE(n["tiles"]["chip_packet_work"].is_array());
    EXPECT_EQ(n["tiles"]["chip_packet_work"].size(), n["tiles"]["share_cycles"].size());
    // The footprint reads, the second auxiliary, beside it: some tile reads, none reads more
    // than its footprint could, and the frame's reads are of the order of the DRAM's.
    ASSERT_TRUE(n["tiles"]["footprint_reads"].is_array());
    ASSERT_EQ(n["tiles"]["footprint_reads"].size(), n["tiles"]["share_cycles"].size());
    double reads = 0;
    for (const auto& v : n["tiles"]["footprint_reads"]) {
        EXPECT_GE(v.get<double>(), 0.0);
        reads += v.get<double>();
    }
    EXPECT_GT(reads, 0.0);
    EXPECT_LT(reads, 4 * full["dram"]["bytes_read"].get<double>());
    EXPECT_TRUE(n["sampling"]["slopes"].is_string());
}

// The calibration's phase one depends on the frame only: a run stores it (phase_one.json), a run
// of another seed reuses it and gives the estimate it gives when it runs its own; a file of
// another frame or not a phase one is bad input, refused before any result is written.
TEST(SampledRun, AStoredPhaseOneIsReusedForTheSameFrameOnly) {
    const std::string size = "--width 256 --height 192";
    const std::string first = test::makeTempDir("phase_one_first");
    const test::RunResult r = test::runRtsim(
        "run cornell --tessellation 0 " + size + " --max-depth 3 --sample-every 0 "
        "--set shading.packets_in_flight=4 --sample 1/8 --seed 2 --model-threads 1 --out " + first);
    ASSERT_EQ(r.status, 0) << r.output;
    const std::string file = first + "/phase_one.json";
    ASSERT_TRUE(std::filesystem::exists(file));
    const nlohmann::json stored = test::readJsonFile(file);
    const nlohmann::json a = test::readJsonFile(first + "/stats.json");
    EXPECT_FALSE(a["fidelity"]["phase_one"]["reused"].get<bool>());
    EXPECT_EQ(stored["totals"]["cycle"], a["sampling"]["calibration"]["frame_cycles"]);
    // Every tile's share of the model's cycles, the plan's auxiliary: they add up to the
    // model's frame less its drain.
    ASSERT_EQ(stored["tile_cycles"].size(), a["sampling"]["frame_tiles"].get<size_t>());
    double shares = 0;
    for (const auto& v : stored["tile_cycles"]) shares += v.get<double>();
    EXPECT_GT(shares, 0.9 * stored["totals"]["cycle"].get<double>());
    EXPECT_LE(shares, stored["totals"]["cycle"].get<double>());
    // The run's plan is the one drawn from them.
    SampleSpec spec = parseSampleSpec("1/8");
    spec.seed = 2;
    const uint32_t pipelines = a["config"]["pipelines"].get<uint32_t>();
    const SamplePlan plan = planSample(
        stored["tile_cycles"].get<std::vector<double>>(), spec, pipelines,
        pipelines * a["config"]["shading"]["packets_in_flight"].get<uint32_t>());
    std::vector<uint32_t> firsts;
    for (const SampleBlock& b : plan.measured) firsts.push_back(b.first);
    EXPECT_EQ(a["sampling"]["measured_first_tiles"].get<std::vector<uint32_t>>(), firsts);
    EXPECT_EQ(a["sampling"]["auxiliary"], "tlm_share_cycles");
    // stats.json maps them by tile, as it maps the golden work.
    double mapped = 0;
    for (const auto& v : a["tiles"]["tlm_share_cycles"]) mapped += v.get<double>();
    EXPECT_NEAR(mapped, shares, 1e-9 * shares);  // the same values, summed in another order
    EXPECT_EQ(a["tiles"]["tlm_share_cycles"].size(), a["tiles"]["golden_work"].size());
    const nlohmann::json own = runCornell("phase_one_own", "--sample 1/8 --seed 5", 0, size);
    const nlohmann::json reused =
        runCornell("phase_one_reused", "--sample 1/8 --seed 5 --sample-phase-one " + file, 0, size);
    ASSERT_TRUE(own.is_object() && reused.is_object());
    EXPECT_TRUE(reused["fidelity"]["phase_one"]["reused"].get<bool>());
    EXPECT_EQ(reused["fidelity"]["phase_one"]["seconds"], stored["seconds"]);
    EXPECT_EQ(reused["sampling"]["estimates"], own["sampling"]["estimates"]);
    EXPECT_EQ(reused["sampling"]["calibration"]["frame_cycles"],
              own["sampling"]["calibration"]["frame_cycles"]);
    EXPECT_EQ(reused["frame"], own["frame"]);
    // Another frame (another size; another configuration) is refused, and so is a file that
    // is not a phase one.
    const std::string junk_dir = test::makeTempDir("phase_one_junk");
    const std::string junk = junk_dir + "/junk.json";
    std::ofstream(junk) << "{\"format\": \"something else\"}";
    // This frame's phase one without its tiles' shares, and with the shares of fewer tiles.
    nlohmann::json no_shares = stored, few_shares = stored;
    no_shares.erase("tile_cycles");
    few_shares["tile_cycles"].erase(few_shares["tile_cycles"].size() - 1);
    const std::string no_shares_file = junk_dir + "/no_shares.json";
    const std::string few_shares_file = junk_dir + "/few_shares.json";
    std::ofstream(no_shares_file) << no_shares.dump();
    std::ofstream(few_shares_file) << few_shares.dump();
    for (const std::string& bad : {"--width 128 --height 96 --sample 1/8 --sample-phase-one " + file,
                                  size + " --set pipelines=2 --sample 1/8 --sample-phase-one " + file,
                                  size + " --sample 1/8 --sample-phase-one " + junk,
                                  size + " --sample 1/8 --sample-phase-one " + no_shares_file,
                                  size + " --sample 1/8 --sample-phase-one " + few_shares_file,
                                  size + " --sample-phase-one " + file}) {
        const std::string out = test::makeTempDir("phase_one_bad");
        const test::RunResult b = test::runRtsim(
            "run cornell --tessellation 0 --max-depth 3 --sample-every 0 "
            "--set shading.packets_in_flight=4 " + bad + " --out " + out);
        EXPECT_EQ(b.status, 2) << bad << "\n" << b.output;
        EXPECT_NE(b.output.find("--sample-phase-one"), std::string::npos) << b.output;
        EXPECT_FALSE(std::filesystem::exists(out + "/stats.json")) << bad;
    }
}

// A sample that would render more than half the frame simulates it whole: exact figures, no
// calibration.
TEST(SampledRun, ASampleOfMostOfTheFrameSimulatesItWhole) {
    const nlohmann::json full = runCornell("most_ref", "");
    const nlohmann::json s = runCornell("most", "--sample 1/4");
    ASSERT_TRUE(full.is_object() && s.is_object());
    const auto& sm = s["sampling"];
    EXPECT_GT(sm["drawn_rendered_tiles"].get<uint64_t>() * 2, sm["frame_tiles"].get<uint64_t>());
    EXPECT_EQ(sm["rendered_tiles"], sm["frame_tiles"]);
    EXPECT_TRUE(sm["calibration"].is_null());
    EXPECT_EQ(s["frame"]["cycles"], full["frame"]["cycles"]);
    EXPECT_FALSE(s["fidelity"].contains("calibration_seconds"));
}

// Functional warming changes what the caches hold when a segment starts, never the image; the
// tlm model warms its cache models alike.
TEST(SampledRun, FunctionalWarmingWarmsTheCachesNotTheImage) {
    for (const std::string mode : {"", " --fidelity tlm"}) {
        const std::string base = "--sample 1/4 --seed 3 --sample-warmup 0" + mode;
        const std::string size = "--width 128 --height 96";
        const nlohmann::json cold = runCornell("sampled_cold", base + " --sample-warming 0", 0, size);
        const nlohmann::json warm = runCornell("sampled_warm", base + " --sample-warming 32", 0, size);
        ASSERT_TRUE(cold.is_object() && warm.is_object());
        EXPECT_EQ(cold["sampling"]["warming_tiles"], 0);
        EXPECT_EQ(warm["sampling"]["warming_tiles"], 32);
        // "all": every skipped tile of each gap; not given: none.
        const nlohmann::json all = runCornell("sampled_all", base + " --sample-warming all", 0, size);
        const nlohmann::json dflt = runCornell("sampled_default", base, 0, size);
        ASSERT_TRUE(all.is_object() && dflt.is_object());
        EXPECT_EQ(all["sampling"]["warming_tiles"], "all");
        EXPECT_EQ(dflt["sampling"]["warming_tiles"], 0);
        EXPECT_EQ(dflt["sampling"]["estimates"], cold["sampling"]["estimates"]) << mode;
        if (mode.empty()) {
            EXPECT_TRUE(warm["comparison"]["bit_exact"].get<bool>());
        }
        EXPECT_EQ(warm["sampling"]["rendered_tiles"], cold["sampling"]["rendered_tiles"]);
        uint64_t cold_hits = 0, warm_hits = 0;
        for (const char* c : {"node", "list", "triangle", "shading"}) {
            cold_hits += cold["sampling"]["simulated"]["caches"][c]["hits"].get<uint64_t>();
            warm_hits += warm["sampling"]["simulated"]["caches"][c]["hits"].get<uint64_t>();
        }
        EXPECT_NE(warm_hits, cold_hits) << mode;
    }
}

// --sample-ci: the sample grows until the cycles' interval is as narrow as asked, or every tile
// is measured; every attempt is recorded.
TEST(SampledRun, SampleCiGrowsTheSampleUntilTheIntervalIsMet) {
    const std::string out = test::makeTempDir("sample_ci");
    const test::RunResult r = test::runRtsim(
        "run cornell --tessellation 0 --width 256 --height 192 --max-depth 3 --sample-every 0 "
        "--set shading.packets_in_flight=4 --sample 1/16 --sample-ci 0.5 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = test::readJsonFile(out + "/stats.json");
    const auto& ci = j["sample_ci"];
    ASSERT_GE(ci["attempts"].size(), 2u) << ci.dump();
    uint64_t last = 0;
    for (const auto& a : ci["attempts"]) {
        EXPECT_GT(a["measured_tiles"].get<uint64_t>(), last);
        last = a["measured_tiles"].get<uint64_t>();
    }
    const double hw = ci["attempts"].back()["ci95_half_width"].get<double>();
    EXPECT_TRUE(ci["met"].get<bool>() ? hw <= 0.005 : last == j["sampling"]["frame_tiles"].get<uint64_t>());
    EXPECT_EQ(j["sampling"]["measured_tiles"].get<uint64_t>(), last);
    EXPECT_TRUE(std::filesystem::exists(out + "/sample-ci/1/stats.json"));
    // The first attempt is calibrated and stores its phase one; a later attempt that is a
    // sample again reuses it (one that simulates the whole frame needs none).
    EXPECT_TRUE(std::filesystem::exists(out + "/sample-ci/1/phase_one.json"));
    const nlohmann::json second = test::readJsonFile(out + "/sample-ci/2/stats.json");
    if (second["fidelity"].contains("phase_one")) {
        EXPECT_TRUE(second["fidelity"]["phase_one"]["reused"].get<bool>());
    }
    EXPECT_TRUE(std::filesystem::exists(out + "/chip.png"));
    // One run's traces do not go with repeated runs.
    const test::RunResult bad = test::runRtsim(
        "run cornell --width 16 --height 16 --sample-ci 5 --vcd " + out + "/x.vcd --out " + out + "/bad");
    EXPECT_EQ(bad.status, 2) << bad.output;
}

TEST(SampledRun, BadSampleArgumentsAreErrors) {
    for (const char* bad : {"--sample 0", "--sample 3/2", "--sample-chunk 4",
                            "--sample 100000", "--sample-calibrate tlm",
                            "--sample 1/4 --sample-calibrate tlm --fidelity tlm",
                            "--sample 1/4 --sample-calibrate golden",
                            "--sample 1/4 --sample-warming some", "--sample 1/4 --sample-warming -3",
                            "--sample 1/4 --sample-warming 4x", "--sample 1/4 --sample-warming 16777216",
                            "--sample-warming all"}) {
        const std::string out = test::makeTempDir("sampled_bad");
        const test::RunResult r = test::runRtsim(
            std::string("run cornell --width 16 --height 16 ") + bad + " --out " + out);
        EXPECT_EQ(r.status, 2) << bad << "\n" << r.output;
        EXPECT_NE(r.output.find("--sample"), std::string::npos) << r.output;
        EXPECT_FALSE(std::filesystem::exists(out + "/stats.json")) << bad;
    }
}

TEST(FidelityCommand, TabulatesEveryModeAgainstCycle) {
    const std::string out = test::makeTempDir("fidelity_cmd");
    const test::RunResult r = test::runRtsim(
        "fidelity cornell --tessellation 0 --width 48 --height 32 --max-depth 2 "
        "--modes cycle,cycle-sampled --sample 1/2 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    for (const char* f : {"fidelity.txt", "fidelity.json", "fidelity.csv", "fidelity.png",
                          "cycle/stats.json", "cycle-sampled/stats.json"})
        EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f << "\n" << r.output;
    const nlohmann::json j = test::readJsonFile(out + "/fidelity.json");
    ASSERT_EQ(j["modes"].size(), 2u);
    EXPECT_EQ(j["modes"][0]["mode"], "cycle");
    EXPECT_DOUBLE_EQ(j["modes"][0]["speedup"].get<double>(), 1.0);
    EXPECT_TRUE(j["modes"][0]["fps"]["error"].is_null());
    const auto& s = j["modes"][1];
    EXPECT_EQ(s["mode"], "cycle-sampled");
    EXPECT_TRUE(s["ok"].get<bool>());
    EXPECT_TRUE(s["fps"]["ci95"].is_array());
    const nlohmann::json cyc = test::readJsonFile(out + "/cycle/stats.json");
    const nlohmann::json smp = test::readJsonFile(out + "/cycle-sampled/stats.json");
    EXPECT_NEAR(s["fps"]["error"].get<double>(),
                smp["frame"]["fps"].get<double>() / cyc["frame"]["fps"].get<double>() - 1.0, 1e-9);
    const test::Csv csv = test::readCsv(out + "/fidelity.csv");
    ASSERT_EQ(csv.rows.size(), 2u);
    for (const char* col : {"mode", "wall_seconds", "speedup", "fps_error", "fps_ci_low",
                            "dram_error", "hit_node", "hit_node_error", "image_exact"})
        EXPECT_TRUE(csv.has(col)) << col;
    EXPECT_NE(r.output.find("cycle-sampled"), std::string::npos);
}

// The sample's design options reach the sampled modes; the first calibrated seed runs the phase
// one and the others reuse it, each row charged its time.
TEST(FidelityCommand, PassesTheSampleDesignAndReusesThePhaseOne) {
    const std::string out = test::makeTempDir("fidelity_design");
    const test::RunResult r = test::runRtsim(
        "fidelity cornell --tessellation 0 --width 128 --height 96 --max-depth 2 "
        "--set shading.packets_in_flight=4 --modes cycle,cycle-sampled --sample 1/8 --seeds 2 "
        "--sample-chunk 4 --sample-warmup 2 --sample-cooldown 2 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json s1 = test::readJsonFile(out + "/cycle-sampled.s1/stats.json");
    const nlohmann::json s2 = test::readJsonFile(out + "/cycle-sampled.s2/stats.json");
    for (const nlohmann::json* s : {&s1, &s2}) {
        EXPECT_EQ((*s)["sampling"]["block_tiles"], 4);
        EXPECT_EQ((*s)["sampling"]["warmup_tiles"], 2);
        EXPECT_EQ((*s)["sampling"]["cooldown_tiles"], 2);
    }
    ASSERT_TRUE(s1["fidelity"].contains("phase_one")) << s1["sampling"].dump();
    EXPECT_FALSE(s1["fidelity"]["phase_one"]["reused"].get<bool>());
    EXPECT_TRUE(s2["fidelity"]["phase_one"]["reused"].get<bool>());
    const nlohmann::json j = test::readJsonFile(out + "/fidelity.json");
    ASSERT_EQ(j["modes"].size(), 3u);
    EXPECT_NEAR(j["modes"][2]["wall_seconds"].get<double>(),
                s2["fidelity"]["wall_seconds"].get<double>() +
                    s1["fidelity"]["phase_one"]["seconds"].get<double>(), 1e-9);
}

// --seeds: each sampled mode runs with every seed against the one cycle run, and the summary
// gives the per-seed errors, the worst and how many intervals held the cycle value.
TEST(FidelityCommand, SeedsShareOneCycleReference) {
    const std::string out = test::makeTempDir("fidelity_seeds");
    const test::RunResult r = test::runRtsim(
        "fidelity cornell --tessellation 0 --width 48 --height 32 --max-depth 2 "
        "--modes cycle,cycle-sampled --sample 1/2 --seed 4 --seeds 3 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    for (const char* d : {"cycle", "cycle-sampled.s4", "cycle-sampled.s5", "cycle-sampled.s6"})
        EXPECT_TRUE(std::filesystem::exists(out + "/" + d + "/stats.json")) << d;
    EXPECT_FALSE(std::filesystem::exists(out + "/cycle-sampled"));
    const nlohmann::json j = test::readJsonFile(out + "/fidelity.json");
    ASSERT_EQ(j["modes"].size(), 4u);
    ASSERT_EQ(j["seed_summaries"].size(), 1u);
    const auto& s = j["seed_summaries"][0];
    EXPECT_EQ(s["mode"], "cycle-sampled");
    EXPECT_EQ(s["runs"], 3);
    ASSERT_EQ(s["fps_errors"].size(), 3u);
    double worst = 0;
    uint32_t covered = 0;
    const double ref = j["modes"][0]["fps"]["value"].get<double>();
    for (size_t k = 1; k < 4; ++k) {
        const auto& m = j["modes"][k];
        EXPECT_DOUBLE_EQ(s["fps_errors"][k - 1].get<double>(), m["fps"]["error"].get<double>());
        if (std::fabs(m["fps"]["error"].get<double>()) > std::fabs(worst)) worst = m["fps"]["error"];
        covered += m["fps"]["ci95"][0].get<double>() <= ref && ref <= m["fps"]["ci95"][1].get<double>();
    }
    EXPECT_DOUBLE_EQ(s["worst_fps_error"].get<double>(), worst);
    EXPECT_EQ(s["covered"].get<uint32_t>(), covered);
    EXPECT_NE(r.output.find("cycle-sampled over 3 seed(s)"), std::string::npos) << r.output;
}

TEST(FidelityCommand, BadModesAreErrors) {
    for (const char* bad : {"--modes cycle,warp", "--modes cycle-sampled", "--sample 7/2",
                            "--seeds 0"}) {
        const std::string out = test::makeTempDir("fidelity_bad");
        const test::RunResult r =
            test::runRtsim(std::string("fidelity cornell --width 16 --height 16 ") + bad +
                           " --out " + out);
        EXPECT_EQ(r.status, 2) << bad << "\n" << r.output;
        EXPECT_FALSE(std::filesystem::exists(out + "/fidelity.json")) << bad;
    }
}

TEST(FidelityTable, FailedModesAreShownNotHidden) {
    nlohmann::json cyc = {{"outcome", {{"completed", true}}},
                          {"frame", {{"fps", 100.0}}},
                          {"dram", {{"read_gbps", 1.0}, {"write_gbps", 1.0}}},
                          {"caches", {{"node", {{"hit_rate", 0.5}}}}},
                          {"comparison", {{"bit_exact", true}}},
                          {"fidelity", {{"wall_seconds", 10.0}}}};
    const FidelityRow ref = fidelityRow("cycle", cyc, 0, 11.0, nullptr);
    nlohmann::json fast = cyc;
    fast["frame"]["fps"] = 110.0;
    fast["caches"]["node"]["hit_rate"] = 0.45;
    fast["fidelity"]["wall_seconds"] = 0.5;
    const FidelityRow r = fidelityRow("cycle-sampled", fast, 0, 1.0, &ref);
    EXPECT_NEAR(r.speedup, 20.0, 1e-9);
    EXPECT_NEAR(r.fps.error, 0.1, 1e-9);
    EXPECT_NEAR(r.hit_rates[0].second.error, -0.05, 1e-9);
    // A run that reused a stored phase one is charged its time (one model thread: the
    // calibration ran before the chip); beside the chip it is not added.
    nlohmann::json reused = fast;
    reused["fidelity"]["phase_one"] = {{"reused", true}, {"seconds", 0.5}};
    reused["fidelity"]["calibration_beside_chip"] = false;
    EXPECT_NEAR(fidelityRow("cycle-sampled", reused, 0, 1.0, &ref).speedup, 10.0, 1e-9);
    reused["fidelity"]["calibration_beside_chip"] = true;
    EXPECT_NEAR(fidelityRow("cycle-sampled", reused, 0, 1.0, &ref).speedup, 20.0, 1e-9);
    const FidelityRow failed = fidelityRow("analytic", nlohmann::json(), 3, 0.1, &ref);
    EXPECT_FALSE(failed.ok);
    const std::string text = fidelityText({ref, r, failed}, "t");
    EXPECT_NE(text.find("FAILED"), std::string::npos) << text;
    EXPECT_NE(text.find("+10.00%"), std::string::npos) << text;
}

}  // namespace
}  // namespace rtsim
