// Shared helpers of the test binary.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "datapath/ray.h"
#include "scene/scene.h"

namespace rtsim::test {

/// Absolute path of a file under ../shared/scenes (e.g. "nff/teapot.nff").
std::string sharedScene(const std::string& relative);
/// Every scene file shipped in ../shared/scenes (.nff, .obj, .gltf, .glb), sorted.
std::vector<std::string> allSharedScenes();
/// A fresh, empty temporary directory for one test.
std::string makeTempDir(const std::string& tag);
/// Path of the rtsim executable built alongside the tests.
std::string rtsimBinary();

/// What a child process of the rtsim binary did.
struct RunResult {
    int status = -1;     ///< exit status (-1 if it did not exit normally)
    std::string output;  ///< stdout and stderr together
};
/// Run `rtsim ARGS` in a child process (a SystemC design per process) and wait for it.
RunResult runRtsim(const std::string& args);
/// Run a shell command line (stdout and stderr captured together) and wait for it.
RunResult runShell(const std::string& command);
/// Absolute path of a file of the source tree (e.g. "scripts/slurm-local.sh").
inline std::string sourcePath(const std::string& relative) {
    return std::string(RTSIM_SOURCE_DIR) + "/" + relative;
}
/// The whole text of a file ("" if unreadable).
std::string readText(const std::string& path);

/// A CSV file as a header and rows of cells (plain cells only: no quoting).
struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    /// The cell of `column` in row `r` ("" if there is no such column).
    std::string at(size_t r, const std::string& column) const;
    /// True if the header names `column`.
    bool has(const std::string& column) const;
};
/// Read a CSV file (an empty Csv if unreadable).
Csv readCsv(const std::string& path);

/// Parse a JSON file (throws if unreadable or malformed).
nlohmann::json readJsonFile(const std::string& path);

/// A triangle with corners a, b, c (normals, UVs and material left at their defaults).
inline Triangle makeTriangle(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
    Triangle t;
    t.p[0] = a;
    t.p[1] = b;
    t.p[2] = c;
    return t;
}

/// Every shared scene (allSharedScenes) followed by `builtins` (built-in scene names): the
/// parameters of the tests that run on every scene.
std::vector<std::string> scenesAnd(const std::vector<std::string>& builtins);
/// A gtest parameter name for scene `param` (a path or a built-in name) at `index`: the
/// index, then the file name with every character but letters and digits made '_'.
std::string sceneParamName(const std::string& param, size_t index);

/// A ray segment org + t dir, t in [tmin, tmax] (datapath/ray.h).
using rtsim::makeRay;

}  // namespace rtsim::test
