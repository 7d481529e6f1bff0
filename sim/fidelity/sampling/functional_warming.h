// Functional warming of a sampled frame: between the segments a sampled run renders, the caches
// are brought to the state the skipped tiles just before each segment would have left them, so
// that a measured block needs only a short detailed warm-up (the tiles in flight with it)
// instead of one long enough to refill the caches from cold.
//
// For each segment (a run of consecutive rendered walk positions), the `warm_tiles` skipped
// positions just before it are walked by the packet model (sim/fidelity/packet_model.h: the
// very packets and cache reads the chip's units would make for them) and their reads, in walk
// order, become the segment's WarmGroup: each read warms the cache of its kind of the pipeline
// that renders that tile in the full frame (position % pipelines). Consecutive reads of one line
// by one cache are kept once (warming it twice changes nothing).
#pragma once

#include <cstdint>
#include <vector>

#include "scene/memory_image.h"
#include "shading_unit/shading_unit_config.h"
#include "sim/config/cache_warming.h"
#include "sim/config/chip_config.h"
#include "sim/fidelity/sampling/sampling.h"

namespace rtsim {

/// The warming of `plan`'s segments by the `warm_tiles` skipped tiles before each; `frame` is
/// the whole frame's registers (its sample_positions are ignored), `kinds` the caches built;
/// `threads` walk the warm tiles' packets (fidelity::PacketModel: the same for any count).
CacheWarming functionalWarming(const SamplePlan& plan, uint32_t warm_tiles, const ChipConfig& cfg,
                               const MemoryImage& image, const rgs::ShadingFrame& frame,
                               const std::vector<CacheKind>& kinds, unsigned threads = 1);

}  // namespace rtsim
