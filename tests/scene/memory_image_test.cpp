// The memory image (scene/memory_image.cpp): section layout, record bytes, and decoding the
// kd-tree back from the bytes the chip reads.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <stdexcept>
#include <string>

#include "datapath/triangle_record_build.h"
#include "scene/animation.h"
#include "scene/instanced_tree.h"
#include "scene/kdtree.h"
#include "scene/loader.h"
#include "scene/memory_image.h"
#include "support/kdtree_test_util.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

const char* const kSectionNames[] = {"nodes",     "lists",    "triangles",  "shading",
                                     "materials", "textures", "framebuffer"};

Scene makeScene(int n, uint32_t seed) {
    Scene s;
    s.name = "soup";
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int i = 0; i < n; ++i) {
        Triangle t;
        glm::vec3 c(u(rng), u(rng), u(rng));
        for (int k = 0; k < 3; ++k) {
            t.p[k] = c + 0.1f * glm::vec3(u(rng), u(rng), u(rng));
            t.n[k] = glm::normalize(glm::vec3(u(rng), u(rng), 2.0f));
            t.uv[k] = glm::vec2(u(rng), u(rng));
        }
        t.material = uint32_t(i % 2);
        s.triangles.push_back(t);
    }
    Material a;
    a.name = "a";
    a.diffuse = {0.1f, 0.2f, 0.3f};
    a.specular = {0.4f, 0.5f, 0.6f};
    a.emission = {0.7f, 0.8f, 0.9f};
    a.shininess = 12.0f;
    a.reflectivity = 0.25f;
    a.transmission = 0.5f;
    a.ior = 1.33f;
    a.diffuse_texture = 1;
    Material b;
    b.name = "b";
    s.materials = {a, b};
    Texture t0;
    t0.name = "t0";
    t0.width = 3;
    t0.height = 2;
    for (int i = 0; i < 3 * 2 * 4; ++i) t0.rgba8.push_back(uint8_t(i * 7 + 1));
    Texture t1;
    t1.name = "t1";
    t1.width = 1;
    t1.height = 1;
    t1.rgba8 = {9, 8, 7, 6};
    s.textures = {t0, t1};
    return s;
}

TEST(MemoryImage, SectionsAlignedOrderedAndSized) {
    Scene s = makeScene(300, 1);
    KdTree tree = buildKdTree(s.triangles);
    MemoryImage img = buildMemoryImage(s, tree, TriangleRecordKind::Vertices, 8, 4);
    ASSERT_EQ(img.sections.size(), 7u);
    for (size_t i = 0; i < 7; ++i) {
        const MemorySection& sec = img.sections[i];
        EXPECT_EQ(sec.name, kSectionNames[i]);
        EXPECT_EQ(sec.base % MemoryImage::kSectionAlignment, 0u) << sec.name;
        EXPECT_LE(sec.base + sec.size, img.bytes.size()) << sec.name;
        if (i > 0) {
            const MemorySection& prev = img.sections[i - 1];
            EXPECT_LE(prev.base + prev.size, sec.base) << prev.name << " overlaps " << sec.name;
            EXPECT_LT(prev.base, sec.base);
        }
        EXPECT_EQ(&img.section(sec.name), &img.sections[i]);
    }
    EXPECT_EQ(img.section("nodes").size, tree.nodes.size() * 8);
    EXPECT_EQ(img.section("nodes").record_bytes, 8u);
    EXPECT_EQ(img.section("lists").size, tree.tri_ids.size() * 4);
    EXPECT_EQ(img.section("lists").record_bytes, 4u);
    EXPECT_EQ(img.section("triangles").size, 300u * 48u);
    EXPECT_EQ(img.section("triangles").record_bytes, 48u);
    EXPECT_EQ(img.section("shading").size, 300u * 64u);
    EXPECT_EQ(img.section("shading").record_bytes, 64u);
    EXPECT_EQ(img.section("materials").size, 2u * 64u);
    EXPECT_EQ(img.section("materials").record_bytes, 64u);
    EXPECT_EQ(img.section("textures").record_bytes, 0u);
    EXPECT_GE(img.section("textures").size, 2u * 16u + (6u + 1u) * 4u);
    EXPECT_EQ(img.section("framebuffer").size, 8u * 4u * 16u);
    EXPECT_EQ(img.section("framebuffer").record_bytes, 16u);
    EXPECT_EQ(img.framebuffer_width, 8u);
    EXPECT_EQ(img.framebuffer_height, 4u);
    EXPECT_EQ(img.triangle_kind, TriangleRecordKind::Vertices);
    EXPECT_EQ(img.bytes.size() % MemoryImage::kSectionAlignment, 0u);
}

