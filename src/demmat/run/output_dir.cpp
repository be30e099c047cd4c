#include "demmat/run/output_dir.hpp"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <sys/file.h>
#include <unistd.h>

#include "demmat/io/atomic_file.hpp"

namespace demmat::run {

namespace fs = std::filesystem;

namespace {

constexpr const char* kHolderFile = ".demmat.lock";

bool is_temporary(const std::string& name) {
    static const std::regex temporary(R"(.+\.tmp\.[0-9]+)");
    return std::regex_match(name, temporary);
}

// The names io::RunOutput, the checkpoint and run_command write (see run_output.hpp).
bool is_run_file(const std::string& name) {
    static const std::regex frame(R"((particles_[0-9]+\.vtu|(walls|contacts)_[0-9]+\.vtp))");
    static const char* fixed[] = {"particles.pvd", "walls.pvd", "contacts.pvd", "series.csv",
                                  "run.json",      "resume.toml", "checkpoint.bin", kHolderFile};
    for (const char* f : fixed)
        if (name == f) return true;
    return std::regex_match(name, frame) || is_temporary(name);
}

template <class Keep>
std::size_t remove_if(const std::string& dir, Keep&& matches) {
    std::size_t removed = 0;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string name = entry.path().filename().string();
        if (!entry.is_regular_file(ec) || !matches(name)) continue;
        if (!fs::remove(entry.path(), ec) && ec)
            throw std::runtime_error(fmt::format("cannot remove {}: {}", entry.path().string(), ec.message()));
        ++removed;
    }
    if (ec) throw std::runtime_error(fmt::format("cannot list the output directory {}: {}", dir, ec.message()));
    return removed;
}

}  // namespace

std::optional<OutputDirLock> OutputDirLock::acquire(const std::string& dir, std::string& holder) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        throw std::runtime_error(fmt::format("cannot open the output directory {}: {}", dir, std::strerror(errno)));
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return OutputDirLock(dir, fd);
    const int err = errno;
    ::close(fd);
    if (err != EWOULDBLOCK)
        throw std::runtime_error(fmt::format("cannot lock the output directory {}: {}", dir, std::strerror(err)));
    std::ifstream in(fs::path(dir) / kHolderFile);
    std::ostringstream text;
    text << in.rdbuf();
    holder = text.str();
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    // the file may be left from a holder that was killed, while the new one has not yet
    // recorded itself: believe it only if its process is alive on this host
    long pid = 0;
    char host[256] = "";
    ::gethostname(host, sizeof host - 1);
    const bool alive = std::sscanf(holder.c_str(), "pid %ld", &pid) == 1 && pid > 0 &&
                       holder.find(fmt::format(" on {}:", host)) != std::string::npos && ::kill(pid, 0) == 0;
    if (!alive) holder = "another demmat process (starting up)";
    return std::nullopt;
}

OutputDirLock::OutputDirLock(OutputDirLock&& other) noexcept
    : dir_(std::move(other.dir_)), fd_(other.fd_), recorded_(other.recorded_) {
    other.fd_ = -1;
    other.recorded_ = false;
}

OutputDirLock::~OutputDirLock() {
    if (fd_ < 0) return;
    if (recorded_) {
        std::error_code ec;
        fs::remove(fs::path(dir_) / kHolderFile, ec);
    }
    ::close(fd_);  // releases the lock
}

void OutputDirLock::record_holder(const std::string& command) const {
    char host[256] = "unknown host";
    ::gethostname(host, sizeof host - 1);
    io::write_text_atomically((fs::path(dir_) / kHolderFile).string(),
                              fmt::format("pid {} on {}: {}\n", static_cast<long>(::getpid()), host, command));
    recorded_ = true;
}

PreviousRun previous_run(const std::string& dir) {
    std::error_code ec;
    if (fs::exists(fs::path(dir) / "checkpoint.bin", ec)) return PreviousRun::unfinished;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string name = entry.path().filename().string();
        if (name != kHolderFile && is_run_file(name)) return PreviousRun::finished;
    }
    return PreviousRun::none;
}

std::size_t remove_run_files(const std::string& dir) {
    return remove_if(dir, [](const std::string& name) { return name != kHolderFile && is_run_file(name); });
}

std::size_t remove_temporaries(const std::string& dir) { return remove_if(dir, is_temporary); }

}  // namespace demmat::run
