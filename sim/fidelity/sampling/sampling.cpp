// Sampled simulation's design and estimator (contract in sampling.h).
#include "sim/fidelity/sampling/sampling.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numeric>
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

/// Cut `order` (blocks sorted by x', their x' in `size`) into at most `h` strata of about equal
/// total x', each of at least two blocks; returns the stratum of each entry of `order`.
std::vector<uint32_t> cutStrata(const std::vector<uint32_t>& order, const std::vector<double>& size,
                                uint32_t h) {
    double total = 0;
    for (uint32_t b : order) total += size[b];
    std::vector<uint32_t> s(order.size(), 0);
    double cum = 0;
    for (size_t i = 0; i < order.size(); ++i) {
        const double mid = cum + size[order[i]] / 2;
        s[i] = total > 0 ? std::min<uint32_t>(h - 1, uint32_t(mid / total * h))
                         : uint32_t(i * h / order.size());
        cum += size[order[i]];
    }
    // Renumber 0, 1, ... skipping empty strata, then fold any single-block stratum into its
    // neighbour (the next, or the previous for the last).
    std::vector<uint32_t> out(order.size());
    uint32_t next = 0;
    for (size_t i = 0; i < order.size(); ++i) {
        if (i > 0 && s[i] != s[i - 1]) ++next;
        out[i] = next;
    }
    for (bool merged = true; merged;) {
        merged = false;
        const uint32_t strata = out.empty() ? 0 : out.back() + 1;
        if (strata < 2) break;
        std::vector<uint32_t> count(strata, 0);
        for (uint32_t v : out) ++count[v];
        for (uint32_t k = 0; k < strata && !merged; ++k) {
            if (count[k] >= 2) continue;
            const uint32_t into = k + 1 < strata ? k + 1 : k - 1;
            for (uint32_t& v : out) {
                if (v == k) v = into;
                if (v > k) --v;
            }
            merged = true;
        }
    }
    return out;
}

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

// The fewest blocks drawn at random (4 strata of 2): fewer leave the interval a guess (the t
// quantile of 1 to 3 degrees of freedom).
constexpr uint32_t kMinSampledBlocks = 8;

uint32_t defaultBlockTiles(uint32_t pipelines, uint32_t in_flight) {
    return std::max(2 * std::max<uint32_t>(1, pipelines), in_flight);
}

uint32_t defaultWarmupTiles(uint32_t block_tiles) { return block_tiles / 2; }

uint32_t defaultCooldownTiles(uint32_t block_tiles) { return block_tiles / 2; }

uint32_t SamplePlan::measuredTiles() const {
    uint32_t n = 0;
    for (const SampleBlock& b : measured) n += b.tiles;
    return n;
}

std::vector<char> SamplePlan::measuredMask() const {
    std::vector<char> m(frame_tiles, 0);
    for (const SampleBlock& b : measured)
        for (uint32_t t = b.first; t < b.first + b.tiles; ++t) m[t] = 1;
    return m;
}

