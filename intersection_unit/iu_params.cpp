// IntersectionUnitConfig: range checks and the declaration to the parameter registry.
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "datapath/chip_formats.h"
#include "intersection_unit/iu_config.h"
#include "rtl_model/params.h"

namespace rtsim::iu {

void IntersectionUnitConfig::validate(const std::string& prefix) const {
    auto fail = [&](const std::string& field, const std::string& what) {
        throw rtl::ConfigError(prefix + "." + field + ": " + what);
    };
    if (lanes < 1 || lanes > 64) fail("lanes", "expected 1..64, got " + std::to_string(lanes));
    if (latency < 1 || latency > 64)
        fail("latency", "expected 1..64, got " + std::to_string(latency));
    if (jobs_in_flight < 1 || jobs_in_flight > 64)
        fail("jobs_in_flight", "expected 1..64, got " + std::to_string(jobs_in_flight));
    if (line_bytes < 16 || line_bytes > 256 || (line_bytes & (line_bytes - 1)) != 0)
        fail("line_bytes", "expected a power of two in 16..256, got " + std::to_string(line_bytes));
    try {
        parseChipFormat(format);
    } catch (const std::invalid_argument& e) {
        fail("format", "'" + format + "' is not accepted (" + e.what() + "); expected " +
                           kChipFormatNames);
    }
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
