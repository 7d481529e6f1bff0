// The command-line side of trace_timeseries_test.cpp (tests that run the rtsim program).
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
TEST(TraceTimeSeries, RunWritesCeilCyclesOverKRows) {
    const std::string out = makeTempDir("trace_ts");
    const uint64_t k = 64;
    auto r = runRtsim("run cornell --width 8 --height 8 --sample-every " + std::to_string(k) +
                      " --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = readJsonFile(out + "/stats.json");
    const uint64_t cycles = j["frame"]["cycles"].get<uint64_t>();
    const auto& rows = j["timeseries"]["rows"];
    ASSERT_EQ(rows.size(), (cycles + k - 1) / k);
    EXPECT_EQ(j["timeseries"]["every_cycles"].get<uint64_t>(), k);
    uint64_t sum_cycles = 0, read = 0, written = 0, rays = 0;
    for (size_t i = 0; i < rows.size(); ++i) {
        const auto& row = rows[i];
        sum_cycles += row["interval_cycles"].get<uint64_t>();
        EXPECT_EQ(row["cycle"].get<uint64_t>(), std::min<uint64_t>((i + 1) * k, cycles));
        for (auto u = row["utilisation"].begin(); u != row["utilisation"].end(); ++u) {
            EXPECT_GE(u.value().get<double>(), 0.0) << u.key();
            EXPECT_LE(u.value().get<double>(), 1.0) << u.key();
        }
        for (auto c = row["caches"].begin(); c != row["caches"].end(); ++c) {
            if (c.value()["hit_rate"].is_null()) continue;
            EXPECT_GE(c.value()["hit_rate"].get<double>(), 0.0) << c.key();
            EXPECT_LE(c.value()["hit_rate"].get<double>(), 1.0) << c.key();
        }
        read += row["dram"]["bytes_read"].get<uint64_t>();
        written += row["dram"]["bytes_written"].get<uint64_t>();
        rays += row["rays_issued"].get<uint64_t>();
    }
    EXPECT_EQ(sum_cycles, cycles);
    EXPECT_EQ(read, j["dram"]["bytes_read"].get<uint64_t>());
    EXPECT_EQ(written, j["dram"]["bytes_written"].get<uint64_t>());
    EXPECT_EQ(rays, j["rays"]["total"].get<uint64_t>());
    EXPECT_EQ(rows.back()["pixels"].get<uint64_t>(), 64u);
    EXPECT_EQ(rows.back()["packets_in_flight"].get<uint64_t>(), 0u);
    // Some interval saw the traversal unit at work.
    double tu_max = 0;
    for (const auto& row : rows) tu_max = std::max(tu_max, row["utilisation"]["tu"].get<double>());
    EXPECT_GT(tu_max, 0.0);
    // The CSV: a header and one line per row.
    std::ifstream csv(out + "/timeseries.csv");
    std::string line;
    size_t lines = 0;
    while (std::getline(csv, line)) ++lines;
    EXPECT_EQ(lines, rows.size() + 1);
}

TEST(TraceTimeSeries, EveryTenThousandByDefaultOffWithZero) {
    const std::string on = makeTempDir("trace_ts_default");
    auto r = runRtsim("run cornell --width 8 --height 8 --out " + on);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = readJsonFile(on + "/stats.json");
    ASSERT_TRUE(j.contains("timeseries"));
    EXPECT_EQ(j["timeseries"]["every_cycles"].get<uint64_t>(), 10000u);
    EXPECT_EQ(j["timeseries"]["rows"].size(),
              (j["frame"]["cycles"].get<uint64_t>() + 9999) / 10000);
    EXPECT_TRUE(fs::exists(on + "/timeseries.csv"));

    const std::string off = makeTempDir("trace_ts_off");
    r = runRtsim("run cornell --width 8 --height 8 --sample-every 0 --out " + off);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json k = readJsonFile(off + "/stats.json");
    EXPECT_FALSE(k.contains("timeseries"));
    EXPECT_FALSE(fs::exists(off + "/timeseries.csv"));
    // The time series changes nothing else.
    EXPECT_EQ(j["stats"], k["stats"]);
}

}  // namespace
