#include "traces/mem_trace.h"

#include <cerrno>
#include <cstdio>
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

namespace {

void put(std::string& b, uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) b.push_back(char(uint8_t(v >> (8 * i))));
}

void putDouble(std::string& b, double d) {
    uint64_t v;
    std::memcpy(&v, &d, sizeof v);
    put(b, v, 8);
}

void putName(std::string& b, const std::string& s, size_t width, const char* what) {
    if (s.size() >= width)
        throw std::invalid_argument(std::string("memory trace: ") + what + " '" + s +
                                    "' is longer than " + std::to_string(width - 1) +
                                    " characters");
    b += s;
    b.append(width - s.size(), '\0');
}

uint64_t get(const uint8_t* p, int bytes) {
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= uint64_t(p[i]) << (8 * i);
    return v;
}

double getDouble(const uint8_t* p) {
    uint64_t v = get(p, 8);
    double d;
    std::memcpy(&d, &v, sizeof d);
    return d;
}

std::string getName(const uint8_t* p, size_t width) {
    size_t n = 0;
    while (n < width && p[n]) ++n;
    return std::string(reinterpret_cast<const char*>(p), n);
}

}  // namespace

MemTraceWriter::MemTraceWriter(const std::string& path, bool caches, double chip_mhz,
                               double dram_mhz, const std::vector<MemTraceRequester>& requesters,
                               const std::vector<MemTraceSection>& sections)
    : path_(path), tmp_(path + ".tmp") {
    if (requesters.size() > 65535)
        throw std::invalid_argument("memory trace: more than 65535 requesters");
    std::string h;
    h.append(kMemTraceMagic, sizeof kMemTraceMagic);
    put(h, kMemTraceVersion, 4);
    put(h, kMemTraceHeaderBytes + kMemTraceRequesterBytes * requesters.size() +
               kMemTraceSectionBytes * sections.size(),
        4);
    put(h, kMemTraceRecordBytes, 4);
    put(h, requesters.size(), 4);
    put(h, sections.size(), 4);
    put(h, caches ? kMemTraceFlagCaches : 0, 4);
    putDouble(h, chip_mhz);
    putDouble(h, dram_mhz);
    for (const MemTraceRequester& r : requesters) {
        putName(h, r.name, 32, "requester name");
        putName(h, r.kind, 16, "requester kind");
        putName(h, r.unit, 8, "requester unit");
        put(h, uint64_t(uint32_t(r.pipeline)), 4);
        put(h, 0, 4);
    }
    for (const MemTraceSection& s : sections) {
        putName(h, s.name, 24, "section name");
        put(h, s.base, 8);
        put(h, s.size, 8);
    }
    out_.open(tmp_, std::ios::binary | std::ios::trunc);
    out_.write(h.data(), std::streamsize(h.size()));
    if (!out_)
        throw std::runtime_error(path_ + ": cannot write the memory trace (" +
                                 std::strerror(errno) + ")");
}

MemTraceWriter::~MemTraceWriter() {
    if (closed_) return;
    out_.close();
    std::remove(tmp_.c_str());
}

void MemTraceWriter::write(const MemTraceRecord& r) {
    char b[kMemTraceRecordBytes] = {};
    for (int i = 0; i < 8; ++i) b[i] = char(uint8_t(r.cycle >> (8 * i)));
    for (int i = 0; i < 8; ++i) b[8 + i] = char(uint8_t(r.addr >> (8 * i)));
    b[16] = char(uint8_t(r.requester));
    b[17] = char(uint8_t(r.requester >> 8));
    b[18] = char(uint8_t(r.size));
    b[19] = char(uint8_t(r.size >> 8));
    b[20] = char(uint8_t(r.type));
    out_.write(b, sizeof b);
    ++records_;
}

void MemTraceWriter::close() {
    if (closed_) return;
    out_.flush();
    const bool ok = bool(out_);
    out_.close();
    if (!ok || out_.fail()) {
        std::remove(tmp_.c_str());
        closed_ = true;
        throw std::runtime_error(path_ + ": writing the memory trace failed");
    }
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        std::remove(tmp_.c_str());
        closed_ = true;
        throw std::runtime_error(path_ + ": cannot rename " + tmp_ + " (" + why + ")");
    }
    closed_ = true;
}

MemTrace readMemTrace(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open the memory trace");
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto* p = reinterpret_cast<const uint8_t*>(bytes.data());
    const size_t n = bytes.size();
    auto fail = [&](const std::string& what) {
        throw std::runtime_error(path + ": not a valid rtsim memory trace: " + what);
    };
    if (n < kMemTraceHeaderBytes) fail("shorter than the 48-byte header");
    if (std::memcmp(p, kMemTraceMagic, sizeof kMemTraceMagic) != 0) fail("bad magic");
    if (get(p + 8, 4) != kMemTraceVersion)
        fail("version " + std::to_string(get(p + 8, 4)) + ", expected " +
             std::to_string(kMemTraceVersion));
    const uint64_t header_bytes = get(p + 12, 4);
    if (get(p + 16, 4) != kMemTraceRecordBytes)
        fail("record size " + std::to_string(get(p + 16, 4)) + ", expected 24");
    MemTrace t;
    const uint64_t requesters = get(p + 20, 4), sections = get(p + 24, 4);
    t.caches = (get(p + 28, 4) & kMemTraceFlagCaches) != 0;
    t.chip_mhz = getDouble(p + 32);
    t.dram_mhz = getDouble(p + 40);
    if (header_bytes != kMemTraceHeaderBytes + kMemTraceRequesterBytes * requesters +
                            kMemTraceSectionBytes * sections)
        fail("header size " + std::to_string(header_bytes) + " does not match its tables");
    if (n < header_bytes) fail("truncated requester or section table");
    const uint8_t* q = p + kMemTraceHeaderBytes;
    for (uint64_t i = 0; i < requesters; ++i, q += kMemTraceRequesterBytes)
        t.requesters.push_back({getName(q, 32), getName(q + 32, 16), getName(q + 48, 8),
                                int32_t(uint32_t(get(q + 56, 4)))});
    for (uint64_t i = 0; i < sections; ++i, q += kMemTraceSectionBytes)
        t.sections.push_back({getName(q, 24), get(q + 24, 8), get(q + 32, 8)});
    if ((n - header_bytes) % kMemTraceRecordBytes != 0)
        fail("truncated record at byte " +
             std::to_string(header_bytes + (n - header_bytes) / kMemTraceRecordBytes *
                                               kMemTraceRecordBytes));
    t.records.reserve((n - header_bytes) / kMemTraceRecordBytes);
    for (size_t off = header_bytes; off < n; off += kMemTraceRecordBytes) {
        MemTraceRecord r;
        r.cycle = get(p + off, 8);
        r.addr = get(p + off + 8, 8);
        r.requester = uint16_t(get(p + off + 16, 2));
        r.size = uint16_t(get(p + off + 18, 2));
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
