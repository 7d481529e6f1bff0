// The entry of a benchmark program: run it, and turn an exception into a message naming the
// program and exit status 1 (bad input gets a clear error, never a crash).
#pragma once

#include <cstdio>
#include <exception>

namespace rtsim {

/// `run(argc, argv)`'s exit status, or 1 after printing "NAME: what" to stderr when it throws.
template <typename Run>
int benchMain(const char* name, Run run, int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", name, e.what());
        return 1;
    }
}

}  // namespace rtsim
