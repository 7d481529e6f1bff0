// Shared helpers of the test binary.
#pragma once

#include <string>
#include <vector>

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

/// A ray segment org + t dir, t in [tmin, tmax].
inline Ray makeRay(glm::vec3 org, glm::vec3 dir, float tmin = 0.0f, float tmax = kInfinity) {
    Ray r;
    r.org = org;
    r.dir = dir;
    r.tmin = tmin;
    r.tmax = tmax;
    return r;
}

}  // namespace rtsim::test
