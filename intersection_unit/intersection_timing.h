// The timing rules of the intersection unit that the approximate modes (sim/fidelity/) share
// with the clocked unit: one function per rule, called by both. SystemC-free.
#pragma once

#include <cstdint>

#include "intersection_unit/iu_config.h"

namespace rtsim::iu {

/// Ray-triangle tests issued per cycle (beat) at most (intersection_unit.h).
inline uint32_t testsPerBeat(const IntersectionUnitConfig& c) { return c.lanes; }

/// Issue cycles of a job of `lanes` active lanes at testsPerBeat a cycle.
inline uint32_t issueBeats(const IntersectionUnitConfig& c, uint32_t lanes) {
    return (lanes + testsPerBeat(c) - 1) / testsPerBeat(c);
}

}  // namespace rtsim::iu
