#pragma once
// The vectorised pair kernel of the paper's law (Hertz, eq 20; viscous normal damping, eq 21;
// the Kohring-Mindlin spring with the Coulomb limit, eqs 16 and 23-27, either sliding rule; no
// rolling resistance, no cohesion), over a tile of pairs held as structure of arrays.
//
// The force loop (contact_pass.hpp: accumulate_pair_rows_tiled) runs it in two vector passes
// that read their lanes from packed copies of the particle arrays: the pair list, `capacity`
// entries at a time, is tested for contact (filter_touching: positions and radii), the touching
// pairs queued with what the test read (PairQueue) and the springs of the others cleared;
// evaluate_queued then reads the rest of a tile of queued pairs' inputs (velocities, spins,
// masses) and computes every lane's geometry and law at once, and the loop adds the forces and
// torques and stores the springs in list order. A lane's centre and radius are one load of
// four doubles from a packed copy the force pass makes each step (pack_spheres), its velocity,
// mass and spin two loads from one cache line of another (pack_motions), the lanes transposed in
// registers, on AVX-512 and AVX2 (the CPU's gather instructions, which load a double at a time,
// elsewhere).
// Gathering every listed pair's inputs into the tile with scalar stores, as the loop
// did before, was half of a step at 10^5 particles: a third of the listed pairs do not touch,
// and the stores were the bottleneck (docs/performance.md).
//
// The law in the kernel is the scalar law's source: the slots' arithmetic is written once over
// a number type (core/lanes.hpp) and the kernel instantiates ContactLaw::evaluate on Highway
// vectors (pair_tile.cpp). So each lane does each operation of the scalar law in the scalar
// code's order, on IEEE doubles, with no fused multiply-add (the engine is built with
// -ffp-contract=off), its branches as selects: every lane's results are the scalar law's to
// the last bit, and the scatter adds them
// in the same order, so a run's outputs do not depend on the kernel, nor on the CPU's vector
// width (tests/validation/test_pair_tile.cpp). The vector instructions are chosen at run time for the CPU
// (Google Highway's dynamic dispatch: SSE4, AVX2, AVX-512 on x86; NEON on ARM), so a
// portable build runs as fast as a native one.
#include <cstddef>
#include <cstdint>

