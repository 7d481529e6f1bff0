// Fuzz target 'ray_trace': a ray-trace file read and checked as `rtsim replay` reads it.
#include "fuzz/fuzz_support.h"
#include "fuzz/targets/targets.h"
#include "traces/ray_trace.h"

namespace rtsim::fuzz::ray_trace {

int fuzzOne(const uint8_t* data, size_t size) {
    const std::string path = writeScratch({{"rays.rtrt", std::string(reinterpret_cast<const char*>(data), size)}});
    expectAcceptedOrRefused([&] { (void)traces::readRayTrace(path); });
    return 0;
}

}  // namespace rtsim::fuzz::ray_trace
