#include "demmat/sim/world.hpp"

// The world's construction, its settings and the step loop (section 3.3); the particle set's
// changes are in world_particles.cpp, the stability check in world_stability.cpp, checkpoints in
// world_checkpoint.cpp, and the distribution over ranks in parallel/domain_exchange.cpp.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "demmat/sim/force_pass.hpp"
#include "demmat/sim/observables.hpp"
#include "demmat/sim/step_passes.hpp"

namespace demmat {

namespace {

DistributionSettings distribution_settings(const WorldConfig& c) {
    return {c.comm,      c.periodic,  c.domain_min,       c.domain_max,      c.rank_grid,
            c.reach_min, c.reach_max, c.balance_interval, c.balance_threshold};
}

}  // namespace

World::World(const WorldConfig& config)
    : config_(config),
      integrator_(make_integrator(config.integrator)),
      scratch_(std::make_unique<ContactPassScratch>()),
      exchange_(distribution_settings(config)) {
    if (!(config_.dt > 0) || !std::isfinite(config_.dt))
        throw std::invalid_argument(fmt::format("time step dt must be a positive number of s, got {}", config_.dt));
    if (!is_finite(config_.gravity)) throw std::invalid_argument("gravity must be finite");
    if (config_.threads < 1) throw std::invalid_argument("threads must be >= 1");
    if (auto err = validate(config_.law); !err.empty()) throw std::invalid_argument(err);
    if (config_.energy_budget)
        if (auto err = energy_budget_refusal(config_.law); !err.empty()) throw std::invalid_argument(err);
    materials_.set_law_parameters(law_parameters(config_.law));  // the law's numbers, once per run
    with_law(config_.law, [&](auto law) { search_.set_history_width(decltype(law)::history_width); });
    if (norm2(config_.gravity) > 0) {
        auto g = std::make_unique<Gravity>(config_.gravity);
        gravity_ = g.get();
        body_forces_.push_back(std::move(g));
    }
    integrator_->prepare(particles_);
    integrator_->set_threads(config_.threads);
    search_.set_threads(config_.threads);
}

// here, where the force pass's scratch is a complete type
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;
World::~World() = default;

std::size_t World::add_wall(const WallDef& def) {
    if (def.material < 0 || def.material >= materials_.size())
        throw std::invalid_argument(fmt::format("wall '{}': material index {} is not defined", def.name, def.material));
    walls_.emplace_back(def);
    walls_.back().move_to(time_);
    state_changed();
    return walls_.size() - 1;
}

void World::add_body_force(std::unique_ptr<BodyForce> force) { body_forces_.push_back(std::move(force)); }

void World::set_drag(double rate) {
    if (!(rate >= 0) || !std::isfinite(rate))
        throw std::invalid_argument(fmt::format("background drag must be >= 0 1/s, got {}", rate));
    if (!drag_) {
        auto d = std::make_unique<BackgroundDrag>(rate);
        drag_ = d.get();
        body_forces_.push_back(std::move(d));
    }
    drag_->set_rate(rate);
}

// Before the first step every rank holds the whole world (each built it): no sum then.
std::size_t World::particle_count() const {
    return config_.comm.distributed()
               ? static_cast<std::size_t>(config_.comm.sum(std::uint64_t{particles_.owned}))
               : particles_.owned;
}

double World::imbalance() const { return exchange_.imbalance(particles_.owned); }

void World::refresh_lists(std::optional<double> owned_move2) {
    if (exchange_.active()) exchange_.before_forces(particles_, search_, walls_, config_.skin, owned_move2);
    else search_.update(particles_, walls_, owned_move2);
}

// The force pass's sums that the ranks add up: the contact counts, the dissipation rates, each
// wall's force and torque, in one array for one collective.
std::vector<double> World::contact_sums() const {
    std::vector<double> v{static_cast<double>(stats_.pair_contacts), static_cast<double>(stats_.wall_contacts),
                          static_cast<double>(stats_.sliding), stats_.power.normal_damping,
                          stats_.power.tangential_damping, stats_.power.friction, stats_.power.rolling,
                          stats_.power.wall, stats_.power.stiffening};
    for (const auto& w : walls_)
        for (const Vec3& f : {w.force, w.torque}) v.insert(v.end(), {f.x, f.y, f.z});
    return v;
}

void World::take_contact_sums(const std::vector<double>& v) {
    stats_.pair_contacts = static_cast<std::size_t>(v[0]);
    stats_.wall_contacts = static_cast<std::size_t>(v[1]);
    stats_.sliding = static_cast<std::size_t>(v[2]);
    stats_.power = {v[3], v[4], v[5], v[6], v[7], v[8]};
    std::size_t k = 9;
    for (auto& w : walls_) {
        w.force = {v[k], v[k + 1], v[k + 2]};
        w.torque = {v[k + 3], v[k + 4], v[k + 5]};
        k += 6;
    }
}

void World::state_changed() {
    ready_ = false;
    search_.invalidate();
}

void World::set_dt(double dt) {
    if (!(dt > 0) || !std::isfinite(dt))
        throw std::invalid_argument(fmt::format("time step dt must be a positive number of s, got {}", dt));
    if (dt == config_.dt) return;
    if (ready_) integrator_->change_time_step(particles_, config_.dt, dt);
    config_.dt = dt;
    time_origin_ = time_;
    origin_step_ = steps_;
}

std::string World::pair_kernel() const { return scalar_kernel_reason().empty() ? pair_tile_target() : "scalar"; }

std::string World::scalar_kernel_reason() const {
    bool tiled = false;
    with_law(config_.law, [&](auto law) { tiled = kTiledLaw<decltype(law)>; });
    if (!tiled)
        return fmt::format("the vectorised kernel covers Hertz with viscous damping and the Kohring-Mindlin spring "
                           "(either sliding rule, any normal force, lever arm or k_t), not this law ({})",
                           describe(config_.law));
    if (config_.energy_budget) return "the energy budget is measured (output.energy_budget), which the kernel does not do";
    if (!config_.vectorised_kernel) return "the scalar loop was asked for (--scalar-kernel)";
    return {};
}

void World::set_material(int i, const MaterialDef& def) {
    materials_.replace(i, def);
    materials_replaced_ = true;
}

void World::decompose() {
    // an empty world (one that is poured into) waits for its first particles to fix the skin;
    // distributed, from the whole bed's smallest (every rank's share is another)
    if (config_.skin < 0) {
        double rmin = particles_.radius.empty() ? HUGE_VAL
                                                : *std::min_element(particles_.radius.begin(), particles_.radius.end());
        if (config_.comm.distributed()) rmin = config_.comm.min(rmin);
        if (rmin < HUGE_VAL) config_.skin = 0.3 * rmin;
    }
    if (config_.skin >= 0 && search_.skin() != config_.skin) search_.set_skin(config_.skin);
    if (exchange_.active() || !exchange_.needed() || config_.skin < 0) return;
    // ids poured in later are given from the whole bed's highest
    if (config_.comm.distributed())
        next_id_ = static_cast<ParticleId>(config_.comm.max(static_cast<std::uint64_t>(next_id_)));
    exchange_.decompose(particles_, search_, walls_, config_.skin);
}

void World::ensure_ready() {
    if (ready_ && (exchange_.active() || !exchange_.needed())) return;
    decompose();
    if (ready_) return;
    integrator_->prepare(particles_);
    if (integrator_->needs_initial_forces()) {
        evaluate_forces(time_, 0.0);
        update_accelerations(particles_, config_.threads);
    }
    ready_ = true;
}

void World::update_contact_reach() {
    with_law(config_.law, [&](auto law) {
        // JKR contacts outlast touching: the lists must reach the largest pull-off separation,
        // 3/4 (pi^2 w^2 R / E*^2)^(1/3) <= k R_max^(1/3) (R_ij <= R_max; k the largest over
        // the material pairs, read now: a stiffness ramp changes E*)
        using Law = decltype(law);
        if constexpr (Law::outlasts_touching) {
            double k = 0;
            for (int a = 0; a < materials_.size(); ++a)
                for (int b = 0; b < materials_.size(); ++b)
                    k = std::max(k, Law::normal_model::pulloff_separation(materials_.pair(a, b), 1.0));
            search_.set_contact_reach_coefficient(k);
        }
    });
}

void World::evaluate_forces(double t, double history_dt, bool body_forces, std::optional<double> owned_move2) {
    for (auto& w : walls_) {
        w.move_to(t);
        w.force = w.torque = Vec3{};
    }
    update_contact_reach();
    refresh_lists(owned_move2);
    stats_ = force_pass(config_.law, {particles_, materials_, search_, walls_, history_dt, config_.threads, *scratch_,
                                      config_.energy_budget, config_.vectorised_kernel});
    local_max_overlap_ratio_ = stats_.max_overlap_ratio;
    if (exchange_.active()) {
        std::vector<double> sums = config_.comm.distributed() ? contact_sums() : std::vector<double>{};
        exchange_.after_forces(particles_, sums, stats_.max_overlap_ratio);
        if (config_.comm.distributed()) take_contact_sums(sums);
    }
    if (!body_forces) return;
    for_each_block(config_.threads, particles_.owned, [&](std::size_t begin, std::size_t end) {
        for (const auto& f : body_forces_) f->apply(particles_, t, begin, end);
    });
}

void World::step() {
    ensure_ready();
    if (config_.sort_interval > 0 && steps_ > 0 && steps_ % config_.sort_interval == 0) sort_spatially();
    exchange_.at_balance_cadence(steps_, particles_, search_, walls_, config_.skin);
    const double dt = config_.dt;
    StepPasses passes(search_, body_forces_, block_count(config_.threads, particles_.owned),
                      search_.tracks(particles_), !integrator_->corrects_positions(), block_moves_, block_finite_);
    integrator_->begin_step(particles_, dt, &passes);
    const double force_time = time_ + integrator_->force_time_fraction() * dt;
    passes.set_force_time(force_time);
    evaluate_forces(force_time, dt, false, passes.largest_move2());  // the body forces come in end_step
    const ContactPower& power = stats_.power;  // the rates at the force time, over this step
    budget_.normal_damping += power.normal_damping * dt;
    budget_.tangential_damping += power.tangential_damping * dt;
    budget_.friction += power.friction * dt;
    budget_.rolling += power.rolling * dt;
    budget_.wall_work += power.wall * dt;
    budget_.stiffening += power.stiffening * dt;
    integrator_->end_step(particles_, dt, &passes);
    ++steps_;
    // from the step count, not summed step by step: t = 0.4 is 0.4 after 40000 steps of 1e-5 s
    // (a running sum drifts to 0.40000000000025926 and more over a long run)
    time_ = time_origin_ + static_cast<double>(steps_ - origin_step_) * dt;
    for (auto& w : walls_) w.move_to(time_);
    check_stability(passes.state_finite());
    remove_escaped();
}

void World::run(std::uint64_t steps) {
    for (std::uint64_t s = 0; s < steps; ++s) step();
}

EnergyReport World::energies() {
    ensure_ready();
    EnergyReport e;
    const MotionSums motion = motion_sums(particles_);  // the observables' pass, this rank's share
    e.kinetic = motion.kinetic;
    e.rotational = motion.rotational;
    for (const auto& f : body_forces_) e.gravitational += f->potential_energy(particles_);
    refresh_lists();
    const StoredEnergy stored = stored_energies(config_.law, particles_, materials_, search_, walls_);
    e.elastic = stored.normal;
    e.tangential_spring = stored.tangential;
    e.rolling_spring = stored.rolling;
    if (config_.comm.distributed()) {
        std::vector<double> v{e.kinetic, e.rotational, e.gravitational, e.elastic, e.tangential_spring, e.rolling_spring};
        config_.comm.sum(v);
        e = {v[0], v[1], v[2], v[3], v[4], v[5]};
    }
    return e;
}

double World::energy_balance() {
    const EnergyReport e = energies();
    return e.total() + e.tangential_spring + e.rolling_spring + budget_.dissipated() - budget_.wall_work -
           budget_.stiffening;
}

}  // namespace demmat
