// ListUnitConfig: range checks and the declaration to the parameter registry.
#include <string>

#include "rtl_model/params.h"
#include "traversal_unit/list_unit_config.h"

namespace rtsim::tu {

void ListUnitConfig::validate(const std::string& prefix) const {
    auto fail = [&](const std::string& field, const std::string& what) {
        throw rtl::ConfigError(prefix + "." + field + ": " + what);
    };
    if (requests_in_flight < 1 || requests_in_flight > 64)
        fail("requests_in_flight", "expected 1..64, got " + std::to_string(requests_in_flight));
    if (ids_per_cycle < 1 || ids_per_cycle > 16)
        fail("ids_per_cycle", "expected 1..16, got " + std::to_string(ids_per_cycle));
    if (line_bytes < 16 || line_bytes > 256 || (line_bytes & (line_bytes - 1)) != 0)
        fail("line_bytes", "expected a power of two in 16..256, got " + std::to_string(line_bytes));
    if (lists_base % 4 != 0)
        fail("lists_base", "expected a multiple of 4, got " + std::to_string(lists_base));
}

void ListUnitConfig::declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                                   ListUnitConfig& cfg) {
    const ListUnitConfig def;
    const std::string p = prefix + ".";
    reg.addUInt(p + "requests_in_flight", cfg.requests_in_flight, def.requests_in_flight, 1, 64,
                "leaves", "leaf requests held while their lists are fetched and emitted");
    reg.addUInt(p + "ids_per_cycle", cfg.ids_per_cycle, def.ids_per_cycle, 1, 16, "jobs/cycle",
                "intersection jobs emitted per cycle");
}

}  // namespace rtsim::tu
