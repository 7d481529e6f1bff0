// Time series of a run: every K chip cycles, the counters' change over the interval (unit
// utilisation, cache hit rates, DRAM bandwidth, rays issued and packets in flight), written as
// timeseries.csv and as the "timeseries" array of stats.json.
//
// Contract:
//  - A SeriesSnapshot holds cumulative counters at the end of chip cycle `cycle` (cycles
//    counted from 1: the snapshot after the first cycle has cycle 1).
//  - TimeSeries::record(s) appends one row for the interval since the previous snapshot (or
//    cycle 0, all counters zero); a snapshot whose cycle is not beyond the last one recorded is
//    ignored, so the frame's final snapshot may be recorded unconditionally.
//  - TimeSeriesSampler takes a snapshot after chip cycles K, 2K, 3K, ... (in the middle of the
//    cycle's low clock phase, when no unit acts), waking only then: it costs nothing per cycle.
//    With the frame's final snapshot a frame of C cycles has ceil(C / K) rows.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <systemc>

namespace rtsim::traces {

/// Cumulative counters of the chip at the end of one cycle.
struct SeriesSnapshot {
    uint64_t cycle = 0;                   ///< chip cycles elapsed
    std::vector<uint64_t> unit_busy;      ///< per layout unit: busy cycles, all pipelines
    std::vector<uint64_t> cache_reads;    ///< per TimeSeriesLayout::caches: read accesses
    std::vector<uint64_t> cache_hits;     ///< per TimeSeriesLayout::caches: read hits
    uint64_t dram_bytes_read = 0;         ///< bytes DRAM returned
    uint64_t dram_bytes_written = 0;      ///< bytes written towards DRAM
    uint64_t rays_issued = 0;             ///< rays the RGS sent to traversal
    uint64_t packets_issued = 0;          ///< packets the RGS sent to traversal
    uint64_t packets_finished = 0;        ///< packet results the RGS took back
    uint64_t pixels = 0;                  ///< pixels written to the framebuffer
};

/// What the columns are.
struct TimeSeriesLayout {
    std::vector<std::string> units;   ///< unit names (rgs, tu, lu, iu)
    std::vector<std::string> caches;  ///< cache kind names (node, list, ...)
    uint32_t pipelines = 1;           ///< pipelines summed in unit_busy
    double clock_mhz = 1.0;           ///< chip clock, for GB/s
};

/// One interval.
struct TimeSeriesRow {
    uint64_t cycle = 0;                ///< chip cycles elapsed at the interval's end
    uint64_t interval_cycles = 0;      ///< cycles in the interval
    std::vector<double> utilisation;   ///< per unit: busy cycles / (interval x pipelines)
    std::vector<uint64_t> cache_reads; ///< per cache kind: read accesses in the interval
    std::vector<double> hit_rate;      ///< per cache kind: hits / reads (NaN when no read)
    uint64_t dram_bytes_read = 0;      ///< bytes DRAM returned in the interval
    uint64_t dram_bytes_written = 0;   ///< bytes written towards DRAM in the interval
    double dram_read_gbps = 0.0;       ///< dram_bytes_read / interval time, GB/s
    double dram_write_gbps = 0.0;      ///< dram_bytes_written / interval time, GB/s
    uint64_t rays_issued = 0;          ///< rays sent to traversal in the interval
    uint64_t packets_finished = 0;     ///< packet results taken back in the interval
    uint64_t packets_in_flight = 0;    ///< packets issued and not finished at the interval's end
    uint64_t pixels = 0;               ///< pixels written so far (cumulative)
};

class TimeSeries {
public:
    /// `every`: the sampling interval K in chip cycles (>= 1).
    TimeSeries(TimeSeriesLayout layout, uint64_t every);

    /// Append the interval ending at `s.cycle` (ignored if s.cycle <= the last one recorded).
    /// Throws std::invalid_argument if the vectors do not match the layout.
    void record(const SeriesSnapshot& s);

    const TimeSeriesLayout& layout() const { return layout_; }
    uint64_t every() const { return every_; }
    const std::vector<TimeSeriesRow>& rows() const { return rows_; }

    /// The CSV column names, in order.
    std::vector<std::string> csvHeader() const;
    /// Header line and one line per row ("" for a hit rate without reads).
    std::string toCsv() const;
    /// {"every_cycles": K, "columns": [...], "rows": [{...}, ...]} (null for a NaN hit rate).
    nlohmann::json toJson() const;

private:
    TimeSeriesLayout layout_;
    uint64_t every_;
    SeriesSnapshot last_;
    std::vector<TimeSeriesRow> rows_;
};

/// Takes a snapshot every `every` chip cycles and records it (see the contract above).
class TimeSeriesSampler : public sc_core::sc_module {
public:
    SC_HAS_PROCESS(TimeSeriesSampler);
    /// `period`: one chip cycle (the chip clock's first rising edge is at time 0);
    /// `snapshot(cycle)` returns the counters with SeriesSnapshot::cycle = cycle.
    TimeSeriesSampler(sc_core::sc_module_name name, sc_core::sc_time period,
                      std::function<SeriesSnapshot(uint64_t cycle)> snapshot, TimeSeries& series);

private:
    void run();
    sc_core::sc_time period_;
    std::function<SeriesSnapshot(uint64_t)> snapshot_;
    TimeSeries& series_;
};

}  // namespace rtsim::traces
