#include "traces/vcd_trace.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace rtsim::traces {

const std::vector<std::string>& vcdUnitNames() {
    static const std::vector<std::string> names = {"rgs", "tu", "lu", "iu", "xu", "cache", "memif"};
    return names;
}

std::vector<std::string> parseVcdUnits(const std::string& list) {
    std::vector<std::string> units;
    size_t pos = 0;
    while (pos <= list.size() && !list.empty()) {
        const size_t comma = list.find(',', pos);
        const std::string u = list.substr(pos, comma == std::string::npos ? std::string::npos
                                                                          : comma - pos);
        const auto& ok = vcdUnitNames();
        if (std::find(ok.begin(), ok.end(), u) == ok.end())
            throw std::invalid_argument("--vcd-units: '" + u +
                                        "' is not a unit (rgs, tu, lu, iu, xu, cache, memif)");
        units.push_back(u);
        if (comma == std::string::npos) break;
        pos = comma + 1;
    }
    return units;
}

void parseVcdWindow(const std::string& text, uint64_t& start, uint64_t& end) {
    const size_t colon = text.find(':');
    auto bad = [&] {
        return std::invalid_argument("--vcd-window: '" + text +
                                     "' is not START:END (chip cycles, START < END)");
    };
    if (colon == std::string::npos) throw bad();
    auto num = [&](const std::string& s, uint64_t dflt) -> uint64_t {
        if (s.empty()) return dflt;
        if (s.find_first_not_of("0123456789") != std::string::npos) throw bad();
        try {
            return std::stoull(s);
        } catch (const std::exception&) {
            throw bad();
        }
    };
    start = num(text.substr(0, colon), 0);
    end = num(text.substr(colon + 1), std::numeric_limits<uint64_t>::max());
    if (start >= end) throw bad();
}

namespace {
/// The least a sampled cycle from `start` on adds to the VCD: its time stamp "#<ps>\n" and the
/// change of the `cycle` signal "b<binary> <id>\n", with as many digits as at `start`.
uint64_t minBytesPerCycle(uint64_t start, sc_core::sc_time period) {
    uint64_t ps = uint64_t((double(start) + 0.5) * period.to_seconds() * 1e12), digits = 1, bits = 1;
    while (ps >= 10) { ps /= 10; ++digits; }
    for (uint64_t c = start; c > 1; c >>= 1) ++bits;
    return (digits + 2) + (bits + 4);
}
}  // namespace

VcdTracer::VcdTracer(sc_core::sc_module_name name, const std::string& path,
                     sc_core::sc_time period, uint64_t start, uint64_t end,
                     const std::vector<std::string>& units, std::vector<VcdProbe> probes)
    : sc_core::sc_module(name),
      path_(path),
      tmp_base_(path + ".tmp"),
      guard_(path, "the VCD"),
      period_(period),
      start_(start),
      end_(end),
      cycle_("cycle") {
    for (VcdProbe& p : probes) {
        bool keep = units.empty();
        for (const std::string& t : p.tags)
            keep = keep || std::find(units.begin(), units.end(), t) != units.end();
        if (keep) probes_.push_back(std::move(p));
    }
    // Fail early (before simulating) if the window cannot fit: every sampled cycle writes at
    // least its time stamp and the `cycle` signal.
    if (end_ != std::numeric_limits<uint64_t>::max()) {
        const uint64_t per_cycle = minBytesPerCycle(start_, period_);
        guard_.checkBeforeWriting((end_ - start_) * per_cycle,
                                  std::to_string(end_ - start_) + " cycles of --vcd-window, " +
                                      std::to_string(per_cycle) + " bytes each at least");
    } else
        guard_.checkBeforeWriting(0, "");
    // Fail early (before simulating) if the file cannot be written.
    {
        std::FILE* f = std::fopen((tmp_base_ + ".vcd").c_str(), "w");
        if (!f)
            throw std::runtime_error(path_ + ": cannot write the VCD (" + std::strerror(errno) +
                                     ")");
        std::fclose(f);
    }
    file_ = sc_core::sc_create_vcd_trace_file(tmp_base_.c_str());
    if (!file_) throw std::runtime_error(path_ + ": cannot create the VCD");
    file_->set_time_unit(1, sc_core::SC_PS);
    sc_core::sc_trace(file_, cycle_, "cycle");
    for (const VcdProbe& p : probes_) {
        if (p.boolean) {
            slot_.push_back(int(bools_.size()));
            bools_.push_back(std::make_unique<sc_core::sc_signal<bool>>(
                sc_core::sc_gen_unique_name("probe")));
            sc_core::sc_trace(file_, *bools_.back(), p.name);
        } else {
            slot_.push_back(int(ints_.size()));
            ints_.push_back(std::make_unique<sc_core::sc_signal<int>>(
                sc_core::sc_gen_unique_name("probe")));
            sc_core::sc_trace(file_, *ints_.back(), p.name);
        }
    }
    SC_THREAD(run);
}

VcdTracer::~VcdTracer() {
    if (closed_) return;
    if (file_) sc_core::sc_close_vcd_trace_file(file_);
    std::remove((tmp_base_ + ".vcd").c_str());
}

void VcdTracer::run() {
    // The falling edge of cycle c is at (c + 1/2) periods.
    sc_core::wait(period_ * double(start_) + period_ / 2.0);
    for (uint64_t c = start_; c < end_; ++c) {
        sample(c);
        sc_core::wait(period_);
    }
}

void VcdTracer::sample(uint64_t cycle) {
    // The disk's free space, every 4096 cycles (SystemC writes the file; its size says how far).
    if ((cycle & 4095) == 0) {
        struct stat st {};
        if (::stat((tmp_base_ + ".vcd").c_str(), &st) == 0) guard_.grew(uint64_t(st.st_size));
    }
    cycle_.write(int(cycle));
    for (size_t i = 0; i < probes_.size(); ++i) {
        const int64_t v = probes_[i].value();
        if (probes_[i].boolean)
            bools_[size_t(slot_[i])]->write(v != 0);
        else
            ints_[size_t(slot_[i])]->write(int(v));
    }
}

void VcdTracer::close() {
    if (closed_) return;
    closed_ = true;
    sc_core::sc_close_vcd_trace_file(file_);
    file_ = nullptr;
    const std::string tmp = tmp_base_ + ".vcd";
    if (std::rename(tmp.c_str(), path_.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        std::remove(tmp.c_str());
        throw std::runtime_error(path_ + ": cannot rename " + tmp + " (" + why + ")");
    }
}

}  // namespace rtsim::traces
