// Child processes of a sweep: fork/exec, waiting, signals, progress.
#include "sim/study/sweep_executor.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <thread>

#include "sim/study/child_run.h"
#include "sim/study/sweep_results.h"
#include "sim/util/child_process.h"
#include "sim/util/output_files.h"

namespace rtsim {

namespace {

volatile sig_atomic_t g_stop_signal = 0;

void onStopSignal(int sig) { g_stop_signal = sig; }

/// Installs the SIGINT/SIGTERM handlers for the sweep's lifetime and restores the old ones.
class StopSignals {
public:
    StopSignals() {
        g_stop_signal = 0;
        struct sigaction sa {};
        sa.sa_handler = onStopSignal;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGINT, &sa, &old_int_);
        sigaction(SIGTERM, &sa, &old_term_);
    }
    ~StopSignals() {
        sigaction(SIGINT, &old_int_, nullptr);
        sigaction(SIGTERM, &old_term_, nullptr);
    }

private:
    struct sigaction old_int_ {};
    struct sigaction old_term_ {};
};

using Clock = std::chrono::steady_clock;

struct Child {
    pid_t pid = -1;
    int run = -1;
    Clock::time_point start;
};

std::string formatDuration(double s) {
    const long t = long(s + 0.5);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    return buf;
}

}  // namespace

