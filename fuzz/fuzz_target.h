// A fuzz target: one function that feeds arbitrary bytes to one of the formats rtsim reads,
// through the real parser (fuzz/targets/<name>.cpp, one file per target). The libFuzzer
// program (fuzz/libfuzzer_main.cpp, preset `fuzz`) runs a target under coverage guidance with
// ASan and UBSan; the replay program (fuzz/replay_main.cpp, every build) feeds it saved
// inputs, so that each reproducer found stays a regression test without clang.
//
// The contract every target checks: an input is either accepted or refused with the error the
// parser documents (std::runtime_error or a subclass, with a message). Anything else is a
// finding: a crash, a hang, a sanitizer report, a std::logic_error (out_of_range,
// invalid_argument, length_error: a check the parser forgot), bad_alloc (a count it trusted),
// or a refusal with an empty message.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace rtsim::fuzz {

/// One target: its name (as scripts/fuzz.sh --list prints it), what it reads and its entry.
struct Target {
    const char* name;
    const char* reads;
    int (*fuzzOne)(const uint8_t* data, size_t size);
};

/// Every target, in the order scripts/fuzz.sh --list prints them.
const std::vector<Target>& targets();
/// The target of that name, or nullptr.
const Target* findTarget(const std::string& name);

}  // namespace rtsim::fuzz
