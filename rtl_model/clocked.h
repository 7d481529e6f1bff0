// A clocked process that can sleep: the interface between a unit and the activity-driven
// Scheduler (rtl_model/scheduler.h).
//
// Contract. clockEdge() is the unit's rising-edge behaviour (what its SC_METHOD does when the
// unit runs under a plain sc_clock, as in the unit testbenches). After an edge, quietCycles()
// says how many of the following cycles would each be a *quiet repeat* of the edge just run,
// provided that none of the channels the unit touched changes meanwhile: an edge that pushes,
// pops and changes no state, and only repeats the same increments of the counters declared
// with perCycle() (cycle counts, stall counts, occupancy sums). 0 means "run me next cycle";
// kForever means "nothing changes until a channel I use changes". A unit that returns N > 0
// must be right about it: the scheduler does not run those N edges but adds, N times, the
// increments its last edge made to the perCycle() counters. Any change of a channel the unit
// touched (an item committed, an item taken) wakes it for the next edge of its clock.
//
// The rule of thumb a unit follows: a state change that is not a channel operation (a pipeline
// stage advancing, a latency elapsing, a countdown) is either "active" (0) or a known cycle the
// unit names; everything else can only follow a channel change.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

namespace rtsim::rtl {

/// How a unit finds its quietCycles(): each condition on the cycle number that could end the
/// quiet run is named by the first cycle it flips in (`at(t)`); a flip before the next edge is
/// one the edge just run already saw and does not count. quietCycles() is the distance from the
/// next edge to the earliest flip, or Clocked::kForever if there is none.
class NextFlip {
  public:
    /// `next_edge`: the cycle number of the unit's next edge.
    explicit NextFlip(uint64_t next_edge) : next_(next_edge) {}
    void at(uint64_t t) {
        if (t >= next_ && t < wake_) wake_ = t;
    }
    uint64_t quietCycles() const;

  private:
    uint64_t next_;
    uint64_t wake_ = std::numeric_limits<uint64_t>::max();
};

class Clocked {
  public:
    /// quietCycles(): no edge is needed until a channel the process uses changes.
    static constexpr uint64_t kForever = std::numeric_limits<uint64_t>::max();

    virtual ~Clocked() = default;

    /// One rising edge of the process's clock.
    virtual void clockEdge() = 0;
    /// After clockEdge(): following cycles that would repeat it quietly (see the contract).
    /// The default never sleeps, which is always exact.
    virtual uint64_t quietCycles() const { return 0; }
    /// A name for diagnostics.
    virtual const char* processName() const = 0;

    // ---- used by the Scheduler --------------------------------------------------------------
    /// Remembers the perCycle() counters before an edge.
    void markCounters() {
        for (const Span& s : spans_)
            bySize(s.n, [&](auto n) { std::memcpy(&before_[s.at], s.first, n * sizeof(uint64_t)); });
    }
    /// After the edge: the increments it made become the repeat of a quiet cycle.
    void settleCounters() {
        for (const Span& s : spans_)
            bySize(s.n, [&](auto n) {
                for (uint32_t k = 0; k < n; ++k) step_[s.at + k] = s.first[k] - before_[s.at + k];
            });
    }
    /// Accounts `n` quiet cycles not run: each perCycle() counter grows n times its last step.
    void repeatQuiet(uint64_t n) {
        for (const Span& s : spans_)
            for (uint32_t k = 0; k < s.n; ++k) s.first[k] += step_[s.at + k] * n;
        repeatOwn(n);
    }

  protected:
    /// For counters a unit repeats itself (cheaper than declaring many with perCycle()): add
    /// n times what its last edge added.
    virtual void repeatOwn(uint64_t n) { (void)n; }

  public:
    /// Declares a counter that a quiet edge may increment (call in the constructor; the counter
    /// must stay at its address for the process's life). Counters declared one after another
    /// at adjacent addresses (the fields of a counter struct) form one span, copied at once.
    void perCycle(uint64_t* counter) {
        if (!spans_.empty() && spans_.back().first + spans_.back().n == counter)
            ++spans_.back().n;
        else
            spans_.push_back({counter, 1, uint32_t(before_.size())});
        before_.push_back(0);
        step_.push_back(0);
    }

  private:
    friend class Scheduler;
    size_t sched_index_ = SIZE_MAX;  ///< its entry in the Scheduler driving it
    /// perCycle() counters: n adjacent ones from `first`, their values at before_[at...].
    struct Span {
        uint64_t* first;
        uint32_t n;
        uint32_t at;
    };
    /// Calls f(n) with the span length as a constant for the common lengths (one counter, a
    /// UnitActivity's seven), so that the copies above compile to a few moves, not a call.
    template <class F>
    static void bySize(uint32_t n, F&& f) {
        switch (n) {
            case 1: return f(std::integral_constant<uint32_t, 1>{});
            case 7: return f(std::integral_constant<uint32_t, 7>{});
            default: return f(n);
        }
    }
    std::vector<Span> spans_;
    std::vector<uint64_t> before_, step_;
};

inline uint64_t NextFlip::quietCycles() const {
    return wake_ == std::numeric_limits<uint64_t>::max() ? Clocked::kForever : wake_ - next_;
}

}  // namespace rtsim::rtl
