// An on-chip SRAM: `words` entries of a POD Word, `ports` accesses per cycle (reads and writes
// share them), and a fixed read latency. Tag arrays, data arrays and on-chip buffers are made
// of it.
//
// Contract (registered, like rtl_model/channel.h; independent of process order):
//  - Bind `clk` to the owner's clock. Every user ticks on the rising edge.
//  - `canAccess()` is true while fewer than `ports` accesses were issued this cycle and the read
//    pipe can take a result; `read(addr, tag)` and `write(addr, word)` each use one port.
//  - A read returns the word as committed at the end of the previous cycle (read-before-write:
//    a write in the same cycle is not seen) after exactly `read_latency` cycles:
//    `readReady()` / `readFront()` / `readPop()` in cycle c + read_latency. Results leave in
//    issue order; results not popped stall the read pipe (StallMode::StallAll) and then
//    canAccess() turns false.
//  - A write takes effect in the update phase after the edge (visible from the next cycle).
//    Two writes to one word in one cycle: the later call wins.
//  - An address outside 0 .. words-1 is a std::out_of_range.
//  - `peek` / `poke` are a backdoor (loading contents, checks) with no timing effect.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <systemc>

#include "rtl_model/delay_line.h"

namespace rtsim::rtl {

/// Counters of one SRAM.
struct SramCounters {
    uint64_t reads = 0;   ///< read accesses issued
    uint64_t writes = 0;  ///< write accesses issued
};

template <class Word>
class Sram : public sc_core::sc_prim_channel {
  public:
    /// A read result: the word and the requester's tag.
    struct ReadResult {
        uint64_t addr = 0;
        uint32_t tag = 0;
        Word word{};
    };

    /// `words` >= 1, `ports` >= 1 accesses per cycle, `read_latency` >= 1 cycles.
    Sram(const char* name, size_t words, unsigned ports, unsigned read_latency)
        : sc_core::sc_prim_channel(name),
          ports_(ports),
          reads_((std::string(basename()) + "_read_pipe").c_str(), read_latency, ports,
                 StallMode::StallAll),
          clk(reads_.clk),
          mem_(words) {
        if (words == 0) throw std::invalid_argument(std::string(name) + ": words must be >= 1");
        if (ports == 0) throw std::invalid_argument(std::string(name) + ": ports must be >= 1");
    }

    size_t words() const { return mem_.size(); }
    unsigned ports() const { return ports_; }
    unsigned readLatency() const { return reads_.latency(); }

    bool canAccess() const { return used_ports_ < ports_ && reads_.canAccept(); }

    void read(uint64_t addr, uint32_t tag = 0) {
        checkAccess(addr, "read");
        reads_.insert({addr, tag, mem_[addr]});
        ++counters_.reads;
    }
    void write(uint64_t addr, const Word& word) {
        checkAccess(addr, "write");
        writes_.emplace_back(addr, word);
        ++counters_.writes;
    }

    bool readReady() const { return reads_.ready(); }
    const ReadResult& readFront() const { return reads_.front(); }
    ReadResult readPop() { return reads_.pop(); }

    // ---- backdoor ----
    const Word& peek(uint64_t addr) const { return mem_.at(addr); }
    void poke(uint64_t addr, const Word& word) { mem_.at(addr) = word; }

    const SramCounters& counters() const { return counters_; }
    const DelayLineCounters& readPipeCounters() const { return reads_.counters(); }

  protected:
    void update() override {
        for (const auto& [addr, word] : writes_) mem_[addr] = word;
        writes_.clear();
        used_ports_ = 0;
    }

  private:
    void checkAccess(uint64_t addr, const char* what) {
        if (addr >= mem_.size())
            throw std::out_of_range(std::string(name()) + ": " + what + " of word " +
                                    std::to_string(addr) + " outside 0.." +
                                    std::to_string(mem_.size() - 1));
        if (!canAccess())
            throw std::logic_error(std::string(name()) + ": " + what + " without a free port");
        if (used_ports_++ == 0) request_update();
    }

    unsigned ports_;
    unsigned used_ports_ = 0;
    DelayLine<ReadResult> reads_;

  public:
    /// Clock input: bind to the owner's clock port or an sc_clock.
    sc_core::sc_in<bool>& clk;

  private:
    std::vector<Word> mem_;
    std::vector<std::pair<uint64_t, Word>> writes_;  ///< issued this cycle
    SramCounters counters_;
};

}  // namespace rtsim::rtl
