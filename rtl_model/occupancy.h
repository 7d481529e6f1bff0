// Resource occupancy, the timing currency of the tlm fidelity mode (sim/fidelity/tlm/tlm_model.h): no
// clock ticks, only bookings of busy time on the servers a transaction passes through.
//
//  - Calendar: one server's busy intervals, in the caller's time unit (chip or DRAM cycles).
//    reserve(t, d) books the first gap of length d that starts at or after t and returns its
//    start, whatever order bookings are made in: a booking made early for a late time leaves
//    the gap before it to later requests for earlier times (so transactions computed ahead of
//    the event order queue behind nothing that has not yet happened). busy() is the booked
//    total. forget(t) drops intervals that end before t; the caller promises that no booking
//    starts before t afterwards (the event loop's time only grows).
//  - Pool: k identical servers (cache ports, IDs per cycle); a booking takes the one on which
//    it starts earliest (ties: the lowest index).
//  - Slots: k tokens held for a span known only after the start (MSHRs, requests in flight,
//    job buffers): acquire(t) hands out the token free earliest and returns max(t, its free
//    time); release(end) gives a token back, busy until end. Every acquire is paired with
//    one release, and acquire needs available(): some token's release is known (a caller
//    whose holders release only at later events queues its waiters itself). Unlike a
//    Calendar it does not fill gaps: a token is free from the end of its last holder on.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <iterator>
#include <queue>
#include <vector>

namespace rtsim::tlm {

class Calendar {
public:
    /// Book d >= 0 units at the first gap starting at or after t; returns the start (t when d
    /// is 0: nothing is booked).
    double reserve(double t, double d) {
        if (d <= 0) return t;
        size_t i = 0;
        const double s = find(t, d, i);
        const double e = s + d;
        // busy_[i] is the first interval starting at or after e, busy_[i - 1] ends <= s.
        const bool joins_prev = i > head_ && busy_[i - 1].second == s;
        const bool joins_next = i < busy_.size() && busy_[i].first == e;
        if (joins_prev && joins_next) {
            busy_[i - 1].second = busy_[i].second;
            busy_.erase(busy_.begin() + std::ptrdiff_t(i));
        } else if (joins_prev) {
            busy_[i - 1].second = e;
        } else if (joins_next) {
            busy_[i].first = s;
        } else {
            busy_.insert(busy_.begin() + std::ptrdiff_t(i), {s, e});
        }
        total_ += d;
        return s;
    }
    /// Mark [s, e) busy wherever it is not already (a stall: the server does nothing else
    /// meanwhile); counts only the newly covered time as busy.
    void occupy(double s, double e) {
        if (e <= s) return;
        const size_t lo = firstEnding(s, true);
        double ns = s, ne = e, covered = 0;
        size_t j = lo;
        for (; j < busy_.size() && busy_[j].first <= ne; ++j) {
            ns = std::min(ns, busy_[j].first);
            ne = std::max(ne, busy_[j].second);
            covered += busy_[j].second - busy_[j].first;
        }
        total_ += (ne - ns) - covered;
        if (j == lo) {
            busy_.insert(busy_.begin() + std::ptrdiff_t(lo), {ns, ne});
        } else {
            busy_[lo] = {ns, ne};
            busy_.erase(busy_.begin() + std::ptrdiff_t(lo) + 1, busy_.begin() + std::ptrdiff_t(j));
        }
    }
    /// Where reserve(t, d) would start, booking nothing.
    double earliest(double t, double d) const {
        size_t i = 0;
        return find(t, d, i);
    }
    /// Drop the intervals ending before t.
    void forget(double t) {
        while (head_ < busy_.size() && busy_[head_].second < t) ++head_;
        if (head_ > 64 && head_ * 2 > busy_.size()) {
            busy_.erase(busy_.begin(), busy_.begin() + std::ptrdiff_t(head_));
            head_ = 0;
        }
    }
    /// Units booked in all.
    double busy() const { return total_; }

private:
    /// The first gap of d at or after t; i = the index of the first interval after it.
    double find(double t, double d, size_t& i) const {
        // The first interval ending after t (bookings mostly come after the last one).
        if (busy_.size() > head_ && busy_.back().second <= t) {
            i = busy_.size();
            return t;
        }
        i = firstEnding(t, false);
        while (i < busy_.size() && busy_[i].first < t + d) {
            t = std::max(t, busy_[i].second);
            ++i;
        }
        return t;
    }

