// The chip's clocks and the modules that watch them: ClockDomain (an sc_clock made from a
// frequency in MHz, with cycle <-> ns conversions), CycleCounter (rising edges seen) and
// Watchdog (stops a simulation that makes no progress and records who was stuck where).
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <systemc>

namespace rtsim::rtl {

/// Nanoseconds taken by `cycles` cycles at `mhz`.
inline double cyclesToNs(uint64_t cycles, double mhz) {
    return double(cycles) * 1000.0 / mhz;
}

/// Whole cycles at `mhz` needed to cover `ns` nanoseconds (rounded up; a value within 1e-9
/// cycles of an integer counts as that integer, so 10 ns at 100 MHz is 1 cycle, not 2).
inline uint64_t nsToCycles(double ns, double mhz) {
    if (!(ns >= 0)) throw std::invalid_argument("nsToCycles: negative or NaN time");
    double c = ns * mhz / 1000.0;
    double r = std::round(c);
    if (std::fabs(c - r) < 1e-9) return uint64_t(r);
    return uint64_t(std::ceil(c));
}

// Contract: one clock domain (the chip clock, the DRAM clock). The sc_clock's first rising edge
// is at time 0, duty cycle 50%. Its period is 1000/mhz ns rounded to the SystemC time resolution
// (1 ps unless changed); the conversions use the exact frequency, so reported times do not
// inherit that rounding.
class ClockDomain {
  public:
    ClockDomain(const char* name, double mhz) : mhz_(checked(mhz)), clock_(name, period(mhz_)) {}

    /// The SystemC clock signal: bind units' `clk` ports to it.
    sc_core::sc_clock& clock() { return clock_; }
    double mhz() const { return mhz_; }
    /// One cycle as SystemC time (rounded to the time resolution).
    sc_core::sc_time period() const { return clock_.period(); }
    double cyclesToNs(uint64_t cycles) const { return rtl::cyclesToNs(cycles, mhz_); }
    uint64_t nsToCycles(double ns) const { return rtl::nsToCycles(ns, mhz_); }

    static sc_core::sc_time period(double mhz) {
        return sc_core::sc_time(1000.0 / checked(mhz), sc_core::SC_NS);
    }

  private:
    static double checked(double mhz) {
        if (!(mhz > 0) || std::isinf(mhz))
            throw std::invalid_argument("clock frequency must be a positive number of MHz");
        return mhz;
    }
    double mhz_;
    sc_core::sc_clock clock_;
};

// Contract: counts the rising edges of `clk`; during cycle c (the process run at the c-th
// rising edge, c from 0), cycles() is c + 1 after this module's process has run — read it
// after the simulation or at the falling edge for a count free of process order.
class CycleCounter : public sc_core::sc_module {
  public:
    /// Clock input.
    sc_core::sc_in<bool> clk;

    SC_HAS_PROCESS(CycleCounter);
    explicit CycleCounter(sc_core::sc_module_name name) : sc_core::sc_module(name), clk("clk") {
        SC_METHOD(onEdge);
        sensitive << clk.pos();
        dont_initialize();
    }

    /// Rising edges seen so far.
    uint64_t cycles() const { return cycles_; }

  private:
    void onEdge() { ++cycles_; }
    uint64_t cycles_ = 0;
};

/// What a watchdog recorded when it stopped the simulation.
struct DeadlockReport {
    bool fired = false;
    uint64_t cycle = 0;        ///< the last idle cycle (cycle numbers from 0 at the first edge)
    uint64_t idle_cycles = 0;  ///< the configured limit, reached in `cycle`
    std::string text;          ///< every unit's progress counter and describe() dump
};

// Contract: each unit registers a progress counter (monotonically increasing: requests served,
// rays finished, ...) and a describe() dump. The watchdog samples every counter at the falling
// edge of `clk`, after all of the cycle's rising-edge processes and channel updates, so the
// result does not depend on process order. A cycle in which no counter changed is idle; after
// `idle_limit` consecutive idle cycles (counted from the start when nothing ever moves) the
// watchdog records a DeadlockReport, prints nothing, and calls sc_stop() at that falling edge.
// So with progress last in cycle k it stops in cycle k + idle_limit, never earlier; progress
// every idle_limit cycles (idle_limit - 1 idle cycles in between) never stops it.
class Watchdog : public sc_core::sc_module {
  public:
    /// Clock input.
    sc_core::sc_in<bool> clk;

