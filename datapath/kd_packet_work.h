// The work of a packet traversal (datapath/kd_traversal_packet.h) as the hot loop counts it:
// per group of four lanes and per set of active lanes in the group, turned into each lane's
// TraversalCounters at the end. Its own header so that a translation unit compiled for
// another instruction set (golden/tracer_packets_avx2.cpp) includes it before switching.
#pragma once

#include <cstdint>
#include <vector>

#include "datapath/ray.h"
#include "datapath/traversal_counters.h"

namespace rtsim {

/// One node a packet traversal visited (KdPacketWork::visits): which lanes took it, and at a
/// leaf how many triangles the packet tested there. A record of the walk from which the
/// lock-step work of a wider packet of the same rays follows (golden/packet_footprint.h): such
/// a packet visits a node when any of its rays does.
struct KdNodeVisit {
    /// The node's index; kAloneWork: not a node but the work of a ray whose walk has no such
    /// record (the two-level form, emulated formats), `tests` of it (TraversalCounters::work),
    /// which no wider packet shares.
    uint32_t node = 0;
    uint32_t lanes = 0;  ///< the lanes that visited it
    uint32_t tests = 0;  ///< at a leaf: the triangles tested (0 at an inner node)
    bool leaf = false;   ///< a leaf (else an inner node: one traversal step)
};
/// KdNodeVisit::node of a record of a ray's work without its walk.
inline constexpr uint32_t kAloneWork = 0xffffffffu;

/// The work of a packet traversal of G groups of four lanes, counted per group and per set of
/// active lanes in the group (index: the group's 4-bit mask), so the hot loop increments one
/// counter per group and step, leaf or test; addTo turns the counts into each lane's
/// TraversalCounters.
template <int G>
struct KdPacketWork {
    uint32_t steps[G][16] = {};
    uint32_t leaves[G][16] = {};
    uint32_t tests[G][16] = {};
    /// When not null (and the work counted), each node the packet visits is appended, in the
    /// order visited.
    std::vector<KdNodeVisit>* visits = nullptr;

    /// Count one step (leaf, test) of the lanes `active` in `counts`.
    static RTSIM_FORCE_INLINE void count(uint32_t (&counts)[G][16], uint32_t active) {
        for (int g = 0; g < G; ++g) ++counts[g][(active >> (4 * g)) & 15u];
    }
    /// Count `n` tests of the lanes `active`.
    RTSIM_FORCE_INLINE void countTests(uint32_t active, uint32_t n) {
        for (int g = 0; g < G; ++g) tests[g][(active >> (4 * g)) & 15u] += n;
    }
    /// Add the packet's own work to `c`: each step, leaf and test once, however many lanes
    /// took it (every count is made for each group, group 0's mask 0 included, so group 0's
    /// counts over all masks are the packet's).
    void addPacketTo(TraversalCounters& c) const {
        for (unsigned m = 0; m < 16; ++m) {
            c.traversal_steps += steps[0][m];
            c.leaves_visited += leaves[0][m];
            c.intersection_tests += tests[0][m];
        }
    }
    /// Add lane l's work to counters[l] for each lane l set in `lanes`.
    void addTo(TraversalCounters* counters, uint32_t lanes) const {
        for (int l = 0; l < 4 * G; ++l) {
            if (!(lanes >> l & 1u)) continue;
            const int g = l / 4, bit = l % 4;
            TraversalCounters& c = counters[l];
            for (unsigned m = 1; m < 16; ++m) {
                if (!(m >> bit & 1u)) continue;
                c.traversal_steps += steps[g][m];
                c.leaves_visited += leaves[g][m];
                c.intersection_tests += tests[g][m];
            }
        }
    }
};

}  // namespace rtsim
