// A cycle-level DDR DRAM model in the style of DRAMSim3 / Ramulator: per channel a request
// queue and a command scheduler; per bank a row buffer; DDR command timing in DRAM clock cycles
// (tRCD, tCL, tCWL, tRP, tRAS, tCCD, tRRD, tRTP, tWR) and a data bus that one burst occupies for
// BL/2 clocks.
//
// Timing of one request on channel c (cycles of dram_clk; A = the cycle the request is first
// visible in requests[c], i.e. one cycle after it was pushed; commands may issue at A):
//   row hit      (its row open):        RD at A,                  response pushed at A + tCL + BL/2
//   row miss     (bank precharged):     ACT at A, RD at A + tRCD, response at A + tRCD + tCL + BL/2
//   row conflict (another row open):    PRE at A, ACT at A + tRP, RD at A + tRP + tRCD,
//                                       response at A + tRP + tRCD + tCL + BL/2
// each command delayed as needed by: one command per channel per cycle; ACT >= PRE + tRP (same
// bank), ACT >= previous ACT + tRRD (same rank); RD/WR >= ACT + tRCD (same bank), >= previous
// column command + tCCD (same channel), and its data (tCL, writes tCWL, after it) not before the
// data bus is free; PRE >= ACT + tRAS, >= RD + tRTP, >= end of write data + tWR (same bank).
// Writes: WR at the same points, response pushed at WR + tCWL + BL/2. A request of more than one
// burst issues one column command per burst-sized aligned piece it touches, and responds after
// its last burst. Not modelled: refresh, bus turnaround between reads and writes, tFAW, power.
//
// Scheduling (one command per channel per cycle): column commands that are ready first (under
// FR-FCFS any queued request; under FCFS only the oldest request of its bank), oldest first;
// then ACT or PRE of the oldest eligible request that can issue now; then, under the closed-row
// policy, PRE of a bank whose open row no queued request wants. Under FR-FCFS a bank is not
// precharged while a queued request hits its open row. A request waits for every older queued
// request to overlapping bytes (same-address order).
//
// A row hit / miss / conflict is counted by the first command issued for the request (RD/WR,
// ACT or PRE), i.e. the row buffer's state when the request is served.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "memory/dram.h"
#include "memory/dram_address_map.h"

namespace rtsim::mem {

/// Counters of one DDR channel.
struct DdrChannelStats : DramTrafficStats {
    uint64_t row_hits = 0;              ///< requests whose row was open when served
    uint64_t row_misses = 0;            ///< requests that found their bank precharged
    uint64_t row_conflicts = 0;         ///< requests that found another row open
    uint64_t activates = 0;             ///< ACT commands
    uint64_t precharges = 0;            ///< PRE commands
    uint64_t read_bursts = 0;           ///< RD commands (bursts read)
    uint64_t write_bursts = 0;          ///< WR commands (bursts written)
    uint64_t data_bus_busy_cycles = 0;  ///< DRAM cycles the data bus carried a burst
};

/// Register the model's counters as "<prefix>.cycles" and "<prefix>.channel<c>.<counter>"
/// (with the derived figures): the one declaration, used by DramDdr and by the schema of the
/// modes that do not simulate the DRAM (declareDramStats). The counters must outlive the
/// registry's use.
void registerDdrStats(rtl::StatsRegistry& stats, const std::string& prefix, const DramConfig& cfg,
                      const uint64_t* cycles, const std::vector<const DdrChannelStats*>& channels);

class DramDdr : public Dram {
  public:
    SC_HAS_PROCESS(DramDdr);
    DramDdr(const sc_core::sc_module_name& name, const DramConfig& cfg, MemoryBackdoor& memory,
            DramPorts& ports);

