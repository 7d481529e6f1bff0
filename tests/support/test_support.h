// Shared helpers of the test binary.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "datapath/ray.h"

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

/// A ray segment org + t dir, t in [tmin, tmax] (datapath/ray.h).
using rtsim::makeRay;

}  // namespace rtsim::test
