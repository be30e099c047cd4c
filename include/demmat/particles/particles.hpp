#pragma once
// Particle storage: one array per field (structure of arrays), indexed by storage slot.
// Global ids are kept apart from slots: slots may be reordered (spatial sorting) or particles
// moved to another storage (domain decomposition), ids never change. Slots [0, owned) are
// particles this storage integrates; slots [owned, size) hold ghosts: copies of particles
// owned by another rank, or images across a periodic boundary (parallel/halo.hpp), which the
// force pass reads and whose forces go back to their owners.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "demmat/core/vec3.hpp"

namespace demmat {

using ParticleId = std::int64_t;

struct ParticleDef {
    Vec3 position;
    Vec3 velocity;
    Vec3 angular_velocity;
    double radius = 0.0;
    int material = 0;
    ParticleId id = -1;   // -1: the world assigns the next free id
    double mass = 0.0;    // <= 0: rho 4/3 pi R^3 from the material's density
};

// The id a definition gets: its own, else `next`; `next` then lies above every id given so far.
// One rule for the world (World::add_particles), a pour's collective insertion and the scenario
// reader, which gives a distributed bed's ids before any rank holds it.
inline ParticleId take_id(const ParticleDef& def, ParticleId& next) {
    const ParticleId id = def.id >= 0 ? def.id : next;
    next = std::max(next, id + 1);
    return id;
}

struct ParticleStore {
    // identity and constants
    std::vector<ParticleId> id;
    std::vector<double> radius, mass, inv_mass, inertia, inv_inertia;  // I = 2/5 m R^2
    std::vector<int> material;
    // translation: x, v, a = F/m at the last force evaluation (eq 29)
    std::vector<Vec3> position, velocity, acceleration;
    // rotation (eq 30): theta is the integral of omega (the paper's rotation variable; an
    // orientation for output, it does not enter the forces of spheres)
    std::vector<Vec3> rotation, angular_velocity, angular_acceleration;
    // 5th-order Gear scaled derivatives b_n = d^n x/dt^n dt^n/n!, n = 3..5 (eqs 33-41); empty
    // unless the Gear integrator is in use
    std::vector<Vec3> b3, b4, b5, rot_b3, rot_b4, rot_b5;
    // accumulated every force evaluation
    std::vector<Vec3> force, torque;
    std::vector<double> force_sum;   // f_i = sum_j |F_ij| (eq 44), walls included
    std::vector<int> contact_count;

    std::size_t owned = 0;

    std::size_t size() const { return id.size(); }

    // The field registry: every per-particle array, each listed once with its name, in the
    // order checkpoints store them (sim/world_checkpoint.cpp). Appending, removal, reordering
    // (the spatial sort), migration between ranks (parallel/halo.cpp), save and load all walk
    // this list, so a new field is carried by all of them once it is added here.
    // fn(name, array); Gear's derivatives only while the Gear integrator keeps them.
    template <class Fn>
    void for_each_field(Fn&& fn) { visit_fields(*this, fn); }
    template <class Fn>
    void for_each_field(Fn&& fn) const { visit_fields(*this, fn); }
    // The same without the names: fn(array).
    template <class Fn>
    void for_each_array(Fn&& fn) { visit_fields(*this, [&](const char*, auto& a) { fn(a); }); }
    template <class Fn>
    void for_each_array(Fn&& fn) const { visit_fields(*this, [&](const char*, auto& a) { fn(a); }); }

    bool has_gear_state() const { return gear_enabled_; }
    void enable_gear_state();

    // Appends a particle with all fields zero but those given; returns its slot.
    std::size_t append(ParticleId pid, double r, double m, int mat, const Vec3& x, const Vec3& v, const Vec3& w);
    // Room for n particles in every array, so that appending them one by one leaves no slack
    // (growth by doubling could otherwise leave arrays up to twice as large as needed).
    void reserve(std::size_t n);
    // Appends a ghost (after every owned particle and earlier ghost); returns its slot.
    std::size_t append_ghost(ParticleId pid, double r, double m, int mat, const Vec3& x, const Vec3& v, const Vec3& w) {
        const std::size_t keep = owned, slot = append(pid, r, m, mat, x, v, w);
        owned = keep;
        return slot;
    }
    // Forgets every ghost: the arrays shrink to the owned particles.
    void drop_ghosts() {
        const std::size_t n = owned;
        for_each_array([n](auto& a) { a.resize(n); });
    }
    // Removes slot i by moving the last particle into it (O(1); changes one slot).
    void swap_remove(std::size_t i);
    // Reorders so that new slot k holds old slot order[k].
    void permute(const std::vector<std::size_t>& order);

private:
    template <class Store, class Fn>
    static void visit_fields(Store& s, Fn&& fn) {
        fn("id", s.id);
        fn("radius", s.radius);
        fn("mass", s.mass);
        fn("inv_mass", s.inv_mass);
        fn("inertia", s.inertia);
        fn("inv_inertia", s.inv_inertia);
        fn("material", s.material);
        fn("position", s.position);
        fn("velocity", s.velocity);
        fn("acceleration", s.acceleration);
        fn("rotation", s.rotation);
        fn("angular_velocity", s.angular_velocity);
        fn("angular_acceleration", s.angular_acceleration);
        fn("force", s.force);
        fn("torque", s.torque);
        fn("force_sum", s.force_sum);
        fn("contact_count", s.contact_count);
        if (s.has_gear_state()) visit_gear_fields(s, fn);
    }
    template <class Store, class Fn>
    static void visit_gear_fields(Store& s, Fn&& fn) {
        fn("b3", s.b3);
        fn("b4", s.b4);
        fn("b5", s.b5);
        fn("rot_b3", s.rot_b3);
        fn("rot_b4", s.rot_b4);
        fn("rot_b5", s.rot_b5);
    }

    bool gear_enabled_ = false;
};

}  // namespace demmat
