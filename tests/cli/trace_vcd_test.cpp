// VCD waveforms (traces/vcd_trace.h): `rtsim run --vcd` parsed back by a small VCD reader
// (the $scope / $var header and the value changes): the channels' valid / ready and
// occupancy, caches' outstanding misses and unit states are there, a channel's valid toggles,
// and --vcd-window / --vcd-units restrict what is traced.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"
#include "traces/vcd_trace.h"

namespace fs = std::filesystem;
using rtsim::test::makeTempDir;
using rtsim::test::readJsonFile;
using rtsim::test::runRtsim;

namespace {

/// A VCD file: every variable's full name (scopes joined by '.') and its value changes.
struct Vcd {
    std::map<std::string, std::string> id_of;  ///< full name -> identifier code
    /// identifier code -> (time, value) changes
    std::map<std::string, std::vector<std::pair<uint64_t, uint64_t>>> changes;
    bool hasVar(const std::string& name) const { return id_of.count(name) != 0; }
    const std::vector<std::pair<uint64_t, uint64_t>>& of(const std::string& name) const {
        static const std::vector<std::pair<uint64_t, uint64_t>> none;
        auto it = id_of.find(name);
        if (it == id_of.end()) return none;
        auto c = changes.find(it->second);
        return c == changes.end() ? none : c->second;
    }
};

uint64_t parseBits(const std::string& bits) {
    uint64_t v = 0;
    for (char c : bits) v = v << 1 | (c == '1' ? 1 : 0);
    return v;
}

Vcd readVcd(const std::string& path) {
    std::ifstream in(path);
    EXPECT_TRUE(in.good()) << path;
    Vcd v;
    std::vector<std::string> scopes;
    std::string tok;
    uint64_t time = 0;
    bool header = true;
    while (in >> tok) {
        if (header) {
            if (tok == "$scope") {
                std::string kind, name;
                in >> kind >> name;
                scopes.push_back(name);
            } else if (tok == "$upscope") {
                if (!scopes.empty()) scopes.pop_back();
            } else if (tok == "$var") {
                std::string type, width, id, name, rest;
                in >> type >> width >> id >> name;
                while (in >> rest && rest != "$end") {}  // a bit range
                std::string full;
                // The first scope is SystemC's top ("SystemC"); the rest is the signal's.
                for (size_t i = 1; i < scopes.size(); ++i) full += scopes[i] + ".";
                v.id_of[full + name] = id;
            } else if (tok == "$enddefinitions") {
                header = false;
            }
            continue;
        }
        if (tok[0] == '#') {
            time = std::stoull(tok.substr(1));
        } else if (tok[0] == 'b') {
            std::string id;
            in >> id;
            v.changes[id].push_back({time, parseBits(tok.substr(1))});
        } else if (tok[0] == '0' || tok[0] == '1') {
            v.changes[tok.substr(1)].push_back({time, uint64_t(tok[0] - '0')});
        }
        // $dumpvars / $end / $comment tokens carry no values of their own.
    }
    return v;
}

TEST(TraceVcd, ChannelsCachesAndUnitsParseBack) {
    const std::string out = makeTempDir("trace_vcd");
    auto r = runRtsim("run cornell --width 8 --height 8 --vcd " + out + "/w.vcd --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    ASSERT_TRUE(fs::exists(out + "/w.vcd"));
    EXPECT_FALSE(fs::exists(out + "/w.vcd.tmp.vcd"));
    const Vcd v = readVcd(out + "/w.vcd");
    for (const char* name : {"cycle", "p0_packets.valid", "p0_packets.ready",
                             "p0_packets.occupancy", "p0_jobs.occupancy", "p0_node_req.valid",
                             "p0_node_cache.outstanding_misses", "p0_tu.state", "p0_iu.state"})
        EXPECT_TRUE(v.hasVar(name)) << name;
    // The RGS hands packets to the TU: the channel's valid goes 1 and back to 0.
    std::set<uint64_t> valid;
    for (const auto& c : v.of("p0_packets.valid")) valid.insert(c.second);
    EXPECT_EQ(valid, (std::set<uint64_t>{0, 1}));
    // The node cache misses at some point.
    uint64_t misses = 0;
    for (const auto& c : v.of("p0_node_cache.outstanding_misses"))
        misses = std::max(misses, c.second);
    EXPECT_GT(misses, 0u);
    // The cycle counter runs to the frame's next-to-last cycle: SystemC dumps no values in
    // the time step that sc_stop() ends, the falling edge of the frame's last cycle.
    const nlohmann::json j = readJsonFile(out + "/stats.json");
    ASSERT_FALSE(v.of("cycle").empty());
    EXPECT_EQ(v.of("cycle").back().second + 2, j["frame"]["cycles"].get<uint64_t>());
}

TEST(TraceVcd, WindowAndUnitsRestrictTheTrace) {
    const std::string out = makeTempDir("trace_vcd_win");
    auto r = runRtsim("run cornell --width 8 --height 8 --vcd " + out +
                      "/w.vcd --vcd-window 100:200 --vcd-units cache --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    const Vcd v = readVcd(out + "/w.vcd");
    EXPECT_TRUE(v.hasVar("p0_node_cache.outstanding_misses"));
    EXPECT_TRUE(v.hasVar("p0_node_req.valid"));  // TU -> node cache: tagged cache too
    EXPECT_FALSE(v.hasVar("p0_tu.state"));
    EXPECT_FALSE(v.hasVar("p0_packets.valid"));
    uint64_t lo = UINT64_MAX, hi = 0;
    for (const auto& c : v.of("cycle")) {
        if (c.first == 0 && c.second == 0) continue;  // the initial value
        lo = std::min(lo, c.second);
        hi = std::max(hi, c.second);
    }
    EXPECT_EQ(lo, 100u);
    EXPECT_EQ(hi, 199u);
}

TEST(TraceVcd, OptionErrors) {
    EXPECT_THROW(rtsim::traces::parseVcdUnits("tu,gpu"), std::invalid_argument);
    uint64_t a = 0, b = 0;
    EXPECT_THROW(rtsim::traces::parseVcdWindow("200:100", a, b), std::invalid_argument);
    EXPECT_THROW(rtsim::traces::parseVcdWindow("12", a, b), std::invalid_argument);
    rtsim::traces::parseVcdWindow(":50", a, b);
    EXPECT_EQ(a, 0u);
    EXPECT_EQ(b, 50u);
    const std::string out = makeTempDir("trace_vcd_err");
    auto r = runRtsim("run cornell --width 8 --height 8 --vcd " + out +
                      "/w.vcd --vcd-units gpu --out " + out);
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("--vcd-units"), std::string::npos) << r.output;
}

}  // namespace