    void registerStats(rtl::StatsRegistry& stats, const std::string& prefix) const override;
    uint64_t cycles() const override { return cycle_; }
    // Under the activity-driven scheduler (rtl_model/clocked.h).
    void clockEdge() override { tick(); }
    uint64_t quietCycles() const override;
    const DdrChannelStats& channelStats(uint32_t c) const { return channels_.at(c).stats; }
    const DramConfig& config() const { return cfg_; }

  private:
    struct Bank {
        bool open = false;
        uint64_t row = 0;
        uint64_t next_act = 0;  ///< earliest ACT (tRP after PRE)
        uint64_t next_col = 0;  ///< earliest RD/WR (tRCD after ACT)
        uint64_t next_pre = 0;  ///< earliest PRE (tRAS, tRTP, tWR)
    };
    struct Request {
        rtl::MemRequest req;
        uint64_t seq = 0;   ///< arrival order
        uint32_t bank = 0;  ///< index rank * banks + bank
        uint32_t rank = 0;
        uint64_t row = 0;
        uint32_t bursts_left = 0;
        uint64_t next_burst_addr = 0;  ///< aligned address of the next burst to issue
        bool served = false;           ///< first command issued (row hit/miss/conflict counted)
        bool performed = false;        ///< bytes read from / written to the backdoor (first RD/WR)
        uint64_t done = 0;  ///< cycle its last burst's data ends (valid when bursts_left 0)
        uint32_t blockers = 0;  ///< older queued requests to overlapping bytes not performed yet
        rtl::MemResponse resp;
    };
    struct ChannelState {
        std::vector<Bank> banks;
        std::vector<uint64_t> next_act_rank;  ///< tRRD per rank
        /// The queued requests: queue_depth slots (a request stays in its slot while queued,
        /// so the line-sized payloads are not moved), the free ones, and the queue's order.
        std::vector<Request> slots;
        std::vector<uint32_t> free_slots;
        std::vector<uint32_t> queue;  ///< slots, oldest first
        /// Per bank: its queued requests with bursts left (seq and slot), oldest first (the
        /// index behind the FCFS rule: only a bank's oldest such request may be served, so
        /// the FCFS scheduler looks at the banks' heads, not at the whole queue).
        struct Pending {
            uint64_t seq;
            uint32_t slot;
        };
        std::vector<std::deque<Pending>> bank_pending;
        std::vector<uint64_t> bank_head;  ///< per bank: bank_pending's front seq (UINT64_MAX: none)
        std::vector<uint32_t> bank_head_slot;  ///< per bank: bank_pending's front slot
        /// The slots of the queued requests with every burst issued (to answer), in the order
        /// they completed.
        std::vector<uint32_t> completed;
        uint64_t next_done = 0;  ///< no complete request's data ends before this cycle
        uint64_t next_col_cmd = 0;            ///< tCCD
        uint64_t data_bus_free = 0;           ///< first cycle the data bus is free
        DdrChannelStats stats;
    };

    void tick();
    void accept(uint32_t c);
    void respond(uint32_t c);
    void schedule(uint32_t c);
    /// The requests the scheduler may serve now, oldest first, into `eligible_`.
    void findEligible(const ChannelState& ch);
    bool rowWanted(const ChannelState& ch, uint32_t bank, uint64_t row) const;
    bool colReady(const ChannelState& ch, const Request& r) const;
    void issueCol(ChannelState& ch, Request& r);
    void issueAct(ChannelState& ch, Request& r);
    void issuePre(ChannelState& ch, uint32_t bank);

    DramConfig cfg_;
    DramAddressMap map_;
    MemoryBackdoor& memory_;
    DramPorts& ports_;
    std::vector<ChannelState> channels_;
    uint64_t cycle_ = 0;
    uint64_t next_seq_ = 0;
    bool acted_ = false;  ///< this cycle: a command issued
    /// Scratch of schedule(): the eligible requests, oldest first.
    struct Eligible {
        uint64_t seq;
        uint32_t slot;
    };
    std::vector<Eligible> eligible_;
};

}  // namespace rtsim::mem
