#include "demmat/sim/world.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <fmt/format.h>

#include "demmat/neighbor/spatial_order.hpp"
#include "demmat/sim/force_pass.hpp"
#include "demmat/sim/time_step.hpp"

namespace demmat {

namespace {

// The owned particles' bounding box over every rank (lo > hi without particles). Collective.
std::pair<Vec3, Vec3> bed_box(const ParticleStore& p, const Comm& comm) {
    Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (std::size_t i = 0; i < p.owned; ++i)
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p.position[i][a]), hi[a] = std::max(hi[a], p.position[i][a]);
    if (!comm.distributed()) return {lo, hi};
    return {{comm.min(lo.x), comm.min(lo.y), comm.min(lo.z)}, {comm.max(hi.x), comm.max(hi.y), comm.max(hi.z)}};
}

// The extent of the region the particles can reach, for the grid of ranks: the bed's box
// [bed_lo, bed_hi] (empty when lo > hi), widened to the pours' regions and on to the planes
// normal to an axis beyond them (a bed poured onto a floor reaches down to it), cut to the
// domain where it is set; along a periodic axis the period. A point (the first poured sphere)
// or a plane (a monolayer) cost every grid the same: the region is what makes the choice.
Vec3 reachable_extent(const WorldConfig& c, const std::vector<Wall>& walls, Vec3 lo, Vec3 hi) {
    if (c.reach_min.x <= c.reach_max.x && c.reach_min.y <= c.reach_max.y && c.reach_min.z <= c.reach_max.z)
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c.reach_min[a]), hi[a] = std::max(hi[a], c.reach_max[a]);
    if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z)) return {1, 1, 1};
    for (const Wall& w : walls) {
        if (w.is_bounded()) continue;
        const Vec3 n = w.plane_normal(), x = w.plane_point();
        for (int a = 0; a < 3; ++a) {
            const int b = (a + 1) % 3, d = (a + 2) % 3;
            if (n[b] != 0.0 || n[d] != 0.0) continue;
            // the plane faces into the domain: the particles lie on its normal's side
            if (n[a] > 0) lo[a] = std::min(lo[a], x[a]);
            if (n[a] < 0) hi[a] = std::max(hi[a], x[a]);
        }
    }
    const bool domain = c.domain_min.x <= c.domain_max.x && c.domain_min.y <= c.domain_max.y &&
                        c.domain_min.z <= c.domain_max.z;
    Vec3 extent;
    for (int a = 0; a < 3; ++a) {
        if (domain) lo[a] = std::max(lo[a], c.domain_min[a]), hi[a] = std::min(hi[a], c.domain_max[a]);
        extent[a] = c.periodic[a] ? c.domain_max[a] - c.domain_min[a] : std::max(hi[a] - lo[a], 0.0);
    }
    return extent;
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
    : config_(config), integrator_(make_integrator(config.integrator)), scratch_(std::make_unique<ContactPassScratch>()) {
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
    if (halo_ && config_.comm.distributed())
        throw std::invalid_argument("particle: adding particles to a running distributed world is collective: use insert_particles");
    detach_ghosts();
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
    if (halo_ && config_.comm.distributed() && !defs.empty())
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
    detach_ghosts();
    particles_.reserve(particles_.size() + defs.size());
    for (std::size_t k = 0; k < defs.size(); ++k) {
        const ParticleDef& d = defs[k];
        particles_.append(ids[k], d.radius, mass[k], d.material, d.position, d.velocity, d.angular_velocity);
    }
    next_id_ = next;
    // the integrator prepares the new ones (Gear's derivatives at zero); a pour's spheres join
    // the valid lists where they can (NeighborSearch::append), else the next step rebuilds them
    ready_ = false;
    if (halo_ || !search_.append(particles_, walls_)) search_.invalidate();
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
        detach_ghosts();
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

double World::imbalance() const {
    return config_.comm.distributed() && halo_ ? Decomposition::imbalance(config_.comm, particles_.owned) : 1.0;
}

bool World::uses_halo() const {
    return config_.comm.distributed() || config_.periodic[0] || config_.periodic[1] || config_.periodic[2];
}

// Each rank holds a share of the bed here (any share: the scenario's every size-th particle, or a
// checkpoint's slice): the decomposition is chosen from the whole bed's extent and counts, and
// the particles go to their owners (with the histories they carry) by the exchange of a
// rebuild, repeated until every one is home.
void World::set_up_decomposition() {
    const Comm& comm = config_.comm;
    const Vec3 &lo = config_.domain_min, &hi = config_.domain_max;
    ParticleStore& p = particles_;
    const char* axis = "xyz";
    for (int a = 0; a < 3; ++a)
        if (config_.periodic[a] && !(lo[a] < hi[a]))
            throw std::invalid_argument(fmt::format(
                "periodic along {} needs the domain's bounds along {} (lower < upper): they are the period", axis[a],
                axis[a]));
    // periodic coordinates into [lo, hi)
    for (std::size_t i = 0; i < p.owned; ++i)
        for (int a = 0; a < 3; ++a) {
            if (!config_.periodic[a]) continue;
            double& x = p.position[i][a];
            const double period = hi[a] - lo[a];
            if (!std::isfinite(x)) continue;
            x -= period * std::floor((x - lo[a]) / period);
            if (x >= hi[a]) x -= period;
            if (x < lo[a]) x += period;
        }
    const auto [bed_lo, bed_hi] = bed_box(p, comm);
    double rmax = 0;
    for (std::size_t i = 0; i < p.owned; ++i) rmax = std::max(rmax, p.radius[i]);
    if (comm.distributed()) {
        rmax = comm.max(rmax);
        next_id_ = static_cast<ParticleId>(comm.max(static_cast<std::uint64_t>(next_id_)));
    }
    const double reach = 2 * rmax + std::max(config_.skin, 0.0) + search_.reach_for(rmax);
    const std::array<int, 3> dims = comm.distributed() ? grid_of_ranks(bed_lo, bed_hi, reach)
                                                       : std::array<int, 3>{1, 1, 1};
    Decomposition d(comm, config_.periodic, lo, hi, dims);
    if (comm.distributed()) {
        d.balance(comm, p.position.data(), p.owned, reach);
        halo_ = std::make_unique<Halo>(comm, std::move(d));
        Histories h = pending_ ? std::move(*pending_) : Histories{};
        pending_.reset();
        while (!halo_->settled(p)) halo_->exchange(p, h.contacts, h.mesh);
        // in the order of their ids (the bed's order, whichever share each came from)
        std::vector<std::size_t> order(p.owned);
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
        p.permute(order);
        p.drop_ghosts();
        if (!h.contacts.empty() || !h.mesh.empty()) pending_ = std::move(h);
    } else {
        d.check_width(reach);
        halo_ = std::make_unique<Halo>(comm, std::move(d));
    }
    search_.discard();
}

// Before the particle set changes (added, removed): the histories are kept by id for the next
// rebuild, even on a rank without ghosts (its lists are about to be invalid all the same).
void World::detach_ghosts() {
    if (!halo_) return;
    if (!pending_) pending_ = collect_histories();
    particles_.drop_ghosts();
    search_.discard();
}

void World::refresh_lists(std::optional<double> owned_move2) {
    if (!halo_) {
        search_.update(particles_, walls_, owned_move2);
        return;
    }
    const auto start = std::chrono::steady_clock::now();
    const bool rebuild = config_.comm.any(search_.needs_rebuild(particles_, walls_, owned_move2));
    if (rebuild) rebuild_with_halo(false);
    else halo_->forward(particles_);
    (rebuild ? rebuild_seconds_ : halo_seconds_) +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::array<int, 3> World::grid_of_ranks(const Vec3& bed_lo, const Vec3& bed_hi, double reach) const {
    const std::array<int, 3>& given = config_.rank_grid;
    const int ranks = config_.comm.size();
    if (given[0] > 0) {
        if (given[0] * given[1] * given[2] != ranks)
            throw std::invalid_argument(fmt::format("simulation.ranks = [{}, {}, {}] is {} ranks; the run has {}",
                                                    given[0], given[1], given[2], given[0] * given[1] * given[2], ranks));
        return given;
    }
    return Decomposition::choose_dims(ranks, reachable_extent(config_, walls_, bed_lo, bed_hi), config_.periodic, reach);
}

// At the balancing cadence: the grid chosen again for the bed as it is now, taken when it cuts
// less than 0.8 of the current grid's area (a margin, so that a bed near a tie does not switch
// back and forth). Collective; every rank computes the same from the same sums.
bool World::regrid(double reach) {
    if (config_.rank_grid[0] > 0) return false;
    const Comm& comm = config_.comm;
    const auto [lo, hi] = bed_box(particles_, comm);
    const Decomposition& now = halo_->decomposition();
    const Vec3 extent = reachable_extent(config_, walls_, lo, hi);
    const auto dims = Decomposition::choose_dims(comm.size(), extent, config_.periodic, reach);
    if (dims == now.dims() || !(Decomposition::cut_area(dims, extent) < 0.8 * Decomposition::cut_area(now.dims(), extent)))
        return false;
    halo_->decomposition() = Decomposition(comm, config_.periodic, config_.domain_min, config_.domain_max, dims);
    return true;
}

void World::rebuild_with_halo(bool rebalance) {
    Histories h = pending_ ? std::move(*pending_) : collect_histories();
    pending_.reset();
    particles_.drop_ghosts();
    const Comm& comm = config_.comm;
    double rmax = 0;
    for (std::size_t i = 0; i < particles_.owned; ++i) rmax = std::max(rmax, particles_.radius[i]);
    max_radius_ = comm.max(rmax);
    const double reach = 2 * max_radius_ + config_.skin + search_.reach_for(max_radius_);
    // the grid may change at the balancing cadence; the cuts move then, and when the reach has
    // grown past a layer's width (larger particles poured in than the bed had)
    const bool regridded = rebalance && regrid(reach);
    Decomposition& d = halo_->decomposition();
    if (rebalance || regridded || !d.wide_enough(reach))
        d.balance(comm, particles_.position.data(), particles_.owned, reach);
    do halo_->exchange(particles_, h.contacts, h.mesh);
    while (!halo_->settled(particles_));
    d.check_width(reach);
    halo_->borders(particles_, reach);
    search_.discard();
    search_.rebuild(particles_, walls_, max_radius_);
    restore_histories(h, false);
}

void World::reduce_contact_sums() {
    const Comm& comm = config_.comm;
    std::vector<double> v{static_cast<double>(stats_.pair_contacts), static_cast<double>(stats_.wall_contacts),
                          static_cast<double>(stats_.sliding), stats_.power.normal_damping,
                          stats_.power.tangential_damping, stats_.power.friction, stats_.power.rolling,
                          stats_.power.wall, stats_.power.stiffening};
    for (const auto& w : walls_)
        for (const Vec3& f : {w.force, w.torque}) v.insert(v.end(), {f.x, f.y, f.z});
    comm.sum(v);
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
    local_max_overlap_ratio_ = stats_.max_overlap_ratio;
    stats_.max_overlap_ratio = comm.max(stats_.max_overlap_ratio);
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
    if (!halo_ && uses_halo() && config_.skin >= 0) set_up_decomposition();
}

void World::ensure_ready() {
    if (ready_ && (halo_ || !uses_halo())) return;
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
    if (halo_) {
        const auto start = std::chrono::steady_clock::now();
        halo_->reverse(particles_);  // the ghosts' forces to their owners
        if (config_.comm.distributed()) reduce_contact_sums();
        halo_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    if (!body_forces) return;
    for_each_block(config_.threads, particles_.owned, [&](std::size_t begin, std::size_t end) {
        for (const auto& f : body_forces_) f->apply(particles_, t, begin, end);
    });
}

void World::step() {
    ensure_ready();
    if (config_.sort_interval > 0 && steps_ > 0 && steps_ % config_.sort_interval == 0) sort_spatially();
    // the cuts between ranks, at the same steps on every rank (and in a restarted run)
    if (halo_ && config_.comm.distributed() && config_.balance_interval > 0 && steps_ > 0 &&
        steps_ % config_.balance_interval == 0 && imbalance() > config_.balance_threshold)
        rebuild_with_halo(true);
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

template <class Fn>
void World::for_each_history(Fn&& fn) const {
    const PairList& pairs = search_.pairs();
    const WallList& list = search_.wall_contacts();
    const std::size_t width = pairs.history_width();
    // a record in use has a vector that is not zero
    const auto keyed = [&](ParticleId a, ParticleId b, const Vec3* record) {
        KeyedHistory k{a, b, {}};
        bool used = false;
        for (std::size_t v = 0; v < width; ++v) {
            k.history[v] = record[v];
            used = used || !(record[v] == Vec3{});
        }
        if (used) fn(k);
    };
    for (std::size_t i = 0; i < pairs.rows(); ++i)
        for (std::uint32_t e = pairs.row_begin(i); e < pairs.row_end(i); ++e)
            keyed(particles_.id[i], particles_.id[pairs.partner(e)], pairs.record(e));
    for (std::size_t w = 0; w < list.walls(); ++w)
        for (std::uint32_t e = list.begin(w); e < list.end(w); ++e)
            keyed(particles_.id[list.particle(e)], -1 - static_cast<ParticleId>(w), list.record(e));
}

template <class Fn>
void World::for_each_mesh_slot(Fn&& fn) const {
    const WallList& list = search_.wall_contacts();
    for (std::size_t w = 0; w < list.walls(); ++w) {
        if (!list.has_slots(w)) continue;
        for (std::uint32_t e = list.begin(w); e < list.end(w); ++e) {
            const MeshSlot* slots = list.mesh_slots(w, e);
            for (std::size_t k = 0; k < kMaxMeshContacts; ++k)
                if (!(slots[k].normal == Vec3{}))
                    fn(KeyedMeshSlot{particles_.id[list.particle(e)], static_cast<std::int64_t>(w),
                                     static_cast<std::int64_t>(k), slots[k]});
        }
    }
}

World::Histories World::collect_histories() const {
    // counted first: this is the peak of a sort, and growth by doubling could triple it
    std::size_t count = 0, slots = 0;
    for_each_history([&](const KeyedHistory&) { ++count; });
    for_each_mesh_slot([&](const KeyedMeshSlot&) { ++slots; });
    Histories out;
    out.contacts.reserve(count);
    out.mesh.reserve(slots);
    for_each_history([&](const KeyedHistory& k) { out.contacts.push_back(k); });
    for_each_mesh_slot([&](const KeyedMeshSlot& k) { out.mesh.push_back(k); });
    return out;
}

void World::restore_histories(const Histories& histories, bool require_all) {
    if (!halo_) search_.update(particles_, walls_);
    // slots of an id: (id, slot) sorted and searched, 16 bytes a particle where a hash map's
    // nodes and buckets took about 50. With ghosts one id can have several slots (its owned one
    // and images across a periodic face, or ghosts of another rank's particle); the owned slot
    // comes first.
    std::vector<std::pair<ParticleId, std::uint32_t>> by_id(particles_.size());
    for (std::size_t i = 0; i < particles_.size(); ++i) by_id[i] = {particles_.id[i], static_cast<std::uint32_t>(i)};
    std::sort(by_id.begin(), by_id.end());
    const auto slots_of = [&](ParticleId id) {
        const auto first = std::lower_bound(by_id.begin(), by_id.end(), std::pair<ParticleId, std::uint32_t>{id, 0});
        auto last = first;
        while (last != by_id.end() && last->first == id) ++last;
        return std::pair{first, last};
    };
    const std::size_t owned = particles_.owned;
    const auto slot_of = [&](ParticleId id) -> std::ptrdiff_t {  // the owned slot
        const auto [first, last] = slots_of(id);
        return first != last && first->second < owned ? static_cast<std::ptrdiff_t>(first->second) : -1;
    };
    // The listed entry of a pair, whichever of its images (at most one is within reach), and
    // whether the list now has the pair the other way round (the record was written for row
    // `a`, its row is now b's: the slots have been reordered).
    const auto pair_entry = [&](ParticleId a, ParticleId b, bool& reversed) -> std::ptrdiff_t {
        const auto [a0, a1] = slots_of(a);
        const auto [b0, b1] = slots_of(b);
        for (auto i = a0; i != a1; ++i)
            for (auto j = b0; j != b1; ++j) {
                if (i->second >= owned && j->second >= owned) continue;
                const std::ptrdiff_t e = search_.pairs().find(std::min(i->second, j->second), std::max(i->second, j->second));
                reversed = i->second > j->second;
                if (e >= 0) return e;
            }
        return -1;
    };
    // a removed particle's contacts go with it; a checkpoint's must all be found
    const auto missing = [&] {
        if (require_all) throw std::runtime_error("checkpoint: a contact with history is not in the rebuilt neighbour list");
    };
    for (const auto& k : histories.contacts) {
        std::ptrdiff_t e = -1;
        bool reversed = false;
        if (k.partner < 0) {
            const std::ptrdiff_t a = slot_of(k.particle);
            if (a >= 0)
                e = search_.wall_contacts().find(static_cast<std::size_t>(-1 - k.partner), static_cast<std::uint32_t>(a));
        } else {
            e = pair_entry(k.particle, k.partner, reversed);
        }
        if (e < 0) {
            missing();
            continue;
        }
        Vec3* h = k.partner < 0 ? search_.wall_contacts().record(static_cast<std::uint32_t>(e))
                                : search_.pairs().record(static_cast<std::uint32_t>(e));
        std::copy_n(k.history, history_width(), h);
        if (reversed) PairList::reverse_record(h, history_width());
    }
    WallList& list = search_.wall_contacts();
    for (const auto& k : histories.mesh) {
        const std::ptrdiff_t a = slot_of(k.particle);
        const bool valid = k.wall >= 0 && static_cast<std::size_t>(k.wall) < list.walls() &&
                           list.has_slots(static_cast<std::size_t>(k.wall)) && k.slot >= 0 &&
                           static_cast<std::size_t>(k.slot) < kMaxMeshContacts;
        const std::ptrdiff_t e =
            a >= 0 && valid ? list.find(static_cast<std::size_t>(k.wall), static_cast<std::uint32_t>(a)) : -1;
        if (e < 0) {
            missing();
            continue;
        }
        list.mesh_slots(static_cast<std::size_t>(k.wall), static_cast<std::uint32_t>(e))[k.slot] = k.state;
    }
}

void World::remove_slots(std::vector<std::size_t> slots) {
    std::sort(slots.begin(), slots.end(), std::greater<>());
    if (halo_) {  // the histories wait for the next (collective) rebuild
        detach_ghosts();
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
    if (halo_) detach_ghosts();
    const std::size_t n = particles_.size();
    if (n < 2) return;
    double max_radius = 0;
    for (double r : particles_.radius) max_radius = std::max(max_radius, r);
    sort_grid_.build(particles_.position, n, 2.0 * max_radius + config_.skin);
    std::vector<std::size_t> order = spatial_order(sort_grid_, n);
    bool sorted = true;
    for (std::size_t k = 0; k < n && sorted; ++k) sorted = order[k] == k;
    if (sorted) return;
    if (halo_) {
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
    const ParticleStore& p = particles_;
    for (std::size_t i = 0; i < p.owned; ++i) {
        e.kinetic += 0.5 * p.mass[i] * norm2(p.velocity[i]);
        e.rotational += 0.5 * p.inertia[i] * norm2(p.angular_velocity[i]);
    }
    for (const auto& f : body_forces_) e.gravitational += f->potential_energy(p);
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


namespace {

// A wall's motion state, field by field: its profiles hold tables of any length. The first
// fields are those of the constant-velocity motion that was once written raw.
void put_profile(BinaryWriter& out, const RateProfile& p) {
    out.put(static_cast<std::uint8_t>(p.kind));
    out.put(p.amplitude);
    out.put(p.frequency);
    out.put(p.phase);
    out.put_vector(p.times);
    out.put_vector(p.rates);
}

void put_motion_state(BinaryWriter& out, const Wall::MotionState& s) {
    out.put(s.motion.velocity);
    out.put(s.motion.start);
    out.put(s.motion.stop);
    out.put(s.anchor_time);
    out.put(s.anchor_displacement);
    out.put(s.motion.angular_velocity);
    out.put(s.motion.origin);
    put_profile(out, s.motion.translation);
    put_profile(out, s.motion.rotation);
    out.put(s.anchor_rotation);
}

RateProfile get_profile(BinaryReader& in) {
    RateProfile p;
    const auto kind = in.get<std::uint8_t>();
    if (kind > static_cast<std::uint8_t>(RateProfile::Kind::table))
        throw std::runtime_error("checkpoint: corrupt wall motion profile");
    p.kind = static_cast<RateProfile::Kind>(kind);
    p.amplitude = in.get<Vec3>();
    p.frequency = in.get<double>();
    p.phase = in.get<double>();
    in.get_vector(p.times);
    in.get_vector(p.rates);
    return p;
}

Wall::MotionState get_motion_state(BinaryReader& in) {
    Wall::MotionState s;
    s.motion.velocity = in.get<Vec3>();
    s.motion.start = in.get<double>();
    s.motion.stop = in.get<double>();
    s.anchor_time = in.get<double>();
    s.anchor_displacement = in.get<Vec3>();
    s.motion.angular_velocity = in.get<Vec3>();
    s.motion.origin = in.get<double>();
    s.motion.translation = get_profile(in);
    s.motion.rotation = get_profile(in);
    s.anchor_rotation = in.get<Quat>();
    if (auto err = validate(s.motion); !err.empty()) throw std::runtime_error("checkpoint: corrupt wall motion: " + err);
    return s;
}

// A material's definition, every field (World::set_material's table in a checkpoint).
void put_material(BinaryWriter& out, const MaterialDef& d) {
    out.put_string(d.name);
    for (double x : {d.youngs_modulus, d.poisson_ratio, d.shear_modulus, d.gamma_n, d.gamma_t, d.friction, d.density,
                     d.restitution, d.rolling_friction, d.rolling_damping, d.surface_energy})
        out.put(x);
    out.put<std::uint64_t>(d.pair_restitution.size());
    for (const auto& pr : d.pair_restitution) {
        out.put_string(pr.partner);
        for (double x : {pr.restitution, pr.rolling_friction, pr.surface_energy, pr.friction, pr.gamma_n, pr.gamma_t,
                         pr.rolling_damping})
            out.put(x);
    }
    // flag 64: the laws' own parameters (law_registry.hpp), the material's then each pair's
    for (std::size_t k = 0; k < registered_parameters.size(); ++k) out.put(d.law_values[k]);
    for (const auto& pr : d.pair_restitution)
        for (std::size_t k = 0; k < registered_parameters.size(); ++k) out.put(pr.law_values[k]);
}

// wide: the pairs' seven values (flag 16 of the checkpoint); else the three that came first;
// law_values: the laws' own parameters follow (flag 64)
MaterialDef get_material(BinaryReader& in, bool wide, bool law_values) {
    MaterialDef d;
    d.name = in.get_string();
    for (double* x : {&d.youngs_modulus, &d.poisson_ratio, &d.shear_modulus, &d.gamma_n, &d.gamma_t, &d.friction,
                      &d.density, &d.restitution, &d.rolling_friction, &d.rolling_damping, &d.surface_energy})
        *x = in.get<double>();
    const auto pairs = in.get<std::uint64_t>();
    if (pairs > in.remaining() / 32) throw std::runtime_error("checkpoint: corrupt material table");
    for (std::uint64_t k = 0; k < pairs; ++k) {
        MaterialDef::PairRestitution pr{in.get_string()};
        for (double* x : {&pr.restitution, &pr.rolling_friction, &pr.surface_energy}) *x = in.get<double>();
        if (wide)
            for (double* x : {&pr.friction, &pr.gamma_n, &pr.gamma_t, &pr.rolling_damping}) *x = in.get<double>();
        d.pair_restitution.push_back(pr);
    }
    if (law_values) {
        for (std::size_t k = 0; k < registered_parameters.size(); ++k) d.law_values[k] = in.get<double>();
        for (auto& pr : d.pair_restitution)
            for (std::size_t k = 0; k < registered_parameters.size(); ++k) pr.law_values[k] = in.get<double>();
    }
    return d;
}

}  // namespace

namespace {

// Each rank's bytes, in rank order, as one array of `element` byte records: written at the root
// as put_vector would write their concatenation (other ranks write nothing; their writer is
// not a file).
void put_gathered(BinaryWriter& out, const Comm& comm, const Bytes& mine, std::size_t element) {
    const std::uint64_t bytes = comm.sum(std::uint64_t{mine.size()});
    if (comm.is_root()) out.put<std::uint64_t>(bytes / element);
    comm.gather(mine, [&](int, const Bytes& b) { out.put_raw(b.data(), b.size()); });
}

template <class T>
Bytes bytes_of(const T* data, std::size_t n) {
    const auto* c = reinterpret_cast<const char*>(data);
    return Bytes(c, c + n * sizeof(T));
}

template <class T>
void append_bytes(Bytes& b, const T& v) {
    const auto* c = reinterpret_cast<const char*>(&v);
    b.insert(b.end(), c, c + sizeof(T));
}

}  // namespace

void World::save_state(BinaryWriter& out) const {
    // With ghosts (periodic, or distributed) the owned particles only, every rank's in rank
    // order (gathered at the root, which writes), and a block at the end that lets a run on the
    // same ranks continue bitwise (flag 2 of the third field says it is there).
    const bool halo = halo_ != nullptr;
    const Comm& comm = config_.comm;
    const std::size_t owned = particles_.owned;
    out.put<std::uint64_t>(halo ? comm.sum(std::uint64_t{owned}) : particles_.size());
    out.put<std::uint64_t>(walls_.size());
    // flag 4 with 2: the ranks' counts come before the arrays (a checkpoint of the first
    // distributed format, 2 alone, is refused)
    // flag 8: the material table follows (a driver changed a material; a scenario's run does
    // not, and its checkpoints stay as they were)
    // flag 32: the walls' force and torque follow their motion states (a frame written before the
    // first step of a resumed run, at a stage's end, shows the forces of the step before)
    // flag 64 with 8: each material's law values follow its definition (registry order)
    out.put<std::uint8_t>((particles_.has_gear_state() ? 1 : 0) | (halo ? 6 : 0) |
                          (materials_replaced_ ? 8 | 16 | 64 : 0) | 32);
    out.put(time_);
    out.put(steps_);
    out.put(time_origin_);
    out.put(origin_step_);
    out.put(config_.dt);
    out.put(config_.skin);
    out.put(materials_.stiffness_scale());
    out.put(materials_.shear_stiffness_scale());
    out.put(drag());
    out.put<std::uint8_t>(ready_);
    if (materials_replaced_) {
        out.put<std::uint64_t>(static_cast<std::uint64_t>(materials_.size()));
        for (int m = 0; m < materials_.size(); ++m) put_material(out, materials_[m].def);
    }
    if (halo) {  // each rank's count: a rank resuming takes its slice of every array by it
        out.put<std::uint64_t>(static_cast<std::uint64_t>(comm.size()));
        const std::uint64_t mine = owned;
        put_gathered(out, comm, bytes_of(&mine, 1), sizeof mine);
    }
    if (halo)
        const_cast<ParticleStore&>(particles_).for_each_array([&](const auto& a) {
            using T = typename std::decay_t<decltype(a)>::value_type;
            put_gathered(out, comm, bytes_of(a.data(), owned), sizeof(T));
        });
    else
        const_cast<ParticleStore&>(particles_).for_each_array([&](const auto& a) { out.put_vector(a); });
    out.put(removed_);
    for (const auto& w : walls_) put_motion_state(out, w.motion_state());
    for (const auto& w : walls_) {  // summed over the ranks: the same on every one
        out.put(w.force);
        out.put(w.torque);
    }
    out.put(removed_mass_);
    out.put(inserted_mass_);
    // each record as its ids and history_width vectors (one: the layout of earlier versions)
    const std::size_t width = history_width();
    if (halo) {
        const Histories h = pending_ ? *pending_ : collect_histories();
        Bytes contacts, mesh;
        for (const auto& k : h.contacts) {
            append_bytes(contacts, k.particle);
            append_bytes(contacts, k.partner);
            for (std::size_t v = 0; v < width; ++v) append_bytes(contacts, k.history[v]);
        }
        for (const auto& k : h.mesh) {
            append_bytes(mesh, k.particle);
            append_bytes(mesh, k.wall);
            append_bytes(mesh, k.slot);
            append_bytes(mesh, k.state.history[0]);
            append_bytes(mesh, k.state.normal);
            for (std::size_t v = 1; v < width; ++v) append_bytes(mesh, k.state.history[v]);
        }
        put_gathered(out, comm, contacts, 16 + 24 * width);
        put_gathered(out, comm, mesh, 24 + 24 * (width + 1));
    } else {
        // the layout of put_vector(collect_histories().contacts) and then of .mesh (a mesh wall's
        // contact slots), streamed without collecting them
        std::uint64_t count = 0;
        for_each_history([&](const KeyedHistory&) { ++count; });
        out.put(count);
        for_each_history([&](const KeyedHistory& k) {
            out.put(k.particle);
            out.put(k.partner);
            for (std::size_t v = 0; v < width; ++v) out.put(k.history[v]);
        });
        count = 0;
        for_each_mesh_slot([&](const KeyedMeshSlot&) { ++count; });
        out.put(count);
        for_each_mesh_slot([&](const KeyedMeshSlot& k) {
            out.put(k.particle);
            out.put(k.wall);
            out.put(k.slot);
            out.put(k.state.history[0]);
            out.put(k.state.normal);
            for (std::size_t v = 1; v < width; ++v) out.put(k.state.history[v]);
        });
    }
    // appended for insertion: the next free id (poured particles take ids above every other)
    // and the inserted counts
    out.put(next_id_);
    out.put(inserted_);
    out.put(insertion_shortfall_);
    // appended in format version 3: the energy budget's integrals
    for (double x : {budget_.normal_damping, budget_.tangential_damping, budget_.friction, budget_.rolling,
                     budget_.wall_work, budget_.stiffening})
        out.put(x);
    if (!halo) return;
    // the decomposition and the lists' build state: the cuts, the positions at the last build
    // and the walls' placements then (a run on as many ranks rebuilds from them the same ghosts
    // and lists, and rebuilds again when the uninterrupted run would)
    const Decomposition& d = halo_->decomposition();
    const bool lists = !pending_ && search_.valid() && particles_.size() == search_.positions_at_build().size();
    for (int a = 0; a < 3; ++a) out.put<std::int64_t>(d.dims(a));
    for (int a = 0; a < 3; ++a) out.put_vector(d.cuts(a));
    out.put<std::uint8_t>(comm.sum(std::uint64_t{lists ? 0u : 1u}) == 0);
    out.put(max_radius_);
    put_gathered(out, comm, lists ? bytes_of(search_.positions_at_build().data(), owned) : Bytes(owned * sizeof(Vec3)),
                 sizeof(Vec3));
    out.put_vector(search_.wall_placements_at_build());
}

void World::load_state(BinaryReader& in) {
    const auto n = in.get<std::uint64_t>(), nw = in.get<std::uint64_t>();
    const auto flags = in.get<std::uint8_t>();
    if (flags > 127 || (flags & 6) == 4 || (flags & 24) == 16 || (flags & 72) == 64) throw std::runtime_error("checkpoint: corrupt integrator flag");
    if ((flags & 6) == 2)
        throw std::runtime_error("checkpoint: written by an earlier demmat's distributed run (the first format, "
                                 "before each rank read its own slice); resume it with that version");
    const bool gear = (flags & 1) != 0, halo_block = (flags & 2) != 0;
    // fewer or more particles than the scenario builds is fine: some left the domain, some
    // were poured in (the scenario's hash has made sure that it is the same scenario)
    if (nw != walls_.size())
        throw std::runtime_error(fmt::format("checkpoint holds {} particles and {} walls, the scenario builds {} and {}",
                                             n, nw, particle_count(), walls_.size()));
    integrator_->prepare(particles_);
    if (gear != particles_.has_gear_state())
        throw std::runtime_error("checkpoint was written with another integrator");
    time_ = in.get<double>();
    steps_ = in.get<std::uint64_t>();
    time_origin_ = in.get<double>();
    origin_step_ = in.get<std::uint64_t>();
    config_.dt = in.get<double>();
    config_.skin = in.get<double>();
    const double e_scale = in.get<double>();
    materials_.set_stiffness_scale(e_scale, in.get<double>());
    set_drag(in.get<double>());
    const bool was_ready = in.get<std::uint8_t>() != 0;
    if ((flags & 8) != 0) {
        if (in.get<std::uint64_t>() != static_cast<std::uint64_t>(materials_.size()))
            throw std::runtime_error("checkpoint: its material table is not the scenario's");
        for (int m = 0; m < materials_.size(); ++m) {
            try {
                materials_.replace(m, get_material(in, (flags & 16) != 0, (flags & 64) != 0));
            } catch (const std::invalid_argument& e) {
                throw std::runtime_error(fmt::format("checkpoint: {}", e.what()));
            }
        }
        materials_replaced_ = true;
    }
    // the ranks it was written on, with their counts
    std::uint64_t ranks = 0;
    std::vector<std::uint64_t> counts;
    if (halo_block) {
        ranks = in.get<std::uint64_t>();
        in.get_vector(counts);
        std::uint64_t sum = 0;
        for (auto c : counts) sum += c;
        if (ranks == 0 || counts.size() != ranks || sum != n)
            throw std::runtime_error("checkpoint: corrupt decomposition block");
    }
    // This rank's slice of the particles: on as many ranks as wrote it, the particles it had
    // then; else an even share, which the first step sends to the owners. No rank reads the
    // others' into memory. One process without ghosts: all.
    const Comm& comm = config_.comm;
    const bool same_ranks = halo_block && ranks == static_cast<std::uint64_t>(comm.size());
    const auto r = static_cast<std::uint64_t>(comm.rank()), size = static_cast<std::uint64_t>(comm.size());
    std::uint64_t first = n * r / size, mine = n * (r + 1) / size - first;
    if (same_ranks) {
        first = 0;
        for (std::uint64_t k = 0; k < r; ++k) first += counts[static_cast<std::size_t>(k)];
        mine = counts[static_cast<std::size_t>(r)];
    }
    halo_.reset();
    pending_.reset();
    particles_.drop_ghosts();
    search_.discard();  // the lists name the slots of the world before: none of theirs carries over
    particles_.for_each_array([&](auto& a) { in.get_vector_slice(a, first, mine); });
    particles_.owned = static_cast<std::size_t>(mine);
    removed_ = in.get<std::uint64_t>();
    for (auto& w : walls_) w.restore_motion_state(get_motion_state(in), time_);
    if ((flags & 32) != 0) {
        for (auto& w : walls_) {
            w.force = in.get<Vec3>();
            w.torque = in.get<Vec3>();
        }
        removed_mass_ = in.get<double>();
        inserted_mass_ = in.get<double>();
    }
    // the histories carried by this slice's particles (keyed_history.hpp: a pair's by its lower id)
    std::vector<ParticleId> ids(particles_.id.begin(), particles_.id.end());
    std::sort(ids.begin(), ids.end());
    const auto here = [&](ParticleId id) { return mine == n || std::binary_search(ids.begin(), ids.end(), id); };
    Histories histories;
    const std::size_t width = history_width();
    const auto count = [&](std::size_t record_bytes) {
        const auto c = in.get<std::uint64_t>();
        if (c > in.remaining() / record_bytes) throw std::runtime_error("checkpoint: corrupt contact history count");
        return static_cast<std::size_t>(c);
    };
    for (std::size_t c = count(16 + 24 * width); c > 0; --c) {
        KeyedHistory k;
        k.particle = in.get<ParticleId>();
        k.partner = in.get<ParticleId>();
        for (std::size_t v = 0; v < width; ++v) k.history[v] = in.get<Vec3>();
        if (here(k.carrier())) histories.contacts.push_back(k);
    }
    for (std::size_t c = count(24 + 24 * (width + 1)); c > 0; --c) {
        KeyedMeshSlot k;
        k.particle = in.get<ParticleId>();
        k.wall = in.get<std::int64_t>();
        k.slot = in.get<std::int64_t>();
        k.state.history[0] = in.get<Vec3>();
        k.state.normal = in.get<Vec3>();
        for (std::size_t v = 1; v < width; ++v) k.state.history[v] = in.get<Vec3>();
        if (here(k.carrier())) histories.mesh.push_back(k);
    }
    next_id_ = in.get<ParticleId>();
    inserted_ = in.get<std::uint64_t>();
    insertion_shortfall_ = in.get<std::uint64_t>();
    for (double* x : {&budget_.normal_damping, &budget_.tangential_damping, &budget_.friction, &budget_.rolling,
                      &budget_.wall_work, &budget_.stiffening})
        *x = in.get<double>();
    if (config_.skin >= 0) search_.set_skin(config_.skin);
    ready_ = was_ready;
    // the decomposition it was written with, if any
    std::array<int, 3> dims{1, 1, 1};
    std::vector<double> cuts[3];
    bool lists = false;
    std::vector<Vec3> built;
    std::vector<Wall::Placement> placements;
    if (halo_block) {
        for (auto& d : dims) d = static_cast<int>(in.get<std::int64_t>());
        for (auto& c : cuts) in.get_vector(c);
        lists = in.get<std::uint8_t>() != 0;
        max_radius_ = in.get<double>();
        in.get_vector_slice(built, first, mine);
        in.get_vector(placements);
        if (placements.size() != walls_.size() || static_cast<std::uint64_t>(dims[0]) * dims[1] * dims[2] != ranks)
            throw std::runtime_error("checkpoint: corrupt decomposition block");
    }
    if (!uses_halo()) {  // one process, no periodic axis: every particle here
        restore_histories(histories, true);
        return;
    }
    if (!same_ranks) {
        // on another number of ranks: the decomposition is made afresh at the first step, and
        // the particles go to their owners with the histories they carry
        pending_ = std::move(histories);
        search_.discard();
        return;
    }
    // as many ranks: this rank's particles in their saved order, the saved cuts
    Decomposition d(comm, config_.periodic, config_.domain_min, config_.domain_max, dims);
    for (int a = 0; a < 3; ++a) {
        if (cuts[a].size() != static_cast<std::size_t>(dims[a]) + 1)
            throw std::runtime_error("checkpoint: corrupt decomposition cuts");
        d.set_cuts(a, cuts[a]);
    }
    halo_ = std::make_unique<Halo>(comm, std::move(d));
    if (!lists) {
        pending_ = std::move(histories);
        search_.discard();
        return;
    }
    // the ghosts and lists the uninterrupted run has: made from the positions at its last
    // build, then given the current positions
    update_contact_reach();
    std::swap_ranges(built.begin(), built.end(), particles_.position.begin());
    const double reach = 2 * max_radius_ + config_.skin + search_.reach_for(max_radius_);
    halo_->borders(particles_, reach);
    search_.discard();
    search_.rebuild(particles_, walls_, max_radius_);
    search_.set_wall_placements_at_build(placements);
    restore_histories(histories, false);
    std::swap_ranges(built.begin(), built.end(), particles_.position.begin());
    halo_->forward(particles_);
}

}  // namespace demmat
