#include "sim/fidelity/sampling/sampling.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <stdexcept>

namespace rtsim {

namespace {

[[noreturn]] void badSpec(const std::string& text) {
    throw std::invalid_argument("--sample: expected a fraction like 1/16 or 0.0625 (in (0, 1]) "
                                "or a tile count like 256, got '" + text + "'");
}

double parseNumber(const std::string& text, const std::string& whole) {
    if (text.empty()) badSpec(whole);
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || !std::isfinite(v)) badSpec(whole);
    return v;
}

/// One per-chunk quantity: its value in each chunk's window, and in the drain.
struct Series {
    std::vector<double> x;  ///< window of each chunk
    double drain = 0.0;
};

}  // namespace

SampleSpec parseSampleSpec(const std::string& text) {
    SampleSpec s;
    const size_t slash = text.find('/');
    if (slash != std::string::npos) {
        const double a = parseNumber(text.substr(0, slash), text);
        const double b = parseNumber(text.substr(slash + 1), text);
        if (a <= 0 || b <= 0 || a > b) badSpec(text);
        s.fraction = a / b;
    } else if (text.find_first_of(".eE") != std::string::npos) {
        s.fraction = parseNumber(text, text);
        if (!(s.fraction > 0.0 && s.fraction <= 1.0)) badSpec(text);
    } else {
        const double n = parseNumber(text, text);
        if (n < 1 || n != std::floor(n) || n > 4e9) badSpec(text);
        s.tiles = uint32_t(n);
    }
    return s;
}

uint32_t SamplePlan::measuredTiles() const {
    uint32_t n = 0;
    for (const SampleChunk& c : chunks) n += c.tiles;
    return n;
}

std::vector<uint32_t> SamplePlan::phaseStarts() const {
    std::vector<uint32_t> s;
    for (const SampleChunk& c : chunks)
        for (uint32_t b : {c.start_index, c.end_index})
            if (s.empty() || s.back() != b) s.push_back(b);
    return s;
}

SamplePlan planSample(uint32_t frame_tiles, const SampleSpec& spec, uint32_t in_flight) {
    if (frame_tiles == 0) throw std::invalid_argument("--sample: the frame has no tiles");
    uint64_t n = spec.fraction > 0.0 ? uint64_t(std::llround(spec.fraction * frame_tiles))
                                     : uint64_t(spec.tiles);
    n = std::max<uint64_t>(n, 1);
    if (n > frame_tiles)
        throw std::invalid_argument("--sample: " + std::to_string(n) + " tiles asked, the frame has " +
                                    std::to_string(frame_tiles));
    SamplePlan p;
    p.frame_tiles = frame_tiles;
    p.seed = spec.seed;
    p.chunk = spec.chunk ? spec.chunk : std::max<uint32_t>(1, 4 * in_flight);
    p.warmup = spec.warmup >= 0 ? uint32_t(spec.warmup) : std::max<uint32_t>(1, 2 * in_flight);
    // At least two strata, so that an interval can be given, when the sample allows it.
    if (!spec.chunk && n < 2ull * p.chunk) p.chunk = std::max<uint32_t>(1, uint32_t(n / 2));
    p.chunk = std::min<uint32_t>(p.chunk, uint32_t(n));
    uint64_t strata = std::max<uint64_t>(1, (n + p.chunk / 2) / p.chunk);
    strata = std::min<uint64_t>(strata, frame_tiles / p.chunk);
    std::mt19937_64 rng(spec.seed);
    std::vector<char> rendered(frame_tiles, 0);
    for (uint64_t h = 0; h < strata; ++h) {
        SampleChunk c;
        c.stratum_first = uint32_t(h * frame_tiles / strata);
        const uint32_t stratum_end = uint32_t((h + 1) * frame_tiles / strata);
        c.stratum_tiles = stratum_end - c.stratum_first;
        c.tiles = std::min(p.chunk, c.stratum_tiles);
        const uint32_t choices = c.stratum_tiles - c.tiles + 1;
        c.first = c.stratum_first + uint32_t(rng() % choices);
        const uint32_t warm_first = c.first >= p.warmup ? c.first - p.warmup : 0;
        for (uint32_t t = warm_first; t < c.first; ++t) c.warmup += !rendered[t];
        for (uint32_t t = warm_first; t < c.first + c.tiles; ++t) rendered[t] = 1;
        p.chunks.push_back(c);
    }
    std::vector<uint32_t> index(frame_tiles, 0);
    for (uint32_t t = 0; t < frame_tiles; ++t)
        if (rendered[t]) {
            index[t] = uint32_t(p.positions.size());
            p.positions.push_back(t);
        }
    for (SampleChunk& c : p.chunks) {
        c.start_index = index[c.first];
        c.end_index = index[c.first + c.tiles - 1] + 1;
    }
    return p;
}

