// The timing rules of the shading unit (RGS) that the approximate modes (sim/fidelity/) share
// with the clocked unit: one function per rule, called by both. SystemC-free.
#pragma once

#include <cstdint>

#include "shading_unit/shading_unit_config.h"

namespace rtsim::rgs {

/// Cycles the ray generator takes for a primary packet of `rays` rays, rays_per_cycle a cycle
/// (shading_unit.h, "Primary generation").
inline uint32_t generationCycles(const ShadingUnitConfig& c, uint32_t rays) {
    return (rays + c.rays_per_cycle - 1) / c.rays_per_cycle;
}

/// Hit lanes entering the shading pipeline per cycle at most.
inline uint32_t lanesEnteringPerCycle(const ShadingUnitConfig& c) {
    return c.shade_lanes_per_cycle;
}

/// Cycles `lanes` hit lanes take to enter the shading pipeline.
inline uint32_t shadeEntryCycles(const ShadingUnitConfig& c, uint32_t lanes) {
    return (lanes + lanesEnteringPerCycle(c) - 1) / lanesEnteringPerCycle(c);
}

}  // namespace rtsim::rgs
