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
#include "demmat/integrate/integrator.hpp"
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
    // where that largest overlap is: particle slots, and the partner's slot or -1 - wall index
    std::ptrdiff_t worst_particle = -1, worst_partner = -1;

    std::size_t contacts() const { return pair_contacts + wall_contacts; }
};

// Geometry of one contact: kinematics for the law and the lever arms of the torques.
struct ContactGeometry {
    ContactKinematics kin;
    Vec3 arm_i, arm_j;  // d_cij, d_cji (eq 5); arm_j unused for walls
};

// Sphere-sphere (eqs 1-8). False when the spheres do not overlap.
inline bool pair_geometry(const ParticleStore& p, std::size_t i, std::size_t j, ContactGeometry& g) {
    const Vec3 xij = p.position[i] - p.position[j];  // eq 1
    const double ri = p.radius[i], rj = p.radius[j], reach = ri + rj;
    const double d2 = norm2(xij);
    if (!(d2 < reach * reach) || d2 == 0.0) return false;
    const double dist = std::sqrt(d2);
    ContactKinematics& c = g.kin;
    c.normal = xij / dist;     // eq 3
    c.overlap = reach - dist;  // eq 2
    g.arm_i = -(ri - 0.5 * c.overlap) * c.normal;  // eq 5
    g.arm_j = (rj - 0.5 * c.overlap) * c.normal;
    c.velocity = (p.velocity[i] + cross(p.angular_velocity[i], g.arm_i)) -
                 (p.velocity[j] + cross(p.angular_velocity[j], g.arm_j));  // eqs 6-8
    c.r_eff = ri * rj / reach;
    c.m_eff = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
    return true;
}

// Sphere-wall: the wall is partner j with infinite radius and mass and a prescribed velocity.
inline bool wall_geometry(const ParticleStore& p, std::size_t i, const Wall& wall, ContactGeometry& g) {
    const double ri = p.radius[i];
    const WallProximity near = wall.proximity(p.position[i]);
    const double h = ri - near.distance;
    if (!(h > 0.0)) return false;
    ContactKinematics& c = g.kin;
    c.normal = near.normal;
    c.overlap = h;
    g.arm_i = -(ri - 0.5 * h) * c.normal;
    c.velocity = p.velocity[i] + cross(p.angular_velocity[i], g.arm_i) - wall.velocity();
    c.r_eff = ri;
    c.m_eff = p.mass[i];
    return true;
}

// Where one thread adds its pair forces: the particle arrays themselves (thread 0) or a
// scratch copy that is summed into them afterwards (threads 1..T-1). Each thread then owns
// what it writes, so the loop needs no atomics, and for a given thread count the sums are
// always made in the same order (bitwise reproducible).
struct ForceSink {
    Vec3* force;
    Vec3* torque;
    double* force_sum;
    int* contact_count;
};

struct ContactScratch {
    std::vector<Vec3> force, torque;
    std::vector<double> force_sum;
    std::vector<int> contact_count;
    void reset(std::size_t n) {
        force.assign(n, Vec3{});
        torque.assign(n, Vec3{});
        force_sum.assign(n, 0.0);
        contact_count.assign(n, 0);
    }
    ForceSink sink() { return {force.data(), torque.data(), force_sum.data(), contact_count.data()}; }
};

inline void note_overlap(ContactStats& stats, double ratio, std::size_t i, std::ptrdiff_t partner) {
    if (ratio <= stats.max_overlap_ratio) return;
    stats.max_overlap_ratio = ratio;
    stats.worst_particle = static_cast<std::ptrdiff_t>(i);
    stats.worst_partner = partner;
}

