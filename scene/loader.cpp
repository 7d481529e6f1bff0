// loadScene: dispatch on a built-in name or the file extension, then the final validation.
#include <algorithm>
#include <cctype>
#include <filesystem>

#include "scene/loader.h"
#include "scene/scene_validate.h"

namespace rtsim {

namespace {

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

}  // namespace

Scene loadScene(const std::string& path_or_name, const LoadOptions& options) {
    if (isBuiltinScene(path_or_name)) return loadBuiltin(path_or_name, options);
    const std::string ext = lowerExtension(path_or_name);
    Scene (*loader)(const std::string&, const LoadOptions&) = nullptr;
    if (ext == ".gltf" || ext == ".glb")
        loader = &loadGltf;
    else if (ext == ".obj")
        loader = &loadObj;
    else if (ext == ".nff")
        loader = &loadNff;
    if (!loader) {
        std::string names;
        for (const std::string& n : builtinSceneNames()) names += (names.empty() ? "" : ", ") + n;
        if (ext.empty())
            throw SceneError(path_or_name + ": not a built-in scene (built-ins: " + names +
                             ") and not a scene file (.gltf, .glb, .obj, .nff)");
        throw SceneError(path_or_name + ": unknown scene type '" + ext +
                         "' (supported: .gltf, .glb, .obj, .nff, or a built-in scene: " + names +
                         ")");
    }
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path_or_name, ec))
        throw SceneError(path_or_name + ": no such file");
    Scene scene = loader(path_or_name, options);
    // The loaders validate already; a second pass is cheap and keeps the guarantee of
    // loader.h independent of how each loader ends.
    validateScene(scene, std::filesystem::path(path_or_name).filename().string());
    return scene;
}

}  // namespace rtsim
