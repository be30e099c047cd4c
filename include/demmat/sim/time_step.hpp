#pragma once
// Time-step helpers (section 3.4, eq 42).
//  - Cundall & Strack's critical step dt_c = 2 sqrt(m / k) for a mass m on a spring k (eq 42).
//  - Collision time T_c of one pair: Hooke (linear spring-dashpot, closed form) and Hertz
//    (Hertz theory: h_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5), T_c = c h_max / v with
//    c = 2 Gamma(7/5) Gamma(1/2) / Gamma(9/10) = 2.9432). Hertz's T_c depends on the impact
//    speed, so the helpers take one.
//  - Rayleigh step dt_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766) (Li et al.'s fit), the
//    usual bound for shear waves crossing a particle.
// The paper's accuracy criterion is dt <= T_c / 30.
#include <optional>
#include <string>
#include <vector>

#include "demmat/model/law_choice.hpp"
#include "demmat/model/material.hpp"

namespace demmat {

class World;

double cundall_strack_step(double mass, double stiffness);
double hooke_collision_time(const PairParams& p, double r_eff, double m_eff, bool with_damping = true);
double hertz_max_overlap(const PairParams& p, double r_eff, double m_eff, double impact_speed);
double hertz_collision_time(const PairParams& p, double r_eff, double m_eff, double impact_speed);
double rayleigh_step(double radius, double density, double shear_modulus, double poisson_ratio);

// The collision time of one contact under the run's normal law (its NormalSlot::collision_time).
double collision_time(const LawChoice& law, const PairParams& p, double r_eff, double m_eff, double impact_speed);
// The same for a law that differs from the paper's in its normal law only.
double collision_time(NormalModel normal, const PairParams& p, double r_eff, double m_eff, double impact_speed);

struct TimeStepAdvice {
    std::string stiffest_pair;   // e.g. "grain-grain" or "grain-wall:floor"
    double impact_speed = 0;     // m/s, as given
    double collision_time = 0;   // s, T_c of the stiffest pair
    double critical_step = 0;    // s, Cundall-Strack step of that pair at its largest stiffness
    double rayleigh_step = 0;    // s, smallest over the particle materials
    double recommended() const { return collision_time / 30.0; }
};

// Looks at every material pair present (particle-particle and particle-wall, with the smallest
// particle of each material, which has the shortest T_c under both laws; of several alike, the
// lightest). In a distributed world it looks at every rank's particles and is collective;
// this_rank_only looks at this rank's alone (for a message one rank writes).
// incoming: spheres the run will add that the world does not hold yet (each pour's smallest,
// of its material, with the material's density), considered as if present: a scenario that only
// pours has no T_c otherwise.
struct IncomingSphere {
    int material = 0;
    double radius = 0;  // m
};
TimeStepAdvice advise_time_step(const World& world, double impact_speed, bool this_rank_only = false,
                                const std::vector<IncomingSphere>& incoming = {});

// The warnings of the law's slots' own time-step rules (a slot's time_step_warning: EPSD's
// dt <= T_c/40 at large mu_r), for a step dt and the collision time of the stiffest pair.
std::vector<std::string> slot_time_step_warnings(const LawChoice& law, const MaterialTable& materials, double dt,
                                                 double collision_time);

// A warning with the numbers when dt exceeds T_c/30 of the stiffest pair; nothing otherwise.
std::optional<std::string> time_step_warning(const World& world, double dt, double impact_speed);

}  // namespace demmat
