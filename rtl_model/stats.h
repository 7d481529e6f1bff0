// The statistics registry: every statistic a unit keeps is registered with a name, a unit and
// a description (gem5's ADD_STAT), pointing at the unit's own counter. Derived figures (hit
// rate, utilisation, GB/s) are formulas over counters, never counted separately. Dumped as
// JSON (one schema for every fidelity mode) and summarised as text.
//
// One schema for every mode: each unit declares its statistics once (a register function
// beside its counters), and every mode registers through those declarations. A statistic
// marked `clocked` (cycles, stalls, occupancy: what only a clocked simulation observes) is
// declared but unmeasured in a registration made with Measured::Unclocked (the tlm and
// analytic modes); an unmeasured statistic keeps its name, unit and description, is dumped as
// null and reads as NaN, so that every mode's stats.json has the same keys.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rtsim::rtl {

struct StatInfo {
    std::string name;         ///< hierarchical, e.g. "pipeline0.tu.steps", "caches.node.hits"
    std::string unit;         ///< "cycles", "requests", "bytes", "ratio", ...
    std::string description;  ///< one line
    bool derived = false;     ///< a formula rather than a counter
    bool clocked = false;     ///< only a clocked simulation measures it (cycles, stalls)
    bool measured = true;     ///< false: declared only, dumped as null (see Measured)
};

/// Which of the statistics being registered the registration measures.
enum class Measured {
    All,        ///< every one (the clocked chip)
    Unclocked,  ///< all but the clocked ones (the tlm and analytic modes)
    None,       ///< none: declared for the schema only
};

class StatsRegistry {
public:
  /// A counter owned by a unit; read when dumping (the pointer must outlive the registry's use).
  /// `clocked`: only a clocked simulation measures it.
  void addCounter(const std::string& name, const uint64_t* value, const std::string& unit,
                  const std::string& description, bool clocked = false);
  /// A derived figure computed from counters when dumping.
  void addFormula(const std::string& name, std::function<double()> formula, const std::string& unit,
                  const std::string& description, bool clocked = false);

  /// What the statistics added from now on measure (default Measured::All); an unmeasured
  /// one is declared only (its value is never read).
  void setMeasured(Measured m) { measured_ = m; }
  Measured measured() const { return measured_; }
  /// Sets what is measured for its lifetime, then restores the previous setting.
  class MeasuredScope {
    public:
      MeasuredScope(StatsRegistry& reg, Measured m) : reg_(reg), saved_(reg.measured()) {
          reg.setMeasured(m);
      }
      ~MeasuredScope() { reg_.setMeasured(saved_); }
      MeasuredScope(const MeasuredScope&) = delete;
      MeasuredScope& operator=(const MeasuredScope&) = delete;

    private:
      StatsRegistry& reg_;
      Measured saved_;
  };

    /// Nested JSON: "a.b.c" becomes {"a": {"b": {"c": value}}}.
    nlohmann::json toJson() const;
    /// One line per statistic: name, value, unit.
    std::string summary() const;
    /// Name, unit and description of every statistic (for `rtsim config --explain`).
    std::string explain() const;
    const std::vector<StatInfo>& stats() const { return infos_; }
    /// Current value of one statistic (counter or formula; NaN if unmeasured); throws
    /// std::out_of_range if absent.
    double value(const std::string& name) const;
    /// True if `name` is registered (measured or not).
    bool has(const std::string& name) const;

  private:
    /// Whether a statistic added now is measured.
    bool measuring(bool clocked) const {
        return measured_ == Measured::All || (measured_ == Measured::Unclocked && !clocked);
    }
    std::vector<StatInfo> infos_;
    std::vector<std::function<double()>> readers_;
    Measured measured_ = Measured::All;
};

}  // namespace rtsim::rtl
