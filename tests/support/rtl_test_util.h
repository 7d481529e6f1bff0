// Helpers of the SystemC building-block tests: a clocked process from a lambda.
#pragma once

#include <cstdint>
#include <functional>
#include <utility>

#include <systemc>

namespace rtsim::test {

/// Calls `fn(cycle)` on every rising edge of `clk`, cycle counted from 0 at the first edge.
class EdgeProcess : public sc_core::sc_module {
  public:
    /// Clock input.
    sc_core::sc_in<bool> clk;

    SC_HAS_PROCESS(EdgeProcess);
    EdgeProcess(sc_core::sc_module_name name, std::function<void(uint64_t)> fn)
        : sc_core::sc_module(name), clk("clk"), fn_(std::move(fn)) {
        SC_METHOD(onEdge);
        sensitive << clk.pos();
        dont_initialize();
    }

    uint64_t cycles() const { return cycle_; }

  private:
    void onEdge() { fn_(cycle_++); }
    std::function<void(uint64_t)> fn_;
    uint64_t cycle_ = 0;
};

/// Runs the design for `cycles` rising edges of a clock of period `period_ns` whose first
/// edge is at time 0 (edges at 0, T, ..., (cycles-1)·T; stops before the next one).
inline void runCycles(uint64_t cycles, double period_ns = 10.0) {
    sc_core::sc_start(sc_core::sc_time(double(cycles) * period_ns - period_ns / 2, sc_core::SC_NS));
}

/// How a unit testbench stresses a unit: the test memory's latency range and acceptance rate,
/// how often the source pushes and the sink pops (per mille), a cycle budget and the seed.
struct StallProfile {
    uint32_t mem_latency_min = 4, mem_latency_max = 4, mem_accept_permille = 1000;
    uint32_t sink_accept_permille = 1000;  ///< chance the sink takes a visible output
    uint32_t source_push_permille = 1000;  ///< chance the source pushes when it may
    uint64_t max_cycles = 100000;
    uint32_t seed = 1;
};

}  // namespace rtsim::test
