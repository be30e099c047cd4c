#pragma once
// The output directory of a run: held by one process at a time, and never mixed with the
// files of an earlier run.
//
// Lock: an flock() on the directory itself, so nothing has to be created to refuse a second
// process (a refused resume changes nothing in OUTDIR) and the kernel drops the lock with the
// process, whatever killed it (no stale lock after a SIGKILL). The holder writes its pid, host
// and command into OUTDIR/.demmat.lock so that a refused process can name it; the file is only
// informative and is removed when the holder ends normally.
#include <cstddef>
#include <optional>
#include <string>

namespace demmat::run {

class OutputDirLock {
public:
    // Takes the directory (which must exist), or returns nullopt and sets `holder` to a
    // description of the process that has it ("pid 1234 on host, demmat run ...").
    static std::optional<OutputDirLock> acquire(const std::string& dir, std::string& holder);
    OutputDirLock(OutputDirLock&& other) noexcept;
    OutputDirLock& operator=(OutputDirLock&&) = delete;
    OutputDirLock(const OutputDirLock&) = delete;
    ~OutputDirLock();

    // Writes OUTDIR/.demmat.lock naming this process (call once the run is going to write).
    void record_holder(const std::string& command) const;

private:
    OutputDirLock(std::string dir, int fd) : dir_(std::move(dir)), fd_(fd) {}
    std::string dir_;
    int fd_ = -1;
    mutable bool recorded_ = false;
};

// What an output directory holds of an earlier run.
enum class PreviousRun {
    none,        // no file a run writes
    finished,    // run files but no checkpoint: completed, or killed before its first checkpoint
    unfinished,  // a checkpoint: `demmat resume` can continue it
};
PreviousRun previous_run(const std::string& dir);

// Removes every file a run writes (frames, .pvd lists, series.csv, run.json, resume.toml, the
// checkpoint and temporary files); other files are left alone. Returns how many it removed;
// throws std::runtime_error naming a file it cannot remove.
std::size_t remove_run_files(const std::string& dir);

// Removes the temporary files (NAME.tmp.PID) that a killed process left behind; called with the
// lock held, so none of them belongs to a live writer.
std::size_t remove_temporaries(const std::string& dir);

}  // namespace demmat::run
