// The activity-driven scheduler: runs clocked processes (rtl_model/clocked.h) on the rising
// edges of their clock domains, but only on the edges at which something can change, and jumps
// SystemC time over the edges at which nothing can.
//
// Contract (every cycle the same as under plain sc_clocks, with registered channels):
//  - Each domain has a period (a SystemC time, as sc_clock rounds it) and its rising edge c
//    at c x period, from time 0; at one time, the edges of every domain due then run together
//    (in any order), then every channel touched is committed (rtl_model/channel.h), then, if
//    the time is a falling edge of the observed domain, the observer sees it.
//  - A process runs at its next edge after it ran (quietCycles() == 0), at the edge it named
//    (quietCycles() == N: N edges later), or at the next edge after a commit of a channel it
//    touched, whichever comes first. The edges it does not run are accounted as quiet repeats
//    (Clocked::repeatQuiet) when it runs next, when the observer asks for a catch-up, and at
//    the end.
//  - The observer (the frame controller and watchdog of one domain) sees the falling edge of
//    every cycle of its domain in which a process of that domain ran (with only_watched, a
//    watched one), and of every cycle it asks to see (mustSee()); the cycles in between are
//    reported to it as idle, in one number.
//    It may stop the simulation at a falling edge: the edges of other domains due up to that
//    time have run (as under sc_stop at that falling edge).
//  - Sync cycles (syncCycle()): at such a cycle, after its rising edge, every process of the
//    observed domain is caught up, so that anything sampling counters at its falling edge
//    (time series, VCD) reads them exact.
//  - An exception thrown by a process stops the simulation; error() rethrows it.
#pragma once

#include <cstdint>
#include <exception>
#include <queue>
#include <string>
#include <vector>

#include <systemc>

#include "rtl_model/channel.h"
#include "rtl_model/clocked.h"

namespace rtsim::rtl {

/// What the scheduler tells and asks the owner of the observed domain.
class CycleObserver {
  public:
    virtual ~CycleObserver() = default;
    /// The falling edge of cycle `cycle`, after `idle_before` cycles nobody ran in (and whose
    /// falling edges were not shown); `watched_ran`: the ids (Scheduler::idOf) of the processes
    /// added as watched that ran in it. Returns true to stop the simulation here.
    virtual bool fallingEdge(uint64_t cycle, uint64_t idle_before,
                             const std::vector<size_t>& watched_ran) = 0;
    /// The first cycle >= `from` whose falling edge must be seen even if nothing runs
    /// (a watchdog limit; UINT64_MAX: none).
    virtual uint64_t mustSee(uint64_t from) const = 0;
    /// The first cycle >= `from` after whose rising edge every process must be caught up
    /// (UINT64_MAX: none).
    virtual uint64_t syncCycle(uint64_t from) const = 0;
};

class Scheduler : public sc_core::sc_module, private ChannelBase::CommitSink {
  public:
    static constexpr uint64_t kNever = UINT64_MAX;

    SC_HAS_PROCESS(Scheduler);
    /// One scheduler per design; while it exists, every channel commits through it.
    explicit Scheduler(sc_core::sc_module_name name);
    ~Scheduler() override;

    /// A clock domain of the given period (from rtl::ClockDomain::period); returns its id.
    int addDomain(sc_core::sc_time period);
    /// A process on `domain`'s rising edges (before the simulation starts); `watched`: the
    /// observer is told of the cycles it ran in (a watchdog's units).
    void add(Clocked& process, int domain, bool watched = false);
    /// The observer of `domain`'s falling edges (one per scheduler); `only_watched`: it need
    /// not see the cycles in which only unwatched processes ran (they are idle to it).
    void observe(int domain, CycleObserver& observer, bool only_watched = false);

    /// Catches every process of the observed domain up to the end of `cycle` (its edges not
    /// run are accounted as quiet repeats); for observers that read counters.
    void catchUp(uint64_t cycle);
    /// After the simulation: every process accounted up to the time it stopped.
    void finish();
    /// Rethrows the exception a process threw, if any.
    void rethrow() const;
    /// SystemC time is brought up to the scheduler's at least this often (so that sc_start
    /// with a duration returns; default: never needed).
    void setYieldEvery(sc_core::sc_time every);
    /// The time the simulation stopped at (SystemC time units; after it stopped).
    uint64_t stopTime() const { return stop_time_; }
    /// Falling edges of `domain` at or before `time` (SystemC time units).
    uint64_t fallingEdgesUpTo(int domain, uint64_t time) const;

