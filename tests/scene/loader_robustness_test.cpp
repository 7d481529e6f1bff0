#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "support/loader_test_util.h"
#include "scene/loader.h"
#include "scene/scene_validate.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

using test::loadError;

/// The loadScene guarantees of scene/loader.h.
void expectValid(const Scene& s, const std::string& what) {
    EXPECT_FALSE(s.materials.empty()) << what;
    for (const Triangle& t : s.triangles) {
        for (const glm::vec3& p : t.p) ASSERT_TRUE(isFinite(p)) << what;
        ASSERT_LT(t.material, s.materials.size()) << what;
        ASSERT_FALSE(isDegenerate(t)) << what;
        for (const glm::vec3& n : t.n) ASSERT_NEAR(glm::length(n), 1.0f, 1e-3f) << what;
    }
}

std::string readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void writeFile(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out << bytes;
}

/// Loading must either succeed with a valid scene or throw SceneError naming the file.
void loadOrSceneError(const std::string& path) {
    std::string name = std::filesystem::path(path).filename().string();
    try {
        Scene s = loadScene(path);
        expectValid(s, path);
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
}

TEST(LoaderRobustness, EverySharedSceneLoads) {
    std::vector<std::string> files = test::allSharedScenes();
    ASSERT_GE(files.size(), 13u);
    for (const std::string& f : files) {
        SCOPED_TRACE(f);
        Scene s = loadScene(f);
        expectValid(s, f);
        EXPECT_GE(s.triangles.size(), 2u);
        EXPECT_LE(s.triangles.size(), 1000000u);
        if (f.find(".nff") != std::string::npos) {
            EXPECT_TRUE(s.camera.has_value());
            EXPECT_FALSE(s.lights.empty());
            EXPECT_EQ(s.stats.degenerate_dropped, 0u);
            EXPECT_EQ(s.camera->width, 512);
        }
        std::printf("[ scene    ] %-28s %8zu triangles %5zu materials %2zu lights%s\n",
                    std::filesystem::path(f).filename().c_str(), s.triangles.size(),
                    s.materials.size(), s.lights.size(), s.camera ? " camera" : "");
    }
}

TEST(LoaderRobustness, MissingFileAndUnknownExtension) {
    std::string e = loadError("/nonexistent/dir/scene.obj");
    EXPECT_NE(e.find("/nonexistent/dir/scene.obj"), std::string::npos) << e;
    e = loadError("/nonexistent/dir/model.gltf");
    EXPECT_NE(e.find("model.gltf"), std::string::npos) << e;
    e = loadError(test::testData("obj_texture.ppm"));
    EXPECT_NE(e.find("obj_texture.ppm"), std::string::npos) << e;
    for (const char* ext : {".gltf", ".glb", ".obj", ".nff", "cornell"})
        EXPECT_NE(e.find(ext), std::string::npos) << e;
}

TEST(LoaderRobustness, RandomBytesWithEveryExtension) {
    std::string dir = test::makeTempDir("loader_random");
    std::mt19937 rng(2026);
    for (const char* ext : {".gltf", ".glb", ".obj", ".nff"}) {
        for (int round = 0; round < 6; ++round) {
            std::string bytes(size_t(1024 + 1024 * round), '\0');
            for (char& c : bytes) c = char(rng());
            if (round == 1 && std::string(ext) == ".glb") std::memcpy(&bytes[0], "glTF\2\0\0\0", 8);
            if (round == 2) bytes.insert(0, std::string(ext) == ".nff" ? "p 3\n" : "v 1 2 3\nf ");
            std::string path = dir + "/random" + std::to_string(round) + ext;
            writeFile(path, bytes);
            SCOPED_TRACE(path);
            loadOrSceneError(path);
        }
    }
    std::filesystem::remove_all(dir);
}

TEST(LoaderRobustness, TruncatedRealFiles) {
    std::string dir = test::makeTempDir("loader_truncated");
    const std::vector<std::string> sources = {
        test::sharedScene("gltf/Box.gltf"), test::sharedScene("obj/cornell_box.obj"),
        test::sharedScene("nff/tetra.nff"), test::testData("gltf_triangle.glb"),
        test::testData("nff_small.nff")};
    for (const std::string& src : sources) {
        std::string bytes = readFile(src);
        ASSERT_FALSE(bytes.empty()) << src;
        std::string ext = std::filesystem::path(src).extension().string();
        for (double frac : {0.0, 0.1, 0.37, 0.5, 0.77, 0.93, 0.999}) {
            std::string path = dir + "/cut" + std::to_string(int(frac * 1000)) + ext;
            writeFile(path, bytes.substr(0, size_t(double(bytes.size()) * frac)));
            SCOPED_TRACE(path);
            loadOrSceneError(path);
        }
        // Byte flips in the middle of the file.
        std::mt19937 rng(11);
        for (int round = 0; round < 5; ++round) {
            std::string mutated = bytes;
            for (int k = 0; k < 8; ++k) mutated[rng() % mutated.size()] = char(rng());
            std::string path = dir + "/flip" + std::to_string(round) + ext;
            writeFile(path, mutated);
            SCOPED_TRACE(path);
            loadOrSceneError(path);
        }
    }
    std::filesystem::remove_all(dir);
}

TEST(LoaderRobustness, DegenerateTrianglesAreDroppedAndCounted) {
    Scene s;
    Triangle good, point, collinear;
    good.p[0] = {0, 0, 0};
    good.p[1] = {1, 0, 0};
    good.p[2] = {0, 1, 0};
    for (auto& n : good.n) n = glm::vec3(0.0f);
    point = good;
    point.p[1] = point.p[2] = point.p[0];
    collinear = good;
    collinear.p[2] = {1e6f, 0, 0};
    collinear.p[1] = {0.3f, 1e-9f, 0};
    s.triangles = {good, point, collinear};
    validateScene(s, "test");
    EXPECT_EQ(s.triangles.size(), 1u);
    EXPECT_EQ(s.stats.degenerate_dropped, 2u);
    EXPECT_EQ(s.triangles[0].n[2], glm::vec3(0, 0, 1));
    ASSERT_EQ(s.materials.size(), 1u);
    s.triangles[0].p[1].x = NAN;
    try {
        validateScene(s, "test");
        ADD_FAILURE() << "NaN accepted";
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("test: triangles[0]: non-finite vertex"),
                  std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace rtsim