nlohmann::json Estimate::toJson() const {
    return {{"value", value},
            {"ci95_low", has_interval ? nlohmann::json(low) : nlohmann::json()},
            {"ci95_high", has_interval ? nlohmann::json(high) : nlohmann::json()}};
}

double studentT95(uint32_t dof) {
    static const double t[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                               2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                               2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                               2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
    if (dof == 0) throw std::invalid_argument("studentT95: no degrees of freedom");
    if (dof <= 30) return t[dof - 1];
    // Beyond 30: linear in 1 / dof between 2.042 (30) and 1.960 (infinity).
    return 1.960 + (2.042 - 1.960) * 30.0 / double(dof);
}

namespace {

/// The sampling context shared by every estimate of one plan.
struct Extrapolation {
    std::vector<double> weight;  ///< M_h / L_h
    double fpc = 1.0;            ///< finite population correction 1 - f
    double t = 0.0;              ///< t quantile (0: no interval)

    std::vector<double> work;    ///< auxiliary work of each chunk's tiles (empty: none)
    double work_total = 0.0;     ///< of the whole frame

    /// The expanded sum over the strata, sum_h weight_h x_h.
    double expanded(const std::vector<double>& x) const {
        double v = 0;
        for (size_t h = 0; h < weight.size(); ++h) v += weight[h] * x[h];
        return v;
    }
    /// The frame's total: with work, the ratio estimate (expanded / expanded work) x the
    /// frame's work; without, the expansion estimate; plus the drain.
    double total(const Series& s) const {
        if (work.empty()) return expanded(s.x) + s.drain;
        const double xw = expanded(work);
        return (xw > 0 ? expanded(s.x) / xw * work_total : 0.0) + s.drain;
    }
    /// Variance factor over per-stratum values d_h: (1 - f) H / (H - 1) sum (d - mean d)^2.
    double spread(const std::vector<double>& d) const {
        const double H = double(d.size());
        double mean = 0;
        for (double v : d) mean += v / H;
        double ss = 0;
        for (double v : d) ss += (v - mean) * (v - mean);
        return fpc * H / (H - 1.0) * ss;
    }
    Estimate totalEstimate(const Series& s) const {
        Estimate e;
        e.value = e.low = e.high = total(s);
        if (t > 0) {
            // Linearised: the strata's residuals from the ratio to work, or their totals.
            std::vector<double> y;
            const double xw = work.empty() ? 0.0 : expanded(work);
            const double r = xw > 0 ? expanded(s.x) / xw : 0.0;
            for (size_t h = 0; h < weight.size(); ++h)
                y.push_back(weight[h] * (work.empty() ? s.x[h] : (s.x[h] - r * work[h])) *
                            (xw > 0 ? work_total / xw : 1.0));
            const double half = t * std::sqrt(spread(y));
            e.low = std::max(0.0, e.value - half);
            e.high = e.value + half;
            e.has_interval = true;
        }
        return e;
    }
    /// num / den of two totals, times `scale`; NaN when den is 0.
    Estimate ratioEstimate(const Series& num, const Series& den, double scale) const {
        Estimate e;
        const double b = total(den);
        if (b <= 0) {
            e.value = e.low = e.high = std::nan("");
            return e;
        }
        const double r = total(num) / b;
        e.value = e.low = e.high = r * scale;
        if (t > 0) {
            std::vector<double> d;
            for (size_t h = 0; h < weight.size(); ++h)
                d.push_back(weight[h] * (num.x[h] - r * den.x[h]));
            const double half = t * std::sqrt(spread(d)) / b * scale;
            e.low = e.value - half;
            e.high = e.value + half;
            e.has_interval = true;
        }
        return e;
    }
};

}  // namespace

SampleEstimate estimateFrame(const SamplePlan& plan,
                             const std::vector<traces::SeriesSnapshot>& phases,
                             const traces::SeriesSnapshot& fin, double clock_mhz,
                             const std::vector<std::string>& cache_names,
                             const std::vector<double>& tile_work,
                             const std::vector<double>& tile_pixels) {
    if (!tile_work.empty() && tile_work.size() != plan.frame_tiles)
        throw std::logic_error("sampled run: work of " + std::to_string(tile_work.size()) +
                               " tiles for a frame of " + std::to_string(plan.frame_tiles));
    if (!tile_pixels.empty() && tile_pixels.size() != plan.frame_tiles)
        throw std::logic_error("sampled run: pixels of " + std::to_string(tile_pixels.size()) +
                               " tiles for a frame of " + std::to_string(plan.frame_tiles));
    const std::vector<uint32_t> starts = plan.phaseStarts();
    if (phases.size() != starts.size())
        throw std::logic_error("sampled run: " + std::to_string(phases.size()) + " of " +
                               std::to_string(starts.size()) + " phase snapshots taken");
    auto at = [&](uint32_t b) -> const traces::SeriesSnapshot& {
        return phases[size_t(std::lower_bound(starts.begin(), starts.end(), b) - starts.begin())];
    };
    const size_t kinds = cache_names.size();
    Series cycles, rd, wr;
    std::vector<Series> reads(kinds), hits(kinds);
    Extrapolation x, xp;  // xp: the framebuffer writes, against the chunks' pixels
    SampleEstimate e;
    // A chunk at the frame's first tile starts with the frame: cycle 0, every counter 0.
    traces::SeriesSnapshot zero;
    zero.cache_reads.assign(kinds, 0);
    zero.cache_hits.assign(kinds, 0);
    for (const SampleChunk& c : plan.chunks) {
        const traces::SeriesSnapshot& a = c.start_index == 0 ? zero : at(c.start_index);
        const traces::SeriesSnapshot& b = at(c.end_index);
        x.weight.push_back(double(c.stratum_tiles) / double(c.tiles));
        if (!tile_work.empty()) {
            double w = 0;
            for (uint32_t t = c.first; t < c.first + c.tiles; ++t) w += tile_work[t];
            x.work.push_back(w);
        }
        if (!tile_pixels.empty()) {
            double px = 0;
            for (uint32_t t = c.first; t < c.first + c.tiles; ++t) px += tile_pixels[t];
            xp.work.push_back(px);
        }
        cycles.x.push_back(double(b.cycle - a.cycle));
        e.chunk_cycles.push_back(b.cycle - a.cycle);
        rd.x.push_back(double(b.dram_bytes_read - a.dram_bytes_read));
        wr.x.push_back(double(b.dram_bytes_written - a.dram_bytes_written));
        for (size_t k = 0; k < kinds; ++k) {
            reads[k].x.push_back(double(b.cache_reads[k] - a.cache_reads[k]));
            hits[k].x.push_back(double(b.cache_hits[k] - a.cache_hits[k]));
        }
    }
    // The drain: from the last tile's start to the end of the frame.
    const traces::SeriesSnapshot& last = phases.back();
    cycles.drain = double(fin.cycle - last.cycle);
    rd.drain = double(fin.dram_bytes_read - last.dram_bytes_read);
    wr.drain = double(fin.dram_bytes_written - last.dram_bytes_written);
    for (size_t k = 0; k < kinds; ++k) {
        reads[k].drain = double(fin.cache_reads[k] - last.cache_reads[k]);
        hits[k].drain = double(fin.cache_hits[k] - last.cache_hits[k]);
    }
    for (double w : tile_work) x.work_total += w;
    const uint32_t H = uint32_t(plan.chunks.size());
    x.fpc = 1.0 - double(plan.measuredTiles()) / double(plan.frame_tiles);
    x.t = H >= 2 ? studentT95(H - 1) : 0.0;
    xp.weight = x.weight;
    xp.fpc = x.fpc;
    xp.t = x.t;
    for (double px : tile_pixels) xp.work_total += px;
    if (tile_pixels.empty()) {  // no pixel counts: the writes follow the work like the rest
        xp.work = x.work;
        xp.work_total = x.work_total;
    }

    e.simulated_cycles = fin.cycle;
    e.drain_cycles = uint64_t(cycles.drain);
    e.cycles = x.totalEstimate(cycles);
    const double hz = clock_mhz * 1e6;
    e.fps.value = e.cycles.value > 0 ? hz / e.cycles.value : 0.0;
    e.fps.has_interval = e.cycles.has_interval;
    e.fps.low = e.cycles.high > 0 ? hz / e.cycles.high : 0.0;
    e.fps.high = e.cycles.low > 0 ? hz / e.cycles.low : std::numeric_limits<double>::infinity();
    e.dram_bytes_read = x.totalEstimate(rd);
    e.dram_bytes_written = xp.totalEstimate(wr);
    e.dram_read_gbps = x.ratioEstimate(rd, cycles, hz / 1e9);
    // The writes (the framebuffer: bytes per pixel) over the estimated cycles; the interval is
    // the bytes' interval at the cycles' estimate.
    auto per_cycle = [&](const Estimate& bytes) {
        Estimate g;
        const double c = e.cycles.value;
        const double k = c > 0 ? hz / 1e9 / c : 0.0;
        g.value = bytes.value * k;
        g.low = bytes.low * k;
        g.high = bytes.high * k;
        g.has_interval = bytes.has_interval;
        return g;
    };
    e.dram_write_gbps = per_cycle(e.dram_bytes_written);
    // Read + write: the sum of the two, the intervals' half-widths added (conservative).
    e.dram_gbps.value = e.dram_read_gbps.value + e.dram_write_gbps.value;
    e.dram_gbps.low = e.dram_read_gbps.low + e.dram_write_gbps.low;
    e.dram_gbps.high = e.dram_read_gbps.high + e.dram_write_gbps.high;
    e.dram_gbps.has_interval = e.dram_read_gbps.has_interval;
    e.cache_names = cache_names;
    for (size_t k = 0; k < kinds; ++k) {
        e.hit_rate.push_back(x.ratioEstimate(hits[k], reads[k], 1.0));
        e.cache_reads.push_back(x.totalEstimate(reads[k]));
    }
    return e;
}

nlohmann::json SampleEstimate::toJson(const SamplePlan& plan) const {
    nlohmann::json j;
    j["frame_tiles"] = plan.frame_tiles;
    j["measured_tiles"] = plan.measuredTiles();
    j["rendered_tiles"] = plan.positions.size();
    j["fraction_measured"] = double(plan.measuredTiles()) / double(plan.frame_tiles);
    j["chunks"] = plan.chunks.size();
    j["chunk_tiles"] = plan.chunk;
    j["warmup_tiles"] = plan.warmup;
    j["seed"] = plan.seed;
    j["simulated_cycles"] = simulated_cycles;
    j["drain_cycles"] = drain_cycles;
    j["chunk_first_tiles"] = nlohmann::json::array();
    for (const SampleChunk& c : plan.chunks) j["chunk_first_tiles"].push_back(c.first);
    j["chunk_cycles"] = chunk_cycles;
    j["estimates"] = {{"cycles", cycles.toJson()},
                      {"fps", fps.toJson()},
                      {"dram_bytes_read", dram_bytes_read.toJson()},
                      {"dram_bytes_written", dram_bytes_written.toJson()},
                      {"dram_read_gbps", dram_read_gbps.toJson()},
                      {"dram_write_gbps", dram_write_gbps.toJson()},
                      {"dram_gbps", dram_gbps.toJson()}};
    for (size_t k = 0; k < cache_names.size(); ++k) {
        j["estimates"]["caches"][cache_names[k]] = {{"hit_rate", hit_rate[k].toJson()},
                                                    {"reads", cache_reads[k].toJson()}};
    }
    return j;
}

}  // namespace rtsim
