#include "traces/disk_space.h"

#include <sys/statvfs.h>

#include <cstdlib>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace rtsim::traces {

namespace {

constexpr uint64_t kCheckEvery = 16ull << 20;
constexpr uint64_t kDefaultReserve = 64ull << 20;

std::string mib(uint64_t bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f MiB", double(bytes) / double(1 << 20));
    return buf;
}

std::string folderOf(const std::string& path) {
    const size_t slash = path.rfind('/');
    if (slash == std::string::npos) return ".";
    return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

uint64_t freeDiskBytes(const std::string& path) {
    struct statvfs s {};
    if (statvfs(folderOf(path).c_str(), &s) != 0) return std::numeric_limits<uint64_t>::max();
    return uint64_t(s.f_bavail) * uint64_t(s.f_frsize);
}

uint64_t diskReserveBytes() {
    if (const char* e = std::getenv("RTSIM_DISK_RESERVE_BYTES")) {
        char* end = nullptr;
        const unsigned long long v = std::strtoull(e, &end, 10);
        if (end != e && *end == '\0') return v;
    }
    return kDefaultReserve;
}

DiskGuard::DiskGuard(std::string path, std::string kind) : path_(std::move(path)), kind_(std::move(kind)) {}

void DiskGuard::checkBeforeWriting(uint64_t at_least, const std::string& why) const {
    const uint64_t free = freeDiskBytes(path_), reserve = diskReserveBytes();
    if (free == std::numeric_limits<uint64_t>::max() || (free >= reserve && free - reserve >= at_least)) return;
    const std::string advice = "; free space or trace less (a narrower window, fewer units)";
    if (at_least == 0)
        throw std::runtime_error(path_ + ": " + kind_ + " not started: the disk holding it has " + mib(free) +
                                 " free, less than the " + mib(reserve) + " kept free" + advice);
    throw std::runtime_error(path_ + ": " + kind_ + " needs at least " + mib(at_least) +
                             (why.empty() ? "" : " (" + why + ")") + " and " + mib(reserve) +
                             " must stay free, but the disk holding it has " + mib(free) + " free" + advice);
}

void DiskGuard::checkNow(uint64_t written) {
    next_check_ = written + kCheckEvery;
    const uint64_t free = freeDiskBytes(path_), reserve = diskReserveBytes();
    if (free == std::numeric_limits<uint64_t>::max() || free >= reserve) return;
    throw std::runtime_error(path_ + ": stopped: " + kind_ + " has grown to " + mib(written) +
                             " and the disk holding it has " + mib(free) + " free (below the " +
                             mib(reserve) + " kept free); free space or trace less (a narrower "
                             "window, fewer units)");
}

}  // namespace rtsim::traces
