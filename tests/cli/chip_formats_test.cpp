// The chip's datapath formats (traversal.format, intersection.format): `rtsim run` in a child
// process per simulation must give the golden model's image bit for bit when both render with
// the same emulated formats; bad format values are configuration errors naming the key. Frames
// are tiny: a coarse format visits many more cells and the chip has no work cap.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "datapath/chip_formats.h"
#include "golden/tracer.h"
#include "rtl_model/params.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using namespace rtsim::test;  // runRtsim, makeTempDir, readJsonFile, readText, sharedScene

namespace {

struct FormatCase {
    std::string name;          ///< test name suffix
    std::string scene;         ///< scene and frame options
    std::string traversal;     ///< traversal.format
    std::string intersection;  ///< intersection.format
};

std::ostream& operator<<(std::ostream& os, const FormatCase& c) { return os << c.name; }

const std::string kTinyCornell = "cornell --tessellation 0 --width 16 --height 12 --max-depth 2";

/// Each format in the traversal alone, the intersection alone and both; one shared scene.
std::vector<FormatCase> formatCases() {
    std::vector<FormatCase> c;
    for (const std::string f : {"fp24", "fp16", "bf16"}) {
        c.push_back({"Traversal_" + f, kTinyCornell, f, "float"});
        c.push_back({"Intersection_" + f, kTinyCornell, "float", f});
        c.push_back({"Both_" + f, kTinyCornell, f, f});
    }
    c.push_back({"TetraBoth_fp16",
                 sharedScene("nff/tetra.nff") + " --tessellation 0 --width 16 --height 12",
                 "fp16", "fp16"});
    return c;
}

class ChipFormatRun : public ::testing::TestWithParam<FormatCase> {};

TEST_P(ChipFormatRun, BitExactAgainstGoldenInTheSameFormats) {
    const FormatCase& fc = GetParam();
    const std::string out = makeTempDir("formats_" + fc.name);
    auto r = runRtsim("run " + fc.scene + " --set traversal.format=" + fc.traversal +
                      " --set intersection.format=" + fc.intersection + " --out " + out);
    EXPECT_EQ(r.status, 0) << r.output;
    ASSERT_TRUE(fs::exists(out + "/stats.json")) << r.output;
    const nlohmann::json j = readJsonFile(out + "/stats.json");
    ASSERT_TRUE(j["outcome"]["completed"].get<bool>()) << j["outcome"].dump();
    EXPECT_TRUE(j["comparison"]["bit_exact"].get<bool>()) << j["comparison"].dump();
    EXPECT_TRUE(j["rays_match_golden"].get<bool>())
        << "chip " << j["rays"].dump() << " golden " << j["golden"]["rays"].dump();
    EXPECT_EQ(j["formats"]["traversal"], fc.traversal);
    EXPECT_EQ(j["formats"]["intersection"], fc.intersection);
    EXPECT_EQ(j["formats"]["traversal_conservative"].get<bool>(), fc.traversal != "float");
    EXPECT_EQ(j["config"]["traversal"]["format"], fc.traversal);
    const std::string summary = readText(out + "/summary.txt");
    EXPECT_NE(summary.find("formats          traversal " + fc.traversal), std::string::npos)
        << summary;
    EXPECT_NE(summary.find("the golden model in the same formats"), std::string::npos) << summary;
}

INSTANTIATE_TEST_SUITE_P(Formats, ChipFormatRun, ::testing::ValuesIn(formatCases()),
                         [](const auto& info) { return info.param.name; });

TEST(ChipFormatRunDefault, FloatIsReportedAsTheChipsOwnDatapath) {
    const std::string out = makeTempDir("formats_default");
    auto r = runRtsim("run " + kTinyCornell + " --out " + out);
    EXPECT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = readJsonFile(out + "/stats.json");
    EXPECT_EQ(j["formats"]["traversal"], "float");
    EXPECT_EQ(j["formats"]["intersection"], "float");
    EXPECT_FALSE(j["formats"]["traversal_conservative"].get<bool>());
    EXPECT_NE(readText(out + "/summary.txt").find("(the chip's float datapaths)"),
              std::string::npos);
}

TEST(ChipFormatErrors, BadFormatsAreExit2NamingTheKey) {
    struct Bad {
        std::string set;                 ///< the refused --set
        std::vector<std::string> words;  ///< what the message must name
    };
    const std::vector<Bad> bad = {
        {"traversal.format=fp13", {"traversal.format", "fp13", "fixed:I.F", "float:eEmM"}},
        {"intersection.format=float:e1m2", {"intersection.format", "float:e1m2", "fixed:I.F"}},
        {"traversal.format=fp64", {"traversal.format", "32-bit"}},  // wider than its registers
    };
    for (const Bad& b : bad) {
        auto r = runRtsim("run " + kTinyCornell + " --set " + b.set + " --out " +
                          makeTempDir("formats_err"));
        EXPECT_EQ(r.status, 2) << b.set << ": " << r.output;
        for (const std::string& w : b.words)
            EXPECT_NE(r.output.find(w), std::string::npos) << b.set << ": " << w << " in " << r.output;
    }
}

TEST(ChipFormatConfig, ExplainListsTheFormatKeys) {
    auto r = runRtsim("config --explain");
    EXPECT_EQ(r.status, 0) << r.output;
    for (const char* key : {"traversal.format", "intersection.format"}) {
        const size_t at = r.output.find(key);
        ASSERT_NE(at, std::string::npos) << key;
        const std::string line = r.output.substr(at, r.output.find('\n', at) - at);
        EXPECT_NE(line.find("string"), std::string::npos) << line;
        EXPECT_NE(line.find("\"float\""), std::string::npos) << line;
        EXPECT_NE(line.find("fixed:I.F"), std::string::npos) << line;
    }
}

TEST(ChipFormatConfig, RegistryStringKeepsItsValueOnARefusedOne) {
    rtsim::rtl::ParamRegistry reg;
    std::string field;
    reg.addString("unit.format", field, "float", "float | fpN", "a format",
                  [](const std::string& v) { rtsim::parseChipFormat(v); });
    EXPECT_EQ(field, "float");
    reg.set("unit.format=fp16");
    EXPECT_EQ(field, "fp16");
    reg.set("unit.format=\"float:e6m9:rz\"");
    EXPECT_EQ(field, "float:e6m9:rz");
    EXPECT_THROW(reg.set("unit.format=nope"), rtsim::rtl::ConfigError);
    EXPECT_EQ(field, "float:e6m9:rz");
    EXPECT_EQ(reg.resolvedJson()["unit"]["format"], "float:e6m9:rz");
}

TEST(ChipFormatConfig, GoldenFormatsFollowTheChipsRules) {
    using rtsim::DatapathFormats;
    using rtsim::NumberFormat;
    EXPECT_FALSE(DatapathFormats::chip("float", "float").has_value());
    // Both in one format: DatapathFormats::both (the precision study's rule), no work cap.
    const std::optional<DatapathFormats> both = DatapathFormats::chip("fp16", "fp16");
    ASSERT_TRUE(both.has_value());
    const DatapathFormats ref = DatapathFormats::both(NumberFormat::fp16());
    EXPECT_EQ(both->traversal.format, ref.traversal.format);
    EXPECT_TRUE(both->traversal.conservative);
    EXPECT_EQ(both->traversal.slack, ref.traversal.slack);
    EXPECT_EQ(both->intersection, ref.intersection);
    EXPECT_EQ(both->work_cap, 0.0);
    // A float traversal is exact fp32 with the float slack (the float datapath bit for bit).
    const std::optional<DatapathFormats> isect = DatapathFormats::chip("float", "bf16");
    ASSERT_TRUE(isect.has_value());
    EXPECT_EQ(isect->traversal.format, NumberFormat::fp32());
    EXPECT_FALSE(isect->traversal.conservative);
    EXPECT_EQ(isect->traversal.slack, double(rtsim::kTraversalSlack));
    EXPECT_EQ(isect->intersection, rtsim::parseNumberFormat("bf16"));
    // A format traversal beside a float test: the slack of fp32's test.
    const std::optional<DatapathFormats> trav = DatapathFormats::chip("fp24", "float");
    ASSERT_TRUE(trav.has_value());
    EXPECT_EQ(trav->traversal.slack, rtsim::traversalSlackFor(NumberFormat::fp32()));
    EXPECT_EQ(trav->intersection, NumberFormat::fp32());
    EXPECT_THROW(DatapathFormats::chip("fp13", "float"), std::invalid_argument);
    // What the traversal unit's float registers hold exactly.
    EXPECT_TRUE(rtsim::floatHoldsFormat(rtsim::parseNumberFormat("bf16")));
    EXPECT_TRUE(rtsim::floatHoldsFormat(rtsim::parseNumberFormat("fixed:12.13")));
    EXPECT_FALSE(rtsim::floatHoldsFormat(rtsim::parseNumberFormat("fixed:16.16")));
    EXPECT_FALSE(rtsim::floatHoldsFormat(NumberFormat::fp64()));
}

}  // namespace
