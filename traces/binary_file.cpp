#include "traces/binary_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iterator>

namespace rtsim::traces {

std::string readWholeFile(const std::string& path, const std::string& file_kind) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open " + file_kind);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw std::runtime_error(path + ": cannot read " + file_kind);
    return bytes;
}

AtomicBinaryFile::AtomicBinaryFile(const std::string& path, const std::string& file_kind)
    : path_(path), tmp_(path + ".tmp"), kind_(file_kind), guard_(path, file_kind) {
    guard_.checkBeforeWriting(0, "");
    out_.open(tmp_, std::ios::binary | std::ios::trunc);
    if (!out_)
        throw std::runtime_error(path_ + ": cannot write " + kind_ + " (" + std::strerror(errno) +
                                 ")");
}

void AtomicBinaryFile::failed() {
    const std::string why = std::strerror(errno);
    closed_ = true;
    out_.close();
    std::remove(tmp_.c_str());
    throw std::runtime_error(path_ + ": writing " + kind_ + " failed after " + std::to_string(written_) +
                             " bytes (" + why + ")");
}

AtomicBinaryFile::~AtomicBinaryFile() {
    if (closed_) return;
    out_.close();
    std::remove(tmp_.c_str());
}

void AtomicBinaryFile::commit() {
    if (closed_) return;
    closed_ = true;
    out_.flush();
    const bool ok = bool(out_);
    out_.close();
    if (!ok || out_.fail()) {
        std::remove(tmp_.c_str());
        throw std::runtime_error(path_ + ": writing " + kind_ + " failed");
    }
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        std::remove(tmp_.c_str());
        throw std::runtime_error(path_ + ": cannot rename " + tmp_ + " (" + why + ")");
    }
}

}  // namespace rtsim::traces
