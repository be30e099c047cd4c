#pragma once
// Ghost particles: what a rank needs of particles it does not own, and the moves of particles
// between ranks. The same machinery makes periodic boundaries, where a rank's neighbour across
// a periodic face may be itself (an image of its own particles, shifted by the period).
//
// Following LAMMPS's `comm_style brick`, everything is done axis by axis, x then y then z, each
// axis in two swaps (to the rank below, then to the rank above), so that a rank talks only to
// its six face neighbours and particles of diagonal neighbours arrive by being forwarded:
// - exchange(): at a rebuild of the neighbour lists, owned particles that have left the
//   sub-box move to the neighbour with every field (ParticleStore::for_each_array) and every
//   contact history they carry (a pair's record travels with the lower of its two ids, which is
//   the rank that evaluates the pair); on a periodic axis their coordinate wraps.
// - borders(): then every particle (owned, or a ghost received along an earlier axis) within
//   `reach` of a face is sent to that neighbour as a ghost; the swaps are recorded.
// - forward(): every step, the ghosts' positions and velocities are refreshed along the
//   recorded swaps (the force time's predicted state).
// - reverse(): after the force pass, the forces, torques, f_i sums and contact counts
//   accumulated on ghosts go back along the swaps in reverse order and are added to their
//   owners.
// Each pair with a ghost is evaluated once, on one rank, and its force is added to one side and
// subtracted from the other there, so Newton's third law holds to the bit as in a serial run
// (the pair lists take an owned-ghost pair only where the owned particle has the lower id).
// The order of every sum is fixed by the slot order and the swap order: a run on a given rank
// and thread count is bitwise reproducible.
#include <cstdint>
#include <vector>

#include "demmat/neighbor/keyed_history.hpp"
#include "demmat/parallel/comm.hpp"
#include "demmat/parallel/decomposition.hpp"
#include "demmat/particles/particles.hpp"

namespace demmat {

class Halo {
public:
    Halo(Comm comm, Decomposition decomposition) : comm_(comm), dec_(std::move(decomposition)) {}

    const Comm& comm() const { return comm_; }
    Decomposition& decomposition() { return dec_; }
    const Decomposition& decomposition() const { return dec_; }

    // Moves the owned particles outside this rank's sub-box to their neighbours, with the
    // records they carry (removed from `contacts` and `mesh` here, appended there). Ghosts
    // must have been dropped. One hop per axis: run it until settled() after cuts have moved.
    void exchange(ParticleStore& p, std::vector<KeyedHistory>& contacts, std::vector<KeyedMeshSlot>& mesh);
    // Whether every owned particle lies in this rank's sub-box (collective).
    bool settled(const ParticleStore& p) const;
    // Makes the ghosts (appended after the owned particles) and records the swaps.
    void borders(ParticleStore& p, double reach);
    void forward(ParticleStore& p) const;
    void reverse(ParticleStore& p) const;

    // Of the last borders(): ghosts here, particles this rank sends a step, and messages a step
    // (swaps that reach another rank).
    std::size_t ghosts() const { return ghosts_; }
    std::size_t sent_per_step() const;
    std::size_t messages_per_step() const;

private:
    struct Swap {
        int axis, dir, to, from;
        double shift;                      // added to the axis coordinate of what is sent
        std::vector<std::uint32_t> send;   // slots sent
        std::size_t first = 0, count = 0;  // ghost slots received: [first, first + count)
        bool self = false;                 // to == from == this rank: an image of our own
    };
    Comm comm_;
    Decomposition dec_;
    std::vector<Swap> swaps_;
    // what a ghost's refresh carries each step, and what goes back to its owner
    struct Motion {
        Vec3 position, velocity, angular_velocity;
    };
    struct Load {
        Vec3 force, torque;
        double force_sum;
        std::int64_t contact_count;
    };
    // the every-step buffers, kept to reuse their memory
    mutable std::vector<Motion> motion_out_, motion_in_;
    mutable std::vector<Load> load_out_, load_in_;
    std::size_t ghosts_ = 0;
};

}  // namespace demmat
