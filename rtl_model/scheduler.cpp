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
    return int(domains_.size()) - 1;
}

void Scheduler::add(Clocked& process, int domain) {
    if (domain < 0 || size_t(domain) >= domains_.size())
        throw std::invalid_argument(std::string(name()) + ": no such clock domain");
    if (process.sched_index_ != SIZE_MAX)
        throw std::logic_error(std::string(name()) + ": " + process.processName() +
                               " added twice");
    process.sched_index_ = procs_.size();
    procs_.push_back({&process, domain, 0, 0});
}

void Scheduler::observe(int domain, CycleObserver& observer) {
    if (domain < 0 || size_t(domain) >= domains_.size())
        throw std::invalid_argument(std::string(name()) + ": no such clock domain");
    observed_ = domain;
    observer_ = &observer;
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

uint64_t Scheduler::nextTime() const {
    uint64_t best = kNever;
    for (const Process& pr : procs_) best = std::min(best, edgeTime(pr.domain, pr.wake));
    if (observer_) {
        const Domain& o = domains_[size_t(observed_)];
        if (neg_cycle_ != kNever) best = std::min(best, neg_cycle_ * o.period + o.neg);
        best = std::min(best, edgeTime(observed_, next_must_));
        best = std::min(best, edgeTime(observed_, next_sync_));
    }
    return best;
}

void Scheduler::run() {
    try {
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
            step(t);
            if (stopped_) {
                syncTime(t);
                stop_time_ = t;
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

void Scheduler::step(uint64_t t) {
    uint64_t obs_cycle = kNever;
    bool obs_ran = false;
    for (Process& pr : procs_) {
        const Domain& d = domains_[size_t(pr.domain)];
        if (pr.wake == kNever || pr.wake * d.period != t) continue;
        const uint64_t c = pr.wake;
        if (pr.acc < c) {
            pr.p->repeatQuiet(c - pr.acc);
            edges_skipped_ += c - pr.acc;
        }
        ChannelBase::current = pr.p;
        pr.p->markCounters();
        pr.p->clockEdge();
        pr.p->settleCounters();
        ChannelBase::current = nullptr;
        ++edges_run_;
        pr.acc = c + 1;
        const uint64_t q = pr.p->quietCycles();
        pr.wake = q >= kNever - c - 1 ? kNever : c + 1 + q;
        if (pr.domain == observed_) obs_ran = true;
    }
    // The update phase: commit, and wake every end of a changed channel for its next edge.
    for (ChannelBase* ch : pending_) {
        ch->commit();
        for (Clocked* e : ch->ends()) {
            Process& pr = procs_[e->sched_index_];
            const uint64_t next = t / domains_[size_t(pr.domain)].period + 1;
            if (next < pr.wake) pr.wake = next;
        }
    }
    pending_.clear();
    if (!observer_) return;
    const Domain& o = domains_[size_t(observed_)];
    if (t % o.period == 0) obs_cycle = t / o.period;
    if (obs_cycle != kNever) {
        if (obs_ran || obs_cycle == next_must_) neg_cycle_ = obs_cycle;
        if (obs_cycle == next_sync_) {
            catchUp(obs_cycle);
            pending_obs_ = obs_cycle * o.period + o.neg;  // read there: SystemC must get there
            next_sync_ = observer_->syncCycle(obs_cycle + 1);
        }
    }
    if (neg_cycle_ != kNever && t == neg_cycle_ * o.period + o.neg) {
        if (neg_cycle_ == next_must_) syncTime(t);  // the watchdog may fire: its report's time
        fallingEdge(t);
    }
}

void Scheduler::fallingEdge(uint64_t t) {
    (void)t;
    const uint64_t c = neg_cycle_;
    neg_cycle_ = kNever;
    const uint64_t idle_before = c - seen_;
    seen_ = c + 1;
    if (observer_->fallingEdge(c, idle_before)) stopped_ = true;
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

void Scheduler::finish() {
    const uint64_t end = stop_time_ == kNever ? sc_core::sc_time_stamp().value() : stop_time_;
    for (Process& pr : procs_) {
        const uint64_t last = end / domains_[size_t(pr.domain)].period;  // edges at <= end ran
        catchUpProcess(pr, last);
    }
}

void Scheduler::rethrow() const {
    if (error_) std::rethrow_exception(error_);
}

}  // namespace rtsim::rtl
