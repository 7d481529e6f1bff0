#include "sim/report/python_script.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "sim/util/child_process.h"

#ifndef RTSIM_CONFIG_DIR
#define RTSIM_CONFIG_DIR "configs"
#endif

namespace rtsim {

std::string pythonPath() {
    if (const char* env = std::getenv("RTSIM_PYTHON")) return env;
    if (access("/usr/bin/python3", X_OK) == 0) return "/usr/bin/python3";
    return findInPath("python3");
}

std::string scriptPath(const std::string& name, const char* env_override) {
    if (const char* env = std::getenv(env_override)) return env;
    return (std::filesystem::path(RTSIM_CONFIG_DIR) / ".." / "scripts" / name)
        .lexically_normal()
        .string();
}

int runPythonScript(const std::string& who, const std::string& script,
                    const std::vector<std::string>& script_args) {
    if (!std::filesystem::exists(script)) {
        std::fprintf(stderr, "%s: error: %s: the script is missing\n", who.c_str(),
                     script.c_str());
        return 3;
    }
    const std::string python = pythonPath();
    if (python.empty()) {
        std::fprintf(stderr, "%s: error: python3: not found in PATH (install python3 and "
                             "python3-matplotlib)\n", who.c_str());
        return 3;
    }
    std::vector<std::string> args = {python, script};
    args.insert(args.end(), script_args.begin(), script_args.end());
    try {
        const int status = runChild(args);
        return status > 127 ? 3 : status;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", who.c_str(), e.what());
        return 3;
    }
}

}  // namespace rtsim
