#include "sim/run/memory_budget.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <unistd.h>

#include "scene/kdtree.h"

namespace rtsim {

namespace {

constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;

/// Per triangle in the memory image: a 48-byte intersection record, a 64-byte shading record.
constexpr double kImageBytesPerTriangle = 48 + 64;
/// Per pixel: the image's framebuffer (RGBA32F).
constexpr double kFramebufferBytesPerPixel = 16;
/// Per pixel on the host: golden and chip RGB (12 each) and the files' encoding buffers; a
/// golden render alone: its RGB and 4 bytes of encoding.
constexpr double kHostBytesPerPixel = 12 + 12 + 16;
constexpr double kGoldenHostBytesPerPixel = 12 + 4;
/// Before the build: the tree per triangle (nodes, references).
constexpr double kNodesPerTriangle = 3.0, kReferencesPerTriangle = 1.5;

std::string gib(double bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", bytes / kGiB);
    return buf;
}

/// The frame phase; `tree_held`: the tree is built (and part of the resident set).
MemoryEstimate framePhase(uint64_t triangles, uint64_t pixels, double nodes, double references,
                          bool tree_held, FrameUse use) {
    const bool chip = use == FrameUse::Chip;
    MemoryEstimate e;
    e.resident = double(residentBytes());
    const double tree = 8 * nodes + 4 * references;
    e.kd_tree = tree_held ? 0 : tree;
    // The image holds its own copy of the nodes and lists.
    e.memory_image = kImageBytesPerTriangle * double(triangles) + tree +
                     (chip ? kFramebufferBytesPerPixel * double(pixels) : 0.0);
    e.host_images = (chip ? kHostBytesPerPixel : kGoldenHostBytesPerPixel) * double(pixels);
    return e;
}

}  // namespace

double MemoryEstimate::total() const {
    return resident + std::max(kd_build, kd_tree + memory_image + host_images);
}

std::string MemoryEstimate::describe() const {
    return "about " + gib(total()) + " GiB (held " + gib(resident) + ", kd-tree build " +
           gib(kd_build) + ", tree " + gib(kd_tree) + ", memory image " + gib(memory_image) +
           ", images " + gib(host_images) + ")";
}

MemoryEstimate estimateBeforeBuild(uint64_t triangles, uint64_t pixels, unsigned threads,
                                  FrameUse use) {
    MemoryEstimate e = framePhase(triangles, pixels, kNodesPerTriangle * double(triangles),
                                  kReferencesPerTriangle * double(triangles), false, use);
    e.kd_build = (kdBuildBytesPerTriangle() +
                  kdBuildScratchBytesPerTriangle() * std::max(1u, threads)) *
                 double(triangles);
    return e;
}

MemoryEstimate estimateAfterBuild(uint64_t triangles, uint64_t pixels, uint64_t nodes,
                                  uint64_t references, FrameUse use) {
    return framePhase(triangles, pixels, double(nodes), double(references), true, use);
}

uint64_t availableMemoryBytes() {
    std::ifstream in("/proc/meminfo");
    std::string key;
    uint64_t value = 0;
    std::string unit;
    while (in >> key >> value >> unit)
        if (key == "MemAvailable:") return value * 1024;
    return 0;
}

uint64_t residentBytes() {
    std::ifstream in("/proc/self/statm");
    uint64_t size = 0, resident = 0;
    if (!(in >> size >> resident)) return 0;
    return resident * uint64_t(sysconf(_SC_PAGESIZE));
}

uint64_t parseByteSize(const std::string& text, const std::string& option) {
    const std::string expected = option + ": expected a size such as 512M, 8G or 1.5GiB, got '" + text + "'";
    size_t used = 0;
    double v = 0;
    try {
        v = std::stod(text, &used);
    } catch (const std::exception&) {
        throw std::runtime_error(expected);
    }
    std::string unit = text.substr(used);
    for (char& c : unit) c = char(std::toupper(static_cast<unsigned char>(c)));
    double scale = 1;
    if (!unit.empty() && std::string("KMGT").find(unit[0]) != std::string::npos) {
        scale = std::pow(1024.0, double(std::string("KMGT").find(unit[0]) + 1));
        unit = unit.substr(1);
        if (unit == "IB") unit = "B";
    }
    if (!(unit.empty() || unit == "B") || !(v > 0) || !std::isfinite(v * scale) || v * scale > 1.8e19)
        throw std::runtime_error(expected);
    return uint64_t(v * scale);
}

void checkMemoryBudget(const MemoryEstimate& e, uint64_t limit, const std::string& stage) {
    const bool given = limit != 0;
    // Without --max-memory the process may grow by what the machine has available: what it
    // holds already is in use, not in MemAvailable.
    if (!given) {
        const uint64_t available = availableMemoryBytes();
        if (available == 0) return;
        limit = available + uint64_t(e.resident);
    }
    if (e.total() <= double(limit)) return;
    throw std::runtime_error("memory: this run needs " + e.describe() + " before " + stage +
                             ", but " + (given ? "--max-memory is " : "the machine has ") +
                             gib(double(limit)) + " GiB" + (given ? "" : " (available and held)") +
                             "; lower the resolution or the scene's size, or raise --max-memory");
}

}  // namespace rtsim
