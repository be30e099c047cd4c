#include "demmat/parallel/domain_exchange.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <fmt/format.h>

namespace demmat {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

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
Vec3 reachable_extent(const DistributionSettings& c, const std::vector<Wall>& walls, Vec3 lo, Vec3 hi) {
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

}  // namespace

bool DomainExchange::needed() const {
    return s_.comm.distributed() || s_.periodic[0] || s_.periodic[1] || s_.periodic[2];
}

double DomainExchange::imbalance(std::size_t owned) const {
    return s_.comm.distributed() && halo_ ? Decomposition::imbalance(s_.comm, owned) : 1.0;
}

void DomainExchange::reset() {
    halo_.reset();
    pending_.reset();
}

// Each rank holds a share of the bed here (any share: the scenario's every size-th particle, or a
// checkpoint's slice): the decomposition is chosen from the whole bed's extent and counts, and
// the particles go to their owners (with the histories they carry) by the exchange of a
// rebuild, repeated until every one is home.
void DomainExchange::decompose(ParticleStore& p, NeighborSearch& search, const std::vector<Wall>& walls,
                               double skin) {
    const Comm& comm = s_.comm;
    const Vec3 &lo = s_.domain_min, &hi = s_.domain_max;
    const char* axis = "xyz";
    for (int a = 0; a < 3; ++a)
        if (s_.periodic[a] && !(lo[a] < hi[a]))
            throw std::invalid_argument(fmt::format(
                "periodic along {} needs the domain's bounds along {} (lower < upper): they are the period", axis[a],
                axis[a]));
    // periodic coordinates into [lo, hi)
    for (std::size_t i = 0; i < p.owned; ++i)
        for (int a = 0; a < 3; ++a) {
            if (!s_.periodic[a]) continue;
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
    if (comm.distributed()) rmax = comm.max(rmax);
    const double reach = 2 * rmax + std::max(skin, 0.0) + search.reach_for(rmax);
    const std::array<int, 3> dims = comm.distributed() ? grid_of_ranks(walls, bed_lo, bed_hi, reach)
                                                       : std::array<int, 3>{1, 1, 1};
    Decomposition d(comm, s_.periodic, lo, hi, dims);
    if (comm.distributed()) {
        d.balance(comm, p.position.data(), p.owned, reach);
        halo_ = std::make_unique<Halo>(comm, std::move(d));
        KeyedHistories h = pending_ ? std::move(*pending_) : KeyedHistories{};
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
    search.discard();
}

// Before the particle set changes (added, removed, reordered): the histories are kept by id for
// the next rebuild, even on a rank without ghosts (its lists are about to be invalid all the same).
void DomainExchange::before_particles_change(ParticleStore& p, NeighborSearch& search) {
    if (!halo_) return;
    if (!pending_) pending_ = collect_histories(p, search);
    p.drop_ghosts();
    search.discard();
}

// the cuts between ranks, at the same steps on every rank (and in a restarted run)
void DomainExchange::at_balance_cadence(std::uint64_t step, ParticleStore& p, NeighborSearch& search,
                                        const std::vector<Wall>& walls, double skin) {
    if (halo_ && s_.comm.distributed() && s_.balance_interval > 0 && step > 0 && step % s_.balance_interval == 0 &&
        imbalance(p.owned) > s_.balance_threshold)
        rebuild(p, search, walls, skin, true);
}

void DomainExchange::before_forces(ParticleStore& p, NeighborSearch& search, const std::vector<Wall>& walls,
                                   double skin, std::optional<double> owned_move2) {
    const auto start = std::chrono::steady_clock::now();
    const bool rebuild_now = s_.comm.any(search.needs_rebuild(p, walls, owned_move2));
    if (rebuild_now) rebuild(p, search, walls, skin, false);
    else halo_->forward(p);
    (rebuild_now ? rebuild_seconds_ : halo_seconds_) += seconds_since(start);
}

void DomainExchange::after_forces(ParticleStore& p, std::vector<double>& sums, double& max_overlap) {
    const auto start = std::chrono::steady_clock::now();
    halo_->reverse(p);  // the ghosts' forces to their owners
    if (s_.comm.distributed()) {
        s_.comm.sum(sums);
        max_overlap = s_.comm.max(max_overlap);
    }
    halo_seconds_ += seconds_since(start);
}

std::array<int, 3> DomainExchange::grid_of_ranks(const std::vector<Wall>& walls, const Vec3& bed_lo,
                                                 const Vec3& bed_hi, double reach) const {
    const std::array<int, 3>& given = s_.rank_grid;
    const int ranks = s_.comm.size();
    if (given[0] > 0) {
        if (given[0] * given[1] * given[2] != ranks)
            throw std::invalid_argument(fmt::format("simulation.ranks = [{}, {}, {}] is {} ranks; the run has {}",
                                                    given[0], given[1], given[2], given[0] * given[1] * given[2], ranks));
        return given;
    }
    return Decomposition::choose_dims(ranks, reachable_extent(s_, walls, bed_lo, bed_hi), s_.periodic, reach);
}

// At the balancing cadence: the grid chosen again for the bed as it is now, taken when it cuts
// less than 0.8 of the current grid's area (a margin, so that a bed near a tie does not switch
// back and forth). Collective; every rank computes the same from the same sums.
bool DomainExchange::regrid(const ParticleStore& p, const std::vector<Wall>& walls, double reach) {
    if (s_.rank_grid[0] > 0) return false;
    const Comm& comm = s_.comm;
    const auto [lo, hi] = bed_box(p, comm);
    const Decomposition& now = halo_->decomposition();
    const Vec3 extent = reachable_extent(s_, walls, lo, hi);
    const auto dims = Decomposition::choose_dims(comm.size(), extent, s_.periodic, reach);
    if (dims == now.dims() || !(Decomposition::cut_area(dims, extent) < 0.8 * Decomposition::cut_area(now.dims(), extent)))
        return false;
    halo_->decomposition() = Decomposition(comm, s_.periodic, s_.domain_min, s_.domain_max, dims);
    return true;
}

void DomainExchange::rebuild(ParticleStore& p, NeighborSearch& search, const std::vector<Wall>& walls, double skin,
                             bool rebalance) {
    KeyedHistories h = pending_ ? std::move(*pending_) : collect_histories(p, search);
    pending_.reset();
    p.drop_ghosts();
    const Comm& comm = s_.comm;
    double rmax = 0;
    for (std::size_t i = 0; i < p.owned; ++i) rmax = std::max(rmax, p.radius[i]);
    max_radius_ = comm.max(rmax);
    const double reach = this->reach(search, skin);
    // the grid may change at the balancing cadence; the cuts move then, and when the reach has
    // grown past a layer's width (larger particles poured in than the bed had)
    const bool regridded = rebalance && regrid(p, walls, reach);
    Decomposition& d = halo_->decomposition();
    if (rebalance || regridded || !d.wide_enough(reach)) d.balance(comm, p.position.data(), p.owned, reach);
    do halo_->exchange(p, h.contacts, h.mesh);
    while (!halo_->settled(p));
    d.check_width(reach);
    halo_->borders(p, reach);
    search.discard();
    search.rebuild(p, walls, max_radius_);
    restore_histories(p, search, h, false);
}

}  // namespace demmat
