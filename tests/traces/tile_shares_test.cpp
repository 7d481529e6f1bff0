// Occupancy shares (traces/tile_shares.h): tiles overlapping in a pipeline split its cycles by
// the number in flight, counters are split chip-wide, a pipeline's shares stop growing when its
// last tile starts, and misuse is a logic error.
#include <gtest/gtest.h>

#include "traces/tile_shares.h"

namespace rtsim::traces {
namespace {

TEST(TileShares, OverlappingTilesSplitTheCycles) {
    // One pipeline, three tiles: 0 alone in [0, 10), 0 and 1 together in [10, 20), 1 alone in
    // [20, 30), then tile 2 (the last: the pipeline's shares freeze when it starts).
    TileShares s(3, 1, 1);
    s.start(0, 0, 0, {0});
    s.start(1, 0, 10, {100});
    s.finish(0, 20, {300});
    s.start(2, 0, 30, {400});
    s.finish(1, 40, {500});
    s.finish(2, 50, {600});
    EXPECT_DOUBLE_EQ(s.cycles()[0], 10 + 5);
    EXPECT_DOUBLE_EQ(s.cycles()[1], 5 + 10);  // frozen at 30, when tile 2 started
    EXPECT_DOUBLE_EQ(s.cycles()[2], 0);
    // The counters: 100 to tile 0 alone, 200 split, 100 to tile 1 alone; frozen after.
    EXPECT_DOUBLE_EQ(s.counters()[0][0], 100 + 100);
    EXPECT_DOUBLE_EQ(s.counters()[0][1], 100 + 100);
    EXPECT_DOUBLE_EQ(s.counters()[0][2], 0);
    EXPECT_EQ(s.finished(), 3u);
}

TEST(TileShares, PipelinesShareTheirOwnCyclesAndTheChipsCounters) {
    // Tiles 0 and 2 on pipeline 0, 1 and 3 on pipeline 1 (index % 2).
    TileShares s(4, 2, 1);
    s.start(0, 0, 0, {0});
    s.start(1, 1, 0, {0});
    s.finish(0, 8, {80});    // 80 counted while two tiles were in flight: 40 each
    s.start(2, 0, 8, {80});  // pipeline 0's last: frozen
    s.finish(1, 12, {120});  // 40 more, tiles 1 and 2 in flight: 20 each
    s.start(3, 1, 12, {120});  // the frame's last: the counters freeze too
    s.finish(2, 20, {200});
    s.finish(3, 30, {300});
    EXPECT_DOUBLE_EQ(s.cycles()[0], 8);
    EXPECT_DOUBLE_EQ(s.cycles()[1], 12);
    EXPECT_DOUBLE_EQ(s.cycles()[2], 0);
    EXPECT_DOUBLE_EQ(s.cycles()[3], 0);
    EXPECT_DOUBLE_EQ(s.counters()[0][0], 40);
    EXPECT_DOUBLE_EQ(s.counters()[0][1], 40 + 20);
    EXPECT_DOUBLE_EQ(s.counters()[0][2], 20);  // the counters freeze at the frame's last start
    EXPECT_DOUBLE_EQ(s.counters()[0][3], 0);
}

TEST(TileShares, MisuseIsALogicError) {
    TileShares s(2, 1, 1);
    EXPECT_THROW(s.finish(0, 1, {0}), std::logic_error);
    s.start(0, 0, 0, {0});
    EXPECT_THROW(s.start(0, 0, 1, {0}), std::logic_error);
    EXPECT_THROW(s.start(5, 0, 1, {0}), std::logic_error);
    EXPECT_THROW(s.start(1, 0, 1, {0, 0}), std::logic_error);
    EXPECT_THROW(TileShares(1, 0, 0), std::logic_error);
}

}  // namespace
}  // namespace rtsim::traces
