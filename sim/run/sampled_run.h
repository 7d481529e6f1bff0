// The glue of a sampled run (`rtsim run --sample`) shared by the modes that sample, cycle and
// tlm: the sample from the command line, the pixel-to-walk-position map, the golden model's
// work per tile (the design's auxiliary variable) and the rewrite of stats.json's
// headline figures by the frame's extrapolation (sim/fidelity/sampling/sampling.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "datapath/camera.h"
#include "sim/config/chip_config.h"
#include "sim/fidelity/sampling/sampling.h"

namespace rtsim {

/// The --sample options of `rtsim run`.
struct SampleArgs {
    std::string sample;          ///< --sample (empty: the whole frame)
    uint64_t seed = 1;           ///< --seed
    uint32_t chunk = 0;          ///< --sample-chunk (0: automatic)
    int32_t warmup = -1;         ///< --sample-warmup (-1: automatic)
    int32_t warming = -1;        ///< --sample-warming (-1: not given, none; kWarmTheGap: all)
    int32_t cooldown = -1;       ///< --sample-cooldown (-1: automatic)
    std::string calibrate = "auto";  ///< --sample-calibrate: auto, tlm or none
    std::string phase_one;       ///< --sample-phase-one FILE: the calibration's stored phase one
};

/// The model that calibrates a sampled run of mode `fidelity` (cycle or tlm): "tlm" or
/// "none" (auto: tlm for the cycle mode, none for the tlm mode, which would calibrate itself);
/// throws std::invalid_argument on another value, or tlm for the tlm mode.
std::string sampleCalibration(const SampleArgs& a, const std::string& fidelity);

/// The position in the frame's tile order of every pixel's tile (row-major), the one map from
/// pixels to the walk that a sampled run's plan, work and image comparison all use.
std::vector<uint32_t> pixelTilePositions(const ChipConfig& cfg, const Camera& cam);

/// Tiles of the frame whose pixels are mapped by `pixel_pos` (pixelTilePositions).
uint32_t frameTiles(const std::vector<uint32_t>& pixel_pos);

/// What to sample (none unless --sample), checked before anything is rendered; throws
/// std::invalid_argument on bad options (chunk or warm-up without --sample, a sample larger
/// than the frame's `tiles`).
std::optional<SampleSpec> sampleSpec(const SampleArgs& a, uint32_t tiles);

/// A per-pixel measure of the golden model (GoldenImage::work or packet_work) summed over each
/// tile, by position in the tile order.
template <class W>
std::vector<double> tileWork(const std::vector<W>& work, const std::vector<uint32_t>& pixel_pos,
                             uint32_t tiles) {
    std::vector<double> by_position(tiles, 0.0);
    for (size_t i = 0; i < pixel_pos.size(); ++i) by_position[pixel_pos[i]] += double(work[i]);
    return by_position;
}

/// The pixels of each tile, by position in the tile order (the framebuffer writes' auxiliary).
std::vector<double> tilePixels(const std::vector<uint32_t>& pixel_pos, uint32_t tiles);

/// The names of `kinds` (the snapshots' cache layout).
std::vector<std::string> cacheNames(const std::vector<CacheKind>& kinds);

/// Replace the headline figures of a sampled run (those of the tiles simulated) by the
/// frame's extrapolation, keeping the simulated ones under "sampling.simulated".
void applyEstimate(nlohmann::json& j, const SampleEstimate& e, const SamplePlan& plan);

}  // namespace rtsim
