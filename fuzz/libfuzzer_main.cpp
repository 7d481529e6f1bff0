// libFuzzer's entry for every target (preset `fuzz`, scripts/fuzz.sh): the target is named by
// $RTSIM_FUZZ_TARGET, read once before the first input.
#include <cstdio>
#include <cstdlib>

#include "fuzz/fuzz_target.h"

namespace {
const rtsim::fuzz::Target* chosen = nullptr;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    const char* name = std::getenv("RTSIM_FUZZ_TARGET");
    chosen = name ? rtsim::fuzz::findTarget(name) : nullptr;
    if (!chosen) {
        std::fprintf(stderr, "rtsim_fuzz: set RTSIM_FUZZ_TARGET to one of:");
        for (const auto& t : rtsim::fuzz::targets()) std::fprintf(stderr, " %s", t.name);
        std::fprintf(stderr, "\n");
        std::exit(2);
    }
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    return chosen->fuzzOne(data, size);
}

// libsystemc's main() refers to sc_main; should the linker pick that main over libFuzzer's, it
// comes here and runs libFuzzer's driver all the same.
extern "C" int LLVMFuzzerRunDriver(int* argc, char*** argv, int (*callback)(const uint8_t*, size_t));
extern "C" int sc_main(int argc, char** argv) {
    return LLVMFuzzerRunDriver(&argc, &argv, &LLVMFuzzerTestOneInput);
}
