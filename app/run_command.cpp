#include "app/run_command.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fmt/format.h>
#include <sstream>
#include <sys/resource.h>
#include <toml++/toml.h>

#include "app/output_dir.hpp"
#include "app/progress.hpp"
#include "app/resume_file.hpp"
#include "demmat/io/atomic_file.hpp"
#include "demmat/core/parallel.hpp"
#include "demmat/io/checkpoint.hpp"
#include "demmat/io/run_output.hpp"
#include "demmat/io/scenario.hpp"
#include "demmat/parallel/comm.hpp"
#include "demmat/sim/stage_runner.hpp"
#include "demmat/sim/time_step.hpp"

namespace demmat::app {

namespace fs = std::filesystem;

namespace {

std::atomic<int> g_stop_signal{0};

// Only the root rank speaks: the ranks of a distributed run meet the same bad input and the same
// end, and one message is enough (stdout of the others goes to /dev/null, main.cpp). A failure
// that only one rank meets is reported by that rank (fail_alone).
bool speaks() { return Comm::world().is_root(); }

template <class... A>
void eprint(fmt::format_string<A...> format, A&&... args) {
    if (speaks()) fmt::print(stderr, format, std::forward<A>(args)...);
}

// An error on one rank that the others cannot know about (they wait in the next exchange): it
// is printed with the rank and every rank is stopped (MPI_Abort), as LAMMPS's error->one does.
[[noreturn]] void fail_alone(const std::string& message, int code) {
    fmt::print(stderr, "demmat: error on rank {}: {}\n", Comm::world().rank(), message);
    std::fflush(stderr);
    MpiSession::abort(code);
}

extern "C" void on_signal(int sig) {
    if (g_stop_signal.exchange(sig) != 0) std::_Exit(128 + sig);  // a second signal stops at once
}

// What `check` prints and run.json records about the time step and the model.
struct Derived {
    TimeStepAdvice advice;
    double dt = 0;
    std::uint64_t estimated_steps = 0;
    double total_mass = 0;
    std::size_t memory_bytes = 0;
    std::vector<std::string> warnings;
    std::vector<std::string> refusals;  // a dt that cannot resolve a collision
};

Derived derive(World& world, const io::Scenario& s) {
    Derived d;
    d.advice = advise_time_step(world, s.impact_speed);
    d.dt = world.dt();
    for (double m : world.particles().mass) d.total_mass += m;
    d.total_mass = world.comm().sum(d.total_mass);
    double max_e = 0;
    for (int m = 0; m < world.materials().size(); ++m) max_e = std::max(max_e, world.materials()[m].def.youngs_modulus);
    const auto check = [&](const std::string& where, double dt, double scale) {
        world.set_stiffness_scale(scale);
        const auto a = advise_time_step(world, s.impact_speed);
        world.set_stiffness_scale(1.0);
        if (dt > a.collision_time / 5.0)
            d.refusals.push_back(fmt::format(
                "{}: dt = {:.4g} s is more than T_c/5 = {:.4g} s of the stiffest pair ({}, T_c = {:.4g} s at {:g} m/s): "
                "fewer than 5 steps per collision cannot resolve contacts and is unstable "
                "(Cundall-Strack critical step {:.4g} s); use dt <= T_c/30 = {:.4g} s, or --force",
                where, dt, a.collision_time / 5.0, a.stiffest_pair, a.collision_time, s.impact_speed, a.critical_step,
                a.recommended()));
        else if (dt > a.recommended())
            d.warnings.push_back(fmt::format(
                "{}: dt = {:.4g} s exceeds T_c/30 = {:.4g} s of the stiffest pair ({}: T_c = {:.4g} s at an impact speed "
                "of {:g} m/s); the paper finds dt <= T_c/30 needed for accuracy",
                where, dt, a.recommended(), a.stiffest_pair, a.collision_time, s.impact_speed));
        // EPSD's rolling spring and dashpot at large mu_r need a finer step than the normal
        // spring (docs/models.md "Rolling resistance": measured in docs/pile_study.md)
        if (s.world.law.rolling == RollingModel::epsd && dt > a.collision_time / 40.0) {
            double mu_r = 0;
            for (int m = 0; m < world.materials().size(); ++m)
                for (int n = 0; n < world.materials().size(); ++n)
                    mu_r = std::max(mu_r, world.materials().pair(m, n).rolling_friction);
            if (mu_r >= 0.3)
                d.warnings.push_back(fmt::format(
                    "{}: contact.rolling = \"epsd\" with mu_r = {:g} needs dt <= T_c/40 = {:.4g} s (its spring and "
                    "dashpot, explicit, act on the spheres' own inertia from every contact; at T_c/20 a pile "
                    "never came to rest); dt = {:.4g} s",
                    where, mu_r, a.collision_time / 40.0, dt));
        }
    };
    for (const auto& st : s.stages) {
        const double dt = st.dt.value_or(s.world.dt);
        const double scale = st.stiffness_cap && !st.stiffness_ramp ? std::min(1.0, *st.stiffness_cap / max_e) : 1.0;
        check(fmt::format("stage '{}'", st.name), dt, scale);
        d.estimated_steps += static_cast<std::uint64_t>(std::llround(st.duration / dt));
    }
    // per particle: the fields of ParticleStore plus about 8 list entries with their history
    const std::size_t per_particle = 5 * 8 + 8 + 4 + 4 + 8 + 9 * 24 +
                                     (world.integrator().kind() == IntegratorKind::gear5 ? 6 * 24 : 0) + 8 * 28 + 24;
    d.memory_bytes = per_particle * world.particle_count();
    return d;
}

// The damping each material pair gets from its restitution e (docs/models.md "Restitution
// input"), for `check` and run.json; empty when the run reads gamma_n. gamma_n depends on the
// particles of a contact, so it is given for two spheres of the run's smallest and largest
// radius (a sphere and the wall where one material has no density).
struct PairDamping {
    std::string pair, rule;
    double e = 0, alpha = 0;
    double gamma_small = -1, gamma_large = -1;  // 1/s; < 0 where it is not a constant (tsuji)
};

std::vector<PairDamping> pair_damping(const World& world) {
    using R = LawParameters::Restitution;
    const auto& t = world.materials();
    const R rule = t.law_parameters().restitution;
    std::vector<PairDamping> out;
    if (rule == R::none) return out;
    double rmin = 1e300, rmax = 0;
    for (double r : world.particles().radius) {
        rmin = std::min(rmin, r);
        rmax = std::max(rmax, r);
    }
    rmin = world.comm().min(rmin);
    rmax = world.comm().max(rmax);
    const auto gamma_at = [&](const PairParams& p, double rho_a, double rho_b, double r) {
        const double va = 4.0 / 3.0 * M_PI * r * r * r;
        if (rho_a <= 0 && rho_b <= 0) return -1.0;
        const bool wall = rho_a <= 0 || rho_b <= 0;
        const double r_eff = wall ? r : 0.5 * r;
        const double m_eff = wall ? std::max(rho_a, rho_b) * va : rho_a * rho_b * va / (rho_a + rho_b);
        if (rule == R::hooke_scaled) return p.damping_alpha * std::sqrt(4.0 / 3.0 * p.e_eff * r_eff / m_eff);
        if (rule == R::hertz_viscous)
            return p.damping_alpha * std::pow(4.0 / 3.0 * p.e_eff * std::sqrt(r_eff) / m_eff, 0.4);
        return -1.0;
    };
    for (int a = 0; a < t.size(); ++a)
        for (int b = a; b < t.size(); ++b) {
            const auto& p = t.pair(a, b);
            PairDamping pd;
            pd.pair = t[a].def.name + " - " + t[b].def.name;
            pd.rule = rule == R::hooke_scaled    ? "hooke: gamma_n = alpha sqrt(k_n / m_ij), alpha = 2 zeta(e)"
                      : rule == R::hertz_viscous ? fmt::format("hertz: gamma_n = alpha (K / m_ij)^(2/5), alpha = g(e) "
                                                               "v^(1/5) at v = {:g} m/s",
                                                               t.law_parameters().calibration_speed)
                                                 : "tsuji: F_d = -alpha sqrt(m_ij F_e / h) v_n";
            pd.e = p.restitution;
            pd.alpha = p.damping_alpha;
            if (rmax > 0) {
                pd.gamma_small = gamma_at(p, t[a].def.density, t[b].def.density, rmin);
                pd.gamma_large = gamma_at(p, t[a].def.density, t[b].def.density, rmax);
            }
            out.push_back(pd);
        }
    return out;
}

void print_derived(const World& world, const io::Scenario& s, const Derived& d) {
    const auto& p = world.particles();
    double rmin = 1e300, rmax = 0;
    for (double r : p.radius) {
        rmin = std::min(rmin, r);
        rmax = std::max(rmax, r);
    }
    rmin = world.comm().min(rmin);
    rmax = world.comm().max(rmax);
    const std::size_t count = world.particle_count();
    fmt::print("scenario: {}\n", s.file);
    fmt::print("particles: {} (radius {:.4g} .. {:.4g} m), total mass {:.6g} kg\n", count, rmin, rmax, d.total_mass);
    fmt::print("walls: {}\n", world.walls().size());
    fmt::print("contact law: {}; integrator {}\n", describe(s.world.law), to_string(s.world.integrator));
    fmt::print("materials:\n");
    for (int m = 0; m < world.materials().size(); ++m) {
        const auto& mat = world.materials()[m];
        const std::string damping = mat.def.restitution >= 0 ? fmt::format("e = {:g}", mat.def.restitution)
                                                             : fmt::format("gamma_n = {:g} 1/s", mat.def.gamma_n);
        fmt::print("  {}: E = {:.4g} Pa, nu = {:g}, G = {:.4g} Pa, {}, gamma_t = {:g} 1/s, mu = {:g}, "
                   "density = {:g} kg/m^3\n",
                   mat.def.name, mat.def.youngs_modulus, mat.def.poisson_ratio, mat.shear_modulus, damping,
                   mat.def.gamma_t, mat.def.friction, mat.def.density);
    }
    // what the laws beyond the paper read, per pair (the smallest and largest particle's R_ij)
    const auto& law = s.world.law;
    if (law.rolling != RollingModel::none || law.cohesion != CohesionModel::none) {
        fmt::print("{} per pair:\n", law.cohesion == CohesionModel::none ? "rolling resistance"
                                      : law.rolling == RollingModel::none ? "cohesion"
                                                                          : "rolling resistance and cohesion");
        for (int a = 0; a < world.materials().size(); ++a)
            for (int b = a; b < world.materials().size(); ++b) {
                const PairParams& pp = world.materials().pair(a, b);
                std::string line = fmt::format("  {}-{}:", world.materials()[a].def.name, world.materials()[b].def.name);
                if (law.rolling != RollingModel::none) {
                    line += fmt::format(" mu_r = {:g}", pp.rolling_friction);
                    if (law.rolling == RollingModel::epsd) line += fmt::format(", eta_r = {:g}", pp.rolling_damping);
                }
                if (law.cohesion != CohesionModel::none) {
                    const double r = 0.5 * rmin, big = 0.5 * rmax;  // R_ij of like spheres
                    const bool jkr = law.cohesion == CohesionModel::jkr;
                    const auto pulloff = [&](double rr) {
                        return jkr ? JkrNormal::pulloff_force(pp, rr) : DmtNormal::pulloff_force(pp, rr);
                    };
                    line += fmt::format("{} surface energy {:g} J/m^2, pull-off force {:.4g} .. {:.4g} N",
                                        law.rolling != RollingModel::none ? "," : "", pp.surface_energy, pulloff(r),
                                        pulloff(big));
                    if (jkr)
                        line += fmt::format(", pull-off separation {:.4g} .. {:.4g} m", JkrNormal::pulloff_separation(pp, r),
                                            JkrNormal::pulloff_separation(pp, big));
                }
                fmt::print("{}\n", line);
            }
    }
    if (const auto damping = pair_damping(world); !damping.empty()) {
        fmt::print("normal damping from restitution ({}):\n", damping.front().rule);
        for (const auto& pd : damping)
            fmt::print("  {}: e = {:g}, alpha = {:.6g}{}\n", pd.pair, pd.e, pd.alpha,
                       pd.gamma_small >= 0 ? fmt::format(", gamma_n = {:.6g} 1/s (radius {:.4g} m) .. {:.6g} 1/s "
                                                         "(radius {:.4g} m)",
                                                         pd.gamma_small, *std::min_element(p.radius.begin(), p.radius.end()),
                                                         pd.gamma_large, *std::max_element(p.radius.begin(), p.radius.end()))
                                           : "");
    }
    fmt::print("stiffest pair: {}: T_c = {:.4g} s at {:g} m/s, Cundall-Strack critical step {:.4g} s, "
               "Rayleigh step {:.4g} s\n",
               d.advice.stiffest_pair, d.advice.collision_time, s.impact_speed, d.advice.critical_step,
               d.advice.rayleigh_step);
    fmt::print("dt = {:.4g} s ({:.1f} steps per T_c; T_c/30 = {:.4g} s)\n", d.dt, d.advice.collision_time / d.dt,
               d.advice.recommended());
    fmt::print("stages:\n");
    for (const auto& st : s.stages)
        fmt::print("  {}: up to {:g} s at dt = {:.4g} s{}{}{}\n", st.name, st.duration, st.dt.value_or(d.dt),
                   st.drag > 0 ? fmt::format(", drag {:g} 1/s", st.drag) : "",
                   st.stiffness_cap ? fmt::format(", stiffness capped at E = {:.3g} Pa", *st.stiffness_cap) : "",
                   st.stiffness_ramp ? ", stiffness ramped" : "");
    fmt::print("estimated steps: {} ({:.3g} particle-steps), memory about {:.1f} MB\n", d.estimated_steps,
               static_cast<double>(d.estimated_steps) * static_cast<double>(count),
               static_cast<double>(d.memory_bytes) / 1e6);
}

toml::table derived_table(const World& world, const Derived& d) {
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
};

Spread spread_of(const World& world) {
    Spread s;
    s.particles = world.particle_count();
    s.ranks = world.comm().size();
    s.imbalance = world.imbalance();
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
    const double peak = peak_memory_bytes();  // this (the root) rank's
    toml::table perf{{"steps", static_cast<std::int64_t>(world.step_count())},
                     {"threads", world.config().threads},
                     {"wall_time_s", wall_seconds},
                     {"particle_steps_per_s", wall_seconds > 0 ? psteps / wall_seconds : 0.0},
                     {"neighbor_list_builds", static_cast<std::int64_t>(world.neighbor_search().builds())},
                     {"peak_memory_bytes", peak},
                     {"peak_memory_per_particle_bytes",
                      peak / static_cast<double>(std::max<std::size_t>(world.particles().owned, 1))},
                     {"ranks", spread.ranks},
                     {"decomposition", spread.decomposition},
                     {"load_imbalance", spread.imbalance},
                     {"ghosts", static_cast<std::int64_t>(spread.ghosts)},
                     {"halo_time_s", world.halo_seconds()},
                     {"rebuild_time_s", world.rebuild_seconds()}};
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
                std::function<void()> checkpoint)
        : out_(out), progress_(progress), runner_(runner), options_(options), checkpoint_(std::move(checkpoint)) {}
    void stage_begin(const World& world, std::size_t, const StageSpec& st) override {
        stage_ = st.name;
        out_.stage_begin(const_cast<World&>(world), st.name, st.output_interval);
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
        if (options_.kill_at_step && step == options_.kill_at_step) std::_Exit(137);  // as if SIGKILLed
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
        if (comm.distributed()) return (step & 15) != 0 || !comm.any(g_stop_signal.load() != 0);
        return g_stop_signal.load() == 0;
    }

private:
    io::RunOutput& out_;
    Progress& progress_;
    const StageRunner& runner_;
    const RunOptions& options_;
    std::function<void()> checkpoint_;
    std::string stage_;
    std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

struct Prepared {
    io::Scenario scenario;
    std::unique_ptr<World> world;
    Derived derived;
};

// Loads, validates and derives; prints the error and returns nullopt on bad input.
std::optional<Prepared> prepare(const RunOptions& o) {
    try {
        Prepared p;
        // under mpirun every rank reads the scenario and keeps its share of the bed
        p.scenario = io::load_scenario(o.scenario, o.overrides, Comm::world());
        p.scenario.world.threads = o.threads > 0 ? o.threads : 1;
        p.world = io::build_world(p.scenario);
        if (p.scenario.dt_fraction) {
            const auto a = advise_time_step(*p.world, p.scenario.impact_speed);
            p.scenario.world.dt = a.collision_time / *p.scenario.dt_fraction;
            p.world->set_dt(p.scenario.world.dt);
        }
        p.derived = derive(*p.world, p.scenario);
        // the world holds the particles now: drop the scenario's definitions (88 bytes each)
        std::vector<ParticleDef>().swap(p.scenario.particles);
        std::vector<bool>().swap(p.scenario.overlap_allowed);
        // the ranks' sub-boxes and the periodic images, so that `check` and the run refuse a
        // layer or period too thin for the ghost reach here (exit 2), not at the first step
        p.world->decompose();
        return p;
    } catch (const io::ScenarioError& e) {
        eprint( "demmat: error: {}\n", e.what());
    } catch (const std::exception& e) {
        eprint( "demmat: error: {}: {}\n", o.scenario, e.what());
    }
    return std::nullopt;
}

}  // namespace

int check_scenario(const RunOptions& o) {
    auto p = prepare(o);
    if (!p) return 2;
    print_derived(*p->world, p->scenario, p->derived);
    for (const auto& w : p->derived.warnings) fmt::print("warning: {}\n", w);
    for (const auto& r : p->derived.refusals) fmt::print("error: {}\n", r);
    if (!p->derived.refusals.empty() && !o.force) return 2;
    fmt::print("ok\n");
    return 0;
}

namespace {

// Creates and locks OUTDIR (the root rank's part of taking it); 0, or the exit code after the
// message.
int take_output_dir(const RunOptions&, const std::string& dir, bool, std::optional<OutputDirLock>& lock) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) {
        eprint("demmat: error: cannot create the output directory {}: {}\n", dir, ec.message());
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
            eprint("demmat: error: {}\n", lock_error);
        else
            eprint("demmat: error: the output directory {} is in use by {}; wait for that run to end, "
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
        eprint("demmat: error: {} holds an unfinished run (it has a checkpoint): continue it with "
               "`demmat resume {}`, or pass --overwrite to replace it\n", dir, dir);
        return 2;
    }
    if (previous != PreviousRun::none) {
        try {
            const std::size_t n = remove_run_files(dir);
            if (!o.quiet)
                fmt::print("note: replacing the {} run in {} ({} files removed)\n",
                           previous == PreviousRun::unfinished ? "unfinished" : "earlier", dir, n);
        } catch (const std::exception& e) {
            eprint("demmat: error: {}\n", e.what());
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
    for (const auto& w : p->derived.warnings) eprint( "warning: {}\n", w);
    if (!p->derived.refusals.empty()) {
        for (const auto& r : p->derived.refusals) eprint( "{}: {}\n", o.force ? "warning" : "demmat: error", r);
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
            eprint("demmat: error: cannot continue from {}: {}; {} is unchanged\n", o.restart, failure, dir);
            return 2;
        }
    } else {
        std::string verdict = std::to_string(speaks() ? clear_previous_run(o, dir) : 0);
        comm.broadcast(verdict);
        if (std::stoi(verdict) != 0) return std::stoi(verdict);
    }

    if (!o.quiet)
        fmt::print("demmat {}: {} particles, {} walls, dt = {:.4g} s, {} stages, {} thread{}, output in {}\n",
                   DEMMAT_VERSION, world.particle_count(), world.walls().size(), world.dt(), s.stages.size(),
                   s.world.threads, s.world.threads > 1 ? "s" : "", dir);
    if (!o.quiet && comm.distributed())
        fmt::print("distributed over {} ranks of {} thread{} each (MPI): {}\n", comm.size(), s.world.threads,
                   s.world.threads > 1 ? "s" : "",
                   world.halo() ? world.halo()->decomposition().describe() : std::string("decomposed at the first step"));
    if (!o.quiet && s.world.threads > 1 && world.particles().size() < kParallelMinimum)
        fmt::print("note: below {} particles the steps run on one thread (a second one costs more than it saves)\n",
                   kParallelMinimum);

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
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
            eprint( "demmat: error: could not record the run's end in {}: {}\n", dir, e.what());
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
            if (!o.quiet) fmt::print("continuing from {} at step {}, t = {:.6g} s\n", o.restart, world.step_count(), world.time());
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
        Progress progress(o.quiet, world.step_count());
        RunObserver observer(*out, progress, runner, o, checkpoint);
        try {
            records = runner.run(observer);
        } catch (const SimulationUnstable& e) {  // on every rank alike (World::check_stability)
            progress.done();
            spread = spread_of(world);
            // the last complete frame and the last good checkpoint stay; nothing non-finite is written
            record_end("unstable", e.what());
            eprint( "demmat: error: {}\n", e.what());
            return 3;
        }
        progress.done();
        // a signal to mpirun reaches every rank, but not at one step: the largest any rank saw
        const int sig = comm.distributed() ? static_cast<int>(comm.max(static_cast<double>(g_stop_signal.load())))
                                           : g_stop_signal.load();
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
            fmt::print("      {}: load imbalance {:.3f} (most / least particles a rank), {} ghosts\n",
                       spread.decomposition, spread.imbalance, spread.ghosts);
        if (!o.quiet) {
            fmt::print("done: {} steps, t = {:.6g} s in {:.2f} s wall time, {:.3g} particle-steps/s ({:.3g} us per "
                       "particle-step)\n",
                       world.step_count(), world.time(), wall, psteps / wall, 1e6 * wall / psteps);
            fmt::print("      {} contacts at the end, largest overlap {:.3g} of a radius, {} neighbour-list builds, "
                       "{} frames, {} series rows, peak memory {:.1f} MB\n",
                       world.contact_stats().contacts(), world.contact_stats().max_overlap_ratio,
                       world.neighbor_search().builds(), out->frames(), out->series_rows(), peak_memory_bytes() / 1e6);
            for (const auto& r : records)
                fmt::print("      stage {}: {:.6g} .. {:.6g} s, {} steps in {:.2f} s ({:.3g} us per particle-step), "
                           "ended by {}\n",
                           r.name, r.start, r.end, r.steps, r.wall_seconds,
                           1e6 * r.wall_seconds / std::max(1.0, static_cast<double>(r.steps) *
                                                                    static_cast<double>(count)),
                           r.reason);
        }
        if (sig)
            eprint( "demmat: stopped by signal {} at t = {:.6g} s; outputs are complete up to there. "
                               "Continue with: demmat resume {}\n", sig, world.time(), dir);
    } catch (const std::exception& e) {
        // distributed, the other ranks may be waiting in an exchange: stop them all
        if (comm.distributed()) {
            record_end("failed", e.what());
            fail_alone(e.what(), 1);
        }
        eprint("demmat: error: {}\n", e.what());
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

int resume_run(const std::string& dir, RunOptions o) {
    ResumeInfo info;
    try {
        info = read_resume_file(dir);
    } catch (const std::exception& e) {
        eprint( "demmat: error: cannot read how the run in {} was started: {}\n", dir, e.what());
        return 2;
    }
    o.scenario = info.scenario;
    o.overrides = info.overrides;
    if (o.threads == 0) {
        o.threads = info.threads;
    } else if (o.threads != info.threads) {
        eprint( "warning: the run was started with {} thread{} and continues with {}: the result is "
                           "correct but no longer bitwise the same as an uninterrupted run's (the force sums are "
                           "made in another order)\n", info.threads, info.threads > 1 ? "s" : "", o.threads);
    }
    o.output_dir = dir;
    o.restart = (fs::path(dir) / "checkpoint.bin").string();
    if (!fs::exists(o.restart)) {
        eprint( "demmat: error: {}: no checkpoint to continue from (the run finished, or never wrote one)\n",
                   o.restart);
        return 2;
    }
    return execute(o, "resume", std::move(info.attempts));
}

}  // namespace demmat::app
