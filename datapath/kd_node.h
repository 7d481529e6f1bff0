// The chip's 8-byte kd-tree node (RTRT / SaarCOR format).
//
//   word0 bits 1..0 : 0, 1, 2 = inner node splitting x, y, z;  3 = leaf
//   word0 bits 31..2: inner: index of the left child (the right child is index + 1)
//                     leaf : number of triangles in the leaf
//   word1           : inner: split position (IEEE-754 binary32 bits)
//                     leaf : index of the leaf's first entry in the triangle-id list
//
// A node's byte address is nodes_base + 8 * index; a list entry's is lists_base + 4 * index.
#pragma once

#include <cstdint>
#include <cstring>

namespace rtsim {

inline constexpr uint32_t kKdLeafTag = 3u;
inline constexpr uint32_t kKdMaxPayload = (1u << 30) - 1u;  ///< largest child index / count

/// One encoded kd-tree node: exactly 8 bytes, little-endian in the memory image.
struct KdNode {
    uint32_t word0 = kKdLeafTag;  ///< tag and child index / triangle count
    uint32_t word1 = 0;           ///< split position bits / first list entry

    bool isLeaf() const { return (word0 & 3u) == kKdLeafTag; }
    int axis() const { return int(word0 & 3u); }
    uint32_t leftChild() const { return word0 >> 2; }
    uint32_t triangleCount() const { return word0 >> 2; }
    uint32_t firstTriangle() const { return word1; }
    float split() const {
        float f;
        std::memcpy(&f, &word1, 4);
        return f;
    }

    static KdNode makeInner(int axis, float split, uint32_t left_child) {
        KdNode n;
        n.word0 = (left_child << 2) | uint32_t(axis);
        std::memcpy(&n.word1, &split, 4);
        return n;
    }
    static KdNode makeLeaf(uint32_t count, uint32_t first) {
        KdNode n;
        n.word0 = (count << 2) | kKdLeafTag;
        n.word1 = first;
        return n;
    }
};
static_assert(sizeof(KdNode) == 8, "kd-tree nodes are 8 bytes");

/// Decode a node from 8 bytes of the memory image.
inline KdNode decodeKdNode(const uint8_t* bytes) {
    KdNode n;
    std::memcpy(&n.word0, bytes, 4);
    std::memcpy(&n.word1, bytes + 4, 4);
    return n;
}

inline void encodeKdNode(const KdNode& n, uint8_t* bytes) {
    std::memcpy(bytes, &n.word0, 4);
    std::memcpy(bytes + 4, &n.word1, 4);
}

}  // namespace rtsim
