// How a byte address of the memory image selects a DRAM channel, rank, bank, row and column.
//
// With I = interleave_bytes, C = channels, R = row_bytes, B = banks, K = ranks:
//   block   = addr / I                      (consecutive I-byte blocks rotate over channels)
//   channel = block % C
//   local   = (block / C) * I + addr % I    (the address inside the channel)
//   column  = local % R                     (byte offset in the row)
//   bank    = (local / R) % B
//   rank    = (local / R / B) % K
//   row     = local / (R * B * K)
// For powers of two this is the bit layout, most significant first,
//   row : rank : bank : column(high) : channel : column(low, log2 I bits),
// so lines interleave over channels at I-byte granularity, and consecutive rows' worth of a
// channel's addresses go to consecutive banks (a stream keeps one row open per bank).
#pragma once

#include <cstdint>

#include "memory/dram_config.h"

namespace rtsim::mem {

/// Where one address lives in the DRAM.
struct DramLocation {
    uint32_t channel = 0;
    uint32_t rank = 0;
    uint32_t bank = 0;
    uint64_t row = 0;
    uint32_t column = 0;  ///< byte offset in the row
};

// Contract: decode() is a pure function of the configuration; every address maps to exactly
// one location, and two addresses in the same interleave block share channel, rank, bank and
// row. A request must not cross an interleave block (a cache line never does when
// interleave_bytes >= line size).
class DramAddressMap {
  public:
    explicit DramAddressMap(const DramConfig& c)
        : interleave_(c.interleave_bytes),
          channels_(c.channels),
          row_bytes_(c.row_bytes),
          banks_(c.banks),
          ranks_(c.ranks) {}

    DramLocation decode(uint64_t addr) const {
        DramLocation l;
        uint64_t block = addr / interleave_;
        l.channel = uint32_t(block % channels_);
        uint64_t local = (block / channels_) * interleave_ + addr % interleave_;
        l.column = uint32_t(local % row_bytes_);
        uint64_t rows = local / row_bytes_;
        l.bank = uint32_t(rows % banks_);
        l.rank = uint32_t((rows / banks_) % ranks_);
        l.row = rows / (uint64_t(banks_) * ranks_);
        return l;
    }
    uint32_t channelOf(uint64_t addr) const { return uint32_t((addr / interleave_) % channels_); }
    /// True if [addr, addr + size) lies in one interleave block.
    bool withinBlock(uint64_t addr, uint32_t size) const {
        return size == 0 || addr / interleave_ == (addr + size - 1) / interleave_;
    }
    uint32_t interleaveBytes() const { return interleave_; }
    uint32_t channels() const { return channels_; }

  private:
    uint64_t interleave_;
    uint32_t channels_;
    uint64_t row_bytes_;
    uint32_t banks_;
    uint32_t ranks_;
};

}  // namespace rtsim::mem