// Pair contacts of rows [begin, end) into one sink.
template <class Law>
void accumulate_pair_rows(ParticleStore& p, const MaterialTable& materials, PairList& pairs, std::size_t begin,
                          std::size_t end, double history_dt, ForceSink out, ContactStats& stats) {
    ContactGeometry g;
    for (std::size_t i = begin; i < end; ++i) {
        for (std::uint32_t e = pairs.row_begin(i); e < pairs.row_end(i); ++e) {
            const std::uint32_t j = pairs.partner(e);
            if (!pair_geometry(p, i, j, g)) {
                Vec3& h = pairs.history(e);
                if (!(h == Vec3{})) h = Vec3{};  // contact over: forget delta_t (eq 16)
                continue;
            }
            const auto f = Law::evaluate(materials.pair(p.material[i], p.material[j]), g.kin, pairs.history(e),
                                         history_dt);
            out.force[i] += f.force;
            out.force[j] -= f.force;
            out.torque[i] += cross(g.arm_i, f.force);
            out.torque[j] -= cross(g.arm_j, f.force);
            const double magnitude = norm(f.force);
            out.force_sum[i] += magnitude;
            out.force_sum[j] += magnitude;
            ++out.contact_count[i];
            ++out.contact_count[j];
            ++stats.pair_contacts;
            stats.sliding += f.sliding;
            note_overlap(stats, g.kin.overlap / std::min(p.radius[i], p.radius[j]), i, j);
        }
    }
}

// history_dt: the time over which the tangential history integrates this evaluation (dt in a
// step; 0 for the evaluation of the initial state, which must not advance history).
// threads > 1 splits the pair rows into that many static blocks, one per OpenMP thread, each
// with its scratch (resized here only when the particle count changes).
template <class Law>
ContactStats accumulate_contacts(ParticleStore& p, const MaterialTable& materials, NeighborSearch& search,
                                 std::vector<Wall>& walls, double history_dt, int threads = 1,
                                 std::vector<ContactScratch>* scratch = nullptr) {
    ContactStats stats;
    PairList& pairs = search.pairs();
    const std::size_t rows = pairs.rows();
    const ForceSink direct{p.force.data(), p.torque.data(), p.force_sum.data(), p.contact_count.data()};
    if (threads <= 1 || !scratch || rows < kParallelMinimum) {
        accumulate_pair_rows<Law>(p, materials, pairs, 0, rows, history_dt, direct, stats);
    } else {
        scratch->resize(static_cast<std::size_t>(threads));
        std::vector<ContactStats> part(static_cast<std::size_t>(threads));
        // equal row blocks: the partition, and so the order of every sum, depends only on the
        // particle count and the thread count, never on how long the lists happen to be, so a
        // run restarted from a checkpoint (with freshly built lists) continues bitwise
        std::vector<std::size_t> bounds(static_cast<std::size_t>(threads) + 1);
        for (int t = 0; t <= threads; ++t)
            bounds[static_cast<std::size_t>(t)] = rows * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
#pragma omp parallel num_threads(threads)
        {
#pragma omp for schedule(static, 1)
            for (int t = 0; t < threads; ++t) {
                const auto ut = static_cast<std::size_t>(t);
                ForceSink sink = direct;
                if (t > 0) {
                    (*scratch)[ut].reset(p.size());
                    sink = (*scratch)[ut].sink();
                }
                accumulate_pair_rows<Law>(p, materials, pairs, bounds[ut], bounds[ut + 1], history_dt, sink, part[ut]);
            }
#pragma omp for schedule(static)
            for (std::size_t i = 0; i < p.size(); ++i)
                for (int t = 1; t < threads; ++t) {
                    const auto& s = (*scratch)[static_cast<std::size_t>(t)];
                    p.force[i] += s.force[i];
                    p.torque[i] += s.torque[i];
                    p.force_sum[i] += s.force_sum[i];
                    p.contact_count[i] += s.contact_count[i];
                }
        }
        for (const auto& s : part) {
            stats.pair_contacts += s.pair_contacts;
            stats.sliding += s.sliding;
            if (s.max_overlap_ratio > stats.max_overlap_ratio) {
                stats.max_overlap_ratio = s.max_overlap_ratio;
                stats.worst_particle = s.worst_particle;
                stats.worst_partner = s.worst_partner;
            }
        }
    }

    // walls: serial, since a particle in a corner touches several walls
    ContactGeometry g;
    WallList& list = search.wall_contacts();
    for (std::size_t w = 0; w < walls.size(); ++w) {
        Wall& wall = walls[w];
        const Vec3 wall_point = wall.reference_point();
        for (std::uint32_t e = list.begin(w); e < list.end(w); ++e) {
            const std::uint32_t i = list.particle(e);
            if (!wall_geometry(p, i, wall, g)) {
                list.history(e) = Vec3{};
                continue;
            }
            const auto f = Law::evaluate(materials.pair(p.material[i], wall.material()), g.kin, list.history(e),
                                         history_dt);
            p.force[i] += f.force;
            p.torque[i] += cross(g.arm_i, f.force);
            wall.force -= f.force;
            wall.torque -= cross(p.position[i] + g.arm_i - wall_point, f.force);
            p.force_sum[i] += norm(f.force);
            ++p.contact_count[i];
            ++stats.wall_contacts;
            stats.sliding += f.sliding;
            note_overlap(stats, g.kin.overlap / p.radius[i], i, -1 - static_cast<std::ptrdiff_t>(w));
        }
    }
    return stats;
}

