// Validation of a CacheConfig (declareParams lives in cache_params.cpp).
#include "memory/cache_config.h"

#include <string>

#include "rtl_model/params.h"

namespace rtsim::mem {

namespace {

bool isPowerOfTwo(uint64_t v) { return v != 0 && (v & (v - 1)) == 0; }

void checkRange(const std::string& prefix, const char* field, uint64_t value, uint64_t lo,
                uint64_t hi) {
    if (value < lo || value > hi)
        throw rtl::ConfigError(prefix + "." + field + " = " + std::to_string(value) +
                               ": expected " + std::to_string(lo) + " .. " + std::to_string(hi));
}

}  // namespace

void CacheConfig::validate(const std::string& prefix) const {
    checkRange(prefix, "size_kib", size_kib, 1, 65536);
    checkRange(prefix, "line_bytes", line_bytes, 16, 256);
    if (!isPowerOfTwo(line_bytes))
        throw rtl::ConfigError(prefix + ".line_bytes = " + std::to_string(line_bytes) +
                               ": expected a power of two (16, 32, 64, 128 or 256)");
    checkRange(prefix, "ways", ways, 1, 64);
    checkRange(prefix, "hit_latency", hit_latency, 1, 64);
    checkRange(prefix, "mshrs", mshrs, 0, 64);
    checkRange(prefix, "mshr_targets", mshr_targets, 1, 64);
    checkRange(prefix, "ports", ports, 1, 8);
    const uint64_t bytes = uint64_t(size_kib) * 1024;
    const uint64_t per_set = uint64_t(line_bytes) * ways;
    if (bytes % per_set != 0 || !isPowerOfTwo(bytes / per_set))
        throw rtl::ConfigError(
            prefix + ": size_kib * 1024 / (line_bytes * ways) must be a power-of-two number of "
                     "sets, but size_kib = " +
            std::to_string(size_kib) + ", line_bytes = " + std::to_string(line_bytes) +
            ", ways = " + std::to_string(ways) + " give " + std::to_string(bytes) + " / " +
            std::to_string(per_set) + (bytes % per_set ? " (not a whole number)" : "") +
            " = " + std::to_string(bytes / per_set) + " sets");
}

}  // namespace rtsim::mem