TEST(MemoryImage, RecordsReadBackFromBytes) {
    Scene s = makeScene(200, 2);
    KdTree tree = buildKdTree(s.triangles);
    MemoryImage img = buildMemoryImage(s, tree, TriangleRecordKind::Vertices, 2, 2);
    const uint8_t* mem = img.bytes.data();
    const MemorySection& tris = img.section("triangles");
    const MemorySection& shading = img.section("shading");
    for (size_t i = 0; i < s.triangles.size(); ++i) {
        const Triangle& t = s.triangles[i];
        TriangleRecord r = decodeRecord<TriangleRecord>(mem + tris.base + 48 * i);
        EXPECT_EQ(r.v0, t.p[0]);
        EXPECT_EQ(r.v1, t.p[1]);
        EXPECT_EQ(r.v2, t.p[2]);
        EXPECT_EQ(r.id, uint32_t(i));
        ShadingRecord sh = decodeRecord<ShadingRecord>(mem + shading.base + 64 * i);
        EXPECT_EQ(sh.n0, t.n[0]);
        EXPECT_EQ(sh.n2, t.n[2]);
        EXPECT_EQ(sh.uv1, t.uv[1]);
        EXPECT_EQ(sh.material, t.material);
    }
    // Nodes little-endian: word0 first, low byte first.
    const MemorySection& nodes = img.section("nodes");
    for (size_t i = 0; i < tree.nodes.size(); ++i) {
        const uint8_t* b = mem + nodes.base + 8 * i;
        uint32_t w0 = uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 |
                      uint32_t(b[3]) << 24;
        ASSERT_EQ(w0, tree.nodes[i].word0);
        ASSERT_EQ(decodeKdNode(b).word1, tree.nodes[i].word1);
    }
    const MemorySection& mats = img.section("materials");
    MaterialRecord m = decodeRecord<MaterialRecord>(mem + mats.base);
    const Material& a = s.materials[0];
    EXPECT_EQ(m.diffuse, a.diffuse);
    EXPECT_EQ(m.specular, a.specular);
    EXPECT_EQ(m.emission, a.emission);
    EXPECT_EQ(m.shininess, a.shininess);
    EXPECT_EQ(m.reflectivity, a.reflectivity);
    EXPECT_EQ(m.transmission, a.transmission);
    EXPECT_EQ(m.ior, a.ior);
    EXPECT_EQ(m.diffuse_texture, 1);
    EXPECT_EQ(decodeRecord<MaterialRecord>(mem + mats.base + 64).diffuse_texture, -1);
    const MemorySection& tex = img.section("textures");
    for (size_t i = 0; i < s.textures.size(); ++i) {
        TextureRecord h = decodeRecord<TextureRecord>(mem + tex.base + 16 * i);
        EXPECT_EQ(int(h.width), s.textures[i].width);
        EXPECT_EQ(int(h.height), s.textures[i].height);
        ASSERT_LE(h.texel_offset + s.textures[i].rgba8.size(), tex.size);
        EXPECT_GE(h.texel_offset, 2u * 16u);
        EXPECT_EQ(std::memcmp(mem + tex.base + h.texel_offset, s.textures[i].rgba8.data(),
                              s.textures[i].rgba8.size()),
                  0);
    }
    const MemorySection& fb = img.section("framebuffer");
    for (uint64_t i = 0; i < fb.size; ++i) ASSERT_EQ(mem[fb.base + i], 0);
}

