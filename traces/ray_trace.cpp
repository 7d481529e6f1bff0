#include "traces/ray_trace.h"

#include <cstring>
#include <stdexcept>

namespace rtsim::traces {

namespace {

constexpr uint64_t kFnvOffset = 1469598103934665603ull;
constexpr uint64_t kFnvPrime = 1099511628211ull;

uint64_t fnv1a(uint64_t h, const uint8_t* p, uint64_t n) {
    for (uint64_t i = 0; i < n; ++i) {
        h ^= p[i];
        h *= kFnvPrime;
    }
    return h;
}

uint64_t fnv1aWord(uint64_t h, uint64_t v) {
    uint8_t b[8];
    for (int i = 0; i < 8; ++i) b[i] = uint8_t(v >> (8 * i));
    return fnv1a(h, b, 8);
}

}  // namespace

uint64_t traversalImageHash(const std::vector<HashedSection>& sections) {
    uint64_t h = kFnvOffset;
    for (const HashedSection& s : sections) {
        h = fnv1aWord(h, s.base);
        h = fnv1aWord(h, s.size);
        h = fnv1a(h, s.bytes, s.size);
    }
    return h;
}

rtl::RayPacket RayTrace::packet(size_t i) const {
    const RayTracePacket& r = packets.at(i);
    rtl::RayPacket p;
    p.id = r.id;
    p.kind = r.kind;
    p.lane_mask = r.lane_mask;
    uint64_t k = r.first_ray;
    for (uint64_t m = r.lane_mask; m; m &= m - 1) p.rays[size_t(__builtin_ctzll(m))] = rays[k++];
    return p;
}

RayTraceWriter::RayTraceWriter(const std::string& path, const RayTraceIdentity& id)
    : file_(path, "the ray trace") {
    std::string h;
    h.append(kRayTraceMagic, sizeof kRayTraceMagic);
    putLe(h, kRayTraceVersion, 4);
    putLe(h, kRayTraceHeaderBytes, 4);
    putLe(h, id.image_hash, 8);
    putLe(h, id.width, 4);
    putLe(h, id.height, 4);
    putLe(h, id.pipelines, 4);
    putLe(h, id.lanes, 4);
    putLe(h, id.triangle_test, 4);
    putLe(h, 0, 4);
    putName(h, id.scene.substr(0, kRayTraceSceneChars), kRayTraceSceneChars + 1, "ray trace",
            "scene name");
    file_.write(h);
    buffer_.reserve(kRayTracePacketBytes + kRayTraceRayBytes * rtl::kMaxPacketLanes);
}

void RayTraceWriter::write(uint64_t cycle, uint16_t pipeline, const rtl::RayPacket& p) {
    std::string& b = buffer_;
    b.clear();
    putLe(b, cycle, 8);
    putLe(b, p.lane_mask, 8);
    putLe(b, p.id, 4);
    putLe(b, pipeline, 2);
    putLe(b, uint8_t(p.kind), 1);
    putLe(b, 0, 1);
    for (uint64_t m = p.lane_mask; m; m &= m - 1) {
        const Ray& r = p.rays[size_t(__builtin_ctzll(m))];
        for (float f : {r.org.x, r.org.y, r.org.z, r.dir.x, r.dir.y, r.dir.z, r.tmin, r.tmax})
            putF32(b, f);
    }
    file_.write(b);
    ++packets_;
}

RayTrace readRayTrace(const std::string& path) {
    const std::string bytes = readWholeFile(path, "the ray trace");
    const auto* p = reinterpret_cast<const uint8_t*>(bytes.data());
    const size_t n = bytes.size();
    auto fail = [&](const std::string& what) {
        throw std::runtime_error(path + ": not a valid rtsim ray trace: " + what);
    };
    if (n < kRayTraceHeaderBytes) fail("shorter than the 96-byte header");
    if (std::memcmp(p, kRayTraceMagic, sizeof kRayTraceMagic) != 0) fail("bad magic");
    if (getLe(p + 8, 4) != kRayTraceVersion)
        fail("version " + std::to_string(getLe(p + 8, 4)) + ", expected " +
             std::to_string(kRayTraceVersion));
    if (getLe(p + 12, 4) != kRayTraceHeaderBytes)
        fail("header size " + std::to_string(getLe(p + 12, 4)) + ", expected 96");
    RayTrace t;
    RayTraceIdentity& id = t.identity;
    id.image_hash = getLe(p + 16, 8);
    id.width = uint32_t(getLe(p + 24, 4));
    id.height = uint32_t(getLe(p + 28, 4));
    id.pipelines = uint32_t(getLe(p + 32, 4));
    id.lanes = uint32_t(getLe(p + 36, 4));
    id.triangle_test = uint32_t(getLe(p + 40, 4));
    id.scene = getName(p + 48, kRayTraceSceneChars + 1);
    if (id.lanes < 1 || id.lanes > uint32_t(rtl::kMaxPacketLanes))
        fail("lanes " + std::to_string(id.lanes) + " outside 1..64");
    size_t off = kRayTraceHeaderBytes;
    while (off < n) {
        if (n - off < kRayTracePacketBytes) fail("truncated packet at byte " + std::to_string(off));
        RayTracePacket r;
        r.cycle = getLe(p + off, 8);
        r.lane_mask = getLe(p + off + 8, 8);
        r.id = uint32_t(getLe(p + off + 16, 4));
        r.pipeline = uint16_t(getLe(p + off + 20, 2));
        const uint8_t kind = p[off + 22];
        if (kind >= rtl::kRayKinds)
            fail("packet at byte " + std::to_string(off) + " has unknown kind " +
                 std::to_string(kind));
        if (id.lanes < 64 && (r.lane_mask >> id.lanes) != 0)
            fail("packet at byte " + std::to_string(off) + " uses lanes beyond " +
                 std::to_string(id.lanes));
        if (r.pipeline >= id.pipelines)
            fail("packet at byte " + std::to_string(off) + " names pipeline " +
                 std::to_string(r.pipeline) + " of " + std::to_string(id.pipelines));
        r.kind = rtl::RayKind(kind);
        r.first_ray = t.rays.size();
        const size_t lanes = size_t(rtl::laneCount(r.lane_mask));
        const size_t size = kRayTracePacketBytes + kRayTraceRayBytes * lanes;
        if (n - off < size) fail("truncated packet at byte " + std::to_string(off));
        const uint8_t* q = p + off + kRayTracePacketBytes;
        for (size_t l = 0; l < lanes; ++l, q += kRayTraceRayBytes) {
            Ray ray;
            ray.org = {getF32(q), getF32(q + 4), getF32(q + 8)};
            ray.dir = {getF32(q + 12), getF32(q + 16), getF32(q + 20)};
            ray.tmin = getF32(q + 24);
            ray.tmax = getF32(q + 28);
            t.rays.push_back(ray);
        }
        t.packets.push_back(r);
        off += size;
    }
    return t;
}

}  // namespace rtsim::traces