SamplePlan planSample(const std::vector<double>& tile_aux, const SampleSpec& spec,
                      uint32_t pipelines, uint32_t in_flight) {
    const uint32_t N = uint32_t(tile_aux.size());
    if (N == 0) throw std::invalid_argument("--sample: the frame has no tiles");
    uint64_t n = spec.fraction > 0.0 ? uint64_t(std::llround(spec.fraction * N))
                                     : uint64_t(spec.tiles);
    n = std::max<uint64_t>(n, 1);
    if (n > N)
        throw std::invalid_argument("--sample: " + std::to_string(n) + " tiles asked, the frame has " +
                                    std::to_string(N));
    SamplePlan p;
    p.frame_tiles = N;
    p.seed = spec.seed;
    p.chunk = std::min<uint32_t>(N, spec.chunk ? spec.chunk : defaultBlockTiles(pipelines, in_flight));
    p.warmup = spec.warmup >= 0 ? uint32_t(spec.warmup) : defaultWarmupTiles(p.chunk);
    p.cooldown = spec.cooldown >= 0 ? uint32_t(spec.cooldown) : defaultCooldownTiles(p.chunk);
    p.warming = spec.warming > 0 ? uint32_t(spec.warming) : 0;
    const uint32_t L = p.chunk;
    const uint32_t blocks = (N + L - 1) / L;
    std::vector<double> x(blocks, 0.0);
    for (uint32_t t = 0; t < N; ++t) x[t / L] += tile_aux[t];
    const double mean = std::accumulate(x.begin(), x.end(), 0.0) / blocks;
    std::vector<double> size(blocks);
    for (uint32_t b = 0; b < blocks; ++b) size[b] = x[b] + mean / 4;

    // The budget in blocks: the frame's tail (the blocks holding its last `in_flight` tiles,
    // in flight when the pipelines drain) and its head (the blocks holding its first
    // `in_flight` tiles, in flight when the chip's schedule settles) are always measured; the
    // others need at least two strata of two blocks for an interval.
    std::vector<char> certain(blocks, 0);
    uint32_t tail = 1;  // the last blocks holding at least in_flight tiles (the last may be partial)
    while (tail < blocks && N - (blocks - tail) * L < in_flight) ++tail;
    for (uint32_t b = blocks - tail; b < blocks; ++b) certain[b] = 1;
    p.tail_tiles = N - (blocks - tail) * L;
    const uint32_t rest_blocks = blocks - tail;  // blocks [0, rest_blocks): the head and the rest
    uint32_t head = 0;
    while (head < rest_blocks && uint64_t(head) * L < in_flight) ++head;
    for (uint32_t b = 0; b < head; ++b) certain[b] = 1;
    p.head_tiles = head * L;
    const uint32_t free_blocks = rest_blocks - head;  // those drawn at random
    const uint32_t budget = uint32_t(std::min<uint64_t>(blocks, std::max<uint64_t>(1, (n + L / 2) / L)));
    uint32_t m = std::min(free_blocks, std::max(budget > tail + head ? budget - tail - head : 0,
                                                std::min(kMinSampledBlocks, free_blocks)));
    std::vector<uint32_t> rest;
    if (m >= free_blocks) {
        for (uint32_t b = 0; b < rest_blocks; ++b) certain[b] = 1;
    } else {
        // Blocks larger than a stratum's share of x' are measured with certainty.
        for (bool moved = true; moved && m >= 2;) {
            moved = false;
            double total = 0;
            for (uint32_t b = 0; b < rest_blocks; ++b)
                if (!certain[b]) total += size[b];
            const uint32_t h = std::max<uint32_t>(1, m / 2);
            for (uint32_t b = 0; b < rest_blocks && m >= 2; ++b)
                if (!certain[b] && size[b] >= total / h && h > 1) {
                    certain[b] = 1;
                    --m;
                    moved = true;
                }
        }
        for (uint32_t b = 0; b < rest_blocks; ++b)
            if (!certain[b]) rest.push_back(b);
        std::stable_sort(rest.begin(), rest.end(),
                         [&](uint32_t a, uint32_t b) { return size[a] < size[b]; });
    }
    p.block_stratum.assign(blocks, 0);
    p.strata.push_back({0, 0, 0.0, true});  // the certainty stratum
    for (uint32_t b = 0; b < blocks; ++b)
        if (certain[b]) {
            ++p.strata[0].blocks;
            ++p.strata[0].sampled;
            p.strata[0].aux += x[b];
        }
    std::vector<std::vector<uint32_t>> members;
    if (!rest.empty() && m > 0) {
        const std::vector<uint32_t> s = cutStrata(rest, size, std::max<uint32_t>(1, m / 2));
        members.resize(s.back() + 1);
        for (size_t i = 0; i < rest.size(); ++i) members[s[i]].push_back(rest[i]);
        for (const std::vector<uint32_t>& mem : members) {
            SampleStratum st;
            st.blocks = uint32_t(mem.size());
            for (uint32_t b : mem) {
                st.aux += x[b];
                p.block_stratum[b] = uint32_t(p.strata.size());
            }
            p.strata.push_back(st);
        }
        // Two blocks each, the rest of the budget one by one to the largest strata.
        uint32_t left = m;
        for (size_t k = 1; k < p.strata.size(); ++k) {
            p.strata[k].sampled = std::min<uint32_t>({2, p.strata[k].blocks, left});
            left -= p.strata[k].sampled;
        }
        std::vector<size_t> by_size(p.strata.size() - 1);
        std::iota(by_size.begin(), by_size.end(), 1);
        std::stable_sort(by_size.begin(), by_size.end(), [&](size_t a, size_t b) {
            return p.strata[a].blocks > p.strata[b].blocks;
        });
        for (bool gave = true; left > 0 && gave;) {
            gave = false;
            for (size_t k : by_size)
                if (left > 0 && p.strata[k].sampled < p.strata[k].blocks) {
                    ++p.strata[k].sampled;
                    --left;
                    gave = true;
                }
        }
    }
    // The draw: n_h blocks of each stratum without replacement.
    std::mt19937_64 rng(spec.seed);
    std::vector<uint32_t> chosen;
    for (uint32_t b = 0; b < blocks; ++b)
        if (certain[b]) chosen.push_back(b);
    for (size_t k = 0; k < members.size(); ++k) {
        std::vector<uint32_t> mem = members[k];
        const uint32_t take = p.strata[k + 1].sampled;
        for (uint32_t i = 0; i < take; ++i) {
            const size_t j = i + size_t(rng() % (mem.size() - i));
            std::swap(mem[i], mem[j]);
            chosen.push_back(mem[i]);
        }
    }
    std::sort(chosen.begin(), chosen.end());
    std::vector<char> rendered(N, 0);
    for (uint32_t b : chosen) {
        SampleBlock sb;
        sb.block = b;
        sb.first = b * L;
        sb.tiles = std::min(L, N - sb.first);
        sb.stratum = certain[b] ? 0 : p.block_stratum[b];
        sb.aux = x[b];
        p.measured.push_back(sb);
        const uint32_t warm_first = sb.first >= p.warmup ? sb.first - p.warmup : 0;
        const uint32_t cool_end = std::min<uint64_t>(N, uint64_t(sb.first) + sb.tiles + p.cooldown);
        for (uint32_t t = warm_first; t < cool_end; ++t) rendered[t] = 1;
    }
    for (uint32_t t = 0; t < N; ++t)
        if (rendered[t]) p.positions.push_back(t);
    // A sample that renders more than half the frame saves less than half its time: the frame
    // is simulated whole instead, and its figures are exact.
    if (p.positions.size() * 2 > N && p.measuredTiles() < N) {
        SampleSpec whole = spec;
        whole.fraction = 1.0;
        whole.tiles = 0;
        SamplePlan w = planSample(tile_aux, whole, pipelines, in_flight);
        w.drawn_rendered = uint32_t(p.positions.size());
        return w;
    }
    p.drawn_rendered = uint32_t(p.positions.size());
    return p;
}

