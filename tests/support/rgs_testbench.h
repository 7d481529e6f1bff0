// Test bench of the ray generation and shading unit (shading_unit/shading_unit.h): the real
// ShadingUnit, a reference traversal (GoldenTracer answers every lane of a packet after a
// random delay, out of order, with random back-pressure) and three TestMemory instances over
// the memory image bytes (shading reads, texture reads, framebuffer writes). After the run the
// framebuffer is decoded from the bytes for comparison with renderGolden.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include <systemc>

#include "golden/tracer.h"
#include "support/mem_cache_testbench.h"
#include "rtl_model/channel.h"
#include "rtl_model/payloads.h"
#include "support/rtl_test_util.h"
#include "scene/effects.h"
#include "scene/kdtree.h"
#include "scene/memory_image.h"
#include "scene/scene.h"
#include "sim/config/chip_frame.h"
#include "shading_unit/shading_unit.h"

namespace rtsim::rgs::bench {

/// How the bench stresses the unit.
struct RgsStress {
    uint32_t mem_latency_min = 2, mem_latency_max = 12, mem_accept_permille = 700;
    uint32_t tu_accept_permille = 600;  ///< chance the traversal takes a visible packet
    uint32_t tu_delay_max = 20;         ///< result delay 1 .. tu_delay_max cycles
    uint32_t tu_push_permille = 700;    ///< chance a ready result is pushed in a cycle
    uint64_t max_cycles = 2000000;
    uint32_t seed = 1;
};

/// The frame registers for `scene` laid out in `image`, as the chip builder loads them
/// (sim/config/chip_frame.h; the ray tree bound is clamped as the golden model clamps it).
inline ShadingFrame makeFrame(const Scene& scene, const MemoryImage& image, const Camera& camera,
                              const Effects& fx, int max_depth) {
    return makeShadingFrame(scene, camera, fx, max_depth, image);
}

/// What a run produced.
struct RgsOutcome {
    bool done = false;
    uint64_t cycles = 0;
    ShadingUnitStats stats;
    std::vector<mem::testbench::TestMemory::Taken> shade_taken, tex_taken, fb_taken;
    std::vector<uint64_t> packet_seen;  ///< cycle the traversal popped each packet
    std::vector<rtl::RayPacket> packets;
    uint64_t tiles_total = 0, tiles_done = 0;
    std::string describe;
};

/// Builds one design and runs it until the unit is done (or max_cycles). `image` receives the
/// framebuffer writes. `on_packet`, if set, answers packets instead of the tracer.
inline RgsOutcome runRgs(const ShadingUnitConfig& cfg, const ShadingFrame& frame,
                         const GoldenTracer& tracer, MemoryImage& image, const RgsStress& s,
                         size_t channel_depth = 2) {
    RgsOutcome out;
    sc_core::sc_clock clock("clk", 1, sc_core::SC_NS);
    rtl::Channel<rtl::RayPacket> packets("packets", channel_depth);
    rtl::Channel<rtl::PacketResult> results("results", channel_depth);
    rtl::Channel<rtl::MemRequest> shade_req("shade_req", channel_depth);
    rtl::Channel<rtl::MemResponse> shade_resp("shade_resp", channel_depth);
    rtl::Channel<rtl::MemRequest> tex_req("tex_req", channel_depth);
    rtl::Channel<rtl::MemResponse> tex_resp("tex_resp", channel_depth);
    rtl::Channel<rtl::MemRequest> fb_req("fb_req", channel_depth);
    rtl::Channel<rtl::MemResponse> fb_resp("fb_resp", channel_depth);
    ShadingUnit rgs("rgs", cfg, frame);
    rgs.clk(clock);
    rgs.bind(packets, results, shade_req, shade_resp, frame.textures ? &tex_req : nullptr,
             frame.textures ? &tex_resp : nullptr, fb_req, fb_resp);
    using mem::testbench::TestMemory;
    TestMemory shade_mem("shade_mem", image.bytes, s.mem_latency_min, s.mem_latency_max,
                         s.seed * 3 + 1, s.mem_accept_permille);
    TestMemory tex_mem("tex_mem", image.bytes, s.mem_latency_min, s.mem_latency_max, s.seed * 3 + 2,
                       s.mem_accept_permille);
    TestMemory fb_mem("fb_mem", image.bytes, s.mem_latency_min, s.mem_latency_max, s.seed * 3 + 3,
                      s.mem_accept_permille);
    shade_mem.clk(clock);
    tex_mem.clk(clock);
    fb_mem.clk(clock);
    shade_mem.req_in = &shade_req;
    shade_mem.resp_out = &shade_resp;
    tex_mem.req_in = &tex_req;
    tex_mem.resp_out = &tex_resp;
    fb_mem.req_in = &fb_req;
    fb_mem.resp_out = &fb_resp;

    struct Pending {
        uint64_t ready;
        rtl::PacketResult result;
    };
    std::vector<Pending> pending;
    std::mt19937 rng(s.seed * 7919u + 17u);
    auto chance = [&](uint32_t permille) { return permille >= 1000 || rng() % 1000 < permille; };
    ::rtsim::test::EdgeProcess tu("tu", [&](uint64_t c) {
        if (packets.canPop() && chance(s.tu_accept_permille)) {
            rtl::RayPacket p = packets.pop();
            out.packet_seen.push_back(c);
            out.packets.push_back(p);
            rtl::PacketResult r;
            r.id = p.id;
            r.kind = p.kind;
            r.lane_mask = p.lane_mask;
            for (int lane = 0; lane < rtl::kMaxPacketLanes; ++lane) {
                if (!((p.lane_mask >> lane) & 1u)) continue;
                if (p.anyHit()) {
                    if (tracer.occluded(p.rays[size_t(lane)])) r.hit_mask |= uint64_t(1) << lane;
                } else {
                    Hit h = tracer.intersect(p.rays[size_t(lane)]);
                    if (h.valid()) {
                        r.hit_mask |= uint64_t(1) << lane;
                        r.hits[size_t(lane)] = h;
                    }
                }
            }
            const uint64_t delay = s.tu_delay_max <= 1 ? 0 : rng() % s.tu_delay_max;
            pending.push_back({c + delay, r});
        }
        // Push one ready result, chosen at random among the ready ones (out of order).
        std::vector<size_t> ready;
        for (size_t i = 0; i < pending.size(); ++i)
            if (pending[i].ready <= c) ready.push_back(i);
        if (!ready.empty() && results.canPush() && chance(s.tu_push_permille)) {
            const size_t i = ready[rng() % ready.size()];
            results.push(pending[i].result);
            pending.erase(pending.begin() + long(i));
        }
    });
    tu.clk(clock);
    ::rtsim::test::EdgeProcess monitor("monitor", [&](uint64_t c) {
        out.cycles = c;
        if (rgs.done() && pending.empty()) sc_core::sc_stop();
    });
    monitor.clk(clock);
    ::rtsim::test::runCycles(s.max_cycles, 1.0);
    out.done = rgs.done();
    out.stats = rgs.stats();
    out.shade_taken = shade_mem.taken();
    out.tex_taken = tex_mem.taken();
    out.fb_taken = fb_mem.taken();
    out.tiles_total = rgs.tilesTotal();
    out.tiles_done = rgs.tilesDone();
    out.describe = rgs.describe();
    return out;
}

/// Pixel (x, y) of the framebuffer in the image bytes, RGBA32F.
inline glm::vec4 framebufferPixel(const MemoryImage& image, int x, int y) {
    const MemorySection& fb = image.section("framebuffer");
    glm::vec4 p;
    std::memcpy(
        &p,
        image.bytes.data() + fb.base + 16 * (uint64_t(y) * image.framebuffer_width + uint64_t(x)),
        16);
    return p;
}

}  // namespace rtsim::rgs::bench
