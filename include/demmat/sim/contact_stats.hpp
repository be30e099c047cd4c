#pragma once
// What a force pass reports besides the forces (World::contact_stats): contact counts, the
// largest overlap and where it is, and the energy budget's rates. Plain data: the force loop
// that measures them (sim/contact_pass.hpp) is private to the engine.
#include <cstddef>

namespace demmat {

// What the contacts take from the bodies' motion, and what the walls put in, W (the energy
// budget, docs/models.md: World integrates them over the steps).
struct ContactPower {
    double normal_damping = 0, tangential_damping = 0, friction = 0, rolling = 0;
    double wall = 0;  // the work rate of the walls on the particles
    double stiffening = 0;  // what springs gain from their stiffness changing (Mindlin, EPSD)
    void add(const ContactPower& o) {
        normal_damping += o.normal_damping;
        tangential_damping += o.tangential_damping;
        friction += o.friction;
        rolling += o.rolling;
        wall += o.wall;
        stiffening += o.stiffening;
    }
};

struct ContactStats {
    std::size_t pair_contacts = 0;
    std::size_t wall_contacts = 0;
    std::size_t sliding = 0;
    double max_overlap_ratio = 0;  // largest h / min(R_i, R_j)
    // where that largest overlap is: particle slots, and the partner's slot or -1 - wall index
    std::ptrdiff_t worst_particle = -1, worst_partner = -1;
    ContactPower power;

    std::size_t contacts() const { return pair_contacts + wall_contacts; }
};

}  // namespace demmat
