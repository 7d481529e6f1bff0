// Clock domains and cycle counting (rtl_model/clock.h).
#include "rtl_model/clock.h"

#include <gtest/gtest.h>

#include "support/rtl_test_util.h"

namespace rtsim::rtl {
namespace {

TEST(RtlClock, CycleNanosecondConversions) {
    EXPECT_DOUBLE_EQ(cyclesToNs(90, 90.0), 1000.0);
    EXPECT_DOUBLE_EQ(cyclesToNs(1, 400.0), 2.5);
    EXPECT_EQ(nsToCycles(10.0, 100.0), 1u);
    EXPECT_EQ(nsToCycles(10.5, 100.0), 2u);  // rounded up
    EXPECT_EQ(nsToCycles(0.0, 100.0), 0u);
    EXPECT_EQ(nsToCycles(50.0, 66.0), 4u);         // 3.3 cycles
    EXPECT_EQ(nsToCycles(100.0 / 3.0, 90.0), 3u);  // 3.0000000001 is still 3
    EXPECT_THROW(nsToCycles(-1.0, 100.0), std::invalid_argument);
}

TEST(RtlClock, DomainsCountTheirOwnEdges) {
    ClockDomain chip("chip_clk", 250.0);   // 4 ns
    ClockDomain dram("dram_clk", 1000.0);  // 1 ns
    EXPECT_EQ(chip.period(), sc_core::sc_time(4, sc_core::SC_NS));
    EXPECT_EQ(ClockDomain::period(90.0), sc_core::sc_time(11111, sc_core::SC_PS));
    EXPECT_DOUBLE_EQ(chip.cyclesToNs(25), 100.0);
    EXPECT_EQ(dram.nsToCycles(13.5), 14u);
    EXPECT_THROW(ClockDomain::period(0.0), std::invalid_argument);
    CycleCounter chip_cycles("chip_cycles"), dram_cycles("dram_cycles");
    chip_cycles.clk(chip.clock());
    dram_cycles.clk(dram.clock());
    // Edges at 0, 4, ..., 396 ns (100) and 0, 1, ..., 399 ns (400); stop before 400 ns.
    sc_core::sc_start(sc_core::sc_time(399.5, sc_core::SC_NS));
    EXPECT_EQ(chip_cycles.cycles(), 100u);
    EXPECT_EQ(dram_cycles.cycles(), 400u);
}

}  // namespace
}  // namespace rtsim::rtl