    /// Process edges run (clockEdge calls) and edges accounted without running.
    uint64_t edgesRun() const { return edges_run_; }
    uint64_t edgesSkipped() const { return edges_skipped_; }
    /// The id of a process added (its index in the order of add()).
    size_t idOf(const Clocked& process) const { return process.sched_index_; }
    /// Edges run of one process.
    uint64_t edgesRunOf(const Clocked& process) const;

  private:
    struct Domain {
        uint64_t period = 0;  ///< in SystemC time units (sc_time::value())
        uint64_t neg = 0;     ///< falling edge offset after the rising edge
    };
    struct Process {
        Clocked* p = nullptr;
        int domain = 0;
        uint64_t acc = 0;   ///< first cycle not yet run or accounted
        uint64_t wake = 0;  ///< the cycle it runs next (kNever: only on a channel change)
        bool watched = false;
        uint64_t runs = 0;  ///< edges run
    };

    void run();
    void step(uint64_t t);
    uint64_t nextTime();
    /// The earliest wake time of any process (kNever: none), dropping stale calendar entries.
    uint64_t earliestWake();
    uint64_t edgeTime(int d, uint64_t cycle) const {
        return cycle == kNever ? kNever : cycle * domains_[size_t(d)].period;
    }
    void channelChanged(ChannelBase& ch) override;
    void catchUpProcess(Process& pr, uint64_t cycle);
    void setWake(size_t i, uint64_t cycle);
    void fallingEdge();
    /// Waits until SystemC time `t` (no-op if there already).
    void syncTime(uint64_t t);

    std::vector<Domain> domains_;
    std::vector<Process> procs_;
    std::vector<uint64_t> wake_time_;  ///< per process: the time of procs_[i].wake (dense)
    /// Per domain: its first cycle whose edge is after the last step's time, and that time.
    std::vector<uint64_t> next_edge_, next_edge_time_;
    /// The wake-up calendar: (time, process) for every other wake time set, earliest first; an
    /// entry whose time is no longer the process's wake time is stale and skipped.
    struct Entry {
        uint64_t time;
        uint32_t proc;
        bool operator>(const Entry& o) const {
            return time != o.time ? time > o.time : proc > o.proc;
        }
    };
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> calendar_;
    /// Per domain: the processes waking at its next edge (next_edge_), a bit set of words_
    /// words — the common wake-up (the next cycle, a channel change), kept off the calendar;
    /// soon_any_: the set is not empty.
    std::vector<uint64_t> soon_;
    std::vector<uint8_t> soon_any_;
    size_t words_ = 0;
    std::vector<uint64_t> due_bits_;  ///< scratch: the processes of one step, as a bit set
    std::vector<uint32_t> due_;       ///< scratch: the same, in the order they were added
    static constexpr uint64_t kRunning = kNever - 1;  ///< wake_time_ of a process being run
    std::vector<ChannelBase*> pending_;
    int observed_ = -1;
    CycleObserver* observer_ = nullptr;
    bool only_watched_ = false;  ///< the observer sees only cycles a watched process ran in
    uint64_t seen_ = 0;            ///< first observed-domain cycle whose falling edge is unseen
    uint64_t neg_cycle_ = kNever;  ///< observed cycle whose falling edge is due
    std::vector<size_t> watched_now_;  ///< watched processes run at the current step
    std::vector<size_t> neg_watched_;  ///< watched processes that ran in neg_cycle_
    uint64_t next_must_ = kNever;  ///< observer_->mustSee(seen_)
    uint64_t next_sync_ = kNever;  ///< the next sync cycle not yet reached
    uint64_t stop_time_ = kNever;  ///< the time the simulation stopped at
    bool stopped_ = false;
    uint64_t now_ = 0;                ///< the time of the step being run (ahead of SystemC's)
    uint64_t pending_obs_ = kNever;   ///< a falling edge samplers read at, not yet reached
    uint64_t yield_every_ = kNever;
    uint64_t next_yield_ = kNever;
    uint64_t edges_run_ = 0, edges_skipped_ = 0;
    std::exception_ptr error_;
};

}  // namespace rtsim::rtl
