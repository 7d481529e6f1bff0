// IntersectionUnitConfig: the declaration of its keys to the parameter registry (type, default,
// unit, range, description) and the check of the field the builder copies.
#include <string>
#include <utility>
#include <vector>

#include "datapath/chip_formats.h"
#include "intersection_unit/iu_config.h"
#include "rtl_model/params.h"

namespace rtsim::iu {

void IntersectionUnitConfig::validate(const std::string& prefix) const {
    // The keys (lanes, latency, jobs_in_flight, test, format) are checked by the registry; here
    // only the field the builder copies.
    rtl::checkLineBytesField(prefix, "line_bytes", line_bytes);
}

void IntersectionUnitConfig::declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                                           IntersectionUnitConfig& cfg) {
    const IntersectionUnitConfig def;
    const std::string p = prefix + ".";
    reg.addUInt(p + "lanes", cfg.lanes, def.lanes, 1, 64, "tests/cycle",
                "ray-triangle tests started per cycle");
    reg.addUInt(p + "latency", cfg.latency, def.latency, 1, 64, "cycles",
                "test pipeline depth: last issue cycle to result visible");
    reg.addUInt(p + "jobs_in_flight", cfg.jobs_in_flight, def.jobs_in_flight, 1, 64, "jobs",
                "jobs held while waiting for their triangle record");
    reg.addEnum<TriangleTestKind>(p + "test", cfg.test, def.test,
                                  {{"watertight", TriangleTestKind::Watertight},
                                   {"moller-trumbore", TriangleTestKind::MollerTrumbore},
                                   {"unit-triangle", TriangleTestKind::UnitTriangle}},
                                  "ray-triangle test (the triangle record kind follows)");
    reg.addString(p + "format", cfg.format, def.format, kChipFormatNames,
                  "number format of the ray-triangle test (float: the chip's own datapath; "
                  "others emulated; cycle cost unchanged)",
                  [](const std::string& name) { parseChipFormat(name); });
}

}  // namespace rtsim::iu
