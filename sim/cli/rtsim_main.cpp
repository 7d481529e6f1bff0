// The rtsim program: parses the command line and dispatches to the commands in sim/.
#include <cstdlib>

#include "sim/cli/commands.h"

int main(int argc, char** argv) {
    // SystemC prints its banner when the first simulation context is made; rtsim's output is
    // its results.
    setenv("SYSTEMC_DISABLE_COPYRIGHT_MESSAGE", "1", 0);
    return rtsim::runCommandLine(argc, argv);
}

// libsystemc's own main() (unused: the one above takes its place) refers to sc_main.
extern "C" int sc_main(int argc, char** argv) { return rtsim::runCommandLine(argc, argv); }
