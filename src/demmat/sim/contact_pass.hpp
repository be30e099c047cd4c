#pragma once
// The force loop: contact geometry (eqs 1-8) for every listed pair and particle-wall
// candidate, the composed contact law (eqs 18-27), and the accumulation of forces, torques
// (eq 32) and f_i (eq 44). Specialised at compile time for one law; allocation-free.
// A private header of the engine: its laws are instantiated in the engine's own files
// (sim/force_pass_*.cpp, sim/contact_arrays.cpp), with the engine's flags.
//
// Each pair's force is computed once and added to i and subtracted from j, so Newton's third
// law holds to the last bit. Torques: T_i = d_cij x F_ij with d_cij = -(R_i - h/2) n_ij (eq 5;
// R_i instead with contact.lever_arm = "radius": the arms come from LeverArm, model/lever_arm.hpp),
// and T_j = d_cji x F_ji with d_cji = +(R_j - h/2) n_ij. Both arms lie along n_ij, so both
// torques are multiples of the one product n_ij x F_ij: T_i = -(R_i - h/2) n x F and
// T_j = -(R_j - h/2) n x F; likewise the rotational parts of eqs 6-8 combine into one product,
// w_i x d_cij - w_j x d_cji = -((R_i - h/2) w_i + (R_j - h/2) w_j) x n. Two cross products per
// contact instead of four.
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <vector>


#include "demmat/core/inline.hpp"
#include "demmat/core/parallel.hpp"
#include "demmat/geometry/wall.hpp"
#include "demmat/integrate/integrator.hpp"
#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/contact_law.hpp"
#include "demmat/model/damping_viscous.hpp"
#include "demmat/model/material.hpp"
#include "demmat/model/normal_hertz.hpp"
#include "demmat/model/tangential_kohring_mindlin.hpp"
#include "demmat/neighbor/neighbor_search.hpp"
#include "demmat/particles/particles.hpp"
#include "demmat/sim/contact_stats.hpp"
#include "demmat/sim/pair_tile.hpp"

