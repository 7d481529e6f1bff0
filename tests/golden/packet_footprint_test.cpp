// PacketFootprint (golden/packet_footprint.h): the chip packets' lock-step work from the
// golden packets' node visits, on hand-made visits with known answers and on rendered frames:
// packets of one ray are each ray's own work, and a chip packet of 8 x 8 costs at most what its
// golden packets cost together and at least the dearest of them.
#include <algorithm>
#include <stdexcept>

#include <gtest/gtest.h>

#include "golden/packet_footprint.h"
#include "golden/tracer.h"
#include "scene/effects.h"
#include "scene/kdtree.h"
#include "scene/loader.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

KdNodeVisit inner(uint32_t node, uint32_t lanes = 0xff) { return {node, lanes, 0, false}; }
KdNodeVisit leaf(uint32_t node, uint32_t tests, uint32_t lanes = 0xff) {
    return {node, lanes, tests, true};
}

// Two golden packets of one 8 x 8 chip packet share node 0 and leaf 3: the union is counted,
// each leaf once with the most triangles a golden packet tested there, each test in the beats
// of the packet's lanes that reached the leaf (4 a beat); a lane traced alone adds its own work.
// Shadow rays are packets of their own, so their node 0 counts again; two reflection rays of the
// chip packet are one packet of rays and share their walk.
TEST(PacketFootprint, UnionOfTheGoldenPacketsWalksPerKindOfRay) {
    PacketFootprint fp(8, 4);
    const uint64_t primary = PacketFootprint::kPrimaryPath;
    const uint64_t reflection = PacketFootprint::childPath(primary, 1);
    EXPECT_NE(reflection, primary);
    EXPECT_NE(PacketFootprint::childPath(primary, 2), reflection);
    fp.beginTile(0, 0, 16, 16);
    fp.add(primary, 0, 0, 0, {inner(0), inner(1), leaf(3, 5)});
    fp.add(primary, 0, 4, 0,
           {inner(0), inner(2), leaf(3, 2, 0x0f), leaf(4, 1, 0x01), {kAloneWork, 0x02, 7, false}});
    fp.add(primary, 1, 0, 2, {inner(0)});
    fp.add(reflection, 0, 3, 3, {inner(0, 1), leaf(3, 4, 1)});  // one ray: lane 0 is (3, 3)
    fp.add(reflection, 0, 5, 5, {inner(0, 1), leaf(3, 4, 1)});
    fp.add(primary, 0, 8, 8, {leaf(9, 0)});  // an empty leaf in the fourth chip packet
    std::vector<float> px(16 * 16, 0.0f);
    std::vector<std::vector<uint32_t>> nodes(4, std::vector<uint32_t>{99});
    fp.endTile(px.data(), 16, &nodes);
    // Each chip tile's distinct nodes over its packets, in the order first visited (the
    // reads footprintReads plays); the second tile has none, and its list is replaced.
    EXPECT_EQ(nodes[0], (std::vector<uint32_t>{0, 1, 3, 2, 4}));
    EXPECT_TRUE(nodes[1].empty());
    EXPECT_TRUE(nodes[2].empty());
    EXPECT_EQ(nodes[3], (std::vector<uint32_t>{9}));
    // Primary: steps 0, 1, 2; leaf 3: 1 + 5 tests x ceil(12 lanes / 4); leaf 4: 1 + 1 x 1;
    // 7 alone. Shadow: 1. Reflection: step 0, leaf 3: 1 + 4 x ceil(2 / 4).
    EXPECT_FLOAT_EQ(px[0] * 64.0f, 3 + 16 + 2 + 7 + 1 + 1 + 5);
    EXPECT_FLOAT_EQ(px[7 * 16 + 7], px[0]);  // split evenly over the packet's pixels
    EXPECT_FLOAT_EQ(px[8], 0.0f);            // the second chip packet: nothing
    EXPECT_FLOAT_EQ(px[8 * 16 + 8] * 64.0f, 1.0f);
    // A new tile starts empty; one clipped by the image splits among its pixels inside it.
    fp.beginTile(16, 0, 20, 3);
    fp.add(primary, 0, 16, 0, {inner(5)});
    std::vector<float> edge(20 * 3, 0.0f);
    fp.endTile(edge.data(), 20);
    EXPECT_FLOAT_EQ(edge[16] * 12.0f, 1.0f);
    EXPECT_FLOAT_EQ(edge[0], 0.0f);
}

// Chip packets narrower than the golden packet take the visits of their own lanes only.
TEST(PacketFootprint, NarrowPacketsTakeTheirOwnLanes) {
    PacketFootprint fp(2, 1);
    fp.beginTile(0, 0, 16, 16);
    // Lane l is pixel (l % 4, l / 4): lanes 0, 1, 4, 5 are the first 2 x 2 packet, 2, 3, 6, 7
    // the second.
    fp.add(PacketFootprint::kPrimaryPath, 0, 0, 0,
           {inner(0, 0x03), inner(1, 0x04), leaf(2, 3, 0x44), {kAloneWork, 0x80, 4, false}});
    std::vector<float> px(16 * 16, 0.0f);
    fp.endTile(px.data(), 16);
    EXPECT_FLOAT_EQ(px[0] * 4.0f, 1.0f);                      // node 0
    EXPECT_FLOAT_EQ(px[2] * 4.0f, 1.0f + (1.0f + 3 * 2) + 4);  // node 1, leaf 2, lane 7 alone
}

