// The configuration of the list unit: how many leaf requests it fetches at once, how many
// intersection jobs it emits per cycle, and where the triangle-id lists lie. Fields with a
// parameter key are declared to the registry by ListUnitConfig::declareParams, the one place of
// their range, unit and description; their defaults are the initialisers here.
#pragma once

#include <cstdint>
#include <string>

namespace rtsim::rtl {
class ParamRegistry;
}

namespace rtsim::tu {

struct ListUnitConfig {
    /// Leaf requests held at once (fetching their lists or emitting their jobs).
    uint32_t requests_in_flight = 8;
    /// Intersection jobs pushed per cycle at most. The job channel needs a depth of at least
    /// 2 * ids_per_cycle to sustain it (rtl_model/channel.h).
    uint32_t ids_per_cycle = 1;
    /// Line size of the list cache in bytes; a power of two, 16 .. 256. List reads are split
    /// at its line boundaries. Not a parameter of its own: the builder copies the list cache's
    /// line_bytes.
    uint32_t line_bytes = 64;
    /// Byte address of the "lists" section of the memory image (entry i, a little-endian
    /// 4-byte triangle id, at lists_base + 4 * i); a multiple of 4. Not a parameter: the
    /// builder copies it from the memory image.
    uint64_t lists_base = 0;

    /// Checks the fields that are not keys of their own (line_bytes, lists_base; the registry
    /// checks the keys): throws rtl::ConfigError naming `prefix` and the field.
    void validate(const std::string& prefix) const;

    /// Declare requests_in_flight and ids_per_cycle under `prefix` (e.g. "lu") to the
    /// registry, bound to the fields of `cfg`, which receive their defaults now.
    static void declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                              ListUnitConfig& cfg);
};

}  // namespace rtsim::tu
