// Test bench of the memory hierarchy as the chip assembles it (mem_hierarchy_test.cpp):
// requesters -> one rtsim::mem::Cache each -> MemoryInterface -> DRAM (makeDram), the caches and
// the interface on the chip clock, the DRAM on its own clock, over a byte image.
//
// Each requester replays a list of line accesses (tag = index in its list) with random stalls
// on its request push and its response pop (MatchLib style, seeded), and checks every response
// against a scoreboard: a known, not yet answered tag, the same addr/size, read data equal to
// the reference bytes (a write: its acknowledgement). Cycle numbers are chip-clock rising
// edges counted from 0.
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <systemc>

#include "memory/cache.h"
#include "memory/dram.h"
#include "memory/memory_backdoor.h"
#include "memory/memory_interface.h"
#include "rtl_model/channel.h"
#include "rtl_model/clock.h"
#include "rtl_model/payloads.h"
#include "rtl_model/stats.h"
#include "support/rtl_test_util.h"

namespace rtsim::mem::hierarchy {

/// One read or write of `size` bytes at `addr`, within one line.
struct Access {
    uint64_t addr = 0;
    uint32_t size = 0;
    bool write = false;  ///< writes store writeByte(addr + k) at each byte addr + k
};

/// The byte a test write stores at `addr`.
inline uint8_t writeByte(uint64_t addr) {
    return uint8_t((addr * 131) ^ (addr >> 8) ^ 0xa5);
}

/// One requester and the cache in front of it.
struct RequesterSpec {
    std::string name;               ///< e.g. "node"; names the modules and channels
    CacheConfig cache;              ///< its cache
    std::vector<Access> accesses;   ///< replayed in order; tag = index
    uint32_t push_permille = 1000;  ///< chance per cycle of pushing when the channel has room
    uint32_t pop_permille = 1000;   ///< chance per cycle of popping a waiting response
};

struct HierarchySpec {
    double chip_mhz = 500.0;      ///< chip clock (caches, interface, requesters)
    DramConfig dram;              ///< DRAM model and clock
    MemoryInterfaceConfig memif;  ///< arbitration and crossing depth
    std::vector<RequesterSpec> requesters;
    size_t channel_depth = 2;  ///< depth of every requester<->cache<->interface channel
    uint32_t seed = 1;         ///< stall generator
    uint64_t watchdog_idle_cycles = 20000;  ///< chip cycles without progress = deadlock
};

/// A response as a requester received it.
struct Received {
    uint64_t cycle = 0;  ///< chip cycle it was popped
    rtl::MemResponse resp;
};

class Hierarchy {
  public:
    /// `image` is the DRAM's contents (it must outlive this); `reference` the bytes every read
    /// must return (a copy of the image; writes must go only to bytes no request reads).
    Hierarchy(const std::string& prefix, const HierarchySpec& spec, std::vector<uint8_t>& image,
              const std::vector<uint8_t>& reference)
        : spec_(spec),
          reference_(reference),
          chip_((prefix + "chip_clk").c_str(), spec.chip_mhz),
          dram_clk_((prefix + "dram_clk").c_str(), spec.dram.clock_mhz),
          backdoor_(image),
          rng_(spec.seed) {
        const size_t n = spec.requesters.size();
        auto name = [&](const std::string& who, const char* what) {
            return prefix + who + "_" + what;
        };
        std::vector<rtl::Channel<rtl::MemRequest>*> misses;
        std::vector<rtl::Channel<rtl::MemResponse>*> fills;
        for (const RequesterSpec& r : spec.requesters) {
            const size_t d = spec.channel_depth;
            req_.push_back(
                std::make_unique<rtl::Channel<rtl::MemRequest>>(name(r.name, "req").c_str(), d));
            resp_.push_back(
                std::make_unique<rtl::Channel<rtl::MemResponse>>(name(r.name, "resp").c_str(), d));
            miss_.push_back(
                std::make_unique<rtl::Channel<rtl::MemRequest>>(name(r.name, "miss").c_str(), d));
            fill_.push_back(
                std::make_unique<rtl::Channel<rtl::MemResponse>>(name(r.name, "fill").c_str(), d));
            caches_.push_back(std::make_unique<Cache>(name(r.name, "cache").c_str(), r.cache));
            caches_.back()->bind(*req_.back(), *resp_.back(), *miss_.back(), *fill_.back());
            caches_.back()->bindFunctional(backdoor_);
            caches_.back()->clk(chip_.clock());
            misses.push_back(miss_.back().get());
            fills.push_back(fill_.back().get());
        }
        ports_ = std::make_unique<DramPorts>(prefix + "dram", spec.dram.channels,
                                             spec.memif.cdc_depth, spec.memif.cdc_depth);
        memif_ = std::make_unique<MemoryInterface>((prefix + "memif").c_str(), spec.memif,
                                                   spec.dram, misses, fills, *ports_);
        memif_->clk(chip_.clock());
        dram_ = makeDram((prefix + "dram").c_str(), spec.dram, backdoor_, *ports_);
        dram_->dram_clk(dram_clk_.clock());
        sent_.assign(n, 0);
        answered_.resize(n);
        received_.resize(n);
        for (size_t r = 0; r < n; ++r) answered_[r].assign(spec.requesters[r].accesses.size(), 0);
        requesters_ = std::make_unique<test::EdgeProcess>((prefix + "requesters").c_str(),
                                                          [this](uint64_t cycle) { tick(cycle); });
        requesters_->clk(chip_.clock());
        watchdog_ = std::make_unique<rtl::Watchdog>((prefix + "watchdog").c_str(),
                                                    spec.watchdog_idle_cycles);
        watchdog_->clk(chip_.clock());
        watchdog_->addUnit(
            prefix + "requesters", [this] { return progress_; }, [this] { return describe(); });
    }

