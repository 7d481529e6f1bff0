// Fuzz target 'config_toml': a chip configuration file, as `--config FILE` reads it: parsed,
// every key set through the registry, the cross-key rules validated.
#include "fuzz/fuzz_support.h"
#include "fuzz/targets/targets.h"
#include "sim/config/chip_config.h"

namespace rtsim::fuzz::config_toml {

int fuzzOne(const uint8_t* data, size_t size) {
    const std::string path = writeScratch({{"chip.toml", std::string(reinterpret_cast<const char*>(data), size)}});
    expectAcceptedOrRefused([&] {
        ConfiguredChip c;
        configureChip(c, path, {});
    });
    return 0;
}

}  // namespace rtsim::fuzz::config_toml
