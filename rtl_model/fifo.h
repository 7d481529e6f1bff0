// A growable first-in first-out queue in one ring buffer: a unit's internal queue (a cache's
// responses waiting for their cycle, the results in an intersection unit's pipeline).
//
// Why not std::deque: its blocks hold max(512 bytes, one item), so a queue of line-sized
// payloads (rtl::MemRequest / MemResponse, about 280 bytes) allocates and frees a block for
// nearly every push and pop. Here the buffer only grows (to a power of two) and is reused:
// once it has reached a queue's largest size, pushes and pops allocate nothing.
//
// Contract: items keep their order; index 0 is the oldest (front); references stay valid
// until the next push.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <utility>
#include <vector>

namespace rtsim::rtl {

template <class T>
class Fifo {
  public:
    size_t size() const { return count_; }
    bool empty() const { return count_ == 0; }

    /// The i-th item from the oldest (0 = front).
    T& operator[](size_t i) { return buf_[slot(i)]; }
    const T& operator[](size_t i) const { return buf_[slot(i)]; }
    T& front() { return (*this)[0]; }
    const T& front() const { return (*this)[0]; }
    T& back() { return (*this)[count_ - 1]; }
    const T& back() const { return (*this)[count_ - 1]; }

    void push_back(const T& item) {
        if (count_ == buf_.size()) grow();
        buf_[slot(count_)] = item;
        ++count_;
    }
    void pop_front() {
        if (count_ == 0) throw std::logic_error("Fifo: pop_front of an empty queue");
        head_ = slot(1);
        --count_;
    }
    void pop_back() {
        if (count_ == 0) throw std::logic_error("Fifo: pop_back of an empty queue");
        --count_;
    }
  private:
    size_t slot(size_t i) const { return (head_ + i) & (buf_.size() - 1); }
    void grow() {
        std::vector<T> bigger(buf_.empty() ? 4 : 2 * buf_.size());
        for (size_t i = 0; i < count_; ++i) bigger[i] = std::move(buf_[slot(i)]);
        buf_.swap(bigger);
        head_ = 0;
    }

    std::vector<T> buf_;  ///< a power of two slots (or none)
    size_t head_ = 0;     ///< slot of the oldest item
    size_t count_ = 0;
};

/// Moves `queue`'s items, oldest first, into `out` (a Channel: canPush / push) while it has
/// room; returns true if items stay behind because `out` is full.
template <class T, class Out>
bool sendWhileRoom(Fifo<T>& queue, Out& out) {
    while (!queue.empty()) {
        if (!out.canPush()) return true;
        out.push(queue.front());
        queue.pop_front();
    }
    return false;
}

}  // namespace rtsim::rtl
