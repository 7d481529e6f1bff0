// The configuration of the intersection unit: how many ray-triangle tests it starts per cycle,
// how deep its test pipeline is, how many jobs may wait for their triangle records, which test
// it applies, and where the triangle records lie. Fields with a parameter key are declared to
// the registry by IntersectionUnitConfig::declareParams, the one place of their range, unit and
// description; their defaults are the initialisers here.
#pragma once

#include <cstdint>
#include <string>

#include "datapath/triangle_test.h"

namespace rtsim::rtl {
class ParamRegistry;
}

namespace rtsim::iu {

struct IntersectionUnitConfig {
    /// Ray-triangle tests started per cycle (the test pipelines).
    uint32_t lanes = 4;
    /// Cycles of the test pipeline, from a job's last issue cycle to its result being visible
    /// on the result channel.
    uint32_t latency = 8;
    /// Jobs held while they wait for their triangle record (and while they issue).
    uint32_t jobs_in_flight = 8;
    /// Ray-triangle test: watertight | moller-trumbore | unit-triangle. The record kind of the
    /// triangle section follows: TriangleRecord (vertices) for the first two,
    /// UnitTriangleRecord for unit-triangle; both are 48 bytes.
    TriangleTestKind test = TriangleTestKind::Watertight;
    /// Number format of the ray-triangle test (key intersection.format): "float", the chip's
    /// own float datapath, or a NumberFormat name (datapath/chip_formats.h), computed by the
    /// golden model's format emulation (datapath/intersect_triangle_format.h). The cycle cost
    /// of a test does not change with it.
    std::string format = "float";
    /// Line size of the triangle cache in bytes; a power of two, 16 .. 256. Records are split
    /// at its line boundaries. Not a parameter of its own: the builder copies the triangle
    /// cache's line_bytes.
    uint32_t line_bytes = 64;
    /// Byte address of the triangle section of the memory image (record i at
    /// triangles_base + 48 * i); any address. Not a parameter: the builder copies it from the
    /// memory image's "triangles" section.
    uint64_t triangles_base = 0;

    /// Checks the field that is not a key of its own (line_bytes; the registry checks the
    /// keys): throws rtl::ConfigError naming `prefix` and the field.
    void validate(const std::string& prefix) const;

    /// Declare lanes, latency, jobs_in_flight, test and format under `prefix` (e.g. "iu") to the
    /// registry, bound to the fields of `cfg`, which receive their defaults now.
    static void declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                              IntersectionUnitConfig& cfg);
};

}  // namespace rtsim::iu
