// The command-line side of trace_mem_test.cpp (tests that run the rtsim program).
// Memory-access traces (traces/mem_trace.h): the binary format round trip and its error
// checks, `rtsim run --mem-trace` against the run's own statistics, and `rtsim trace
// dump|stats` including the DRAMSim3 and Ramulator 2 text formats.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"
#include "traces/mem_trace.h"
#include "traces/mem_trace_text.h"

namespace fs = std::filesystem;
using rtsim::test::makeTempDir;
using rtsim::test::readJsonFile;
using rtsim::test::runRtsim;
namespace tr = rtsim::traces;

namespace {
uint64_t sumChannels(const nlohmann::json& memif, const char* counter) {
    uint64_t n = 0;
    for (auto it = memif.begin(); it != memif.end(); ++it)
        if (it.key().rfind("channel", 0) == 0) n += it.value()[counter].get<uint64_t>();
    return n;
}

TEST(TraceMem, RunTraceMatchesStatsAndCli) {
    const std::string out = makeTempDir("trace_mem_run");
    const std::string file = out + "/mem.rtmt";
    auto r = runRtsim("run cornell --width 8 --height 8 --set pipelines=2 --mem-trace " + file +
                      " --mem-trace-caches --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = readJsonFile(out + "/stats.json");
    const tr::MemTrace t = tr::readMemTrace(file);
    EXPECT_TRUE(t.caches);
    uint64_t reads = 0, writes = 0, read_bytes = 0, write_bytes = 0;
    std::map<std::string, std::array<uint64_t, 3>> per_kind;  // hits, misses, merged
    for (const auto& rec : t.records) {
        ASSERT_LT(rec.requester, t.requesters.size());
        const std::string kind = t.requesters[rec.requester].kind;
        switch (rec.type) {
        case tr::MemTraceType::DramRead: ++reads, read_bytes += rec.size; break;
        case tr::MemTraceType::DramWrite: ++writes, write_bytes += rec.size; break;
        case tr::MemTraceType::CacheHit: ++per_kind[kind][0]; break;
        case tr::MemTraceType::CacheMiss: ++per_kind[kind][1]; break;
        case tr::MemTraceType::CacheMerged: ++per_kind[kind][2]; break;
        default: break;
        }
        EXPECT_LE(rec.cycle, j["frame"]["cycles"].get<uint64_t>());
    }
    const auto& memif = j["stats"]["memory_interface"];
    EXPECT_EQ(reads, sumChannels(memif, "read_requests"));
    EXPECT_EQ(writes, sumChannels(memif, "write_requests"));
    EXPECT_EQ(read_bytes, j["dram"]["bytes_read"].get<uint64_t>());
    EXPECT_EQ(write_bytes, j["dram"]["bytes_written"].get<uint64_t>());
    for (auto it = j["caches"].begin(); it != j["caches"].end(); ++it) {
        EXPECT_EQ(per_kind[it.key()][0], it.value()["hits"].get<uint64_t>()) << it.key();
        EXPECT_EQ(per_kind[it.key()][1], it.value()["misses"].get<uint64_t>()) << it.key();
        EXPECT_EQ(per_kind[it.key()][2], it.value()["merged"].get<uint64_t>()) << it.key();
    }
    // Two pipelines: per-pipeline caches and a framebuffer port each.
    bool p1_fb = false;
    for (const auto& q : t.requesters)
        p1_fb = p1_fb || (q.name == "p1_framebuffer" && q.pipeline == 1);
    EXPECT_TRUE(p1_fb);

    auto stats = runRtsim("trace stats " + file);
    ASSERT_EQ(stats.status, 0) << stats.output;
    EXPECT_NE(stats.output.find("records: " + std::to_string(t.records.size())), std::string::npos)
        << stats.output;
    EXPECT_NE(stats.output.find("p0_node_cache"), std::string::npos);
    EXPECT_NE(stats.output.find("framebuffer"), std::string::npos);

    auto dump = runRtsim("trace dump " + file + " --limit 5");
    ASSERT_EQ(dump.status, 0) << dump.output;
    std::istringstream lines(dump.output);
    std::string line;
    int records = 0;
    while (std::getline(lines, line))
        if (!line.empty() && line[0] != '#') ++records;
    EXPECT_EQ(records, 5);

    auto d3 = runRtsim("trace dump " + file + " --format dramsim3 --burst-bytes 64");
    ASSERT_EQ(d3.status, 0) << d3.output;
    const std::regex d3_line("0x[0-9a-f]+ (READ|WRITE) [0-9]+");
    std::istringstream d3_lines(d3.output);
    uint64_t d3_count = 0;
    while (std::getline(d3_lines, line)) {
        EXPECT_TRUE(std::regex_match(line, d3_line)) << line;
        ++d3_count;
    }
    uint64_t bursts = 0;
    for (const auto& rec : t.records)
        if (tr::isDram(rec.type))
            bursts += ((rec.addr + rec.size - 1) / 64) - (rec.addr / 64) + 1;
    EXPECT_EQ(d3_count, bursts);

    auto r2 = runRtsim("trace dump " + file + " --format ramulator2 --limit 3");
    ASSERT_EQ(r2.status, 0) << r2.output;
    std::istringstream r2_lines(r2.output);
    int r2_count = 0;
    while (std::getline(r2_lines, line)) {
        EXPECT_TRUE(std::regex_match(line, std::regex("(LD|ST) 0x[0-9a-f]+"))) << line;
        ++r2_count;
    }
    EXPECT_EQ(r2_count, 3);
}

TEST(TraceMem, TracesChangeNoStatistic) {
    const std::string plain = makeTempDir("trace_plain"), traced = makeTempDir("trace_all");
    auto a = runRtsim("run cornell --width 8 --height 8 --out " + plain);
    auto b = runRtsim("run cornell --width 8 --height 8 --mem-trace " + traced +
                      "/m.rtmt --mem-trace-caches --vcd " + traced + "/w.vcd --out " + traced);
    ASSERT_EQ(a.status, 0) << a.output;
    ASSERT_EQ(b.status, 0) << b.output;
    const nlohmann::json ja = readJsonFile(plain + "/stats.json");
    const nlohmann::json jb = readJsonFile(traced + "/stats.json");
    EXPECT_EQ(ja["stats"], jb["stats"]);
    EXPECT_EQ(ja["timeseries"], jb["timeseries"]);
}

TEST(TraceMem, CliErrors) {
    const std::string dir = makeTempDir("trace_mem_cli");
    std::ofstream(dir + "/junk") << "not a trace";
    auto r = runRtsim("trace stats " + dir + "/junk");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("junk"), std::string::npos) << r.output;
    EXPECT_EQ(runRtsim("trace dump " + dir + "/missing").status, 2);
    EXPECT_EQ(runRtsim("run cornell --width 8 --height 8 --mem-trace-caches --out " + dir).status,
              2);
    auto bad = runRtsim("run cornell --width 8 --height 8 --mem-trace " + dir +
                        "/no/such/dir/m.rtmt --out " + dir + "/o");
    EXPECT_EQ(bad.status, 2) << bad.output;
    EXPECT_NE(bad.output.find("m.rtmt"), std::string::npos) << bad.output;
}

}  // namespace
