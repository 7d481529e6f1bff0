// Layout of the chip's DRAM contents: one section per kind of record, each on its own 4 KiB
// page boundary, records little-endian exactly as datapath/ decodes them.
#include "scene/memory_image.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "datapath/instance_record.h"
#include "datapath/triangle_record_build.h"

namespace rtsim {

namespace {

uint64_t alignUp(uint64_t v, uint64_t a) { return (v + a - 1) / a * a; }

/// Texel blocks inside the texture section start on 64-byte boundaries (one cache line), so
/// no texture's first line is shared with another texture.
constexpr uint64_t kTexelAlignment = 64;

MaterialRecord makeMaterialRecord(const Material& m) {
    MaterialRecord r{};
    r.diffuse = m.diffuse;
    r.specular = m.specular;
    r.emission = m.emission;
    r.shininess = m.shininess;
    r.reflectivity = m.reflectivity;
    r.transmission = m.transmission;
    r.ior = m.ior;
    r.diffuse_texture = m.diffuse_texture;
    r.pad[0] = r.pad[1] = 0;
    return r;
}

ShadingRecord makeShadingRecord(const Triangle& t) {
    ShadingRecord r{};
    r.n0 = t.n[0];
    r.n1 = t.n[1];
    r.n2 = t.n[2];
    r.uv0 = t.uv[0];
    r.uv1 = t.uv[1];
    r.uv2 = t.uv[2];
    r.material = t.material;
    return r;
}

}  // namespace

const MemorySection& MemoryImage::section(const std::string& name) const {
    for (const MemorySection& s : sections)
        if (s.name == name) return s;
    throw std::runtime_error("memory image: no section named '" + name + "'");
}

namespace {

/// What an image holds before its triangle records: kd-trees (each a nodes and a lists
/// section) and raw sections, in the order listed (trees first).
struct ImagePlan {
    struct Tree {
        const char* nodes_name;
        const char* lists_name;
        std::vector<KdNode> nodes;
        std::vector<uint32_t> lists;
    };
    struct Raw {
        const char* name;
        std::vector<uint8_t> bytes;
        uint32_t record_bytes;
    };
    std::vector<Tree> trees;
    std::vector<Raw> raw;
    /// The triangles whose records the image holds, in record order, and each record's id.
    const std::vector<Triangle>* triangles = nullptr;
    std::vector<uint32_t> record_ids;
};

/// Lay out `plan`, the records of its triangles (intersection, vertices for unit-triangle
/// records, shading), the scene's materials and textures and a framebuffer, each section on
/// its own page, and write every byte.
MemoryImage layoutImage(const Scene& scene, const ImagePlan& plan, TriangleRecordKind kind,
                        int framebuffer_width, int framebuffer_height) {
    if (framebuffer_width < 0 || framebuffer_height < 0)
        throw std::runtime_error("memory image: framebuffer size " +
                                 std::to_string(framebuffer_width) + "x" +
                                 std::to_string(framebuffer_height) + " must not be negative");
    MemoryImage img;
    img.triangle_kind = kind;
    img.framebuffer_width = uint32_t(framebuffer_width);
    img.framebuffer_height = uint32_t(framebuffer_height);

    // Texture section size: headers, then each texture's texels at an aligned offset.
    const size_t n_tex = scene.textures.size();
    std::vector<uint64_t> texel_offsets(n_tex);
    uint64_t tex_size = n_tex * sizeof(TextureRecord);
    for (size_t i = 0; i < n_tex; ++i) {
        const Texture& t = scene.textures[i];
        const uint64_t texels = uint64_t(std::max(t.width, 0)) * uint64_t(std::max(t.height, 0));
        if (t.width <= 0 || t.height <= 0 || t.rgba8.size() != texels * 4)
            throw std::runtime_error("memory image: texture " + std::to_string(i) + " '" +
                                     t.name + "' has " + std::to_string(t.rgba8.size()) +
                                     " bytes, expected width*height*4 with " +
                                     std::to_string(t.width) + "x" + std::to_string(t.height));
        tex_size = alignUp(tex_size, kTexelAlignment);
        texel_offsets[i] = tex_size;
        tex_size += texels * 4;
        if (tex_size > 0xFFFFFFFFull)
            throw std::runtime_error("memory image: texture section exceeds 4 GiB");
    }

    const std::vector<Triangle>& triangles = *plan.triangles;
    const size_t n_tri = triangles.size();
    struct Section {
        const char* name;
        uint64_t size;
        uint32_t record_bytes;
    };
    std::vector<Section> sections;
    for (const ImagePlan::Tree& t : plan.trees) {
        sections.push_back({t.nodes_name, t.nodes.size() * sizeof(KdNode), uint32_t(sizeof(KdNode))});
        sections.push_back({t.lists_name, t.lists.size() * 4ull, 4u});
    }
    for (const ImagePlan::Raw& r : plan.raw) sections.push_back({r.name, r.bytes.size(), r.record_bytes});
    sections.push_back({"triangles", n_tri * uint64_t(kTriangleRecordBytes), kTriangleRecordBytes});
    // Unit-triangle records do not hold the vertices the shading unit needs (hit point,
    // geometric normal): they get a "vertices" section of 48-byte TriangleRecords after them.
    const bool vertex_section = kind == TriangleRecordKind::UnitTriangle;
    if (vertex_section)
        sections.push_back({"vertices", n_tri * uint64_t(sizeof(TriangleRecord)),
                            uint32_t(sizeof(TriangleRecord))});
    sections.push_back({"shading", n_tri * sizeof(ShadingRecord), uint32_t(sizeof(ShadingRecord))});
    sections.push_back({"materials", scene.materials.size() * sizeof(MaterialRecord),
                        uint32_t(sizeof(MaterialRecord))});
    sections.push_back({"textures", tex_size, 0u});
    sections.push_back(
        {"framebuffer", uint64_t(framebuffer_width) * uint64_t(framebuffer_height) * 16ull, 16u});
    uint64_t addr = 0;
    for (const Section& p : sections) {
        MemorySection s;
        s.name = p.name;
        s.base = addr;
        s.size = p.size;
        s.record_bytes = p.record_bytes;
        img.sections.push_back(s);
        // An empty section still owns a page, so every section has its own address.
        addr = alignUp(addr + std::max<uint64_t>(p.size, 1), MemoryImage::kSectionAlignment);
    }
    img.bytes.assign(addr, 0);
    uint8_t* mem = img.bytes.data();

    for (const ImagePlan::Tree& t : plan.trees) {
        const MemorySection& nodes = img.section(t.nodes_name);
        for (size_t i = 0; i < t.nodes.size(); ++i)
            encodeKdNode(t.nodes[i], mem + nodes.base + 8 * i);
        const MemorySection& lists = img.section(t.lists_name);
        for (size_t i = 0; i < t.lists.size(); ++i)
            encodeRecord(t.lists[i], mem + lists.base + 4 * i);
    }
    for (const ImagePlan::Raw& r : plan.raw)
        std::copy(r.bytes.begin(), r.bytes.end(), mem + img.section(r.name).base);

    const MemorySection& tris = img.section("triangles");
    const MemorySection& shading = img.section("shading");
    for (size_t i = 0; i < n_tri; ++i) {
        const Triangle& t = triangles[i];
        const uint32_t id = plan.record_ids[i];
        uint8_t* rec = mem + tris.base + uint64_t(kTriangleRecordBytes) * i;
        if (kind == TriangleRecordKind::Vertices) {
            encodeRecord(makeTriangleRecord(t.p[0], t.p[1], t.p[2], id), rec);
        } else {
            encodeRecord(makeUnitTriangleRecord(t.p[0], t.p[1], t.p[2]), rec);
            encodeRecord(makeTriangleRecord(t.p[0], t.p[1], t.p[2], id),
                         mem + img.section("vertices").base + sizeof(TriangleRecord) * i);
        }
        encodeRecord(makeShadingRecord(t), mem + shading.base + sizeof(ShadingRecord) * i);
    }

    const MemorySection& materials = img.section("materials");
    for (size_t i = 0; i < scene.materials.size(); ++i)
        encodeRecord(makeMaterialRecord(scene.materials[i]),
                     mem + materials.base + sizeof(MaterialRecord) * i);

    const MemorySection& textures = img.section("textures");
    for (size_t i = 0; i < n_tex; ++i) {
        const Texture& t = scene.textures[i];
        TextureRecord r{};
        r.width = uint32_t(t.width);
        r.height = uint32_t(t.height);
        r.texel_offset = uint32_t(texel_offsets[i]);
        r.pad = 0;
        encodeRecord(r, mem + textures.base + sizeof(TextureRecord) * i);
        std::copy(t.rgba8.begin(), t.rgba8.end(), mem + textures.base + texel_offsets[i]);
    }
    // The framebuffer starts cleared (all zero bytes: RGBA 0.0f).
    return img;
}

/// Throws unless every list entry of `tree` indexes one of `count` primitives.
void checkLists(const KdTree& tree, size_t count, const char* what) {
    for (uint32_t id : tree.tri_ids)
        if (id >= count)
            throw std::runtime_error(std::string("memory image: ") + what + " references " +
                                     std::to_string(id) + " but there are " +
                                     std::to_string(count));
}

}  // namespace

MemoryImage buildMemoryImage(const Scene& scene, const KdTree& tree, TriangleRecordKind kind,
                             int framebuffer_width, int framebuffer_height) {
    checkLists(tree, scene.triangles.size(), "the kd-tree");
    ImagePlan plan;
    plan.trees.push_back({"nodes", "lists", tree.nodes, tree.tri_ids});
    plan.triangles = &scene.triangles;
    plan.record_ids.resize(scene.triangles.size());
    for (size_t i = 0; i < plan.record_ids.size(); ++i) plan.record_ids[i] = uint32_t(i);
    MemoryImage img = layoutImage(scene, plan, kind, framebuffer_width, framebuffer_height);
    img.kd_bounds = tree.bounds;
    return img;
}

MemoryImage buildInstancedMemoryImage(const Scene& scene, const InstancedTree& it,
                                      TriangleRecordKind kind, int framebuffer_width,
                                      int framebuffer_height) {
    checkLists(it.top, it.instances.size(), "the top-level tree");
    ImagePlan plan;
    plan.trees.push_back({"top_nodes", "top_lists", it.top.nodes, it.top.tri_ids});
    // Every object's nodes, lists and records once, one after the other; child and list
    // indices made absolute within the sections.
    ImagePlan::Tree objects{"nodes", "lists", {}, {}};
    std::vector<Triangle> records;
    std::vector<uint32_t> node_base, list_base, record_base;
    for (size_t k = 0; k < it.objects.size(); ++k) {
        const KdTree& t = it.objects[k];
        const std::vector<Triangle>& tris = *it.object_triangles[k];
        checkLists(t, tris.size(), "an object's kd-tree");
        node_base.push_back(uint32_t(objects.nodes.size()));
        list_base.push_back(uint32_t(objects.lists.size()));
        record_base.push_back(uint32_t(records.size()));
        for (const KdNode& n : t.nodes)
            objects.nodes.push_back(
                n.isLeaf() ? KdNode::makeLeaf(n.triangleCount(), n.firstTriangle() + list_base.back())
                           : KdNode::makeInner(n.axis(), n.split(), n.leftChild() + node_base.back()));
        objects.lists.insert(objects.lists.end(), t.tri_ids.begin(), t.tri_ids.end());
        records.insert(records.end(), tris.begin(), tris.end());
        for (size_t i = 0; i < tris.size(); ++i) plan.record_ids.push_back(uint32_t(i));
    }
    if (objects.nodes.size() > kKdMaxPayload || objects.lists.size() > 0xFFFFFFFFull)
        throw std::runtime_error("memory image: the objects' trees exceed the node format");
    plan.trees.push_back(std::move(objects));
    ImagePlan::Raw table{"instances", std::vector<uint8_t>(it.instances.size() * sizeof(InstanceRecord)),
                         uint32_t(sizeof(InstanceRecord))};
    for (size_t i = 0; i < it.instances.size(); ++i) {
        const SceneInstance& in = it.instances[i];
        const KdTree& t = it.objects[in.object];
        InstanceRecord r{};
        r.to_object = in.to_object;
        r.to_world = in.to_world;
        r.bounds_lo = t.bounds.lo;
        r.bounds_hi = t.bounds.hi;
        r.root_node = node_base[in.object];
        r.node_count = uint32_t(t.nodes.size());
        r.list_base = list_base[in.object];
        r.record_base = record_base[in.object];
        r.first_triangle = in.first_triangle;
        r.flags = (in.identity ? kInstanceIdentity : 0u) | (in.mirrored ? kInstanceMirrored : 0u);
        encodeRecord(r, table.bytes.data() + i * sizeof(InstanceRecord));
    }
    plan.raw.push_back(std::move(table));
    plan.triangles = &records;
    MemoryImage img = layoutImage(scene, plan, kind, framebuffer_width, framebuffer_height);
    img.kd_bounds = it.top.bounds;
    return img;
}

KdTree decodeKdTree(const MemoryImage& image) { return decodeKdTree(image, "nodes", "lists"); }

std::vector<InstanceRecord> decodeInstances(const MemoryImage& image) {
    const MemorySection& s = image.section("instances");
    if (s.size % sizeof(InstanceRecord) != 0 || s.base + s.size > image.bytes.size())
        throw std::runtime_error("memory image: instances section is malformed");
    std::vector<InstanceRecord> out(s.size / sizeof(InstanceRecord));
    for (size_t i = 0; i < out.size(); ++i)
        out[i] = decodeRecord<InstanceRecord>(image.bytes.data() + s.base + i * sizeof(InstanceRecord));
    return out;
}

KdTree decodeObjectTree(const MemoryImage& image, const InstanceRecord& instance) {
    const KdTree all = decodeKdTree(image, "nodes", "lists");
    const uint64_t end = uint64_t(instance.root_node) + instance.node_count;
    if (end > all.nodes.size())
        throw std::runtime_error("memory image: an instance's nodes lie beyond the nodes section");
    KdTree t;
    t.bounds.lo = instance.bounds_lo;
    t.bounds.hi = instance.bounds_hi;
    uint64_t lists_end = instance.list_base;
    for (uint64_t i = instance.root_node; i < end; ++i) {
        const KdNode& n = all.nodes[i];
        if (n.isLeaf()) {
            t.nodes.push_back(KdNode::makeLeaf(n.triangleCount(), n.firstTriangle() - instance.list_base));
            lists_end = std::max<uint64_t>(lists_end, uint64_t(n.firstTriangle()) + n.triangleCount());
        } else {
            t.nodes.push_back(KdNode::makeInner(n.axis(), n.split(), n.leftChild() - instance.root_node));
        }
    }
    if (lists_end > all.tri_ids.size())
        throw std::runtime_error("memory image: an instance's leaves list beyond the lists section");
    t.tri_ids.assign(all.tri_ids.begin() + instance.list_base, all.tri_ids.begin() + lists_end);
    return t;
}

KdTree decodeKdTree(const MemoryImage& image, const std::string& nodes_name,
                    const std::string& lists_name) {
    const MemorySection& nodes = image.section(nodes_name);
    const MemorySection& lists = image.section(lists_name);
    if (nodes.size % sizeof(KdNode) != 0 || lists.size % 4 != 0 ||
        nodes.base + nodes.size > image.bytes.size() ||
        lists.base + lists.size > image.bytes.size())
        throw std::runtime_error("memory image: nodes/lists sections are malformed");
    KdTree tree;
    tree.bounds = image.kd_bounds;
    const uint8_t* mem = image.bytes.data();
    tree.nodes.resize(nodes.size / sizeof(KdNode));
    for (size_t i = 0; i < tree.nodes.size(); ++i)
        tree.nodes[i] = decodeKdNode(mem + nodes.base + 8 * i);
    tree.tri_ids.resize(lists.size / 4);
    for (size_t i = 0; i < tree.tri_ids.size(); ++i)
        tree.tri_ids[i] = decodeRecord<uint32_t>(mem + lists.base + 4 * i);
    return tree;
}

}  // namespace rtsim
