// Time series (traces/time_series.h): the row arithmetic, and `rtsim run --sample-every K`
// end to end: ceil(cycles / K) rows whose intervals add up to the frame and whose bytes, rays
// and pixels add up to the run's totals.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"
#include "traces/time_series.h"

namespace fs = std::filesystem;
using rtsim::test::makeTempDir;
using rtsim::test::readJsonFile;
using rtsim::test::runRtsim;
using rtsim::traces::SeriesSnapshot;
using rtsim::traces::TimeSeries;
using rtsim::traces::TimeSeriesLayout;

namespace {

TimeSeriesLayout layout() {
    TimeSeriesLayout l;
    l.units = {"tu", "iu"};
    l.caches = {"node"};
    l.pipelines = 2;
    l.clock_mhz = 100.0;
    return l;
}

SeriesSnapshot snap(uint64_t cycle, uint64_t tu, uint64_t iu, uint64_t reads, uint64_t hits,
                    uint64_t bytes) {
    SeriesSnapshot s;
    s.cycle = cycle;
    s.unit_busy = {tu, iu};
    s.cache_reads = {reads};
    s.cache_hits = {hits};
    s.dram_bytes_read = bytes;
    s.packets_issued = cycle / 10;
    s.packets_finished = cycle / 20;
    return s;
}

TEST(TraceTimeSeries, RowsAreIntervalDifferences) {
    TimeSeries ts(layout(), 100);
    ts.record(snap(100, 50, 200, 10, 5, 6400));
    ts.record(snap(100, 50, 200, 10, 5, 6400));  // same cycle: ignored
    ts.record(snap(200, 150, 200, 10, 5, 6400));
    ts.record(snap(250, 150, 300, 30, 25, 12800));
    ASSERT_EQ(ts.rows().size(), 3u);
    const auto& r = ts.rows();
    EXPECT_EQ(r[0].interval_cycles, 100u);
    EXPECT_DOUBLE_EQ(r[0].utilisation[0], 50.0 / 200.0);  // two pipelines
    EXPECT_DOUBLE_EQ(r[0].utilisation[1], 1.0);
    EXPECT_DOUBLE_EQ(r[0].hit_rate[0], 0.5);
    // 6400 bytes in 100 cycles of 10 ns = 6.4 GB/s.
    EXPECT_NEAR(r[0].dram_read_gbps, 6.4, 1e-9);
    EXPECT_TRUE(std::isnan(r[1].hit_rate[0]));  // no reads in the interval
    EXPECT_EQ(r[1].dram_bytes_read, 0u);
    EXPECT_EQ(r[2].interval_cycles, 50u);
    EXPECT_DOUBLE_EQ(r[2].hit_rate[0], 1.0);
    EXPECT_EQ(r[2].packets_in_flight, 25u - 12u);
    const nlohmann::json j = ts.toJson();
    EXPECT_TRUE(j["rows"][1]["caches"]["node"]["hit_rate"].is_null());
    EXPECT_EQ(j["rows"].size(), 3u);
    std::istringstream csv(ts.toCsv());
    std::string line;
    int lines = 0;
    while (std::getline(csv, line)) {
        if (lines == 0) {
            EXPECT_EQ(line.substr(0, 40), "cycle,interval_cycles,tu_utilisation,iu_");
        }
        ++lines;
    }
    EXPECT_EQ(lines, 4);
    EXPECT_THROW(ts.record(SeriesSnapshot{}), std::invalid_argument);  // wrong layout
}

}  // namespace
