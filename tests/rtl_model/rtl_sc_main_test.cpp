// The SystemC kernel the chip model runs on. libsystemc defines `main` itself and calls
// `sc_main`; whichever of its main and GoogleTest's main the linker picks, the tests run: here
// sc_main runs them too. Weak, so that another definition elsewhere takes precedence.
#include <gtest/gtest.h>

#include <cstring>

#include <systemc>

extern "C" __attribute__((weak)) int sc_main(int argc, char** argv) {
    testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}

namespace {

TEST(RtlSystemC, KernelVersionAndTimeResolution) {
    // ClockDomain rounds periods to the time resolution; the presets assume 1 ps.
    EXPECT_EQ(std::strncmp(sc_core::sc_release(), "2.3", 3), 0) << sc_core::sc_release();
    EXPECT_EQ(sc_core::sc_get_time_resolution(), sc_core::sc_time(1, sc_core::SC_PS));
}

}  // namespace
