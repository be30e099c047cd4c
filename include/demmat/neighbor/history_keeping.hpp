#pragma once
// Contact histories taken out of the lists by global ids and put back (keyed_history.hpp): what
// carries every contact's history across a change of slots (removal, the spatial sort, migration
// between ranks) and into and out of a checkpoint. A record in use is one with a vector that is
// not zero; an empty record is a contact not begun, which nothing needs to carry.
#include <vector>

#include "demmat/neighbor/keyed_history.hpp"
#include "demmat/neighbor/neighbor_search.hpp"
#include "demmat/particles/particles.hpp"

namespace demmat {

struct KeyedHistories {
    std::vector<KeyedHistory> contacts;
    std::vector<KeyedMeshSlot> mesh;
};

// fn(const KeyedHistory&) for each record in use, in list order: the pairs' rows, then each
// wall's entries. Its record is history_width vectors (a checkpoint holds those only).
template <class Fn>
void for_each_keyed_history(const ParticleStore& particles, const NeighborSearch& search, Fn&& fn) {
    const PairList& pairs = search.pairs();
    const WallList& list = search.wall_contacts();
    const std::size_t width = pairs.history_width();
    // a record in use has a vector that is not zero
    const auto keyed = [&](ParticleId a, ParticleId b, const Vec3* record) {
        KeyedHistory k{a, b, {}};
        bool used = false;
        for (std::size_t v = 0; v < width; ++v) {
            k.history[v] = record[v];
            used = used || !(record[v] == Vec3{});
        }
        if (used) fn(k);
    };
    for (std::size_t i = 0; i < pairs.rows(); ++i)
        for (std::uint32_t e = pairs.row_begin(i); e < pairs.row_end(i); ++e)
            keyed(particles.id[i], particles.id[pairs.partner(e)], pairs.record(e));
    for (std::size_t w = 0; w < list.walls(); ++w)
        for (std::uint32_t e = list.begin(w); e < list.end(w); ++e)
            keyed(particles.id[list.particle(e)], -1 - static_cast<ParticleId>(w), list.record(e));
}

// fn(const KeyedMeshSlot&) for each mesh wall contact slot in use, in list order.
template <class Fn>
void for_each_keyed_mesh_slot(const ParticleStore& particles, const NeighborSearch& search, Fn&& fn) {
    const WallList& list = search.wall_contacts();
    for (std::size_t w = 0; w < list.walls(); ++w) {
        if (!list.has_slots(w)) continue;
        for (std::uint32_t e = list.begin(w); e < list.end(w); ++e) {
            const MeshSlot* slots = list.mesh_slots(w, e);
            for (std::size_t k = 0; k < kMaxMeshContacts; ++k)
                if (!(slots[k].normal == Vec3{}))
                    fn(KeyedMeshSlot{particles.id[list.particle(e)], static_cast<std::int64_t>(w),
                                     static_cast<std::int64_t>(k), slots[k]});
        }
    }
}

// The records in use, counted first: this is the peak memory of a sort, and growth by doubling
// could triple it.
KeyedHistories collect_histories(const ParticleStore& particles, const NeighborSearch& search);
// Puts each record back into the entry of its pair or particle-wall contact in the built lists
// (either order of the pair: the slots may have been reordered). A record whose contact is not
// listed is dropped (a removed particle's), or throws std::runtime_error with require_all (a
// checkpoint's must all be found).
void restore_histories(const ParticleStore& particles, NeighborSearch& search, const KeyedHistories& histories,
                       bool require_all);

}  // namespace demmat
