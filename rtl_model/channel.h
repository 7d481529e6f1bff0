// Typed, bounded, clocked channels with valid/ready semantics: the only way units talk.
//
// Contract (a registered FIFO, identical whatever order SystemC runs the units' processes in):
//  - Every unit ticks on the rising clock edge and sees the channel as it was committed at the
//    end of the previous cycle.
//  - Producer: `canPush()` (ready) is true if committed items + items pushed this cycle <
//    depth; a pop this cycle frees its slot only from the next cycle on.
//  - Consumer: `canPop()` (valid) is true if a committed item is left that was not popped this
//    cycle; an item pushed this cycle is visible from the next cycle on (one cycle of latency).
//  - Pushes and pops take effect in the SystemC update phase after the edge.
// So a channel of depth d sustains one item per cycle when d >= 2, and its latency is one cycle.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <stdexcept>
#include <string>
#include <vector>

#include <systemc>

namespace rtsim::rtl {

/// Counters every channel keeps (summed into the statistics by `sim/`).
struct ChannelCounters {
    uint64_t pushes = 0;          ///< items accepted
    uint64_t pops = 0;            ///< items delivered
    uint64_t full_cycles = 0;     ///< cycles that ended with the channel full (back-pressure)
    uint64_t occupancy_sum = 0;   ///< sum over cycles of committed items (÷ cycles = mean occupancy)
    uint64_t cycles = 0;          ///< cycles observed (update phases)
    size_t max_occupancy = 0;     ///< highest committed occupancy seen
};

template <class T>
class Channel : public sc_core::sc_prim_channel {
public:
    /// `depth` >= 1 items.
    Channel(const char* name, size_t depth) : sc_core::sc_prim_channel(name), depth_(depth) {
        if (depth == 0) throw std::invalid_argument(std::string(name) + ": channel depth must be >= 1");
    }

    size_t depth() const { return depth_; }
    /// Committed items (what every unit sees this cycle).
    size_t size() const { return items_.size(); }
    bool empty() const { return items_.empty(); }

    // ---- producer side ----
    bool canPush() const { return items_.size() + staged_.size() < depth_; }
    void push(const T& item) {
        if (!canPush()) throw std::logic_error(std::string(name()) + ": push to a full channel");
        staged_.push_back(item);
        requestUpdate();
    }

    // ---- consumer side ----
    bool canPop() const { return pops_ < items_.size(); }
    /// The oldest item not yet popped this cycle.
    const T& front() const {
        if (!canPop()) throw std::logic_error(std::string(name()) + ": front of an empty channel");
        return items_[pops_];
    }
    T pop() {
        T item = front();
        ++pops_;
        requestUpdate();
        return item;
    }

    const ChannelCounters& counters() const { return counters_; }

    /// Called once per cycle by the clock's observer (sim/) so that occupancy statistics count
    /// idle cycles too; harmless if never called.
    void sampleCycle() {
        ++counters_.cycles;
        counters_.occupancy_sum += items_.size();
        if (items_.size() == depth_) ++counters_.full_cycles;
    }

    /// Backdoor for tests and checks: every committed item, oldest first (no timing effect).
    std::vector<T> peekAll() const { return std::vector<T>(items_.begin(), items_.end()); }

protected:
    void update() override {
        for (size_t i = 0; i < pops_; ++i) items_.pop_front();
        counters_.pops += pops_;
        pops_ = 0;
        for (T& t : staged_) items_.push_back(std::move(t));
        counters_.pushes += staged_.size();
        staged_.clear();
        update_requested_ = false;
        if (items_.size() > counters_.max_occupancy) counters_.max_occupancy = items_.size();
    }

private:
    void requestUpdate() {
        if (!update_requested_) {
            update_requested_ = true;
            request_update();
        }
    }

    size_t depth_;
    std::deque<T> items_;    ///< committed, oldest first
    std::vector<T> staged_;  ///< pushed this cycle
    size_t pops_ = 0;        ///< popped this cycle
    bool update_requested_ = false;
    ChannelCounters counters_;
};

}  // namespace rtsim::rtl