// Calls fn(slot_i, partner, geometry, force) for every current contact, partner being the
// slot of j or -1 - wall index, with the force the law gives now (history read, not advanced).
// For output; not on the step path.
template <class Law, class Fn>
void visit_contacts(const ParticleStore& p, const MaterialTable& materials, NeighborSearch& search,
                    const std::vector<Wall>& walls, Fn&& fn) {
    ContactGeometry g;
    const PairList& pairs = search.pairs();
    for (std::size_t i = 0; i < pairs.rows(); ++i)
        for (std::uint32_t e = pairs.row_begin(i); e < pairs.row_end(i); ++e) {
            const std::uint32_t j = pairs.partner(e);
            if (!pair_geometry(p, i, j, g)) continue;
            Vec3 history = pairs.history(e);
            const auto f = Law::evaluate(materials.pair(p.material[i], p.material[j]), g.kin, history, 0.0);
            fn(i, static_cast<std::ptrdiff_t>(j), g, f);
        }
    WallList& list = search.wall_contacts();
    for (std::size_t w = 0; w < walls.size(); ++w)
        for (std::uint32_t e = list.begin(w); e < list.end(w); ++e) {
            const std::uint32_t i = list.particle(e);
            if (!wall_geometry(p, i, walls[w], g)) continue;
            Vec3 history = list.history(e);
            const auto f = Law::evaluate(materials.pair(p.material[i], walls[w].material()), g.kin, history, 0.0);
            fn(static_cast<std::size_t>(i), -1 - static_cast<std::ptrdiff_t>(w), g, f);
        }
}

// Elastic energy stored in the normal springs of all current contacts (tangential springs
// are not included: Mindlin's spring with a varying stiffness has no simple potential).
template <class Law>
double normal_elastic_energy(const ParticleStore& p, const MaterialTable& materials, NeighborSearch& search,
                             const std::vector<Wall>& walls) {
    using Normal = typename Law::normal_model;
    double energy = 0;
    ContactGeometry g;
    const PairList& pairs = search.pairs();
    for (std::size_t i = 0; i < pairs.rows(); ++i)
        for (std::uint32_t e = pairs.row_begin(i); e < pairs.row_end(i); ++e) {
            const std::uint32_t j = pairs.partner(e);
            if (pair_geometry(p, i, j, g))
                energy += Normal::energy(materials.pair(p.material[i], p.material[j]), g.kin.r_eff, g.kin.overlap);
        }
    WallList& list = search.wall_contacts();
    for (std::size_t w = 0; w < walls.size(); ++w)
        for (std::uint32_t e = list.begin(w); e < list.end(w); ++e) {
            const std::uint32_t i = list.particle(e);
            if (wall_geometry(p, i, walls[w], g))
                energy += Normal::energy(materials.pair(p.material[i], walls[w].material()), g.kin.r_eff, g.kin.overlap);
        }
    return energy;
}

}  // namespace demmat
