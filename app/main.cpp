// demmat command line. Subcommands:
//   demmat validate [-o DIR]   runs the paper's Tests 1-3 (Table 2, Fig 5) and writes CSV files
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <thread>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "demmat/run/driver.hpp"
#include "app/validate_command.hpp"
#include "demmat/parallel/comm.hpp"

// glibc serves a large block from the heap of the thread that asks once a block of that size
// has been freed (its mmap threshold rises to the largest size freed, up to 32 MiB). The step
// frees and reallocates the big per-particle arrays only when it rebuilds or reorders them, and
// then from whichever OpenMP thread runs that part: the freed blocks stay in that thread's heap,
// where the other threads cannot reuse them. On the dense 10^5 bed the peak memory on 2 threads
// measured 880-998 B per particle against 860 on one; with a fixed threshold, which keeps every
// large array in a mapping of its own that is returned to the system when freed, 786 (1 thread)
// and 802 (2 threads). Small allocations are unchanged.
void keep_large_blocks_mapped() {
#if defined(__GLIBC__)
    mallopt(M_MMAP_THRESHOLD, 256 * 1024);
#endif
}

// --threads: more than a few per hardware thread only oversubscribes the cores, and a count
// in the thousands exhausts the OpenMP runtime (100000 crashed, 20000 hung).
CLI::Validator thread_count() {
    const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
    const long most = 4L * hardware;
    return CLI::Validator(
        [most, hardware](std::string& value) -> std::string {
            long n = 0;
            std::size_t used = 0;
            try {
                n = std::stol(value, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == 0 || used != value.size() || n < 0)
                return fmt::format("expected a thread count, a whole number from 0 to {}, got '{}'", most, value);
            if (n > most)
                return fmt::format("{} threads is more than 4 x the {} hardware threads of this machine ({} at most)",
                                   n, hardware, most);
            return {};
        },
        "THREADS");
}

// --checkpoint-every and --checkpoint-minutes: a finite number >= 0 (CLI11's NonNegativeNumber
// lets "nan" through, and its message for -1 spells out DBL_MAX in 300 digits).
CLI::Validator non_negative(const char* what, bool whole) {
    return CLI::Validator(
        [what, whole](std::string& value) -> std::string {
            double x = 0;
            std::size_t used = 0;
            try {
                x = std::stod(value, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            const bool ok = used != 0 && used == value.size() && std::isfinite(x) && x >= 0 &&
                            (!whole || (x == std::floor(x) && x < 1.8e19));
            if (!ok) return fmt::format("expected {} (a {} >= 0), got '{}'", what, whole ? "whole number" : "finite number", value);
            return {};
        },
        whole ? "STEPS" : "MINUTES");
}

int main(int argc, char** argv) {
    // under mpirun: MPI is started (and finalised on return); run plainly: nothing happens
    demmat::MpiSession mpi(argc, argv);
    // only the root rank prints to stdout (progress and errors: the run driver, demmat/run/driver.cpp)
    if (!demmat::Comm::world().is_root() && !std::freopen("/dev/null", "w", stdout)) return 1;
    keep_large_blocks_mapped();
    CLI::App app{"demmat: discrete element simulations of visco-elastic granular media"};
    app.set_version_flag("--version", std::string("demmat ") + DEMMAT_VERSION);
    app.require_subcommand(0, 1);

    demmat::app::ValidateOptions validate;
    auto* cmd_validate = app.add_subcommand("validate", "Run the paper's validation Tests 1-3 and print Table 2");
    cmd_validate->add_option("-o,--output", validate.output_dir, "Directory for table2.csv and the Fig 5 trajectories");

    demmat::run::RunOptions run;
    auto* cmd_run = app.add_subcommand("run", "Run a scenario: outputs (VTK, CSV, run.json) go to OUTDIR");
    cmd_run->add_option("scenario", run.scenario, "Scenario file (TOML)")->required()->check(CLI::ExistingFile);
    cmd_run->add_option("-o,--output", run.output_dir, "Output directory (default: out/<scenario name>)");
    cmd_run->add_option("--set", run.overrides, "Override a scenario value, KEY=VALUE (repeatable)");
    cmd_run->add_option("--threads", run.threads, "OpenMP threads (default 1; results differ in round-off between thread counts; one below 1024 particles)")->check(thread_count());
    cmd_run->add_flag("--force", run.force, "Run even when dt cannot resolve the stiffest collision");
    cmd_run->add_flag("--overwrite", run.overwrite,
                      "Replace an unfinished run (one with a checkpoint) in the output directory");
    cmd_run->add_flag("-q,--quiet", run.quiet, "No progress or summary");
    cmd_run->add_option("--restart", run.restart, "Continue from this checkpoint (same scenario and --set values)")
        ->check(CLI::ExistingFile);
    cmd_run->add_option("--checkpoint-every", run.checkpoint_every, "Write a checkpoint every N steps (default: off)")
        ->check(non_negative("a step count", true));
    cmd_run->add_option("--checkpoint-minutes", run.checkpoint_minutes,
                        "Write a checkpoint every M minutes of wall time (default 10; 0: off)")
        ->check(non_negative("minutes", false));
    // For the tests of restarts and resumes (tests/cli): exit at once after step N with the status
    // of a SIGKILL, the step's outputs written and its checkpoint not. Not in --help.
    std::uint64_t kill_at_step = 0;
    cmd_run->add_option("--kill-at-step", kill_at_step)->group("");
    cmd_run->add_flag("--scalar-kernel", run.scalar_kernel,
                      "Evaluate the pairs with the scalar loop, not the vectorised kernel (the same results; "
                      "for benchmarks)");

    demmat::run::RunOptions resume;
    std::string resume_dir;
    auto* cmd_resume = app.add_subcommand("resume", "Continue a stopped or killed run from its last checkpoint");
    cmd_resume->add_option("outdir", resume_dir, "The run's output directory")->required()->check(CLI::ExistingDirectory);
    cmd_resume->add_option("--threads", resume.threads,
                           "OpenMP threads (default: as the run was started; another count is no longer bitwise "
                           "the same as an uninterrupted run)")
        ->check(thread_count());
    cmd_resume->add_option("--checkpoint-every", resume.checkpoint_every, "Write a checkpoint every N steps")
        ->check(non_negative("a step count", true));
    cmd_resume->add_option("--checkpoint-minutes", resume.checkpoint_minutes, "Checkpoint interval in minutes")
        ->check(non_negative("minutes", false));
    cmd_resume->add_flag("-q,--quiet", resume.quiet, "No progress or summary");
    cmd_resume->add_flag("--force", resume.force, "Run even when dt cannot resolve the stiffest collision");
    cmd_resume->add_flag("--scalar-kernel", resume.scalar_kernel,
                         "Evaluate the pairs with the scalar loop, not the vectorised kernel (the same results; "
                         "for benchmarks)");

    demmat::run::RunOptions check;
    auto* cmd_check = app.add_subcommand("check", "Validate a scenario and print what it derives, without running it");
    cmd_check->add_option("scenario", check.scenario, "Scenario file (TOML)")->required()->check(CLI::ExistingFile);
    cmd_check->add_option("--set", check.overrides, "Override a scenario value, KEY=VALUE (repeatable)");
    cmd_check->add_flag("--force", check.force, "Accept a dt that cannot resolve the stiffest collision");

    // every command-line error as every other error of demmat's: "demmat: error: ...", exit 2
    app.failure_message([](const CLI::App*, const CLI::Error& e) {
        return fmt::format("demmat: error: {}\nRun with --help for more information.\n", e.what());
    });
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // --help and --version come through here with exit code 0; every real error is bad
        // input and exits 2, as documented (CLI11's own codes start at 100)
        return app.exit(e) == 0 ? 0 : 2;
    }
    try {
        if (*cmd_validate) return demmat::app::run_validate(validate);
        if (*cmd_run) {
            if (kill_at_step != 0)
                run.after_step = [kill_at_step](std::uint64_t step) {
                    if (step == kill_at_step) std::_Exit(137);
                };
            return demmat::run::run_scenario(run);
        }
        if (*cmd_check) return demmat::run::check_scenario(check);
        if (*cmd_resume) return demmat::run::resume_run(resume_dir, resume);
    } catch (const std::exception& e) {
        fmt::print(stderr, "demmat: error: {}\n", e.what());
        return 1;
    }
    fmt::print("demmat {}\n{}", DEMMAT_VERSION, app.help());
    return 0;
}
