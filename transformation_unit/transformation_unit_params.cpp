// TransformationUnitConfig: the declaration of its keys to the parameter registry and the check
// of the fields the builder copies.
#include <string>

#include "rtl_model/params.h"
#include "transformation_unit/transformation_unit_config.h"

namespace rtsim::xu {

void TransformationUnitConfig::validate(const std::string& prefix) const {
    rtl::checkLineBytesField(prefix, "line_bytes", line_bytes);
    rtl::checkField(prefix, "jobs_in_flight", jobs_in_flight, 1, 1024);
}

void TransformationUnitConfig::declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                                             TransformationUnitConfig& cfg) {
    const TransformationUnitConfig def;
    const std::string p = prefix + ".";
    reg.addUInt(p + "lanes", cfg.lanes, def.lanes, 1, 64, "rays/cycle",
                "rays taken into an object's space per cycle (two-level scenes)");
    reg.addUInt(p + "latency", cfg.latency, def.latency, 1, 64, "cycles",
                "transform pipeline depth: last beat to result visible");
    reg.addBool(p + "shared", cfg.shared, def.shared,
                "share the intersection unit's issue stage (SaarCOR FPGA 2004): a transform "
                "beat takes a cycle from the IU's tests");
}

}  // namespace rtsim::xu
