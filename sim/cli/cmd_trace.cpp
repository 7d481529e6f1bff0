// `rtsim trace dump FILE [--limit N] [--format text|dramsim3|ramulator2] [--burst-bytes B]`
// prints a memory-access trace (written by `rtsim run --mem-trace FILE`) as text, or as the
// trace input of DRAMSim3 / Ramulator 2; `rtsim trace stats FILE` summarises it. Exit status 0,
// or 2 if the file is not a valid trace.
#include <iostream>

#include "sim/cli/cli_commands.h"
#include "traces/mem_trace.h"
#include "traces/mem_trace_text.h"

namespace rtsim {

void registerTraceCommand(CLI::App& app, int& exit_status) {
    struct Args {
        std::string file;
        uint64_t limit = 0;
        std::string format = "text";
        uint32_t burst_bytes = 64;
    };
    auto args = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand("trace", "inspect a memory-access trace (rtsim run "
                                                "--mem-trace FILE): dump or stats");
    cmd->require_subcommand(1);
    CLI::App* dump = cmd->add_subcommand(
        "dump", "print the records: rtsim's text, or DRAMSim3 / Ramulator 2 trace input");
    dump->add_option("file", args->file, "memory trace file")
        ->required()
        ->check(CLI::ExistingFile);
    dump->add_option("--limit", args->limit, "print at most N lines (0 = all)")
        ->capture_default_str();
    dump->add_option("--format", args->format,
                     "text (every record), dramsim3 (\"ADDR READ|WRITE DRAM-CYCLE\") or "
                     "ramulator2 (\"LD|ST ADDR\"): DRAM records only")
        ->check(CLI::IsMember({"text", "dramsim3", "ramulator2"}))
        ->capture_default_str();
    dump->add_option("--burst-bytes", args->burst_bytes,
                     "dramsim3 / ramulator2: one transaction per aligned burst of this many "
                     "bytes (a power of two)")
        ->check(CLI::Range(1u, 65536u))
        ->capture_default_str();
    dump->callback([args, &exit_status] {
        const traces::MemTrace t = traces::readMemTrace(args->file);
        traces::dumpMemTrace(t, traces::parseMemTraceTextFormat(args->format), args->limit,
                             args->burst_bytes, std::cout);
        std::cout.flush();
        exit_status = 0;
    });
    CLI::App* stats = cmd->add_subcommand(
        "stats", "summarise: records, bytes per requester, reads and writes, hit rate per "
                 "cache, DRAM bytes and address range per memory section");
    stats->add_option("file", args->file, "memory trace file")
        ->required()
        ->check(CLI::ExistingFile);
    stats->callback([args, &exit_status] {
        traces::summariseMemTrace(traces::readMemTrace(args->file), std::cout);
        std::cout.flush();
        exit_status = 0;
    });
}

}  // namespace rtsim
