// `rtsim sweep SWEEP.toml [--out DIR] [--jobs N] [--dry-run] [--resume] [--task K] [--collect]
// [--slurm [--partition P] [--time T] [--array-throttle N] [--no-submit]]`: run a design-space
// sweep (sim/study/sweep_spec.h) as parallel child processes, or as a Slurm job array.
// Exit status: 0 every run completed (bit-exact or not: see results.csv's status); 1 some run
// failed (or, for --collect, is missing); 2 bad sweep file or arguments; 130 interrupted.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <thread>

#include "sim/cli/cli_commands.h"
#include "sim/util/child_process.h"
#include "sim/util/output_files.h"
#include "sim/study/sweep_executor.h"
#include "sim/study/sweep_results.h"
#include "sim/study/sweep_runs.h"
#include "sim/study/sweep_slurm.h"
#include "sim/study/sweep_spec.h"

namespace rtsim {

namespace {

namespace fs = std::filesystem;

struct SweepArgs {
    std::string file;
    std::string out;
    int jobs = 0;
    bool dry_run = false;
    bool resume = false;
    int task = -1;
    bool collect = false;
    bool slurm = false;
    std::string partition;
    std::string time;
    int array_throttle = 0;
    bool no_submit = false;
};

std::string describeRun(const SweepRun& run) {
    std::string s = run.scene.scene;
    if (run.scene.width || run.scene.height)
        s += " " + (run.scene.width ? std::to_string(run.scene.width) : std::string("-")) + "x" +
             (run.scene.height ? std::to_string(run.scene.height) : std::string("-"));
    if (!run.combination.empty()) s += "  [" + run.combination + "]";
    for (const auto& [k, v] : run.settings) s += "  " + k + "=" + v;
    return s;
}

void printDryRun(const SweepSpec& spec) {
    std::printf("sweep %s: %zu runs (cross product %llu), base %s\n", spec.path.c_str(),
                spec.runs.size(), (unsigned long long)spec.product_size,
                spec.base.empty() ? "(built-in defaults)" : spec.base.c_str());
    for (const SweepRun& run : spec.runs)
        std::printf("%04d  %s\n", run.index, describeRun(run).c_str());
}

/// Summarise the records; returns the number of failed (and missing) runs.
int printSummary(const SweepSpec& spec, const std::vector<RunRecord>& records,
                 const std::string& out) {
    int ok = 0, differs = 0, failed = 0, missing = 0, resumed = 0, other = 0;
    for (size_t i = 0; i < records.size(); ++i) {
        const RunRecord& r = records[i];
        resumed += r.resumed ? 1 : 0;
        if (r.status == "ok") {
            ++ok;
        } else if (r.status == "differs") {
            ++differs;
        } else if (r.status == "failed" || r.status == "missing") {
            (r.status == "failed" ? failed : missing) += 1;
            std::printf("run %04zu %s: %s  (%s)\n", i, r.status.c_str(), r.error.c_str(),
                        describeRun(spec.runs[i]).c_str());
        } else {
            ++other;
        }
    }
    std::printf("sweep: %zu runs: %d ok, %d differ from golden, %d failed", records.size(), ok,
                differs, failed);
    if (missing) std::printf(", %d missing", missing);
    if (other) std::printf(", %d not run", other);
    if (resumed) std::printf(" (%d resumed)", resumed);
    std::printf("; results in %s/results.csv\n", out.c_str());
    return failed + missing;
}

int submitSlurm(const SweepSpec& spec, const SweepArgs& a) {
    SlurmOptions so;
    so.executable = selfExecutable();
    so.sweep_file = spec.path;
    so.out = fs::absolute(a.out).lexically_normal().string();
    so.runs = int(spec.runs.size());
    so.partition = a.partition;
    so.time = a.time;
    so.array_throttle = a.array_throttle;
    so.resume = a.resume;
    ensureDirectory(so.out + "/slurm");
    ensureDirectory(so.out + "/runs");
    std::vector<RunRecord> records(spec.runs.size());
    writeFileAtomic(so.out + "/runs.json", sweepManifestJson(spec, records).dump(2) + "\n");
    const std::string script = so.out + "/sweep.sbatch";
    writeFileAtomic(script, slurmScript(so));
    std::printf("wrote %s (%d array tasks)\n", script.c_str(), so.runs);
    if (a.no_submit) return 0;
    const std::string sbatch = findInPath("sbatch");
    if (sbatch.empty()) {
        std::fprintf(stderr, "rtsim sweep: error: sbatch: not found in PATH (is Slurm installed?);"
                             " the script is %s\n", script.c_str());
        return 2;
    }
    if (runChild({sbatch, script}) != 0) {
        std::fprintf(stderr, "rtsim sweep: error: %s %s failed\n", sbatch.c_str(), script.c_str());
        return 1;
    }
    return 0;
}

int collect(const SweepSpec& spec, const SweepArgs& a) {
    std::vector<RunRecord> records;
    for (const SweepRun& run : spec.runs) {
        records.push_back(inspectRunDirectory(runDirectory(a.out, run.index), spec, run));
        RunRecord& r = records.back();
        if (r.status == "missing" || r.status == "failed") {
            const std::string verdict = slurmTaskVerdict(a.out + "/slurm", run.index);
            if (!verdict.empty()) r.error = verdict + (r.error.empty() ? "" : "; " + r.error);
        }
    }
    ensureDirectory(a.out);
    writeFileAtomic(a.out + "/runs.json", sweepManifestJson(spec, records).dump(2) + "\n");
    writeSweepResults(a.out, spec, records);
    return printSummary(spec, records, a.out) > 0 ? 1 : 0;
}

int runSweep(const SweepArgs& a_in) {
    SweepArgs a = a_in;
    const SweepSpec spec = loadSweepFile(a.file);
    if (a.out.empty()) a.out = "out/sweep-" + fs::path(a.file).stem().string();
    if (a.dry_run) {
        printDryRun(spec);
        return 0;
    }
    if (a.slurm) return submitSlurm(spec, a);
    if (a.collect) return collect(spec, a);
    SweepOptions o;
    o.out = a.out;
    o.jobs = a.jobs > 0 ? a.jobs : int(std::max(1u, std::thread::hardware_concurrency()));
    o.resume = a.resume;
    o.task = a.task;
    o.executable = selfExecutable();
    o.progress = isatty(2) && a.task < 0;
    const SweepOutcome res = executeSweep(spec, o);
    if (a.task >= 0) {
        const RunRecord& r = res.records[size_t(a.task)];
        std::printf("task %d: %s%s%s\n", a.task, r.status.c_str(), r.error.empty() ? "" : ": ",
                    r.error.c_str());
        if (!r.log_tail.empty()) std::fputs(r.log_tail.c_str(), stdout);
        return r.finished() ? 0 : 1;
    }
    std::printf("sweep: started %d runs\n", res.started);
    const int bad = printSummary(spec, res.records, a.out);
    if (res.interrupted) {
        std::fprintf(stderr, "rtsim sweep: interrupted; finished results are kept, continue "
                             "with --resume\n");
        return 130;
    }
    return bad > 0 ? 1 : 0;
}

}  // namespace

void registerSweepCommand(CLI::App& app, int& exit_status) {
    auto a = std::make_shared<SweepArgs>();
    CLI::App* cmd = app.add_subcommand(
        "sweep", "run a design-space sweep (a TOML sweep file) as parallel `rtsim run` "
                 "processes or a Slurm job array; exit 0 if every run completed, 1 if some "
                 "failed, 2 on a bad sweep file, 130 if interrupted");
    cmd->add_option("sweep", a->file, "the sweep file (TOML)")->required();
    cmd->add_option("--out", a->out, "the sweep's directory (default: out/sweep-NAME)");
    cmd->add_option("--jobs,-j", a->jobs, "runs in parallel (default: the number of cores)")
        ->check(CLI::Range(1, 4096));
    cmd->add_flag("--dry-run", a->dry_run, "list the runs without starting them");
    cmd->add_flag("--resume", a->resume,
                  "skip runs whose results are complete and match their configuration");
    auto* task = cmd->add_option("--task", a->task, "run only run K (a Slurm array task)")
                     ->check(CLI::NonNegativeNumber);
    auto* coll = cmd->add_flag("--collect", a->collect,
                               "gather results.csv from the run directories; list missing or "
                               "failed runs (exit 1 if any)");
    auto* slurm = cmd->add_flag("--slurm", a->slurm,
                                "write DIR/sweep.sbatch (a job array, one task per run) and "
                                "submit it with sbatch");
    cmd->add_option("--partition", a->partition, "Slurm partition")->needs(slurm);
    cmd->add_option("--time", a->time, "Slurm time limit per task (e.g. 0:10:00)")->needs(slurm);
    cmd->add_option("--array-throttle", a->array_throttle, "at most N array tasks at once")
        ->check(CLI::Range(1, 1000000))
        ->needs(slurm);
    cmd->add_flag("--no-submit", a->no_submit, "with --slurm: write the script, do not submit")
        ->needs(slurm);
    task->excludes(coll)->excludes(slurm);
    coll->excludes(slurm);
    cmd->callback([a, &exit_status] { exit_status = runSweep(*a); });
}

}  // namespace rtsim