nlohmann::json Estimate::toJson() const {
    return {{"value", value}, {"ci95_low", low}, {"ci95_high", high}};
}

double Estimate::relativeHalfWidth() const {
    return value != 0.0 ? (high - low) / 2.0 / std::fabs(value) : 0.0;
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

/// Degrees of freedom below which the regression slope is not fitted.
constexpr uint32_t kMinRegressionDof = 8;

/// The design as the estimator sees it: per measured block its stratum and auxiliaries.
struct Design {
    const SamplePlan& plan;
    std::vector<double> x_work, x_pixels, x_reads;  ///< per measured block
    std::vector<double> X_work, X_pixels, X_reads;  ///< per stratum
    uint32_t dof = 0;
    /// Whether the work's regressions also fit a slope on the footprint reads (given, and
    /// kMinRegressionDof degrees of freedom left after both slopes).
    bool two_slopes = false;

    Design(const SamplePlan& p, const std::vector<double>& work, const std::vector<double>& pixels,
           const std::vector<double>& reads)
        : plan(p), X_work(p.strata.size(), 0.0), X_pixels(p.strata.size(), 0.0),
          X_reads(p.strata.size(), 0.0) {
        const uint32_t L = p.chunk;
        // Reads that are all zero (the emulated formats' walks leave no node lists) are none.
        const bool with_reads =
            std::any_of(reads.begin(), reads.end(), [](double r) { return r != 0.0; });
        for (uint32_t t = 0; t < p.frame_tiles; ++t) {
            const uint32_t h = p.block_stratum[t / L];
            X_work[h] += work[t];
            X_pixels[h] += pixels[t];
            if (with_reads) X_reads[h] += reads[t];
        }
        for (const SampleBlock& b : p.measured) {
            double w = 0, px = 0, r = 0;
            for (uint32_t t = b.first; t < b.first + b.tiles; ++t) {
                w += work[t];
                px += pixels[t];
                if (with_reads) r += reads[t];
            }
            x_work.push_back(w);
            x_pixels.push_back(px);
            x_reads.push_back(r);
        }
        uint32_t n = 0, h = 0;
        for (size_t k = 1; k < p.strata.size(); ++k)
            if (p.strata[k].sampled >= 2 && p.strata[k].sampled < p.strata[k].blocks) {
                n += p.strata[k].sampled;
                ++h;
            }
        dof = h == 0 ? 0 : (n > h + 1 ? n - h - 1 : std::max<uint32_t>(1, n - h));
        two_slopes = with_reads && h > 0 && n >= h + 2 + kMinRegressionDof;
        if (two_slopes) dof = n - h - 2;
    }

    struct Total {
        double value = 0.0;     ///< the blocks' estimated total
        double variance = 0.0;
    };
    /// The combined regression estimate of the blocks' total of y (per measured block) on x.
    Total regression(const std::vector<double>& y, const std::vector<double>& x,
                     const std::vector<double>& X) const {
        const size_t H = plan.strata.size();
        std::vector<double> ybar(H, 0.0), xbar(H, 0.0);
        std::vector<uint32_t> n(H, 0);
        for (size_t i = 0; i < y.size(); ++i) {
            const uint32_t h = plan.measured[i].stratum;
            ybar[h] += y[i];
            xbar[h] += x[i];
            ++n[h];
        }
        Total out;
        std::vector<double> g(H, 0.0);
        for (size_t h = 0; h < H; ++h) {
            if (h == 0) {
                out.value += ybar[0];  // the certain blocks: their sum
                continue;
            }
            if (n[h] == 0) continue;
            ybar[h] /= n[h];
            xbar[h] /= n[h];
            const SampleStratum& st = plan.strata[h];
            const double f = double(n[h]) / double(st.blocks);
            g[h] = n[h] >= 2 ? double(st.blocks) * st.blocks * (1.0 - f) / n[h] : 0.0;
        }
        // The slope. With enough residual degrees of freedom, the design-weighted least-squares
        // slope of y on x over every drawn block (weights N_h / n_h), across the strata: the
        // strata are cut along x, so x hardly varies within one, and a slope fitted within
        // them is the noise's (the design study, bench/sample_design, measured +74.6 % on a
        // frame whose strata held blocks of equal work). Below that, the combined ratio
        // b = Y^ / X^ (the stratified expansions of y and x over the drawn strata), which
        // needs no fit: sum_h N_h (ybar_h + b (Xbar_h - xbar_h)) is then Y^ X / X^, exact
        // when y is proportional to x (the expansion alone, b = 0, measured 5-10 % median
        // error there with y = x exactly). Either way the estimate is exact when y is an
        // affine (above) or proportional (below) function of x.
        double n_hat = 0, y_hat = 0, x_hat = 0;  // the drawn strata's expansions
        for (size_t h = 1; h < H; ++h) {
            if (n[h] > 0) n_hat += plan.strata[h].blocks;
            y_hat += plan.strata[h].blocks * ybar[h];
            x_hat += plan.strata[h].blocks * xbar[h];
        }
        // With two slopes (the work's quantities, two_slopes), the footprint reads z beside x:
        // their strata's means and expansion.
        const bool both = two_slopes && &X == &X_work;
        std::vector<double> zbar(H, 0.0);
        double z_hat = 0;
        if (both) {
            for (size_t i = 0; i < y.size(); ++i) zbar[plan.measured[i].stratum] += x_reads[i];
            for (size_t h = 1; h < H; ++h)
                if (n[h] > 0) {
                    zbar[h] /= n[h];
                    z_hat += plan.strata[h].blocks * zbar[h];
                }
        }
        // The estimate and its variance for the slopes b on x and c on z.
        auto estimate = [&](double b, double c) {
            Total t;
            t.value = out.value;
            for (size_t h = 1; h < H; ++h) {
                if (n[h] == 0) continue;
                const double N = plan.strata[h].blocks;
                double v = ybar[h] + b * (X[h] / N - xbar[h]);
                if (both) v += c * (X_reads[h] / N - zbar[h]);
                t.value += N * v;
            }
            for (size_t i = 0; i < y.size(); ++i) {
                const uint32_t h = plan.measured[i].stratum;
                if (h == 0 || g[h] == 0) continue;
                double e = (y[i] - ybar[h]) - b * (x[i] - xbar[h]);
                if (both) e -= c * (x_reads[i] - zbar[h]);
                t.variance += g[h] * e * e / (n[h] - 1);
            }
            return t;
        };
        double b = x_hat > 0 ? y_hat / x_hat : 0.0;
        if (dof < kMinRegressionDof) return estimate(b, 0.0);
        // The design-weighted moments of the drawn blocks about the weighted means.
        const double xm = x_hat / n_hat, ym = y_hat / n_hat, zm = z_hat / n_hat;
        double sxy = 0, sxx = 0, szz = 0, sxz = 0, szy = 0;
        for (size_t i = 0; i < y.size(); ++i) {
            const uint32_t h = plan.measured[i].stratum;
            if (h == 0) continue;
            const double w = double(plan.strata[h].blocks) / n[h];
            sxy += w * (x[i] - xm) * (y[i] - ym);
            sxx += w * (x[i] - xm) * (x[i] - xm);
            if (!both) continue;
            const double dz = x_reads[i] - zm;
            szz += w * dz * dz;
            sxz += w * (x[i] - xm) * dz;
            szy += w * dz * (y[i] - ym);
        }
        b = sxx > 0 ? sxy / sxx : 0.0;
        const Total one = estimate(b, 0.0);
        if (!both) return one;
        // Two slopes, the work predicting a tile's cost where its datapaths bound it and the
        // reads where the DRAM does, the sample deciding how much of each; collinear (or
        // constant) auxiliaries leave the work's slope alone. Their estimate, with the wider of
        // the two fits' variances: the second slope is chosen by the sample, and the narrower
        // interval alone held the full run less often in real runs (tlm-sampled under rpu at
        // 512x384: 92 against 99 of 120).
        const double det = sxx * szz - sxz * sxz;
        if (!(det > 1e-9 * sxx * szz)) return one;
        const Total two = estimate((sxy * szz - szy * sxz) / det, (szy * sxx - sxy * sxz) / det);
        return {two.value, std::max(two.variance, one.variance)};
    }
    /// The variance of the stratified expansion of y's total (per measured block; no
    /// auxiliary, so no slope): sum_h N_h^2 (1 - f_h) / n_h s_y,h^2, the certain blocks none.
    double expansionVariance(const std::vector<double>& y) const {
        return regression(y, std::vector<double>(y.size(), 0.0),
                          std::vector<double>(plan.strata.size(), 0.0))
            .variance;
    }
};

/// One shared quantity of the sampled run: its per-tile shares and the run's total.
struct Quantity {
    std::vector<double> measured;  ///< per measured block: its tiles' shares
    double rendered = 0.0;         ///< shares of every rendered tile
    double run_total = 0.0;        ///< the sampled run's total
    double divisor = 1.0;          ///< shares per unit of the total (pipelines for cycles)
};

double measuredSum(const Quantity& q) {
    double v = 0;
    for (double y : q.measured) v += y;
    return v;
}

Quantity quantity(const SamplePlan& plan, const std::vector<uint32_t>& index_of,
                  const std::vector<double>& shares, double run_total, double divisor) {
    Quantity q;
    q.run_total = run_total;
    q.divisor = divisor;
    for (double v : shares) q.rendered += v;
    for (const SampleBlock& b : plan.measured) {
        double y = 0;
        for (uint32_t t = b.first; t < b.first + b.tiles; ++t) y += shares[index_of[t]];
        q.measured.push_back(y);
    }
    return q;
}

/// Throws std::logic_error unless the auxiliaries are the frame's and `run` has the shares of
/// every rendered tile, of as many counters as its totals; returns its totals' counters.
std::vector<uint64_t> checkRun(const SamplePlan& plan, const SampledRun& run, const char* what,
                               const std::vector<double>& tile_aux,
                               const std::vector<double>& tile_pixels) {
    if (tile_aux.size() != plan.frame_tiles || tile_pixels.size() != plan.frame_tiles)
        throw std::logic_error(std::string(what) + ": auxiliaries of " +
                               std::to_string(tile_aux.size()) + " and " +
                               std::to_string(tile_pixels.size()) + " tiles for a frame of " +
                               std::to_string(plan.frame_tiles));
    const traces::TileShares* sh = run.shares;
    if (!sh || sh->cycles().size() != plan.positions.size() ||
        sh->finished() != plan.positions.size())
        throw std::logic_error(std::string(what) + ": the shares of " +
                               std::to_string(sh ? sh->finished() : 0) + " tiles for " +
                               std::to_string(plan.positions.size()) + " rendered");
    std::vector<uint64_t> totals = traces::shareCounters(run.final_snapshot);
    if (sh->counters().size() != totals.size())
        throw std::logic_error(std::string(what) + ": shares of " +
                               std::to_string(sh->counters().size()) + " counters, " +
                               std::to_string(totals.size()) + " totals");
    return totals;
}

/// Each walk position's index among the rendered tiles (0 for the others).
std::vector<uint32_t> renderedIndex(const SamplePlan& plan) {
    std::vector<uint32_t> index_of(plan.frame_tiles, 0);
    for (uint32_t j = 0; j < plan.positions.size(); ++j) index_of[plan.positions[j]] = j;
    return index_of;
}

/// The figures derived from the estimates: fps from the cycles, read + write GB/s.
void deriveFigures(SampleEstimate& e, double hz) {
    e.fps.value = e.cycles.value > 0 ? hz / e.cycles.value : 0.0;
    e.fps.low = e.cycles.high > 0 ? hz / e.cycles.high : 0.0;
    e.fps.high = e.cycles.low > 0 ? hz / e.cycles.low : std::numeric_limits<double>::max();
    // Read + write: the sum, the intervals' half-widths added (conservative).
    e.dram_gbps.value = e.dram_read_gbps.value + e.dram_write_gbps.value;
    e.dram_gbps.low = e.dram_read_gbps.low + e.dram_write_gbps.low;
    e.dram_gbps.high = e.dram_read_gbps.high + e.dram_write_gbps.high;
}

}  // namespace