TEST(MemoryImage, UnitTriangleRecords) {
    Scene s = makeScene(50, 3);
    KdTree tree = buildKdTree(s.triangles);
    MemoryImage img = buildMemoryImage(s, tree, TriangleRecordKind::UnitTriangle, 1, 1);
    EXPECT_EQ(img.triangle_kind, TriangleRecordKind::UnitTriangle);
    const MemorySection& tris = img.section("triangles");
    EXPECT_EQ(tris.size, 50u * 48u);
    for (size_t i = 0; i < s.triangles.size(); ++i) {
        const Triangle& t = s.triangles[i];
        UnitTriangleRecord want = makeUnitTriangleRecord(t.p[0], t.p[1], t.p[2]);
        EXPECT_EQ(std::memcmp(img.bytes.data() + tris.base + 48 * i, &want, 48), 0);
        EXPECT_FALSE(isDegenerateUnitRecord(want));
    }
}

TEST(MemoryImage, UnitTriangleImageHasVertexSection) {
    Scene s = makeScene(40, 7);
    KdTree tree = buildKdTree(s.triangles);
    MemoryImage img = buildMemoryImage(s, tree, TriangleRecordKind::UnitTriangle, 2, 2);
    const char* const names[] = {"nodes",   "lists",     "triangles", "vertices",
                                 "shading", "materials", "textures",  "framebuffer"};
    ASSERT_EQ(img.sections.size(), 8u);
    for (size_t i = 0; i < 8; ++i) {
        EXPECT_EQ(img.sections[i].name, names[i]);
        EXPECT_EQ(img.sections[i].base % MemoryImage::kSectionAlignment, 0u);
        if (i > 0) {
            EXPECT_LE(img.sections[i - 1].base + img.sections[i - 1].size, img.sections[i].base);
        }
    }
    const MemorySection& verts = img.section("vertices");
    EXPECT_EQ(verts.size, 40u * 48u);
    EXPECT_EQ(verts.record_bytes, 48u);
    for (size_t i = 0; i < s.triangles.size(); ++i) {
        const Triangle& t = s.triangles[i];
        TriangleRecord r = decodeRecord<TriangleRecord>(img.bytes.data() + verts.base + 48 * i);
        EXPECT_EQ(r.v0, t.p[0]);
        EXPECT_EQ(r.v1, t.p[1]);
        EXPECT_EQ(r.v2, t.p[2]);
        EXPECT_EQ(r.id, uint32_t(i));
    }
    // Vertex records keep the seven sections (their triangle records hold the vertices).
    MemoryImage vimg = buildMemoryImage(s, tree, TriangleRecordKind::Vertices, 2, 2);
    EXPECT_EQ(vimg.sections.size(), 7u);
    EXPECT_THROW(vimg.section("vertices"), std::runtime_error);
}

TEST(MemoryImage, DecodeGivesBackTheTree) {
    std::vector<Scene> scenes;
    scenes.push_back(makeScene(500, 4));
    scenes.push_back(makeScene(1, 5));
    scenes.push_back(Scene{});
    scenes.back().materials.push_back(Material{});
    scenes.push_back(loadScene(test::sharedScene("nff/teapot.nff")));
    scenes.push_back(loadScene(test::sharedScene("nff/tetra.nff")));
    for (const Scene& s : scenes) {
        SCOPED_TRACE(s.name);
        KdTree tree = buildKdTree(s.triangles);
        for (TriangleRecordKind kind :
             {TriangleRecordKind::Vertices, TriangleRecordKind::UnitTriangle}) {
            MemoryImage img = buildMemoryImage(s, tree, kind, 16, 8);
            test::expectSameTree(decodeKdTree(img), tree);
        }
    }
}

TEST(MemoryImage, MissingSectionAndBadInputAreErrors) {
    Scene s = makeScene(10, 6);
    KdTree tree = buildKdTree(s.triangles);
    MemoryImage img = buildMemoryImage(s, tree, TriangleRecordKind::Vertices, 4, 4);
    try {
        img.section("zbuffer");
        FAIL() << "expected an error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("zbuffer"), std::string::npos) << e.what();
    }
    // A tree that references triangles the scene does not have.
    Scene fewer = s;
    fewer.triangles.resize(3);
    EXPECT_THROW(buildMemoryImage(fewer, tree, TriangleRecordKind::Vertices, 4, 4),
                 std::runtime_error);
    // A texture whose texel count does not match its size.
    Scene bad_tex = s;
    bad_tex.textures[0].rgba8.pop_back();
    EXPECT_THROW(buildMemoryImage(bad_tex, tree, TriangleRecordKind::Vertices, 4, 4),
                 std::runtime_error);
    EXPECT_THROW(buildMemoryImage(s, tree, TriangleRecordKind::Vertices, -1, 4),
                 std::runtime_error);
}

