#include "demmat/sim/world.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <fmt/format.h>

#include "demmat/neighbor/spatial_order.hpp"
#include "demmat/sim/force_pass.hpp"
#include "demmat/sim/observables.hpp"
#include "demmat/sim/time_step.hpp"

namespace demmat {

namespace {

DistributionSettings distribution_settings(const WorldConfig& c) {
    return {c.comm,     c.periodic,  c.domain_min,       c.domain_max,       c.rank_grid,
            c.reach_min, c.reach_max, c.balance_interval, c.balance_threshold};
}

// Whether slots [begin, end) have finite positions, or velocities and spins (the stability
// check's scans).
bool positions_are_finite(const ParticleStore& p, std::size_t begin, std::size_t end) {
    return all_finite(components(p.position.data()), 3 * begin, 3 * end);
}
bool velocities_are_finite(const ParticleStore& p, std::size_t begin, std::size_t end) {
    return all_finite(components(p.velocity.data()), 3 * begin, 3 * end) &&
           all_finite(components(p.angular_velocity.data()), 3 * begin, 3 * end);
}

// The larger of a and b, NaN if either is (std::max drops a NaN in its first argument): a
// non-number move must reach the skin rule, which then rebuilds.
double nan_keeping_max(double a, double b) {
    return a != a || b != b ? std::numeric_limits<double>::quiet_NaN() : std::max(a, b);
}

// The world's per-particle work of a step that rides in the integrator's two passes
// (StepBlockHooks) instead of passes of its own, each chunk while its data are in the cache:
// after the predictor, the largest move since the list build (the skin rule's scan); before the
// corrector, the body forces (the contact forces are complete by then, so each particle gets its
// forces added in the same order as in a pass of their own); whether the state is finite (the
// stability check's scan), each array where it was last written: the positions after the
// predictor of a scheme whose corrector leaves them (velocity Verlet), where the drift has just
// written them, else after the corrector, with the velocities (at 10^6 particles the positions'
// scan after the corrector read them back from memory: 3.5 % of a step). Each block keeps its
// own entries.
class StepPasses final : public StepBlockHooks {
public:
    StepPasses(const NeighborSearch& search, const std::vector<std::unique_ptr<BodyForce>>& body_forces,
               std::size_t blocks, bool measure_moves, bool positions_final_after_predict,
               std::vector<double>& moves, std::vector<char>& finite)
        : search_(search), body_forces_(body_forces), measure_moves_(measure_moves),
          positions_final_after_predict_(positions_final_after_predict), moves_(moves), finite_(finite) {
        moves_.assign(blocks, 0.0);
        finite_.assign(blocks, 1);
    }
    void set_force_time(double t) { force_time_ = t; }

    void after_predict(ParticleStore& p, std::size_t block, std::size_t begin, std::size_t end) override {
        if (positions_final_after_predict_ && !positions_are_finite(p, begin, end)) finite_[block] = 0;
        if (!measure_moves_) return;
        moves_[block] = nan_keeping_max(moves_[block], search_.largest_move2(p, begin, end));
    }
    void before_correct(ParticleStore& p, std::size_t, std::size_t begin, std::size_t end) override {
        for (const auto& f : body_forces_) f->apply(p, force_time_, begin, end);
    }
    void after_correct(ParticleStore& p, std::size_t block, std::size_t begin, std::size_t end) override {
        const bool finite = velocities_are_finite(p, begin, end) &&
                            (positions_final_after_predict_ || positions_are_finite(p, begin, end));
        if (!finite) finite_[block] = 0;
    }

