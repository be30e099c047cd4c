#include "demmat/neighbor/pair_list.hpp"

#include <algorithm>

#include "demmat/core/parallel.hpp"

namespace demmat {

void PairList::build(const ParticleStore& p, const CellGrid& grid, double skin, int threads) {
    std::swap(offsets_, old_offsets_);
    std::swap(partner_, old_partner_);
    std::swap(history_, old_history_);
    const std::size_t n = p.size();
    const bool carry = old_offsets_.size() == n + 1;  // same storage: slots still name the same particles
    offsets_.assign(n + 1, 0);
    const std::size_t T = threads > 1 && n >= kParallelMinimum ? static_cast<std::size_t>(threads) : 1;
    if (T == 1) {
        partner_.clear();
        history_.clear();
        build_rows(p, grid, skin, carry, 0, n, partner_, history_);
        return;
    }
    // rows are independent: each thread builds a block of them into its own buffers (offsets
    // relative to the block), then the blocks are laid end to end: the same list as one thread's
    block_partner_.resize(T);
    block_history_.resize(T);
    std::vector<std::size_t> base(T + 1, 0);
#pragma omp parallel num_threads(static_cast<int>(T))
    {
#pragma omp for schedule(static, 1)
        for (std::size_t t = 0; t < T; ++t) {
            block_partner_[t].clear();
            block_history_[t].clear();
            build_rows(p, grid, skin, carry, n * t / T, n * (t + 1) / T, block_partner_[t], block_history_[t]);
        }
#pragma omp single
        {
            for (std::size_t t = 0; t < T; ++t) base[t + 1] = base[t] + block_partner_[t].size();
            partner_.resize(base[T]);
            history_.resize(base[T]);
        }
#pragma omp for schedule(static, 1)
        for (std::size_t t = 0; t < T; ++t) {
            const auto shift = static_cast<std::uint32_t>(base[t]);
            for (std::size_t i = n * t / T; i < n * (t + 1) / T; ++i) offsets_[i + 1] += shift;
            std::copy(block_partner_[t].begin(), block_partner_[t].end(), partner_.begin() + static_cast<std::ptrdiff_t>(base[t]));
            std::copy(block_history_[t].begin(), block_history_[t].end(), history_.begin() + static_cast<std::ptrdiff_t>(base[t]));
        }
    }
}

// Rows [begin, end) appended to partner/history; offsets_[i + 1] gets the row's end relative
// to the start of these buffers.
void PairList::build_rows(const ParticleStore& p, const CellGrid& grid, double skin, bool carry, std::size_t begin,
                          std::size_t end, std::vector<std::uint32_t>& partner, std::vector<Vec3>& history) {
    const auto& sorted = grid.sorted();
    for (std::size_t i = begin; i < end; ++i) {
        const Vec3& xi = p.position[i];
        const double ri = p.radius[i] + skin;
        const int cx = grid.coord(xi.x, 0), cy = grid.coord(xi.y, 1), cz = grid.coord(xi.z, 2);
        const std::size_t row_start = partner.size();
        for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, grid.dim(2) - 1); ++z)
            for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, grid.dim(1) - 1); ++y)
                for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, grid.dim(0) - 1); ++x) {
                    const std::size_t c = grid.cell_index(x, y, z);
                    for (std::uint32_t k = grid.begin(c); k < grid.end(c); ++k) {
                        const std::uint32_t j = sorted[k];
                        if (j <= i) continue;
                        const double reach = ri + p.radius[j];
                        if (norm2(xi - p.position[j]) < reach * reach) partner.push_back(j);
                    }
                }
        std::sort(partner.begin() + static_cast<std::ptrdiff_t>(row_start), partner.end());
        offsets_[i + 1] = static_cast<std::uint32_t>(partner.size());

        // carry history: both rows are sorted by partner, so one merge pass finds the survivors
        history.resize(partner.size());
        if (!carry) continue;
        std::uint32_t o = old_offsets_[i];
        const std::uint32_t oend = old_offsets_[i + 1];
        for (std::size_t e = row_start; e < partner.size() && o < oend; ++e) {
            while (o < oend && old_partner_[o] < partner[e]) ++o;
            if (o < oend && old_partner_[o] == partner[e]) history[e] = old_history_[o];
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
