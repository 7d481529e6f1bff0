// One issue stage used by two units: the transformation unit shared with the intersection
// unit, as in the SaarCOR FPGA prototype (GH 2004), where one transformation datapath served
// both ray transforms and the unit-triangle test. The owner claims a cycle one cycle ahead
// (registered, so the order in which the two units are evaluated within a cycle does not
// matter); the other unit issues nothing in a claimed cycle.
#pragma once

#include <cstdint>

namespace rtsim::rtl {

class SharedIssue {
  public:
    /// The owner will issue in `cycle` (called in cycle - 1).
    void claim(uint64_t cycle) { claimed_[cycle & 1] = cycle; }
    /// True if the owner claimed `cycle`: the other unit must not issue in it. A claim for
    /// the next cycle made in `cycle` does not disturb this answer (two slots by parity).
    bool claimed(uint64_t cycle) const { return claimed_[cycle & 1] == cycle; }

  private:
    uint64_t claimed_[2] = {UINT64_MAX, UINT64_MAX};
};

}  // namespace rtsim::rtl
