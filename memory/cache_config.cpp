// CacheConfig's cross-key check: its geometry gives a power-of-two number of sets (every key
// is declared, with its range, in cache_params.cpp).
#include "memory/cache_config.h"

#include <string>

#include "rtl_model/params.h"

namespace rtsim::mem {

namespace {

bool isPowerOfTwo(uint64_t v) { return v != 0 && (v & (v - 1)) == 0; }

}  // namespace

void CacheConfig::validate(const std::string& prefix) const {
    // Each key's own range (and line_bytes being a power of two) is checked by the registry
    // (cache_params.cpp); here only the rule that relates keys. A zero line size or way count
    // (possible only in a config built in code) is refused here too, not divided by.
    const uint64_t bytes = uint64_t(size_kib) * 1024;
    const uint64_t per_set = uint64_t(line_bytes) * ways;
    const bool whole = per_set != 0 && bytes % per_set == 0;
    const uint64_t sets = per_set != 0 ? bytes / per_set : 0;
    if (!whole || !isPowerOfTwo(sets))
        throw rtl::ConfigError(
            prefix +
            ": size_kib * 1024 / (line_bytes * ways) must be a power-of-two number of "
            "sets, but size_kib = " +
            std::to_string(size_kib) + ", line_bytes = " + std::to_string(line_bytes) +
            ", ways = " + std::to_string(ways) + " give " + std::to_string(bytes) + " / " +
            std::to_string(per_set) + (whole ? "" : " (not a whole number)") + " = " +
            std::to_string(sets) + " sets");
}

}  // namespace rtsim::mem
