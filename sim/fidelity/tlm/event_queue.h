// The tlm model's event queue: events popped in (time, order) order, the order a binary heap
// with that comparison gives, at a near-constant cost per event.
//
// A calendar (bucket) queue. The event loop's time only grows, and almost every event is
// scheduled within a few hundred cycles of the present. So events fall into a ring of
// kBuckets one-cycle buckets, indexed by the integer cycle of their time, for the cycles
// [base, base + kBuckets); a bucket keeps its events sorted by (time, order), and as `order`
// grows with every event scheduled, a new event almost always goes at its bucket's back. A
// bitmap of the non-empty buckets finds the next one. Events further ahead wait in a binary
// heap and move into the ring when their cycle enters it.
//
// The contract: every event pushed has a time >= the time of the last event popped, and no
// two events share an order. Then pop() returns them in exactly the order of a min-heap on
// (time, order) (`TlmEventQueue.*` checks it against std::priority_queue).
#pragma once

#include <array>
#include <cstdint>
#include <queue>
#include <stdexcept>
#include <vector>

namespace rtsim::tlm {

/// E has `double t` (>= 0, chip cycles) and `uint64_t order` (unique: ties in t go to the
/// lower order).
template <class E>
class EventQueue {
public:
    /// One-cycle buckets in the ring: events up to this many cycles ahead skip the heap.
    static constexpr uint64_t kBuckets = 1024;

    bool empty() const { return size_ == 0; }
    size_t size() const { return size_; }

    /// Schedule `e` (e.t >= the time last popped).
    void push(const E& e) {
        const uint64_t c = cycleOf(e.t);
        if (c < base_) throw std::logic_error("EventQueue: an event scheduled in the past");
        ++size_;
        if (c < base_ + kBuckets)
            insert(e, c);
        else
            far_.push(e);
    }

    /// The earliest event (needs !empty()): lowest time, then lowest order.
    const E& top() {
        settle();
        const Bucket& b = ring_[base_ & kMask];
        return b.events[b.head];
    }

    /// Remove the earliest event.
    void pop() {
        settle();
        Bucket& b = ring_[base_ & kMask];
        if (++b.head == b.events.size()) {
            b.events.clear();
            b.head = 0;
            bits_[(base_ & kMask) / 64] &= ~(uint64_t(1) << (base_ % 64));
        }
        --size_;
        --in_ring_;
    }

private:
    static constexpr uint64_t kMask = kBuckets - 1;
    static_assert((kBuckets & kMask) == 0 && kBuckets % 64 == 0);

    struct Bucket {
        std::vector<E> events;  ///< sorted by (t, order); [head, end) are queued
        size_t head = 0;
    };
    struct Later {
        bool operator()(const E& a, const E& b) const { return before(b, a); }
    };

    static bool before(const E& a, const E& b) {
        return a.t != b.t ? a.t < b.t : a.order < b.order;
    }
    static uint64_t cycleOf(double t) { return uint64_t(t); }  // t >= 0: its floor

    /// Into the bucket of cycle c (in the ring's window), keeping it sorted.
    void insert(const E& e, uint64_t c) {
        Bucket& b = ring_[c & kMask];
        b.events.push_back(e);
        size_t i = b.events.size() - 1;
        while (i > b.head && before(e, b.events[i - 1])) {
            b.events[i] = b.events[i - 1];
            --i;
        }
        b.events[i] = e;
        bits_[(c & kMask) / 64] |= uint64_t(1) << (c % 64);
        ++in_ring_;
    }

    /// Move base_ to the earliest non-empty bucket (needs !empty()), bringing the heap's
    /// events into the ring as their cycles enter its window.
    void settle() {
        if (!ring_[base_ & kMask].events.empty()) return;
        if (in_ring_ == 0) {
            base_ = cycleOf(far_.top().t);
        } else {
            base_ = nextOccupied();
        }
        while (!far_.empty() && cycleOf(far_.top().t) < base_ + kBuckets) {
            insert(far_.top(), cycleOf(far_.top().t));
            far_.pop();
        }
    }

    /// The first cycle at or after base_ whose bucket holds events (some does).
    uint64_t nextOccupied() const {
        const uint64_t start = base_ & kMask;
        for (uint64_t k = 0; k <= kBuckets / 64; ++k) {
            const uint64_t word = ((start / 64) + k) % (kBuckets / 64);
            uint64_t w = bits_[word];
            if (k == 0) w &= ~uint64_t(0) << (start % 64);  // from base_ on in the first word
            if (w == 0) continue;
            const uint64_t slot = word * 64 + uint64_t(__builtin_ctzll(w));
            return base_ + ((slot - start) & kMask);
        }
        throw std::logic_error("EventQueue: no occupied bucket");
    }

    std::array<Bucket, kBuckets> ring_{};
    std::array<uint64_t, kBuckets / 64> bits_{};
    std::priority_queue<E, std::vector<E>, Later> far_;
    uint64_t base_ = 0;    ///< the cycle of the ring's first bucket
    size_t size_ = 0;      ///< events queued
    size_t in_ring_ = 0;   ///< of them, in the ring
};

}  // namespace rtsim::tlm
