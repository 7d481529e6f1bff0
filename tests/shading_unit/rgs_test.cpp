// Tests of the ray generation and shading unit (shading_unit/shading_unit.h): frames rendered
// by the real unit against a reference traversal (GoldenTracer per lane, random delays, out of
// order, random back-pressure) and random-latency test memories, compared bit for bit with
// renderGolden and by ray counts; the configuration checks; and the cycle of one pixel.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "support/rgs_testbench.h"
#include "rtl_model/params.h"
#include "rtl_model/stats.h"
#include "scene/loader.h"
#include "support/test_support.h"

namespace rtsim::rgs {
namespace {

struct Case {
    Scene scene;
    TriangleRecordKind records = TriangleRecordKind::Vertices;
    TriangleTestKind test = TriangleTestKind::Watertight;
    int width = 19, height = 13;  ///< not multiples of the tile sides 2, 4, 8
    int max_depth = 3;
    ShadingUnitConfig cfg;
    uint32_t pipeline = 0, pipelines = 1;
    bench::RgsStress stress;
    size_t channel_depth = 2;  ///< depth of every channel around the unit
};

Scene cornell() {
    LoadOptions opt;
    opt.tessellation = 0;
    return loadScene("cornell", opt);
}

Camera cameraOf(const Scene& s, int w, int h) {
    Camera c = s.camera ? *s.camera : frameBounds(s.bounds(), w, h);
    c.width = w;
    c.height = h;
    return c;
}

/// Renders the case with the unit and with renderGolden and checks: the unit finished, every
/// pixel of its tiles written exactly once (and no other), within write granules, bit for bit
/// the golden radiance with alpha 1; ray counts by kind equal to the golden model's (whole
/// frame) or primary rays = pixels (one pipeline of several); the activity breakdown adds up.
bench::RgsOutcome renderAndCheck(Case& k) {
    KdTree tree = buildKdTree(k.scene.triangles);
    MemoryImage image = buildMemoryImage(k.scene, tree, k.records, k.width, k.height);
    const Camera cam = cameraOf(k.scene, k.width, k.height);
    const Effects fx = analyzeEffects(k.scene, k.max_depth);
    GoldenOptions gopt;
    gopt.threads = 1;
    gopt.max_depth = k.max_depth;
    gopt.test = k.test;
    const GoldenImage golden = renderGolden(k.scene, tree, cam, fx, gopt);
    ShadingFrame frame =
        bench::makeFrame(k.scene, image, cam, fx, std::max(1, std::min(k.max_depth, fx.max_depth)));
    frame.pipeline = k.pipeline;
    frame.pipelines = k.pipelines;
    GoldenTracer tracer(k.scene, tree, k.test);
    bench::RgsOutcome o = bench::runRgs(k.cfg, frame, tracer, image, k.stress, k.channel_depth);
    EXPECT_TRUE(o.done) << "deadlock or lost work: " << o.describe;
    EXPECT_EQ(o.tiles_done, o.tiles_total);

    // Which pixels belong to this unit: tile walk order as the contract says.
    const int side = k.cfg.packet_rays == 1    ? 1
                     : k.cfg.packet_rays == 4  ? 2
                     : k.cfg.packet_rays == 16 ? 4
                                               : 8;
    const int tx = (k.width + side - 1) / side, ty = (k.height + side - 1) / side;
    std::vector<int> walk;
    if (k.cfg.tile_order == TileOrder::Scanline) {
        for (int t = 0; t < tx * ty; ++t) walk.push_back(t);
    } else {
        int n = 1;
        while (n < std::max(tx, ty)) n *= 2;
        for (int code = 0; code < n * n; ++code) {
            int x = 0, y = 0;
            for (int b = 0; b < 8; ++b) {
                x |= ((code >> (2 * b)) & 1) << b;
                y |= ((code >> (2 * b + 1)) & 1) << b;
            }
            if (x < tx && y < ty) walk.push_back(y * tx + x);
        }
    }
    EXPECT_EQ(int(walk.size()), tx * ty);
    std::vector<char> owned(size_t(k.width) * size_t(k.height), 0);
    uint64_t owned_tiles = 0;
    for (size_t i = 0; i < walk.size(); ++i) {
        if (i % k.pipelines != k.pipeline) continue;
        ++owned_tiles;
        const int x0 = (walk[i] % tx) * side, y0 = (walk[i] / tx) * side;
        for (int y = y0; y < std::min(k.height, y0 + side); ++y)
            for (int x = x0; x < std::min(k.width, x0 + side); ++x)
                owned[size_t(y) * size_t(k.width) + size_t(x)] = 1;
    }
    EXPECT_EQ(o.tiles_total, owned_tiles);

    // Every owned pixel written once, nothing else.
    const MemorySection& fb = image.section("framebuffer");
    std::vector<int> writes(owned.size(), 0);
    for (const auto& t : o.fb_taken) {
        EXPECT_TRUE(t.req.write);
        EXPECT_EQ(t.req.addr / k.cfg.framebuffer_write_bytes,
                  (t.req.addr + t.req.size - 1) / k.cfg.framebuffer_write_bytes)
            << "write crosses a granule";
        EXPECT_EQ((t.req.addr - fb.base) % 16, 0u);
        EXPECT_EQ(t.req.size % 16, 0u);
        for (uint64_t a = t.req.addr; a < t.req.addr + t.req.size; a += 16) {
            const uint64_t px = (a - fb.base) / 16;
            if (px >= writes.size()) {
                ADD_FAILURE() << "write outside the framebuffer at " << t.req.addr;
                break;
            }
            ++writes[px];
        }
    }
    uint64_t owned_pixels = 0, mismatches = 0;
    for (int y = 0; y < k.height; ++y)
        for (int x = 0; x < k.width; ++x) {
            const size_t i = size_t(y) * size_t(k.width) + size_t(x);
            const glm::vec4 got = bench::framebufferPixel(image, x, y);
            if (!owned[i]) {
                EXPECT_EQ(writes[i], 0) << "pixel " << x << "," << y << " is not this unit's";
                EXPECT_EQ(got, glm::vec4(0.0f));
                continue;
            }
            ++owned_pixels;
            EXPECT_EQ(writes[i], 1) << "pixel " << x << "," << y;
            const glm::vec3 rgb(got);
            if (std::memcmp(&rgb, &golden.rgb[i], sizeof(glm::vec3)) != 0 && ++mismatches <= 5)
                ADD_FAILURE() << "pixel " << x << "," << y << ": chip (" << rgb.x << ", " << rgb.y
                              << ", " << rgb.z << ") golden (" << golden.rgb[i].x << ", "
                              << golden.rgb[i].y << ", " << golden.rgb[i].z << ")";
            EXPECT_EQ(got.w, 1.0f);
        }
    EXPECT_EQ(mismatches, 0u);
    EXPECT_EQ(o.stats.pixels, owned_pixels);
    EXPECT_EQ(o.stats.framebuffer_bytes, 16 * owned_pixels);

    // Ray counts by kind.
    using rtl::RayKind;
    EXPECT_EQ(o.stats.rays[size_t(RayKind::Primary)], owned_pixels);
    if (k.pipelines == 1) {
        EXPECT_EQ(o.stats.rays[size_t(RayKind::Primary)], golden.rays.primary);
        EXPECT_EQ(o.stats.rays[size_t(RayKind::Shadow)], golden.rays.shadow);
        EXPECT_EQ(o.stats.rays[size_t(RayKind::Reflection)], golden.rays.reflection);
        EXPECT_EQ(o.stats.rays[size_t(RayKind::Refraction)], golden.rays.refraction);
    }
    // Packets: never empty, at most P lanes, shadow rays from tmin 0; counters agree.
    std::array<uint64_t, rtl::kRayKinds> packets{}, rays{};
    for (const rtl::RayPacket& p : o.packets) {
        EXPECT_NE(p.lane_mask, 0u);
        if (k.cfg.packet_rays < 64) {
            EXPECT_EQ(p.lane_mask >> k.cfg.packet_rays, 0u) << "lane outside the packet";
        }
        ++packets[size_t(p.kind)];
        rays[size_t(p.kind)] += uint64_t(__builtin_popcountll(p.lane_mask));
        if (p.kind == RayKind::Shadow)
            for (int l = 0; l < 64; ++l) {
                if ((p.lane_mask >> l) & 1u) {
                    EXPECT_EQ(p.rays[size_t(l)].tmin, 0.0f);
                }
            }
    }
    EXPECT_EQ(packets, o.stats.packets);
    EXPECT_EQ(rays, o.stats.rays);
    EXPECT_EQ(o.stats.results, o.packets.size());
    EXPECT_EQ(o.stats.busy_cycles + o.stats.stall_memory_cycles + o.stats.stall_output_cycles +
                  o.stats.idle_cycles,
              o.stats.cycles);
    EXPECT_LE(o.stats.max_trees_in_flight, k.cfg.packets_in_flight);
    uint64_t shade_bytes = 0;
    for (const auto& t : o.shade_taken) {
        EXPECT_FALSE(t.req.write);
        EXPECT_EQ(t.req.addr / k.cfg.shading_line_bytes,
                  (t.req.addr + t.req.size - 1) / k.cfg.shading_line_bytes);
        shade_bytes += t.req.size;
    }
    EXPECT_EQ(o.stats.shading_bytes_requested, shade_bytes);
    EXPECT_EQ(o.stats.shading_requests, o.shade_taken.size());
    EXPECT_EQ(o.stats.texture_requests, o.tex_taken.size());
    std::printf(
        "[rgs] %dx%d P=%u %s pipe %u/%u: %llu cycles, rays p/s/rl/rr %llu/%llu/%llu/%llu, "
        "packets %llu, lanes shaded %llu, shading reads %llu (%llu B), texture reads "
        "%llu, busy %llu stall_mem %llu stall_out %llu idle %llu\n",
        k.width, k.height, k.cfg.packet_rays,
        k.cfg.tile_order == TileOrder::Morton ? "morton" : "scanline", k.pipeline, k.pipelines,
        (unsigned long long)o.cycles, (unsigned long long)o.stats.rays[0],
        (unsigned long long)o.stats.rays[1], (unsigned long long)o.stats.rays[2],
        (unsigned long long)o.stats.rays[3], (unsigned long long)o.packets.size(),
        (unsigned long long)o.stats.lanes_shaded, (unsigned long long)o.stats.shading_requests,
        (unsigned long long)o.stats.shading_bytes_requested,
        (unsigned long long)o.stats.texture_requests, (unsigned long long)o.stats.busy_cycles,
        (unsigned long long)o.stats.stall_memory_cycles,
        (unsigned long long)o.stats.stall_output_cycles, (unsigned long long)o.stats.idle_cycles);
    return o;
}

Case cornellCase(uint32_t rays, TileOrder order, uint32_t seed) {
    Case k;
    k.scene = cornell();
    k.cfg.packet_rays = rays;
    k.cfg.tile_order = order;
    k.cfg.packets_in_flight = 4;
    k.cfg.requests_in_flight = 8;
    k.stress.seed = seed;
    return k;
}

// ---- configuration --------------------------------------------------------------------------

TEST(RgsConfig, RefusesBadValuesNamingTheKey) {
    ShadingUnitConfig c;
    EXPECT_NO_THROW(c.validate("shading"));
    // The keys: refused by the registry as they are set.
    rtl::ParamRegistry reg;
    ShadingUnitConfig::declareParams(reg, "shading", c);
    auto refused = [&reg](const std::string& set) {
        try {
            reg.set(set);
        } catch (const rtl::ConfigError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(refused("packet.rays=8").find("packet.rays"), std::string::npos);
    EXPECT_NE(refused("packet.rays=8").find("1, 4, 16 or 64"), std::string::npos);
    EXPECT_NE(refused("shading.shade_latency=0").find("shading.shade_latency"), std::string::npos);
    EXPECT_NE(refused("shading.requests_in_flight=257").find("shading.requests_in_flight"),
              std::string::npos);
    EXPECT_EQ(c.packet_rays, ShadingUnitConfig{}.packet_rays) << "a refused value is not applied";
    // A field the builder copies: refused by validate().
    c = ShadingUnitConfig{};
    c.framebuffer_write_bytes = 48;
    try {
        c.validate("shading");
        ADD_FAILURE() << "framebuffer_write_bytes = 48 accepted";
    } catch (const rtl::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("shading.framebuffer_write_bytes"), std::string::npos)
            << e.what();
    }
}

TEST(RgsConfig, DeclaresParams) {
    rtl::ParamRegistry reg;
    ShadingUnitConfig c;
    c.rays_per_cycle = 9;
    ShadingUnitConfig::declareParams(reg, "shading", c);
    EXPECT_EQ(c.rays_per_cycle, ShadingUnitConfig{}.rays_per_cycle) << "defaults set";
    for (const char* key : {"packet.rays", "packet.tile_order", "shading.rays_per_cycle",
                            "shading.shade_lanes_per_cycle", "shading.shade_latency",
                            "shading.packets_in_flight", "shading.requests_in_flight"})
        EXPECT_TRUE(reg.has(key)) << key;
    reg.set("packet.tile_order=morton");
    reg.set("packet.rays=16");
    reg.set("shading.shade_latency=3");
    EXPECT_EQ(c.tile_order, TileOrder::Morton);
    EXPECT_EQ(c.packet_rays, 16u);
    EXPECT_EQ(c.shade_latency, 3u);
    EXPECT_THROW(reg.set("packet.tile_order=hilbert"), rtl::ConfigError);
    EXPECT_THROW(reg.set("shading.shade_latency=0"), rtl::ConfigError);
}

// ---- frames against the golden model ---------------------------------------------------------

TEST(Rgs, CornellP1Scanline) {
    Case k = cornellCase(1, TileOrder::Scanline, 11);
    k.width = 10;
    k.height = 7;
    renderAndCheck(k);
}

TEST(Rgs, CornellP4Morton) {
    Case k = cornellCase(4, TileOrder::Morton, 12);
    bench::RgsOutcome o = renderAndCheck(k);
    EXPECT_GT(o.stats.rays[size_t(rtl::RayKind::Shadow)], 0u);
    EXPECT_GT(o.stats.rays[size_t(rtl::RayKind::Reflection)], 0u);
    EXPECT_GT(o.stats.rays[size_t(rtl::RayKind::Refraction)], 0u);
}

TEST(Rgs, CornellP16Scanline) {
    Case k = cornellCase(16, TileOrder::Scanline, 13);
    k.cfg.shade_lanes_per_cycle = 2;
    renderAndCheck(k);
}

TEST(Rgs, CornellP64Morton) {
    Case k = cornellCase(64, TileOrder::Morton, 14);
    k.width = 21;
    k.height = 14;
    k.max_depth = 5;
    k.cfg.packets_in_flight = 2;
    k.cfg.rays_per_cycle = 8;
    renderAndCheck(k);
}

TEST(Rgs, CornellP64ScanlineFastMemory) {
    Case k = cornellCase(64, TileOrder::Scanline, 15);
    k.stress.mem_latency_min = k.stress.mem_latency_max = 1;
    k.stress.mem_accept_permille = 1000;
    k.stress.tu_accept_permille = 1000;
    k.stress.tu_push_permille = 1000;
    k.stress.tu_delay_max = 1;
    k.cfg.shade_latency = 1;
    renderAndCheck(k);
}

TEST(Rgs, CornellHeavyBackPressureDepthOneChannels) {
    Case k = cornellCase(16, TileOrder::Morton, 21);
    k.width = 30;
    k.height = 22;
    k.max_depth = 5;
    k.cfg.requests_in_flight = 3;
    k.cfg.shade_lanes_per_cycle = 1;
    k.stress.mem_latency_min = 1;
    k.stress.mem_latency_max = 30;
    k.stress.mem_accept_permille = 300;
    k.stress.tu_accept_permille = 300;
    k.stress.tu_push_permille = 300;
    k.stress.tu_delay_max = 60;
    k.channel_depth = 1;
    renderAndCheck(k);
}

TEST(Rgs, SphereflakeThreeLightsInOrder) {
    Case k;
    LoadOptions opt;
    opt.tessellation = 0;
    k.scene = loadScene("sphereflake:1", opt);
    ASSERT_EQ(k.scene.lights.size(), 3u);
    k.width = 20;
    k.height = 15;
    k.max_depth = 4;
    k.cfg.packet_rays = 16;
    k.cfg.tile_order = TileOrder::Morton;
    k.stress.seed = 22;
    bench::RgsOutcome o = renderAndCheck(k);
    EXPECT_GT(o.stats.packets[size_t(rtl::RayKind::Shadow)],
              o.stats.packets[size_t(rtl::RayKind::Primary)])
        << "one shadow packet per light per shaded packet";
}

TEST(Rgs, TerrainDirectionalLight) {
    Case k;
    k.scene = loadScene("terrain:16", LoadOptions{});
    k.width = 16;
    k.height = 12;
    k.cfg.packet_rays = 4;
    k.stress.seed = 23;
    renderAndCheck(k);
}

TEST(Rgs, Cornell96x72Packet4Morton) {
    Case k = cornellCase(4, TileOrder::Morton, 24);
    k.width = 96;
    k.height = 72;
    k.max_depth = 5;
    k.cfg.packets_in_flight = 16;
    renderAndCheck(k);
}

TEST(Rgs, Cornell96x72Packet64) {
    Case k = cornellCase(64, TileOrder::Scanline, 25);
    k.width = 96;
    k.height = 72;
    k.max_depth = 5;
    k.cfg.packets_in_flight = 16;
    renderAndCheck(k);
}

TEST(RgsStats, RegistersEveryCounter) {
    Scene scene = cornell();
    KdTree tree = buildKdTree(scene.triangles);
    MemoryImage image = buildMemoryImage(scene, tree, TriangleRecordKind::Vertices, 4, 4);
    const Effects fx = analyzeEffects(scene, 2);
    ShadingFrame frame = bench::makeFrame(scene, image, cameraOf(scene, 4, 4), fx, 2);
    ShadingUnit rgs("rgs", ShadingUnitConfig{}, frame);
    rtl::StatsRegistry reg;
    rgs.registerStats(reg, "pipeline0.rgs");
    for (const char* name :
         {"packets.primary", "packets.shadow", "rays.reflection", "rays.refraction", "results",
          "lanes_shaded", "pixels", "framebuffer_bytes", "shading_requests",
          "shading_bytes_requested", "texture_requests", "texture_bytes_requested",
          "max_trees_in_flight", "busy_cycles", "stall_memory_cycles", "utilisation"})
        EXPECT_NO_THROW(reg.value(std::string("pipeline0.rgs.") + name)) << name;
    EXPECT_EQ(rgs.tilesTotal(), 1u) << "one 8x8 tile covers the 4x4 image";
    EXPECT_FALSE(rgs.done());
    EXPECT_NE(rgs.describe().find("tiles 0/1"), std::string::npos) << rgs.describe();
    frame.pipelines = 2;
    frame.pipeline = 2;
    EXPECT_THROW(ShadingUnit("bad", ShadingUnitConfig{}, frame), rtl::ConfigError);
}

TEST(Rgs, CornellOnePipelineOfThree) {
    Case k = cornellCase(4, TileOrder::Scanline, 16);
    k.pipeline = 1;
    k.pipelines = 3;
    renderAndCheck(k);
}

TEST(Rgs, CornellOnePipelineOfThreeMorton) {
    Case k = cornellCase(16, TileOrder::Morton, 17);
    k.width = 17;
    k.height = 9;
    k.pipeline = 1;
    k.pipelines = 3;
    renderAndCheck(k);
}

TEST(Rgs, HeadLightAndDefaultMaterial) {
    Case k = cornellCase(4, TileOrder::Scanline, 18);
    k.scene.lights.clear();
    // Every 5th triangle points past the material table: the default Material shades it.
    for (size_t i = 0; i < k.scene.triangles.size(); i += 5) k.scene.triangles[i].material = 999;
    const Effects fx = analyzeEffects(k.scene, k.max_depth);
    ASSERT_TRUE(fx.head_light);
    ASSERT_FALSE(fx.shadows);
    bench::RgsOutcome o = renderAndCheck(k);
    EXPECT_EQ(o.stats.rays[size_t(rtl::RayKind::Shadow)], 0u);
}

TEST(Rgs, TexturedGltf) {
    Case k;
    k.scene = loadScene(::rtsim::test::sharedScene("gltf/BoxTextured.gltf"));
    const Effects fx = analyzeEffects(k.scene, k.max_depth);
    ASSERT_TRUE(fx.textures) << "the scene should have a diffuse texture";
    k.width = 12;
    k.height = 10;
    k.cfg.packet_rays = 16;
    k.cfg.texture_line_bytes = 32;
    k.stress.seed = 19;
    bench::RgsOutcome o = renderAndCheck(k);
    EXPECT_GT(o.stats.texture_requests, 0u);
}

TEST(Rgs, UnitTriangleRecordsReadVertexSection) {
    Case k = cornellCase(4, TileOrder::Scanline, 20);
    k.records = TriangleRecordKind::UnitTriangle;
    k.test = TriangleTestKind::UnitTriangle;
    k.width = 9;
    k.height = 6;
    renderAndCheck(k);
}

// ---- cycle boundaries ------------------------------------------------------------------------

// One 1-ray packet (P = 1, 1x1 image), no secondary rays, fixed-latency memories that accept
// every cycle, a traversal that answers in the cycle it takes a packet. The contract:
//  - the primary packet is pushed in cycle 0 (generation takes ceil(1 / rays_per_cycle) = 1
//    cycle), so the traversal sees it in cycle 1 and its result is visible in cycle r = 2;
//  - the hit lane's reads go out one per cycle from cycle r: vertex record pieces, then the
//    shading record; the material read is pushed in the cycle the shading record arrives;
//  - the lane's data is complete in the cycle the material arrives (cycle a), it enters the
//    shading pipeline then and leaves it at a + shade_latency, when the pixel write is pushed
//    (the framebuffer memory takes it one cycle later).
TEST(Rgs, CycleOfOnePixel) {
    Scene scene = cornell();
    KdTree tree = buildKdTree(scene.triangles);
    MemoryImage image = buildMemoryImage(scene, tree, TriangleRecordKind::Vertices, 1, 1);
    const Camera cam = cameraOf(scene, 1, 1);
    Effects fx = analyzeEffects(scene, 1);
    fx.shadows = fx.reflection = fx.refraction = false;
    ShadingFrame frame = bench::makeFrame(scene, image, cam, fx, 1);
    GoldenTracer tracer(scene, tree, TriangleTestKind::Watertight);
    const Hit hit = tracer.intersect(primaryRay(makeCameraBasis(cam), 0, 0));
    ASSERT_TRUE(hit.valid());
    ShadingUnitConfig cfg;
    cfg.packet_rays = 1;
    cfg.shade_latency = 5;
    bench::RgsStress s;
    const uint32_t L = 3;
    s.mem_latency_min = s.mem_latency_max = L;
    s.mem_accept_permille = 1000;
    s.tu_accept_permille = 1000;
    s.tu_push_permille = 1000;
    s.tu_delay_max = 1;
    s.max_cycles = 1000;
    bench::RgsOutcome o = bench::runRgs(cfg, frame, tracer, image, s);
    ASSERT_TRUE(o.done) << o.describe;
    ASSERT_EQ(o.packet_seen.size(), 1u);
    EXPECT_EQ(o.packet_seen[0], 1u) << "primary packet pushed in cycle 0, visible in cycle 1";
    const uint64_t r = 2;  // result pushed in cycle 1, visible in cycle 2
    rtl::LineAccess pieces[4];
    const int n_vert = rtl::splitIntoLineAccesses(frame.vertices_base + 48ull * hit.prim, 48,
                                                  cfg.shading_line_bytes, pieces, 4);
    // A request pushed in cycle q is taken by the memory in q + 1 and answered (visible) in
    // q + 1 + L.
    ASSERT_EQ(o.shade_taken.size(), size_t(n_vert) + 2);
    for (int i = 0; i < n_vert; ++i) EXPECT_EQ(o.shade_taken[size_t(i)].cycle, r + 1 + i);
    const uint64_t shading_push = r + uint64_t(n_vert);
    EXPECT_EQ(o.shade_taken[size_t(n_vert)].cycle, shading_push + 1);
    EXPECT_EQ(o.shade_taken[size_t(n_vert)].req.addr, frame.shading_base + 64ull * hit.prim);
    const uint64_t material_push = shading_push + 1 + L;
    EXPECT_EQ(o.shade_taken[size_t(n_vert) + 1].cycle, material_push + 1);
    const uint64_t a = material_push + 1 + L;  // material visible: the lane's data complete
    const uint64_t write_push = a + cfg.shade_latency;
    ASSERT_EQ(o.fb_taken.size(), 1u);
    EXPECT_EQ(o.fb_taken[0].cycle, write_push + 1)
        << "pixel write pushed at a + shade_latency = " << write_push;
    EXPECT_EQ(o.stats.pixels, 1u);
    EXPECT_EQ(o.stats.lanes_shaded, 1u);
    std::printf(
        "[rgs] one pixel: result visible %llu, material arrives %llu, write pushed %llu "
        "(L = %u, shade_latency = %u)\n",
        (unsigned long long)r, (unsigned long long)a, (unsigned long long)write_push, L,
        cfg.shade_latency);
}

// Generation rate and the tree limit: 8x8 packets (P = 64) generated 16 rays a cycle take 4
// cycles; with packets_in_flight = 2 the third tile starts in the cycle the first tree to
// finish has its last write acknowledged, and is pushed 3 cycles later.
TEST(Rgs, CycleOfGenerationAndTreeLimit) {
    Scene scene = cornell();
    KdTree tree = buildKdTree(scene.triangles);
    MemoryImage image = buildMemoryImage(scene, tree, TriangleRecordKind::Vertices, 24, 8);
    const Camera cam = cameraOf(scene, 24, 8);
    Effects fx = analyzeEffects(scene, 1);
    fx.shadows = fx.reflection = fx.refraction = false;
    ShadingFrame frame = bench::makeFrame(scene, image, cam, fx, 1);
    GoldenTracer tracer(scene, tree, TriangleTestKind::Watertight);
    ShadingUnitConfig cfg;
    cfg.packet_rays = 64;
    cfg.rays_per_cycle = 16;
    cfg.packets_in_flight = 2;
    bench::RgsStress s;
    const uint32_t L = 2;
    s.mem_latency_min = s.mem_latency_max = L;
    s.mem_accept_permille = 1000;
    s.tu_accept_permille = 1000;
    s.tu_push_permille = 1000;
    s.tu_delay_max = 1;
    s.max_cycles = 20000;
    bench::RgsOutcome o = bench::runRgs(cfg, frame, tracer, image, s);
    ASSERT_TRUE(o.done) << o.describe;
    ASSERT_EQ(o.packet_seen.size(), 3u);
    EXPECT_EQ(o.packet_seen[0], 4u) << "generated in cycles 0..3, pushed in 3";
    EXPECT_EQ(o.packet_seen[1], 8u) << "generated in cycles 4..7, pushed in 7";
    // Acknowledgement of a write taken in cycle t is visible in t + L.
    const uint64_t fb_base = image.section("framebuffer").base;
    uint64_t last_ack[2] = {0, 0};
    for (const auto& t : o.fb_taken) {
        const uint64_t x = ((t.req.addr - fb_base) / 16) % 24;
        if (x < 16) last_ack[x / 8] = std::max(last_ack[x / 8], t.cycle + L);
    }
    const uint64_t freed = std::min(last_ack[0], last_ack[1]);
    EXPECT_EQ(o.packet_seen[2], freed + 4) << "third tile starts when a tree slot frees";
    EXPECT_EQ(o.stats.max_trees_in_flight, 2u);
    EXPECT_GT(o.stats.slots_full_cycles, 0u);
}

}  // namespace
}  // namespace rtsim::rgs
