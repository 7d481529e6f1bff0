// N-input arbiters (round robin, fixed priority) and the two small modules built on them that
// share one channel among N requesters: ChannelArbiter (N inputs -> 1 output, stamping the input
// index into the item's `source` field) and ChannelRouter (1 input -> N outputs by `source`).
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <systemc>

#include "rtl_model/channel.h"
#include "rtl_model/clocked.h"

namespace rtsim::rtl {

enum class ArbiterPolicy {
    RoundRobin,     ///< the input after the last granted one has the highest priority
    FixedPriority,  ///< the lowest requesting index always wins
};

/// Counters of one arbiter, per input.
struct ArbiterCounters {
    std::vector<uint64_t> grants;       ///< grants given to each input
    std::vector<uint64_t> wait_cycles;  ///< arbitrations each input requested and lost
};

// Contract: a pure function object. `grant(mask)` picks one requesting input (bit i of `mask`
// = input i requests), updates the round-robin state and the counters, and returns its index,
// or -1 (no state change) if nothing requests. `peek(mask)` answers the same without any side
// effect. Up to 64 inputs. With every input requesting, round robin grants 0, 1, ..., N-1, 0, ...
class Arbiter {
  public:
    Arbiter(unsigned inputs, ArbiterPolicy policy) : inputs_(inputs), policy_(policy) {
        if (inputs == 0 || inputs > 64)
            throw std::invalid_argument("arbiter: inputs must be in 1..64");
        counters_.grants.assign(inputs, 0);
        counters_.wait_cycles.assign(inputs, 0);
    }

    unsigned inputs() const { return inputs_; }
    ArbiterPolicy policy() const { return policy_; }

    int peek(uint64_t mask) const {
        if (inputs_ < 64) mask &= (uint64_t(1) << inputs_) - 1;
        if (mask == 0) return -1;
        unsigned start = policy_ == ArbiterPolicy::RoundRobin ? next_ : 0;
        for (unsigned k = 0; k < inputs_; ++k) {
            unsigned i = (start + k) % inputs_;
            if (mask >> i & 1) return int(i);
        }
        return -1;
    }

    int grant(uint64_t mask) {
        int g = peek(mask);
        if (g < 0) return -1;
        ++counters_.grants[g];
        for (unsigned i = 0; i < inputs_; ++i)
            if ((mask >> i & 1) && int(i) != g) ++counters_.wait_cycles[i];
        next_ = (unsigned(g) + 1) % inputs_;
        return g;
    }

    const ArbiterCounters& counters() const { return counters_; }

  private:
    unsigned inputs_;
    ArbiterPolicy policy_;
    unsigned next_ = 0;  ///< round robin: the input with the highest priority next time
    ArbiterCounters counters_;
};

namespace detail {
template <class T, class = void>
struct HasSource : std::false_type {};
template <class T>
struct HasSource<T, std::void_t<decltype(std::declval<T&>().source)>> : std::true_type {};
}  // namespace detail

/// True if T has a member `source` (the arbiter input index is written into it).
template <class T>
inline constexpr bool kHasSourceField = detail::HasSource<T>::value;

// Contract: every rising edge of `clk`, if `out` can take an item, the arbiter picks one input
// whose channel can pop (the policy above), pops one item, sets its `source` to the input index
// (when T has that field) and pushes it to `out`: at most one item per cycle, one cycle of
// channel latency on each side (rtl_model/channel.h semantics). Inputs are not considered in a
// cycle where `out` is full, so no input is counted as waiting then.
template <class T>
class ChannelArbiter : public sc_core::sc_module, public Clocked {
  public:
    /// Clock input.
    sc_core::sc_in<bool> clk;

    SC_HAS_PROCESS(ChannelArbiter);
    ChannelArbiter(sc_core::sc_module_name name, std::vector<Channel<T>*> inputs, Channel<T>& out,
                   ArbiterPolicy policy = ArbiterPolicy::RoundRobin)
        : sc_core::sc_module(name),
          clk("clk"),
          inputs_(std::move(inputs)),
          out_(out),
          arbiter_(unsigned(inputs_.size()), policy) {
        for (Channel<T>* c : inputs_)
            if (!c) throw std::invalid_argument(std::string(this->name()) + ": null input");
        SC_METHOD(onEdge);
        sensitive << clk.pos();
        dont_initialize();
    }

