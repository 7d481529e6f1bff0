// The chip-wide totals of a frame that every fidelity mode reports under the same statistic
// names (chip.*, dram.*, rays.*, packets.*, traversal.*, intersection.*): the cycle model
// sums them from its units, the analytic mode from its packet model and cache models.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "rtl_model/payloads.h"

namespace rtsim::rtl {
class StatsRegistry;
}

namespace rtsim {

struct FrameTotals {
    uint64_t frame_cycles = 0;        ///< chip cycles of the frame (cycles)
    uint64_t pixels = 0;              ///< pixels written to the framebuffer (pixels)
    uint64_t dram_bytes_read = 0;     ///< bytes read from DRAM in the frame (bytes)
    uint64_t dram_bytes_written = 0;  ///< bytes written to DRAM in the frame (bytes)
    std::array<uint64_t, rtl::kRayKinds> rays_by_kind{};     ///< rays traced, by kind
    std::array<uint64_t, rtl::kRayKinds> packets_by_kind{};  ///< packets traced, by kind
    uint64_t traversal_steps = 0;  ///< packet steps at inner nodes, all pipelines (steps)
    uint64_t lane_steps = 0;       ///< active lanes summed over those steps (steps)
    uint64_t lane_tests = 0;       ///< ray-triangle tests, all pipelines (tests)
};

/// Register `t` (which must outlive the registry's use) and the figures derived from it:
/// chip.cycles (described by `cycles_description`), chip.pixels, chip.frame_seconds,
/// chip.fps, dram.bytes_read / bytes_written (described by `dram_description`),
/// dram.read_gbps / write_gbps, rays.<kind>, packets.<kind>, traversal.packet_occupancy
/// (over `lanes` lanes per packet), traversal.steps_per_ray and intersection.tests_per_ray;
/// clock_mhz is the chip clock.
void registerFrameTotals(rtl::StatsRegistry& reg, const FrameTotals& t, double clock_mhz,
                         double lanes, const std::string& cycles_description,
                         const std::string& dram_description);

}  // namespace rtsim
