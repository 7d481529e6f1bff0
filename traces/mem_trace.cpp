#include "traces/mem_trace.h"

#include <cstring>
#include <stdexcept>

namespace rtsim::traces {

const char* memTraceTypeName(MemTraceType t) {
    switch (t) {
    case MemTraceType::DramRead: return "dram_read";
    case MemTraceType::DramWrite: return "dram_write";
    case MemTraceType::CacheHit: return "hit";
    case MemTraceType::CacheMiss: return "miss";
    case MemTraceType::CacheMerged: return "merged";
    case MemTraceType::CacheWriteHit: return "write_hit";
    case MemTraceType::CacheWriteMiss: return "write_miss";
    }
    return "unknown";
}


MemTraceWriter::MemTraceWriter(const std::string& path, bool caches, double chip_mhz,
                               double dram_mhz, const std::vector<MemTraceRequester>& requesters,
                               const std::vector<MemTraceSection>& sections)
    : file_(path, "the memory trace") {
    if (requesters.size() > 65535)
        throw std::invalid_argument("memory trace: more than 65535 requesters");
    const char* kind = "memory trace";
    std::string h;
    h.append(kMemTraceMagic, sizeof kMemTraceMagic);
    putLe(h, kMemTraceVersion, 4);
    putLe(h, kMemTraceHeaderBytes + kMemTraceRequesterBytes * requesters.size() +
                 kMemTraceSectionBytes * sections.size(),
          4);
    putLe(h, kMemTraceRecordBytes, 4);
    putLe(h, requesters.size(), 4);
    putLe(h, sections.size(), 4);
    putLe(h, caches ? kMemTraceFlagCaches : 0, 4);
    putF64(h, chip_mhz);
    putF64(h, dram_mhz);
    for (const MemTraceRequester& r : requesters) {
        putName(h, r.name, 32, kind, "requester name");
        putName(h, r.kind, 16, kind, "requester kind");
        putName(h, r.unit, 8, kind, "requester unit");
        putLe(h, uint64_t(uint32_t(r.pipeline)), 4);
        putLe(h, 0, 4);
    }
    for (const MemTraceSection& s : sections) {
        putName(h, s.name, 24, kind, "section name");
        putLe(h, s.base, 8);
        putLe(h, s.size, 8);
    }
    file_.write(h);
}

void MemTraceWriter::write(const MemTraceRecord& r) {
    char b[kMemTraceRecordBytes] = {};
    storeLe(b, r.cycle, 8);
    storeLe(b + 8, r.addr, 8);
    storeLe(b + 16, r.requester, 2);
    storeLe(b + 18, r.size, 2);
    storeLe(b + 20, uint8_t(r.type), 1);
    file_.write(b, sizeof b);
    ++records_;
}

void MemTraceWriter::close() { file_.commit(); }

MemTrace readMemTrace(const std::string& path) {
    const std::string bytes = readWholeFile(path, "the memory trace");
    const auto* p = reinterpret_cast<const uint8_t*>(bytes.data());
    const size_t n = bytes.size();
    auto fail = [&](const std::string& what) {
        throw std::runtime_error(path + ": not a valid rtsim memory trace: " + what);
    };
    if (n < kMemTraceHeaderBytes) fail("shorter than the 48-byte header");
    if (std::memcmp(p, kMemTraceMagic, sizeof kMemTraceMagic) != 0) fail("bad magic");
    if (getLe(p + 8, 4) != kMemTraceVersion)
        fail("version " + std::to_string(getLe(p + 8, 4)) + ", expected " +
             std::to_string(kMemTraceVersion));
    const uint64_t header_bytes = getLe(p + 12, 4);
    if (getLe(p + 16, 4) != kMemTraceRecordBytes)
        fail("record size " + std::to_string(getLe(p + 16, 4)) + ", expected 24");
    MemTrace t;
    const uint64_t requesters = getLe(p + 20, 4), sections = getLe(p + 24, 4);
    t.caches = (getLe(p + 28, 4) & kMemTraceFlagCaches) != 0;
    t.chip_mhz = getF64(p + 32);
    t.dram_mhz = getF64(p + 40);
    // The clocks a chip configuration can have (chip.clock_mhz, dram.clock_mhz: 1 to 10000).
    for (const auto& [clock, what] : {std::pair{t.chip_mhz, "chip"}, std::pair{t.dram_mhz, "DRAM"}})
        if (!(clock >= 1.0 && clock <= 10000.0))
            fail(std::string(what) + " clock " + std::to_string(clock) + " MHz, expected 1 to 10000");
    if (header_bytes != kMemTraceHeaderBytes + kMemTraceRequesterBytes * requesters +
                            kMemTraceSectionBytes * sections)
        fail("header size " + std::to_string(header_bytes) + " does not match its tables");
    if (n < header_bytes) fail("truncated requester or section table");
    const uint8_t* q = p + kMemTraceHeaderBytes;
    for (uint64_t i = 0; i < requesters; ++i, q += kMemTraceRequesterBytes)
        t.requesters.push_back({getName(q, 32), getName(q + 32, 16), getName(q + 48, 8),
                                int32_t(uint32_t(getLe(q + 56, 4)))});
    for (uint64_t i = 0; i < sections; ++i, q += kMemTraceSectionBytes)
        t.sections.push_back({getName(q, 24), getLe(q + 24, 8), getLe(q + 32, 8)});
    if ((n - header_bytes) % kMemTraceRecordBytes != 0)
        fail("truncated record at byte " +
             std::to_string(header_bytes + (n - header_bytes) / kMemTraceRecordBytes *
                                               kMemTraceRecordBytes));
    t.records.reserve((n - header_bytes) / kMemTraceRecordBytes);
    for (size_t off = header_bytes; off < n; off += kMemTraceRecordBytes) {
        MemTraceRecord r;
        r.cycle = getLe(p + off, 8);
        r.addr = getLe(p + off + 8, 8);
        r.requester = uint16_t(getLe(p + off + 16, 2));
        r.size = uint16_t(getLe(p + off + 18, 2));
        const uint8_t type = p[off + 20];
        if (type > uint8_t(MemTraceType::CacheWriteMiss))
            fail("record at byte " + std::to_string(off) + " has unknown type " +
                 std::to_string(type));
        if (r.requester >= requesters)
            fail("record at byte " + std::to_string(off) + " names requester " +
                 std::to_string(r.requester) + " of " + std::to_string(requesters));
        r.type = MemTraceType(type);
        t.records.push_back(r);
    }
    return t;
}

}  // namespace rtsim::traces