namespace demmat {

// Adds one contact's rates to `power`, from its force and its record after the evaluation over dt.
template <class Law>
void note_power(ContactPower& power, const PairParams& p, const ContactKinematics& c, const ContactForce& f,
                const Vec3* record, double dt) {
    power.normal_damping += f.normal_damping_power();  // -(F_n - F_e) v_n, the dashpot's part
    power.tangential_damping += f.tangential_damping_power();
    power.friction += f.friction_power;
    power.rolling += f.rolling_power;
    // a static contact's spring before the increment: delta_t - v_t dt (as projected)
    const double before2 = f.spring_before2 >= 0 ? f.spring_before2 : norm2(record[0] - f.tangential_velocity * dt);
    power.stiffening += Law::tangential_model::stiffening_power(p, c, f.normal_velocity, dt, before2);
    if constexpr (Law::rolling_model::has_history) {
        using Normal = typename Law::normal_model;
        ContactKinematics old = c;  // a step ago: overlap h + v_n dt
        old.overlap = std::max(c.overlap + f.normal_velocity * dt, 0.0);
        old.contact_radius = std::sqrt(c.r_eff * old.overlap);
        power.stiffening += Law::rolling_model::stiffening_power(p, c, Normal::secant_stiffness(p, c),
                                                                 Normal::secant_stiffness(p, old), dt,
                                                                 f.rolling_before2);
    }
}

// Geometry of one contact: kinematics for the law and the lever arms of the torques.
struct ContactGeometry {
    // the run's lever-arm rule (model/lever_arm.hpp, MaterialTable::lever_arm()): required, so
    // that no pass can compute arms by another rule than the step's
    explicit ContactGeometry(LeverArm rule) : lever(rule) {}
    LeverArm lever;
    ContactKinematics kin;
    double lever_i = 0, lever_j = 0;  // |d_cij| = R_i - h/2 and |d_cji| = R_j - h/2 (eq 5, or R); lever_j unused for walls
    Vec3 arm_i() const { return -lever_i * kin.normal; }  // d_cij, where the contact point lies from i
};

// The particle arrays the geometry reads, as raw pointers taken once per pass: the force loop
// stores into other arrays of doubles, and through a ParticleStore& the compiler would have to
// reload every vector's data pointer after each store.
struct ParticleView {
    const Vec3 *position, *velocity, *angular_velocity;
    const double *radius, *mass, *inertia;
    const int* material;
    explicit ParticleView(const ParticleStore& p)
        : position(p.position.data()), velocity(p.velocity.data()), angular_velocity(p.angular_velocity.data()),
          radius(p.radius.data()), mass(p.mass.data()), inertia(p.inertia.data()), material(p.material.data()) {}
};

// I + m l^2, a sphere's moment of inertia about its contact point (the rolling inertia's terms)
inline double inertia_about_contact(const ParticleView& p, std::size_t i, double lever) {
    return p.inertia[i] + p.mass[i] * lever * lever;
}

// Sphere-sphere (eqs 1-8). False when the spheres do not overlap, or with a law whose
// contacts outlast touching (JKR) when they are farther apart than `extra` (the contact
// reach; 0 for every other law, which the compiler then folds away). False too at zero
// distance, where eq 3 has no normal: the lists record such a pair and the step refuses the
// state (PairList::coincident, World::local_instability). The overlap is negative
// for such a stretched contact, and its Hertz contact radius 0.
template <bool kRolling = false>
DEMMAT_ALWAYS_INLINE bool pair_geometry(const ParticleView& p, std::size_t i, std::size_t j, ContactGeometry& g,
                          double extra = 0.0) {
    const Vec3 xij = p.position[i] - p.position[j];  // eq 1
    const double ri = p.radius[i], rj = p.radius[j], reach = ri + rj, contact_reach = reach + extra;
    const double d2 = norm2(xij);
    if (!(d2 < contact_reach * contact_reach) || d2 == 0.0) return false;
    const double dist = std::sqrt(d2);
    ContactKinematics& c = g.kin;
    c.normal = xij * (1.0 / dist);  // eq 3
    c.overlap = reach - dist;       // eq 2
    g.lever_i = g.lever.of(ri, c.overlap);  // eq 5
    g.lever_j = g.lever.of(rj, c.overlap);
    c.velocity = (p.velocity[i] - p.velocity[j]) -
                 cross(g.lever_i * p.angular_velocity[i] + g.lever_j * p.angular_velocity[j], c.normal);  // eqs 6-8
    // R_ij = Ri Rj / (Ri + Rj) and m_ij = mi mj / (mi + mj) from one division
    const double mi = p.mass[i], mj = p.mass[j], msum = mi + mj;
    const double inv = 1.0 / (reach * msum);
    c.r_eff = ri * rj * msum * inv;
    c.m_eff = mi * mj * reach * inv;
    c.contact_radius = std::sqrt(c.r_eff * (extra > 0.0 ? std::max(c.overlap, 0.0) : c.overlap));
    if constexpr (kRolling) {  // the rolling law's inputs, for it only (a division per contact)
        c.relative_spin = p.angular_velocity[i] - p.angular_velocity[j];
        const double ii = inertia_about_contact(p, i, g.lever_i), ij = inertia_about_contact(p, j, g.lever_j);
        c.rolling_inertia = ii * ij / (ii + ij);
    }
    return true;
}

// Sphere-wall: the wall is partner j with infinite radius and mass and a prescribed velocity.
// A turning wall's velocity is that of its material at the contact point, v + omega x (C - pivot),
// C taken where the sphere's own velocity is (its centre plus arm_i), so both sides of eq 6 are
// at one point.
// The kinematics of a sphere-wall contact of overlap h = R_i - near.distance (near: the wall's
// nearest point, wall.proximity(x_i)), whatever its sign.
template <bool kRolling = false>
DEMMAT_ALWAYS_INLINE void wall_kinematics(const ParticleView& p, std::size_t i, const Wall& wall,
                                          const WallProximity& near, double h, ContactGeometry& g, double extra = 0.0) {
    const double ri = p.radius[i];
    ContactKinematics& c = g.kin;
    c.normal = near.normal;
    c.overlap = h;
    g.lever_i = g.lever.of(ri, h);
    c.velocity = p.velocity[i] - g.lever_i * cross(p.angular_velocity[i], c.normal) -
                 wall.velocity_at(p.position[i] + g.arm_i());
    c.r_eff = ri;
    c.m_eff = p.mass[i];
    c.contact_radius = std::sqrt(ri * (extra > 0.0 ? std::max(h, 0.0) : h));
    if constexpr (kRolling) {
        c.relative_spin = p.angular_velocity[i] - wall.angular_velocity();
        c.rolling_inertia = inertia_about_contact(p, i, g.lever_i);
    }
}

// Sphere i and the wall: false when they are apart (farther than `extra`, the contact reach of
// a law whose contacts outlast touching), else the contact's kinematics.
template <bool kRolling = false>
DEMMAT_ALWAYS_INLINE bool wall_geometry(const ParticleView& p, std::size_t i, const Wall& wall, ContactGeometry& g,
                                        double extra = 0.0) {
    const WallProximity near = wall.proximity(p.position[i]);
    const double h = p.radius[i] - near.distance;
    if (!(h > -extra)) return false;
    wall_kinematics<kRolling>(p, i, wall, near, h, g, extra);
    return true;
}

// Sphere-mesh: one contact the mesh found (geometry/mesh.hpp), otherwise as wall_geometry.
template <bool kRolling = false>
DEMMAT_ALWAYS_INLINE void mesh_contact_geometry(const ParticleView& p, std::size_t i, const Wall& wall, const MeshContact& found,
                                  ContactGeometry& g) {
    const double ri = p.radius[i];
    const double h = ri - found.distance;  // > 0: the mesh reports contacts closer than ri only
    ContactKinematics& c = g.kin;
    c.normal = found.normal;
    c.overlap = h;
    g.lever_i = g.lever.of(ri, h);
    c.velocity = p.velocity[i] - g.lever_i * cross(p.angular_velocity[i], c.normal) -
                 wall.velocity_at(p.position[i] + g.arm_i());
    c.r_eff = ri;
    c.m_eff = p.mass[i];
    c.contact_radius = std::sqrt(ri * std::max(h, 0.0));  // h <= 0: a stretched JKR contact
    if constexpr (kRolling) {
        c.relative_spin = p.angular_velocity[i] - wall.angular_velocity();
        c.rolling_inertia = inertia_about_contact(p, i, g.lever_i);
    }
}

// The slot (wall_list.hpp) whose history each of a sphere's m contacts with a mesh carries: the
// slot in use whose normal is nearest the contact's, among those not taken by an earlier
// contact, if the two normals are within 60 degrees (cosine > 0.5); else -1, a new contact.
// Where the paper is silent: a contact's normal turns by a tiny angle in one step (it passes a
// seam of a flat mesh unchanged and turns smoothly over a ridge), while two contacts of one
// sphere with one mesh have normals a groove's angle apart, so the nearest normal tells which
// was which; the 60 degree bound only keeps a contact that ends and another that starts
// elsewhere in the same step from sharing a spring.
inline void match_mesh_slots(const MeshContact* found, std::size_t m, const MeshSlot* slots, int* slot_of) {
    bool taken[kMaxMeshContacts] = {};
    for (std::size_t j = 0; j < m; ++j) {
        slot_of[j] = -1;
        double best = 0.5;
        for (std::size_t s = 0; s < kMaxMeshContacts; ++s) {
            if (taken[s] || slots[s].normal == Vec3{}) continue;
            const double c = dot(found[j].normal, slots[s].normal);
            if (c > best) {
                best = c;
                slot_of[j] = static_cast<int>(s);
            }
        }
        if (slot_of[j] >= 0) taken[slot_of[j]] = true;
    }
}

// After match_mesh_slots, on the step path: the slots of contacts that ended are freed (their
// history forgotten, eq 16) and each new contact gets a free slot.
inline void assign_mesh_slots(std::size_t m, MeshSlot* slots, int* slot_of) {
    bool kept[kMaxMeshContacts] = {};
    for (std::size_t j = 0; j < m; ++j)
        if (slot_of[j] >= 0) kept[slot_of[j]] = true;
    for (std::size_t s = 0; s < kMaxMeshContacts; ++s)
        if (!kept[s] && !(slots[s].normal == Vec3{})) slots[s] = MeshSlot{};
    std::size_t free = 0;
    for (std::size_t j = 0; j < m; ++j) {
        if (slot_of[j] >= 0) continue;
        while (kept[free]) ++free;
        kept[free] = true;
        slot_of[j] = static_cast<int>(free);
    }
}

// Where the force loop adds forces, torques, f_i (eq 44) and contact counts.
struct ForceArrays {
    Vec3* force;
    Vec3* torque;
    double* force_sum;
    int* contact_count;
    DEMMAT_ALWAYS_INLINE void add(std::size_t k, const Vec3& f, const Vec3& t, double magnitude) const {
        force[k] += f;
        torque[k] += t;
        force_sum[k] += magnitude;
        ++contact_count[k];
    }
    void clear(std::size_t begin, std::size_t end) const {
        if (begin >= end) return;
        const std::size_t n = end - begin;
        std::fill_n(components(force + begin), 3 * n, 0.0);
        std::fill_n(components(torque + begin), 3 * n, 0.0);
        std::fill_n(force_sum + begin, n, 0.0);
        std::fill_n(contact_count + begin, n, 0);
    }
};

// A pass's own slots [from, to), cleared a stretch at a time just ahead of the first addition
// into them, instead of all at the start: a block is tens of MB at 10^6 particles, which a
// clear in one go writes out to memory for the pass to read back, where a stretch cleared
// just ahead is still in the core's cache when the additions come (docs/performance.md,
// "Clearing the sums just ahead, and the positions' scan in the drift").
class ClearAhead {
public:
    ClearAhead(const ForceArrays& sums, std::size_t from, std::size_t to) : sums_(sums), cleared_(from), to_(to) {}
    // slots below `slot` (up to `to`) are cleared
    DEMMAT_ALWAYS_INLINE void reach(std::size_t slot) {
        if (slot > cleared_) advance(slot);
    }
    void finish() { advance(to_); }

private:
    static constexpr std::size_t kStretch = 256;  // slots cleared at a time, at least
    void advance(std::size_t slot) {
        const std::size_t next = std::min(to_, std::max(slot, cleared_ + kStretch));
        sums_.clear(cleared_, next);  // nothing once at `to`
        cleared_ = std::max(cleared_, next);
    }
    ForceArrays sums_;
    std::size_t cleared_, to_;
};

// A later thread's slots, from `split` on: the sums, and the list of the entries this pass
// touched (in the order first touched), so that only those are added in and cleared again
// (ContactScratch walks a band most of whose entries were touched whole instead). The
// band reaches the farthest partner of any row of the block, which in the column order of the
// slots (neighbor/spatial_order.hpp) can be a whole row of columns, most of the later slots,
// while the contacts that reach into it are a narrow seam: zeroing and adding in the whole band
// was 3 % of a two-thread step at 10^5 in a profile, and not doing it saved 7-10 %. Skipping an
// untouched entry skips adding +0.0, which changes no sum (a sum that starts at +0.0 is never
// -0.0 in round-to-nearest).
struct BandArrays {
    ForceArrays sums;
    std::uint32_t* touched = nullptr;
    std::size_t* touched_count = nullptr;
    DEMMAT_ALWAYS_INLINE void add(std::size_t b, const Vec3& f, const Vec3& t, double magnitude) const {
        if (sums.contact_count[b] == 0) touched[(*touched_count)++] = static_cast<std::uint32_t>(b);
        sums.add(b, f, t, magnitude);
    }
};

// One thread's sink. The half list has j > i, so a thread given rows [begin, split) writes
// slots below `split` only for its own rows: those go straight into the particle arrays. Its
// partners at or beyond `split` belong to later threads' rows and go into a scratch band,
// indexed from `split`, that is added in afterwards. Each thread owns what it writes, so the
// loop needs no atomics, and the order of every sum depends only on the particle count and the
// thread count (bitwise reproducible, and across restarts). One thread has no band (split is
// the particle count).
struct ForceSink {
    ForceArrays own;
    BandArrays band;
    std::size_t split;
    // the results for partner j: its own slot below `split`, its band entry from there on
    DEMMAT_ALWAYS_INLINE void add_partner(std::size_t j, const Vec3& f, const Vec3& t, double magnitude) const {
        if (j < split) own.add(j, f, t, magnitude);
        else band.add(j - split, f, t, magnitude);
    }
    // a line of each sum add_partner(j, ..) writes, asked for ahead of the writes
    DEMMAT_ALWAYS_INLINE void prefetch_partner(std::size_t j) const {
        const ForceArrays& sums = j < split ? own : band.sums;
        const std::size_t slot = j < split ? j : j - split;
        __builtin_prefetch(sums.force + slot, 1);
        __builtin_prefetch(sums.torque + slot, 1);
        __builtin_prefetch(sums.force_sum + slot, 1);
        __builtin_prefetch(sums.contact_count + slot, 1);
    }
};

// The band's arrays keep their size between passes, all zero outside a pass: reset clears what
// the last pass wrote (after it was added in) and grows the arrays if needed. A band most of
// whose entries were touched (a small bed, one column of cells) is walked whole, in slot
// order, to add it in and to clear it; a sparse one by its list.
struct ContactScratch {
    std::vector<Vec3> force, torque;
    std::vector<double> force_sum;
    std::vector<int> contact_count;
    std::vector<std::uint32_t> touched;
    std::size_t touched_count = 0;
    std::size_t extent = 0;  // the entries of this pass's band
    std::size_t split = 0;   // slot of band entry 0
    bool dense() const { return 4 * touched_count > extent; }
    void reset(std::size_t from, std::size_t count) {
        if (dense()) {
            std::fill_n(force.begin(), extent, Vec3{});
            std::fill_n(torque.begin(), extent, Vec3{});
            std::fill_n(force_sum.begin(), extent, 0.0);
            std::fill_n(contact_count.begin(), extent, 0);
        } else {
            for (std::size_t k = 0; k < touched_count; ++k) {
                const std::uint32_t b = touched[k];
                force[b] = torque[b] = Vec3{};
                force_sum[b] = 0.0;
                contact_count[b] = 0;
            }
        }
        touched_count = 0;
        extent = count;
        split = from;
        if (force.size() < count) {
            force.resize(count);
            torque.resize(count);
            force_sum.resize(count);
            contact_count.resize(count);
            touched.resize(count);
        }
    }
    BandArrays arrays() {
        return {{force.data(), torque.data(), force_sum.data(), contact_count.data()}, touched.data(), &touched_count};
    }
};

// Counters kept in registers through a pass and merged at its end (a ContactStats& updated
// per contact would be stored to memory at every contact, since the force arrays could alias it).
struct OverlapWatch {
    double ratio = 0;
    std::ptrdiff_t particle = -1, partner = -1;
    // overlap / radius compared by a product: the division is done only for a new maximum
    void note(double overlap, double radius, std::size_t i, std::ptrdiff_t j) {
        if (!(overlap > ratio * radius)) return;
        ratio = overlap / radius;
        particle = static_cast<std::ptrdiff_t>(i);
        partner = j;
    }
};

inline void merge_into(ContactStats& stats, std::size_t pairs, std::size_t walls, std::size_t sliding,
                       const OverlapWatch& watch, const ContactPower& power) {
    stats.power.add(power);
    stats.pair_contacts += pairs;
    stats.wall_contacts += walls;
    stats.sliding += sliding;
    if (watch.ratio > stats.max_overlap_ratio) {
        stats.max_overlap_ratio = watch.ratio;
        stats.worst_particle = watch.particle;
        stats.worst_partner = watch.partner;
    }
}

// The record of a contact that ended is cleared (its history forgotten, eq 16).
template <class Law>
inline void forget(Vec3* record) {
    for (std::size_t k = 0; k < Law::history_width; ++k)
        if (!(record[k] == Vec3{})) record[k] = Vec3{};
}

// t + m, the torque of a contact force plus a rolling couple, for laws with rolling
// resistance only (adding a zero couple could turn a -0 torque into +0)
template <class Law>
inline Vec3 plus_couple(const Vec3& t, const Vec3& m) {
    if constexpr (Law::rolling_model::has_torque) return t + m;
    return t;
}

// The contact reach of the run's law: how far beyond touching its contacts can last (JKR), 0
// for any other law (a constant the geometry then folds away).
template <class Law>
double contact_reach(const NeighborSearch& search) {
    if constexpr (Law::outlasts_touching) return search.contact_reach();
    return 0.0;
}

// The laws the vectorised pair kernel evaluates (pair_tile.hpp): the paper's, with either
// sliding rule and any tangential stiffness, lever arm or force floor (those are numbers).
template <class Law>
inline constexpr bool kTiledLaw = false;
template <class Sliding>
inline constexpr bool kTiledLaw<ContactLaw<HertzNormal, ViscousNormalDamping, SpringCoulombTangential<Sliding>, NoRolling>> =
    true;

// What a tiled pass gives the kernel besides its lanes: the settings, and the pairs'
// parameters, given once where the run has one material (no gather per lane), else written
// into each lane.
template <class Law>
class TileParameters {
public:
    TileParameters(const MaterialTable& materials, double history_dt) : uniform_(materials.size() == 1) {
        settings_.lever_fraction = materials.lever_arm().overlap_fraction;
        settings_.dt = history_dt;
        settings_.spring_direction =
            std::is_same_v<typename Law::tangential_model, SpringCoulombTangential<SpringDirectionSliding>>;
        if (uniform_) {
            shared_ = values(materials.pair(0, 0));
            settings_.uniform = shared_.data();
        }
    }
    TileParameters(const TileParameters&) = delete;  // settings_ points into shared_
    TileParameters& operator=(const TileParameters&) = delete;
    const PairTileSettings& settings() const { return settings_; }
    bool uniform() const { return uniform_; }
    // lane k's parameters, in a tile that mixes materials
    void write(PairTile& tile, std::size_t k, const PairParams& pp) const {
        const auto v = values(pp);
        for (std::size_t f = 0; f < v.size(); ++f) tile[static_cast<PairTile::Field>(PairTile::e_eff + f)][k] = v[f];
    }

private:
    static std::array<double, 8> values(const PairParams& pp) {
        return {pp.e_eff, pp.g_eff, pp.gamma_n, pp.gamma_t, pp.friction, pp.kt_factor, pp.kt_constant,
                pp.normal_force_floor};
    }
    PairTileSettings settings_;
    std::array<double, 8> shared_{};
    bool uniform_;
};

// From this many particles on, the force loop prefetches the partners' data: the kernels gather
// 88 bytes a particle, 5.8 MB here, beyond a core's L2 (1-2 MB on today's servers), where below
// it (10^4 particles, 0.9 MB) the prefetches are instructions for nothing (1-5 % slower).
inline constexpr std::size_t kPrefetchFromRows = 65536;

// The partners of list entries [from, to): a line of each array the kernels gather of them and
// of each sum their results go into. From L3 or memory (10^5, 10^6 particles) the gathers and
// the additions would otherwise wait for them one miss at a time (docs/performance.md,
// "Prefetching the next batch's partners").
DEMMAT_ALWAYS_INLINE void prefetch_partners(const PackedSlots& packed, const std::uint32_t* partner,
                                            const ForceSink& sink, std::size_t from, std::size_t to) {
    for (std::size_t k = from; k < to; ++k) {
        const std::uint32_t j = partner[k];
        // prefetcht0, as hwy::Prefetch (a public header includes no third-party header)
        __builtin_prefetch(packed.sphere + 4 * std::size_t{j}, 0, 3);  // centre and radius, one aligned 32 bytes
        __builtin_prefetch(packed.motion + 8 * std::size_t{j}, 0, 3);  // velocity, mass, spin: one line
        sink.prefetch_partner(j);
    }
}

// Pair contacts of rows [begin, end) into one sink, through the vectorised kernel, in two
// vector passes that read the particle arrays themselves (no copy of them): the rows' entries,
// `capacity` at a time, are tested (filter_touching), the touching pairs queued in list order
// with what the test read of them and the records of the others forgotten; each tile's worth of
// queued pairs is evaluated (evaluate_queued) and its results added in list order (the order of
// accumulate_pair_rows, whose bits they are; the sink's own slots cleared as there). Copying
// each pair's inputs into the tile by scalar stores, as this did before, was half of a step at
// 10^5 particles.
template <class Law>
void accumulate_pair_rows_tiled(const ParticleView& p, const MaterialTable& materials, PairList& pairs,
                                std::size_t begin, std::size_t end, double history_dt, const ForceSink& out,
                                ContactStats& stats, PairTile& tile, PairQueue& queue, const PackedSlots& packed) {
    static_assert(Law::history_width == 1);
    static_assert(sizeof(Vec3) == 3 * sizeof(double));
    assert(packed && "the tiled path reads the packed rows (pack_spheres, pack_motions)");
    using T = PairTile;
    constexpr std::size_t C = T::capacity;
    const PairList::View list = pairs.view();
    const MaterialTable::PairView pair_params = materials.pair_view();
    const TileParameters<Law> params(materials, history_dt);
    const PairTileSettings& settings = params.settings();
    const bool uniform = params.uniform();
    const PairSources src{packed, reinterpret_cast<const double*>(list.history)};
    std::int64_t forgotten[C + kGatherSlack];  // entries whose contact is over
    std::size_t forgetting = 0, contacts = 0, sliding = 0;
    queue.count = 0;
    OverlapWatch watch;
    const ForceSink sink = out;  // a local, which no store into the force arrays can change
    double* const field = tile.data;
    const auto at = [field](T::Field f) { return field + f * T::stride; };
    // the first `lanes` queued pairs: evaluated, added in, and dropped from the queue
    const auto evaluate = [&](std::size_t lanes) {
        // the kernel reads whole vectors: slots past the queue are valid ones (a tile that is not
        // the whole queue is C lanes, whole vectors)
        for (std::size_t k = queue.count; k < queue.count + kGatherSlack; ++k) queue.i[k] = queue.j[k] = 0;
        if (!uniform)
            for (std::size_t k = 0; k < lanes; ++k)
                params.write(tile, k, pair_params(p.material[queue.i[k]], p.material[queue.j[k]]));
        evaluate_queued(tile, src, queue, lanes, settings);
        const double *hx = at(T::hx), *hy = at(T::hy), *hz = at(T::hz);
        const double *fx = at(T::fx), *fy = at(T::fy), *fz = at(T::fz);
        const double *tx = at(T::turn_x), *ty = at(T::turn_y), *tz = at(T::turn_z);
        const double *li = at(T::lever_i), *lj = at(T::lever_j), *mag = at(T::magnitude), *slides = at(T::sliding),
                     *h = at(T::overlap);
        for (std::size_t k = 0; k < lanes; ++k) {
            const auto i = static_cast<std::uint32_t>(queue.i[k]), j = static_cast<std::uint32_t>(queue.j[k]);
            list.history[queue.e[k]] = Vec3{hx[k], hy[k], hz[k]};
            const Vec3 force{fx[k], fy[k], fz[k]}, turn{tx[k], ty[k], tz[k]};
            sink.own.add(i, force, -li[k] * turn, mag[k]);
            sink.add_partner(j, -force, -lj[k] * turn, mag[k]);
            sliding += slides[k] != 0.0;
            watch.note(h[k], std::min(queue.ri[k], queue.rj[k]), i, j);
        }
        contacts += lanes;
        queue.pop(lanes);
    };
    // the rows' entries, consecutive in the list, C at a time
    const bool prefetch = pairs.rows() >= kPrefetchFromRows;
    const std::size_t first = begin < end ? list.offsets[begin] : 0, last = begin < end ? list.offsets[end] : 0;
    ClearAhead clear(sink.own, begin, sink.split);
    for (std::size_t e = first; e < last; e += C) {
        const std::size_t batch_end = std::min(last, e + C);
        // the next batch's partners, while this one is tested
        if (prefetch) prefetch_partners(packed, list.partner, sink, batch_end, std::min(last, e + 2 * C));
        const std::uint32_t farthest = filter_touching(src, list.row + e, list.partner + e, batch_end - e,
                                                       static_cast<std::int64_t>(e), queue, forgotten, &forgetting);
        // the batch's slots are cleared before its pairs are added in (j > i: up to its farthest partner)
        clear.reach(std::size_t{farthest} + 1);
        for (std::size_t k = 0; k < forgetting; ++k) list.history[forgotten[k]] = Vec3{};  // contacts over
        forgetting = 0;
        if (queue.count >= C) evaluate(C);
    }
    if (queue.count > 0) evaluate(queue.count);
    clear.finish();
    merge_into(stats, contacts, 0, sliding, watch, ContactPower{});
}

// Pair contacts of rows [begin, end) into one sink, whose own slots [begin, split) the pass
// clears first, each stretch just ahead of its first addition (ClearAhead). tile, queue and
// packed (the packed rows of every slot, pack_spheres and pack_motions) are the vectorised kernel's:
// all three or none.
template <class Law>
void accumulate_pair_rows(const ParticleView& view, const MaterialTable& materials, PairList& pairs,
                          std::size_t begin, std::size_t end, double history_dt, double law_reach, bool budget,
                          const ForceSink& out, ContactStats& stats, PairTile* tile = nullptr,
                          PairQueue* queue = nullptr, const PackedSlots& packed = {}) {
    // the vectorised kernel where it applies and is asked for (tile); the energy budget's
    // rates are measured by this loop only
    if constexpr (kTiledLaw<Law>) {
        if (tile && !budget) {
            accumulate_pair_rows_tiled<Law>(view, materials, pairs, begin, end, history_dt, out, stats, *tile,
                                            *queue, packed);
            return;
        }
    }
    // a constant zero for laws whose contacts end at touching, folded into the geometry
    const double reach = Law::outlasts_touching ? law_reach : 0.0;
    // every pointer the loop reads in a local, which no store into the force arrays can change
    const ParticleView p = view;
    const PairList::View list = pairs.view();
    const MaterialTable::PairView pair_params = materials.pair_view();
    ContactGeometry g(materials.lever_arm());
    std::size_t contacts = 0, sliding = 0;
    OverlapWatch watch;
    ContactPower power;
    const ForceSink sink = out;
    constexpr std::size_t width = Law::history_width;
    ClearAhead clear(sink.own, begin, sink.split);
    for (std::size_t i = begin; i < end; ++i) {
        const int material_i = p.material[i];
        const std::uint32_t row_end = list.offsets[i + 1];
        // the row's slots are cleared before its pairs are added in (the row is in partner order)
        if (row_end > list.offsets[i]) clear.reach(std::size_t{list.partner[row_end - 1]} + 1);
        for (std::uint32_t e = list.offsets[i]; e < row_end; ++e) {
            const std::uint32_t j = list.partner[e];
            Vec3* record = list.history + std::size_t{e} * width;
            if (!pair_geometry<Law::rolling_model::has_torque>(p, i, j, g, reach)) {
                forget<Law>(record);  // contact over
                continue;
            }
            const PairParams& pp = pair_params(material_i, p.material[j]);
            const auto f = Law::evaluate(pp, g.kin, record, history_dt);
            if (Law::outlasts_touching && !f.touching) {
                forget<Law>(record);
                continue;
            }
            const double magnitude = norm(f.force);
            const Vec3 turn = cross(g.kin.normal, f.force);
            sink.own.add(i, f.force, plus_couple<Law>(-g.lever_i * turn, f.torque), magnitude);
            sink.add_partner(j, -f.force, plus_couple<Law>(-g.lever_j * turn, -f.torque), magnitude);
            ++contacts;
            sliding += f.sliding;
            if (budget) note_power<Law>(power, pp, g.kin, f, record, history_dt);
            watch.note(g.kin.overlap, std::min(p.radius[i], p.radius[j]), i, j);
        }
    }
    clear.finish();
    merge_into(stats, contacts, 0, sliding, watch, power);
}

// The plane and finite-wall contacts of wall w for particles [first, last) of its list,
// through the vectorised law: each touching contact's kinematics from plane_wall_lanes (a plane
// that does not turn: vectors, pair_tile.hpp) or wall_kinematics (scalar), both wall_geometry's
// bits, the law on a contact tile, the results added in list order (the scalar loop's order and
// bits: accumulate_wall_rows).
template <class Law>
void accumulate_wall_entries_tiled(const ParticleView& p, const MaterialTable& materials, WallList& list,
                                   const Wall& wall, std::size_t w, std::uint32_t first, std::uint32_t last,
                                   double history_dt, const ForceArrays& own, Vec3& force_on_wall,
                                   Vec3& torque_on_wall, std::size_t& contacts, std::size_t& sliding,
                                   OverlapWatch& watch, PairTile& tile, const PackedSlots& packed) {
    static_assert(Law::history_width == 1);
    assert(packed && "the tiled path reads the packed rows (pack_spheres, pack_motions)");
    using T = PairTile;
    const TileParameters<Law> params(materials, history_dt);  // the lever rule is unused: the levers are given
    const Vec3 wall_point = wall.reference_point();
    double* const field = tile.data;
    const auto at = [field](T::Field f) { return field + f * T::stride; };
    // each lane's particle and list entry (the plane kernel writes up to kGatherSlack past its lanes)
    std::int64_t lane_i[T::capacity + kGatherSlack], lane_entry[T::capacity + kGatherSlack];
    std::size_t lanes = 0;
    const auto flush = [&] {
        evaluate_contact_tile(tile, lanes, params.settings());
        const double *hx = at(T::hx), *hy = at(T::hy), *hz = at(T::hz), *fx = at(T::fx), *fy = at(T::fy),
                     *fz = at(T::fz), *tx = at(T::turn_x), *ty = at(T::turn_y), *tz = at(T::turn_z),
                     *nx = at(T::nx), *ny = at(T::ny), *nz = at(T::nz), *mag = at(T::magnitude),
                     *slides = at(T::sliding), *h = at(T::overlap), *lever = at(T::lever_i);
        for (std::size_t k = 0; k < lanes; ++k) {
            const auto i = static_cast<std::uint32_t>(lane_i[k]);
            list.record(static_cast<std::uint32_t>(lane_entry[k]))[0] = Vec3{hx[k], hy[k], hz[k]};
            const Vec3 force{fx[k], fy[k], fz[k]}, turn{tx[k], ty[k], tz[k]}, normal{nx[k], ny[k], nz[k]};
            const Vec3 contact_point = p.position[i] + -lever[k] * normal;
            own.add(i, force, -lever[k] * turn, mag[k]);
            force_on_wall -= force;
            torque_on_wall -= cross(contact_point - wall_point, force);
            ++contacts;
            sliding += slides[k] != 0.0;
            watch.note(h[k], p.radius[i], i, -1 - static_cast<std::ptrdiff_t>(w));
        }
        lanes = 0;
    };
    const auto write_params = [&](std::size_t from) {
        if (!params.uniform())
            for (std::size_t k = from; k < lanes; ++k)
                params.write(tile, k, materials.pair(p.material[lane_i[k]], wall.material()));
    };
    std::int64_t forgotten[T::capacity + kGatherSlack];  // entries whose contact is over
    if (wall.is_translating_plane()) {
        // the entries, as many at a time as the tile has room for, and the tile's lanes evaluated
        // when fewer than a vector of 16 would fit
        const PairSources src{packed, reinterpret_cast<const double*>(list.records())};
        PlaneWallSettings plane;
        const Vec3 point = wall.plane_point(), normal = wall.plane_normal(), velocity = wall.velocity();
        for (int c = 0; c < 3; ++c)
            plane.point[c] = point[c], plane.normal[c] = normal[c], plane.velocity[c] = velocity[c];
        plane.lever_fraction = materials.lever_arm().overlap_fraction;
        for (std::uint32_t e = first; e < last;) {
            const std::uint32_t count = std::min<std::uint32_t>(last - e, static_cast<std::uint32_t>(T::capacity - lanes));
            std::size_t forgetting = 0;
            const std::size_t before = lanes;
            lanes = plane_wall_lanes(tile, lanes, src, list.particles() + e, count, e, plane, lane_i, lane_entry,
                                     forgotten, &forgetting);
            for (std::size_t k = 0; k < forgetting; ++k) list.record(static_cast<std::uint32_t>(forgotten[k]))[0] = Vec3{};
            write_params(before);
            e += count;
            if (T::capacity - lanes < 16) flush();
        }
        if (lanes > 0) flush();
        return;
    }
    ContactGeometry g(materials.lever_arm());
    // the contact g describes into the next lane
    const auto add_lane = [&](std::uint32_t e, std::uint32_t i, const Vec3* record) {
        const std::size_t k = lanes++;
        const ContactKinematics& c = g.kin;
        at(T::nx)[k] = c.normal.x, at(T::ny)[k] = c.normal.y, at(T::nz)[k] = c.normal.z;
        at(T::vx)[k] = c.velocity.x, at(T::vy)[k] = c.velocity.y, at(T::vz)[k] = c.velocity.z;
        at(T::overlap)[k] = c.overlap, at(T::contact_radius)[k] = c.contact_radius, at(T::m_eff)[k] = c.m_eff;
        at(T::hx)[k] = record->x, at(T::hy)[k] = record->y, at(T::hz)[k] = record->z;
        at(T::lever_i)[k] = g.lever_i;
        lane_i[k] = i;
        lane_entry[k] = e;
        write_params(k);
        if (lanes == T::capacity) flush();
    };
    // Entries in chunks: first each entry's distance, sorted without a branch into those that
    // touch (with their nearest points) and those apart, whose records are forgotten; then the
    // touching ones' kinematics. The test is wall_geometry's own (h > 0), on the same bits. In
    // a slab between front and back walls about half the entries touch, and the branch on it
    // was mispredicted as often as not.
    std::uint32_t touching_entry[T::capacity], apart_entry[T::capacity];
    // the nearest points by component: a WallProximity copied whole was read back before its
    // parts' stores had landed (a store-forwarding stall, a third of this loop's time)
    double near_nx[T::capacity], near_ny[T::capacity], near_nz[T::capacity], near_distance[T::capacity];
    for (std::uint32_t chunk = first; chunk < last; chunk += T::capacity) {
        const std::uint32_t chunk_end = std::min<std::uint32_t>(last, chunk + T::capacity);
        std::size_t touching = 0, apart = 0;
        for (std::uint32_t e = chunk; e < chunk_end; ++e) {
            const std::uint32_t i = list.particle(e);
            const WallProximity near = wall.proximity(p.position[i]);
            const bool touches = p.radius[i] - near.distance > 0.0;
            touching_entry[touching] = apart_entry[apart] = e;
            near_nx[touching] = near.normal.x, near_ny[touching] = near.normal.y, near_nz[touching] = near.normal.z;
            near_distance[touching] = near.distance;
            touching += touches;
            apart += !touches;
        }
        for (std::size_t a = 0; a < apart; ++a) forget<Law>(list.record(apart_entry[a]));
        for (std::size_t t = 0; t < touching; ++t) {
            const std::uint32_t e = touching_entry[t], i = list.particle(e);
            Vec3* record = list.record(e);
            const WallProximity near{{near_nx[t], near_ny[t], near_nz[t]}, near_distance[t]};
            wall_kinematics<false>(p, i, wall, near, p.radius[i] - near.distance, g);
            add_lane(e, i, record);
        }
    }
    if (lanes > 0) flush();
}

// Wall contacts of the particles in slots [begin, end) (each wall's list is sorted by
// particle), adding the reaction into wall_force/wall_torque[w]. Within one wall a particle
// appears once, so threads given disjoint slot ranges never write the same particle. tile and
// packed: the vectorised kernel's, both or neither (as accumulate_pair_rows').
template <class Law>
void accumulate_wall_rows(const ParticleView& p, const MaterialTable& materials, WallList& list,
                          const std::vector<Wall>& walls, std::size_t begin, std::size_t end, double history_dt,
                          double law_reach, bool budget, const ForceArrays& own, Vec3* wall_force,
                          Vec3* wall_torque, ContactStats& stats, PairTile* tile = nullptr,
                          const PackedSlots& packed = {}) {
    const double reach = Law::outlasts_touching ? law_reach : 0.0;
    ContactGeometry g(materials.lever_arm());
    std::size_t contacts = 0, sliding = 0;
    OverlapWatch watch;
    ContactPower power;
    MeshContact found[kMaxMeshContacts];
    int slot_of[kMaxMeshContacts];
    for (std::size_t w = 0; w < walls.size(); ++w) {
        const Wall& wall = walls[w];
        const Vec3 wall_point = wall.reference_point();
        const std::uint32_t first = list.lower_bound(w, begin), last = list.lower_bound(w, end);
        Vec3 force_on_wall, torque_on_wall;
        // the law on the contact g describes, its force on particle i and the reaction on the
        // wall; false when a cohesive contact has ended (the caller forgets its record)
        const auto apply = [&](std::uint32_t i, Vec3* record) {
            const PairParams& pp = materials.pair(p.material[i], wall.material());
            const auto f = Law::evaluate(pp, g.kin, record, history_dt);
            if (Law::outlasts_touching && !f.touching) return false;
            const Vec3 contact_point = p.position[i] + g.arm_i();
            own.add(i, f.force, plus_couple<Law>(-g.lever_i * cross(g.kin.normal, f.force), f.torque), norm(f.force));
            force_on_wall -= f.force;
            torque_on_wall -= plus_couple<Law>(cross(contact_point - wall_point, f.force), f.torque);
            ++contacts;
            sliding += f.sliding;
            if (budget) {
                note_power<Law>(power, pp, g.kin, f, record, history_dt);
                // the wall's work: its force through its own material's velocity, its couple through its spin
                power.wall += dot(f.force, wall.velocity_at(contact_point)) + dot(f.torque, wall.angular_velocity());
            }
            watch.note(g.kin.overlap, p.radius[i], i, -1 - static_cast<std::ptrdiff_t>(w));
            return true;
        };
        if (wall.mesh()) {
            // every contact of the sphere with the mesh, each with the history of its slot
            for (std::uint32_t e = first; e < last; ++e) {
                const std::uint32_t i = list.particle(e);
                MeshSlot* slots = list.mesh_slots(w, e);
                const std::size_t m = wall.mesh_contacts(p.position[i], p.radius[i] + reach, found);
                match_mesh_slots(found, m, slots, slot_of);
                assign_mesh_slots(m, slots, slot_of);
                for (std::size_t j = 0; j < m; ++j) {
                    mesh_contact_geometry<Law::rolling_model::has_torque>(p, i, wall, found[j], g);
                    MeshSlot& slot = slots[slot_of[j]];
                    slot.normal = found[j].normal;
                    if (!apply(i, slot.history)) slot = MeshSlot{};
                }
            }
            wall_force[w] += force_on_wall;
            wall_torque[w] += torque_on_wall;
            continue;
        }
        bool done = false;
        if constexpr (kTiledLaw<Law>) {
            if (tile && !budget) {
                accumulate_wall_entries_tiled<Law>(p, materials, list, wall, w, first, last, history_dt, own,
                                                   force_on_wall, torque_on_wall, contacts, sliding, watch, *tile,
                                                   packed);
                done = true;
            }
        }
        for (std::uint32_t e = first; e < last && !done; ++e) {
            const std::uint32_t i = list.particle(e);
            Vec3* record = list.record(e);
            if (!wall_geometry<Law::rolling_model::has_torque>(p, i, wall, g, reach) || !apply(i, record)) forget<Law>(record);
        }
        wall_force[w] += force_on_wall;
        wall_torque[w] += torque_on_wall;
    }
    merge_into(stats, 0, contacts, sliding, watch, power);
}

// Per-thread state of the force pass, kept by the world so that no step allocates.
struct ContactPassScratch {
    // one of each per thread, for the vectorised kernel
    std::vector<std::unique_ptr<PairTile>> tiles;
    std::vector<std::unique_ptr<PairQueue>> queues;
    PairTile* tile(std::size_t thread) {
        if (tiles.size() <= thread) tiles.resize(thread + 1), queues.resize(thread + 1);
        if (!tiles[thread]) {
            tiles[thread] = std::make_unique<PairTile>();
            queues[thread] = std::make_unique<PairQueue>();
            pair_tile_target();  // the kernel's dispatch settled here, before any thread calls it
        }
        return tiles[thread].get();
    }
    // the packed rows the kernels read (pack_spheres, pack_motions), 64-byte aligned, for n slots
    std::vector<double> sphere_storage, motion_storage;
    double* spheres(std::size_t n) { return aligned(sphere_storage, 4 * n); }
    double* motions(std::size_t n) { return aligned(motion_storage, 8 * n); }
    static double* aligned(std::vector<double>& storage, std::size_t size) {
        if (storage.size() < size + 8) storage.resize(size + 8);
        const auto address = reinterpret_cast<std::uintptr_t>(storage.data());
        return storage.data() + (((address + 63) & ~std::uintptr_t{63}) - address) / sizeof(double);
    }
    std::vector<ContactScratch> bands;
    std::vector<ContactStats> stats;
    std::vector<Vec3> wall_force, wall_torque;  // [thread][wall]
};

// history_dt: the time over which the tangential history integrates this evaluation (dt in a
// step; 0 for the evaluation of the initial state, which must not advance history).
// budget: measure the energy rates (ContactStats::power) too; off, they stay zero and cost a
// branch per contact.
// The particles' force, torque, force_sum and contact_count are set to the contacts' sums (every
// slot's, ghosts too; cleared by the pair rows' pass). threads > 1 splits the particle slots
// into that many equal blocks, one per OpenMP thread: thread t takes the pair rows and the wall
// contacts of its block. Equal blocks of slots make the partition, and so the order of every
// sum, depend only on the particle count and the thread count, never on how long the lists
// happen to be, so a run restarted from a checkpoint (with freshly built lists) continues
// bitwise.
template <class Law>
ContactStats accumulate_contacts(ParticleStore& store, const MaterialTable& materials, NeighborSearch& search,
                                 std::vector<Wall>& walls, double history_dt, int threads,
                                 ContactPassScratch& scratch, bool budget = false, bool vectorised = true) {
    ContactStats stats;
    const ParticleView p(store);
    PairList& pairs = search.pairs();
    WallList& wall_list = search.wall_contacts();
    const std::size_t n = store.size(), nw = walls.size();
    const ForceArrays direct{store.force.data(), store.torque.data(), store.force_sum.data(),
                             store.contact_count.data()};
    const auto T = static_cast<std::size_t>(runs_parallel(threads, n) ? threads : 1);
    const double reach = contact_reach<Law>(search);
    scratch.wall_force.assign(T * nw, Vec3{});
    scratch.wall_torque.assign(T * nw, Vec3{});
    // the tiles are made before the threads start (one each)
    const bool tiled = vectorised && kTiledLaw<Law> && !budget;
    if (tiled)
        for (std::size_t t = 0; t < T; ++t) scratch.tile(t);
    const auto tile_of = [&](std::size_t t) { return tiled ? scratch.tiles[t].get() : nullptr; };
    const auto queue_of = [&](std::size_t t) { return tiled ? scratch.queues[t].get() : nullptr; };
    double* const spheres = tiled ? scratch.spheres(n) : nullptr;
    double* const motions = tiled ? scratch.motions(n) : nullptr;
    const PackedSlots packed{spheres, motions};
    const auto pack = [&](std::size_t first, std::size_t last) {
        if (!tiled) return;
        const auto doubles = [](const Vec3* v) { return reinterpret_cast<const double*>(v); };
        pack_spheres(doubles(p.position), p.radius, first, last, spheres);
        pack_motions(doubles(p.velocity), doubles(p.angular_velocity), p.mass, first, last, motions);
    };
    if (T == 1) {
        pack(0, n);
        accumulate_pair_rows<Law>(p, materials, pairs, 0, pairs.rows(), history_dt, reach, budget, {direct, {}, n},
                                  stats, tile_of(0), queue_of(0), packed);
        accumulate_wall_rows<Law>(p, materials, wall_list, walls, 0, n, history_dt, reach, budget, direct,
                                  scratch.wall_force.data(), scratch.wall_torque.data(), stats, tile_of(0), packed);
        for (std::size_t w = 0; w < nw; ++w) {
            walls[w].force += scratch.wall_force[w];
            walls[w].torque += scratch.wall_torque[w];
        }
        return stats;
    }
    scratch.bands.resize(T);
    scratch.stats.assign(T, ContactStats{});
    const auto bound = [&](std::size_t t) { return block_start(n, t, T); };
#pragma omp parallel num_threads(static_cast<int>(T))
    {
        // every slot packed before any thread's kernels read them (the for's barrier)
#pragma omp for schedule(static, 1)
        for (std::size_t t = 0; t < T; ++t) pack(bound(t), bound(t + 1));
#pragma omp for schedule(static, 1)
        for (std::size_t t = 0; t < T; ++t) {
            const std::size_t begin = bound(t), end = bound(t + 1);
            // the band reaches the largest partner of the block's rows (rows are sorted by partner)
            std::size_t band_end = end;
            for (std::size_t i = begin; i < end; ++i)
                if (pairs.row_end(i) > pairs.row_begin(i))
                    band_end = std::max<std::size_t>(band_end, pairs.partner(pairs.row_end(i) - 1) + 1);
            ContactScratch& band = scratch.bands[t];
            band.reset(end, band_end - end);
            accumulate_pair_rows<Law>(p, materials, pairs, begin, end, history_dt, reach, budget,
                                      {direct, band.arrays(), end}, scratch.stats[t], tile_of(t), queue_of(t),
                                      packed);
            // data() + offset: with no walls the vectors are empty, and [0] of one is undefined
            accumulate_wall_rows<Law>(p, materials, wall_list, walls, begin, end, history_dt, reach, budget, direct,
                                      scratch.wall_force.data() + t * nw, scratch.wall_torque.data() + t * nw,
                                      scratch.stats[t], tile_of(t), packed);
        }
        // add the bands in: each thread adds into its own block, whose data its cache holds, the
        // touched entries of the bands of the threads before it, in thread order for every slot
        // (a slot is touched once in a band, so the order of a band's list does not matter)
#pragma omp for schedule(static, 1)
        for (std::size_t t = 0; t < T; ++t)
            for (std::size_t s = 0; s < t; ++s) {
                const ContactScratch& band = scratch.bands[s];
                const std::size_t first = bound(t), last = bound(t + 1);
                const auto add_in = [&](std::size_t b) {
                    const std::size_t k = band.split + b;
                    store.force[k] += band.force[b];
                    store.torque[k] += band.torque[b];
                    store.force_sum[k] += band.force_sum[b];
                    store.contact_count[k] += band.contact_count[b];
                };
                // band s starts at bound(s + 1) <= first: only its overlap with block t is added
                if (band.dense()) {
                    const std::size_t end = std::min(last, band.split + band.extent);
                    for (std::size_t k = std::max(first, band.split); k < end; ++k) add_in(k - band.split);
                } else {
                    for (std::size_t m = 0; m < band.touched_count; ++m) {
                        const std::size_t k = band.split + band.touched[m];
                        if (k >= first && k < last) add_in(band.touched[m]);
                    }
                }
            }
    }
    for (std::size_t t = 0; t < T; ++t) {
        const ContactStats& s = scratch.stats[t];
        OverlapWatch watch{s.max_overlap_ratio, s.worst_particle, s.worst_partner};
        merge_into(stats, s.pair_contacts, s.wall_contacts, s.sliding, watch, s.power);
        for (std::size_t w = 0; w < nw; ++w) {
            walls[w].force += scratch.wall_force[t * nw + w];
            walls[w].torque += scratch.wall_torque[t * nw + w];
        }
    }
    return stats;
}

// Calls fn(slot_i, partner, geometry, force, pair parameters, record) for every current
// contact, partner being the slot of j or -1 - wall index, with the force the law gives now
// (history read, not advanced: record is a copy). For output; not on the step path.
template <class Law, class Fn>
void visit_contact_records(const ParticleStore& store, const MaterialTable& materials, NeighborSearch& search,
                           const std::vector<Wall>& walls, Fn&& fn) {
    const ParticleView p(store);
    ContactGeometry g(materials.lever_arm());
    const double reach = contact_reach<Law>(search);
    constexpr std::size_t width = Law::history_width;
    Vec3 record[width];
    const auto visit = [&](std::size_t i, std::ptrdiff_t partner, const PairParams& pp, const Vec3* stored) {
        for (std::size_t k = 0; k < width; ++k) record[k] = stored ? stored[k] : Vec3{};
        const auto f = Law::evaluate(pp, g.kin, record, 0.0);
        if (!Law::outlasts_touching || f.touching) fn(i, partner, g, f, pp, static_cast<const Vec3*>(record));
    };
    const PairList& pairs = search.pairs();
    for (std::size_t i = 0; i < pairs.rows(); ++i)
        for (std::uint32_t e = pairs.row_begin(i); e < pairs.row_end(i); ++e) {
            const std::uint32_t j = pairs.partner(e);
            if (!pair_geometry<Law::rolling_model::has_torque>(p, i, j, g, reach)) continue;
            visit(i, static_cast<std::ptrdiff_t>(j), materials.pair(p.material[i], p.material[j]), pairs.record(e));
        }
    WallList& list = search.wall_contacts();
    MeshContact found[kMaxMeshContacts];
    int slot_of[kMaxMeshContacts];
    for (std::size_t w = 0; w < walls.size(); ++w)
        for (std::uint32_t e = list.begin(w); e < list.end(w); ++e) {
            const std::uint32_t i = list.particle(e);
            const PairParams& pp = materials.pair(p.material[i], walls[w].material());
            const auto partner = -1 - static_cast<std::ptrdiff_t>(w);
            if (walls[w].mesh()) {
                const MeshSlot* slots = list.mesh_slots(w, e);
                const std::size_t m = walls[w].mesh_contacts(p.position[i], p.radius[i] + reach, found);
                match_mesh_slots(found, m, slots, slot_of);
                for (std::size_t j = 0; j < m; ++j) {
                    mesh_contact_geometry<Law::rolling_model::has_torque>(p, i, walls[w], found[j], g);
                    visit(i, partner, pp, slot_of[j] >= 0 ? slots[slot_of[j]].history : nullptr);
                }
                continue;
            }
            if (wall_geometry<Law::rolling_model::has_torque>(p, i, walls[w], g, reach)) visit(i, partner, pp, list.record(e));
        }
}

// visit_contacts for fn(slot_i, partner, geometry, force).
template <class Law, class Fn>
void visit_contacts(const ParticleStore& store, const MaterialTable& materials, NeighborSearch& search,
                    const std::vector<Wall>& walls, Fn&& fn) {
    visit_contact_records<Law>(store, materials, search, walls,
                               [&](std::size_t i, std::ptrdiff_t partner, const ContactGeometry& g,
                                   const ContactForce& f, const PairParams&, const Vec3*) { fn(i, partner, g, f); });
}

// Energy held by the contacts' springs (the energy budget, docs/models.md).
struct StoredEnergy {
    double normal = 0;      // the normal law's potential (with a cohesive law's surface energy)
    double tangential = 0;  // 1/2 k_t |delta_t|^2 at the current k_t
    double rolling = 0;     // 1/2 |M_k|^2 / k_r of the EPSD rolling spring
};

template <class Law>
StoredEnergy stored_energy(const ParticleStore& store, const MaterialTable& materials, NeighborSearch& search,
                           const std::vector<Wall>& walls) {
    using Normal = typename Law::normal_model;
    StoredEnergy energy;
    visit_contact_records<Law>(store, materials, search, walls,
                               [&](std::size_t, std::ptrdiff_t, const ContactGeometry& g, const ContactForce&,
                                   const PairParams& pp, const Vec3* record) {
                                   energy.normal += Normal::energy(pp, g.kin.r_eff, g.kin.overlap);
                                   energy.tangential += Law::tangential_model::energy(pp, g.kin, record[0]);
                                   if constexpr (Law::rolling_model::has_history)
                                       energy.rolling += Law::rolling_model::energy(
                                           pp, g.kin, Normal::secant_stiffness(pp, g.kin), record[Law::rolling_slot]);
                               });
    return energy;
}

}  // namespace demmat
