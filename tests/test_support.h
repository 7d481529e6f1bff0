// Shared helpers of the test binary.
#pragma once

#include <string>
#include <vector>

namespace rtsim::test {

/// Absolute path of a file under ../shared/scenes (e.g. "nff/teapot.nff").
std::string sharedScene(const std::string& relative);
/// Every scene file shipped in ../shared/scenes (.nff, .obj, .gltf, .glb), sorted.
std::vector<std::string> allSharedScenes();
/// A fresh, empty temporary directory for one test.
std::string makeTempDir(const std::string& tag);
/// Path of the rtsim executable built alongside the tests.
std::string rtsimBinary();

}  // namespace rtsim::test
