// The MemoryImage: the byte-exact contents of the chip's DRAM. The chip's units read only
// these bytes (through their caches); `decode*` functions give back what was encoded.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "datapath/instance_record.h"
#include "datapath/triangle_record.h"
#include "datapath/triangle_test.h"
#include "scene/instanced_tree.h"
#include "scene/kdtree.h"
#include "scene/scene.h"

namespace rtsim {

/// Which intersection record the triangle section holds (it follows the intersection test).
enum class TriangleRecordKind : uint32_t { Vertices = 0, UnitTriangle = 1 };

/// The records the intersection test `test` reads.
inline TriangleRecordKind recordKindFor(TriangleTestKind test) {
    return test == TriangleTestKind::UnitTriangle ? TriangleRecordKind::UnitTriangle
                                                  : TriangleRecordKind::Vertices;
}

/// A contiguous region of the image.
struct MemorySection {
    /// "nodes", "lists", "triangles", ["vertices"], "shading", "materials", "textures",
    /// "framebuffer" ("vertices" only for unit-triangle records); a two-level image has
    /// "top_nodes", "top_lists" and "instances" too (buildInstancedMemoryImage)
    std::string name;
    uint64_t base = 0;   ///< byte address, aligned to kSectionAlignment
    uint64_t size = 0;   ///< bytes used (the next section starts at the next aligned address)
    uint32_t record_bytes = 0;  ///< size of one record (0 for variable-size sections)
};

struct MemoryImage {
    static constexpr uint64_t kSectionAlignment = 4096;  ///< sections start on 4 KiB pages

    std::vector<uint8_t> bytes;
    std::vector<MemorySection> sections;
    TriangleRecordKind triangle_kind = TriangleRecordKind::Vertices;
    uint32_t framebuffer_width = 0, framebuffer_height = 0;  ///< RGBA32F pixels, 16 bytes each
    /// Root cell of the kd-tree. Not stored in DRAM: the traversal unit holds it in a
    /// register (like the camera), and decodeKdTree gives it back with the nodes.
    Aabb kd_bounds;

    const MemorySection& section(const std::string& name) const;  ///< throws if absent
    /// A two-level image (buildInstancedMemoryImage: it has an "instances" section).
    bool twoLevel() const {
        for (const MemorySection& s : sections)
            if (s.name == "instances") return true;
        return false;
    }
};

/// Lay out the scene and its tree: nodes (8 B), lists (4 B ids), triangle records (48 B),
/// for TriangleRecordKind::UnitTriangle a "vertices" section (one 48-byte TriangleRecord per
/// triangle: v0, v1, v2, id, which the shading unit reads for the hit point and geometric
/// normal), shading records (64 B), materials (64 B), textures (16 B headers + RGBA8 texels)
/// and a framebuffer of width x height RGBA32F pixels, each section at an aligned address.
MemoryImage buildMemoryImage(const Scene& scene, const KdTree& tree, TriangleRecordKind kind,
                             int framebuffer_width, int framebuffer_height);

/// The two-level image of `instanced` (scene/instanced_tree.h): sections "top_nodes" and
/// "top_lists" (the top-level kd-tree; its lists hold instance indices; its root cell is
/// kd_bounds), "nodes" and "lists" (every object's tree once, one after another, child and
/// list indices absolute within the sections, list entries the object's own triangle
/// indices), "instances" (one 144-byte InstanceRecord each, datapath/instance_record.h), then
/// as in buildMemoryImage the records of every object's triangles once, object after object,
/// in object space ("triangles" with record ids the object's triangle indices, ["vertices"],
/// "shading"), "materials", "textures" and "framebuffer". The two-level chip reads it
/// (sim/chip/chip.h: a transformation unit per pipeline).
MemoryImage buildInstancedMemoryImage(const Scene& scene, const InstancedTree& instanced,
                                      TriangleRecordKind kind, int framebuffer_width,
                                      int framebuffer_height);

/// Decode the tree back from the image's node and list sections (the inverse of the layout).
KdTree decodeKdTree(const MemoryImage& image);
/// The same from the named sections (a two-level image's "top_nodes", "top_lists").
KdTree decodeKdTree(const MemoryImage& image, const std::string& nodes_name,
                    const std::string& lists_name);
/// A two-level image's instance table.
std::vector<InstanceRecord> decodeInstances(const MemoryImage& image);
/// The object tree an instance record points to, with its indices made relative again (the
/// tree buildInstancedTree built for the object).
KdTree decodeObjectTree(const MemoryImage& image, const InstanceRecord& instance);

}  // namespace rtsim
