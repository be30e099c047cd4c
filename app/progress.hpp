#pragma once
// Progress on the terminal: a bar redrawn in place when stderr is a terminal, otherwise one
// line every few seconds (for logs and batch jobs).
#include <chrono>
#include <cstdio>
#include <string>
#include <unistd.h>

#include <fmt/format.h>

namespace demmat::app {

class Progress {
public:
    explicit Progress(bool quiet) : quiet_(quiet), tty_(isatty(fileno(stderr)) != 0) {}

    void update(const std::string& stage, double t, double t_total, std::uint64_t steps) {
        if (quiet_) return;
        const auto now = std::chrono::steady_clock::now();
        const double since = std::chrono::duration<double>(now - last_).count();
        if (since < (tty_ ? 0.25 : 5.0)) return;
        const double rate = static_cast<double>(steps - last_steps_) / since;
        const double sim_rate = (t - last_t_) / since;
        last_ = now;
        last_steps_ = steps;
        last_t_ = t;
        const double eta = sim_rate > 0 ? (t_total - t) / sim_rate : 0;
        const double frac = t_total > 0 ? std::min(1.0, t / t_total) : 0;
        if (tty_) {
            const int width = 30, filled = static_cast<int>(frac * width);
            fmt::print(stderr, "\r[{}{}] {:5.1f}% {} t = {:.4g} s, {:.0f} steps/s, ETA {}   ",
                       std::string(static_cast<std::size_t>(filled), '#'), std::string(static_cast<std::size_t>(width - filled), '.'),
                       100 * frac, stage, t, rate, format_duration(eta));
        } else {
            fmt::print(stderr, "progress: stage {} t = {:.6g} s of at most {:.6g} s, step {}, {:.0f} steps/s, ETA {}\n", stage,
                       t, t_total, steps, rate, format_duration(eta));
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
    std::uint64_t last_steps_ = 0;
    double last_t_ = 0;
};

}  // namespace demmat::app
