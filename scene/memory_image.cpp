// Layout of the chip's DRAM contents: one section per kind of record, each on its own 4 KiB
// page boundary, records little-endian exactly as datapath/ decodes them.
#include "scene/memory_image.h"

#include <algorithm>
#include <stdexcept>
#include <string>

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

MemoryImage buildMemoryImage(const Scene& scene, const KdTree& tree, TriangleRecordKind kind,
                             int framebuffer_width, int framebuffer_height) {
    if (framebuffer_width < 0 || framebuffer_height < 0)
        throw std::runtime_error("memory image: framebuffer size " +
                                 std::to_string(framebuffer_width) + "x" +
                                 std::to_string(framebuffer_height) + " must not be negative");
    for (uint32_t id : tree.tri_ids)
        if (id >= scene.triangles.size())
            throw std::runtime_error("memory image: kd-tree references triangle " +
                                     std::to_string(id) + " but the scene has " +
                                     std::to_string(scene.triangles.size()));
    MemoryImage img;
    img.triangle_kind = kind;
    img.framebuffer_width = uint32_t(framebuffer_width);
    img.framebuffer_height = uint32_t(framebuffer_height);
    img.kd_bounds = tree.bounds;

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

    const size_t n_tri = scene.triangles.size();
    struct Plan {
        const char* name;
        uint64_t size;
        uint32_t record_bytes;
    };
    // Unit-triangle records do not hold the vertices the shading unit needs (hit point,
    // geometric normal): they get a "vertices" section of 48-byte TriangleRecords after them.
    const bool vertex_section = kind == TriangleRecordKind::UnitTriangle;
    std::vector<Plan> plan = {
        {"nodes", tree.nodes.size() * sizeof(KdNode), uint32_t(sizeof(KdNode))},
        {"lists", tree.tri_ids.size() * 4ull, 4u},
        {"triangles", n_tri * uint64_t(kTriangleRecordBytes), kTriangleRecordBytes},
    };
    if (vertex_section)
        plan.push_back({"vertices", n_tri * uint64_t(sizeof(TriangleRecord)),
                        uint32_t(sizeof(TriangleRecord))});
    plan.push_back({"shading", n_tri * sizeof(ShadingRecord), uint32_t(sizeof(ShadingRecord))});
    plan.push_back({"materials", scene.materials.size() * sizeof(MaterialRecord),
                    uint32_t(sizeof(MaterialRecord))});
    plan.push_back({"textures", tex_size, 0u});
    plan.push_back(
        {"framebuffer", uint64_t(framebuffer_width) * uint64_t(framebuffer_height) * 16ull, 16u});
    uint64_t addr = 0;
    for (const Plan& p : plan) {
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

    const MemorySection& nodes = img.section("nodes");
    for (size_t i = 0; i < tree.nodes.size(); ++i)
        encodeKdNode(tree.nodes[i], mem + nodes.base + 8 * i);
    const MemorySection& lists = img.section("lists");
    for (size_t i = 0; i < tree.tri_ids.size(); ++i)
        encodeRecord(tree.tri_ids[i], mem + lists.base + 4 * i);

    const MemorySection& tris = img.section("triangles");
    const MemorySection& shading = img.section("shading");
    for (size_t i = 0; i < n_tri; ++i) {
        const Triangle& t = scene.triangles[i];
        uint8_t* rec = mem + tris.base + uint64_t(kTriangleRecordBytes) * i;
        if (kind == TriangleRecordKind::Vertices) {
            encodeRecord(makeTriangleRecord(t.p[0], t.p[1], t.p[2], uint32_t(i)), rec);
        } else {
            encodeRecord(makeUnitTriangleRecord(t.p[0], t.p[1], t.p[2]), rec);
            encodeRecord(makeTriangleRecord(t.p[0], t.p[1], t.p[2], uint32_t(i)),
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

KdTree decodeKdTree(const MemoryImage& image) {
    const MemorySection& nodes = image.section("nodes");
    const MemorySection& lists = image.section("lists");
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
