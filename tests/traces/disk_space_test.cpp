// Trace files and the disk (traces/disk_space.h): a trace whose disk is below the reserve is
// refused before the run, a VCD window whose least size does not fit is refused before the
// run, and a growing trace stops the run once the disk falls below the reserve. The reserve is
// raised through $RTSIM_DISK_RESERVE_BYTES (the fault hook) to make the disk "full".
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "support/test_support.h"
#include "traces/disk_space.h"

namespace fs = std::filesystem;

namespace rtsim {
namespace {

/// Sets $RTSIM_DISK_RESERVE_BYTES for the scope.
struct ReserveScope {
    explicit ReserveScope(uint64_t bytes) { setenv("RTSIM_DISK_RESERVE_BYTES", std::to_string(bytes).c_str(), 1); }
    ~ReserveScope() { unsetenv("RTSIM_DISK_RESERVE_BYTES"); }
};

TEST(DiskSpace, GuardRefusesBelowTheReserveAndWatchesGrowth) {
    const std::string dir = test::makeTempDir("disk_guard");
    const std::string path = dir + "/mem.rtmt";
    const uint64_t free = traces::freeDiskBytes(path);
    ASSERT_GT(free, 0u);
    EXPECT_EQ(traces::diskReserveBytes(), 64ull << 20);
    traces::DiskGuard guard(path, "the memory trace");
    {
        ReserveScope reserve(0);
        EXPECT_NO_THROW(guard.checkBeforeWriting(1 << 20, "a window"));
        EXPECT_NO_THROW(guard.grew(1 << 20));
        // Asking for more than the disk has is refused, naming the figure and the reason.
        try {
            guard.checkBeforeWriting(free + (1ull << 30), "a window of 1 cycle");
            ADD_FAILURE() << "more than the free space passed";
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(path + ": the memory trace needs at least"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("(a window of 1 cycle)"), std::string::npos) << e.what();
        }
    }
    {
        ReserveScope reserve(free + (1ull << 30));  // the disk is "full"
        EXPECT_THROW(guard.checkBeforeWriting(0, ""), std::runtime_error);
        // The next check is due 16 MiB after the last one (at 1 MiB): not yet at 16 MiB ...
        EXPECT_NO_THROW(guard.grew(16ull << 20));
        // ... and at 17 MiB the trace stops, naming its size.
        try {
            guard.grew(17ull << 20);
            ADD_FAILURE() << "a full disk passed the growth check";
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find("stopped: the memory trace has grown to 17.0 MiB"), std::string::npos)
                << e.what();
        }
    }
}

TEST(DiskSpace, TracesThatCannotFitAreRefusedBeforeTheRun) {
    const std::string dir = test::makeTempDir("disk_trace");
    const uint64_t free = traces::freeDiskBytes(dir + "/x");
    const std::string base = "run cornell --width 16 --height 16 --no-cache ";
    for (const std::string& trace : {"--mem-trace " + dir + "/m/mem.rtmt", "--record-rays " + dir + "/r/rays.rtrays"}) {
        const std::string out = dir + (trace[2] == 'm' ? "/m" : "/r");
        const auto r = test::runShell("RTSIM_DISK_RESERVE_BYTES=" + std::to_string(free + (1ull << 30)) + " " +
                                      test::rtsimBinary() + " " + base + trace + " --out " + out);
        EXPECT_EQ(r.status, 2) << r.output;
        EXPECT_NE(r.output.find("not started: the disk holding it has"), std::string::npos) << r.output;
        EXPECT_FALSE(fs::exists(out + "/stats.json"));
    }
    // A VCD window of 10M cycles needs at least 100 MiB; with 8 MiB above the reserve it is
    // refused, and a window of 1000 cycles runs.
    const std::string reserve = "RTSIM_DISK_RESERVE_BYTES=" + std::to_string(free - (8ull << 20)) + " ";
    const auto big = test::runShell(reserve + test::rtsimBinary() + " " + base + "--vcd " + dir +
                                    "/v/chip.vcd --vcd-window 0:10000000 --out " + dir + "/v");
    EXPECT_EQ(big.status, 2) << big.output;
    EXPECT_NE(big.output.find("the VCD needs at least"), std::string::npos) << big.output;
    EXPECT_NE(big.output.find("10000000 cycles of --vcd-window"), std::string::npos) << big.output;
    EXPECT_FALSE(fs::exists(dir + "/v/chip.vcd"));
    const auto small = test::runShell(reserve + test::rtsimBinary() + " " + base + "--vcd " + dir +
                                      "/w/chip.vcd --vcd-window 0:1000 --out " + dir + "/w");
    EXPECT_EQ(small.status, 0) << small.output;
    EXPECT_TRUE(fs::exists(dir + "/w/chip.vcd"));
}

}  // namespace
}  // namespace rtsim
