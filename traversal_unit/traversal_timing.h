// The timing rules of the traversal and list units that the approximate modes (the tlm and
// analytic models, sim/fidelity/) share with the clocked units: one function per rule, called
// by the unit and by the models, so that a unit's timing change cannot leave the models behind.
// SystemC-free.
#pragma once

#include <cstdint>

#include "traversal_unit/list_unit_config.h"
#include "traversal_unit/traversal_unit_config.h"

namespace rtsim::tu {

/// TU: a step started at cycle S issues the thread's next action (node request, leaf request
/// or stack pop) at S + stepToAction (traversal_unit.h, "Step").
inline uint32_t stepToAction(const TraversalUnitConfig& c) { return c.step_latency - 1; }

/// LU: jobs pushed to the intersection unit per cycle at most (list_unit.h, "Emit").
inline uint32_t jobsPerCycle(const ListUnitConfig& c) { return c.ids_per_cycle; }

/// LU: cycles to emit a leaf's `ids` jobs at jobsPerCycle a cycle.
inline uint32_t emitCycles(const ListUnitConfig& c, uint32_t ids) {
    return (ids + jobsPerCycle(c) - 1) / jobsPerCycle(c);
}

}  // namespace rtsim::tu
