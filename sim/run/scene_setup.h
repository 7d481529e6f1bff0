// Turning command-line scene arguments into a loaded scene and the camera of the run. Shared
// by every command that renders or simulates a frame.
#pragma once

#include <optional>
#include <string>

#include "datapath/camera.h"
#include "datapath/triangle_test.h"
#include "scene/effects.h"
#include "scene/kdtree.h"
#include "scene/loader.h"
#include "scene/memory_image.h"
#include "scene/scene.h"
#include "sim/run/memory_budget.h"

namespace rtsim {

struct SceneArgs {
    std::string scene = kDefaultScene;  ///< file path or built-in name (with optional ":N")
    int width = 0;                      ///< 0 = the scene camera's (or the default 512)
    int height = 0;                     ///< 0 = the scene camera's, or from width and aspect
    LoadOptions load;                   ///< tessellation, camera index, built-in size
    bool kd_cache = true;               ///< obtain the kd-tree through the cache (--no-cache: build it)
    uint64_t max_memory = 0;            ///< bytes the run may use (--max-memory); 0 = the machine's available memory
    /// --time T: the scene posed at T seconds of its animation (scene/animation.h, poseScene)
    /// before anything else sees it; unset: the scene as loaded.
    std::optional<double> time;
    /// --flatten: simulate a scene with instances in its flattened form (one kd-tree over
    /// every placed triangle), as before two-level scenes, for comparison.
    bool flatten = false;
};

struct PreparedScene {
    Scene scene;
    Camera camera;               ///< the camera of this run, resolution applied
    std::string camera_origin;   ///< "scene" (the file's camera) or "framed" (bounding box)
    double load_seconds = 0.0;
};

/// Load the scene (posed at args.time if set) and decide the camera: the scene's own, else one
/// framing its bounds;
/// --width/--height override the resolution (one of them alone keeps the aspect ratio).
PreparedScene prepareScene(const SceneArgs& args);

/// Everything a frame is rendered or simulated from: the scene and camera, its effects, its
/// kd-tree and the chip's memory image (records of the kind `test` reads).
struct FrameSetup {
    PreparedScene prepared;
    Effects effects;
    KdTree tree;                            ///< the flattened scene's tree (empty when two-level)
    std::optional<InstancedTree> instanced; ///< the two-level form, when the frame uses it
    MemoryImage image;
    double image_seconds = 0.0;  ///< time to lay out the memory image
};

/// Load the scene (prepareScene), analyse its effects with the ray tree bounded by max_depth,
/// obtain the kd-tree (from the kd-tree cache unless args.kd_cache is off; its warnings join
/// the scene's and go to stderr) and lay out the memory image, with stage notes on a terminal.
/// Before the tree is built (not when it comes from the cache) and again before the memory
/// image is laid out, the memory the run needs is estimated (sim/run/memory_budget.h) and a run
/// above args.max_memory is refused.
/// `two_level`: the caller can use the two-level form; it is then used when the scene calls
/// for it (wantsTwoLevel) and args.flatten is off: the objects' trees and the top-level tree
/// are built (no kd-tree cache) and the image is buildInstancedMemoryImage's.
FrameSetup setupFrame(const SceneArgs& args, int max_depth, TriangleTestKind test,
                      FrameUse use = FrameUse::Chip, bool two_level = false);

}  // namespace rtsim
