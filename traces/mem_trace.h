// The memory-access trace: every DRAM access at the memory interface (and, optionally, every
// cache access), in a compact little-endian binary file.
//
// File format, version 1 (all integers little-endian, strings NUL-padded ASCII):
//   header, 48 bytes:
//     0  char[8]  magic "RTSMTRC\0"
//     8  u32      version (1)
//     12 u32      header_bytes: 48 + 64 x requesters + 40 x sections (where records start)
//     16 u32      record_bytes (24)
//     20 u32      requesters: entries in the requester table
//     24 u32      sections: entries in the section table
//     28 u32      flags: bit 0 = cache accesses recorded
//     32 f64      chip clock, MHz (record cycles are chip cycles)
//     40 f64      DRAM clock, MHz
//   requester table, 64 bytes each (index = the memory interface's requester number; a cache
//   that is requester r also has index r in cache-access records):
//     0  char[32] name ("p0_node_cache", "shared_list_cache", "p1_framebuffer")
//     32 char[16] kind ("node", "list", "triangle", "shading", "texture", "framebuffer")
//     48 char[8]  unit that issues its accesses ("tu", "lu", "iu", "rgs")
//     56 i32      pipeline (-1: shared by all pipelines)
//     60 u32      reserved (0)
//   section table, 40 bytes each (the memory image's layout):
//     0  char[24] name ("nodes", "lists", "triangles", "shading", "framebuffer", ...)
//     24 u64      base address
//     32 u64      size in bytes
//   records, 24 bytes each, until the end of the file, in the order they happened:
//     0  u64      cycle (chip cycle from 0 in which the access was granted / accepted)
//     8  u64      byte address
//     16 u16      requester (index into the requester table)
//     18 u16      size in bytes
//     20 u8       type (MemTraceType)
//     21 u8[3]    reserved (0)
// The file is written under FILE.tmp and renamed to FILE when complete.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "traces/binary_file.h"

namespace rtsim::traces {

inline constexpr char kMemTraceMagic[8] = {'R', 'T', 'S', 'M', 'T', 'R', 'C', '\0'};
inline constexpr uint32_t kMemTraceVersion = 1;
inline constexpr uint32_t kMemTraceHeaderBytes = 48;
inline constexpr uint32_t kMemTraceRequesterBytes = 64;
inline constexpr uint32_t kMemTraceSectionBytes = 40;
inline constexpr uint32_t kMemTraceRecordBytes = 24;
inline constexpr uint32_t kMemTraceFlagCaches = 1;

/// What one record is.
enum class MemTraceType : uint8_t {
    DramRead = 0,     ///< a read forwarded to DRAM
    DramWrite = 1,    ///< a write forwarded to DRAM
    CacheHit = 2,     ///< a cache read that hit
    CacheMiss = 3,    ///< a cache read that missed (a line fill was sent)
    CacheMerged = 4,  ///< a cache read that joined an outstanding fill
    CacheWriteHit = 5,   ///< a cache write whose line was present or being filled
    CacheWriteMiss = 6,  ///< a cache write whose line was absent (written through only)
};
/// "dram_read", "dram_write", "hit", "miss", "merged", "write_hit", "write_miss".
const char* memTraceTypeName(MemTraceType t);
/// True for DramRead / DramWrite.
inline bool isDram(MemTraceType t) {
    return t == MemTraceType::DramRead || t == MemTraceType::DramWrite;
}

/// One entry of the requester table.
struct MemTraceRequester {
    std::string name;      ///< at most 31 characters
    std::string kind;      ///< at most 15 characters
    std::string unit;      ///< at most 7 characters
    int32_t pipeline = -1; ///< -1: shared
};

/// One entry of the section table.
struct MemTraceSection {
    std::string name;  ///< at most 23 characters
    uint64_t base = 0;
    uint64_t size = 0;
};

/// One access.
struct MemTraceRecord {
    uint64_t cycle = 0;
    uint64_t addr = 0;
    uint16_t requester = 0;
    uint16_t size = 0;
    MemTraceType type = MemTraceType::DramRead;
};

/// Everything a trace file holds.
struct MemTrace {
    bool caches = false;      ///< cache accesses were recorded
    double chip_mhz = 0.0;
    double dram_mhz = 0.0;
    std::vector<MemTraceRequester> requesters;
    std::vector<MemTraceSection> sections;
    std::vector<MemTraceRecord> records;
};

/// Streams records into FILE.tmp; close() renames it to FILE.
class MemTraceWriter {
public:
    /// Opens FILE.tmp and writes the header; throws std::runtime_error naming the file if it
    /// cannot be written, std::invalid_argument if a name is too long.
    MemTraceWriter(const std::string& path, bool caches, double chip_mhz, double dram_mhz,
                   const std::vector<MemTraceRequester>& requesters,
                   const std::vector<MemTraceSection>& sections);
    /// Removes FILE.tmp if close() was not called.
    ~MemTraceWriter() = default;
    MemTraceWriter(const MemTraceWriter&) = delete;
    MemTraceWriter& operator=(const MemTraceWriter&) = delete;

    /// Append one record.
    void write(const MemTraceRecord& r);
    /// Flush, close and rename FILE.tmp to FILE (throws std::runtime_error on failure).
    void close();
    uint64_t records() const { return records_; }
    const std::string& path() const { return file_.path(); }

private:
    AtomicBinaryFile file_;
    uint64_t records_ = 0;
};

/// Read a whole trace file; throws std::runtime_error naming the file and what is wrong (bad
/// magic, unknown version, truncated table or record, unknown type or requester).
MemTrace readMemTrace(const std::string& path);

}  // namespace rtsim::traces
