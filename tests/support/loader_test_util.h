// Helpers shared by the loader tests (tests/loader_*_test.cpp).
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "scene/loader.h"

namespace rtsim::test {

/// Path of a file under tests/data.
inline std::string testData(const std::string& name) {
    return std::string(RTSIM_TEST_DATA) + "/" + name;
}

/// The message of the SceneError that loading `path` throws; fails the test if it loads.
inline std::string loadError(const std::string& path, const LoadOptions& options = {}) {
    try {
        loadScene(path, options);
    } catch (const SceneError& e) {
        return e.what();
    }
    ADD_FAILURE() << path << " loaded without a SceneError";
    return "";
}

/// Twice the area of a triangle.
inline float doubleArea(const Triangle& t) {
    return glm::length(glm::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]));
}

}  // namespace rtsim::test