TEST(PacketFootprint, RefusesSidesLanesAndTilesItCannotHold) {
    EXPECT_THROW(PacketFootprint(3, 1), std::invalid_argument);
    EXPECT_THROW(PacketFootprint(16, 1), std::invalid_argument);
    EXPECT_THROW(PacketFootprint(8, 0), std::invalid_argument);
    PacketFootprint fp(8, 4);
    EXPECT_THROW(fp.beginTile(4, 0, 20, 16), std::invalid_argument);
}

struct Frame {
    Scene scene;
    KdTree tree;
    Camera cam;
};

Frame frame(const std::string& name, int w, int h) {
    LoadOptions lo;
    lo.tessellation = 0;
    Frame f;
    f.scene = loadScene(name, lo);
    f.tree = buildKdTree(f.scene.triangles);
    f.cam = f.scene.camera.value_or(frameBounds(f.scene.bounds(), w, h));
    f.cam.width = w;
    f.cam.height = h;
    return f;
}

// Packets of one ray, one test a beat: each pixel's work is its own ray tree's, secondary rays
// included (closest-hit rays only: with the head light there are no shadow rays, whose any-hit
// golden packets test on until every lane has hit).
TEST(PacketFootprint, PacketsOfOneRayCostEachRaysOwnWork) {
    const Frame f = frame("cornell", 48, 40);
    Effects effects = analyzeEffects(f.scene, 5);
    ASSERT_TRUE(effects.reflection && effects.refraction);
    effects.head_light = true;
    effects.shadows = false;
    GoldenOptions o;
    o.work = true;
    o.chip_packet_side = 1;
    o.chip_test_lanes = 1;
    const GoldenImage img = renderGolden(f.scene, f.tree, f.cam, effects, o);
    EXPECT_GT(img.rays.reflection + img.rays.refraction, 0u);
    ASSERT_EQ(img.chip_packet_work.size(), img.work.size());
    uint64_t total = 0;
    for (size_t i = 0; i < img.work.size(); ++i) {
        EXPECT_EQ(double(img.chip_packet_work[i]), double(img.work[i])) << "pixel " << i;
        total += img.work[i];
    }
    EXPECT_GT(total, 0u);
    // Without the footprint, the same image (its secondary rays traced one by one).
    GoldenOptions plain = o;
    plain.chip_packet_side = 0;
    const GoldenImage same = renderGolden(f.scene, f.tree, f.cam, effects, plain);
    EXPECT_TRUE(same.chip_packet_work.empty());
    EXPECT_EQ(same.work, img.work);
    ASSERT_EQ(same.rgb.size(), img.rgb.size());
    for (size_t i = 0; i < img.rgb.size(); ++i) EXPECT_EQ(same.rgb[i], img.rgb[i]) << i;
}

// Packets of 8 x 8 on a scene with shadows, reflection and refraction: with every test in one
// beat each chip packet costs at most its golden packets together (they share their walks),
// and clearly less over the frame; more test lanes a beat cost no more; the same on any
// thread count.
TEST(PacketFootprint, WidePacketsShareTheGoldenPacketsWalks) {
    const Frame f = frame("cornell", 64, 48);
    const Effects effects = analyzeEffects(f.scene, 5);
    ASSERT_TRUE(effects.shadows && effects.reflection);
    GoldenOptions o;
    o.work = true;
    o.chip_packet_side = 8;
    o.chip_test_lanes = 64;
    o.threads = 1;
    const GoldenImage img = renderGolden(f.scene, f.tree, f.cam, effects, o);
    o.chip_test_lanes = 4;
    const GoldenImage beats = renderGolden(f.scene, f.tree, f.cam, effects, o);
    double chip_total = 0.0, golden_total = 0.0;
    for (int by = 0; by < 48; by += 8)
        for (int bx = 0; bx < 64; bx += 8) {
            double chip = 0.0, golden = 0.0, chip4 = 0.0;
            for (int y = by; y < by + 8; ++y)
                for (int x = bx; x < bx + 8; ++x) {
                    const size_t i = size_t(y) * 64 + size_t(x);
                    chip += img.chip_packet_work[i];
                    chip4 += beats.chip_packet_work[i];
                    golden += img.packet_work[i];
                }
            EXPECT_LE(chip, golden * (1 + 1e-5)) << "packet at " << bx << ", " << by;
            EXPECT_GE(chip4, chip * (1 - 1e-5)) << "packet at " << bx << ", " << by;
            chip_total += chip;
            golden_total += golden;
        }
    EXPECT_LT(chip_total, 0.9 * golden_total);
    o.threads = 2;
    o.tile_size = 8;
    const GoldenImage two = renderGolden(f.scene, f.tree, f.cam, effects, o);
    EXPECT_EQ(two.chip_packet_work, beats.chip_packet_work);
    o.chip_packet_side = 16;
    EXPECT_THROW(renderGolden(f.scene, f.tree, f.cam, effects, o), std::invalid_argument);
}

}  // namespace
}  // namespace rtsim
