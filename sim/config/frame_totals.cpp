#include "sim/config/frame_totals.h"

#include "rtl_model/stats.h"

namespace rtsim {

void registerFrameTotals(rtl::StatsRegistry& reg, const FrameTotals& m, double mhz, double lanes,
                         const std::string& cycles_description,
                         const std::string& dram_description) {
    reg.addCounter("chip.cycles", &m.frame_cycles, "cycles", cycles_description);
    reg.addCounter("chip.pixels", &m.pixels, "pixels", "pixels written to the framebuffer");
    reg.addFormula(
        "chip.frame_seconds", [&m, mhz] { return double(m.frame_cycles) / (mhz * 1e6); }, "s",
        "cycles / chip clock");
    reg.addFormula(
        "chip.fps", [&m, mhz] { return m.frame_cycles ? mhz * 1e6 / double(m.frame_cycles) : 0.0; },
        "frames/s", "chip clock / cycles per frame");
    reg.addCounter("dram.bytes_read", &m.dram_bytes_read, "bytes",
                   "bytes read from DRAM in the frame (" + dram_description + ")");
    reg.addCounter("dram.bytes_written", &m.dram_bytes_written, "bytes",
                   "bytes written to DRAM in the frame (" + dram_description + ")");
    auto gbps = [&m, mhz](const uint64_t* bytes) {
        return [&m, mhz, bytes] {
            return m.frame_cycles ? double(*bytes) * mhz * 1e6 / double(m.frame_cycles) / 1e9 : 0.0;
        };
    };
    reg.addFormula("dram.read_gbps", gbps(&m.dram_bytes_read), "GB/s",
                   "bytes read per frame x frames per second");
    reg.addFormula("dram.write_gbps", gbps(&m.dram_bytes_written), "GB/s",
                   "bytes written per frame x frames per second");
    for (int k = 0; k < rtl::kRayKinds; ++k) {
        const std::string kind = rtl::rayKindName(rtl::RayKind(k));
        reg.addCounter("rays." + kind, &m.rays_by_kind[size_t(k)], "rays", kind + " rays traced");
        reg.addCounter("packets." + kind, &m.packets_by_kind[size_t(k)], "packets",
                       kind + " packets traced");
    }
    reg.addFormula(
        "traversal.packet_occupancy",
        [&m, lanes] {
            return m.traversal_steps ? double(m.lane_steps) / (double(m.traversal_steps) * lanes)
                                     : 0.0;
        },
        "ratio", "active lanes per packet traversal step / lanes, all pipelines");
    auto per_ray = [&m](const uint64_t* count) {
        return [&m, count] {
            uint64_t rays = 0;
            for (uint64_t r : m.rays_by_kind) rays += r;
            return rays ? double(*count) / double(rays) : 0.0;
        };
    };
    reg.addFormula("traversal.steps_per_ray", per_ray(&m.lane_steps), "steps/ray",
                   "lane traversal steps per ray traced");
    reg.addFormula("intersection.tests_per_ray", per_ray(&m.lane_tests), "tests/ray",
                   "ray-triangle tests per ray traced");
}

}  // namespace rtsim
