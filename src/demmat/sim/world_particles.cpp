// The world's particle set as it changes: particles added (a bed, a pour), removed (leaving the
// domain), reordered (the spatial sort), each keeping every other contact's history.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "demmat/core/parallel.hpp"
#include "demmat/neighbor/spatial_order.hpp"
#include "demmat/sim/world.hpp"

namespace demmat {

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

std::ptrdiff_t World::find(ParticleId pid) const {
    const auto end = particles_.id.begin() + static_cast<std::ptrdiff_t>(particles_.owned);
    const auto it = std::find(particles_.id.begin(), end, pid);
    return it == end ? -1 : it - particles_.id.begin();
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

}  // namespace demmat
