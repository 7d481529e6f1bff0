// What --collect says of a Slurm array task that did not finish: slurmstepd's verdict in the
// task's newest output file (cancelled, time limit, out of memory), or nothing.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "sim/study/sweep_slurm.h"
#include "support/test_support.h"

namespace fs = std::filesystem;

namespace {

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(SweepSlurm, TaskVerdictIsReadFromTheNewestOutputFile) {
    const std::string dir = rtsim::test::makeTempDir("slurm_verdict");
    EXPECT_EQ(rtsim::slurmTaskVerdict(dir + "/none", 3), "");
    write(dir + "/41_3.out", "task 3: ok\n");
    EXPECT_EQ(rtsim::slurmTaskVerdict(dir, 3), "");
    write(dir + "/41_13.out",
          "slurmstepd: error: *** JOB 55 ON node1 CANCELLED AT 2026-12-22T12:00:00 DUE TO TIME LIMIT ***\n");
    EXPECT_EQ(rtsim::slurmTaskVerdict(dir, 13), "cancelled by Slurm (time limit)");
    EXPECT_EQ(rtsim::slurmTaskVerdict(dir, 3), "") << "task 13's file is not task 3's";
    // A later array (a --slurm --resume) wrote task 3's newer file: its verdict counts.
    fs::last_write_time(dir + "/41_3.out", fs::file_time_type::clock::now() - std::chrono::hours(1));
    write(dir + "/42_3.out", "slurmstepd: error: *** JOB 43 ON node1 CANCELLED AT 2026-12-22T12:01:00 ***\n");
    EXPECT_EQ(rtsim::slurmTaskVerdict(dir, 3), "cancelled by Slurm");
    write(dir + "/42_5.out", "slurmstepd: error: Detected 1 oom-kill event(s) in StepId=44.batch.\n");
    EXPECT_EQ(rtsim::slurmTaskVerdict(dir, 5), "killed by Slurm (out of memory)");
}

}  // namespace
