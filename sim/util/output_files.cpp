#include "sim/util/output_files.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <unistd.h>

namespace fs = std::filesystem;

namespace rtsim {

void ensureDirectory(const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
        throw std::runtime_error(dir + ": cannot create output directory: " + ec.message());
}

void produceFileAtomic(const std::string& path,
                       const std::function<void(const std::string&)>& write) {
    fs::path p(path);
    fs::path tmp = p.parent_path() /
                   (".tmp-" + std::to_string(getpid()) + "-" + p.stem().string() + p.extension().string());
    try {
        write(tmp.string());
        std::error_code ec;
        fs::rename(tmp, p, ec);
        if (ec) throw std::runtime_error(path + ": cannot rename into place: " + ec.message());
    } catch (...) {
        std::error_code ignored;
        fs::remove(tmp, ignored);
        throw;
    }
}

void writeFileAtomic(const std::string& path, const std::string& contents) {
    produceFileAtomic(path, [&](const std::string& tmp) {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
        out.write(contents.data(), std::streamsize(contents.size()));
        out.close();
        if (!out) throw std::runtime_error(path + ": write failed: " + std::strerror(errno));
    });
}

}  // namespace rtsim
