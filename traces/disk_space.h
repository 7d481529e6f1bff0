// Free disk space for trace files: a trace that would fill the disk holding it stops the run
// with a clear error (the trace named, what it had written, what is left) instead of filling
// the disk and failing everything written after it. How large a trace grows depends on what
// the frame does, which is known only once it runs; so the space is checked when the trace is
// opened (against a lower bound of its size where one is known: a VCD window's cycles) and
// again every 16 MiB it grows.
#pragma once

#include <cstdint>
#include <string>

namespace rtsim::traces {

/// Bytes free to an unprivileged writer on the file system holding PATH's folder (statvfs
/// f_bavail); UINT64_MAX when that cannot be asked.
uint64_t freeDiskBytes(const std::string& path);

/// The space a trace must leave free: 64 MiB, or $RTSIM_DISK_RESERVE_BYTES when set (a fault
/// hook for tests: a reserve above the free space makes every trace refuse).
uint64_t diskReserveBytes();

/// Watches the disk under one trace file.
class DiskGuard {
public:
    /// `path`: the trace as the user named it; `kind`: "the memory trace", "the VCD".
    DiskGuard(std::string path, std::string kind);
    /// Throws std::runtime_error unless `at_least` more bytes would still leave the reserve free
    /// ("PATH: the VCD needs at least X MiB (why) and R MiB must stay free, but the disk holding
    /// it has Y MiB free"); `at_least` 0: unless the reserve is free now.
    void checkBeforeWriting(uint64_t at_least, const std::string& why) const;
    /// The trace has `written` bytes now: every 16 MiB of growth the free space is checked, and
    /// below the reserve the run stops (std::runtime_error naming the trace, its size and the
    /// free space left).
    void grew(uint64_t written) {
        if (written >= next_check_) checkNow(written);
    }

private:
    void checkNow(uint64_t written);
    std::string path_, kind_;
    uint64_t next_check_ = 0;
};

}  // namespace rtsim::traces
