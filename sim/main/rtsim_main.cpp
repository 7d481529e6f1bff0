// The rtsim program: parses the command line and dispatches to the commands in sim/.
#include "sim/commands.h"

int main(int argc, char** argv) { return rtsim::runCommandLine(argc, argv); }
