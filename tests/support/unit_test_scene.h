// The small real scene the unit testbenches read from DRAM: the built-in cornell box at
// tessellation 0 (2,572 triangles), its kd-tree and memory image (4x4 framebuffer).
#pragma once

#include "scene/kdtree.h"
#include "scene/loader.h"
#include "scene/memory_image.h"
#include "scene/scene.h"

namespace rtsim::test {

struct UnitTestScene {
    Scene scene;
    KdTree tree;
    MemoryImage image;
};

inline UnitTestScene loadUnitTestScene(TriangleRecordKind records = TriangleRecordKind::Vertices) {
    UnitTestScene s;
    LoadOptions opt;
    opt.tessellation = 0;
    s.scene = loadScene("cornell", opt);
    s.tree = buildKdTree(s.scene.triangles);
    s.image = buildMemoryImage(s.scene, s.tree, records, 4, 4);
    return s;
}

}  // namespace rtsim::test
