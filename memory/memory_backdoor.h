// The DRAM contents as the DRAM models see them: a view onto a byte vector owned by the
// simulator (normally MemoryImage::bytes). It is the functional side of every DRAM model (the
// bytes a read returns, the bytes a write changes) and the backdoor (gem5's recvFunctional)
// through which sim/ loads the image and tests check it, without any timing effect.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace rtsim::mem {

// Contract:
//  - The vector must outlive the backdoor and every DRAM model using it; its size is the
//    memory's size and never changes through the backdoor.
//  - read(): a read starting inside the memory returns its bytes; the part of it past the end
//    reads as zero (a line fill may run past the end of the image). A read starting at or past
//    the end is a std::out_of_range naming the address.
//  - write(): a write must lie wholly inside the memory, else std::out_of_range.
class MemoryBackdoor {
  public:
    explicit MemoryBackdoor(std::vector<uint8_t>& bytes) : bytes_(bytes) {}

    uint64_t size() const { return bytes_.size(); }

    void read(uint64_t addr, uint32_t size, uint8_t* out) const {
        if (size == 0) return;
        if (addr >= bytes_.size())
            throw std::out_of_range("memory read at 0x" + hex(addr) + " past the end (size 0x" +
                                    hex(bytes_.size()) + ")");
        uint64_t avail = bytes_.size() - addr;
        uint32_t n = avail < size ? uint32_t(avail) : size;
        std::memcpy(out, bytes_.data() + addr, n);
        if (n < size) std::memset(out + n, 0, size - n);
    }

    void write(uint64_t addr, uint32_t size, const uint8_t* in) {
        if (size == 0) return;
        if (addr >= bytes_.size() || bytes_.size() - addr < size)
            throw std::out_of_range("memory write of " + std::to_string(size) + " bytes at 0x" +
                                    hex(addr) + " past the end (size 0x" + hex(bytes_.size()) +
                                    ")");
        std::memcpy(bytes_.data() + addr, in, size);
    }

    /// The bytes themselves (for checks).
    const std::vector<uint8_t>& bytes() const { return bytes_; }

  private:
    static std::string hex(uint64_t v) {
        char buf[24];
        std::snprintf(buf, sizeof buf, "%llx", static_cast<unsigned long long>(v));
        return buf;
    }
    std::vector<uint8_t>& bytes_;
};

}  // namespace rtsim::mem
