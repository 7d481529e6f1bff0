// The stored phase one of a calibrated sampled run (contract in phase_one.h).
#include "sim/run/phase_one.h"

#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "sim/util/child_process.h"
#include "sim/util/output_files.h"
#include "traces/ray_trace.h"

namespace rtsim {

namespace {

constexpr const char* kFormat = "rtsim-phase-one";
constexpr int kVersion = 2;  // 2: the tiles' shares (the sample design's auxiliary)

/// The executable's size and modification time: a build of rtsim (its model) by its file.
std::string buildIdentity() {
    struct stat st {};
    if (::stat(selfExecutable().c_str(), &st) != 0) return "unknown";
    return std::to_string(st.st_size) + ":" + std::to_string(st.st_mtim.tv_sec) + "." +
           std::to_string(st.st_mtim.tv_nsec);
}

nlohmann::json snapshotJson(const traces::SeriesSnapshot& s) {
    return {{"cycle", s.cycle},
            {"unit_busy", s.unit_busy},
            {"cache_reads", s.cache_reads},
            {"cache_hits", s.cache_hits},
            {"dram_bytes_read", s.dram_bytes_read},
            {"dram_bytes_written", s.dram_bytes_written},
            {"rays_issued", s.rays_issued},
            {"packets_issued", s.packets_issued},
            {"packets_finished", s.packets_finished},
            {"pixels", s.pixels}};
}

traces::SeriesSnapshot snapshotFrom(const nlohmann::json& j) {
    traces::SeriesSnapshot s;
    s.cycle = j.at("cycle").get<uint64_t>();
    s.unit_busy = j.at("unit_busy").get<std::vector<uint64_t>>();
    s.cache_reads = j.at("cache_reads").get<std::vector<uint64_t>>();
    s.cache_hits = j.at("cache_hits").get<std::vector<uint64_t>>();
    s.dram_bytes_read = j.at("dram_bytes_read").get<uint64_t>();
    s.dram_bytes_written = j.at("dram_bytes_written").get<uint64_t>();
    s.rays_issued = j.at("rays_issued").get<uint64_t>();
    s.packets_issued = j.at("packets_issued").get<uint64_t>();
    s.packets_finished = j.at("packets_finished").get<uint64_t>();
    s.pixels = j.at("pixels").get<uint64_t>();
    if (s.cache_hits.size() != s.cache_reads.size())
        throw std::invalid_argument("cache_hits and cache_reads differ in length");
    return s;
}

}  // namespace

std::string phaseOneKey(const nlohmann::json& header, const MemoryImage& image) {
    nlohmann::json id = nlohmann::json::object();
    for (const char* k : {"config", "camera", "effects", "formats", "memory_image"})
        if (header.contains(k)) id[k] = header[k];
    if (header.contains("kdtree")) {
        nlohmann::json kd = header["kdtree"];
        kd.erase("build_seconds");  // how the tree was obtained, not which tree
        kd.erase("cache");
        id["kdtree"] = kd;
    }
    id["build"] = buildIdentity();
    const std::string text = id.dump();
    std::vector<traces::HashedSection> parts;
    parts.push_back({0, reinterpret_cast<const uint8_t*>(text.data()), text.size()});
    for (const MemorySection& s : image.sections)
        if (s.name != "framebuffer")
            parts.push_back({s.base, image.bytes.data() + s.base, s.size});
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx",
                  static_cast<unsigned long long>(traces::traversalImageHash(parts)));
    return hex;
}

std::string storedPhaseOne(const std::string& run_dir) {
    const std::string path = run_dir + "/" + kPhaseOneFile;
    return std::filesystem::exists(path) ? path : "";
}

void writePhaseOne(const std::string& path, const PhaseOne& p) {
    const nlohmann::json j = {{"format", kFormat}, {"version", kVersion},
                              {"key", p.key},      {"model", p.model},
                              {"seconds", p.seconds}, {"totals", snapshotJson(p.totals)},
                              {"tile_cycles", p.tile_cycles}};
    writeFileAtomic(path, j.dump(2) + "\n");
}

PhaseOne readPhaseOne(const std::string& path, const std::string& key) {
    const std::string where = "--sample-phase-one " + path + ": ";
    std::ifstream in(path);
    if (!in) throw std::invalid_argument(where + "cannot be read");
    nlohmann::json j;
    try {
        in >> j;
    } catch (const nlohmann::json::exception& e) {
        throw std::invalid_argument(where + "not JSON (" + e.what() + ")");
    }
    if (!j.is_object() || j.value("format", "") != kFormat)
        throw std::invalid_argument(where + "not a phase one (expected \"format\": \"" +
                                    std::string(kFormat) + "\")");
    if (j.value("version", 0) != kVersion)
        throw std::invalid_argument(where + "version " + j.value("version", nlohmann::json()).dump() +
                                    ", expected " + std::to_string(kVersion));
    PhaseOne p;
    try {
        p.key = j.at("key").get<std::string>();
        p.model = j.at("model").get<std::string>();
        p.seconds = j.at("seconds").get<double>();
        p.totals = snapshotFrom(j.at("totals"));
        p.tile_cycles = j.at("tile_cycles").get<std::vector<double>>();
    } catch (const std::exception& e) {
        throw std::invalid_argument(where + "bad field (" + e.what() + ")");
    }
    if (p.key != key)
        throw std::invalid_argument(where + "the phase one of another frame, configuration or "
                                    "build of rtsim (key " + p.key + ", this frame's " + key + ")");
    if (p.tile_cycles.empty())
        throw std::invalid_argument(where + "no tile_cycles (the tiles' shares of the frame)");
    if (p.model != "tlm")
        throw std::invalid_argument(where + "model '" + p.model + "', expected tlm");
    return p;
}

}  // namespace rtsim
