// rtsim report (sim/report/report_html.h): the per-tile cycles rtsim run writes, the page built from a
// real run directory and rendered by headless Chromium (every image decoded, no script error:
// the page's own check sets body data-rendered="ok"), and bad input refused with exit status
// 2 and no report file left behind.
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace fs = std::filesystem;
using rtsim::test::makeTempDir;
using rtsim::test::readJsonFile;
using rtsim::test::readText;
using rtsim::test::runRtsim;
using rtsim::test::runShell;

namespace {

constexpr const char* kChromium = "/usr/bin/chromium";

TEST(Report, RunWritesCyclesPerTile) {
    const std::string dir = makeTempDir("report_tiles");
    // 20 x 12 pixels in 4 x 4 tiles (16-ray packets): a 5 x 3 grid, on two pipelines.
    auto run = runRtsim("run cornell --width 20 --height 12 --set packet.rays=16 --set pipelines=2 "
                        "--out " + dir);
    ASSERT_EQ(run.status, 0) << run.output;
    const nlohmann::json j = readJsonFile(dir + "/stats.json");
    const nlohmann::json& t = j["tiles"];
    EXPECT_EQ(t["tile_size"], 4);
    EXPECT_EQ(t["columns"], 5);
    EXPECT_EQ(t["rows"], 3);
    ASSERT_EQ(t["cycles"].size(), 15u);
    for (size_t i = 0; i < 15; ++i) {
        const uint64_t c = t["cycles"][i].get<uint64_t>();
        // Every tile took time, and no tile more than the frame.
        EXPECT_GT(c, 0u) << "tile " << i;
        EXPECT_LT(c, j["frame"]["cycles"].get<uint64_t>()) << "tile " << i;
    }
}

TEST(Report, RendersInHeadlessChromium) {
    ASSERT_TRUE(fs::exists(kChromium))
        << kChromium << " is missing: the report test needs Debian's chromium package "
        << "(scripts/install-deps.sh installs it)";
    const std::string dir = makeTempDir("report_chromium");
    auto run = runRtsim("run cornell --width 32 --height 32 --sample-every 2000 --out " + dir);
    ASSERT_EQ(run.status, 0) << run.output;
    auto rep = runRtsim("report " + dir);
    ASSERT_EQ(rep.status, 0) << rep.output;
    const std::string page = dir + "/report.html";
    ASSERT_TRUE(fs::exists(page));
    EXPECT_FALSE(fs::exists(page + ".tmp"));
    const std::string html = readText(page);
    // Self-contained: images as data: URIs, no reference to anything outside the page.
    EXPECT_EQ(std::regex_search(html, std::regex("(src|href)=\"(https?:|file:|//)")), false);
    EXPECT_NE(html.find("src=\"data:image/png;base64,"), std::string::npos);
    for (const char* title : {"Unit utilisation", "DRAM bandwidth", "Packets in flight",
                              "Cache hit rate", "Cycles per tile"})
        EXPECT_NE(html.find(title), std::string::npos) << title;

    const std::string profile = makeTempDir("report_chromium_profile");
    auto dom = runShell(std::string("timeout 120 ") + kChromium +
                        " --headless --no-sandbox --disable-gpu --no-first-run"
                        " --user-data-dir=" + profile + " --dump-dom file://" +
                        fs::absolute(page).string() + " 2>/dev/null");
    ASSERT_EQ(dom.status, 0) << dom.output;
    EXPECT_NE(dom.output.find("data-rendered=\"ok\""), std::string::npos) << dom.output.substr(0, 2000);
    EXPECT_EQ(dom.output.find("data-error"), std::string::npos)
        << dom.output.substr(dom.output.find("data-error"), 300);
    EXPECT_NE(dom.output.find("data-images=\"3\""), std::string::npos);  // chip, golden, diff
    EXPECT_NE(dom.output.find("data-charts=\"5\""), std::string::npos);  // 4 series + heat map
}

TEST(Report, BadInputIsAnErrorAndLeavesNoFile) {
    const std::string dir = makeTempDir("report_bad");
    auto missing = runRtsim("report " + dir + "/absent");
    EXPECT_EQ(missing.status, 2) << missing.output;
    EXPECT_NE(missing.output.find("not a directory"), std::string::npos) << missing.output;

    auto empty = runRtsim("report " + dir);
    EXPECT_EQ(empty.status, 2) << empty.output;
    EXPECT_NE(empty.output.find("no stats.json"), std::string::npos) << empty.output;
    EXPECT_FALSE(fs::exists(dir + "/report.html"));

    std::ofstream(dir + "/stats.json") << "{\"command\": \"run\", \"outcome\": ";
    auto broken = runRtsim("report " + dir);
    EXPECT_EQ(broken.status, 2) << broken.output;
    EXPECT_NE(broken.output.find("stats.json: not valid JSON"), std::string::npos) << broken.output;
    EXPECT_FALSE(fs::exists(dir + "/report.html"));

    // A run directory whose listed image is gone.
    std::ofstream(dir + "/stats.json", std::ios::trunc)
        << R"({"command": "run", "outcome": {"completed": false, "error": "x"},
              "files": ["chip.png"]})";
    auto noimage = runRtsim("report " + dir);
    EXPECT_EQ(noimage.status, 2) << noimage.output;
    EXPECT_NE(noimage.output.find("chip.png: cannot read"), std::string::npos) << noimage.output;
    EXPECT_FALSE(fs::exists(dir + "/report.html"));
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

}  // namespace
