#pragma once
// Contact histories keyed by global ids instead of list slots: the form in which they survive
// anything that changes slots (removal, spatial sorting, a checkpoint, a particle moving to
// another rank). All fields are 8-byte values, so that a record has no padding bytes and can be
// written and sent as raw memory.
#include <cstdint>

#include "demmat/core/vec3.hpp"
#include "demmat/neighbor/wall_list.hpp"
#include "demmat/particles/particles.hpp"

namespace demmat {

// A pair's record (partner >= 0) or a particle-wall record (partner = -1 - wall index).
struct KeyedHistory {
    ParticleId particle, partner;
    Vec3 history[kMaxHistoryWidth];
    // The particle whose rank keeps the record: a pair is evaluated by the rank that owns the
    // lower of its two ids (halo.hpp), a wall contact by the particle's own.
    ParticleId carrier() const { return partner >= 0 && partner < particle ? partner : particle; }
};

// A mesh wall's contact slot in use (neighbor/wall_list.hpp), by the particle's global id.
struct KeyedMeshSlot {
    ParticleId particle;
    std::int64_t wall, slot;
    MeshSlot state;
    ParticleId carrier() const { return particle; }
};

}  // namespace demmat
