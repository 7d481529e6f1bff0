// The entry of every fuzz target (fuzz/targets/<name>.cpp), listed in fuzz/targets.cpp.
#pragma once

#include <cstddef>
#include <cstdint>

#define RTSIM_FUZZ_DECLARE(name) \
    namespace rtsim::fuzz::name { int fuzzOne(const uint8_t* data, size_t size); }

RTSIM_FUZZ_DECLARE(gltf)
RTSIM_FUZZ_DECLARE(glb)
RTSIM_FUZZ_DECLARE(obj)
RTSIM_FUZZ_DECLARE(nff)
RTSIM_FUZZ_DECLARE(config_toml)
RTSIM_FUZZ_DECLARE(config_set)
RTSIM_FUZZ_DECLARE(sweep)
RTSIM_FUZZ_DECLARE(ray_trace)
RTSIM_FUZZ_DECLARE(mem_trace)
RTSIM_FUZZ_DECLARE(golden_packets)

#undef RTSIM_FUZZ_DECLARE
