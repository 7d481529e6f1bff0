// Child processes (contract in child_process.h).
#include "sim/util/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace rtsim {

pid_t spawnChild(const std::vector<std::string>& argv_in, const ChildOptions& o) {
    std::vector<std::string> args = argv_in;
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::fflush(stdout);
    std::fflush(stderr);
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) {
        if (o.own_process_group) setpgid(0, 0);
        if (o.default_signals) {
            signal(SIGINT, SIG_DFL);
            signal(SIGTERM, SIG_DFL);
        }
        if (!o.log.empty()) {
            const int fd = open(o.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            if (fd >= 0) {
                dup2(fd, 1);
                dup2(fd, 2);
                close(fd);
            }
        }
        for (const auto& [k, v] : o.env) setenv(k.c_str(), v.c_str(), 1);
        execv(args[0].c_str(), argv.data());
        if (!o.who.empty())
            std::fprintf(stderr, "%s: cannot execute %s: %s\n", o.who.c_str(), args[0].c_str(),
                         std::strerror(errno));
        _exit(127);
    }
    // Both sides set the group, so that it exists whichever runs first.
    if (o.own_process_group) setpgid(pid, pid);
    return pid;
}

int childExitStatus(int wstatus) {
    if (WIFEXITED(wstatus)) return WEXITSTATUS(wstatus);
    return 128 + (WIFSIGNALED(wstatus) ? WTERMSIG(wstatus) : 0);
}

int waitChild(pid_t pid) {
    int wstatus = 0;
    while (waitpid(pid, &wstatus, 0) < 0)
        if (errno != EINTR)
            throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    return childExitStatus(wstatus);
}

std::optional<int> pollChild(pid_t pid) {
    int wstatus = 0;
    if (waitpid(pid, &wstatus, WNOHANG) == pid) return wstatus;
    return std::nullopt;
}

int runChild(const std::vector<std::string>& argv, const ChildOptions& options) {
    return waitChild(spawnChild(argv, options));
}

std::string findInPath(const std::string& program) {
    const char* path = std::getenv("PATH");
    if (!path) return "";
    std::stringstream ss(path);
    std::string dir;
    while (std::getline(ss, dir, ':')) {
        if (dir.empty()) dir = ".";
        const std::string candidate = dir + "/" + program;
        if (access(candidate.c_str(), X_OK) == 0) return candidate;
    }
    return "";
}

std::string selfExecutable() {
    char buf[4096];
    const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) throw std::runtime_error("cannot read /proc/self/exe");
    return std::string(buf, size_t(n));
}

}  // namespace rtsim
