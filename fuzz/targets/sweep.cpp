// Fuzz target 'sweep': a sweep file parsed, expanded (axes, zips, deltas, sampling) and
// validated, each run's configuration checked, as `rtsim sweep` does before it launches runs.
#include "fuzz/fuzz_support.h"
#include "fuzz/targets/targets.h"
#include "sim/study/sweep_spec.h"

namespace rtsim::fuzz::sweep {

int fuzzOne(const uint8_t* data, size_t size) {
    const std::string path = writeScratch({{"sweep.toml", std::string(reinterpret_cast<const char*>(data), size)}});
    expectAcceptedOrRefused([&] {
        const SweepSpec spec = loadSweepFile(path);
        for (const SweepRun& run : spec.runs) (void)sweepRunArguments(spec, run);
    });
    return 0;
}

}  // namespace rtsim::fuzz::sweep