TEST(MemoryImage, EmptySectionsStillGetTheirOwnPage) {
    Scene s;
    s.materials.push_back(Material{});
    KdTree tree = buildKdTree(s.triangles);
    MemoryImage img = buildMemoryImage(s, tree, TriangleRecordKind::Vertices, 0, 0);
    EXPECT_EQ(img.section("triangles").size, 0u);
    EXPECT_EQ(img.section("framebuffer").size, 0u);
    for (size_t i = 1; i < img.sections.size(); ++i)
        EXPECT_LT(img.sections[i - 1].base, img.sections[i].base);
    EXPECT_EQ(decodeKdTree(img).nodes.size(), 1u);
}

}  // namespace
// The two-level image: the top-level tree, every object's tree and records once (object
// space), the instance table pointing into them; each decodes back to what was laid out.
TEST(MemoryImage, TwoLevelImageHoldsEachObjectOnce) {
    for (const std::string& name :
         {std::string(RTSIM_TEST_DATA) + "/gltf/animated_instances.gltf", std::string("orbit"),
          test::sharedScene("gltf/SimpleMeshes.gltf"), std::string("cornell")}) {
        const Scene scene = poseScene(loadScene(name), 0.6);
        const InstancedTree it = buildInstancedTree(scene);
        for (TriangleRecordKind kind :
             {TriangleRecordKind::Vertices, TriangleRecordKind::UnitTriangle}) {
            const MemoryImage img = buildInstancedMemoryImage(scene, it, kind, 8, 4);
            EXPECT_EQ(kdTreeDigest(decodeKdTree(img, "top_nodes", "top_lists")),
                      kdTreeDigest(it.top))
                << name;
            const std::vector<InstanceRecord> table = decodeInstances(img);
            ASSERT_EQ(table.size(), it.instances.size()) << name;
            size_t stored = 0;
            for (const auto* tris : it.object_triangles) stored += tris->size();
            EXPECT_EQ(img.section("triangles").size, stored * kTriangleRecordBytes) << name;
            EXPECT_EQ(img.section("shading").size, stored * sizeof(ShadingRecord)) << name;
            for (size_t i = 0; i < table.size(); ++i) {
                const InstanceRecord& r = table[i];
                const SceneInstance& in = it.instances[i];
                EXPECT_EQ(r.to_object, in.to_object);
                EXPECT_EQ(r.to_world, in.to_world);
                EXPECT_EQ(r.first_triangle, in.first_triangle);
                EXPECT_EQ((r.flags & kInstanceMirrored) != 0, in.mirrored);
                KdTree t = decodeObjectTree(img, r);
                EXPECT_EQ(kdTreeDigest(t), kdTreeDigest(it.objects[in.object]))
                    << name << " " << i;
                // The object's first and last records, in object space, with object-local ids.
                const std::vector<Triangle>& tris = *it.object_triangles[in.object];
                const char* vertices =
                    kind == TriangleRecordKind::Vertices ? "triangles" : "vertices";
                for (size_t j : {size_t(0), tris.size() - 1}) {
                    const uint8_t* at = img.bytes.data() + img.section(vertices).base +
                                        (r.record_base + j) * 48;
                    const TriangleRecord rec = decodeRecord<TriangleRecord>(at);
                    EXPECT_EQ(rec.v1, tris[j].p[1]);
                    EXPECT_EQ(rec.id, uint32_t(j));
                }
            }
        }
    }
    // Shared objects make it smaller: orbit stores one moon for all its moons.
    const Scene orbit = loadScene("orbit:64");
    const InstancedTree it = buildInstancedTree(orbit);
    const uint64_t two =
        buildInstancedMemoryImage(orbit, it, TriangleRecordKind::Vertices, 0, 0).bytes.size();
    const uint64_t flat = buildMemoryImage(orbit, buildKdTree(orbit.triangles),
                                           TriangleRecordKind::Vertices, 0, 0)
                              .bytes.size();
    EXPECT_LT(two * 5, flat) << two << " vs " << flat;
}

}  // namespace rtsim
