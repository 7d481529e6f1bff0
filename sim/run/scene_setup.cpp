#include "sim/run/scene_setup.h"

#include "scene/animation.h"

#include <chrono>
#include <cstdio>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "sim/run/kdtree_cache.h"
#include "sim/run/memory_budget.h"
#include "sim/util/progress.h"

namespace rtsim {

PreparedScene prepareScene(const SceneArgs& args) {
    if (args.width < 0 || args.height < 0 || args.width > 16384 || args.height > 16384)
        throw std::runtime_error("--width/--height: expected 1 to 16384 pixels");
    auto t0 = std::chrono::steady_clock::now();
    PreparedScene p;
    p.scene = loadScene(args.scene, args.load);
    if (args.time) p.scene = poseScene(p.scene, *args.time);
    p.load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    int w = 512, h = 384;
    if (p.scene.camera) {
        w = p.scene.camera->width;
        h = p.scene.camera->height;
    }
    double aspect = double(w) / double(h);
    if (args.width && args.height) {
        w = args.width;
        h = args.height;
    } else if (args.width) {
        w = args.width;
        h = std::max(1, int(std::lround(w / aspect)));
    } else if (args.height) {
        h = args.height;
        w = std::max(1, int(std::lround(h * aspect)));
    }
    if (p.scene.camera) {
        p.camera = *p.scene.camera;
        p.camera.width = w;
        p.camera.height = h;
        p.camera_origin = "scene";
    } else {
        p.camera = frameBounds(p.scene.bounds(), w, h);
        p.camera_origin = "framed";
    }
    return p;
}

FrameSetup setupFrame(const SceneArgs& args, int max_depth, TriangleTestKind test, FrameUse use,
                      bool two_level) {
    FrameSetup f;
    stageNote("loading " + args.scene + " ...");
    f.prepared = prepareScene(args);
    f.effects = analyzeEffects(f.prepared.scene, max_depth);
    // Lays out the image with `layout`, timed (image_seconds).
    auto timedImage = [&f](auto&& layout) {
        const auto start = std::chrono::steady_clock::now();
        f.image = layout();
        f.image_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    if (two_level && !args.flatten && wantsTwoLevel(f.prepared.scene)) {
        stageNote("building the two-level tree over " +
                  std::to_string(f.prepared.scene.objects.size()) + " objects and " +
                  std::to_string(f.prepared.scene.instances.size()) + " instances ...");
        f.instanced = buildInstancedTree(f.prepared.scene);
        timedImage([&] {
            return buildInstancedMemoryImage(f.prepared.scene, *f.instanced, recordKindFor(test),
                                             f.prepared.camera.width, f.prepared.camera.height);
        });
        return f;
    }
    const uint64_t pixels = uint64_t(f.prepared.camera.width) * uint64_t(f.prepared.camera.height);
    const uint64_t triangles = f.prepared.scene.triangles.size();
    stageNote("obtaining the kd-tree over " + std::to_string(f.prepared.scene.triangles.size()) +
              " triangles ...");
    std::vector<std::string> warnings;
    // The build's peak is checked only when the tree is built (a cached tree needs none of it).
    f.tree = obtainKdTree(f.prepared.scene.triangles, KdBuildParams{}, args.kd_cache,
                          defaultCacheDir(), warnings, [&] {
                              checkMemoryBudget(estimateBeforeBuild(triangles, pixels,
                                                                    std::thread::hardware_concurrency(), use),
                                                args.max_memory, "building the kd-tree");
                          });
    for (const std::string& w : warnings) {
        std::fprintf(stderr, "rtsim: warning: %s\n", w.c_str());
        f.prepared.scene.warnings.push_back(w);
    }
    checkMemoryBudget(estimateAfterBuild(triangles, pixels, f.tree.nodes.size(), f.tree.tri_ids.size(), use),
                      args.max_memory, "laying out the memory image");
    timedImage([&] {
        return buildMemoryImage(f.prepared.scene, f.tree, recordKindFor(test),
                                f.prepared.camera.width, f.prepared.camera.height);
    });
    return f;
}

}  // namespace rtsim