    /// Every request sent and answered.
    bool done() const {
        for (size_t r = 0; r < sent_.size(); ++r)
            if (received_[r].size() < spec_.requesters[r].accesses.size()) return false;
        return true;
    }
    /// Every cache idle (no miss outstanding, no response waiting).
    bool cachesIdle() const {
        for (const auto& c : caches_)
            if (!c->idle()) return false;
        return true;
    }

    const std::vector<std::string>& errors() const { return errors_; }
    const std::vector<Received>& received(size_t r) const { return received_.at(r); }
    /// Chip cycle of the last response popped (0 if none).
    uint64_t lastResponseCycle() const { return last_response_cycle_; }
    const Cache& cache(size_t r) const { return *caches_.at(r); }
    const MemoryInterface& memif() const { return *memif_; }
    const Dram& dram() const { return *dram_; }
    const rtl::Watchdog& watchdog() const { return *watchdog_; }
    const rtl::ClockDomain& chip() const { return chip_; }
    size_t requesters() const { return caches_.size(); }

    /// Every statistic of the caches ("caches.<name>."), the interface ("memif.") and the DRAM
    /// ("dram.") in one registry.
    void registerStats(rtl::StatsRegistry& reg) const {
        for (size_t r = 0; r < caches_.size(); ++r)
            caches_[r]->registerStats(reg, "caches." + spec_.requesters[r].name);
        memif_->registerStats(reg, "memif");
        dram_->registerStats(reg, "dram");
    }

    /// A text of who is waiting for what (the watchdog's dump).
    std::string describe() const {
        std::string s;
        for (size_t r = 0; r < caches_.size(); ++r)
            s += spec_.requesters[r].name + ": sent " + std::to_string(sent_[r]) + " received " +
                 std::to_string(received_[r].size()) + " outstanding misses " +
                 std::to_string(caches_[r]->outstandingMisses()) + "\n";
        return s;
    }

  private:
    void tick(uint64_t cycle) {
        for (size_t r = 0; r < caches_.size(); ++r) {
            const RequesterSpec& spec = spec_.requesters[r];
            if (sent_[r] < spec.accesses.size() && req_[r]->canPush() &&
                rng_() % 1000 < spec.push_permille) {
                rtl::MemRequest q;
                q.addr = spec.accesses[sent_[r]].addr;
                q.size = spec.accesses[sent_[r]].size;
                q.tag = uint32_t(sent_[r]);
                q.write = spec.accesses[sent_[r]].write;
                if (q.write)
                    for (uint32_t k = 0; k < q.size; ++k) q.data[k] = writeByte(q.addr + k);
                req_[r]->push(q);
                ++sent_[r];
                ++progress_;
            }
            if (resp_[r]->canPop() && rng_() % 1000 < spec.pop_permille) {
                rtl::MemResponse p = resp_[r]->pop();
                check(r, p);
                received_[r].push_back({cycle, p});
                last_response_cycle_ = cycle;
                ++progress_;
            }
        }
    }

    void check(size_t r, const rtl::MemResponse& p) {
        const RequesterSpec& spec = spec_.requesters[r];
        const std::string who = spec.name + " tag " + std::to_string(p.tag) + ": ";
        if (p.tag >= spec.accesses.size() || p.tag >= sent_[r]) {
            errors_.push_back(who + "never sent");
            return;
        }
        if (answered_[r][p.tag]++) {
            errors_.push_back(who + "answered twice");
            return;
        }
        const Access& a = spec.accesses[p.tag];
        if (p.write != a.write || p.addr != a.addr || p.size != a.size) {
            errors_.push_back(who + "fields differ (addr " + std::to_string(p.addr) + " size " +
                              std::to_string(p.size) + ")");
            return;
        }
        if (!a.write && std::memcmp(p.data.data(), reference_.data() + a.addr, a.size) != 0)
            errors_.push_back(who + "bytes differ from the image at " + std::to_string(a.addr));
    }

    HierarchySpec spec_;
    const std::vector<uint8_t>& reference_;
    rtl::ClockDomain chip_;
    rtl::ClockDomain dram_clk_;
    MemoryBackdoor backdoor_;
    std::vector<std::unique_ptr<rtl::Channel<rtl::MemRequest>>> req_, miss_;
    std::vector<std::unique_ptr<rtl::Channel<rtl::MemResponse>>> resp_, fill_;
    std::vector<std::unique_ptr<Cache>> caches_;
    std::unique_ptr<DramPorts> ports_;
    std::unique_ptr<MemoryInterface> memif_;
    std::unique_ptr<Dram> dram_;
    std::unique_ptr<test::EdgeProcess> requesters_;
    std::unique_ptr<rtl::Watchdog> watchdog_;
    std::mt19937 rng_;
    std::vector<size_t> sent_;
    std::vector<std::vector<uint8_t>> answered_;
    std::vector<std::vector<Received>> received_;
    std::vector<std::string> errors_;
    uint64_t progress_ = 0;
    uint64_t last_response_cycle_ = 0;
};

/// Runs the design in steps of `step_ns` until every hierarchy is done, the watchdog stops
/// the simulation, or `max_ns` has passed; returns whether all were done.
template <class Done>
bool runUntil(Done done, const std::vector<const rtl::Watchdog*>& dogs, double step_ns,
              double max_ns) {
    double t = 0;
    auto fired = [&] {
        for (const rtl::Watchdog* w : dogs)
            if (w->report().fired) return true;
        return false;
    };
    while (!done() && !fired() && t < max_ns) {
        sc_core::sc_start(sc_core::sc_time(step_ns, sc_core::SC_NS));
        t += step_ns;
    }
    return done();
}

}  // namespace rtsim::mem::hierarchy
