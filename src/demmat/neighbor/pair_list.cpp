#include "demmat/neighbor/pair_list.hpp"

#include <algorithm>

namespace demmat {

void PairList::build(const ParticleStore& p, const CellGrid& grid, double skin) {
    std::swap(offsets_, old_offsets_);
    std::swap(partner_, old_partner_);
    std::swap(history_, old_history_);
    const std::size_t n = p.size();
    const bool carry = old_offsets_.size() == n + 1;  // same storage: slots still name the same particles

    offsets_.assign(n + 1, 0);
    partner_.clear();
    history_.clear();
    const auto& sorted = grid.sorted();
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3& xi = p.position[i];
        const double ri = p.radius[i] + skin;
        const int cx = grid.coord(xi.x, 0), cy = grid.coord(xi.y, 1), cz = grid.coord(xi.z, 2);
        const std::size_t row_start = partner_.size();
        for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, grid.dim(2) - 1); ++z)
            for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, grid.dim(1) - 1); ++y)
                for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, grid.dim(0) - 1); ++x) {
                    const std::size_t c = grid.cell_index(x, y, z);
                    for (std::uint32_t k = grid.begin(c); k < grid.end(c); ++k) {
                        const std::uint32_t j = sorted[k];
                        if (j <= i) continue;
                        const double reach = ri + p.radius[j];
                        if (norm2(xi - p.position[j]) < reach * reach) partner_.push_back(j);
                    }
                }
        std::sort(partner_.begin() + static_cast<std::ptrdiff_t>(row_start), partner_.end());
        offsets_[i + 1] = static_cast<std::uint32_t>(partner_.size());

        // carry history: both rows are sorted by partner, so one merge pass finds the survivors
        history_.resize(partner_.size());
        if (!carry) continue;
        std::uint32_t o = old_offsets_[i];
        const std::uint32_t oend = old_offsets_[i + 1];
        for (std::size_t e = row_start; e < partner_.size() && o < oend; ++e) {
            while (o < oend && old_partner_[o] < partner_[e]) ++o;
            if (o < oend && old_partner_[o] == partner_[e]) history_[e] = old_history_[o];
        }
    }
}

std::ptrdiff_t PairList::find(std::uint32_t i, std::uint32_t j) const {
    if (i >= rows()) return -1;
    const auto first = partner_.begin() + offsets_[i], last = partner_.begin() + offsets_[i + 1];
    const auto it = std::lower_bound(first, last, j);
    return (it != last && *it == j) ? it - partner_.begin() : -1;
}

}  // namespace demmat