    // the largest squared move of the owned particles (NaN if one was not a number), if measured
    std::optional<double> largest_move2() const {
        if (!measure_moves_) return std::nullopt;
        return std::accumulate(moves_.begin(), moves_.end(), 0.0, nan_keeping_max);
    }
    bool state_finite() const {
        return std::all_of(finite_.begin(), finite_.end(), [](char f) { return f != 0; });
    }

private:
    const NeighborSearch& search_;
    const std::vector<std::unique_ptr<BodyForce>>& body_forces_;
    bool measure_moves_;
    bool positions_final_after_predict_;
    double force_time_ = 0;
    std::vector<double>& moves_;
    std::vector<char>& finite_;
};

}  // namespace

World::World(const WorldConfig& config)
    : config_(config), integrator_(make_integrator(config.integrator)), exchange_(distribution_settings(config)) {
    if (!(config_.dt > 0) || !std::isfinite(config_.dt))
        throw std::invalid_argument(fmt::format("time step dt must be a positive number of s, got {}", config_.dt));
    if (!is_finite(config_.gravity)) throw std::invalid_argument("gravity must be finite");
    if (config_.threads < 1) throw std::invalid_argument("threads must be >= 1");
    if (auto err = validate(config_.law); !err.empty()) throw std::invalid_argument(err);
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

double World::checked_mass(const ParticleDef& def) const {
    if (def.material < 0 || def.material >= materials_.size())
        throw std::invalid_argument(fmt::format("particle: material index {} is not defined", def.material));
    if (!(def.radius > 0) || !std::isfinite(def.radius))
        throw std::invalid_argument(fmt::format("particle: radius must be a positive number of m, got {}", def.radius));
    if (!is_finite(def.position) || !is_finite(def.velocity) || !is_finite(def.angular_velocity))
        throw std::invalid_argument("particle: position and velocities must be finite");
    if (def.mass > 0) return def.mass;
    const double rho = materials_[def.material].def.density;
    if (!(rho > 0))
        throw std::invalid_argument(fmt::format("particle: material '{}' has no density and the particle no mass",
                                                materials_[def.material].def.name));
    return rho * 4.0 / 3.0 * M_PI * def.radius * def.radius * def.radius;
}

ParticleId World::add_particle(const ParticleDef& def) {
    const double mass = checked_mass(def);
    if (exchange_.active() && config_.comm.distributed())
        throw std::invalid_argument("particle: adding particles to a running distributed world is collective: use insert_particles");
    exchange_.before_particles_change(particles_, search_);
    const ParticleId pid = def.id >= 0 ? def.id : next_id_;
    // ids at or above next_id_ are unused: files that number their particles in order are read in
    // linear time, and only an id below the highest so far is searched for
    if (pid < next_id_ && find(pid) >= 0) throw std::invalid_argument(fmt::format("particle: id {} is already used", pid));
    next_id_ = std::max(next_id_, pid + 1);
    particles_.append(pid, def.radius, mass, def.material, def.position, def.velocity, def.angular_velocity);
    state_changed();
    return pid;
}

void World::add_particles(const std::vector<ParticleDef>& defs) {
    if (exchange_.active() && config_.comm.distributed() && !defs.empty())
        throw std::invalid_argument(
            "particle: adding particles to a running distributed world is collective: use insert_particles");
    append_particles(defs);
}

void World::append_particles(const std::vector<ParticleDef>& defs) {
    std::vector<double> mass(defs.size());
    std::vector<ParticleId> ids(defs.size());
    ParticleId next = next_id_;
    for (std::size_t k = 0; k < defs.size(); ++k) {
        mass[k] = checked_mass(defs[k]);
        ids[k] = take_id(defs[k], next);
    }
    // a repeated id, among the new ones or with one already here: sorted, equal ids are adjacent
    std::vector<ParticleId> all(particles_.id.begin(), particles_.id.end());
    all.insert(all.end(), ids.begin(), ids.end());
    std::sort(all.begin(), all.end());
    if (const auto twin = std::adjacent_find(all.begin(), all.end()); twin != all.end())
        throw std::invalid_argument(fmt::format("particle: id {} is used more than once", *twin));
    all = {};
    exchange_.before_particles_change(particles_, search_);
    particles_.reserve(particles_.size() + defs.size());
    for (std::size_t k = 0; k < defs.size(); ++k) {
        const ParticleDef& d = defs[k];
        particles_.append(ids[k], d.radius, mass[k], d.material, d.position, d.velocity, d.angular_velocity);
    }
    next_id_ = next;
    // the integrator prepares the new ones (Gear's derivatives at zero); a pour's spheres join
    // the valid lists where they can (NeighborSearch::append), else the next step rebuilds them
    ready_ = false;
    if (exchange_.active() || !search_.append(particles_, walls_)) search_.invalidate();
}

void World::insert_particles(const std::vector<ParticleDef>& defs) {
    const Comm& comm = config_.comm;
    if (!comm.distributed()) {
        add_particles(defs);
    } else {
        // every rank the same list: the ids of the whole list (next_id_ is the same on every
        // rank), this rank's every size-th definition; the ghosts go on every rank alike, so the
        // next step rebuilds everywhere and its exchange takes the new ones home
        std::vector<ParticleDef> share;
        ParticleId next = next_id_;
        for (std::size_t k = 0; k < defs.size(); ++k) {
            ParticleDef d = defs[k];
            d.id = take_id(d, next);
            if (k % static_cast<std::size_t>(comm.size()) == static_cast<std::size_t>(comm.rank())) share.push_back(d);
        }
        exchange_.before_particles_change(particles_, search_);
        append_particles(share);
        next_id_ = next;
    }
    inserted_ += defs.size();
    for (const auto& d : defs) inserted_mass_ += checked_mass(d);  // every rank sees every definition
}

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

std::ptrdiff_t World::find(ParticleId pid) const {
    const auto end = particles_.id.begin() + static_cast<std::ptrdiff_t>(particles_.owned);
    const auto it = std::find(particles_.id.begin(), end, pid);
    return it == end ? -1 : it - particles_.id.begin();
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
    stats_ = force_pass(config_.law, {particles_, materials_, search_, walls_, history_dt, config_.threads, scratch_,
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

void World::remove_escaped() {
    Vec3 lo = config_.domain_min, hi = config_.domain_max;
    if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z)) return;
    // along a periodic axis the domain is the period, which nothing leaves
    if (config_.periodic[0]) lo.x = -HUGE_VAL, hi.x = HUGE_VAL;
    if (config_.periodic[1]) lo.y = -HUGE_VAL, hi.y = HUGE_VAL;
    if (config_.periodic[2]) lo.z = -HUGE_VAL, hi.z = HUGE_VAL;
    const ParticleStore& p = particles_;
    const Comm& comm = config_.comm;
    const auto outside = [&](std::size_t i) {
        const Vec3& x = p.position[i];
        return x.x < lo.x || x.y < lo.y || x.z < lo.z || x.x > hi.x || x.y > hi.y || x.z > hi.z;
    };
    // every step: scanned by all threads, each over its own block; collected only when one left
    const bool any = !all_indices(config_.threads, p.owned, [&](std::size_t i) { return !outside(i); });
    if (!comm.any(any)) return;
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < p.owned; ++i)
        if (outside(i)) out.push_back(i);
    const std::uint64_t leaving = comm.sum(std::uint64_t{out.size()});
    if (config_.stop_on_leaving) {
        // named by the lowest rank that has one, the same message on every rank
        std::string message;
        if (!out.empty()) {
            const auto i = out.front();
            message = fmt::format(
                "at step {} (t = {:.6g} s): particle id {} left the domain at ({:.6g}, {:.6g}, {:.6g}) with velocity "
                "({:.4g}, {:.4g}, {:.4g}) m/s ({} particle(s) left this step)",
                steps_, time_, p.id[i], p.position[i].x, p.position[i].y, p.position[i].z, p.velocity[i].x,
                p.velocity[i].y, p.velocity[i].z, leaving);
        }
        comm.broadcast(message, comm.first_with(!out.empty()));
        throw SimulationUnstable(message);
    }
    removed_ += leaving;
    double mass = 0;
    for (std::size_t i : out) mass += p.mass[i];
    removed_mass_ += comm.sum(mass);
    remove_slots(std::move(out));
}

void World::restore_histories(const Histories& histories, bool require_all) {
    if (!exchange_.active()) search_.update(particles_, walls_);
    demmat::restore_histories(particles_, search_, histories, require_all);
}

void World::remove_slots(std::vector<std::size_t> slots) {
    std::sort(slots.begin(), slots.end(), std::greater<>());
    if (exchange_.active()) {  // the histories wait for the next (collective) rebuild
        exchange_.before_particles_change(particles_, search_);
        for (std::size_t i : slots) particles_.swap_remove(i);
        search_.discard();
        return;
    }
    const auto histories = collect_histories();  // by global ids, which survive the change of slots
    for (std::size_t i : slots) particles_.swap_remove(i);
    search_.invalidate();
    restore_histories(histories, false);
}

// Cell order makes a particle's list partners, which sit in the 27 cells around it, close in
// memory, and keeps the force threads' scratch bands narrow. The order depends only on the
// current state (positions, radii, skin), never on when the lists were last built, so a run
// restarted from a checkpoint sorts exactly as the uninterrupted run did. Nor does what the lists
// hold change a force: they hold every pair within reach, whichever other pairs they hold, and a
// row's pairs are in partner order; so lists moved with the particles at a sort and lists built
// afresh (in a restarted run) give the same bits.
void World::sort_spatially() {
    // with ghosts: the owned particles are sorted, and the ghosts made again (the same steps on
    // every rank, so a distributed run rebuilds together)
    exchange_.before_particles_change(particles_, search_);
    const std::size_t n = particles_.size();
    if (n < 2) return;
    double max_radius = 0;
    for (double r : particles_.radius) max_radius = std::max(max_radius, r);
    sort_grid_.build(particles_.position, n, 2.0 * max_radius + config_.skin);
    std::vector<std::size_t> order = spatial_order(sort_grid_, n);
    bool sorted = true;
    for (std::size_t k = 0; k < n && sorted; ++k) sorted = order[k] == k;
    if (sorted) return;
    if (exchange_.active()) {
        particles_.permute(order);
        search_.discard();
        return;
    }
    // the lists as this step's forces would find them (built or carried by slot), then moved
    // with the particles: no rebuild, and the histories need not go through the ids
    search_.update(particles_, walls_);
    particles_.permute(order);
    search_.permute(order);
}

void World::run(std::uint64_t steps) {
    for (std::uint64_t s = 0; s < steps; ++s) step();
}

void World::check_stability(bool state_finite) const {
    if (!config_.comm.distributed()) {
        const std::string message = local_instability(state_finite);
        if (!message.empty()) throw SimulationUnstable(message);
        return;
    }
    // one rank's unstable particle stops every rank, with that rank's message
    const Comm& comm = config_.comm;
    std::string message = local_instability(state_finite);
    const int first = comm.first_with(!message.empty());
    if (first < 0) return;
    comm.broadcast(message, first);
    throw SimulationUnstable(message);
}

std::string World::local_instability(bool finite) const {
    const auto advice = [&] {
        const auto a = advise_time_step(*this, 1.0, true);
        return fmt::format("dt = {:.3g} s; T_c/30 of the stiffest pair at 1 m/s is {:.3g} s", config_.dt,
                           a.collision_time / 30.0);
    };
    const ParticleStore& p = particles_;
    // the scan of the common case (all finite) was made in the step's corrector pass; the
    // serial one below names the particle
    const auto particle_is_finite = [&](std::size_t i) {
        return is_finite(p.position[i]) && is_finite(p.velocity[i]) && is_finite(p.angular_velocity[i]);
    };
    for (std::size_t i = 0; i < p.owned && !finite; ++i) {
        if (particle_is_finite(i)) continue;
        return (fmt::format(
            "unstable at step {} (t = {:.6g} s): particle id {} has a non-finite state (x = ({}, {}, {}), "
            "v = ({}, {}, {})); {}",
            steps_, time_, p.id[i], p.position[i].x, p.position[i].y, p.position[i].z, p.velocity[i].x,
            p.velocity[i].y, p.velocity[i].z, advice()));
    }
    // a pair at zero distance has no normal (eq 3): the force pass cannot evaluate it, and a
    // run that went on without its force would lose the contact silently
    if (const auto c = search_.pairs().coincident()) {
        const Vec3& x = p.position[c.i];
        return fmt::format(
            "unstable at step {} (t = {:.6g} s): particles id {} and id {} are both at ({:.6g}, {:.6g}, {:.6g}); "
            "at zero distance a contact has no normal; {}",
            steps_, time_, p.id[c.i], p.id[c.j], x.x, x.y, x.z, advice());
    }
    if (local_max_overlap_ratio_ > config_.max_overlap_ratio) {
        const auto i = static_cast<std::size_t>(stats_.worst_particle);
        const std::string partner =
            stats_.worst_partner >= 0
                ? fmt::format("particle id {}", p.id[static_cast<std::size_t>(stats_.worst_partner)])
                : fmt::format("wall '{}'", walls_[static_cast<std::size_t>(-1 - stats_.worst_partner)].name());
        return (fmt::format(
            "unstable at step {} (t = {:.6g} s): particle id {} at ({:.6g}, {:.6g}, {:.6g}) overlaps {} by {:.3g} "
            "of its radius (limit {:.3g}); {}",
            steps_, time_, p.id[i], p.position[i].x, p.position[i].y, p.position[i].z, partner,
            local_max_overlap_ratio_, config_.max_overlap_ratio, advice()));
    }
    return {};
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
