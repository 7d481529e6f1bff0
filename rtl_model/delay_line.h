// A pipeline delay line: a clocked shift register of L stages, each holding up to W items (one
// "beat"), for pipelined units (the intersection unit) and fixed latencies (a cache hit).
//
// Contract (the registered semantics of rtl_model/channel.h, independent of process order):
//  - The line is an sc_prim_channel clocked by its `clk` port (bind it like a port to the
//    owner's clock: `line.clk(clk)`). Every user ticks on the rising edge and sees the line as
//    committed at the end of the previous cycle; inserts and pops take effect in the update
//    phase after the edge.
//  - Producer: `canAccept()` is true while fewer than W items were inserted this cycle and the
//    input skid register (below) is empty; it depends only on committed state and on this
//    cycle's own inserts, never on what the consumer does this cycle.
//  - Consumer: `ready()` is true while an item of the output stage was not popped this cycle;
//    `front()` / `pop()` give the output stage's items in insertion order (up to W per cycle).
//  - Latency: an item inserted in cycle c is ready in cycle c + L exactly when the pipe does
//    not stall (L >= 1; L = 1 behaves like a channel of W items per cycle).
//  - Back-pressure: an output-stage item not popped by the end of its cycle stays there.
//      StallMode::StallAll — the whole pipe freezes (a global stall enable): nothing moves
//        until the output stage has been drained.
//      StallMode::FillBubbles — the output holds, but every earlier beat still moves forward
//        into an empty stage, so the pipe keeps accepting while it has bubbles.
//    Because the producer cannot see this cycle's stall, a beat inserted in a cycle where the
//    entry stage cannot take it waits in one input skid register (W items) and canAccept() is
//    false until it has entered the pipe. Capacity is therefore L·W + W items.
//  - Order: items leave in insertion order (within a beat, in the order inserted).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <systemc>

namespace rtsim::rtl {

/// What a delay line does when its output is not taken (see the contract above).
enum class StallMode { StallAll, FillBubbles };

/// Counters every delay line keeps; `cycles` counts every rising edge of its clock.
struct DelayLineCounters {
    uint64_t inserts = 0;        ///< items accepted
    uint64_t pops = 0;           ///< items delivered
    uint64_t cycles = 0;         ///< clock cycles observed
    uint64_t occupancy_sum = 0;  ///< sum over cycles of items held (÷ cycles = mean occupancy)
    uint64_t stall_cycles = 0;   ///< cycles that ended with an output item not taken
    uint64_t skid_cycles = 0;    ///< cycles that ended with a beat waiting in the skid register
    size_t max_occupancy = 0;    ///< most items held at once (stages + skid register)
};

namespace detail {

/// The clocked process of a primitive channel: calls `tick` on every rising edge of `clk`.
class EdgeTicker : public sc_core::sc_module {
  public:
    /// Clock input.
    sc_core::sc_in<bool> clk;

    SC_HAS_PROCESS(EdgeTicker);
    EdgeTicker(sc_core::sc_module_name name, std::function<void()> tick)
        : sc_core::sc_module(name), clk("clk"), tick_(std::move(tick)) {
        SC_METHOD(onEdge);
        sensitive << clk.pos();
        dont_initialize();
    }

  private:
    void onEdge() { tick_(); }
    std::function<void()> tick_;
};

}  // namespace detail

template <class T>
class DelayLine : public sc_core::sc_prim_channel {
  public:
    /// `latency` >= 1 cycles, `width` >= 1 items per cycle.
    DelayLine(const char* name, unsigned latency, unsigned width,
              StallMode mode = StallMode::StallAll)
        : sc_core::sc_prim_channel(name),
          ticker_((std::string(basename()) + "_clk").c_str(), [this] { onEdge(); }),
          clk(ticker_.clk),
          latency_(latency),
          width_(width),
          mode_(mode),
          stages_(latency) {
        if (latency == 0) throw std::invalid_argument(std::string(name) + ": latency must be >= 1");
        if (width == 0) throw std::invalid_argument(std::string(name) + ": width must be >= 1");
    }

