// Fuzz target 'config_set': `--set KEY=VALUE` strings (one per line of the input) applied over
// the built-in defaults and validated, as `rtsim run --set ...` applies them.
#include <string>
#include <vector>

#include "fuzz/fuzz_support.h"
#include "fuzz/targets/targets.h"
#include "sim/config/chip_config.h"

namespace rtsim::fuzz::config_set {

int fuzzOne(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    std::vector<std::string> sets;
    size_t pos = 0;
    while (pos <= text.size()) {
        const size_t eol = text.find('\n', pos);
        sets.push_back(text.substr(pos, eol == std::string::npos ? std::string::npos : eol - pos));
        if (eol == std::string::npos) break;
        pos = eol + 1;
    }
    expectAcceptedOrRefused([&] {
        ConfiguredChip c;
        configureChip(c, "", sets);
    });
    return 0;
}

}  // namespace rtsim::fuzz::config_set
