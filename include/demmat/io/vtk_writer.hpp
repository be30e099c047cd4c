#pragma once
// ParaView output in the VTK XML formats: particles as an UnstructuredGrid (.vtu), walls and the
// contact network as PolyData (.vtp), and a .pvd collection that strings the snapshots into a
// time series.
//
// The arrays are stored as binary appended raw data (header_type UInt64, native byte order
// declared in the file): it is exact (no decimal rounding of doubles), several times
// smaller than ASCII and is read without parsing, and unlike inline base64 it needs no encoding
// pass. UInt64 block headers keep arrays above 4 GiB valid.
//
// Every file is written through AtomicFile, so a viewer or post-processing script that reads
// while the simulation runs sees only complete files.
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "demmat/core/vec3.hpp"
#include "demmat/geometry/wall.hpp"
#include "demmat/particles/particles.hpp"
#include "demmat/sim/contact_arrays.hpp"

namespace demmat::io {

struct ContactRecord {
    Vec3 a, b;  // the line drawn: centre to centre, or centre to the contact point on a wall
    Vec3 normal_force, tangential_force;
    std::int64_t id_a = -1, id_b = -1;  // particle ids; id_b = -1 - wall_index for a wall contact
};

// One VTK_VERTEX cell per particle (a Glyph filter scaled by "radius" draws the spheres).
// Point data: id, radius, velocity, angular_velocity, material, force_sum (f_i of eq 44),
// contacts, force. Only the owned slots [0, p.owned) are written: ghost copies belong to
// another storage's file.
void write_particles_vtu(const std::string& path, const ParticleStore& p, double time);
// A distributed run's frame: the pieces (one write_particles_vtu file a rank, paths relative
// to the .pvtu's directory) as one data set, which ParaView opens as one.
void write_particles_pvtu(const std::string& path, const std::vector<std::string>& pieces);

// One polygon cell per wall, and per face of a mesh wall (each such cell carries the whole
// mesh's wall_index, force and torque): a polygon from its current vertices; an infinite plane as a
// square centred at the projection of (lo + hi) / 2 onto the plane, with side the diagonal of
// the box [lo, hi], so it covers the domain's cross-section at any inclination. Cell data:
// wall_index, force, torque. Throws std::invalid_argument if a plane is to be drawn and the
// box is not finite.
void write_walls_vtp(const std::string& path, const std::vector<Wall>& walls, const Vec3& lo, const Vec3& hi,
                     double time);

// One VTK line cell a -> b per contact. Cell data: normal_force, tangential_force,
// normal_force_magnitude, id_a, id_b.
void write_contacts_vtp(const std::string& path, const std::vector<ContactRecord>& contacts, double time);
// The same file from World::contacts() as it lies: a is particle i's centre, b the partner's or
// the contact point on a wall, the forces the force on i along the normal and across it, the
// ids p's (a wall's -1 - wall index). Reads the columns while it writes, so a frame of 10^6
// contacts holds no copy of them.
void write_contacts_vtp(const std::string& path, const ContactArrays& contacts, const ParticleStore& p, double time);
// A distributed run's contact frame: one write_contacts_vtp piece a rank as one data set.
void write_contacts_pvtp(const std::string& path, const std::vector<std::string>& pieces);

// A .pvd time series. The file is (re)written at construction, empty, replacing any earlier
// series at that path, and rewritten whole by each add(): it only lists files the caller has
// already completed, and a viewer that reloads it never sees a truncated list.
class PvdCollection {
public:
    // Writes nothing until the first add() or rewrite(): a collection made for a run that is
    // then refused leaves the file on disk as it was.
    explicit PvdCollection(std::string path);

    // relative_file is relative to the directory of the .pvd. Throws std::invalid_argument for
    // a non-finite time; if the rewrite fails the entry is not kept (the exception propagates).
    void add(double time, const std::string& relative_file);

    const std::string& path() const { return path_; }
    std::size_t size() const { return entries_.size(); }
    const std::vector<std::pair<double, std::string>>& entries() const { return entries_; }
    // Replaces the list (a run continued from a checkpoint) without writing it; rewrite()
    // writes the file.
    void restore(std::vector<std::pair<double, std::string>> entries) { entries_ = std::move(entries); }
    void rewrite() const;

private:

    std::string path_;
    std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace demmat::io
