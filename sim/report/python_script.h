// Running rtsim's Python helper scripts (scripts/*.py: the matplotlib plots) in a child
// process.
#pragma once

#include <string>
#include <vector>

namespace rtsim {

/// The Python that runs the scripts: $RTSIM_PYTHON, else Debian's /usr/bin/python3 (where
/// python3-matplotlib installs), else python3 from $PATH; "" if none.
std::string pythonPath();

/// The script scripts/NAME of the source tree, or the path in the environment variable
/// `env_override` if that is set.
std::string scriptPath(const std::string& name, const char* env_override);

/// Run `python SCRIPT ARGS...` and wait for it. Returns the script's exit status, or 3 (with
/// a message prefixed "WHO: error:" on stderr) if the script or python3 is missing, or the
/// child could not be started or died by a signal.
int runPythonScript(const std::string& who, const std::string& script,
                    const std::vector<std::string>& args);

}  // namespace rtsim
