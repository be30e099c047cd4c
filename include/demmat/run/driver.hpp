#pragma once
// `demmat run` and `demmat check`: load a scenario (with --set overrides), validate it, derive
// the time step, and either report what it would do (check) or run it with outputs and
// progress (run).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace demmat::run {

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
    bool scalar_kernel = false;           // the scalar pair loop, not the vectorised kernel (same bits)
    // Where the run's words go, each a whole message ending in '\n'; unset: stderr (warnings,
    // errors) and stdout (notes, the check report, the summary). Python collects them. Only the
    // root rank speaks. The progress line goes to stderr unless quiet.
    std::function<void(const std::string&)> print_err, print_out;
    // Where the progress lines go (one every 2 s), if set; else to stderr
    // (a bar redrawn in place on a terminal). Python sends them to sys.stderr.
    std::function<void(const std::string&)> print_progress;
    // Called after each step of `run` and `resume` with the world's step count, once that step's
    // outputs are written and before its checkpoint, if one is due; on every rank. Unset: nothing.
    std::function<void(std::uint64_t step)> after_step;
};

// Each returns the exit status of the command line: 0 done, 2 bad input or a refused start
// (nothing written), 3 unstable (stopped with a diagnostic), 1 another failure, 128 + N stopped
// by signal N (SIGINT, SIGTERM) with a checkpoint to resume from. A run in the process's main
// thread takes SIGINT and SIGTERM while it lasts and gives the previous actions back, flags and
// all, when it ends; a run in another thread takes no signal (its caller's handlers stay).

int run_scenario(const RunOptions& options);
// Continues the run in OUTDIR from its checkpoint (OUTDIR/resume.toml names the scenario and
// the overrides it was started with).
int resume_run(const std::string& output_dir, RunOptions options);
int check_scenario(const RunOptions& options);

}  // namespace demmat::run
