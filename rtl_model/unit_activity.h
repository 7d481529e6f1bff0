// Where a unit's cycles go: the breakdown every chip unit keeps (busy, stalled by reason,
// idle), so that reports show utilisation and stall reasons the same way for every unit.
// Contract: each observed cycle counts in exactly one of busy / stall_memory / stall_output /
// idle; slots_full and request_full are extra conditions that may overlap them.
#pragma once

#include <cstdint>
#include <string>

#include "rtl_model/clocked.h"
#include "rtl_model/stats.h"

namespace rtsim::rtl {

struct UnitActivity {
    uint64_t cycles = 0;               ///< clock cycles observed
    uint64_t busy_cycles = 0;          ///< cycles the unit did its work (see the unit's header)
    uint64_t stall_memory_cycles = 0;  ///< not busy: work held, waiting on memory
    uint64_t stall_output_cycles = 0;  ///< not busy: work ready, the output channel was full
    uint64_t idle_cycles = 0;          ///< not busy: nothing held (input empty)
    uint64_t slots_full_cycles = 0;    ///< input waiting, but every work slot was taken
    uint64_t request_full_cycles = 0;  ///< a memory request waited, the request channel was full

    /// Counts one cycle in exactly one of the four: busy if the unit did its work; else
    /// stall_output if finished work met a full output; else stall_memory if holds_work()
    /// (asked only then); else idle.
    template <class HoldsWork>
    void countCycle(bool busy, bool output_blocked, HoldsWork&& holds_work) {
        if (busy)
            ++busy_cycles;
        else if (output_blocked)
            ++stall_output_cycles;
        else if (holds_work())
            ++stall_memory_cycles;
        else
            ++idle_cycles;
    }

    /// Add `o`'s cycles (sums over units or pipelines).
    UnitActivity& operator+=(const UnitActivity& o) {
        cycles += o.cycles;
        busy_cycles += o.busy_cycles;
        stall_memory_cycles += o.stall_memory_cycles;
        stall_output_cycles += o.stall_output_cycles;
        idle_cycles += o.idle_cycles;
        slots_full_cycles += o.slots_full_cycles;
        request_full_cycles += o.request_full_cycles;
        return *this;
    }
};

/// Declares every counter of `a` a per-cycle counter of `process` (rtl_model/clocked.h): a
/// quiet cycle counts in one of them exactly as the edge before it did.
inline void perCycleActivity(Clocked& process, UnitActivity& a) {
    for (uint64_t* c : {&a.cycles, &a.busy_cycles, &a.stall_memory_cycles, &a.stall_output_cycles,
                        &a.idle_cycles, &a.slots_full_cycles, &a.request_full_cycles})
        process.perCycle(c);
}

/// Register the activity counters under `p` (ending in '.') with the formula utilisation =
/// busy_cycles / cycles; `busy_means` says what a busy cycle is for this unit. Every one is
/// clocked (only a clocked simulation measures it).
inline void registerActivity(StatsRegistry& reg, const std::string& p, const UnitActivity& a,
                             const std::string& busy_means) {
    reg.addCounter(p + "cycles", &a.cycles, "cycles", "clock cycles observed", true);
    reg.addCounter(p + "busy_cycles", &a.busy_cycles, "cycles", busy_means, true);
    reg.addCounter(p + "stall_memory_cycles", &a.stall_memory_cycles, "cycles",
                   "not busy: work held, waiting on memory", true);
    reg.addCounter(p + "stall_output_cycles", &a.stall_output_cycles, "cycles",
                   "not busy: work ready, the output channel was full", true);
    reg.addCounter(p + "idle_cycles", &a.idle_cycles, "cycles", "not busy: nothing held", true);
    reg.addCounter(p + "slots_full_cycles", &a.slots_full_cycles, "cycles",
                   "input waiting, but every work slot was taken", true);
    reg.addCounter(p + "request_full_cycles", &a.request_full_cycles, "cycles",
                   "a memory request waited, the request channel was full", true);
    reg.addFormula(
        p + "utilisation",
        [&a]() { return a.cycles ? double(a.busy_cycles) / double(a.cycles) : 0.0; }, "ratio",
        "busy_cycles / cycles", true);
}

}  // namespace rtsim::rtl
