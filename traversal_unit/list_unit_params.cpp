// ListUnitConfig: the declaration of its keys to the parameter registry (type, default, unit,
// range, description) and the checks of the fields the builder copies.
#include <string>

#include "rtl_model/params.h"
#include "traversal_unit/list_unit_config.h"

namespace rtsim::tu {

void ListUnitConfig::validate(const std::string& prefix) const {
    // The keys (requests_in_flight, ids_per_cycle) are checked by the registry; here only the
    // fields the builder copies.
    rtl::checkLineBytesField(prefix, "line_bytes", line_bytes);
    if (lists_base % 4 != 0)
        rtl::throwFieldError(prefix, "lists_base",
                             "expected a multiple of 4, got " + std::to_string(lists_base));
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