    unsigned latency() const { return latency_; }
    unsigned width() const { return width_; }
    StallMode mode() const { return mode_; }
    /// Items held (every stage and the skid register), as committed.
    size_t occupancy() const { return occupancy_; }
    bool empty() const { return occupancy_ == 0; }

    // ---- producer side ----
    bool canAccept() const { return skid_.empty() && staged_.size() < width_; }
    void insert(const T& item) {
        if (!canAccept()) throw std::logic_error(std::string(name()) + ": insert while not ready");
        staged_.push_back(item);
        requestUpdate();
    }

    // ---- consumer side ----
    bool ready() const { return pops_ < stages_.back().size(); }
    /// The oldest output item not yet popped this cycle.
    const T& front() const {
        if (!ready()) throw std::logic_error(std::string(name()) + ": front while not ready");
        return stages_.back()[pops_];
    }
    T pop() {
        T item = front();
        ++pops_;
        requestUpdate();
        return item;
    }

    const DelayLineCounters& counters() const { return counters_; }

    /// Backdoor for tests and checks: items of every stage, output stage first, then the skid
    /// register (no timing effect).
    std::vector<T> peekAll() const {
        std::vector<T> all;
        for (auto it = stages_.rbegin(); it != stages_.rend(); ++it)
            all.insert(all.end(), it->begin(), it->end());
        all.insert(all.end(), skid_.begin(), skid_.end());
        return all;
    }

  private:
    // Child module that gives the channel its clock; declared before `clk`, which refers to it.
    detail::EdgeTicker ticker_;

  public:
    /// Clock input: bind to the owner's clock port or an sc_clock.
    sc_core::sc_in<bool>& clk;

  protected:
    void update() override {
        update_requested_ = false;
        std::vector<T>& out = stages_.back();
        out.erase(out.begin(), out.begin() + pops_);
        counters_.pops += pops_;
        occupancy_ -= pops_;
        pops_ = 0;
        counters_.inserts += staged_.size();
        occupancy_ += staged_.size();
        // The beat that wants to enter: the skid register's, else this cycle's inserts.
        std::vector<T> entering;
        if (!skid_.empty()) {
            entering.swap(skid_);
        } else {
            entering.swap(staged_);
        }
        staged_.clear();
        if (!out.empty()) ++counters_.stall_cycles;
        if (mode_ == StallMode::StallAll) {
            if (out.empty()) {
                stages_.pop_back();
                stages_.emplace_front(std::move(entering));
            } else {
                skid_.swap(entering);
            }
        } else {
            for (size_t k = latency_ - 1; k-- > 0;)
                if (stages_[k + 1].empty() && !stages_[k].empty()) stages_[k].swap(stages_[k + 1]);
            if (stages_.front().empty()) {
                stages_.front().swap(entering);
            } else {
                skid_.swap(entering);
            }
        }
        if (!skid_.empty()) ++counters_.skid_cycles;
        if (occupancy_ > counters_.max_occupancy) counters_.max_occupancy = occupancy_;
    }

  private:
    /// Every rising edge: count the cycle, and keep the pipe moving while it holds anything.
    void onEdge() {
        ++counters_.cycles;
        counters_.occupancy_sum += occupancy_;
        if (occupancy_ != 0) requestUpdate();
    }
    void requestUpdate() {
        if (!update_requested_) {
            update_requested_ = true;
            request_update();
        }
    }

    unsigned latency_;
    unsigned width_;
    StallMode mode_;
    std::deque<std::vector<T>> stages_;  ///< [0] = entry stage, back() = output stage
    std::vector<T> skid_;                ///< a beat that could not enter the pipe
    std::vector<T> staged_;              ///< inserted this cycle
    size_t pops_ = 0;                    ///< popped this cycle
    size_t occupancy_ = 0;               ///< items in stages_ and skid_
    bool update_requested_ = false;
    DelayLineCounters counters_;
};

}  // namespace rtsim::rtl
