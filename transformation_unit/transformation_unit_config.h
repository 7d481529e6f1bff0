// The configuration of the transformation unit (XU) of two-level scenes: how many rays it
// transforms per cycle, how deep its pipeline is, and whether it has a datapath of its own or
// shares the intersection unit's issue stage (the SaarCOR FPGA prototype's reuse of one
// transformation datapath for rays and triangle tests). Fields with a parameter key are
// declared by TransformationUnitConfig::declareParams; the others the chip builder copies.
#pragma once

#include <cstdint>
#include <string>

namespace rtsim::rtl {
class ParamRegistry;
}

namespace rtsim::xu {

struct TransformationUnitConfig {
    /// Rays transformed per cycle (beat).
    uint32_t lanes = 4;
    /// Cycles of the transform pipeline, from a job's last beat to its result being visible.
    uint32_t latency = 4;
    /// Share the intersection unit's issue stage: a beat of this unit takes a cycle in which
    /// the pipeline's IU issues no test (rtl_model/shared_issue.h).
    bool shared = false;
    /// Jobs held at once (one per traversal thread). Not a key: the builder copies
    /// traversal.threads.
    uint32_t jobs_in_flight = 4;
    /// Line size of the cache the unit reads through (the node cache), bytes; instance
    /// records are split at its boundaries. Not a key: copied by the builder.
    uint32_t line_bytes = 64;
    /// Byte addresses of the memory image's "top_lists" and "instances" sections. Not keys:
    /// copied by the builder.
    uint64_t top_lists_base = 0;
    uint64_t instances_base = 0;
    /// Instances in the table (an index read beyond it is a corrupt image). Copied.
    uint32_t instance_count = 0;
    /// Added to every memory request's tag (and taken off the responses'): the chip sets
    /// kTagBase so that the port the XU shares with the TU tells their responses apart.
    uint32_t tag_base = 0;
    static constexpr uint32_t kTagBase = 1u << 31;

    /// Checks the fields that are not keys of their own: throws rtl::ConfigError naming
    /// `prefix` and the field.
    void validate(const std::string& prefix) const;

    /// Declare lanes, latency and shared under `prefix` (e.g. "transformation"), bound to the
    /// fields of `cfg`, which receive their defaults now.
    static void declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                              TransformationUnitConfig& cfg);
};

}  // namespace rtsim::xu