    /// Index of the first live interval ending after t (or at t, with `at_too`).
    size_t firstEnding(double t, bool at_too) const {
        const auto before = [&](const std::pair<double, double>& x) {
            return x.second < t || (!at_too && x.second == t);
        };
        // Bookings are mostly for times near the latest ones: look at the last few intervals
        // first, then search the rest.
        size_t lo = head_, hi = busy_.size();
        for (int k = 0; k < 4 && hi > lo; ++k, --hi)
            if (before(busy_[hi - 1])) return hi;
        while (lo < hi) {
            const size_t mid = (lo + hi) / 2;
            if (before(busy_[mid]))
                lo = mid + 1;
            else
                hi = mid;
        }
        return lo;
    }

    std::vector<std::pair<double, double>> busy_;  ///< [start, end), sorted, not touching
    size_t head_ = 0;  ///< intervals before it are forgotten
    double total_ = 0;
};

class Pool {
public:
    explicit Pool(uint32_t servers = 1) : cal_(std::max<uint32_t>(1, servers)) {}
    /// Book d units on the server where they start earliest at or after t; returns the start.
    double reserve(double t, double d) {
        if (cal_.size() == 1) return cal_[0].reserve(t, d);
        size_t best = 0;
        earliestOn(t, d, best);
        return cal_[best].reserve(t, d);
    }
    /// Where reserve(t, d) would start, booking nothing.
    double earliest(double t, double d) const {
        size_t best = 0;
        return earliestOn(t, d, best);
    }
    /// Mark every server busy over [s, e) (Calendar::occupy): nothing else starts meanwhile
    /// (a stalled in-order input).
    void occupyAll(double s, double e) {
        for (Calendar& c : cal_) c.occupy(s, e);
    }
    void forget(double t) {
        for (Calendar& c : cal_) c.forget(t);
    }
    /// Units booked, summed over the servers.
    double busy() const {
        double b = 0;
        for (const Calendar& c : cal_) b += c.busy();
        return b;
    }
    uint32_t servers() const { return uint32_t(cal_.size()); }

private:
    std::vector<Calendar> cal_;

    /// The earliest start of d at or after t over the servers, and the first server giving it.
    double earliestOn(double t, double d, size_t& best) const {
        double start = cal_[0].earliest(t, d);
        for (size_t i = 1; i < cal_.size() && start > t; ++i) {
            const double s = cal_[i].earliest(t, d);
            if (s < start) {
                start = s;
                best = i;
            }
        }
        return start;
    }
};

class Slots {
public:
    explicit Slots(uint32_t tokens = 1) {
        for (uint32_t i = 0; i < std::max<uint32_t>(1, tokens); ++i) free_.push(0.0);
    }
    /// Whether a token can be taken: one is free, or its holder has said when it will be.
    bool available() const { return !free_.empty(); }
    /// Take the token free earliest (needs available()): returns when the holder may start
    /// (>= t).
    double acquire(double t) {
        const double f = free_.top();
        free_.pop();
        return std::max(t, f);
    }
    /// When the token free earliest is free (needs available()).
    double earliestFree() const { return free_.top(); }
    /// Give a token back, free from `end` on.
    void release(double end) { free_.push(end); }

private:
    std::priority_queue<double, std::vector<double>, std::greater<double>> free_;
};

}  // namespace rtsim::tlm
