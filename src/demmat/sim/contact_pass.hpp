#pragma once
// The force loop: contact geometry (eqs 1-8) for every listed pair and particle-wall
// candidate, the composed contact law (eqs 18-27), and the accumulation of forces, torques
// (eq 32) and f_i (eq 44). Specialised at compile time for one law; allocation-free.
//
// Each pair's force is computed once and added to i and subtracted from j, so Newton's third
// law holds to the last bit. Torques: T_i = d_cij x F_ij with d_cij = -(R_i - h/2) n_ij (eq 5),
// and T_j = d_cji x F_ji with d_cji = +(R_j - h/2) n_ij.
#include <algorithm>
#include <cmath>
#include <vector>

#include "demmat/geometry/wall.hpp"
#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"
#include "demmat/neighbor/neighbor_search.hpp"
#include "demmat/sim/particles.hpp"

namespace demmat {

struct ContactStats {
    std::size_t pair_contacts = 0;
    std::size_t wall_contacts = 0;
    std::size_t sliding = 0;
    double max_overlap_ratio = 0;  // largest h / min(R_i, R_j)
};

// history_dt: the time over which the tangential history integrates this evaluation (dt in a
// step; 0 for the evaluation of the initial state, which must not advance history).
template <class Law>
ContactStats accumulate_contacts(ParticleStore& p, const MaterialTable& materials, NeighborSearch& search,
                                 std::vector<Wall>& walls, double history_dt) {
    ContactStats stats;
    PairList& pairs = search.pairs();
    for (std::size_t i = 0; i < pairs.rows(); ++i) {
        const Vec3 xi = p.position[i];
        const double ri = p.radius[i], mi = p.mass[i];
        for (std::uint32_t e = pairs.row_begin(i); e < pairs.row_end(i); ++e) {
            const std::uint32_t j = pairs.partner(e);
            const Vec3 xij = xi - p.position[j];  // eq 1
            const double rj = p.radius[j];
            const double reach = ri + rj;
            const double d2 = norm2(xij);
            if (!(d2 < reach * reach) || d2 == 0.0) {
                pairs.history(e) = Vec3{};  // contact over: forget delta_t (eq 16)
                continue;
            }
            const double dist = std::sqrt(d2);
            ContactKinematics c;
            c.normal = xij / dist;     // eq 3
            c.overlap = reach - dist;  // eq 2
            const Vec3 arm_i = -(ri - 0.5 * c.overlap) * c.normal;  // eq 5
            const Vec3 arm_j = (rj - 0.5 * c.overlap) * c.normal;
            c.velocity = (p.velocity[i] + cross(p.angular_velocity[i], arm_i)) -
                         (p.velocity[j] + cross(p.angular_velocity[j], arm_j));  // eqs 6-8
            c.r_eff = ri * rj / reach;
            const double mj = p.mass[j];
            c.m_eff = mi * mj / (mi + mj);
            const auto f = Law::evaluate(materials.pair(p.material[i], p.material[j]), c, pairs.history(e),
                                         history_dt);
            p.force[i] += f.force;
            p.force[j] -= f.force;
            p.torque[i] += cross(arm_i, f.force);
            p.torque[j] -= cross(arm_j, f.force);
            const double magnitude = norm(f.force);
            p.force_sum[i] += magnitude;
            p.force_sum[j] += magnitude;
            ++p.contact_count[i];
            ++p.contact_count[j];
            ++stats.pair_contacts;
            stats.sliding += f.sliding;
            stats.max_overlap_ratio = std::max(stats.max_overlap_ratio, c.overlap / std::min(ri, rj));
        }
    }

    WallList& list = search.wall_contacts();
    for (std::size_t w = 0; w < walls.size(); ++w) {
        Wall& wall = walls[w];
        const Vec3 wall_velocity = wall.velocity(), wall_point = wall.reference_point();
        for (std::uint32_t e = list.begin(w); e < list.end(w); ++e) {
            const std::uint32_t i = list.particle(e);
            const double ri = p.radius[i];
            const WallProximity near = wall.proximity(p.position[i]);
            const double h = ri - near.distance;
            if (!(h > 0.0)) {
                list.history(e) = Vec3{};
                continue;
            }
            ContactKinematics c;
            c.normal = near.normal;
            c.overlap = h;
            const Vec3 arm = -(ri - 0.5 * h) * c.normal;
            c.velocity = p.velocity[i] + cross(p.angular_velocity[i], arm) - wall_velocity;
            c.r_eff = ri;         // infinite wall radius
            c.m_eff = p.mass[i];  // infinite wall mass
            const auto f = Law::evaluate(materials.pair(p.material[i], wall.material()), c, list.history(e),
                                         history_dt);
            p.force[i] += f.force;
            p.torque[i] += cross(arm, f.force);
            wall.force -= f.force;
            wall.torque -= cross(p.position[i] + arm - wall_point, f.force);
            p.force_sum[i] += norm(f.force);
            ++p.contact_count[i];
            ++stats.wall_contacts;
            stats.sliding += f.sliding;
            stats.max_overlap_ratio = std::max(stats.max_overlap_ratio, h / ri);
        }
    }
    return stats;
}

// Elastic energy stored in the normal springs of all current contacts (tangential springs
// are not included: Mindlin's spring with a varying stiffness has no simple potential).
template <class Law>
double normal_elastic_energy(const ParticleStore& p, const MaterialTable& materials, NeighborSearch& search,
                             const std::vector<Wall>& walls) {
    using Normal = typename Law::normal_model;
    double energy = 0;
    const PairList& pairs = search.pairs();
    for (std::size_t i = 0; i < pairs.rows(); ++i)
        for (std::uint32_t e = pairs.row_begin(i); e < pairs.row_end(i); ++e) {
            const std::uint32_t j = pairs.partner(e);
            const double reach = p.radius[i] + p.radius[j];
            const double h = reach - norm(p.position[i] - p.position[j]);
            if (h > 0)
                energy += Normal::energy(materials.pair(p.material[i], p.material[j]),
                                         p.radius[i] * p.radius[j] / reach, h);
        }
    WallList& list = search.wall_contacts();
    for (std::size_t w = 0; w < walls.size(); ++w)
        for (std::uint32_t e = list.begin(w); e < list.end(w); ++e) {
            const std::uint32_t i = list.particle(e);
            const double h = p.radius[i] - walls[w].proximity(p.position[i]).distance;
            if (h > 0) energy += Normal::energy(materials.pair(p.material[i], walls[w].material()), p.radius[i], h);
        }
    return energy;
}

}  // namespace demmat
