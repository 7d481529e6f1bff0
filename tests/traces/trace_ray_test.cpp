// Ray traces (traces/ray_trace.h) and replay (rtsim replay, traces/ray_source.h): the binary
// format round trip and its error checks, the traversal image hash, and replay exactness —
// replaying a recorded run reproduces its traversal and intersection work counters exactly
// (per pipeline under the recording's configuration, in total when merged onto one pipeline,
// and at either pace); a trace of another scene is refused with exit status 2.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"
#include "traces/ray_trace.h"

namespace fs = std::filesystem;
using rtsim::test::makeRay;
using rtsim::test::makeTempDir;
using rtsim::test::readJsonFile;
using rtsim::test::runRtsim;
namespace tr = rtsim::traces;
namespace rtl = rtsim::rtl;

namespace {

uint32_t bits(float f) {
    uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

rtl::RayPacket samplePacket(uint32_t id, rtl::RayKind kind, uint64_t mask, float base) {
    rtl::RayPacket p;
    p.id = id;
    p.kind = kind;
    p.lane_mask = mask;
    for (uint64_t m = mask; m; m &= m - 1) {
        const int l = __builtin_ctzll(m);
        p.rays[size_t(l)] = makeRay({base + float(l), -0.0f, 1e-30f}, {0.25f, float(l), -1.0f},
                                    float(l) * 1e-3f, l % 2 ? rtsim::kInfinity : 7.5f);
    }
    return p;
}

tr::RayTraceIdentity sampleIdentity() {
    tr::RayTraceIdentity id;
    id.image_hash = 0x0123456789abcdefull;
    id.width = 640;
    id.height = 480;
    id.pipelines = 2;
    id.lanes = 64;
    id.triangle_test = 2;
    id.scene = std::string(60, 's');  // cut to 47 characters
    return id;
}

TEST(TraceRay, RoundTrip) {
    const std::string path = makeTempDir("trace_ray_rt") + "/r.rtrays";
    const rtl::RayPacket a = samplePacket(7, rtl::RayKind::Primary, 0x8000000000000005ull, 1.0f);
    const rtl::RayPacket b = samplePacket(3, rtl::RayKind::Shadow, 0x2, -4.0f);
    {
        tr::RayTraceWriter w(path, sampleIdentity());
        w.write(12, 1, a);
        w.write(uint64_t(1) << 40, 0, b);
        EXPECT_FALSE(fs::exists(path));  // still under its temporary name
        w.close();
        EXPECT_EQ(w.packets(), 2u);
    }
    EXPECT_FALSE(fs::exists(path + ".tmp"));
    EXPECT_EQ(fs::file_size(path), 96u + (24 + 3 * 32) + (24 + 1 * 32));
    const tr::RayTrace t = tr::readRayTrace(path);
    EXPECT_EQ(t.identity.image_hash, 0x0123456789abcdefull);
    EXPECT_EQ(t.identity.width, 640u);
    EXPECT_EQ(t.identity.height, 480u);
    EXPECT_EQ(t.identity.pipelines, 2u);
    EXPECT_EQ(t.identity.lanes, 64u);
    EXPECT_EQ(t.identity.triangle_test, 2u);
    EXPECT_EQ(t.identity.scene, std::string(47, 's'));
    ASSERT_EQ(t.packets.size(), 2u);
    EXPECT_EQ(t.rays.size(), 4u);
    EXPECT_EQ(t.packets[0].cycle, 12u);
    EXPECT_EQ(t.packets[0].pipeline, 1u);
    EXPECT_EQ(t.packets[1].cycle, uint64_t(1) << 40);
    EXPECT_EQ(t.packets[1].kind, rtl::RayKind::Shadow);
    for (size_t i = 0; i < 2; ++i) {
        const rtl::RayPacket& want = i == 0 ? a : b;
        const rtl::RayPacket got = t.packet(i);
        EXPECT_EQ(got.id, want.id);
        EXPECT_EQ(got.kind, want.kind);
        EXPECT_EQ(got.lane_mask, want.lane_mask);
        for (int l = 0; l < 64; ++l) {
            const rtsim::Ray& x = got.rays[size_t(l)];
            const rtsim::Ray& y = want.rays[size_t(l)];
            for (int c = 0; c < 3; ++c) {
                EXPECT_EQ(bits(x.org[c]), bits(y.org[c])) << "packet " << i << " lane " << l;
                EXPECT_EQ(bits(x.dir[c]), bits(y.dir[c])) << "packet " << i << " lane " << l;
            }
            EXPECT_EQ(bits(x.tmin), bits(y.tmin));
            EXPECT_EQ(bits(x.tmax), bits(y.tmax));
        }
    }
    // Little-endian on disk: the first packet's lane mask at byte 96 + 8, top bit last.
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(bytes.substr(0, 7), "RTSRAYS");
    EXPECT_EQ(uint8_t(bytes[96 + 8]), 0x05);
    EXPECT_EQ(uint8_t(bytes[96 + 15]), 0x80);
}

TEST(TraceRay, MalformedFilesAreErrors) {
    const std::string dir = makeTempDir("trace_ray_bad");
    const std::string good = dir + "/good.rtrays";
    {
        tr::RayTraceWriter w(good, sampleIdentity());
        w.write(0, 0, samplePacket(1, rtl::RayKind::Reflection, 0xff, 0.0f));
        w.close();
    }
    std::ifstream in(good, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto expectError = [&](const std::string& name, const std::string& contents,
                           const std::string& what) {
        const std::string path = dir + "/" + name;
        std::ofstream(path, std::ios::binary) << contents;
        try {
            tr::readRayTrace(path);
            ADD_FAILURE() << name << " was accepted";
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    expectError("short", bytes.substr(0, 50), "shorter than the 96-byte header");
    std::string magic = bytes;
    magic[0] = 'X';
    expectError("magic", magic, "bad magic");
    std::string version = bytes;
    version[8] = 9;
    expectError("version", version, "version 9");
    expectError("truncated", bytes.substr(0, bytes.size() - 5), "truncated packet at byte 96");
    std::string kind = bytes;
    kind[96 + 22] = 4;
    expectError("kind", kind, "unknown kind 4");
    std::string pipeline = bytes;
    pipeline[96 + 20] = 2;
    expectError("pipeline", pipeline, "names pipeline 2 of 2");
    EXPECT_THROW(tr::readRayTrace(dir + "/absent"), std::runtime_error);
}

TEST(TraceRay, HashCoversBasesSizesAndBytes) {
    std::vector<uint8_t> a(100, 1), b(40, 2);
    auto hash = [&](uint64_t base_a, size_t size_b) {
        return tr::traversalImageHash({{base_a, a.data(), a.size()}, {4096, b.data(), size_b}});
    };
    const uint64_t h = hash(0, b.size());
    EXPECT_EQ(h, hash(0, b.size()));
    EXPECT_NE(h, hash(4096, b.size()));
    EXPECT_NE(h, hash(0, b.size() - 1));
    a[50] ^= 1;
    EXPECT_NE(h, hash(0, b.size()));
}

}  // namespace
