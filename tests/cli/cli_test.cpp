// End-to-end tests of the rtsim program: each runs the real binary in a child process.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim/util/image_io.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using rtsim::test::makeTempDir;
using rtsim::test::rtsimBinary;
using rtsim::test::sharedScene;

namespace {

using rtsim::test::RunResult;
using rtsim::test::runRtsim;

nlohmann::json readJson(const std::string& path) { return rtsim::test::readJsonFile(path); }

bool hasTemporaries(const std::string& dir) {
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().rfind(".tmp-", 0) == 0) return true;
    return false;
}

}  // namespace

TEST(Cli, GoldenDefaultSceneWritesAllResults) {
    std::string out = makeTempDir("cli_golden");
    RunResult r = runRtsim("golden --width 64 --height 64 --aov --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    for (const char* f : {"image.png", "image.exr", "aov.exr", "golden.json", "summary.txt"})
        EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
    EXPECT_FALSE(hasTemporaries(out));
    nlohmann::json j = readJson(out + "/golden.json");
    EXPECT_EQ(j["scene"]["name"], "cornell");
    EXPECT_EQ(j["camera"]["width"], 64);
    EXPECT_EQ(j["camera"]["height"], 64);
    // The default scene has a light, a mirror and a glass sphere.
    EXPECT_TRUE(j["effects"]["shadows"].get<bool>());
    EXPECT_TRUE(j["effects"]["reflection"].get<bool>());
    EXPECT_TRUE(j["effects"]["refraction"].get<bool>());
    EXPECT_EQ(j["rays"]["primary"], 64 * 64);
    EXPECT_GT(j["rays"]["shadow"].get<uint64_t>(), 0u);
    EXPECT_GT(j["kdtree"]["nodes"].get<uint64_t>(), 1u);
    // Bytes per section of the memory image: 8-byte nodes, 48-byte triangle records.
    uint64_t node_bytes = 0, tri_bytes = 0;
    for (const auto& sec : j["memory_image"]["sections"]) {
        if (sec["name"] == "nodes") node_bytes = sec["bytes"];
        if (sec["name"] == "triangles") tri_bytes = sec["bytes"];
    }
    EXPECT_EQ(node_bytes, 8u * j["kdtree"]["nodes"].get<uint64_t>());
    EXPECT_EQ(tri_bytes, 48u * j["scene"]["triangles"].get<uint64_t>());
    EXPECT_NE(r.output.find("Mrays/s"), std::string::npos) << r.output;

    rtsim::LoadedImage aov = rtsim::readImage(out + "/aov.exr");
    ASSERT_EQ(aov.channels, 5);
    // OpenEXR stores channels by name; readers may reorder them, so look them up by name.
    std::vector<std::string> names = aov.channel_names;
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names, (std::vector<std::string>{"N.x", "N.y", "N.z", "Z", "primid"}));
    size_t z = size_t(std::find(aov.channel_names.begin(), aov.channel_names.end(), "Z") -
                      aov.channel_names.begin());
    size_t id = size_t(std::find(aov.channel_names.begin(), aov.channel_names.end(), "primid") -
                       aov.channel_names.begin());
    // The centre pixel sees the back wall: finite distance and a valid triangle id; the
    // first value of every miss would be +inf / 0xFFFFFFFF, but the box is closed behind.
    size_t centre = (32 * 64 + 32) * size_t(aov.channels);
    EXPECT_TRUE(std::isfinite(aov.pixels[centre + z]));
    EXPECT_GT(aov.pixels[centre + z], 0.0f);
    EXPECT_LT(aov.pixels[centre + id], 1e6f);
}

TEST(Cli, CompareIdenticalAndDifferentImages) {
    std::string out = makeTempDir("cli_compare");
    ASSERT_EQ(runRtsim("golden --width 48 --height 32 --out " + out + "/a").status, 0);
    ASSERT_EQ(runRtsim("golden --width 48 --height 32 --max-depth 1 --out " + out + "/b").status, 0);
    RunResult same = runRtsim("compare " + out + "/a/image.exr " + out + "/a/image.exr");
    EXPECT_EQ(same.status, 0) << same.output;
    EXPECT_NE(same.output.find("bit-exact         yes"), std::string::npos) << same.output;
    // Without secondary rays the mirror and glass spheres look different.
    RunResult diff = runRtsim("compare " + out + "/a/image.exr " + out + "/b/image.exr --out " + out +
                              "/diff.png --json " + out + "/cmp.json");
    EXPECT_EQ(diff.status, 1) << diff.output;
    EXPECT_TRUE(fs::exists(out + "/diff.png"));
    nlohmann::json j = readJson(out + "/cmp.json");
    EXPECT_FALSE(j["bit_exact"].get<bool>());
    EXPECT_GT(j["differing_pixels"].get<uint64_t>(), 0u);
    // A huge tolerance makes them match.
    EXPECT_EQ(runRtsim("compare " + out + "/a/image.exr " + out + "/b/image.exr --tolerance 1e9").status, 0);
}

TEST(Cli, SceneInfoOnSharedScene) {
    RunResult r = runRtsim("scene-info " + sharedScene("nff/tetra.nff") + " --json");
    ASSERT_EQ(r.status, 0) << r.output;
    nlohmann::json j = nlohmann::json::parse(r.output);
    EXPECT_EQ(j["triangles"], 4096);
    EXPECT_TRUE(j["effects"]["shadows"].get<bool>());
    RunResult t = runRtsim("scene-info " + sharedScene("obj/cornell_box.obj"));
    EXPECT_EQ(t.status, 0) << t.output;
    EXPECT_NE(t.output.find("effects"), std::string::npos);
}

TEST(Cli, BadInputsGiveClearErrorsAndNoResults) {
    std::string out = makeTempDir("cli_bad");
    std::string bad = out + "/broken.obj";
    std::ofstream(bad) << "v 0 0 0\nv 1 0 0\nf 1 2 7\n";
    RunResult r = runRtsim("golden " + bad + " --out " + out + "/res");
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.output.find("broken.obj:3"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out + "/res/golden.json"));

    RunResult missing = runRtsim("golden " + out + "/nope.nff --out " + out + "/res");
    EXPECT_NE(missing.status, 0);
    EXPECT_NE(missing.output.find("nope.nff"), std::string::npos) << missing.output;

    RunResult badopt = runRtsim("golden --width 0 --out " + out + "/res");
    EXPECT_NE(badopt.status, 0);
    EXPECT_NE(badopt.output.find("--width"), std::string::npos) << badopt.output;

    RunResult badtest = runRtsim("golden --test nonsense --width 8 --height 8 --out " + out + "/res");
    EXPECT_NE(badtest.status, 0);
    EXPECT_NE(badtest.output.find("--test"), std::string::npos) << badtest.output;
}

TEST(Cli, HelpOnEveryCommand) {
    for (const char* c : {"golden", "compare", "scene-info"}) {
        RunResult r = runRtsim(std::string(c) + " --help");
        EXPECT_EQ(r.status, 0) << c << ": " << r.output;
        EXPECT_NE(r.output.find("--"), std::string::npos) << c;
    }
}
