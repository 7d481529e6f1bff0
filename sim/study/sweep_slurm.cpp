// The Slurm job-array script of a sweep.
#include "sim/study/sweep_slurm.h"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace rtsim {

std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string slurmScript(const SlurmOptions& o) {
    std::ostringstream s;
    s << "#!/bin/bash\n";
    s << "# rtsim sweep " << o.sweep_file << ": one array task per run (" << o.runs << " runs).\n";
    s << "# Gather the results when the tasks have finished:\n";
    s << "#   " << shellQuote(o.executable) << " sweep " << shellQuote(o.sweep_file) << " --out "
      << shellQuote(o.out) << " --collect\n";
    s << "#SBATCH --job-name=rtsim-sweep\n";
    s << "#SBATCH --array=0-" << (o.runs - 1);
    if (o.array_throttle > 0) s << "%" << o.array_throttle;
    s << "\n";
    s << "#SBATCH --ntasks=1\n";
    s << "#SBATCH --cpus-per-task=1\n";
    s << "#SBATCH --output=" << o.out << "/slurm/%A_%a.out\n";
    if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
    if (!o.time.empty()) s << "#SBATCH --time=" << o.time << "\n";
    s << "set -euo pipefail\n";
    s << "export SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1\n";
    s << "exec " << shellQuote(o.executable) << " sweep " << shellQuote(o.sweep_file)
      << " --out " << shellQuote(o.out) << " --task \"$SLURM_ARRAY_TASK_ID\""
      << (o.resume ? " --resume" : "") << "\n";
    return s.str();
}

std::string slurmTaskVerdict(const std::string& slurm_dir, int task) {
    namespace fs = std::filesystem;
    const std::string suffix = "_" + std::to_string(task) + ".out";
    fs::path newest;
    fs::file_time_type newest_time{};
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(slurm_dir, ec)) {
        const std::string name = e.path().filename().string();
        if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
            continue;
        const auto t = fs::last_write_time(e.path(), ec);
        if (!ec && (newest.empty() || t > newest_time)) newest = e.path(), newest_time = t;
    }
    if (newest.empty()) return "";
    // slurmstepd's lines: "slurmstepd: error: *** JOB 12 ON host CANCELLED AT <time> DUE TO
    // TIME LIMIT ***", "... CANCELLED AT <time> ***" (scancel), "Detected 1 oom-kill event(s)".
    std::ifstream in(newest);
    std::string line, verdict;
    while (std::getline(in, line)) {
        if (line.find("slurmstepd") == std::string::npos) continue;
        if (line.find("DUE TO TIME LIMIT") != std::string::npos) verdict = "cancelled by Slurm (time limit)";
        else if (line.find("CANCELLED AT") != std::string::npos && verdict.empty()) verdict = "cancelled by Slurm";
        else if (line.find("oom-kill") != std::string::npos) verdict = "killed by Slurm (out of memory)";
    }
    return verdict;
}

}  // namespace rtsim