SampleEstimate estimateFrame(const SamplePlan& plan, const SampledRun& run,
                             const std::vector<double>& tile_aux,
                             const std::vector<double>& tile_pixels,
                             const std::vector<double>& tile_reads) {
    const std::vector<uint64_t> totals = checkRun(plan, run, "sampled run", tile_aux, tile_pixels);
    if (!tile_reads.empty() && tile_reads.size() != plan.frame_tiles)
        throw std::logic_error("sampled run: footprint reads of " + std::to_string(tile_reads.size()) +
                               " tiles for a frame of " + std::to_string(plan.frame_tiles));
    const traces::TileShares* sh = run.shares;
    const std::vector<uint32_t> index_of = renderedIndex(plan);
    const Design d(plan, tile_aux, tile_pixels, tile_reads);
    const double t95 = d.dof > 0 ? studentT95(d.dof) : 0.0;
    const size_t kinds = run.cache_names.size();
    const traces::SeriesSnapshot& fin = run.final_snapshot;

    auto make = [&](const std::vector<double>& shares, double total, double divisor) {
        return quantity(plan, index_of, shares, total, divisor);
    };
    const Quantity cyc = make(sh->cycles(), double(fin.cycle), double(run.pipelines));
    std::vector<Quantity> counters;
    for (size_t c = 0; c < totals.size(); ++c)
        counters.push_back(make(sh->counters()[c], double(totals[c]), 1.0));
    const Quantity& rd = counters[0];
    const Quantity& wr = counters[1];

    // A total: the sampled run's, its unmeasured rendered tiles' shares replaced by the
    // estimate of every unmeasured block's.
    // Every tile measured: the run's own totals, exactly (no sum of shares in another order).
    const bool whole = plan.measuredTiles() == plan.frame_tiles;
    auto total = [&](const Quantity& q, bool by_pixels) {
        Estimate e;
        if (whole) {
            e.value = e.low = e.high = q.run_total;
            return e;
        }
        const Design::Total r = d.regression(q.measured, by_pixels ? d.x_pixels : d.x_work,
                                             by_pixels ? d.X_pixels : d.X_work);
        // The blocks' total is never below the shares measured in them (a cost is >= 0).
        const double blocks_total = std::max(r.value, measuredSum(q));
        e.value = q.run_total + (blocks_total - q.rendered) / q.divisor;
        const double half = t95 * std::sqrt(r.variance) / q.divisor;
        // The floor: the unmeasured blocks cost nothing.
        const double floor = q.run_total + (measuredSum(q) - q.rendered) / q.divisor;
        e.low = std::max(std::max(0.0, floor), e.value - half);
        e.high = e.value + half;
        return e;
    };
    // num / den x scale, linearised: the interval of the residual num - r den.
    auto ratio = [&](const Quantity& num, const Quantity& den, double scale, bool num_by_pixels) {
        Estimate e;
        const double a = total(num, num_by_pixels).value, b = total(den, false).value;
        if (b <= 0) {
            e.value = e.low = e.high = std::nan("");
            return e;
        }
        const double r = a / b;
        std::vector<double> z;
        for (size_t i = 0; i < num.measured.size(); ++i)
            z.push_back(num.measured[i] / num.divisor - r * den.measured[i] / den.divisor);
        const Design::Total v = d.regression(z, d.x_work, d.X_work);
        const double half = t95 * std::sqrt(v.variance) / b * scale;
        e.value = r * scale;
        e.low = e.value - half;
        e.high = e.value + half;
        return e;
    };

    SampleEstimate e;
    e.degrees_of_freedom = d.dof;
    e.slopes = d.two_slopes ? "auxiliary+footprint_reads"
               : d.dof >= kMinRegressionDof ? "auxiliary"
                                            : "ratio";
    e.simulated_cycles = fin.cycle;
    e.drain_cycles = double(fin.cycle) - cyc.rendered / cyc.divisor;
    e.cycles = total(cyc, false);
    const double hz = run.clock_mhz * 1e6;
    e.dram_bytes_read = total(rd, false);
    e.dram_bytes_written = total(wr, true);
    e.dram_read_gbps = ratio(rd, cyc, hz / 1e9, false);
    e.dram_write_gbps = ratio(wr, cyc, hz / 1e9, true);  // the writes' total is the pixels'
    e.cache_names = run.cache_names;
    for (size_t k = 0; k < kinds; ++k) {
        const Quantity& reads = counters[2 + k];
        const Quantity& hits = counters[2 + kinds + k];
        e.hit_rate.push_back(ratio(hits, reads, 1.0, false));
        e.cache_reads.push_back(total(reads, false));
    }
    deriveFigures(e, hz);
    return e;
}

