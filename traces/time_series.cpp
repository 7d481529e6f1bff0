#include "traces/time_series.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace rtsim::traces {

TimeSeries::TimeSeries(TimeSeriesLayout layout, uint64_t every)
    : layout_(std::move(layout)), every_(every) {
    if (every_ == 0) throw std::invalid_argument("time series: the interval must be >= 1 cycle");
    if (layout_.pipelines == 0 || !(layout_.clock_mhz > 0))
        throw std::invalid_argument("time series: pipelines and clock must be positive");
    last_.unit_busy.assign(layout_.units.size(), 0);
    last_.cache_reads.assign(layout_.caches.size(), 0);
    last_.cache_hits.assign(layout_.caches.size(), 0);
}

void TimeSeries::record(const SeriesSnapshot& s) {
    if (s.unit_busy.size() != layout_.units.size() ||
        s.cache_reads.size() != layout_.caches.size() ||
        s.cache_hits.size() != layout_.caches.size())
        throw std::invalid_argument("time series: snapshot does not match the layout");
    if (s.cycle <= last_.cycle) return;
    TimeSeriesRow r;
    r.cycle = s.cycle;
    r.interval_cycles = s.cycle - last_.cycle;
    const double cycles = double(r.interval_cycles);
    for (size_t u = 0; u < s.unit_busy.size(); ++u)
        r.utilisation.push_back(double(s.unit_busy[u] - last_.unit_busy[u]) /
                                (cycles * layout_.pipelines));
    for (size_t c = 0; c < s.cache_reads.size(); ++c) {
        const uint64_t reads = s.cache_reads[c] - last_.cache_reads[c];
        const uint64_t hits = s.cache_hits[c] - last_.cache_hits[c];
        r.cache_reads.push_back(reads);
        r.hit_rate.push_back(reads ? double(hits) / double(reads)
                                   : std::numeric_limits<double>::quiet_NaN());
    }
    r.dram_bytes_read = s.dram_bytes_read - last_.dram_bytes_read;
    r.dram_bytes_written = s.dram_bytes_written - last_.dram_bytes_written;
    const double seconds = cycles / (layout_.clock_mhz * 1e6);
    r.dram_read_gbps = double(r.dram_bytes_read) / seconds / 1e9;
    r.dram_write_gbps = double(r.dram_bytes_written) / seconds / 1e9;
    r.rays_issued = s.rays_issued - last_.rays_issued;
    r.packets_finished = s.packets_finished - last_.packets_finished;
    r.packets_in_flight = s.packets_issued - s.packets_finished;
    r.pixels = s.pixels;
    rows_.push_back(std::move(r));
    last_ = s;
}

std::vector<std::string> TimeSeries::csvHeader() const {
    std::vector<std::string> h = {"cycle", "interval_cycles"};
    for (const std::string& u : layout_.units) h.push_back(u + "_utilisation");
    for (const std::string& c : layout_.caches) {
        h.push_back(c + "_reads");
        h.push_back(c + "_hit_rate");
    }
    for (const char* n : {"dram_bytes_read", "dram_bytes_written", "dram_read_gbps",
                          "dram_write_gbps", "rays_issued", "packets_finished",
                          "packets_in_flight", "pixels"})
        h.push_back(n);
    return h;
}

namespace {

std::string number(double v) {
    if (std::isnan(v)) return "";
    std::ostringstream os;
    os.precision(9);
    os << v;
    return os.str();
}

nlohmann::json jsonNumber(double v) { return std::isnan(v) ? nlohmann::json() : nlohmann::json(v); }

}  // namespace

std::string TimeSeries::toCsv() const {
    std::ostringstream os;
    const std::vector<std::string> h = csvHeader();
    for (size_t i = 0; i < h.size(); ++i) os << (i ? "," : "") << h[i];
    os << "\n";
    for (const TimeSeriesRow& r : rows_) {
        os << r.cycle << "," << r.interval_cycles;
        for (double u : r.utilisation) os << "," << number(u);
        for (size_t c = 0; c < r.cache_reads.size(); ++c)
            os << "," << r.cache_reads[c] << "," << number(r.hit_rate[c]);
        os << "," << r.dram_bytes_read << "," << r.dram_bytes_written << ","
           << number(r.dram_read_gbps) << "," << number(r.dram_write_gbps) << ","
           << r.rays_issued << "," << r.packets_finished << "," << r.packets_in_flight << ","
           << r.pixels << "\n";
    }
    return os.str();
}

nlohmann::json TimeSeries::toJson() const {
    nlohmann::json rows = nlohmann::json::array();
    for (const TimeSeriesRow& r : rows_) {
        nlohmann::json j;
        j["cycle"] = r.cycle;
        j["interval_cycles"] = r.interval_cycles;
        for (size_t u = 0; u < r.utilisation.size(); ++u)
            j["utilisation"][layout_.units[u]] = r.utilisation[u];
        for (size_t c = 0; c < r.cache_reads.size(); ++c)
            j["caches"][layout_.caches[c]] = {{"reads", r.cache_reads[c]},
                                              {"hit_rate", jsonNumber(r.hit_rate[c])}};
        j["dram"] = {{"bytes_read", r.dram_bytes_read},
                     {"bytes_written", r.dram_bytes_written},
                     {"read_gbps", r.dram_read_gbps},
                     {"write_gbps", r.dram_write_gbps}};
        j["rays_issued"] = r.rays_issued;
        j["packets_finished"] = r.packets_finished;
        j["packets_in_flight"] = r.packets_in_flight;
        j["pixels"] = r.pixels;
        rows.push_back(std::move(j));
    }
    return {{"every_cycles", every_}, {"pipelines", layout_.pipelines}, {"rows", rows}};
}

TimeSeriesSampler::TimeSeriesSampler(sc_core::sc_module_name name, sc_core::sc_time period,
                                     std::function<SeriesSnapshot(uint64_t)> snapshot,
                                     TimeSeries& series)
    : sc_core::sc_module(name),
      period_(period),
      snapshot_(std::move(snapshot)),
      series_(series) {
    SC_THREAD(run);
}

void TimeSeriesSampler::run() {
    // Cycle c (from 0) rises at c x period; after K cycles the counters of cycles 0..K-1 are
    // final from the last rising edge on, so sample half a period before edge K.
    const uint64_t k = series_.every();
    sc_core::wait(period_ * double(k) - period_ / 2.0);
    for (uint64_t n = 1;; ++n) {
        series_.record(snapshot_(n * k));
        sc_core::wait(period_ * double(k));
    }
}

}  // namespace rtsim::traces
