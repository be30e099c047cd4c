#pragma once
// Owns the cell grid and the two Verlet lists and decides when to rebuild them: when the
// largest particle displacement since the last build, d_p, plus the larger of d_p and the
// farthest any point of a wall has moved, d_w (its translation, plus what its turn moves:
// Wall::travel_since), exceeds the skin. (Two particles approach each other by at most 2 d_p,
// a particle and a wall by at most d_p + d_w.) That is the usual half-skin rule for pairs,
// extended to moving walls.
#include <optional>
#include <vector>

#include "demmat/geometry/wall.hpp"
#include "demmat/neighbor/cell_grid.hpp"
#include "demmat/neighbor/pair_list.hpp"
#include "demmat/neighbor/wall_list.hpp"
#include "demmat/particles/particles.hpp"

namespace demmat {

class NeighborSearch {
public:
    explicit NeighborSearch(double skin = 0.0) : skin_(skin) {}

    double skin() const { return skin_; }
    void set_skin(double skin) { skin_ = skin; invalidate(); }
    // OpenMP threads for the displacement check and the pair list build (the lists built are
    // the same for any thread count)
    void set_threads(int threads) { threads_ = threads < 1 ? 1 : threads; }
    // The history record's width (ContactLaw::history_width); a change drops the lists.
    void set_history_width(std::size_t width) {
        if (width == pairs_.history_width()) return;
        discard();
        pairs_.set_history_width(width);
        walls_.set_history_width(width);
    }
    // How far beyond touching a contact can last (a cohesive law's pull-off separation, m):
    // k R_max^(1/3), k set here (0: contacts end at touching), R_max the largest radius at the
    // build. The lists reach that much farther, so that a contact stretched to it is still
    // listed; the skin rule for rebuilds is unchanged. A larger k than the lists were built
    // with rebuilds them; a smaller one keeps them (they reach farther than needed).
    void set_contact_reach_coefficient(double k) {
        if (k > built_reach_coefficient_) invalidate();
        reach_coefficient_ = k;
    }
    double contact_reach() const { return built_reach_; }
    // Forces a rebuild at the next update (particles added or removed, walls changed).
    void invalidate() { valid_ = false; }
    // Forces a rebuild and drops the lists with their histories, for when the slots have been
    // permuted: a rebuild carries history from the previous list by slot, which would then
    // hand one pair's history to another. Frees their memory too, before the rebuild.
    void discard() {
        valid_ = false;
        pairs_.release();
        walls_.release();
    }

    // The particles were reordered, new slot k holding old slot order[k]: valid lists follow
    // them, with their histories and the positions they were built at, so that no rebuild is
    // needed (a rebuild after a sort cost as much as the sort's other parts together).
    // Invalid lists are discarded.
    void permute(const std::vector<std::size_t>& order);

    // Rebuilds the lists if needed; returns true when it did. owned_move2: the largest squared
    // move of the owned particles since the build, if already measured (largest_move2).
    bool update(const ParticleStore& particles, const std::vector<Wall>& walls,
                std::optional<double> owned_move2 = std::nullopt);
    // The skin rule alone (over the owned particles: ghosts move with their owners), and the
    // rebuild alone, with the largest radius given: a distributed run decides both over all
    // ranks, and moves particles between them in between (parallel/domain_exchange.cpp).
    bool needs_rebuild(const ParticleStore& particles, const std::vector<Wall>& walls,
                       std::optional<double> owned_move2 = std::nullopt) const;
    // Whether the lists were built for these particles (valid, and as many slots), so that
    // largest_move2 means something.
    bool tracks(const ParticleStore& particles) const {
        return valid_ && position_at_build_.size() == particles.size();
    }
    // The largest |x - x_build|^2 over slots [begin, end), NaN if one is not a number: the skin
    // rule's scan for one block, for a pass that has the positions at hand (the integrator's
    // predictor, sim/step_passes.hpp); the largest over the blocks is needs_rebuild's owned_move2.
    double largest_move2(const ParticleStore& particles, std::size_t begin, std::size_t end) const;
    void rebuild(const ParticleStore& particles, const std::vector<Wall>& walls, double max_radius);
    // Particles appended since the lists were last built or appended to (a pour): their pairs
    // with every particle within the skin, and their wall candidates, added to the valid lists,
    // as a rebuild would list them, without searching the other particles again (a pour used to
    // rebuild at every step that inserts). Their positions join those of the build for the skin
    // rule: a pair listed at its distance now is listed soundly, as an old particle has moved
    // less since the build than the rule allows from it. False, nothing changed, where it
    // cannot: the lists not valid, ghosts, a new sphere larger than the cells were sized for, or
    // many appended since the build (the new ones are searched one against another).
    bool append(const ParticleStore& particles, const std::vector<Wall>& walls);
    std::size_t appends() const { return appends_; }
    // The cohesive reach the lists would get for a largest radius (0 for non-cohesive laws).
    double reach_for(double max_radius) const;

    // The build state, for checkpoints of runs with ghosts (sim/world_checkpoint.cpp).
    bool valid() const { return valid_; }
    const std::vector<Vec3>& positions_at_build() const { return position_at_build_; }
    const std::vector<Wall::Placement>& wall_placements_at_build() const { return wall_placement_at_build_; }
    void set_wall_placements_at_build(std::vector<Wall::Placement> p) { wall_placement_at_build_ = std::move(p); }

    PairList& pairs() { return pairs_; }
    const PairList& pairs() const { return pairs_; }
    WallList& wall_contacts() { return walls_; }
    const WallList& wall_contacts() const { return walls_; }
    std::size_t builds() const { return builds_; }

private:

    double skin_;
    double reach_coefficient_ = 0.0, built_reach_coefficient_ = 0.0, built_reach_ = 0.0;
    int threads_ = 1;
    bool valid_ = false;
    std::size_t builds_ = 0, appends_ = 0;
    double built_max_radius_ = 0;  // the cells' sizing radius at the build
    std::size_t built_count_ = 0;  // the slots in the cell grid (those of the build)
    static constexpr std::size_t kGridStale = ~std::size_t{0};  // after a permutation
    CellGrid grid_;
    PairList pairs_;
    WallList walls_;
    std::vector<Vec3> position_at_build_;
    std::vector<Wall::Placement> wall_placement_at_build_;  // a turning wall moves its points too
};

}  // namespace demmat
