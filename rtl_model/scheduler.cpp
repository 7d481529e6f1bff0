// The activity-driven scheduler (see the contract in scheduler.h).
#include "rtl_model/scheduler.h"

#include <algorithm>
#include <stdexcept>

namespace rtsim::rtl {

Scheduler::Scheduler(sc_core::sc_module_name name) : sc_core::sc_module(name) {
    if (ChannelBase::sink)
        throw std::logic_error(std::string(this->name()) + ": a design has one scheduler");
    ChannelBase::sink = this;
    SC_THREAD(run);
}

Scheduler::~Scheduler() {
    if (ChannelBase::sink == this) ChannelBase::sink = nullptr;
    ChannelBase::current = nullptr;
}

int Scheduler::addDomain(sc_core::sc_time period) {
    Domain d;
    d.period = period.value();
    // As sc_clock places the falling edge (duty cycle 0.5, rounded by sc_time).
    d.neg = (period * 0.5).value();
    if (d.period == 0) throw std::invalid_argument(std::string(name()) + ": zero clock period");
    domains_.push_back(d);
    next_edge_.push_back(0);
    next_edge_time_.push_back(0);
    return int(domains_.size()) - 1;
}

void Scheduler::add(Clocked& process, int domain, bool watched) {
    if (domain < 0 || size_t(domain) >= domains_.size())
        throw std::invalid_argument(std::string(name()) + ": no such clock domain");
    if (process.sched_index_ != SIZE_MAX)
        throw std::logic_error(std::string(name()) + ": " + process.processName() +
                               " added twice");
    process.sched_index_ = procs_.size();
    procs_.push_back({&process, domain, 0, 0, watched});
    wake_time_.push_back(0);
    calendar_.push({0, uint32_t(procs_.size() - 1)});
}

void Scheduler::observe(int domain, CycleObserver& observer, bool only_watched) {
    if (domain < 0 || size_t(domain) >= domains_.size())
        throw std::invalid_argument(std::string(name()) + ": no such clock domain");
    observed_ = domain;
    observer_ = &observer;
    only_watched_ = only_watched;
}

void Scheduler::channelChanged(ChannelBase& ch) { pending_.push_back(&ch); }

void Scheduler::catchUpProcess(Process& pr, uint64_t cycle) {
    if (pr.acc > cycle) return;
    const uint64_t n = cycle + 1 - pr.acc;
    pr.p->repeatQuiet(n);
    edges_skipped_ += n;
    pr.acc = cycle + 1;
}

void Scheduler::catchUp(uint64_t cycle) {
    for (Process& pr : procs_)
        if (pr.domain == observed_) catchUpProcess(pr, cycle);
}

uint64_t Scheduler::earliestWake() {
    // The calendar holds an entry for every wake time set; entries no longer a process's wake
    // time are dropped here.
    while (!calendar_.empty() && calendar_.top().time != wake_time_[calendar_.top().proc])
        calendar_.pop();
    uint64_t best = calendar_.empty() ? kNever : calendar_.top().time;
    for (size_t d = 0; d < domains_.size(); ++d)
        if (soon_any_[d]) best = std::min(best, next_edge_time_[d]);
    return best;
}

uint64_t Scheduler::nextTime() {
    uint64_t best = earliestWake();
    if (observer_) {
        const Domain& o = domains_[size_t(observed_)];
        if (neg_cycle_ != kNever) best = std::min(best, neg_cycle_ * o.period + o.neg);
        // A must-see cycle whose rising edge has passed waits for its falling edge (neg_cycle_).
        if (next_must_ != neg_cycle_) best = std::min(best, edgeTime(observed_, next_must_));
        best = std::min(best, edgeTime(observed_, next_sync_));
    }
    return best;
}

void Scheduler::run() {
    try {
        words_ = (procs_.size() + 63) / 64;
        soon_.assign(domains_.size() * words_, 0);
        soon_any_.assign(domains_.size(), 0);
        due_bits_.assign(words_, 0);
        if (observer_) {
            next_must_ = observer_->mustSee(0);
            next_sync_ = observer_->syncCycle(0);
        }
        for (;;) {
            const uint64_t t = nextTime();
            if (t == kNever) {  // nothing can ever happen again
                stopped_ = true;
                stop_time_ = now_;
                return;
            }
            // SystemC's time follows only where another process could look: past a sync
            // cycle's falling edge (the samplers read there), at every yield point (so that
            // sc_start slices end), and before a stop.
            if (t > pending_obs_ || t >= next_yield_) {
                syncTime(t);
                pending_obs_ = kNever;
                while (next_yield_ <= t) next_yield_ += yield_every_;
            }
            now_ = t;
            step(t);  // (now_ may move on to the falling edge it saw)
            if (stopped_) {
                syncTime(now_);
                stop_time_ = now_;
                sc_core::sc_stop();
                return;
            }
        }
    } catch (const sc_core::sc_unwind_exception&) {
        throw;  // SystemC ending the thread
    } catch (...) {
        ChannelBase::current = nullptr;
        error_ = std::current_exception();
        stopped_ = true;
        stop_time_ = now_;
        sc_core::sc_stop();
    }
}

void Scheduler::setWake(size_t i, uint64_t cycle) {
    procs_[i].wake = cycle;
    wake_time_[i] = edgeTime(procs_[i].domain, cycle);
    if (cycle == kNever) return;
    const size_t d = size_t(procs_[i].domain);
    if (cycle == next_edge_[d]) {  // the common case: the next edge
        soon_[d * words_ + i / 64] |= uint64_t(1) << (i % 64);
        soon_any_[d] = 1;
    } else {
        calendar_.push({wake_time_[i], uint32_t(i)});
    }
}

void Scheduler::step(uint64_t t) {
    uint64_t obs_cycle = kNever;
    bool obs_ran = false;
    watched_now_.clear();
    // The processes due now: the next-edge sets of the domains with an edge now, and the
    // calendar's entries for now; run in the order they were added (as SystemC runs them).
    // Each domain's next edge moves on past t: where the processes run now and the ends of
    // the channels they change wake next.
    for (size_t d = 0; d < domains_.size(); ++d) {
        if (t < next_edge_time_[d]) continue;
        if (t == next_edge_time_[d] && soon_any_[d]) {
            uint64_t* set = &soon_[d * words_];
            for (size_t w = 0; w < words_; ++w) {
                due_bits_[w] |= set[w];
                set[w] = 0;
            }
            soon_any_[d] = 0;
        }
        const uint64_t p = domains_[d].period;
        next_edge_[d] = t - next_edge_time_[d] < p ? next_edge_[d] + 1 : t / p + 1;
        next_edge_time_[d] = next_edge_[d] * p;
    }
    while (!calendar_.empty() && calendar_.top().time == t) {
        const uint32_t i = calendar_.top().proc;
        calendar_.pop();
        if (wake_time_[i] == t) due_bits_[i / 64] |= uint64_t(1) << (i % 64);  // else stale
    }
    due_.clear();
    for (size_t w = 0; w < words_; ++w) {
        for (uint64_t m = due_bits_[w]; m; m &= m - 1) {
            const uint32_t i = uint32_t(w * 64 + unsigned(__builtin_ctzll(m)));
            wake_time_[i] = kRunning;  // any other calendar entry for now is stale
            due_.push_back(i);
        }
        due_bits_[w] = 0;
    }
    for (const uint32_t i : due_) {
        Process& pr = procs_[i];
        const uint64_t c = pr.wake;
        if (pr.acc < c) {
            pr.p->repeatQuiet(c - pr.acc);
            edges_skipped_ += c - pr.acc;
            pr.acc = c;  // (an edge that throws stays counted as far as it got)
        }
        ChannelBase::current = pr.p;
        pr.p->markCounters();
        pr.p->clockEdge();
        ChannelBase::current = nullptr;
        ++edges_run_;
        ++pr.runs;
        pr.acc = c + 1;
        const uint64_t q = pr.p->quietCycles();
        // Its counters' steps matter only if edges are to be repeated (q > 0).
        if (q > 0) pr.p->settleCounters();
        setWake(i, q >= kNever - c - 1 ? kNever : c + 1 + q);
        if (pr.domain == observed_) {
            if (pr.watched) {
                obs_ran = true;
                watched_now_.push_back(i);
            } else if (!only_watched_) {
                obs_ran = true;
            }
        }
    }
    // The update phase: commit, and wake every end of a changed channel for its next edge
    // (each domain's next edge after t).
    for (ChannelBase* ch : pending_) {
        ch->commit();
        for (const ChannelBase::End& e : ch->ends()) {
            if (!ch->wakes(e.roles)) continue;
            const size_t i = e.process->sched_index_;
            const uint64_t next = next_edge_[size_t(procs_[i].domain)];
            if (next < procs_[i].wake) setWake(i, next);
        }
        ch->roomSeen();
    }
    pending_.clear();
    if (!observer_) return;
    const Domain& o = domains_[size_t(observed_)];
    const size_t od = size_t(observed_);
    if (next_edge_time_[od] - o.period == t) obs_cycle = next_edge_[od] - 1;  // a rising edge
    if (obs_cycle != kNever) {
        if (obs_ran || obs_cycle == next_must_) {
            neg_cycle_ = obs_cycle;
            neg_watched_.swap(watched_now_);
        }
        if (obs_cycle == next_sync_) {
            catchUp(obs_cycle);
            pending_obs_ = obs_cycle * o.period + o.neg;  // read there: SystemC must get there
            next_sync_ = observer_->syncCycle(obs_cycle + 1);
        }
    }
    if (neg_cycle_ == kNever) return;
    const uint64_t tn = neg_cycle_ * o.period + o.neg;
    if (t != tn) {
        // The falling edge is seen now, without a step of its own, if that step would do
        // nothing else: no process wakes up to it, and SystemC need not stop before it.
        if (tn >= next_yield_ || (pending_obs_ != kNever && tn > pending_obs_) ||
            earliestWake() <= tn)
            return;
        now_ = tn;
    }
    if (neg_cycle_ == next_must_) syncTime(tn);  // the watchdog may fire: its report's time
    fallingEdge();
}

void Scheduler::fallingEdge() {
    const uint64_t c = neg_cycle_;
    neg_cycle_ = kNever;
    const uint64_t idle_before = c - seen_;
    seen_ = c + 1;
    if (observer_->fallingEdge(c, idle_before, neg_watched_)) stopped_ = true;
    next_must_ = observer_->mustSee(seen_);
}

void Scheduler::syncTime(uint64_t t) {
    const uint64_t now = sc_core::sc_time_stamp().value();
    if (t > now) sc_core::wait(sc_core::sc_time::from_value(t - now));
}

void Scheduler::setYieldEvery(sc_core::sc_time every) {
    yield_every_ = std::max<uint64_t>(1, every.value());
    next_yield_ = yield_every_;
}

uint64_t Scheduler::fallingEdgesUpTo(int domain, uint64_t time) const {
    const Domain& d = domains_.at(size_t(domain));
    return time >= d.neg ? (time - d.neg) / d.period + 1 : 0;
}

void Scheduler::finish() {
    const uint64_t end = stop_time_ == kNever ? sc_core::sc_time_stamp().value() : stop_time_;
    for (Process& pr : procs_) {
        // Edges at <= end ran; after an error, the edges at `end` that had not run yet did
        // not (as when an exception leaves a SystemC delta cycle).
        const uint64_t p = domains_[size_t(pr.domain)].period;
        if (error_ && end % p == 0) {
            if (end / p > 0) catchUpProcess(pr, end / p - 1);
        } else {
            catchUpProcess(pr, end / p);
        }
    }
}

uint64_t Scheduler::edgesRunOf(const Clocked& process) const {
    return process.sched_index_ < procs_.size() ? procs_[process.sched_index_].runs : 0;
}

void Scheduler::rethrow() const {
    if (error_) std::rethrow_exception(error_);
}

}  // namespace rtsim::rtl
