// The per-thread traversal stack memory: `threads` stacks of `depth` entries of a POD Entry
// (a kd-tree node address with its far-child interval and lane mask, chosen by the traversal
// unit). Function only: the traversal unit's step decides when a push or pop happens and what
// it costs; this records the contents and how deep each stack went.
//
// Contract: push / pop / top act on one thread's stack at once (no registered semantics: the
// owning unit is the only user). A push onto a full stack is a StackOverflow naming the thread
// and the depth — never silent; pop or top of an empty stack is a StackUnderflow. A thread id
// outside 0 .. threads-1 is a std::out_of_range.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace rtsim::rtl {

/// A push onto a full per-thread stack.
class StackOverflow : public std::runtime_error {
  public:
    StackOverflow(const std::string& who, unsigned thread, unsigned depth)
        : std::runtime_error(who + ": stack overflow of thread " + std::to_string(thread) +
                             " (depth " + std::to_string(depth) + " entries)"),
          thread_(thread),
          depth_(depth) {}
    unsigned thread() const { return thread_; }
    unsigned depth() const { return depth_; }

  private:
    unsigned thread_;
    unsigned depth_;
};

/// A pop or top of an empty per-thread stack.
class StackUnderflow : public std::logic_error {
  public:
    StackUnderflow(const std::string& who, unsigned thread)
        : std::logic_error(who + ": pop of the empty stack of thread " + std::to_string(thread)),
          thread_(thread) {}
    unsigned thread() const { return thread_; }

  private:
    unsigned thread_;
};

/// Counters of a stack memory.
struct StackCounters {
    uint64_t pushes = 0;          ///< entries pushed, all threads
    uint64_t pops = 0;            ///< entries popped, all threads
    uint64_t max_depth_used = 0;  ///< deepest any thread's stack has been, in entries
};

template <class Entry>
class StackMemory {
  public:
    /// `name` for messages; `threads` >= 1 stacks of `depth` >= 1 entries.
    StackMemory(std::string name, unsigned threads, unsigned depth)
        : name_(std::move(name)),
          threads_(threads),
          depth_(depth),
          entries_(size_t(threads) * depth),
          sizes_(threads, 0),
          max_sizes_(threads, 0) {
        if (threads == 0 || depth == 0)
            throw std::invalid_argument(name_ + ": stack memory needs threads >= 1 and depth >= 1");
    }

    unsigned threads() const { return threads_; }
    unsigned depth() const { return depth_; }
    /// Entries on `thread`'s stack.
    unsigned size(unsigned thread) const { return sizes_[check(thread)]; }
    bool empty(unsigned thread) const { return size(thread) == 0; }
    bool full(unsigned thread) const { return size(thread) == depth_; }

    void push(unsigned thread, const Entry& e) {
        unsigned& n = sizes_[check(thread)];
        if (n == depth_) throw StackOverflow(name_, thread, depth_);
        entries_[size_t(thread) * depth_ + n] = e;
        ++n;
        ++counters_.pushes;
        if (n > max_sizes_[thread]) max_sizes_[thread] = n;
        if (n > counters_.max_depth_used) counters_.max_depth_used = n;
    }
    const Entry& top(unsigned thread) const {
        unsigned n = sizes_[check(thread)];
        if (n == 0) throw StackUnderflow(name_, thread);
        return entries_[size_t(thread) * depth_ + n - 1];
    }
    Entry pop(unsigned thread) {
        Entry e = top(thread);
        --sizes_[thread];
        ++counters_.pops;
        return e;
    }
    /// Empties one thread's stack (a packet finished).
    void clear(unsigned thread) { sizes_[check(thread)] = 0; }
    /// Drop the thread's entries above the first `size` (uncounted, like clear).
    void truncate(unsigned thread, unsigned size) {
        unsigned& n = sizes_[check(thread)];
        if (size < n) n = size;
    }

    /// Deepest `thread`'s stack has been.
    unsigned maxDepthUsed(unsigned thread) const { return max_sizes_[check(thread)]; }
    const StackCounters& counters() const { return counters_; }

  private:
    unsigned check(unsigned thread) const {
        if (thread >= threads_)
            throw std::out_of_range(name_ + ": thread " + std::to_string(thread) + " outside 0.." +
                                    std::to_string(threads_ - 1));
        return thread;
    }

    std::string name_;
    unsigned threads_;
    unsigned depth_;
    std::vector<Entry> entries_;  ///< thread t's stack at [t·depth, t·depth + size)
    std::vector<unsigned> sizes_;
    std::vector<unsigned> max_sizes_;
    StackCounters counters_;
};

}  // namespace rtsim::rtl