SampleEstimate estimateCalibrated(const SamplePlan& plan, const SampledRun& run,
                                  const Calibration& cal, const std::vector<double>& tile_aux,
                                  const std::vector<double>& tile_pixels) {
    const std::vector<uint64_t> S = checkRun(plan, run, "sampled run", tile_aux, tile_pixels);
    const std::vector<uint64_t> M =
        checkRun(plan, cal.sample, "calibration run", tile_aux, tile_pixels);
    const std::vector<uint64_t> F = traces::shareCounters(cal.frame);
    if (M.size() != S.size() || F.size() != S.size() ||
        cal.sample.cache_names != run.cache_names)
        throw std::logic_error("calibration run: its counters are not the sampled run's");
    const std::vector<uint32_t> index_of = renderedIndex(plan);
    const Design d(plan, tile_aux, tile_pixels, {});
    const double t95 = d.dof > 0 ? studentT95(d.dof) : 0.0;

    /// One quantity: the frame's estimate, each measured block's residual against the model
    /// (in the quantity's units) and the shares of every rendered tile.
    struct Calibrated {
        double value = 0.0;
        std::vector<double> residual;
        double rendered = 0.0;
    };
    auto calibrate = [&](const std::vector<double>& y_shares, double s, const std::vector<double>& x_shares,
                         double m, double f, double divisor) {
        const Quantity y = quantity(plan, index_of, y_shares, s, divisor);
        const Quantity x = quantity(plan, index_of, x_shares, m, divisor);
        Calibrated c;
        c.rendered = y.rendered;
        // The ratio estimate: the sampled run scaled as the model scales from the sample to the
        // frame (the difference when the model saw none of it on the sample).
        const double r = m > 0 ? s / m : 0.0;
        c.value = m > 0 ? f * r : s + f;
        for (size_t i = 0; i < y.measured.size(); ++i)
            c.residual.push_back((y.measured[i] - (m > 0 ? r : 1.0) * x.measured[i]) / divisor);
        return c;
    };
    // The blocks' variation of the sampled model against the calibrating one, stratified: the
    // variance of the frame's total of the residuals (the certain blocks add none).
    auto halfWidth = [&](const std::vector<double>& residual) {
        return t95 * std::sqrt(d.expansionVariance(residual));
    };
    auto total = [&](const Calibrated& c) {
        Estimate e;
        const double half = halfWidth(c.residual);
        e.value = c.value;
        e.low = std::max(0.0, c.value - half);
        e.high = c.value + half;
        return e;
    };
    // num / den x scale, linearised: the interval of the residual num - r den.
    auto ratio = [&](const Calibrated& num, const Calibrated& den, double scale) {
        Estimate e;
        if (den.value <= 0) {
            e.value = e.low = e.high = std::nan("");
            return e;
        }
        const double r = num.value / den.value;
        std::vector<double> z;
        for (size_t i = 0; i < num.residual.size(); ++i)
            z.push_back(num.residual[i] - r * den.residual[i]);
        const double half = halfWidth(z) / den.value * scale;
        e.value = r * scale;
        e.low = e.value - half;
        e.high = e.value + half;
        return e;
    };

    const traces::TileShares& ys = *run.shares;
    const traces::TileShares& xs = *cal.sample.shares;
    const double pipes = double(run.pipelines);
    const Calibrated cyc = calibrate(ys.cycles(), double(run.final_snapshot.cycle), xs.cycles(),
                                     double(cal.sample.final_snapshot.cycle), double(cal.frame.cycle),
                                     pipes);
    std::vector<Calibrated> counters;
    for (size_t c = 0; c < S.size(); ++c)
        counters.push_back(calibrate(ys.counters()[c], double(S[c]), xs.counters()[c],
                                     double(M[c]), double(F[c]), 1.0));

    SampleEstimate e;
    e.estimator = "ratio";
    e.degrees_of_freedom = d.dof;
    e.simulated_cycles = run.final_snapshot.cycle;
    e.drain_cycles = double(run.final_snapshot.cycle) - cyc.rendered / pipes;
    const double hz = run.clock_mhz * 1e6;
    e.cycles = total(cyc);
    e.dram_bytes_read = total(counters[0]);
    e.dram_bytes_written = total(counters[1]);
    e.dram_read_gbps = ratio(counters[0], cyc, hz / 1e9);
    e.dram_write_gbps = ratio(counters[1], cyc, hz / 1e9);
    e.cache_names = run.cache_names;
    const size_t kinds = run.cache_names.size();
    for (size_t k = 0; k < kinds; ++k) {
        e.hit_rate.push_back(ratio(counters[2 + kinds + k], counters[2 + k], 1.0));
        e.cache_reads.push_back(total(counters[2 + k]));
    }
    deriveFigures(e, hz);
    const double m = double(cal.sample.final_snapshot.cycle);
    e.calibration = {{"model", cal.model},
                     {"frame_cycles", cal.frame.cycle},
                     {"sample_cycles", cal.sample.final_snapshot.cycle},
                     {"factor", m > 0 ? double(run.final_snapshot.cycle) / m : 0.0},
                     {"seconds", cal.seconds}};
    return e;
}

