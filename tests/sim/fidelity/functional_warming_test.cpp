// Functional warming takes, for each rendered segment, only the skipped tiles of the gap since
// the segment before it: the tiles before that segment warmed the caches before it ran, and
// replaying them again would put their lines above that segment's own.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "sim/fidelity/sampling/functional_warming.h"
#include "sim/run/prepared_frame.h"
#include "sim/run/scene_setup.h"

namespace rtsim {
namespace {

/// A plan that renders walk positions [0, 4), [10, 14) and [20, 24) of a frame of `tiles`.
SamplePlan threeSegments(uint32_t tiles) {
    SamplePlan p;
    p.frame_tiles = tiles;
    for (uint32_t s : {0u, 10u, 20u})
        for (uint32_t t = s; t < s + 4; ++t) p.positions.push_back(t);
    return p;
}

std::vector<uint64_t> addresses(const WarmGroup& g) {
    std::vector<uint64_t> a;
    for (const WarmAccess& w : g.accesses) a.push_back(w.addr * 16 + uint64_t(w.kind));
    return a;
}

TEST(FunctionalWarming, WarmsOnlyTheGapSinceThePreviousSegment) {
    PreparedFrame m;
    SceneArgs sa;
    sa.scene = "cornell";
    sa.width = 64;
    sa.height = 48;  // 8 x 6 = 48 tiles of 8 x 8 pixels
    prepareFrame(m, sa, "", {}, 5);
    const SamplePlan plan = threeSegments(48);
    const auto warm = [&](uint32_t tiles) {
        return functionalWarming(plan, tiles, m.cc.chip, m.setup.image, m.frame, m.kinds);
    };
    const CacheWarming all = warm(1u << 24), gap = warm(6), short_gap = warm(3);
    // The first segment has nothing before it; the second and third one group each, which
    // starts at the segment's first rendered position (its index in plan.positions).
    ASSERT_EQ(all.size(), 2u);
    ASSERT_EQ(gap.size(), 2u);
    EXPECT_EQ(all[0].start_index, 4u);
    EXPECT_EQ(all[1].start_index, 8u);
    // However many tiles are asked for, a segment is warmed by its gap of 6 and no more.
    for (size_t k = 0; k < 2; ++k) {
        EXPECT_FALSE(all[k].accesses.empty());
        EXPECT_EQ(addresses(all[k]), addresses(gap[k])) << "segment " << k + 1;
        // Fewer tiles than the gap: its last ones, fewer reads, each one of the gap's.
        const std::vector<uint64_t> a = addresses(gap[k]), s = addresses(short_gap[k]);
        EXPECT_LT(s.size(), a.size());
        const std::set<uint64_t> in_gap(a.begin(), a.end());
        for (uint64_t x : s) EXPECT_TRUE(in_gap.count(x)) << "segment " << k + 1;
    }
}

}  // namespace
}  // namespace rtsim