    // Under the activity-driven scheduler (rtl_model/clocked.h): every change is a channel
    // operation, and nothing depends on the cycle number.
    void clockEdge() override { onEdge(); }
    uint64_t quietCycles() const override { return kForever; }
    const char* processName() const override { return name(); }

    const Arbiter& arbiter() const { return arbiter_; }
    /// Grants per input and cycles each input waited while another one was granted.
    const ArbiterCounters& counters() const { return arbiter_.counters(); }

  private:
    void onEdge() {
        if (!out_.canPush()) return;
        uint64_t mask = 0;
        for (size_t i = 0; i < inputs_.size(); ++i)
            if (inputs_[i]->canPop()) mask |= uint64_t(1) << i;
        int g = arbiter_.grant(mask);
        if (g < 0) return;
        T item = inputs_[g]->pop();
        if constexpr (kHasSourceField<T>) item.source = static_cast<decltype(item.source)>(g);
        out_.push(item);
    }

    std::vector<Channel<T>*> inputs_;
    Channel<T>& out_;
    Arbiter arbiter_;
};

/// Counters of a router.
struct RouterCounters {
    std::vector<uint64_t> routed;  ///< items delivered to each output
    uint64_t blocked_cycles = 0;   ///< cycles the head item waited for a full output
};

// Contract: every rising edge of `clk`, the oldest item of `in` is moved to
// `outputs[item.source]` (or, with a route function, `outputs[route(item)]`) if that channel can
// take it; otherwise it waits (head-of-line blocking, one item per cycle, order kept per
// output). An output index outside the outputs is a std::logic_error. T must have a `source`
// field.
template <class T>
class ChannelRouter : public sc_core::sc_module, public Clocked {
    static_assert(kHasSourceField<T>, "ChannelRouter routes by the item's `source` field");

  public:
    /// Picks an item's output when `source` cannot (e.g. behind a second arbiter, which
    /// overwrites it): from a field the requester set, such as a tag range.
    using Route = size_t (*)(const T& item);

    /// Clock input.
    sc_core::sc_in<bool> clk;

    SC_HAS_PROCESS(ChannelRouter);
    ChannelRouter(sc_core::sc_module_name name, Channel<T>& in, std::vector<Channel<T>*> outputs,
                  Route route = nullptr)
        : sc_core::sc_module(name),
          clk("clk"),
          in_(in),
          outputs_(std::move(outputs)),
          route_(route) {
        if (outputs_.empty())
            throw std::invalid_argument(std::string(this->name()) + ": no outputs");
        for (Channel<T>* c : outputs_)
            if (!c) throw std::invalid_argument(std::string(this->name()) + ": null output");
        counters_.routed.assign(outputs_.size(), 0);
        perCycle(&counters_.blocked_cycles);
        SC_METHOD(onEdge);
        sensitive << clk.pos();
        dont_initialize();
    }

    // Under the activity-driven scheduler (rtl_model/clocked.h): every change is a channel
    // operation, and nothing depends on the cycle number.
    void clockEdge() override { onEdge(); }
    uint64_t quietCycles() const override { return kForever; }
    const char* processName() const override { return name(); }

    const RouterCounters& counters() const { return counters_; }

  private:
    void onEdge() {
        if (!in_.canPop()) return;
        size_t s = route_ ? route_(in_.front()) : size_t(in_.front().source);
        if (s >= outputs_.size())
            throw std::logic_error(std::string(name()) + ": item with source " + std::to_string(s) +
                                   " but only " + std::to_string(outputs_.size()) + " outputs");
        if (!outputs_[s]->canPush()) {
            ++counters_.blocked_cycles;
            return;
        }
        outputs_[s]->push(in_.pop());
        ++counters_.routed[s];
    }

    Channel<T>& in_;
    std::vector<Channel<T>*> outputs_;
    Route route_ = nullptr;
    RouterCounters counters_;
};

}  // namespace rtsim::rtl
