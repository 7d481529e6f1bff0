// The configuration of the traversal unit: packets in flight (threads), stack depth, the
// timing of a traversal step, and where the kd-tree lies. Fields with a parameter key are
// declared to the registry by TraversalUnitConfig::declareParams, the one place of their range,
// unit and description (`rtsim config --explain`); their defaults are the initialisers here.
#pragma once

#include <cstdint>
#include <string>

#include "datapath/aabb.h"

namespace rtsim::rtl {
class ParamRegistry;
}

namespace rtsim::tu {

struct TraversalUnitConfig {
    /// Packets traversed at once (threads, interleaved so that one thread's node miss does not
    /// stall the others).
    uint32_t threads = 8;
    /// Entries of each thread's traversal stack (one entry = a deferred node with its lane
    /// mask and the lanes' intervals). A push onto a full stack ends the run with a reported
    /// rtl::StackOverflow, never silently.
    uint32_t stack_depth = 32;
    /// Cycles of one traversal step: from the cycle a thread's node is available to the cycle
    /// its next node request (or leaf request, or stack pop) is issued. The step datapath is
    /// pipelined: it starts one thread's step per cycle.
    uint32_t step_latency = 2;
    /// Rays per packet (lanes); 1 .. 64. Not a parameter of its own: the builder copies
    /// packet.rays.
    uint32_t lanes = 64;
    /// Line size of the node cache in bytes; a power of two, 16 .. 256. Not a parameter: the
    /// builder copies the node cache's line_bytes.
    uint32_t line_bytes = 64;
    /// Byte address of the "nodes" section (node i, 8 bytes, at nodes_base + 8 * i); a
    /// multiple of 8, so that a node never crosses a line. Not a parameter: the builder copies
    /// it from the memory image.
    uint64_t nodes_base = 0;
    /// The kd-tree's root cell, held in a register like the camera. Not a parameter: the
    /// builder copies MemoryImage::kd_bounds.
    Aabb root_bounds;
    /// Two-level scene (not a key: the builder sets it for a two-level memory image): the
    /// walk starts in the top-level tree at top_nodes_base (root cell root_bounds), whose
    /// leaves list instances entered through the transformation unit; objects' nodes lie at
    /// nodes_base.
    bool two_level = false;
    uint64_t top_nodes_base = 0;  ///< "top_nodes" section (two_level)
    /// Number format of the per-lane traversal datapath (key traversal.format): "float", the
    /// chip's own float datapath, or a NumberFormat name a float holds exactly
    /// (datapath/chip_formats.h), computed by the golden model's format emulation with
    /// conservative intervals. The cycle cost of a step does not change with it.
    std::string format = "float";
    /// Number format of the intersection unit's test, which decides the traversal slack of a
    /// format traversal (traversalSlackFor). Not a parameter of its own: the builder copies
    /// intersection.format.
    std::string intersection_format = "float";

    /// Checks the fields that are not keys of their own (lanes, line_bytes, nodes_base; the
    /// registry checks the keys): throws rtl::ConfigError naming `prefix` and the field.
    void validate(const std::string& prefix) const;

    /// Declare threads, stack_depth, step_latency and format under `prefix` (e.g. "traversal"),
    /// bound to the fields of `cfg`, which receive their defaults now.
    static void declareParams(rtl::ParamRegistry& reg, const std::string& prefix,
                              TraversalUnitConfig& cfg);
};

}  // namespace rtsim::tu
