// The records carried by the chip's channels, declared in one place (as pbrt-v4's
// workitems.soa): memory requests and responses between units, caches, the memory
// interface and DRAM. Ray packet and hit records are added here by the unit work.
#pragma once

#include <array>
#include <cstdint>

namespace rtsim::rtl {

/// Largest cache line / memory burst the model supports, in bytes.
inline constexpr uint32_t kMaxLineBytes = 256;

/// A read or write of `size` bytes at byte address `addr` of the memory image. A request never
/// crosses a line boundary of the cache it is sent to (requesters split records with
/// splitIntoLineAccesses). `tag` is the requester's own identifier, returned in the response;
/// `source` names the requester's port at an arbiter (filled by the arbiter).
struct MemRequest {
    uint64_t addr = 0;
    uint32_t size = 0;      ///< 1 .. line size
    uint32_t tag = 0;       ///< requester-defined (e.g. thread and record slot)
    uint16_t source = 0;    ///< arbiter input the request came from
    bool write = false;
    std::array<uint8_t, kMaxLineBytes> data{};  ///< write data (first `size` bytes)
};

/// The answer to a MemRequest: for reads, the `size` bytes at `addr`.
struct MemResponse {
    uint64_t addr = 0;
    uint32_t size = 0;
    uint32_t tag = 0;
    uint16_t source = 0;
    bool write = false;
    std::array<uint8_t, kMaxLineBytes> data{};  ///< read data (first `size` bytes)
};

/// One piece of a record access that fits in a line.
struct LineAccess {
    uint64_t addr = 0;
    uint32_t size = 0;
    uint32_t offset = 0;  ///< offset of this piece within the record
};

/// Split [addr, addr + size) at line boundaries (line_bytes a power of two). Returns the
/// number of pieces written to `out` (at most 1 + size / line_bytes + 1; `out` must hold
/// `max_pieces`).
inline int splitIntoLineAccesses(uint64_t addr, uint32_t size, uint32_t line_bytes, LineAccess* out,
                                 int max_pieces) {
    int n = 0;
    uint32_t done = 0;
    while (done < size && n < max_pieces) {
        uint64_t a = addr + done;
        uint32_t room = line_bytes - uint32_t(a & (line_bytes - 1));
        uint32_t len = size - done < room ? size - done : room;
        out[n++] = {a, len, done};
        done += len;
    }
    return n;
}

}  // namespace rtsim::rtl
