#pragma once
// `demmat run` and `demmat check`: load a scenario (with --set overrides), validate it, derive
// the time step, and either report what it would do (check) or run it with outputs and
// progress (run).
#include <string>
#include <vector>

namespace demmat::app {

struct RunOptions {
    std::string scenario;
    std::string output_dir;          // default: out/<scenario name>
    std::vector<std::string> overrides;
    int threads = 0;                 // 0: one thread
    bool force = false;              // run even with an unresolved time step
    bool quiet = false;
};

int run_scenario(const RunOptions& options);
int check_scenario(const RunOptions& options);

}  // namespace demmat::app
