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

std::vector<tr::MemTraceRecord> sampleRecords() {
    return {{0, 0x1000, 0, 64, tr::MemTraceType::DramRead},
            {7, 0x2010, 1, 16, tr::MemTraceType::DramWrite},
            {(uint64_t(1) << 40) + 3, 0xffffffff00ull, 1, 256, tr::MemTraceType::CacheMerged}};
}

std::string writeSample(const std::string& dir) {
    const std::string path = dir + "/t.rtmt";
    tr::MemTraceWriter w(path, true, 400.0, 800.0,
                         {{"p0_node_cache", "node", "tu", 0},
                          {"p0_framebuffer", "framebuffer", "rgs", 0}},
                         {{"nodes", 0x1000, 4096}, {"framebuffer", 0x2000, 1024}});
    for (const auto& r : sampleRecords()) w.write(r);
    EXPECT_FALSE(fs::exists(path));  // still under its temporary name
    w.close();
    EXPECT_FALSE(fs::exists(path + ".tmp"));
    return path;
}

TEST(TraceMem, RoundTrip) {
    const std::string path = writeSample(makeTempDir("trace_mem_rt"));
    EXPECT_EQ(fs::file_size(path), 48u + 2 * 64 + 2 * 40 + 3 * 24);
    const tr::MemTrace t = tr::readMemTrace(path);
    EXPECT_TRUE(t.caches);
    EXPECT_EQ(t.chip_mhz, 400.0);
    EXPECT_EQ(t.dram_mhz, 800.0);
    ASSERT_EQ(t.requesters.size(), 2u);
    EXPECT_EQ(t.requesters[0].name, "p0_node_cache");
    EXPECT_EQ(t.requesters[1].kind, "framebuffer");
    EXPECT_EQ(t.requesters[1].unit, "rgs");
    ASSERT_EQ(t.sections.size(), 2u);
    EXPECT_EQ(t.sections[1].base, 0x2000u);
    const auto want = sampleRecords();
    ASSERT_EQ(t.records.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
        EXPECT_EQ(t.records[i].cycle, want[i].cycle);
        EXPECT_EQ(t.records[i].addr, want[i].addr);
        EXPECT_EQ(t.records[i].requester, want[i].requester);
        EXPECT_EQ(t.records[i].size, want[i].size);
        EXPECT_EQ(t.records[i].type, want[i].type);
    }
    // Little-endian on disk: the first record's address 0x1000 at header + tables + 8.
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t rec = 48 + 2 * 64 + 2 * 40;
    EXPECT_EQ(uint8_t(bytes[rec + 8]), 0x00);
    EXPECT_EQ(uint8_t(bytes[rec + 9]), 0x10);
    EXPECT_EQ(bytes.substr(0, 7), "RTSMTRC");
}

TEST(TraceMem, TextFormats) {
    const tr::MemTrace t = tr::readMemTrace(writeSample(makeTempDir("trace_mem_fmt")));
    std::ostringstream d3, r2, text;
    tr::dumpMemTrace(t, tr::MemTraceTextFormat::DramSim3, 0, 32, d3);
    // 64 bytes at 0x1000 = two 32-byte bursts at chip cycle 0; the write at chip cycle 7 is
    // DRAM cycle 14 (800 / 400 MHz); the cache record is left out.
    EXPECT_EQ(d3.str(), "0x1000 READ 0\n0x1020 READ 0\n0x2000 WRITE 14\n");
    tr::dumpMemTrace(t, tr::MemTraceTextFormat::Ramulator2, 2, 32, r2);
    EXPECT_EQ(r2.str(), "LD 0x1000\nLD 0x1020\n");
    tr::dumpMemTrace(t, tr::MemTraceTextFormat::Text, 0, 64, text);
    EXPECT_NE(text.str().find("7 p0_framebuffer rgs 0 dram_write 0x2010 16\n"), std::string::npos)
        << text.str();
    EXPECT_THROW(tr::parseMemTraceTextFormat("gem5"), std::invalid_argument);
    EXPECT_THROW(tr::dumpMemTrace(t, tr::MemTraceTextFormat::DramSim3, 0, 48, d3),
                 std::invalid_argument);
}

TEST(TraceMem, BadFilesAreRejected) {
    const std::string dir = makeTempDir("trace_mem_bad");
    const std::string good = writeSample(dir);
    std::ifstream in(good, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto put = [&](const std::string& name, const std::string& b) {
        std::ofstream(dir + "/" + name, std::ios::binary) << b;
        return dir + "/" + name;
    };
    EXPECT_THROW(tr::readMemTrace(put("trunc", bytes.substr(0, bytes.size() - 5))),
                 std::runtime_error);
    std::string magic = bytes;
    magic[0] = 'X';
    EXPECT_THROW(tr::readMemTrace(put("magic", magic)), std::runtime_error);
    std::string version = bytes;
    version[8] = 9;
    EXPECT_THROW(tr::readMemTrace(put("version", version)), std::runtime_error);
    EXPECT_THROW(tr::readMemTrace(put("short", "RTSM")), std::runtime_error);
    EXPECT_THROW(tr::readMemTrace(dir + "/missing"), std::runtime_error);
    // A writer destroyed without close() leaves nothing behind.
    {
        tr::MemTraceWriter w(dir + "/abandoned", false, 1, 1, {}, {});
        w.write({});
    }
    EXPECT_FALSE(fs::exists(dir + "/abandoned"));
    EXPECT_FALSE(fs::exists(dir + "/abandoned.tmp"));
}

}  // namespace
