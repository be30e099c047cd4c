#include "demmat/run/driver.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <fmt/format.h>
#include <sstream>
#include <signal.h>
#include <sys/resource.h>
#include <toml++/toml.h>
#include <unistd.h>

#include "demmat/run/output_dir.hpp"
#include "demmat/run/progress.hpp"
#include "demmat/run/assessment.hpp"
#include "demmat/run/resume_file.hpp"
#include "demmat/io/atomic_file.hpp"
#include "demmat/core/parallel.hpp"
#include "demmat/io/checkpoint.hpp"
#include "demmat/io/run_output.hpp"
#include "demmat/io/scenario.hpp"
#include "demmat/parallel/comm.hpp"
#include "demmat/sim/stage_runner.hpp"
#include "demmat/sim/time_step.hpp"

namespace demmat::run {

namespace fs = std::filesystem;

namespace {

std::atomic<int> g_stop_signal{0};

// Only the root rank speaks: the ranks of a distributed run meet the same bad input and the same
// end, and one message is enough (stdout of the others goes to /dev/null, main.cpp). A failure
// that only one rank meets is reported by that rank (fail_alone).
bool speaks() { return Comm::world().is_root(); }

// Words for stderr (warnings, errors) and stdout (notes, the summary): the command line prints
// them, another front end (Python) may take them (RunOptions::print_err, print_out).
template <class... A>
void eprint(const RunOptions& o, fmt::format_string<A...> format, A&&... args) {
    if (!speaks()) return;
    if (o.print_err) o.print_err(fmt::format(format, std::forward<A>(args)...));
    else fmt::print(stderr, format, std::forward<A>(args)...);
}

template <class... A>
void oprint(const RunOptions& o, fmt::format_string<A...> format, A&&... args) {
    if (!speaks()) return;
    if (o.print_out) o.print_out(fmt::format(format, std::forward<A>(args)...));
    else fmt::print(format, std::forward<A>(args)...);
}

// An error on one rank that the others cannot know about (they wait in the next exchange): it
// is printed with the rank and every rank is stopped (MPI_Abort), as LAMMPS's error->one does.
[[noreturn]] void fail_alone(const std::string& message, int code) {
    fmt::print(stderr, "demmat: error on rank {}: {}\n", Comm::world().rank(), message);
    std::fflush(stderr);
    MpiSession::abort(code);
}

// when the first signal came (CLOCK_MONOTONIC, ns)
std::atomic<std::int64_t> g_first_signal_ns{0};

std::int64_t monotonic_ns() {  // clock_gettime is async-signal-safe (POSIX)
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

// The first signal stops the run after its step, with a checkpoint; a second one a second or
// more later stops it at once. One sooner is the same request delivered twice: `timeout`
// signals the command and then its whole process group, and a launcher may forward a signal
// that the terminal already sent to its group. Taken as a second request, it stopped one run
// in three to six under `timeout` without its checkpoint.
static_assert(std::atomic<std::int64_t>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "the signal handler's state must be lock-free atomics");
extern "C" void on_signal(int sig) {
    const std::int64_t now = monotonic_ns();
    int none = 0;
    if (g_stop_signal.compare_exchange_strong(none, sig)) {  // the first: the run reports this one
        g_first_signal_ns.store(now);
        return;
    }
    // 0: the first handler has not stored its time yet (a copy that came at the same moment)
    const std::int64_t first = g_first_signal_ns.load();
    if (first != 0 && now - first >= 1'000'000'000) std::_Exit(128 + sig);
}

// The run's handlers for SIGINT and SIGTERM while it lasts, taken by a run in the process's main
// thread only, as Python's signal module takes them: a front end handles signals there, and two
// runs in two threads would each save the other's handler and give back the wrong one (demmat's
// stayed installed, and Ctrl-C was swallowed for the rest of the process). A run in another
// thread takes no signal; Ctrl-C is then its caller's. The previous actions come back whole, by
// sigaction: restored by std::signal, Python's handler came back with SA_RESTART, and Ctrl-C
// no longer broke a blocking read.
class SignalHandlers {
public:
    SignalHandlers() : taken_(getpid() == gettid()) {
        if (!taken_) return;
        g_stop_signal.store(0);
        g_first_signal_ns.store(0);
        struct sigaction ours {};
        ours.sa_handler = on_signal;
        sigemptyset(&ours.sa_mask);
        ours.sa_flags = SA_RESTART;  // the run's own reads and writes go on after a signal
        sigaction(SIGINT, &ours, &interrupt_);
        sigaction(SIGTERM, &ours, &terminate_);
    }
    ~SignalHandlers() {
        if (!taken_) return;
        sigaction(SIGINT, &interrupt_, nullptr);
        sigaction(SIGTERM, &terminate_, nullptr);
    }
    SignalHandlers(const SignalHandlers&) = delete;
    SignalHandlers& operator=(const SignalHandlers&) = delete;

    // The signal that asked this run to stop, or 0 (always 0 for a run that took no signals).
    int stop_signal() const { return taken_ ? g_stop_signal.load() : 0; }

private:
    bool taken_;
    struct sigaction interrupt_ {}, terminate_ {};
};

toml::table derived_table(const World& world, const RunAssessment& d) {
    toml::table t{{"particles", static_cast<std::int64_t>(world.particle_count())},
                       {"walls", static_cast<std::int64_t>(world.walls().size())},
                       {"total_mass_kg", d.total_mass},
                       {"dt_s", d.dt},
                       {"stiffest_pair", d.advice.stiffest_pair},
                       {"collision_time_s", d.advice.collision_time},
                       {"critical_step_s", d.advice.critical_step},
                       {"rayleigh_step_s", d.advice.rayleigh_step},
                       {"recommended_dt_s", d.advice.recommended()},
                       {"estimated_steps", static_cast<std::int64_t>(d.estimated_steps)}};
    // only where e is given, so that a run with gamma_n records what it did before
    if (const auto damping = pair_damping(world); !damping.empty()) {
        toml::array pairs;
        for (const auto& pd : damping) {
            toml::table row{{"pair", pd.pair}, {"e", pd.e}, {"alpha", pd.alpha}};
            if (pd.gamma_small >= 0) {
                row.insert("gamma_n_smallest_radius_1_s", pd.gamma_small);
                row.insert("gamma_n_largest_radius_1_s", pd.gamma_large);
            }
            pairs.push_back(std::move(row));
        }
        t.insert("restitution_rule", damping.front().rule);
        t.insert("restitution_pairs", std::move(pairs));
    }
    return t;
}

// The process's peak resident memory so far (bytes): everything the run held at its largest,
// the scenario's particle definitions and the output buffers included.
double peak_memory_bytes() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return 1024.0 * static_cast<double>(usage.ru_maxrss);  // Linux reports kilobytes
}

std::uint64_t scenario_hash(const io::Scenario& s) {
    return io::fnv1a64(reinterpret_cast<const unsigned char*>(s.resolved.data()), s.resolved.size());
}

// How the world is spread over the ranks, measured collectively (so before the root alone
// writes run.json with it).
struct Spread {
    std::size_t particles = 0;
    int ranks = 1;
    double imbalance = 1.0;
    std::string decomposition = "1 rank";
    std::uint64_t ghosts = 0;  // over all ranks
    // peak memory: the largest rank's and the sum over ranks; the halo's and the rebuilds' wall
    // time: the largest rank's (the one the others wait for)
    double memory_max = 0, memory_sum = 0, halo_seconds = 0, rebuild_seconds = 0;
};

Spread spread_of(const World& world) {
    Spread s;
    s.particles = world.particle_count();
    s.ranks = world.comm().size();
    s.imbalance = world.imbalance();
    const Comm& comm = world.comm();
    s.memory_max = comm.max(peak_memory_bytes());
    s.memory_sum = comm.sum(peak_memory_bytes());
    s.halo_seconds = comm.max(world.halo_seconds());
    s.rebuild_seconds = comm.max(world.rebuild_seconds());
    if (const Halo* h = world.halo()) {
        s.decomposition = h->decomposition().describe();
        s.ghosts = world.comm().sum(std::uint64_t{h->ghosts()});
    }
    return s;
}

void write_run_json(const std::string& dir, const io::Scenario& s, const toml::table& derived, const std::string& status,
                    const std::string& message, const std::vector<StageRecord>& stages, double wall_seconds,
                    const World& world, const std::vector<Attempt>& attempts, const Spread& spread) {
    toml::array stage_list;
    for (const auto& r : stages)
        stage_list.push_back(toml::table{{"name", r.name}, {"start_s", r.start}, {"end_s", r.end},
                                         {"steps", static_cast<std::int64_t>(r.steps)}, {"ended_by", r.reason},
                                         {"wall_time_s", r.wall_seconds}});
    const double psteps = static_cast<double>(world.step_count()) * static_cast<double>(spread.particles);
    const std::string scalar_reason = world.scalar_kernel_reason();
    toml::table perf{{"steps", static_cast<std::int64_t>(world.step_count())},
                     {"threads", world.config().threads},
                     // the pair kernel's instruction set on this CPU (sim/pair_tile.hpp), or
                     // "scalar" (--scalar-kernel, or a law it does not cover)
                     {"pair_kernel", world.pair_kernel()},
                     {"pair_kernel_reason", scalar_reason.empty() ? "vectorised: the law is on the kernel" : scalar_reason},
                     {"wall_time_s", wall_seconds},
                     {"particle_steps_per_s", wall_seconds > 0 ? psteps / wall_seconds : 0.0},
                     {"neighbor_list_builds", static_cast<std::int64_t>(world.neighbor_search().builds())},
                     // distributed: the largest rank's, and the sum over ranks per particle
                     {"peak_memory_bytes", spread.memory_max},
                     {"peak_memory_bytes_all_ranks", spread.memory_sum},
                     {"peak_memory_per_particle_bytes",
                      spread.memory_sum / static_cast<double>(std::max<std::size_t>(spread.particles, 1))},
                     {"ranks", spread.ranks},
                     {"decomposition", spread.decomposition},
                     {"load_imbalance", spread.imbalance},
                     {"ghosts", static_cast<std::int64_t>(spread.ghosts)},
                     {"halo_time_s", spread.halo_seconds},
                     {"rebuild_time_s", spread.rebuild_seconds}};
    toml::table root{{"demmat_version", DEMMAT_VERSION}, {"scenario_file", s.file},  {"status", status},
                     {"message", message},               {"time_s", world.time()},  {"derived", derived},
                     {"stages", stage_list},             {"performance", perf},     {"attempts", attempts_array(attempts)},
                     {"scenario", toml::parse(s.resolved, s.file)}};
    std::ostringstream out;
    out << toml::json_formatter{root} << "\n";
    io::write_text_atomically((fs::path(dir) / "run.json").string(), out.str());
}

class RunObserver final : public StageObserver {
public:
    RunObserver(io::RunOutput& out, Progress& progress, const StageRunner& runner, const RunOptions& options,
                const SignalHandlers& signals, std::function<void()> checkpoint)
        : out_(out), progress_(progress), runner_(runner), options_(options), signals_(signals),
          checkpoint_(std::move(checkpoint)) {}
    void stage_begin(const World& world, std::size_t, const StageSpec& st) override {
        stage_ = st.name;
        frame_at_end_ = st.frame_at_end;
        out_.stage_begin(const_cast<World&>(world), st.name, st.output_interval);
    }
    void stage_end(const World& world, const StageRecord& record) override {
        if (record.reason != "stopped") out_.stage_end(const_cast<World&>(world), frame_at_end_);
    }
    bool after_step(World& world, std::size_t, const StageSpec&) override {
        out_.after_step(world);
        const std::uint64_t step = world.step_count();
        const Comm& comm = world.comm();
        if ((step & 63) == 0) {
            std::string ranks;
            // (two reductions: only where the line is printed; -q is known alike on every rank)
            if (comm.distributed() && !options_.quiet)
                ranks = fmt::format("{} ranks, imbalance {:.2f}", comm.size(), world.imbalance());
            progress_.update(stage_, world.time(), step, runner_.remaining(), ranks);
        }
        if (options_.after_step) options_.after_step(step);
        const bool by_steps = options_.checkpoint_every && step % options_.checkpoint_every == 0;
        // by the root's clock: every rank checkpoints at the same step
        const bool by_time = options_.checkpoint_minutes > 0 && (step & 255) == 0 &&
                             comm.any(comm.is_root() && std::chrono::steady_clock::now() - last_ >
                                                            std::chrono::duration<double>(60.0 * options_.checkpoint_minutes));
        if (by_steps || by_time) {
            checkpoint_();
            last_ = std::chrono::steady_clock::now();
        }
        // distributed: every rank stops after the same step, the first multiple of 16 at which
        // any has seen a signal (a sum over the ranks each step would cost more than the wait)
        if (comm.distributed()) return (step & 15) != 0 || !comm.any(signals_.stop_signal() != 0);
        return signals_.stop_signal() == 0;
    }

private:
    std::optional<bool> frame_at_end_;
    io::RunOutput& out_;
    Progress& progress_;
    const StageRunner& runner_;
    const RunOptions& options_;
    const SignalHandlers& signals_;
    std::function<void()> checkpoint_;
    std::string stage_;
    std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

struct Prepared {
    io::Scenario scenario;
    std::unique_ptr<World> world;
    RunAssessment derived;
};

// Loads, validates and derives; prints the error and returns nullopt on bad input.
std::optional<Prepared> prepare(const RunOptions& o) {
    try {
        Prepared p;
        // under mpirun every rank reads the scenario and keeps its share of the bed
        p.scenario = io::load_scenario(o.scenario, o.overrides, Comm::world());
        // assessed before it is decomposed: the bed as every rank read it
        p.scenario.world.vectorised_kernel = !o.scalar_kernel;
        p.world = prepare_world(p.scenario, o.threads, false);
        p.derived = assess(*p.world, p.scenario);
        // the world holds the particles now: drop the scenario's definitions (88 bytes each)
        std::vector<ParticleDef>().swap(p.scenario.particles);
        std::vector<bool>().swap(p.scenario.overlap_allowed);
        // the ranks' sub-boxes and the periodic images, so that `check` and the run refuse a
        // layer or period too thin for the ghost reach here (exit 2), not at the first step
        p.world->decompose();
        return p;
    } catch (const io::ScenarioError& e) {
        eprint(o, "demmat: error: {}\n", e.what());
    } catch (const std::exception& e) {
        eprint(o, "demmat: error: {}: {}\n", o.scenario, e.what());
    }
    return std::nullopt;
}

}  // namespace

int check_scenario(const RunOptions& o) {
    auto p = prepare(o);
    if (!p) return 2;
    oprint(o, "{}", check_report(*p->world, p->scenario, p->derived));
    for (const auto& w : p->derived.warnings) oprint(o, "warning: {}\n", w);
    for (const auto& r : p->derived.refusals) oprint(o, "error: {}\n", r);
    if (!p->derived.refusals.empty() && !o.force) return 2;
    oprint(o, "ok\n");
    return 0;
}

namespace {

// Creates and locks OUTDIR (the root rank's part of taking it); 0, or the exit code after the
// message.
int take_output_dir(const RunOptions& o, const std::string& dir, bool, std::optional<OutputDirLock>& lock) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) {
        eprint(o, "demmat: error: cannot create the output directory {}: {}\n", dir, ec.message());
        return 2;
    }
    std::string holder, lock_error;
    try {
        if (auto taken = OutputDirLock::acquire(dir, holder)) lock.emplace(std::move(*taken));
    } catch (const std::exception& e) {
        lock_error = e.what();
    }
    if (!lock) {
        if (!lock_error.empty())
            eprint(o, "demmat: error: {}\n", lock_error);
        else
            eprint(o, "demmat: error: the output directory {} is in use by {}; wait for that run to end, "
                   "or stop it, or choose another directory with -o\n", dir, holder);
        return 2;
    }
    return 0;
}

// A fresh run's part of taking OUTDIR (the root's): an unfinished run is refused unless
// --overwrite, an earlier one removed whole. 0, or the exit code after the message.
int clear_previous_run(const RunOptions& o, const std::string& dir) {
    const PreviousRun previous = previous_run(dir);
    if (previous == PreviousRun::unfinished && !o.overwrite) {
        eprint(o, "demmat: error: {} holds an unfinished run (it has a checkpoint): continue it with "
               "`demmat resume {}`, or pass --overwrite to replace it\n", dir, dir);
        return 2;
    }
    if (previous != PreviousRun::none) {
        try {
            const std::size_t n = remove_run_files(dir);
            if (!o.quiet)
                oprint(o, "note: replacing the {} run in {} ({} files removed)\n",
                           previous == PreviousRun::unfinished ? "unfinished" : "earlier", dir, n);
        } catch (const std::exception& e) {
            eprint(o, "demmat: error: {}\n", e.what());
            return 2;
        }
    }
    return 0;
}

// The files of the run in OUTDIR, taken or continued. Before anything is written: the directory
// is locked, an unfinished run in it is refused (unless --overwrite), a finished one removed
// whole, and a checkpoint to continue from is read and checked completely. A refusal at any of
// these steps leaves OUTDIR as it was.
int execute(const RunOptions& o, const std::string& command, std::vector<Attempt> earlier_attempts) {
    auto p = prepare(o);
    if (!p) return 2;
    auto& world = *p->world;
    const auto& s = p->scenario;
    for (const auto& w : p->derived.warnings) eprint(o, "warning: {}\n", w);
    if (!p->derived.refusals.empty()) {
        for (const auto& r : p->derived.refusals) eprint(o, "{}: {}\n", o.force ? "warning" : "demmat: error", r);
        if (!o.force) return 2;
    }
    const std::string dir = o.output_dir.empty() ? (fs::path("out") / fs::path(o.scenario).stem()).string() : o.output_dir;
    const bool restart = !o.restart.empty();
    const Comm comm = world.comm();
    std::error_code ec;
    // the directory is the root's to take: the other ranks wait for its verdict
    std::optional<OutputDirLock> lock;
    const int taken = speaks() ? take_output_dir(o, dir, restart, lock) : 0;
    if (comm.distributed()) {
        std::string verdict = std::to_string(taken);
        comm.broadcast(verdict);
        if (std::stoi(verdict) != 0) return std::stoi(verdict);
    } else if (taken != 0) {
        return taken;
    }

    const toml::table derived = derived_table(world, p->derived);
    const std::uint64_t hash = scenario_hash(s);
    const std::string checkpoint_path = (fs::path(dir) / "checkpoint.bin").string();
    StageRunner runner(world, s.stages, s.world.dt);
    std::optional<io::RunOutput> out;
    if (restart) {
        // every rank reads the checkpoint (and finds the same in it); any failure stops all
        std::string failure;
        try {
            out.emplace(dir, s, world, true);
            io::read_checkpoint(o.restart, hash, [&](BinaryReader& in) {
                world.load_state(in);
                runner.restore(in);
                out->restore(in);
            });
        } catch (const std::exception& e) {
            failure = e.what();
        }
        const int failed = comm.first_with(!failure.empty());
        if (failed >= 0) {
            comm.broadcast(failure, failed);
            eprint(o, "demmat: error: cannot continue from {}: {}; {} is unchanged\n", o.restart, failure, dir);
            return 2;
        }
    } else {
        std::string verdict = std::to_string(speaks() ? clear_previous_run(o, dir) : 0);
        comm.broadcast(verdict);
        if (std::stoi(verdict) != 0) return std::stoi(verdict);
    }

    if (!o.quiet)
        oprint(o, "demmat {}: {} particles, {} walls, dt = {:.4g} s, {} stages, {} thread{}, output in {}\n",
                   DEMMAT_VERSION, world.particle_count(), world.walls().size(), world.dt(), s.stages.size(),
                   s.world.threads, s.world.threads > 1 ? "s" : "", dir);
    if (!o.quiet && comm.distributed())
        oprint(o, "distributed over {} ranks of {} thread{} each (MPI): {}\n", comm.size(), s.world.threads,
                   s.world.threads > 1 ? "s" : "",
                   world.halo() ? world.halo()->decomposition().describe() : std::string("decomposed at the first step"));
    if (!o.quiet && s.world.threads > 1 && world.particles().size() < kParallelMinimum)
        oprint(o, "note: below {} particles the steps run on one thread (a second one costs more than it saves)\n",
                   kParallelMinimum);

    // the run's handlers while it lasts; the caller's (Python's) back afterwards
    const SignalHandlers signals;
    const auto start = std::chrono::steady_clock::now();
    const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    std::vector<StageRecord> records;
    ResumeInfo resume{o.scenario, o.overrides, s.world.threads, std::move(earlier_attempts)};
    for (auto& a : resume.attempts)
        if (a.status == "running") {
            a.status = "died";
            a.message = "the process ended without a word (SIGKILL, a crash or a power cut); continued from its "
                        "last checkpoint";
        }
    resume.attempts.push_back(this_process(command, world.step_count(), s.world.threads));
    // what the process records on its way out, whatever the way
    Spread spread;  // measured where every rank passes (the last measure serves a lone failure)
    const auto record_end = [&](const std::string& status, const std::string& message) {
        if (!speaks()) return;
        resume.attempts.back().status = status;
        resume.attempts.back().message = message;
        try {
            write_resume_file(dir, resume);
            write_run_json(dir, s, derived, status, message, records.empty() ? runner.records() : records, seconds(),
                           world, resume.attempts, spread);
        } catch (const std::exception& e) {
            eprint(o, "demmat: error: could not record the run's end in {}: {}\n", dir, e.what());
        }
    };
    int status = 0;
    try {
        if (lock) {
            lock->record_holder(fmt::format("demmat {} {}", command, o.scenario));
            remove_temporaries(dir);
        }
        if (restart) {
            out->continue_files();
            if (!o.quiet) oprint(o, "continuing from {} at step {}, t = {:.6g} s\n", o.restart, world.step_count(), world.time());
        } else {
            out.emplace(dir, s, world, false);
        }
        spread = spread_of(world);
        if (speaks()) {
            write_resume_file(dir, resume);
            write_run_json(dir, s, derived, "running", "", records, 0, world, resume.attempts, spread);
        }
        const auto checkpoint = [&] {
            const auto payload = [&](BinaryWriter& w) {
                world.save_state(w);
                runner.save_state(w);
                out->save_state(w);
            };
            // every rank takes part (the state is gathered); the root writes the file
            if (speaks()) io::write_checkpoint(checkpoint_path, hash, payload);
            else {
                BinaryWriter discard([](const unsigned char*, std::size_t) {});
                payload(discard);
            }
        };
        // the root's alone: every rank printed its own copy of each line
        Progress progress(o.quiet || !speaks(), world.step_count(), o.print_progress);
        RunObserver observer(*out, progress, runner, o, signals, checkpoint);
        try {
            records = runner.run(observer);
        } catch (const SimulationUnstable& e) {  // on every rank alike (World::check_stability)
            progress.done();
            spread = spread_of(world);
            // the last complete frame and the last good checkpoint stay; nothing non-finite is written
            record_end("unstable", e.what());
            eprint(o, "demmat: error: {}\n", e.what());
            return 3;
        }
        progress.done();
        // a signal to mpirun reaches every rank, but not at one step: the largest any rank saw
        const int sig = comm.distributed() ? static_cast<int>(comm.max(static_cast<double>(signals.stop_signal())))
                                           : signals.stop_signal();
        if (sig) checkpoint();  // before the last frame: its outputs are the checkpoint's
        out->finish(world);
        spread = spread_of(world);
        if (sig) {
            status = 128 + sig;
        } else if (speaks()) {
            fs::remove(checkpoint_path, ec);  // finished: nothing to continue
        }
        record_end(sig ? "stopped" : "completed", sig ? fmt::format("stopped by signal {}", sig) : "");
        const double wall = seconds();
        const std::size_t count = world.particle_count();
        const double psteps = static_cast<double>(world.step_count()) * static_cast<double>(count);
        if (!o.quiet && comm.distributed())
            oprint(o, "      {}: load imbalance {:.3f} (most / least particles a rank), {} ghosts\n",
                       spread.decomposition, spread.imbalance, spread.ghosts);
        if (!o.quiet) {
            oprint(o, "done: {} steps, t = {:.6g} s in {:.2f} s wall time, {:.3g} particle-steps/s ({:.3g} us per "
                       "particle-step)\n",
                       world.step_count(), world.time(), wall, psteps / wall, 1e6 * wall / psteps);
            oprint(o, "      {} contacts at the end, largest overlap {:.3g} of a radius, {} neighbour-list builds, "
                       "{} frames, {} series rows, peak memory {:.1f} MB{}\n",
                       world.contact_stats().contacts(), world.contact_stats().max_overlap_ratio,
                       world.neighbor_search().builds(), out->frames(), out->series_rows(), spread.memory_max / 1e6,
                       comm.distributed() ? fmt::format(" (largest rank; {:.1f} MB over all)", spread.memory_sum / 1e6)
                                          : std::string());
            for (const auto& r : records)
                oprint(o, "      stage {}: {:.6g} .. {:.6g} s, {} steps in {:.2f} s ({:.3g} us per particle-step), "
                           "ended by {}\n",
                           r.name, r.start, r.end, r.steps, r.wall_seconds,
                           1e6 * r.wall_seconds / std::max(1.0, static_cast<double>(r.steps) *
                                                                    static_cast<double>(count)),
                           r.reason);
        }
        if (sig)
            eprint(o, "demmat: stopped by signal {} at t = {:.6g} s; outputs are complete up to there. "
                               "Continue with: demmat resume {}\n", sig, world.time(), dir);
    } catch (const std::exception& e) {
        // distributed, the other ranks may be waiting in an exchange: stop them all
        if (comm.distributed()) {
            record_end("failed", e.what());
            fail_alone(e.what(), 1);
        }
        eprint(o, "demmat: error: {}\n", e.what());
        record_end("failed", e.what());
        return 1;
    }
    return status;
}

}  // namespace

int run_scenario(const RunOptions& o) {
    std::vector<Attempt> earlier;
    if (!o.restart.empty() && !o.output_dir.empty()) {
        try {
            earlier = read_resume_file(o.output_dir).attempts;
        } catch (const std::exception&) {
            // a checkpoint copied into a fresh directory: no history to carry
        }
    }
    return execute(o, o.restart.empty() ? "run" : "run --restart", std::move(earlier));
}

namespace {

// A run killed before its first checkpoint left run.json and resume.toml saying "running"; the
// resume that finds no checkpoint records it as died, if no process holds the directory (the
// lock is free), so that the directory tells the truth. run.json is ours (toml++'s JSON, keys in
// order, four spaces an indent): its top-level status and message, and the last attempt's
// status, are rewritten in place, atomically; nothing else changes.
void record_death_before_checkpoint(const std::string& dir, ResumeInfo info) {
    if (info.attempts.empty() || info.attempts.back().status != "running" || !Comm::world().is_root()) return;
    std::string holder;
    const auto lock = OutputDirLock::acquire(dir, holder);
    if (!lock) return;  // alive: it has just not written a checkpoint yet
    const std::string message = "the process ended before its first checkpoint (SIGKILL, a crash or a power cut); "
                                "nothing to continue from: start it again with demmat run";
    info.attempts.back().status = "died";
    info.attempts.back().message = message;
    const fs::path json = fs::path(dir) / "run.json";
    try {
        write_resume_file(dir, info);
        std::ifstream in(json);
        std::stringstream text;
        text << in.rdbuf();
        std::string s = text.str();
        const auto replace_last = [&](const std::string& from, const std::string& to) {
            const auto at = s.rfind(from);
            if (at != std::string::npos) s.replace(at, from.size(), to);
        };
        replace_last("\n            \"status\" : \"running\"", "\n            \"status\" : \"died\"");
        replace_last("\n    \"status\" : \"running\"", "\n    \"status\" : \"died\"");
        const std::string empty = "\n    \"message\" : \"\"";
        if (const auto at = s.find(empty); at != std::string::npos)
            s.replace(at, empty.size(), fmt::format("\n    \"message\" : \"{}\"", message));
        if (in) io::write_text_atomically(json.string(), s);
    } catch (const std::exception&) {
        // the refusal stands; the record is a courtesy
    }
}

}  // namespace

int resume_run(const std::string& dir, RunOptions o) {
    ResumeInfo info;
    try {
        info = read_resume_file(dir);
    } catch (const std::exception& e) {
        eprint(o, "demmat: error: cannot read how the run in {} was started: {}\n", dir, e.what());
        return 2;
    }
    o.scenario = info.scenario;
    o.overrides = info.overrides;
    if (o.threads == 0) {
        o.threads = info.threads;
    } else if (o.threads != info.threads) {
        eprint(o, "warning: the run was started with {} thread{} and continues with {}: the result is "
                           "correct but no longer bitwise the same as an uninterrupted run's (the force sums are "
                           "made in another order)\n", info.threads, info.threads > 1 ? "s" : "", o.threads);
    }
    o.output_dir = dir;
    o.restart = (fs::path(dir) / "checkpoint.bin").string();
    if (!fs::exists(o.restart)) {
        eprint(o, "demmat: error: {}: no checkpoint to continue from (the run finished, or never wrote one)\n",
                   o.restart);
        record_death_before_checkpoint(dir, info);
        return 2;
    }
    return execute(o, "resume", std::move(info.attempts));
}

}  // namespace demmat::run
