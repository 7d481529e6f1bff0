// rtsim_fuzz_replay TARGET PATH...: feed saved inputs (files, or every file of a folder, in
// name order) to a fuzz target without libFuzzer, as the default test tier does with the
// reproducers under tests/data/fuzz/TARGET/. Exit 0 when every input was accepted or refused
// as documented; a finding aborts (or is a sanitizer report in the asan build).
// rtsim_fuzz_replay --list prints the targets.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/fuzz_support.h"
#include "fuzz/fuzz_target.h"

namespace fs = std::filesystem;

namespace {

int replayMain(int argc, char** argv) {
    if (argc == 2 && std::string(argv[1]) == "--list") {
        for (const auto& t : rtsim::fuzz::targets()) std::printf("%s\t%s\n", t.name, t.reads);
        return 0;
    }
    if (argc < 3) {
        std::fprintf(stderr, "usage: rtsim_fuzz_replay TARGET PATH... | --list\n");
        return 2;
    }
    const rtsim::fuzz::Target* target = rtsim::fuzz::findTarget(argv[1]);
    if (!target) {
        std::fprintf(stderr, "rtsim_fuzz_replay: no target '%s' (--list names them)\n", argv[1]);
        return 2;
    }
    std::vector<std::string> inputs;
    for (int i = 2; i < argc; ++i) {
        std::error_code ec;
        if (fs::is_directory(argv[i], ec)) {
            std::vector<std::string> in_dir;
            for (const auto& e : fs::directory_iterator(argv[i]))
                if (e.is_regular_file()) in_dir.push_back(e.path().string());
            std::sort(in_dir.begin(), in_dir.end());
            inputs.insert(inputs.end(), in_dir.begin(), in_dir.end());
        } else if (fs::is_regular_file(argv[i], ec)) {
            inputs.push_back(argv[i]);
        } else {
            std::fprintf(stderr, "rtsim_fuzz_replay: %s: no such file or folder\n", argv[i]);
            return 2;
        }
    }
    rtsim::fuzz::setReportOutcomes(true);
    for (const auto& path : inputs) {
        std::ifstream in(path, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), {});
        std::fprintf(stderr, "%s: %s (%zu bytes)\n", target->name, path.c_str(), bytes.size());
        target->fuzzOne(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    }
    std::printf("%s: %zu inputs, every one accepted or refused as documented\n", target->name, inputs.size());
    return 0;
}

}  // namespace

int main(int argc, char** argv) { return replayMain(argc, argv); }

// libsystemc's own main() (unused: the one above takes its place) refers to sc_main.
extern "C" int sc_main(int argc, char** argv) { return replayMain(argc, argv); }
