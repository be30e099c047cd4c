#pragma once
// `demmat run` and `demmat check`: load a scenario (with --set overrides), validate it, derive
// the time step, and either report what it would do (check) or run it with outputs and
// progress (run).
#include <cstdint>
#include <string>
#include <vector>

namespace demmat::app {

struct RunOptions {
    std::string scenario;
    std::string output_dir;          // default: out/<scenario name>
    std::vector<std::string> overrides;
    int threads = 0;                 // 0: one thread
    bool force = false;              // run even with an unresolved time step
    bool overwrite = false;          // replace an unfinished run in the output directory
    bool quiet = false;
    std::string restart;             // checkpoint to continue from
    std::uint64_t checkpoint_every = 0;   // steps; 0: by wall time only
    double checkpoint_minutes = 10.0;     // wall-time interval; 0: off
    std::uint64_t kill_at_step = 0;       // testing: exit at once at this step, as if killed
};

int run_scenario(const RunOptions& options);
// Continues the run in OUTDIR from its checkpoint (OUTDIR/resume.toml names the scenario and
// the overrides it was started with).
int resume_run(const std::string& output_dir, RunOptions options);
int check_scenario(const RunOptions& options);

}  // namespace demmat::app
