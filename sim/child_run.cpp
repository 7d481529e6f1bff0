#include "sim/child_run.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace rtsim {

pid_t launchRunChild(const std::string& exe, const std::vector<std::string>& run_args,
                     const std::string& dir, const std::string& who) {
    std::vector<std::string> args = {exe, "run"};
    args.insert(args.end(), run_args.begin(), run_args.end());
    args.insert(args.end(), {"--out", dir, "--golden-threads", "1"});
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string log = dir + "/log.txt";
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) {
        setpgid(0, 0);
        signal(SIGINT, SIG_DFL);
        signal(SIGTERM, SIG_DFL);
        const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
            close(fd);
        }
        setenv("SYSTEMC_DISABLE_COPYRIGHT_MESSAGE", "1", 1);
        execv(exe.c_str(), argv.data());
        std::fprintf(stderr, "%s: cannot execute %s: %s\n", who.c_str(), exe.c_str(),
                     std::strerror(errno));
        _exit(127);
    }
    setpgid(pid, pid);
    return pid;
}

int runChildAndWait(const std::string& exe, const std::vector<std::string>& run_args,
                    const std::string& dir, const std::string& who) {
    const pid_t pid = launchRunChild(exe, run_args, dir, who);
    int wstatus = 0;
    while (waitpid(pid, &wstatus, 0) < 0)
        if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    if (WIFEXITED(wstatus)) return WEXITSTATUS(wstatus);
    return 128 + (WIFSIGNALED(wstatus) ? WTERMSIG(wstatus) : 0);
}

}  // namespace rtsim
