// The Slurm job-array script of a sweep.
#include "sim/study/sweep_slurm.h"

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

}  // namespace rtsim
