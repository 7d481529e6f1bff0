// The real Slurm round trip of `rtsim sweep --slurm`: a single-node cluster (munged,
// slurmctld and slurmd on localhost, started by scripts/slurm-local.sh) runs an example sweep
// as a job array, one pending and one running task cancelled with scancel; --collect names
// them (Slurm's verdict with the reason), --slurm --resume reruns them, --collect gathers all
// 15, and names a task whose result is gone. Needs root and
// Debian's slurm-wlm and munge (scripts/install-deps.sh installs them; CI runs as root): where
// they are missing the test fails, it does not skip.
#include <chrono>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace fs = std::filesystem;
using rtsim::test::readCsv;
using rtsim::test::runRtsim;
using rtsim::test::runShell;
using rtsim::test::sourcePath;

namespace {

TEST(SweepSlurm, ExampleSweepRunsAsAJobArrayAndCollects) {
    const std::string cluster = "/tmp/rtsim-slurm-test";
    auto r = runShell(sourcePath("scripts/slurm-local.sh") + " start " + cluster);
    ASSERT_EQ(r.status, 0) << "could not start the local Slurm cluster:\n" << r.output;
    setenv("SLURM_CONF", (cluster + "/slurm.conf").c_str(), 1);

    const std::string sweep = sourcePath("configs/sweeps/cache-size-ways.toml");
    const std::string out = rtsim::test::makeTempDir("sweep_slurm_real");
    r = runRtsim("sweep " + sweep + " --out " + out +
                 " --slurm --partition debug --time 0:10:00 --array-throttle 2");
    ASSERT_EQ(r.status, 0) << r.output;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.output, m, std::regex("Submitted batch job ([0-9]+)")))
        << r.output;
    const std::string job = m[1];
    // Cancel the last task while the throttle holds it in the queue, and the first task seen
    // running: --collect must name both, and --slurm --resume must rerun them.
    r = runShell("scancel " + job + "_14");
    ASSERT_EQ(r.status, 0) << r.output;
    int running = -1;
    for (int i = 0; i < 400 && running < 0; ++i) {
        r = runShell("squeue -h -r -j " + job + " -t RUNNING -o %K");
        if (std::regex_search(r.output, m, std::regex("([0-9]+)"))) running = std::stoi(m[1]);
        else std::this_thread::sleep_for(std::chrono::milliseconds(25));
    }
    ASSERT_GE(running, 0) << "no task of job " << job << " was seen running";
    ASSERT_EQ(runShell("scancel " + job + "_" + std::to_string(running)).status, 0);
    const auto waitForJob = [&](const std::string& id) {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(4);
        for (;;) {
            r = runShell("squeue -h -r -j " + id + " -o %i");
            ASSERT_EQ(r.status, 0) << r.output;
            if (r.output.find_first_not_of(" \n") == std::string::npos) break;
            ASSERT_LT(std::chrono::steady_clock::now(), deadline)
                << "job " << id << " still queued or running:\n" << r.output;
            std::this_thread::sleep_for(std::chrono::milliseconds(500));
        }
    };
    waitForJob(job);
    r = runRtsim("sweep " + sweep + " --out " + out + " --collect");
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("run 0014 missing"), std::string::npos) << r.output;
    char running_name[32];
    std::snprintf(running_name, sizeof running_name, "run %04d ", running);
    const size_t at = r.output.find(running_name);
    ASSERT_NE(at, std::string::npos) << r.output;
    // A task cancelled while it ran leaves slurmstepd's verdict in its output, which is named.
    EXPECT_NE(r.output.find("cancelled by Slurm", at), std::string::npos) << r.output;
    r = runRtsim("sweep " + sweep + " --out " + out +
                 " --slurm --resume --partition debug --time 0:10:00 --array-throttle 2");
    ASSERT_EQ(r.status, 0) << r.output;
    ASSERT_TRUE(std::regex_search(r.output, m, std::regex("Submitted batch job ([0-9]+)"))) << r.output;
    const std::string rerun = m[1];
    waitForJob(rerun);
    // The rerun's tasks skipped the finished runs and ran the two cancelled ones.
    EXPECT_NE(rtsim::test::readText(out + "/slurm/" + rerun + "_14.out").find("task 14: ok"), std::string::npos);

    // Every task ran under Slurm: its output file (of the first array, or of the rerun for the
    // two cancelled ones) names the job and the array index.
    for (int k = 0; k < 15; ++k) {
        const std::string log =
            out + "/slurm/" + (k == 14 || k == running ? rerun : job) + "_" + std::to_string(k) + ".out";
        EXPECT_TRUE(fs::exists(log)) << log;
        EXPECT_NE(rtsim::test::readText(log).find("task " + std::to_string(k) + ": ok"),
                  std::string::npos)
            << log << ":\n" << rtsim::test::readText(log);
    }

    r = runRtsim("sweep " + sweep + " --out " + out + " --collect");
    EXPECT_EQ(r.status, 0) << r.output;
    auto csv = readCsv(out + "/results.csv");
    ASSERT_EQ(csv.rows.size(), 15u);
    for (size_t i = 0; i < csv.rows.size(); ++i) {
        EXPECT_EQ(csv.at(i, "status"), "ok") << i;
        EXPECT_EQ(csv.at(i, "comparison.bit_exact"), "true") << i;
        EXPECT_GT(std::stod(csv.at(i, "frame.fps")), 0.0) << i;
    }
    EXPECT_EQ(csv.at(14, "caches.node.size_kib"), "16");
    EXPECT_EQ(csv.at(14, "caches.triangle.ways"), "4");

    // A task whose result is gone is named by --collect (and makes it fail).
    fs::remove(out + "/runs/0003/stats.json");
    r = runRtsim("sweep " + sweep + " --out " + out + " --collect");
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("run 0003 missing"), std::string::npos) << r.output;
    csv = readCsv(out + "/results.csv");
    ASSERT_EQ(csv.rows.size(), 15u);
    EXPECT_EQ(csv.at(3, "status"), "missing");
}

}  // namespace
