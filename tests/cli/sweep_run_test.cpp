// `rtsim sweep` end to end on tiny frames: the results table, failure isolation, resume after
// an interruption, --task/--collect and the Slurm script. Every run is a real `rtsim run`
// child process of the sweep.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <set>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace fs = std::filesystem;
using rtsim::test::Csv;
using rtsim::test::makeTempDir;
using rtsim::test::readCsv;
using rtsim::test::readText;
using rtsim::test::readJsonFile;
using rtsim::test::rtsimBinary;
using rtsim::test::runRtsim;

namespace {

std::string writeSweep(const std::string& dir, const std::string& text) {
    const std::string path = dir + "/sweep.toml";
    std::ofstream(path) << text;
    return path;
}

const char* kTwoByTwo = R"(
scenes = [{ scene = "cornell", width = 8, height = 8 }]
[axes]
"caches.node.size_kib" = [4, 16]
"packet.rays" = [16, 64]
)";

TEST(SweepRun, DryRunListsRunsWithoutStartingThem) {
    const std::string dir = makeTempDir("sweep_dry");
    const std::string file = writeSweep(dir, kTwoByTwo);
    auto r = runRtsim("sweep " + file + " --dry-run --out " + dir + "/out");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("4 runs"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("0003  cornell 8x8  caches.node.size_kib=16  packet.rays=64"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(dir + "/out"));
}

TEST(SweepRun, BadSweepFileIsRejectedBeforeAnyRun) {
    const std::string dir = makeTempDir("sweep_bad");
    const std::string file = writeSweep(
        dir, "scenes = [\"cornell\"]\n[axes]\npipelines = [1, 2]\n\"traversal.thread\" = [4]\n");
    auto r = runRtsim("sweep " + file + " --out " + dir + "/out");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("traversal.thread"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("sweep.toml:4"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir + "/out/runs"));
}

TEST(SweepRun, ResultsCsvHasOneRowPerRunWithItsStats) {
    const std::string dir = makeTempDir("sweep_csv");
    const std::string file = writeSweep(dir, kTwoByTwo);
    const std::string out = dir + "/out";
    auto r = runRtsim("sweep " + file + " --jobs 2 --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    const Csv csv = readCsv(out + "/results.csv");
    ASSERT_EQ(csv.rows.size(), 4u) << readText(out + "/results.csv");
    for (const char* col : {"index", "status", "scene", "caches.node.size_kib", "packet.rays",
                            "frame.cycles", "frame.fps", "dram.read_gbps", "dram.write_gbps",
                            "caches.node.hit_rate", "caches.triangle.hit_rate",
                            "units.tu.utilisation", "units.iu.utilisation",
                            "comparison.bit_exact", "simulator.wall_seconds", "area.cache_kib"})
        EXPECT_TRUE(csv.has(col)) << col;
    const std::string sizes[] = {"4", "4", "16", "16"};
    const std::string rays[] = {"16", "64", "16", "64"};
    for (size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(csv.at(i, "index"), std::to_string(i));
        EXPECT_EQ(csv.at(i, "status"), "ok");
        EXPECT_EQ(csv.at(i, "comparison.bit_exact"), "true");
        EXPECT_EQ(csv.at(i, "caches.node.size_kib"), sizes[i]);
        EXPECT_EQ(csv.at(i, "packet.rays"), rays[i]);
        char name[16];
        std::snprintf(name, sizeof name, "%04zu", i);
        const nlohmann::json stats = readJsonFile(out + "/runs/" + name + "/stats.json");
        EXPECT_EQ(std::stod(csv.at(i, "frame.cycles")), stats["frame"]["cycles"].get<double>());
        EXPECT_NEAR(std::stod(csv.at(i, "caches.node.hit_rate")),
                    stats["caches"]["node"]["hit_rate"].get<double>(), 1e-9);
        EXPECT_EQ(stats["config"]["caches"]["node"]["size_kib"].get<int>(), std::stoi(sizes[i]));
        EXPECT_TRUE(fs::exists(out + "/runs/" + name + "/log.txt"));
        EXPECT_TRUE(fs::exists(out + "/runs/" + name + "/config.toml"));
    }
    // Smaller packets take more cycles per frame than 64-ray packets here? Not assumed: only
    // that different configurations were really simulated.
    EXPECT_NE(csv.at(0, "frame.cycles"), csv.at(3, "frame.cycles"));
    // results.jsonl: the same rows as JSON.
    std::ifstream jl(out + "/results.jsonl");
    std::string line;
    int n = 0;
    while (std::getline(jl, line)) {
        nlohmann::json j = nlohmann::json::parse(line);
        EXPECT_EQ(j["index"].get<int>(), n);
        EXPECT_EQ(j["packet.rays"].get<int>(), std::stoi(rays[n]));
        ++n;
    }
    EXPECT_EQ(n, 4);
    const nlohmann::json manifest = readJsonFile(out + "/runs.json");
    ASSERT_EQ(manifest["runs"].size(), 4u);
    EXPECT_EQ(manifest["runs"][2]["settings"]["caches.node.size_kib"], "16");
    EXPECT_EQ(manifest["runs"][2]["record"]["status"], "ok");
}

TEST(SweepRun, FailingRunIsRecordedAndDoesNotStopTheOthers) {
    const std::string dir = makeTempDir("sweep_fail");
    const std::string file = writeSweep(dir, R"(
scenes = [{ scene = "cornell", width = 8, height = 8 }]
[axes]
"traversal.stack_depth" = [32, 1, 16]
)");
    const std::string out = dir + "/out";
    auto r = runRtsim("sweep " + file + " --jobs 2 --out " + out);
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("run 0001 failed: exit status 3"), std::string::npos) << r.output;
    const nlohmann::json m = readJsonFile(out + "/runs.json");
    EXPECT_EQ(m["runs"][0]["record"]["status"], "ok");
    EXPECT_EQ(m["runs"][1]["record"]["status"], "failed");
    EXPECT_EQ(m["runs"][1]["record"]["exit_status"], 3);
    EXPECT_NE(m["runs"][1]["record"]["log_tail"].get<std::string>().find("stack overflow"),
              std::string::npos)
        << m["runs"][1]["record"].dump();
    EXPECT_EQ(m["runs"][2]["record"]["status"], "ok");
    const Csv csv = readCsv(out + "/results.csv");
    ASSERT_EQ(csv.rows.size(), 3u);
    EXPECT_EQ(csv.at(1, "status"), "failed");
    EXPECT_EQ(csv.at(1, "exit_status"), "3");
    EXPECT_EQ(csv.at(1, "traversal.stack_depth"), "1");
    EXPECT_EQ(csv.at(1, "frame.cycles"), "");
    EXPECT_NE(csv.at(2, "frame.cycles"), "");
}

/// Start `rtsim ARGS...` as a child (its output to `log`) and return its pid.
pid_t startRtsim(const std::vector<std::string>& args, const std::string& log) {
    std::vector<std::string> all = {rtsimBinary()};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {
        FILE* f = std::freopen(log.c_str(), "w", stdout);
        if (f) dup2(fileno(stdout), 2);
        execv(argv[0], argv.data());
        _exit(127);
    }
    return pid;
}

TEST(SweepRun, ResumeAfterInterruptRunsExactlyTheMissingRuns) {
    const std::string dir = makeTempDir("sweep_resume");
    const std::string file = writeSweep(dir, R"(
scenes = [{ scene = "cornell", width = 8, height = 8 }]
[axes]
"caches.node.size_kib" = [2, 4, 8, 16, 32]
)");
    const std::string out = dir + "/out";
    const pid_t pid = startRtsim({"sweep", file, "--jobs", "1", "--out", out}, dir + "/log1");
    ASSERT_GT(pid, 0);
    // Interrupt once the first run has finished (its status.json says ok).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
        std::ifstream st(out + "/runs/0000/status.json");
        if (st && readText(out + "/runs/0000/status.json").find("\"ok\"") != std::string::npos)
            break;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    kill(pid, SIGINT);
    int wstatus = 0;
    waitpid(pid, &wstatus, 0);
    ASSERT_TRUE(WIFEXITED(wstatus));
    ASSERT_EQ(WEXITSTATUS(wstatus), 130) << readText(dir + "/log1");
    nlohmann::json m = readJsonFile(out + "/runs.json");
    int done_before = 0;
    for (const auto& run : m["runs"]) {
        const std::string s = run["record"]["status"];
        EXPECT_TRUE(s == "ok" || s == "interrupted" || s == "pending") << s;
        done_before += s == "ok";
    }
    ASSERT_GE(done_before, 1);
    ASSERT_LT(done_before, 5) << "the sweep finished before the interrupt";
    auto mtime = [&](int i) {
        char name[16];
        std::snprintf(name, sizeof name, "%04d", i);
        return fs::last_write_time(out + "/runs/" + name + "/stats.json");
    };
    const auto first_time = mtime(0);

    auto r = runRtsim("sweep " + file + " --jobs 2 --resume --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("started " + std::to_string(5 - done_before) + " runs"),
              std::string::npos)
        << r.output;
    m = readJsonFile(out + "/runs.json");
    int resumed = 0;
    for (const auto& run : m["runs"]) {
        EXPECT_EQ(run["record"]["status"], "ok");
        resumed += run["record"]["resumed"].get<bool>();
        // A finished run was started once; a missing one at most twice.
        EXPECT_LE(run["record"]["attempts"].get<int>(), run["record"]["resumed"] ? 1 : 2);
    }
    EXPECT_EQ(resumed, done_before);
    EXPECT_EQ(mtime(0), first_time);  // not run again
    EXPECT_EQ(readCsv(out + "/results.csv").rows.size(), 5u);
}

/// The processes whose parent is `pid` (from /proc).
std::vector<pid_t> childrenOf(pid_t pid) {
    std::vector<pid_t> out;
    for (const auto& e : fs::directory_iterator("/proc")) {
        const std::string name = e.path().filename().string();
        if (name.find_first_not_of("0123456789") != std::string::npos) continue;
        std::ifstream st(e.path() / "stat");
        std::string line;
        if (!std::getline(st, line)) continue;
        // "pid (comm) state ppid ...": comm may hold spaces, so read after its last ')'.
        std::istringstream rest(line.substr(line.rfind(')') + 1));
        char state = 0;
        pid_t ppid = 0;
        if (rest >> state >> ppid && ppid == pid) out.push_back(pid_t(std::stoi(name)));
    }
    return out;
}

TEST(SweepRun, KilledWithSigkillAtARandomMomentResumesToEveryRunOnce) {
    // The parent and its running children are killed with SIGKILL (no handler runs) at a random
    // moment, three times in a row; after each kill and after a last --resume every run must be
    // present once and verified. The seed is printed; RTSIM_TEST_SEED replays it.
    const char* env_seed = std::getenv("RTSIM_TEST_SEED");
    const unsigned seed = env_seed ? unsigned(std::stoul(env_seed))
                                   : unsigned(std::chrono::steady_clock::now().time_since_epoch().count());
    std::printf("SIGKILL resume test seed: RTSIM_TEST_SEED=%u\n", seed);
    std::fflush(stdout);  // not inherited unflushed by the forked children
    std::srand(seed);
    const std::string dir = makeTempDir("sweep_sigkill");
    const int n = 6;
    const std::string file = writeSweep(dir, R"(
scenes = [{ scene = "cornell", width = 8, height = 8 }]
[axes]
"caches.node.size_kib" = [1, 2, 4, 8, 16, 32]
)");
    const std::string out = dir + "/out";
    auto done = [&] {
        int k = 0;
        for (int i = 0; i < n; ++i) {
            char name[64];
            std::snprintf(name, sizeof name, "/runs/%04d/status.json", i);
            k += readText(out + name).find("\"ok\"") != std::string::npos;
        }
        return k;
    };
    for (int round = 0; round < 3; ++round) {
        std::vector<std::string> args = {"sweep", file, "--jobs", "2", "--out", out};
        if (round > 0) args.push_back("--resume");
        const pid_t pid = startRtsim(args, dir + "/log" + std::to_string(round));
        ASSERT_GT(pid, 0);
        // A random moment: after 0 to 3 more runs have finished, then 0 to 300 ms more.
        const int before = done(), wait_for = std::min(n, before + std::rand() % 4);
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        while (done() < wait_for && std::chrono::steady_clock::now() < deadline)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        std::this_thread::sleep_for(std::chrono::milliseconds(std::rand() % 300));
        const std::vector<pid_t> children = childrenOf(pid);
        kill(pid, SIGKILL);
        for (pid_t c : children) kill(c, SIGKILL);
        int wstatus = 0;
        waitpid(pid, &wstatus, 0);
        for (pid_t c : children)  // reaped by init once the parent is gone; wait until they are
            for (int i = 0; i < 500 && kill(c, 0) == 0; ++i)
                std::this_thread::sleep_for(std::chrono::milliseconds(10));
        std::printf("round %d: killed with %d of %d runs done, %zu children running\n", round, done(), n,
                    children.size());
        std::fflush(stdout);
    }
    const auto r = runRtsim("sweep " + file + " --jobs 2 --resume --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json m = readJsonFile(out + "/runs.json");
    ASSERT_EQ(m["runs"].size(), size_t(n));
    for (const auto& run : m["runs"]) EXPECT_EQ(run["record"]["status"], "ok") << run.dump();
    const auto csv = readCsv(out + "/results.csv");
    ASSERT_EQ(csv.rows.size(), size_t(n));
    std::set<std::string> ids;
    for (size_t i = 0; i < csv.rows.size(); ++i) ids.insert(csv.at(i, "index"));
    EXPECT_EQ(ids.size(), size_t(n)) << "a run appears twice in results.csv";
    // Every result verifies: a second resume starts nothing.
    const auto again = runRtsim("sweep " + file + " --resume --out " + out);
    ASSERT_EQ(again.status, 0) << again.output;
    EXPECT_NE(again.output.find("started 0 runs"), std::string::npos) << again.output;
    EXPECT_TRUE(fs::exists(out + "/runs/0000/stats.json"));
}

TEST(SweepRun, ResumeVerifiesResultsInsteadOfTrustingThem) {
    const std::string dir = makeTempDir("sweep_verify");
    const std::string file = writeSweep(dir, R"(
scenes = [{ scene = "cornell", width = 8, height = 8 }]
[axes]
pipelines = [1, 2, 3]
)");
    const std::string out = dir + "/out";
    ASSERT_EQ(runRtsim("sweep " + file + " --jobs 2 --out " + out).status, 0);
    // Run 0: a truncated stats.json (a killed writer); run 2: a result of another configuration.
    const std::string s0 = out + "/runs/0000/stats.json";
    const std::string text = readText(s0);
    std::ofstream(s0) << text.substr(0, text.size() / 2);
    nlohmann::json s2 = readJsonFile(out + "/runs/0002/stats.json");
    s2["config"]["pipelines"] = 4;
    std::ofstream(out + "/runs/0002/stats.json") << s2.dump(2);
    auto r = runRtsim("sweep " + file + " --resume --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("started 2 runs"), std::string::npos) << r.output;
    const nlohmann::json m = readJsonFile(out + "/runs.json");
    EXPECT_EQ(m["runs"][0]["record"]["attempts"], 2);
    EXPECT_EQ(m["runs"][1]["record"]["attempts"], 1);
    EXPECT_EQ(m["runs"][1]["record"]["resumed"], true);
    EXPECT_EQ(m["runs"][2]["record"]["attempts"], 2);
    EXPECT_EQ(readJsonFile(out + "/runs/0002/stats.json")["config"]["pipelines"], 3);
}

TEST(SweepRun, SlurmScriptAndTaskCollectRoundTrip) {
    const std::string dir = makeTempDir("sweep_slurm");
    const std::string file = writeSweep(dir, R"(
scenes = [{ scene = "cornell", width = 8, height = 8 }]
[axes]
pipelines = [1, 2, 4]
)");
    const std::string out = dir + "/out";
    auto r = runRtsim("sweep " + file + " --out " + out +
                      " --slurm --partition debug --time 0:05:00 --array-throttle 2 --no-submit");
    ASSERT_EQ(r.status, 0) << r.output;
    const std::string script = readText(out + "/sweep.sbatch");
    EXPECT_EQ(script.rfind("#!/bin/bash\n", 0), 0u) << script;
    EXPECT_NE(script.find("\n#SBATCH --array=0-2%2\n"), std::string::npos) << script;
    EXPECT_NE(script.find("\n#SBATCH --partition=debug\n"), std::string::npos) << script;
    EXPECT_NE(script.find("\n#SBATCH --time=0:05:00\n"), std::string::npos) << script;
    const std::string abs_out = fs::absolute(out).lexically_normal().string();
    EXPECT_NE(script.find("\nexec '" + fs::canonical(rtsimBinary()).string() + "' sweep '" +
                          fs::absolute(file).lexically_normal().string() + "' --out '" + abs_out +
                          "' --task \"$SLURM_ARRAY_TASK_ID\"\n"),
              std::string::npos)
        << script;
    // sbatch's absence is an error naming it (the script is still written).
    const std::string old_path = std::getenv("PATH") ? std::getenv("PATH") : "";
    setenv("PATH", dir.c_str(), 1);
    r = runRtsim("sweep " + file + " --out " + out + "2 --slurm");
    setenv("PATH", old_path.c_str(), 1);
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("sbatch: not found"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::exists(out + "2/sweep.sbatch"));

    // The array tasks, as Slurm would run them, one of them left out.
    for (int k : {0, 2}) {
        r = runRtsim("sweep " + file + " --out " + out + " --task " + std::to_string(k));
        EXPECT_EQ(r.status, 0) << r.output;
        EXPECT_NE(r.output.find("task " + std::to_string(k) + ": ok"), std::string::npos)
            << r.output;
    }
    EXPECT_FALSE(fs::exists(out + "/runs/0001/stats.json"));
    r = runRtsim("sweep " + file + " --out " + out + " --collect");
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("run 0001 missing"), std::string::npos) << r.output;
    Csv csv = readCsv(out + "/results.csv");
    ASSERT_EQ(csv.rows.size(), 3u);
    EXPECT_EQ(csv.at(1, "status"), "missing");
    EXPECT_EQ(csv.at(2, "status"), "ok");
    r = runRtsim("sweep " + file + " --out " + out + " --task 1");
    EXPECT_EQ(r.status, 0) << r.output;
    r = runRtsim("sweep " + file + " --out " + out + " --collect");
    EXPECT_EQ(r.status, 0) << r.output;
    csv = readCsv(out + "/results.csv");
    ASSERT_EQ(csv.rows.size(), 3u);
    for (size_t i = 0; i < 3; ++i) EXPECT_EQ(csv.at(i, "status"), "ok");
    EXPECT_EQ(csv.at(2, "pipelines"), "4");
    r = runRtsim("sweep " + file + " --out " + out + " --task 3");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("--task 3"), std::string::npos) << r.output;
}

}  // namespace
