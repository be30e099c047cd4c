#pragma once
// The distribution of a world over ranks and across periodic faces: the decomposition made at
// the first step, the collective rebuild (migration with the histories the particles carry,
// ghosts, lists) when the skin is used up, the ghosts' refresh, the reverse force sum with the
// contact sums' reduction, and the balancing of the cut planes. World::step calls it at these
// hooks only:
//   decompose()             the first step (or World::decompose): the grid, the cuts, every
//                           particle sent home
//   at_balance_cadence()    before a step: the cuts (and perhaps the grid) moved when the ranks'
//                           counts drift apart
//   before_forces()         after the drift: the ghosts given the predicted state, or the lists
//                           rebuilt collectively with migration when a rank's skin is used up
//   after_forces()          the ghosts' forces to their owners, the contact sums over the ranks
//   before_particles_change()  particles added, removed or reordered: the histories kept by id
//                           and the ghosts dropped until the next rebuild
// One process without a periodic axis needs none of it (needed() is false) and never makes one.
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "demmat/core/vec3.hpp"
#include "demmat/geometry/wall.hpp"
#include "demmat/neighbor/history_keeping.hpp"
#include "demmat/neighbor/neighbor_search.hpp"
#include "demmat/parallel/comm.hpp"
#include "demmat/parallel/halo.hpp"
#include "demmat/particles/particles.hpp"

namespace demmat {

// What the distribution is told of the world's configuration (WorldConfig's fields of the same
// names say what each means).
struct DistributionSettings {
    Comm comm;
    std::array<bool, 3> periodic{false, false, false};
    Vec3 domain_min{1, 1, 1}, domain_max{-1, -1, -1};
    std::array<int, 3> rank_grid{0, 0, 0};
    Vec3 reach_min{1, 1, 1}, reach_max{-1, -1, -1};
    std::uint64_t balance_interval = 1000;
    double balance_threshold = 1.1;
};

class DomainExchange {
public:
    explicit DomainExchange(const DistributionSettings& settings) : s_(settings) {}

    // Whether the world needs ghosts (distributed, or a periodic axis), and whether it has them
    // now (decomposed).
    bool needed() const;
    bool active() const { return halo_ != nullptr; }
    const Halo* halo() const { return halo_.get(); }
    Halo* halo() { return halo_.get(); }
    const Comm& comm() const { return s_.comm; }

    // The hooks (above). skin is the lists' current skin; walls are the world's, at the force
    // time for before_forces.
    void decompose(ParticleStore& p, NeighborSearch& search, const std::vector<Wall>& walls, double skin);
    void at_balance_cadence(std::uint64_t step, ParticleStore& p, NeighborSearch& search,
                            const std::vector<Wall>& walls, double skin);
    void before_forces(ParticleStore& p, NeighborSearch& search, const std::vector<Wall>& walls, double skin,
                       std::optional<double> owned_move2);
    // sums: the force pass's contact sums (counts, powers, wall loads), summed over the ranks in
    // place (one collective); max_overlap: its largest overlap ratio, the largest over the ranks.
    void after_forces(ParticleStore& p, std::vector<double>& sums, double& max_overlap);
    void before_particles_change(ParticleStore& p, NeighborSearch& search);

    // The histories kept by id while the ghosts are dropped (a checkpoint writes them), if any.
    const KeyedHistories* pending() const { return pending_ ? &*pending_ : nullptr; }
    // A checkpoint's histories, put into the lists at the next rebuild.
    void keep_pending(KeyedHistories h) { pending_ = std::move(h); }
    // Forgets the decomposition and the kept histories (a checkpoint is being loaded).
    void reset();
    // A checkpoint's decomposition, taken as it was (a run on as many ranks).
    void adopt(Decomposition d) { halo_ = std::make_unique<Halo>(s_.comm, std::move(d)); }

    // The largest radius over all ranks at the last rebuild, and the ghost reach it sets.
    double max_radius() const { return max_radius_; }
    void set_max_radius(double r) { max_radius_ = r; }
    double reach(const NeighborSearch& search, double skin) const {
        return 2 * max_radius_ + skin + search.reach_for(max_radius_);
    }
    // The most over the least particle count of the ranks (1 on one rank). Collective.
    double imbalance(std::size_t owned) const;

    // Wall-clock seconds in ghost communication and the global sums, and in the rebuilds with
    // migration, for the performance report.
    double halo_seconds() const { return halo_seconds_; }
    double rebuild_seconds() const { return rebuild_seconds_; }

private:
    void rebuild(ParticleStore& p, NeighborSearch& search, const std::vector<Wall>& walls, double skin,
                 bool rebalance);
    // The grid of ranks: the configured one, or the one chosen for the region the particles can
    // reach (bed_lo..bed_hi the whole bed's box; reach the ghost reach a layer must hold).
    std::array<int, 3> grid_of_ranks(const std::vector<Wall>& walls, const Vec3& bed_lo, const Vec3& bed_hi,
                                     double reach) const;
    // at the balancing cadence: another grid, if clearly better
    bool regrid(const ParticleStore& p, const std::vector<Wall>& walls, double reach);

    DistributionSettings s_;
    std::unique_ptr<Halo> halo_;
    std::optional<KeyedHistories> pending_;  // histories kept while the ghosts are dropped
    double max_radius_ = 0;                  // the largest over all ranks, at the last rebuild
    double halo_seconds_ = 0, rebuild_seconds_ = 0;
};

}  // namespace demmat
