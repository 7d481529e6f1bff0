// The little-endian binary files of traces/ (memory-access and ray traces): field encoders
// and decoders, and a writer that streams into FILE.tmp and renames it to FILE only when the
// file is complete, so that a failed run never leaves a trace that looks whole.
#pragma once

#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

#include "traces/disk_space.h"

namespace rtsim::traces {

/// Append the low `bytes` bytes of v, little-endian.
inline void putLe(std::string& b, uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) b.push_back(char(uint8_t(v >> (8 * i))));
}
/// Store the low `bytes` bytes of v at p, little-endian.
inline void storeLe(char* p, uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) p[i] = char(uint8_t(v >> (8 * i)));
}
/// Append the bits of d (binary64), little-endian.
inline void putF64(std::string& b, double d) {
    uint64_t v;
    std::memcpy(&v, &d, sizeof v);
    putLe(b, v, 8);
}
/// Append the bits of f (binary32), little-endian.
inline void putF32(std::string& b, float f) {
    uint32_t v;
    std::memcpy(&v, &f, sizeof v);
    putLe(b, v, 4);
}
/// Append s NUL-padded to `width` bytes; throws std::invalid_argument naming `what` (in
/// `file_kind`) if s does not fit with its terminating NUL.
inline void putName(std::string& b, const std::string& s, size_t width, const char* file_kind,
                    const char* what) {
    if (s.size() >= width)
        throw std::invalid_argument(std::string(file_kind) + ": " + what + " '" + s +
                                    "' is longer than " + std::to_string(width - 1) +
                                    " characters");
    b += s;
    b.append(width - s.size(), '\0');
}

/// The little-endian unsigned integer of `bytes` bytes at p.
inline uint64_t getLe(const uint8_t* p, int bytes) {
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= uint64_t(p[i]) << (8 * i);
    return v;
}
/// The binary64 at p.
inline double getF64(const uint8_t* p) {
    const uint64_t v = getLe(p, 8);
    double d;
    std::memcpy(&d, &v, sizeof d);
    return d;
}
/// The binary32 at p.
inline float getF32(const uint8_t* p) {
    const uint32_t v = uint32_t(getLe(p, 4));
    float f;
    std::memcpy(&f, &v, sizeof f);
    return f;
}
/// The NUL-padded string of at most `width` bytes at p.
inline std::string getName(const uint8_t* p, size_t width) {
    size_t n = 0;
    while (n < width && p[n]) ++n;
    return std::string(reinterpret_cast<const char*>(p), n);
}

/// The whole file at PATH; throws std::runtime_error naming PATH and `file_kind` if it
/// cannot be read.
std::string readWholeFile(const std::string& path, const std::string& file_kind);

/// Streams bytes into PATH.tmp; commit() renames it to PATH. Destroyed uncommitted, it removes
/// PATH.tmp. A write that fails (disk full) throws at once, and the disk's free space is
/// watched as the file grows (DiskGuard): a trace never fills the disk.
class AtomicBinaryFile {
public:
    /// Opens PATH.tmp; throws std::runtime_error naming PATH and `file_kind` ("the memory
    /// trace") if it cannot be written or its disk is already below the reserve.
    AtomicBinaryFile(const std::string& path, const std::string& file_kind);
    ~AtomicBinaryFile();
    AtomicBinaryFile(const AtomicBinaryFile&) = delete;
    AtomicBinaryFile& operator=(const AtomicBinaryFile&) = delete;

    void write(const char* data, size_t n) {
        out_.write(data, std::streamsize(n));
        written_ += n;
        if (!out_) failed();
        guard_.grew(written_);
    }
    void write(const std::string& s) { write(s.data(), s.size()); }
    /// Flush, close and rename PATH.tmp to PATH (throws std::runtime_error on failure).
    /// Further calls do nothing.
    void commit();
    const std::string& path() const { return path_; }

private:
    [[noreturn]] void failed();
    std::string path_, tmp_, kind_;
    std::ofstream out_;
    bool closed_ = false;
    uint64_t written_ = 0;
    DiskGuard guard_;
};

}  // namespace rtsim::traces
