// One stats.json schema for every mode: `rtsim run` in cycle, tlm and analytic mode on the same
// frame gives the same set of keys under "stats", "units", "caches", "rays" and "traversal"
// (every statistic is declared once, in its unit; a mode without a clock declares the clocked
// ones unmeasured, as null), and the units' work counters a model does measure equal the
// clocked chip's.
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace {

using rtsim::test::makeTempDir;
using rtsim::test::readJsonFile;
using rtsim::test::runRtsim;
using rtsim::test::sharedScene;

struct SchemaCase {
    std::string name;  ///< test name suffix
    std::string args;  ///< scene and options of `rtsim run`
};

std::ostream& operator<<(std::ostream& os, const SchemaCase& c) {
    return os << c.name;
}

/// Every key path of `j` ("a.b.c"), objects only.
void keyPaths(const nlohmann::json& j, const std::string& prefix, std::set<std::string>& out) {
    if (!j.is_object()) return;
    for (auto it = j.begin(); it != j.end(); ++it) {
        const std::string p = prefix.empty() ? it.key() : prefix + "." + it.key();
        out.insert(p);
        keyPaths(it.value(), p, out);
    }
}

std::set<std::string> keys(const nlohmann::json& j) {
    std::set<std::string> out;
    keyPaths(j, "", out);
    return out;
}

/// The keys of `a` that `b` lacks, for the failure message.
std::string missing(const std::set<std::string>& a, const std::set<std::string>& b) {
    std::string s;
    for (const std::string& k : a)
        if (!b.count(k)) s += k + " ";
    return s.empty() ? "(none)" : s;
}

nlohmann::json runMode(const SchemaCase& c, const std::string& mode) {
    const std::string dir = makeTempDir("schema_" + c.name + "_" + mode);
    const auto r = runRtsim("run " + c.args + " --fidelity " + mode + " --out " + dir);
    EXPECT_EQ(r.status, 0) << r.output;
    return readJsonFile(dir + "/stats.json");
}

class StatsSchema : public ::testing::TestWithParam<SchemaCase> {};

TEST_P(StatsSchema, EveryModeHasTheSameKeys) {
    const SchemaCase& c = GetParam();
    const nlohmann::json cycle = runMode(c, "cycle");
    for (const std::string mode : {"tlm", "analytic"}) {
        const nlohmann::json m = runMode(c, mode);
        for (const char* section : {"stats", "units", "caches", "rays", "traversal"}) {
            const std::set<std::string> kc = keys(cycle[section]), km = keys(m[section]);
            EXPECT_EQ(kc, km) << mode << " " << section << ": missing in " << mode << ": "
                              << missing(kc, km) << "; only in " << mode << ": " << missing(km, kc);
        }
        // The units' work counters: whatever the model measures equals the clocked chip's;
        // the clocked ones (activity) are null.
        const nlohmann::json& sc = cycle["stats"];
        const nlohmann::json& sm = m["stats"];
        int compared = 0;
        for (auto p = sm.begin(); p != sm.end(); ++p) {
            if (p.key().rfind("pipeline", 0) != 0) continue;
            for (const char* unit : {"rgs", "tu", "lu", "iu"}) {
                if (!p.value().contains(unit)) continue;
                const nlohmann::json& um = p.value()[unit];
                const nlohmann::json& uc = sc[p.key()][unit];
                EXPECT_TRUE(um["busy_cycles"].is_null()) << mode << " " << p.key() << "." << unit;
                for (auto s = um.begin(); s != um.end(); ++s) {
                    if (!s.value().is_number_unsigned()) continue;
                    EXPECT_EQ(s.value(), uc[s.key()])
                        << mode << " " << p.key() << "." << unit << "." << s.key();
                    ++compared;
                }
            }
        }
        EXPECT_GT(compared, 20) << mode;
        EXPECT_TRUE(m["units"]["tu"]["busy"].is_null()) << m["units"].dump();
    }
}

INSTANTIATE_TEST_SUITE_P(
    Modes, StatsSchema,
    ::testing::Values(SchemaCase{"cornell", "cornell --width 32 --height 24"},
                      SchemaCase{"saarcor", "cornell --width 32 --height 24 --config saarcor"},
                      SchemaCase{"shared_caches",
                                 "cornell --width 32 --height 24 --set pipelines=2 "
                                 "--set caches.sharing=shared --set "
                                 "dram.model=simple"},
                      // --flatten: the approximate modes have no two-level form.
                      SchemaCase{"textured", sharedScene("gltf/BoxTextured.gltf") +
                                                 " --width 32 --height 24 --config rpu --flatten"}),
    [](const ::testing::TestParamInfo<SchemaCase>& i) { return i.param.name; });

}  // namespace
