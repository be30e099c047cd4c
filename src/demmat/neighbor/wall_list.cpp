#include "demmat/neighbor/wall_list.hpp"

#include <algorithm>

#include "demmat/core/parallel.hpp"

namespace demmat {

void WallList::build(const ParticleStore& p, const CellGrid& grid, const std::vector<Wall>& walls, double skin,
                     double max_radius, int threads, double reach) {
    std::swap(offsets_, old_offsets_);
    std::swap(particle_, old_particle_);
    std::swap(history_, old_history_);
    std::swap(slot_base_, old_slot_base_);
    std::swap(mesh_slots_, old_mesh_slots_);
    // the same slots, or particles appended after them (a pour): an old entry's slot still names
    // the same particle
    const bool carry = old_offsets_.size() == walls.size() + 1 && old_particle_count_ <= p.size();
    old_particle_count_ = p.size();

    // each wall's candidates in a list of its own, walls shared among the threads (an infinite
    // plane scans every particle), then laid end to end
    per_wall_.resize(walls.size());
    const auto near = [&](const Wall& wall, std::uint32_t i) {
        if (wall.mesh()) return wall.mesh_within(p.position[i], p.radius[i] + skin + reach);
        return wall.proximity(p.position[i]).distance < p.radius[i] + skin + reach;
    };
    const auto nw = static_cast<std::ptrdiff_t>(walls.size());
    const bool parallel = nw > 1 && runs_parallel(threads, p.size());
#pragma omp parallel for num_threads(threads) if (parallel) schedule(dynamic, 1)
    for (std::ptrdiff_t sw = 0; sw < nw; ++sw) {
        const auto w = static_cast<std::size_t>(sw);
        const Wall& wall = walls[w];
        std::vector<std::uint32_t>& mine = per_wall_[w];
        mine.clear();
        if (!wall.is_bounded()) {
            // owned particles only: a ghost's wall contacts are its owner's
            for (std::uint32_t i = 0; i < p.owned; ++i)
                if (near(wall, i)) mine.push_back(i);
        } else {
            Vec3 lo, hi;
            wall.bounds(lo, hi);
            const double box_reach = max_radius + skin + reach;
            int c0[3], c1[3];
            for (int a = 0; a < 3; ++a) {
                c0[a] = grid.coord(lo[a] - box_reach, a);
                c1[a] = grid.coord(hi[a] + box_reach, a);
            }
            const auto& sorted = grid.sorted();
            for (int z = c0[2]; z <= c1[2]; ++z)
                for (int y = c0[1]; y <= c1[1]; ++y)
                    for (int x = c0[0]; x <= c1[0]; ++x) {
                        const std::size_t c = grid.cell_index(x, y, z);
                        for (std::uint32_t k = grid.begin(c); k < grid.end(c); ++k)
                            if (sorted[k] < p.owned && near(wall, sorted[k])) mine.push_back(sorted[k]);
                    }
            std::sort(mine.begin(), mine.end());
        }
    }
    offsets_.assign(walls.size() + 1, 0);
    particle_.clear();
    for (std::size_t w = 0; w < walls.size(); ++w) {
        particle_.insert(particle_.end(), per_wall_[w].begin(), per_wall_[w].end());
        offsets_[w + 1] = static_cast<std::uint32_t>(particle_.size());
    }

    history_.assign(particle_.size() * width_, Vec3{});
    slot_base_.assign(walls.size() + 1, 0);
    for (std::size_t w = 0; w < walls.size(); ++w)
        slot_base_[w + 1] = slot_base_[w] + (walls[w].mesh() ? kMaxMeshContacts * (offsets_[w + 1] - offsets_[w]) : 0);
    mesh_slots_.assign(slot_base_.back(), MeshSlot{});
    if (!carry) return;
    for (std::size_t w = 0; w < walls.size(); ++w) {
        const bool slots = has_slots(w) && old_slot_base_[w + 1] > old_slot_base_[w];
        std::uint32_t o = old_offsets_[w];
        for (std::uint32_t e = offsets_[w]; e < offsets_[w + 1] && o < old_offsets_[w + 1]; ++e) {
            while (o < old_offsets_[w + 1] && old_particle_[o] < particle_[e]) ++o;
            if (!(o < old_offsets_[w + 1] && old_particle_[o] == particle_[e])) continue;
            std::copy_n(&old_history_[o * width_], width_, &history_[e * width_]);
            if (slots)
                std::copy_n(&old_mesh_slots_[old_slot_base_[w] + (o - old_offsets_[w]) * kMaxMeshContacts],
                            kMaxMeshContacts, mesh_slots(w, e));
        }
    }
}

void WallList::insert(const ParticleStore& p, std::size_t first, const std::vector<Wall>& walls, double skin,
                      double reach) {
    const std::size_t nw = walls.size();
    per_wall_.resize(nw);
    for (std::size_t w = 0; w < nw; ++w) {
        std::vector<std::uint32_t>& mine = per_wall_[w];
        mine.clear();
        for (auto i = static_cast<std::uint32_t>(first); i < p.owned; ++i) {
            const bool near = walls[w].mesh() ? walls[w].mesh_within(p.position[i], p.radius[i] + skin + reach)
                                              : walls[w].proximity(p.position[i]).distance < p.radius[i] + skin + reach;
            if (near) mine.push_back(i);
        }
    }
    // laid out in the buffers of the list before (which nothing reads), then swapped in
    old_offsets_.assign(nw + 1, 0);
    old_slot_base_.assign(nw + 1, 0);
    for (std::size_t w = 0; w < nw; ++w) {
        const std::uint32_t count = offsets_[w + 1] - offsets_[w] + static_cast<std::uint32_t>(per_wall_[w].size());
        old_offsets_[w + 1] = old_offsets_[w] + count;
        old_slot_base_[w + 1] = old_slot_base_[w] + (walls[w].mesh() ? kMaxMeshContacts * count : 0);
    }
    old_particle_.resize(old_offsets_[nw]);
    old_history_.assign(std::size_t{old_offsets_[nw]} * width_, Vec3{});
    old_mesh_slots_.assign(old_slot_base_[nw], MeshSlot{});
    for (std::size_t w = 0; w < nw; ++w) {
        const std::uint32_t from = offsets_[w], count = offsets_[w + 1] - from, to = old_offsets_[w];
        std::copy_n(particle_.begin() + from, count, old_particle_.begin() + to);
        std::copy(per_wall_[w].begin(), per_wall_[w].end(), old_particle_.begin() + to + count);
        std::copy_n(history_.begin() + std::size_t{from} * width_, std::size_t{count} * width_,
                    old_history_.begin() + std::size_t{to} * width_);
        if (slot_base_[w + 1] > slot_base_[w])
            std::copy(mesh_slots_.begin() + static_cast<std::ptrdiff_t>(slot_base_[w]),
                      mesh_slots_.begin() + static_cast<std::ptrdiff_t>(slot_base_[w + 1]),
                      old_mesh_slots_.begin() + static_cast<std::ptrdiff_t>(old_slot_base_[w]));
    }
    std::swap(offsets_, old_offsets_);
    std::swap(particle_, old_particle_);
    std::swap(history_, old_history_);
    std::swap(slot_base_, old_slot_base_);
    std::swap(mesh_slots_, old_mesh_slots_);
    old_particle_count_ = p.size();
}

void WallList::permute(const std::vector<std::uint32_t>& new_slot) {
    // laid out in the buffers of the list before (which nothing reads), then swapped in
    old_offsets_ = offsets_;
    old_slot_base_ = slot_base_;
    old_particle_.resize(particle_.size());
    old_history_.resize(history_.size());
    old_mesh_slots_.resize(mesh_slots_.size());
    std::vector<std::uint32_t> entry;
    for (std::size_t w = 0; w < walls(); ++w) {
        entry.resize(offsets_[w + 1] - offsets_[w]);
        for (std::size_t k = 0; k < entry.size(); ++k) entry[k] = offsets_[w] + static_cast<std::uint32_t>(k);
        // slots are unique within a wall: the order is total
        std::sort(entry.begin(), entry.end(),
                  [&](std::uint32_t a, std::uint32_t b) { return new_slot[particle_[a]] < new_slot[particle_[b]]; });
        for (std::size_t k = 0; k < entry.size(); ++k) {
            const std::uint32_t from = entry[k], to = offsets_[w] + static_cast<std::uint32_t>(k);
            old_particle_[to] = new_slot[particle_[from]];
            std::copy_n(&history_[from * width_], width_, &old_history_[to * width_]);
            if (has_slots(w))
                std::copy_n(mesh_slots(w, from), kMaxMeshContacts,
                            &old_mesh_slots_[slot_base_[w] + (to - offsets_[w]) * kMaxMeshContacts]);
        }
    }
    std::swap(offsets_, old_offsets_);
    std::swap(particle_, old_particle_);
    std::swap(history_, old_history_);
    std::swap(slot_base_, old_slot_base_);
    std::swap(mesh_slots_, old_mesh_slots_);
}

std::uint32_t WallList::lower_bound(std::size_t wall, std::size_t slot) const {
    const auto first = particle_.begin() + offsets_[wall], last = particle_.begin() + offsets_[wall + 1];
    if (first == last || slot <= *first) return offsets_[wall];
    if (slot > last[-1]) return offsets_[wall + 1];
    return static_cast<std::uint32_t>(std::lower_bound(first, last, slot) - particle_.begin());
}

std::ptrdiff_t WallList::find(std::size_t wall, std::uint32_t particle) const {
    if (wall >= walls()) return -1;
    const auto first = particle_.begin() + offsets_[wall], last = particle_.begin() + offsets_[wall + 1];
    const auto it = std::lower_bound(first, last, particle);
    return (it != last && *it == particle) ? it - particle_.begin() : -1;
}

}  // namespace demmat