namespace demmat {

struct PairTile {
    static constexpr std::size_t capacity = 64;  // pairs; a multiple of every vector width
    // arrays 72 doubles (576 bytes) apart, never a multiple of 4 KiB (arrays that were would
    // share L1 sets and evict each other during the gather: 57 ns a pair instead of 8 in the
    // issue's probe); the whole tile, 30 arrays, is 17 KB and stays in L1. A pair tile's other
    // inputs are gathered by the kernel (evaluate_queued), not stored here.
    static constexpr std::size_t stride = capacity + 8;
    enum Field : std::size_t {
        hx, hy, hz,  // delta_t before the step; the kernel leaves the new one here
        // the pair's parameters (PairParams), gathered only where the tile mixes materials
        e_eff, g_eff, gamma_n, gamma_t, friction, kt_factor, kt_constant, force_floor,
        // a contact tile's kinematics (evaluate_contact_tile; its overlap h is read from `overlap`)
        nx, ny, nz,                // the normal, towards i
        vx, vy, vz,                // the velocity of i relative to the partner at the contact, m/s
        contact_radius, m_eff,     // a = sqrt(R h), m; kg
        // outputs
        fx, fy, fz,              // the force on i
        turn_x, turn_y, turn_z,  // n x F: the torques are -lever_i (n x F) on i, -lever_j (n x F) on j
        lever_i, lever_j,        // R - h/2 (eq 5, or the run's lever rule)
        magnitude,               // |F| (eq 44)
        sliding,                 // 1 where the Coulomb limit is reached
        overlap,                 // h, m
        field_count
    };
    alignas(64) double data[field_count * stride] = {};
    double* operator[](Field f) { return data + f * stride; }
    const double* operator[](Field f) const { return data + f * stride; }
};

// The parameters every lane shares, or that a uniform tile shares.
struct PairTileSettings {
    double lever_fraction = 0.5;  // lever arm R - lever_fraction h
    double dt = 0;                // the history's time step (0: evaluate without advancing it)
    bool spring_direction = false;  // the sliding rule: false = slip velocity (eq 17)
    // a tile whose pairs all have these parameters (e_eff, g_eff, gamma_n, gamma_t, friction,
    // kt_factor, kt_constant, force_floor); null: each lane's are in the tile
    const double* uniform = nullptr;
};

// The law on lanes [0, count) of a contact tile (count <= capacity; lanes past it up to the
// vector width are computed and ignored), whose kinematics the caller computed (nx.., vx..,
// overlap, contact_radius, m_eff: a sphere-wall contact, sim/contact_pass.hpp wall_geometry);
// writes what evaluate_queued writes but the geometry (levers, overlap).
void evaluate_contact_tile(PairTile& tile, std::size_t count, const PairTileSettings& settings);

// The packed rows of every slot (ghosts included): copies of the particle arrays that the force
// pass makes each evaluation (a lane's inputs in one aligned row, loaded whole).
struct PackedSlots {
    // slot s's centre and radius side by side, x, y, z, R at 4 s, 32-byte aligned (pack_spheres):
    // the contact tests read a lane's four with one load
    const double* sphere = nullptr;
    // slot s's velocity, mass and angular velocity, vx, vy, vz, m, wx, wy, wz, 0 at 8 s, a 64-byte
    // aligned line (pack_motions): the evaluation reads a lane's seven from one cache line
    const double* motion = nullptr;
    explicit operator bool() const { return sphere != nullptr && motion != nullptr; }
};

// Where the gathering kernels read their lanes: the packed rows and the pair list's springs
// (entry e's delta_t at 3 e: a history of one vector).
struct PairSources : PackedSlots {
    const double* spring = nullptr;
};

// Slots [begin, end) of the centres (a Vec3 array as doubles) and radii into `sphere`'s packed
// form (PackedSlots::sphere); the force pass packs every slot before its kernels.
void pack_spheres(const double* position, const double* radius, std::size_t begin, std::size_t end, double* sphere);

// Slots [begin, end) of the velocities, angular velocities (Vec3 arrays as doubles) and masses
// into `motion`'s packed form (PackedSlots::motion), as pack_spheres.
void pack_motions(const double* velocity, const double* angular_velocity, const double* mass, std::size_t begin,
                  std::size_t end, double* motion);

// The touching pairs that wait for their evaluation, in list order: their slots and list entries,
// and what the test read of them (x_i - x_j, the radii, the spring before the step).
inline constexpr std::size_t kGatherSlack = 16;
struct PairQueue {
    static constexpr std::size_t size = 2 * PairTile::capacity + kGatherSlack;  // a batch on top of < capacity
    alignas(64) std::int64_t i[size], j[size], e[size];
    alignas(64) double dx[size], dy[size], dz[size], ri[size], rj[size], hx[size], hy[size], hz[size];
    std::size_t count = 0;
    // drops the first `lanes` pairs
    void pop(std::size_t lanes);
};

// Of `count` consecutive entries of the pair list from first_entry (row[k], partner[k]: the
// list's arrays from that entry), those that touch (pair_geometry's test, its bits) are appended
// to the queue (count + count must stay below PairQueue::size), and the entries of the others
// whose record is not empty to forget (from *forget_count on, which it advances; up to
// kGatherSlack past it is written). Nothing past the count is read. Returns the entries' largest
// partner (0 for no entry): the force loop clears the sums up to it before adding the pairs in.
std::uint32_t filter_touching(const PairSources& src, const std::uint32_t* row, const std::uint32_t* partner,
                              std::size_t count, std::int64_t first_entry, PairQueue& queue, std::int64_t* forget,
                              std::size_t* forget_count);

// The law for the first `count` queued pairs (count <= capacity), the rest of their inputs
// gathered by the kernel from the arrays (the pair parameters from the tile unless uniform; the
// springs copied into hx, hy, hz, where the new ones are left): the forces, turns, levers, |F|,
// sliding flags and overlaps into the tile's outputs. The queue's slots past count up to the next
// whole vector must be valid.
void evaluate_queued(PairTile& tile, const PairSources& src, const PairQueue& queue, std::size_t count,
                     const PairTileSettings& settings);

// A plane wall that does not turn (Wall::is_translating_plane) as its contacts' kinematics need
// it: a point of the plane, its unit normal towards the particles, the velocity of its material,
// and the run's lever rule (lever arm R - lever_fraction h).
struct PlaneWallSettings {
    double point[3], normal[3], velocity[3];
    double lever_fraction = 0.5;
};

// Of `count` consecutive entries of a plane wall's list from first_entry (slot[k]: entry
// first_entry + k's particle; src.spring: the list's records, entry e's at 3 e), those that
// touch (wall_geometry's test and kinematics, their bits) are appended to the contact tile from
// lane `lanes` on (lanes + count <= capacity): their normal, velocity, overlap, contact radius,
// mass, spring and lever arm (in lever_i), and their slots and entries into lane_slot and
// lane_entry (up to kGatherSlack past the new count written). The entries of the others whose
// record is not empty go to forget, as filter_touching's. Returns the tile's new count of lanes.
std::size_t plane_wall_lanes(PairTile& tile, std::size_t lanes, const PairSources& src, const std::uint32_t* slot,
                             std::size_t count, std::int64_t first_entry, const PlaneWallSettings& plane,
                             std::int64_t* lane_slot, std::int64_t* lane_entry, std::int64_t* forget,
                             std::size_t* forget_count);

// The instruction set the kernel runs with on this CPU (e.g. "AVX2"), for reports.
const char* pair_tile_target();

}  // namespace demmat
