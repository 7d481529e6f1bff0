// Waveforms: a VCD file (SystemC's sc_create_vcd_trace_file) of probes the chip names — each
// inter-unit channel's occupancy, valid (an item committed) and ready (room committed), each
// cache's outstanding misses, each unit's activity state — readable in GTKWave.
//
// Contract:
//  - Every probe drives one sc_signal (bool or int) that is traced under the probe's name.
//  - The signals are written at the falling edge of each chip cycle c with start <= c < end
//    (the window; the process sleeps outside it), with the state at the end of cycle c; a
//    signal "cycle" carries c. Outside the window the signals keep their last value, so the
//    VCD holds no value changes there. The frame's last cycle is not in the file: SystemC
//    dumps nothing in the time step that sc_stop() ends (its falling edge).
//  - The file is written as PATH.tmp.vcd and renamed to PATH by close() (called after the
//    simulation); without close() the temporary is removed when the tracer is destroyed.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <systemc>

#include "traces/disk_space.h"

namespace rtsim::traces {

/// One traced value.
struct VcdProbe {
    std::string name;               ///< VCD name, '.' separating scopes ("p0_packets.valid")
    std::vector<std::string> tags;  ///< units it belongs to (for --vcd-units)
    bool boolean = false;           ///< a 1-bit wire, else a 32-bit integer
    std::function<int64_t()> value; ///< read at each sampled falling edge
};

/// The units --vcd-units accepts: rgs, tu, lu, iu, xu (two-level scenes), cache, memif.
const std::vector<std::string>& vcdUnitNames();
/// Parse "tu,cache" (empty: every unit); throws std::invalid_argument naming --vcd-units and
/// the accepted names.
std::vector<std::string> parseVcdUnits(const std::string& list);
/// Parse "START:END" (either may be empty: 0 / the end of the frame) into [start, end);
/// throws std::invalid_argument naming --vcd-window.
void parseVcdWindow(const std::string& text, uint64_t& start, uint64_t& end);

class VcdTracer : public sc_core::sc_module {
public:
    SC_HAS_PROCESS(VcdTracer);
    /// Keeps the probes having a tag in `units` (all if `units` is empty); `period` is one
    /// chip cycle (first rising edge at time 0). Throws std::runtime_error naming PATH if the
    /// file cannot be created.
    VcdTracer(sc_core::sc_module_name name, const std::string& path, sc_core::sc_time period,
              uint64_t start, uint64_t end, const std::vector<std::string>& units,
              std::vector<VcdProbe> probes);
    ~VcdTracer() override;

    /// Close the VCD and rename it into place (throws std::runtime_error on failure).
    void close();
    /// Probes traced (after the --vcd-units filter).
    size_t probes() const { return probes_.size(); }

private:
    void run();
    void sample(uint64_t cycle);

    std::string path_, tmp_base_;
    DiskGuard guard_;  ///< the disk under the VCD: checked at the start and as it grows
    sc_core::sc_time period_;
    uint64_t start_, end_;
    std::vector<VcdProbe> probes_;
    std::vector<std::unique_ptr<sc_core::sc_signal<bool>>> bools_;
    std::vector<std::unique_ptr<sc_core::sc_signal<int>>> ints_;
    std::vector<int> slot_;  ///< per probe: index into bools_ or ints_
    sc_core::sc_signal<int> cycle_;
    sc_core::sc_trace_file* file_ = nullptr;
    bool closed_ = false;
};

}  // namespace rtsim::traces
