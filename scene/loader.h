// Loading a scene from a file or by built-in name.
#pragma once

#include <string>
#include <vector>

#include "scene/scene.h"

namespace rtsim {

struct LoadOptions {
    /// Tessellation level for NFF spheres and cones and built-in procedural shapes: a sphere
    /// becomes an icosphere of 20 * 4^level triangles, a cone 8 * 2^level side segments (see
    /// scene/tessellate.h); level 0 is the coarsest. Grows a scene from thousands to millions
    /// of triangles.
    int tessellation = 1;
    /// glTF: which perspective camera to use (index in scene traversal order), -1 = first.
    int camera_index = -1;
    /// Size parameter of built-in procedural scenes, 0 = the scene's default. Also settable
    /// in the name: "terrain:1024" (see builtinSceneNames()).
    int builtin_size = 0;
};

/// Load SCENE: a path ending in .gltf, .glb, .obj or .nff, or a built-in name. Throws
/// SceneError with file and line on bad input. Guarantees: no NaN/Inf vertices, all indices
/// in range, degenerate triangles dropped and counted, at least one material.
Scene loadScene(const std::string& path_or_name, const LoadOptions& options = {});

Scene loadGltf(const std::string& path, const LoadOptions& options);
Scene loadObj(const std::string& path, const LoadOptions& options);
Scene loadNff(const std::string& path, const LoadOptions& options);

/// Built-in scenes: "cornell" (the default) and the scalable procedural ones.
Scene loadBuiltin(const std::string& name, const LoadOptions& options);
/// The built-in scene names. Procedural ones take a size as "NAME:N" (or
/// LoadOptions::builtin_size; the name's suffix wins), with t = LoadOptions::tessellation:
/// - "cornell": no size; 12 + 2 * 20 * 4^(t+3) triangles (10,252 at t = 1).
/// - "sphereflake:N": recursion level N in [0, 5], default 3; (9^(N+1) - 1) / 8 spheres of
///   20 * 4^t triangles plus a 2-triangle floor: N=3, t=1: 65,602; N=4: 590,482;
///   N=5, t=1: 5,314,402 (t=2: 21.3M).
/// - "terrain:N": N x N quads in [1, 4096], default 256; 2 N^2 triangles: 131,072 by
///   default, terrain:708 = 1,002,528, terrain:2048 = 8.4M, terrain:4096 = 33.6M.
std::vector<std::string> builtinSceneNames();
bool isBuiltinScene(const std::string& name);

/// The name of the scene `rtsim` uses when none is given.
inline constexpr const char* kDefaultScene = "cornell";

}  // namespace rtsim