SweepOutcome executeSweep(const SweepSpec& spec, const SweepOptions& opt) {
    SweepOutcome outcome;
    const bool task_mode = opt.task >= 0;
    if (task_mode && opt.task >= int(spec.runs.size()))
        throw std::runtime_error("--task " + std::to_string(opt.task) + ": the sweep has " +
                                 std::to_string(spec.runs.size()) + " runs (0.." +
                                 std::to_string(spec.runs.size() - 1) + ")");
    ensureDirectory(opt.out + "/runs");
    std::vector<RunRecord>& records = outcome.records;
    records.resize(spec.runs.size());
    std::vector<int> queue;
    for (const SweepRun& run : spec.runs) {
        const std::string dir = runDirectory(opt.out, run.index);
        RunRecord& rec = records[size_t(run.index)];
        rec = runRecordFromJson(readJsonOrNull(dir + "/status.json"));
        const bool selected = !task_mode || run.index == opt.task;
        if (opt.resume && runResultComplete(dir, spec, run, nullptr)) {
            rec = inspectRunDirectory(dir, spec, run);
            rec.resumed = true;
            continue;
        }
        if (!selected) {
            rec = inspectRunDirectory(dir, spec, run);
            continue;
        }
        rec.status = "pending";
        rec.resumed = false;
        queue.push_back(run.index);
    }

    auto writeManifest = [&] {
        if (!task_mode)
            writeFileAtomic(opt.out + "/runs.json", sweepManifestJson(spec, records).dump(2) + "\n");
    };
    writeManifest();

    StopSignals signals;
    std::vector<Child> running;
    size_t next = 0;
    int done = 0, failed = 0;
    for (const RunRecord& r : records) done += r.finished() ? 1 : 0;
    const Clock::time_point t0 = Clock::now();
    int finished_here = 0;
    bool progress_drawn = false;

    auto finish = [&](const Child& c, int wstatus, bool interrupted) {
        const SweepRun& run = spec.runs[size_t(c.run)];
        const std::string dir = runDirectory(opt.out, run.index);
        RunRecord& rec = records[size_t(c.run)];
        rec.wall_seconds = std::chrono::duration<double>(Clock::now() - c.start).count();
        rec.exit_status = childExitStatus(wstatus);
        std::string why;
        const bool complete = runResultComplete(dir, spec, run, &why);
        if (interrupted) {
            rec.status = "interrupted";
            rec.error = "stopped by the sweep's interruption";
        } else if (complete && (rec.exit_status == 0 || rec.exit_status == 1)) {
            rec.status = rec.exit_status == 0 ? "ok" : "differs";
            rec.error = rec.exit_status == 0 ? "" : "the chip's image differs from the golden image";
        } else {
            rec.status = "failed";
            if (WIFSIGNALED(wstatus))
                rec.error = "killed by signal " + std::to_string(WTERMSIG(wstatus)) + " (" +
                            strsignal(WTERMSIG(wstatus)) + ")";
            else if (rec.exit_status == 0 || rec.exit_status == 1)
                rec.error = "exit status " + std::to_string(rec.exit_status) +
                            " but no verified result: " + why;
            else
                rec.error = "exit status " + std::to_string(rec.exit_status) +
                            (rec.exit_status == 2   ? " (bad input)"
                             : rec.exit_status == 3 ? " (simulation failed)"
                                                    : "");
        }
        rec.log_tail = rec.status == "failed" ? fileTail(dir + "/log.txt", 20) : "";
        writeFileAtomic(dir + "/status.json", toJson(rec).dump(2) + "\n");
        if (rec.finished()) ++done;
        if (rec.status == "failed") ++failed;
        if (!interrupted) ++finished_here;
        writeManifest();
    };

    auto drawProgress = [&](bool final_line) {
        if (!opt.progress) return;
        const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
        const size_t remaining = queue.size() - next + running.size();
        std::string eta = "?";
        // Runs end at the pace seen so far (the parallelism is in that pace).
        if (finished_here > 0) eta = formatDuration(elapsed / finished_here * double(remaining));
        std::fprintf(stderr, "\r\033[Ksweep: %d/%zu done, %d failed, %zu running, ETA %s", done,
                     spec.runs.size(), failed, running.size(), eta.c_str());
        if (final_line) std::fputc('\n', stderr);
        std::fflush(stderr);
        progress_drawn = true;
    };

    Clock::time_point last_draw = Clock::now() - std::chrono::seconds(1);
    while ((next < queue.size() || !running.empty())) {
        if (g_stop_signal) break;
        while (next < queue.size() && int(running.size()) < std::max(1, opt.jobs)) {
            const SweepRun& run = spec.runs[size_t(queue[next++])];
            const std::string dir = runDirectory(opt.out, run.index);
            ensureDirectory(dir);
            // Drop an earlier attempt's result, so that nothing stale counts as this one's.
            std::remove((dir + "/stats.json").c_str());
            std::remove((dir + "/status.json").c_str());
            writeFileAtomic(dir + "/run.json", runParametersJson(spec, run).dump(2) + "\n");
            RunRecord& rec = records[size_t(run.index)];
            rec.attempts += 1;
            rec.status = "running";
            writeFileAtomic(dir + "/status.json", toJson(rec).dump(2) + "\n");
            Child c;
            c.run = run.index;
            c.start = Clock::now();
            c.pid = launchRunChild(opt.executable, sweepRunArguments(spec, run), dir, "rtsim sweep");
            running.push_back(c);
            ++outcome.started;
        }
        bool reaped = false;
        for (size_t i = 0; i < running.size();) {
            if (const std::optional<int> wstatus = pollChild(running[i].pid)) {
                const Child c = running[i];
                running.erase(running.begin() + long(i));
                finish(c, *wstatus, false);
                reaped = true;
            } else {
                ++i;
            }
        }
        if (Clock::now() - last_draw > std::chrono::milliseconds(500) || reaped) {
            drawProgress(false);
            last_draw = Clock::now();
        }
        if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (g_stop_signal) {
        outcome.interrupted = true;
        for (const Child& c : running) kill(-c.pid, SIGTERM);
        const Clock::time_point deadline = Clock::now() + std::chrono::seconds(5);
        while (!running.empty()) {
            for (size_t i = 0; i < running.size();) {
                if (const std::optional<int> wstatus = pollChild(running[i].pid)) {
                    const Child c = running[i];
                    running.erase(running.begin() + long(i));
                    // A child that finished its result before the signal keeps it.
                    const bool complete = WIFEXITED(*wstatus) &&
                                          runResultComplete(runDirectory(opt.out, c.run), spec,
                                                            spec.runs[size_t(c.run)], nullptr);
                    finish(c, *wstatus, !complete);
                } else {
                    ++i;
                }
            }
            if (Clock::now() > deadline)
                for (const Child& c : running) kill(-c.pid, SIGKILL);
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        for (size_t i = next; i < queue.size(); ++i) records[size_t(queue[i])].status = "pending";
        writeManifest();
    }
    if (progress_drawn) drawProgress(true);
    if (!task_mode) writeSweepResults(opt.out, spec, records);
    return outcome;
}

}  // namespace rtsim