    SC_HAS_PROCESS(Watchdog);
    Watchdog(sc_core::sc_module_name name, uint64_t idle_limit)
        : sc_core::sc_module(name), clk("clk"), idle_limit_(idle_limit) {
        if (idle_limit == 0) throw std::invalid_argument("watchdog: idle limit must be >= 1");
        SC_METHOD(onFallingEdge);
        sensitive << clk.neg();
        dont_initialize();
    }

    /// Registers a unit (before the simulation starts).
    void addUnit(const std::string& unit, std::function<uint64_t()> progress,
                 std::function<std::string()> describe) {
        if (!progress) throw std::invalid_argument("watchdog: unit " + unit + " without progress");
        units_.push_back({unit, std::move(progress), std::move(describe), 0});
    }

    uint64_t idleLimit() const { return idle_limit_; }
    /// Consecutive idle cycles so far.
    uint64_t idleCycles() const { return idle_; }
    const DeadlockReport& report() const { return report_; }

    // ---- driven by the activity-driven Scheduler instead of `clk` (rtl_model/scheduler.h) ----
    /// One falling edge, as onFallingEdge() but without calling sc_stop(); true if it fired.
    bool observeCycle() { return check(nullptr); }
    /// The same, reading only the progress of units `ran` (indices in addUnit order): the
    /// caller knows the others cannot have moved.
    bool observeUnits(const std::vector<size_t>& ran) { return check(&ran); }
    /// Units added.
    size_t units() const { return units_.size(); }
    /// `n` cycles in which no unit ran (so no counter changed), seen at once; n must be less
    /// than idleLeft() (the cycle it fires in is seen with observeCycle()).
    void skipIdle(uint64_t n) {
        if (report_.fired || n == 0) return;
        if (n >= idleLeft())
            throw std::logic_error("watchdog: skipped past the cycle it fires in");
        cycle_ += n;
        idle_ += n;
    }
    /// Idle cycles from the next one on until it fires (>= 1).
    uint64_t idleLeft() const { return idle_limit_ - idle_; }

  protected:
    void start_of_simulation() override {
        for (Unit& u : units_) u.last = u.progress();
    }

  private:
    struct Unit {
        std::string name;
        std::function<uint64_t()> progress;
        std::function<std::string()> describe;
        uint64_t last;
    };

    void onFallingEdge() {
        if (check(nullptr)) sc_core::sc_stop();
    }

    bool check(const std::vector<size_t>* only) {
        uint64_t cycle = cycle_++;
        if (report_.fired) return false;
        bool moved = false;
        auto read = [&moved](Unit& u) {
            uint64_t v = u.progress();
            if (v != u.last) moved = true;
            u.last = v;
        };
        if (only) {
            for (size_t k : *only) read(units_.at(k));
        } else {
            for (Unit& u : units_) read(u);
        }
        idle_ = moved ? 0 : idle_ + 1;
        if (idle_ < idle_limit_) return false;
        report_.fired = true;
        report_.cycle = cycle;
        report_.idle_cycles = idle_limit_;
        std::ostringstream os;
        os << "deadlock: no progress for " << idle_limit_ << " cycles (cycle " << cycle << ", "
           << sc_core::sc_time_stamp() << ")\n";
        for (Unit& u : units_) {
            os << "  " << u.name << ": progress " << u.last << "\n";
            if (u.describe) {
                std::istringstream lines(u.describe());
                for (std::string line; std::getline(lines, line);) os << "    " << line << "\n";
            }
        }
        report_.text = os.str();
        return true;
    }

    uint64_t idle_limit_;
    uint64_t idle_ = 0;
    uint64_t cycle_ = 0;
    std::vector<Unit> units_;
    DeadlockReport report_;
};

}  // namespace rtsim::rtl
