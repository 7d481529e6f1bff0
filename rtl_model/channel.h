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
// each commit wakes the processes whose next edge it can change, for that edge: the consumers
// (processes that looked at its items) at every commit, the producers (processes that looked
// at its room) at a commit with pushes (their own), and at a commit with pops only if one of
// them found the channel full or read its occupancy since the last such wake. Nothing else
// changes.
#pragma once

#include <cstddef>
#include <cstdint>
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

    /// What a process did with the channel: looked at its room, at its items (or both).
    enum Role : uint8_t { kProducer = 1, kConsumer = 2 };
    struct End {
        Clocked* process;
        uint8_t roles;
    };
    /// The processes that touched this channel, in order of first touch, with their roles.
    const std::vector<End>& ends() const { return ends_; }
    /// Commits this cycle's pushes and pops (the scheduler's update phase).
    void commit() {
        committed_pushes_ = pending_pushes_;
        committed_pops_ = pending_pops_;
        pending_pushes_ = pending_pops_ = false;
        update();
    }
    /// Which processes the last commit() can have changed the next edge of (see the top).
    bool wakes(uint8_t roles) const {
        return ((roles & kConsumer) && (committed_pushes_ || committed_pops_)) ||
               ((roles & kProducer) && (committed_pushes_ || (committed_pops_ && room_watched_)));
    }
    /// After waking the ends of a commit with pops: the producers saw the new room.
    void roomSeen() {
        if (committed_pops_) room_watched_ = false;
    }

  protected:
    explicit ChannelBase(const char* name) : sc_core::sc_prim_channel(name) {}
    /// Channel::trackItemsIn()'s bit: set while the channel holds committed items.
    void noteItems(bool has_items) {
        if (!items_mask_) return;
        if (has_items)
            *items_mask_ |= items_bit_;
        else
            *items_mask_ &= ~items_bit_;
    }
    void touch(uint8_t role) const {
        if (current && (current != last_toucher_ || !(last_roles_ & role))) noteEnd(role);
    }
    /// A producer's decision depended on the room (full, or the occupancy read).
    void watchRoom() const {
        if (current) room_watched_ = true;
    }
    void requestUpdate(bool push) {
        (push ? pending_pushes_ : pending_pops_) = true;
        requestUpdate();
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
    uint64_t* items_mask_ = nullptr;  ///< Channel::trackItemsIn()
    uint64_t items_bit_ = 0;

  private:
    void noteEnd(uint8_t role) const {
        last_toucher_ = current;
        for (End& e : ends_)
            if (e.process == current) {
                e.roles |= role;
                last_roles_ = e.roles;
                return;
            }
        ends_.push_back({current, role});
        last_roles_ = role;
    }
    mutable std::vector<End> ends_;
    mutable Clocked* last_toucher_ = nullptr;
    mutable uint8_t last_roles_ = 0;
    mutable bool room_watched_ = false;
    bool pending_pushes_ = false, pending_pops_ = false;
    bool committed_pushes_ = false, committed_pops_ = false;
};

template <class T>
class Channel : public ChannelBase {
public:
    /// `depth` >= 1 items.
    Channel(const char* name, size_t depth) : ChannelBase(name), depth_(depth) {
        if (depth == 0) throw std::invalid_argument(std::string(name) + ": channel depth must be >= 1");
        ring_.resize(depth);
    }

    size_t depth() const { return depth_; }
    /// Committed items (what every unit sees this cycle).
    size_t size() const {
        touch(kProducer | kConsumer);
        watchRoom();
        return count_;
    }
    bool empty() const {
        touch(kProducer | kConsumer);
        watchRoom();
        return count_ == 0;
    }

    // ---- producer side ----
    bool canPush() const {
        touch(kProducer);
        const bool room = count_ + staged_ < depth_;
        if (!room) watchRoom();
        return room;
    }
    void push(const T& item) {
        if (!canPush()) throw std::logic_error(std::string(name()) + ": push to a full channel");
        ring_[slot(count_ + staged_)] = item;  // behind the committed items, room checked
        ++staged_;
        requestUpdate(true);
    }

    // ---- consumer side ----
    bool canPop() const {
        touch(kConsumer);
        return pops_ < count_;
    }
    /// The oldest item not yet popped this cycle.
    const T& front() const {
        if (!canPop()) throw std::logic_error(std::string(name()) + ": front of an empty channel");
        return ring_[slot(pops_)];
    }
    T pop() {
        T item = front();
        ++pops_;
        requestUpdate(false);
        return item;
    }

    const ChannelCounters& counters() const { return counters_; }

    /// Keeps bit `bit` of `*mask` equal to "the channel holds committed items", from now on
    /// and after every commit: a consumer of many channels then visits only those with items
    /// (its first look at each still counts it among the channel's ends: see touch()).
    void trackItemsIn(uint64_t* mask, uint64_t bit) {
        items_mask_ = mask;
        items_bit_ = bit;
        noteItems(count_ != 0);
    }

    /// Called once per cycle by the clock's observer (sim/) so that occupancy statistics count
    /// idle cycles too; harmless if never called.
    void sampleCycle() {
        ++counters_.cycles;
        counters_.occupancy_sum += count_;
        if (count_ == depth_) ++counters_.full_cycles;
    }

    /// Backdoor for tests and checks: every committed item, oldest first (no timing effect).
    std::vector<T> peekAll() const {
        std::vector<T> all;
        for (size_t i = 0; i < count_; ++i) all.push_back(ring_[slot(i)]);
        return all;
    }

protected:
    void update() override {
        // Pops leave the front; the staged items already sit behind the committed ones.
        head_ = slot(pops_);
        count_ = count_ - pops_ + staged_;
        counters_.pops += pops_;
        counters_.pushes += staged_;
        pops_ = 0;
        staged_ = 0;
        update_requested_ = false;
        if (count_ > counters_.max_occupancy) counters_.max_occupancy = count_;
        noteItems(count_ != 0);
    }

private:
    /// Ring index of the i-th item from the oldest committed one.
    size_t slot(size_t i) const {
        const size_t k = head_ + i;
        return k >= depth_ ? k - depth_ : k;
    }

    size_t depth_;
    std::vector<T> ring_;  ///< depth slots: count_ committed items from head_, then staged_ pushed
    size_t head_ = 0;      ///< slot of the oldest committed item
    size_t count_ = 0;     ///< committed items
    size_t staged_ = 0;    ///< pushed this cycle
    size_t pops_ = 0;      ///< popped this cycle
    ChannelCounters counters_;
};

}  // namespace rtsim::rtl
