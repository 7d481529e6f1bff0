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
//
// Under the activity-driven Scheduler (rtl_model/scheduler.h) the same commit happens after
// every process of the edge has run, by the scheduler instead of SystemC's update phase, and
// each commit wakes the processes that use the channel (its ends: every process that touched
// it) for their next edge; nothing else changes.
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

class Clocked;

/// What every channel shares with the Scheduler, whatever its payload: the processes that use
/// it and the commit the scheduler performs.
class ChannelBase : public sc_core::sc_prim_channel {
  public:
    /// The process whose edge is running under a Scheduler (null otherwise): every channel it
    /// touches counts it among its ends.
    static inline Clocked* current = nullptr;
    /// Where commits go when a Scheduler drives the design (null: SystemC's update phase).
    struct CommitSink {
        virtual void channelChanged(ChannelBase& ch) = 0;
        virtual ~CommitSink() = default;
    };
    static inline CommitSink* sink = nullptr;

    /// The processes that touched this channel, in order of first touch.
    const std::vector<Clocked*>& ends() const { return ends_; }
    /// Commits this cycle's pushes and pops (the scheduler's update phase).
    void commit() { update(); }

  protected:
    explicit ChannelBase(const char* name) : sc_core::sc_prim_channel(name) {}
    void touch() const {
        if (current && current != last_toucher_) noteEnd();
    }
    void requestUpdate() {
        if (update_requested_) return;
        update_requested_ = true;
        if (sink)
            sink->channelChanged(*this);
        else
            request_update();
    }
    bool update_requested_ = false;

  private:
    void noteEnd() const {
        last_toucher_ = current;
        for (Clocked* e : ends_)
            if (e == current) return;
        ends_.push_back(current);
    }
    mutable std::vector<Clocked*> ends_;
    mutable Clocked* last_toucher_ = nullptr;
};

template <class T>
class Channel : public ChannelBase {
public:
    /// `depth` >= 1 items.
    Channel(const char* name, size_t depth) : ChannelBase(name), depth_(depth) {
        if (depth == 0) throw std::invalid_argument(std::string(name) + ": channel depth must be >= 1");
    }

    size_t depth() const { return depth_; }
    /// Committed items (what every unit sees this cycle).
    size_t size() const {
        touch();
        return items_.size();
    }
    bool empty() const {
        touch();
        return items_.empty();
    }

    // ---- producer side ----
    bool canPush() const {
        touch();
        return items_.size() + staged_.size() < depth_;
    }
    void push(const T& item) {
        if (!canPush()) throw std::logic_error(std::string(name()) + ": push to a full channel");
        staged_.push_back(item);
        requestUpdate();
    }

    // ---- consumer side ----
    bool canPop() const {
        touch();
        return pops_ < items_.size();
    }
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
    size_t depth_;
    std::deque<T> items_;    ///< committed, oldest first
    std::vector<T> staged_;  ///< pushed this cycle
    size_t pops_ = 0;        ///< popped this cycle
    ChannelCounters counters_;
};

}  // namespace rtsim::rtl
