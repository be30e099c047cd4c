#include "demmat/neighbor/history_keeping.hpp"

#include <algorithm>
#include <stdexcept>

namespace demmat {

KeyedHistories collect_histories(const ParticleStore& particles, const NeighborSearch& search) {
    std::size_t count = 0, slots = 0;
    for_each_keyed_history(particles, search, [&](const KeyedHistory&) { ++count; });
    for_each_keyed_mesh_slot(particles, search, [&](const KeyedMeshSlot&) { ++slots; });
    KeyedHistories out;
    out.contacts.reserve(count);
    out.mesh.reserve(slots);
    for_each_keyed_history(particles, search, [&](const KeyedHistory& k) { out.contacts.push_back(k); });
    for_each_keyed_mesh_slot(particles, search, [&](const KeyedMeshSlot& k) { out.mesh.push_back(k); });
    return out;
}

void restore_histories(const ParticleStore& particles, NeighborSearch& search, const KeyedHistories& histories,
                       bool require_all) {
    const std::size_t width = search.pairs().history_width();
    // slots of an id: (id, slot) sorted and searched, 16 bytes a particle where a hash map's
    // nodes and buckets took about 50. With ghosts one id can have several slots (its owned one
    // and images across a periodic face, or ghosts of another rank's particle); the owned slot
    // comes first.
    std::vector<std::pair<ParticleId, std::uint32_t>> by_id(particles.size());
    for (std::size_t i = 0; i < particles.size(); ++i) by_id[i] = {particles.id[i], static_cast<std::uint32_t>(i)};
    std::sort(by_id.begin(), by_id.end());
    const auto slots_of = [&](ParticleId id) {
        const auto first = std::lower_bound(by_id.begin(), by_id.end(), std::pair<ParticleId, std::uint32_t>{id, 0});
        auto last = first;
        while (last != by_id.end() && last->first == id) ++last;
        return std::pair{first, last};
    };
    const std::size_t owned = particles.owned;
    const auto slot_of = [&](ParticleId id) -> std::ptrdiff_t {  // the owned slot
        const auto [first, last] = slots_of(id);
        return first != last && first->second < owned ? static_cast<std::ptrdiff_t>(first->second) : -1;
    };
    // The listed entry of a pair, whichever of its images (at most one is within reach), and
    // whether the list now has the pair the other way round (the record was written for row
    // `a`, its row is now b's: the slots have been reordered).
    const auto pair_entry = [&](ParticleId a, ParticleId b, bool& reversed) -> std::ptrdiff_t {
        const auto [a0, a1] = slots_of(a);
        const auto [b0, b1] = slots_of(b);
        for (auto i = a0; i != a1; ++i)
            for (auto j = b0; j != b1; ++j) {
                if (i->second >= owned && j->second >= owned) continue;
                const std::ptrdiff_t e = search.pairs().find(std::min(i->second, j->second), std::max(i->second, j->second));
                reversed = i->second > j->second;
                if (e >= 0) return e;
            }
        return -1;
    };
    // a removed particle's contacts go with it; a checkpoint's must all be found
    const auto missing = [&] {
        if (require_all) throw std::runtime_error("checkpoint: a contact with history is not in the rebuilt neighbour list");
    };
    for (const auto& k : histories.contacts) {
        std::ptrdiff_t e = -1;
        bool reversed = false;
        if (k.partner < 0) {
            const std::ptrdiff_t a = slot_of(k.particle);
            if (a >= 0)
                e = search.wall_contacts().find(static_cast<std::size_t>(-1 - k.partner), static_cast<std::uint32_t>(a));
        } else {
            e = pair_entry(k.particle, k.partner, reversed);
        }
        if (e < 0) {
            missing();
            continue;
        }
        Vec3* h = k.partner < 0 ? search.wall_contacts().record(static_cast<std::uint32_t>(e))
                                : search.pairs().record(static_cast<std::uint32_t>(e));
        std::copy_n(k.history, width, h);
        if (reversed) PairList::reverse_record(h, width);
    }
    WallList& list = search.wall_contacts();
    for (const auto& k : histories.mesh) {
        const std::ptrdiff_t a = slot_of(k.particle);
        const bool valid = k.wall >= 0 && static_cast<std::size_t>(k.wall) < list.walls() &&
                           list.has_slots(static_cast<std::size_t>(k.wall)) && k.slot >= 0 &&
                           static_cast<std::size_t>(k.slot) < kMaxMeshContacts;
        const std::ptrdiff_t e =
            a >= 0 && valid ? list.find(static_cast<std::size_t>(k.wall), static_cast<std::uint32_t>(a)) : -1;
        if (e < 0) {
            missing();
            continue;
        }
        list.mesh_slots(static_cast<std::size_t>(k.wall), static_cast<std::uint32_t>(e))[k.slot] = k.state;
    }
}

}  // namespace demmat
