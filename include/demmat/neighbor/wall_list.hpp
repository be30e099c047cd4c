#pragma once
// Verlet list of particle-wall candidates (centre within R_i + skin of the wall, + the contact
// reach of a cohesive law), grouped by wall, with each entry's contact history record (of
// history_width vectors, as PairList's) beside it. Bounded walls (polygons, meshes) only
// look at the cells their bounding box touches.
//
// A sphere can touch a mesh more than once (a groove, a corner), and its one contact on a
// flat mesh passes from facet to facet as it rolls. So a mesh entry has kMaxMeshContacts
// slots, each the tangential history of one contact and the normal that contact had at the
// last force evaluation; the force pass hands each contact the slot whose normal is nearest
// its own (contact_pass.hpp), which keeps a spring across a seam. A zero normal marks a free
// slot. Slots are carried across rebuilds with their entries.
#include <cstdint>
#include <vector>

#include "demmat/core/vec3.hpp"
#include "demmat/geometry/wall.hpp"
#include "demmat/neighbor/cell_grid.hpp"
#include "demmat/particles/particles.hpp"

namespace demmat {

// The most vectors a contact's history record holds (ContactLaw::history_width): delta_t, a
// rolling spring, a cohesive contact's state.
inline constexpr std::size_t kMaxHistoryWidth = 3;

struct MeshSlot {
    Vec3 history[kMaxHistoryWidth];  // the contact's record (delta_t first); the law's width used
    Vec3 normal;                     // its normal at the last evaluation; zero: free
};

class WallList {
public:
    void build(const ParticleStore& particles, const CellGrid& grid, const std::vector<Wall>& walls,
               double skin, double max_radius, int threads = 1, double reach = 0.0);
    void set_history_width(std::size_t width) {
        if (width != width_) {
            *this = WallList{};
            width_ = width;
        }
    }
    std::size_t history_width() const { return width_; }

    std::size_t walls() const { return offsets_.empty() ? 0 : offsets_.size() - 1; }
    std::uint32_t begin(std::size_t w) const { return offsets_[w]; }
    std::uint32_t end(std::size_t w) const { return offsets_[w + 1]; }
    std::uint32_t particle(std::uint32_t entry) const { return particle_[entry]; }
    Vec3& history(std::uint32_t entry) { return history_[entry * width_]; }
    const Vec3& history(std::uint32_t entry) const { return history_[entry * width_]; }
    Vec3* record(std::uint32_t entry) { return &history_[entry * width_]; }
    const Vec3* record(std::uint32_t entry) const { return &history_[entry * width_]; }
    std::size_t size() const { return particle_.size(); }
    // every entry's particle slot, and (history width 1) every entry's record, as arrays
    const std::uint32_t* particles() const { return particle_.data(); }
    Vec3* records() { return history_.data(); }
    // The kMaxMeshContacts slots of entry `entry` of mesh wall `wall`.
    MeshSlot* mesh_slots(std::size_t wall, std::uint32_t entry) {
        return &mesh_slots_[slot_base_[wall] + (entry - offsets_[wall]) * kMaxMeshContacts];
    }
    const MeshSlot* mesh_slots(std::size_t wall, std::uint32_t entry) const {
        return &mesh_slots_[slot_base_[wall] + (entry - offsets_[wall]) * kMaxMeshContacts];
    }
    bool has_slots(std::size_t wall) const { return slot_base_[wall + 1] > slot_base_[wall]; }
    std::ptrdiff_t find(std::size_t wall, std::uint32_t particle) const;
    // The first entry of `wall` whose particle slot is >= slot (entries are sorted by slot).
    std::uint32_t lower_bound(std::size_t wall, std::size_t slot) const;

    // Particles appended (slots [first, particles.size()), a pour): each wall's candidates among
    // them, found as build() finds them, go at the end of its entries (their slots are above
    // every old one), with no history; the old entries keep theirs.
    void insert(const ParticleStore& particles, std::size_t first, const std::vector<Wall>& walls, double skin,
                double reach);
    // Empties the lists (nothing is carried into the next build) and frees them.
    void release() {
        const std::size_t width = width_;
        *this = WallList{};
        width_ = width;
    }

    // The particles were reordered, the particle of old slot s now in slot new_slot[s]: each
    // entry follows its particle, with its history and mesh slots, and each wall's entries are
    // sorted by slot again, as a build leaves them.
    void permute(const std::vector<std::uint32_t>& new_slot);

private:
    std::size_t width_ = 1;
    std::vector<std::uint32_t> offsets_, particle_;
    std::vector<Vec3> history_;
    std::vector<std::size_t> slot_base_;  // first mesh slot of each wall; equal neighbours: no slots
    std::vector<MeshSlot> mesh_slots_;
    std::vector<std::uint32_t> old_offsets_, old_particle_;
    std::vector<Vec3> old_history_;
    std::vector<std::size_t> old_slot_base_;
    std::vector<MeshSlot> old_mesh_slots_;
    std::size_t old_particle_count_ = 0;
    std::vector<std::vector<std::uint32_t>> per_wall_;  // candidates of each wall, while building
};

}  // namespace demmat
