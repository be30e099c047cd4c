#pragma once
// OUTDIR/resume.toml: how a run was started, so that `demmat resume OUTDIR` can rebuild it,
// and the history of the processes that worked on it.
//
//   scenario  = "../examples/keel.toml"   # relative to OUTDIR: the directory can be moved
//   overrides = ["materials.grain.E=1e8"]  #   or copied with its scenario and still resumed
//   threads   = 1
//   [[attempts]]                           # one per process, the last one this or the latest
//   command = "run"  pid = 1234  host = "..."  from_step = 0  threads = 1
//   status = "completed"                   # running, completed, stopped, unstable, failed, died
//   message = ""
// A process rewrites the file when it starts (its attempt "running") and when it ends. An
// attempt still "running" when the next process reads the file belongs to a process that died
// without a word (SIGKILL, a crash, a power cut): the next one records it as "died".
#include <cstdint>
#include <string>
#include <vector>

#include <toml++/toml.h>

namespace demmat::run {

struct Attempt {
    std::string command;  // "run", "resume" or "run --restart"
    long pid = 0;
    std::string host;
    std::uint64_t from_step = 0;
    int threads = 1;
    std::string status = "running";
    std::string message;
};

struct ResumeInfo {
    std::string scenario;  // as given to `run` (absolute, or relative to the working directory)
    std::vector<std::string> overrides;
    int threads = 1;
    std::vector<Attempt> attempts;
};

// Reads OUTDIR/resume.toml; the scenario path comes back resolved against OUTDIR. Throws
// std::runtime_error naming the file and what is wrong.
ResumeInfo read_resume_file(const std::string& dir);
// Writes it atomically, the scenario path made relative to OUTDIR.
void write_resume_file(const std::string& dir, const ResumeInfo& info);

// The attempts as resume.toml and run.json list them.
toml::array attempts_array(const std::vector<Attempt>& attempts);

// An attempt for this process.
Attempt this_process(const std::string& command, std::uint64_t from_step, int threads);

}  // namespace demmat::run
