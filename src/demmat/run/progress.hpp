#pragma once
// Progress on the terminal: a bar redrawn in place when stderr is a terminal, otherwise one
// line every few seconds (for logs and batch jobs), to stderr or to a sink of the caller's.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <unistd.h>

#include <fmt/format.h>

#include "demmat/sim/stage_runner.hpp"

namespace demmat::run {

class Progress {
public:
    // first_step: where the run starts (a resumed run counts its rate from there).
    // sink: where the lines go (a notebook's sys.stderr); none: stderr.
    Progress(bool quiet, std::uint64_t first_step, std::function<void(const std::string&)> sink = {})
        : quiet_(quiet), tty_(!sink && isatty(fileno(stderr)) != 0), last_steps_(first_step), sink_(std::move(sink)) {}

    // remaining: the steps left in the run (an upper bound when a stage may end by its condition).
    // ranks: a distributed run's ranks and load imbalance ("4 ranks, imbalance 1.02"), else empty
    void update(const std::string& stage, double t, std::uint64_t steps, StageRunner::Remaining remaining,
                const std::string& ranks = {}) {
        if (quiet_) return;
        const auto now = std::chrono::steady_clock::now();
        const double since = std::chrono::duration<double>(now - last_).count();
        if (since < (tty_ ? 0.25 : sink_ ? 2.0 : 5.0)) return;  // a notebook's reader waits less than a log
        const double rate = static_cast<double>(steps - last_steps_) / since;
        last_ = now;
        last_steps_ = steps;
        const double left = static_cast<double>(remaining.steps);
        const std::string eta = fmt::format("{}{}", remaining.at_most ? "at most " : "",
                                            format_duration(rate > 0 ? left / rate : -1.0));
        const double frac = static_cast<double>(steps) / std::max(1.0, static_cast<double>(steps) + left);
        if (tty_) {
            const int width = 30, filled = static_cast<int>(frac * width);
            fmt::print(stderr, "\r[{}{}] {:5.1f}% {} t = {:.4g} s, {:.0f} steps/s, ETA {}{}   ",
                       std::string(static_cast<std::size_t>(filled), '#'), std::string(static_cast<std::size_t>(width - filled), '.'),
                       100 * frac, stage, t, rate, eta, ranks.empty() ? "" : ", " + ranks);
        } else {
            const std::string line =
                fmt::format("progress: stage {} t = {:.6g} s, step {} ({} more{}), {:.0f} steps/s, ETA {}{}\n", stage, t,
                            steps, remaining.steps, remaining.at_most ? " at most" : "", rate, eta,
                            ranks.empty() ? "" : ", " + ranks);
            if (sink_) sink_(line);
            else fmt::print(stderr, "{}", line);
        }
    }
    void done() {
        if (!quiet_ && tty_) fmt::print(stderr, "\n");
    }

    static std::string format_duration(double s) {
        if (!(s >= 0) || s > 1e7) return "?";
        const auto total = static_cast<long>(s);
        return total >= 3600 ? fmt::format("{}h{:02d}m", total / 3600, static_cast<int>(total % 3600 / 60))
                             : fmt::format("{}m{:02d}s", total / 60, static_cast<int>(total % 60));
    }

private:
    bool quiet_, tty_;
    std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
    std::uint64_t last_steps_;
    std::function<void(const std::string&)> sink_;
};

}  // namespace demmat::run
