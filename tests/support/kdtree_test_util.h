// Comparing two kd-trees node for node: the check of every test that says "the same tree"
// (memory-image round trip, thread counts, the kd-tree cache).
#pragma once

#include <cstring>

#include <gtest/gtest.h>

#include "scene/kdtree.h"

namespace rtsim::test {

/// Expect the same nodes (bit for bit), leaf lists and bounds.
inline void expectSameTree(const KdTree& a, const KdTree& b) {
    ASSERT_EQ(a.nodes.size(), b.nodes.size());
    EXPECT_EQ(std::memcmp(a.nodes.data(), b.nodes.data(), a.nodes.size() * sizeof(KdNode)), 0);
    EXPECT_EQ(a.tri_ids, b.tri_ids);
    EXPECT_EQ(a.bounds.lo, b.bounds.lo);
    EXPECT_EQ(a.bounds.hi, b.bounds.hi);
}

}  // namespace rtsim::test
