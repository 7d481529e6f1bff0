// rtsim fidelity on every shared scene and the built-in ones, small: every mode runs, the
// cycle mode's image is bit-exact and the sampled mode's rendered tiles are too.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace rtsim {
namespace {

class FidelityScenes : public ::testing::TestWithParam<std::string> {};

TEST_P(FidelityScenes, EveryModeRunsAndTheImagesAreExact) {
    const std::string out = test::makeTempDir("fidelity_scene");
    const test::RunResult r = test::runRtsim(
        "fidelity " + GetParam() + " --tessellation 0 --width 32 --height 24 --max-depth 2 "
        "--sample 1/2 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = test::readJsonFile(out + "/fidelity.json");
    ASSERT_GE(j["modes"].size(), 2u);
    for (const auto& m : j["modes"]) {
        EXPECT_TRUE(m["ok"].get<bool>()) << m.dump();
        EXPECT_GT(m["fps"]["value"].get<double>(), 0.0) << m.dump();
        if (!m["image_exact"].is_null()) {
            EXPECT_TRUE(m["image_exact"].get<bool>()) << m.dump();
        }
    }
}

std::vector<std::string> fidelityScenes() {
    std::vector<std::string> s = {"cornell", "sphereflake:1", "terrain:16"};
    for (const std::string& f : test::allSharedScenes()) s.push_back(f);
    return s;
}

INSTANTIATE_TEST_SUITE_P(Scenes, FidelityScenes, ::testing::ValuesIn(fidelityScenes()),
                         [](const auto& info) {
                             std::string n = std::filesystem::path(info.param).filename().string();
                             for (char& c : n)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return n;
                         });

}  // namespace
}  // namespace rtsim