nlohmann::json SampleEstimate::toJson(const SamplePlan& plan) const {
    nlohmann::json j;
    j["frame_tiles"] = plan.frame_tiles;
    j["measured_tiles"] = plan.measuredTiles();
    j["rendered_tiles"] = plan.positions.size();
    j["fraction_measured"] = double(plan.measuredTiles()) / double(plan.frame_tiles);
    j["fraction_rendered"] = double(plan.positions.size()) / double(plan.frame_tiles);
    j["block_tiles"] = plan.chunk;
    j["warmup_tiles"] = plan.warmup;
    j["cooldown_tiles"] = plan.cooldown;
    // The functional warming: "all" (every skipped tile), a count, or 0 (none).
    j["warming_tiles"] = plan.warming >= uint32_t(kWarmTheGap) ? nlohmann::json("all")
                                                              : nlohmann::json(plan.warming);
    j["tail_tiles"] = plan.tail_tiles;
    j["head_tiles"] = plan.head_tiles;
    j["drawn_rendered_tiles"] = plan.drawn_rendered;
    j["estimator"] = estimator;
    j["slopes"] = slopes;
    j["auxiliary"] = plan.auxiliary;
    j["calibration"] = calibration;
    j["seed"] = plan.seed;
    j["blocks_measured"] = plan.measured.size();
    j["blocks_certain"] = plan.strata.empty() ? 0u : plan.strata[0].blocks;
    j["strata"] = plan.strata.empty() ? 0u : uint32_t(plan.strata.size() - 1);
    j["degrees_of_freedom"] = degrees_of_freedom;
    j["simulated_cycles"] = simulated_cycles;
    j["drain_cycles"] = drain_cycles;
    j["measured_first_tiles"] = nlohmann::json::array();
    for (const SampleBlock& b : plan.measured) j["measured_first_tiles"].push_back(b.first);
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
