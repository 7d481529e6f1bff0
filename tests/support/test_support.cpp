#include "support/test_support.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include <sys/wait.h>

namespace fs = std::filesystem;

namespace rtsim::test {

std::string sharedScene(const std::string& relative) {
    return (fs::path(RTSIM_SHARED_SCENES) / relative).string();
}

std::vector<std::string> allSharedScenes() {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(RTSIM_SHARED_SCENES)) {
        std::string ext = e.path().extension().string();
        if (ext == ".nff" || ext == ".obj" || ext == ".gltf" || ext == ".glb")
            out.push_back(e.path().string());
    }
    std::sort(out.begin(), out.end());
    return out;
}

std::string makeTempDir(const std::string& tag) {
    std::random_device rd;
    fs::path p = fs::temp_directory_path() / ("rtsim_test_" + tag + "_" + std::to_string(rd()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p.string();
}

std::string rtsimBinary() { return RTSIM_BINARY; }

RunResult runRtsim(const std::string& args) { return runShell(rtsimBinary() + " " + args); }

RunResult runShell(const std::string& command) {
    const std::string cmd = command + " 2>&1";
    RunResult r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
    int st = pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

std::string readText(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string Csv::at(size_t r, const std::string& column) const {
    for (size_t c = 0; c < header.size(); ++c)
        if (header[c] == column) return c < rows[r].size() ? rows[r][c] : "";
    return "";
}

bool Csv::has(const std::string& column) const {
    return std::find(header.begin(), header.end(), column) != header.end();
}

namespace {
std::vector<std::string> splitCommas(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) out.push_back(cell);
    if (!line.empty() && line.back() == ',') out.push_back("");
    return out;
}
}  // namespace

Csv readCsv(const std::string& path) {
    Csv csv;
    std::ifstream in(path);
    std::string line;
    if (std::getline(in, line)) csv.header = splitCommas(line);
    while (std::getline(in, line)) csv.rows.push_back(splitCommas(line));
    return csv;
}

nlohmann::json readJsonFile(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read " + path);
    return nlohmann::json::parse(in);
}

std::vector<std::string> scenesAnd(const std::vector<std::string>& builtins) {
    std::vector<std::string> s = allSharedScenes();
    s.insert(s.end(), builtins.begin(), builtins.end());
    return s;
}

std::string sceneParamName(const std::string& param, size_t index) {
    std::string n = std::to_string(index) + "_";
    for (char c : param.substr(param.find_last_of('/') + 1))
        n += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    return n;
}

}  // namespace rtsim::test
