// Child `rtsim run` processes (contract in child_run.h).
#include "sim/study/child_run.h"

#include "sim/util/child_process.h"

namespace rtsim {

pid_t launchRunChild(const std::string& exe, const std::vector<std::string>& run_args,
                     const std::string& dir, const std::string& who) {
    std::vector<std::string> args = {exe, "run"};
    args.insert(args.end(), run_args.begin(), run_args.end());
    args.insert(args.end(), {"--out", dir, "--golden-threads", "1", "--model-threads", "1"});
    ChildOptions o;
    o.log = dir + "/log.txt";
    o.own_process_group = true;
    o.default_signals = true;
    o.env = {{"SYSTEMC_DISABLE_COPYRIGHT_MESSAGE", "1"}};
    o.who = who;
    return spawnChild(args, o);
}

int runChildAndWait(const std::string& exe, const std::vector<std::string>& run_args,
                    const std::string& dir, const std::string& who) {
    return waitChild(launchRunChild(exe, run_args, dir, who));
}

}  // namespace rtsim
