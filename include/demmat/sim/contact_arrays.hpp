#pragma once
// The contacts of the current state as columns, one entry per contact (World::contacts): what
// the contact frames, Python's contacts(), the scenario's overlap probe and the tests read.
// Plain data: the force loop that fills it is compiled in the engine for every law
// (sim/contact_arrays.cpp), so a reader instantiates no law. 154 bytes a contact.
#include <cstddef>
#include <vector>

#include "demmat/core/vec3.hpp"

namespace demmat {

struct ContactArrays {
    std::vector<std::size_t> particle;    // the slot of i (an owned particle)
    // the slot of j (a ghost's, distributed or across a periodic seam, when >= particles().owned),
    // or -1 - wall index for a contact with a wall
    std::vector<std::ptrdiff_t> partner;
    std::vector<Vec3> point;          // the contact point, x_i + d_cij (eq 5: R_i - h/2 from i along -n)
    std::vector<Vec3> normal;         // n_ij, unit, from the partner towards i (eq 3)
    std::vector<double> overlap;      // h, m (negative for a stretched cohesive contact)
    std::vector<Vec3> velocity;       // of i relative to the partner at the contact point (eqs 6-8), m/s
    std::vector<double> normal_force; // the law's signed normal force, N (positive: repulsive)
    std::vector<Vec3> force;          // the whole force on i from the partner, N
    std::vector<Vec3> couple;         // the rolling couple on i (-couple on the partner), N m; zero without one
    std::vector<char> sliding;        // 1 where the contact is at the Coulomb limit

    std::size_t size() const { return particle.size(); }
    bool empty() const { return particle.empty(); }
    static bool is_wall(std::ptrdiff_t partner) { return partner < 0; }
    static std::size_t wall_of(std::ptrdiff_t partner) { return static_cast<std::size_t>(-1 - partner); }
    // contact k's force projected on its normal, and the rest (what the frames and Python show)
    Vec3 normal_part(std::size_t k) const { return dot(force[k], normal[k]) * normal[k]; }
    Vec3 tangential_part(std::size_t k) const { return force[k] - normal_part(k); }

    void reserve(std::size_t n) {
        particle.reserve(n), partner.reserve(n), point.reserve(n), normal.reserve(n);
        overlap.reserve(n), velocity.reserve(n), normal_force.reserve(n), force.reserve(n);
        couple.reserve(n), sliding.reserve(n);
    }
};

}  // namespace demmat
