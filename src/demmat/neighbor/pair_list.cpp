#include "demmat/neighbor/pair_list.hpp"

#include <algorithm>

#include "demmat/core/parallel.hpp"

namespace demmat {

namespace {

// Calls visit(j) for every j > i whose sphere lies within the skin of sphere i. Slots from
// `owned` on are ghosts (parallel/halo.hpp): a pair with one is listed where the owned particle
// has the lower id, so that of the two ranks (or the two images) that see the pair one
// evaluates it; pairs of two ghosts are evaluated by their owners. A pair at zero distance is
// listed and also recorded in `coincident` (the first of the row, if none is yet).
template <class Visit>
void for_each_candidate(const ParticleStore& p, const CellGrid& grid, double skin, std::size_t i,
                        PairList::Coincident& coincident, Visit&& visit) {
    // skin: the skin plus any contact reach
    const auto& sorted = grid.sorted();
    const Vec3& xi = p.position[i];
    const double ri = p.radius[i] + skin;
    const std::size_t owned = p.owned;
    if (i >= owned) return;
    const int cx = grid.coord(xi.x, 0), cy = grid.coord(xi.y, 1), cz = grid.coord(xi.z, 2);
    for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, grid.dim(2) - 1); ++z)
        for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, grid.dim(1) - 1); ++y)
            for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, grid.dim(0) - 1); ++x) {
                const std::size_t c = grid.cell_index(x, y, z);
                for (std::uint32_t k = grid.begin(c); k < grid.end(c); ++k) {
                    const std::uint32_t j = sorted[k];
                    if (j <= i || (j >= owned && !(p.id[i] < p.id[j]))) continue;
                    const double reach = ri + p.radius[j];
                    const double d2 = norm2(xi - p.position[j]);
                    if (d2 < reach * reach) visit(j);
                    if (d2 == 0.0 && !coincident) coincident = {static_cast<std::uint32_t>(i), j};
                }
            }
}

// Sizes v to count elements, their values unspecified (every caller overwrites them all). The
// vectors resized here hold the list from two builds ago, which nothing reads: one too small is
// freed before the larger one is allocated, so a list that grows never holds its old buffer and
// the new one at once (a copy of the whole list at the peak of a rebuild). It is allocated an
// eighth larger than asked: fresh memory costs a page fault per 4 KB when first written (some
// 8 us each on the paravirtualised VM we measure on), and a list that grows by a few entries
// took a fresh buffer at every build. At 10^5 particles settling (the list grows by half)
// refilling the history took 23 ms a build, 5 % of a two-thread run.
template <class T>
void resize_discarding(std::vector<T>& v, std::size_t count) {
    if (v.capacity() < count) {
        v = std::vector<T>();
        v.reserve(count + count / 8);
    }
    v.resize(count);
}

}  // namespace

void PairList::build(const ParticleStore& p, const CellGrid& grid, double list_skin, int threads, double reach) {
    const double skin = list_skin + reach;
    std::swap(offsets_, old_offsets_);
    std::swap(partner_, old_partner_);
    std::swap(history_, old_history_);
    const std::size_t n = p.size();
    // the same slots, or particles appended after them (a pour): the old rows still name the same
    // particles (a permutation discards the lists first: neighbor_search.hpp)
    const std::size_t old_rows = old_offsets_.empty() ? 0 : old_offsets_.size() - 1;
    const bool carry = old_rows > 0 && old_rows <= n;
    offsets_.assign(n + 1, 0);
    coincident_ = {};
    if (!runs_parallel(threads, n)) {
        partner_.clear();
        for (std::size_t i = 0; i < n; ++i) {
            const std::size_t row_start = partner_.size();
            for_each_candidate(p, grid, skin, i, coincident_, [&](std::uint32_t j) { partner_.push_back(j); });
            offsets_[i + 1] = static_cast<std::uint32_t>(partner_.size());
            std::sort(partner_.begin() + static_cast<std::ptrdiff_t>(row_start), partner_.end());
        }
        resize_discarding(history_, partner_.size() * width_);
        for (std::size_t i = 0; i < n; ++i) fill_history(i, carry && i < old_rows);
        resize_discarding(row_, partner_.size());
        fill_rows(0, n);
        return;
    }
    // in parallel: each thread searches its block of rows once into a buffer of its own, then
    // the rows are laid out and each block copied into place: the same list as one thread's
    // (searching twice, to count and then to fill in place, made the build 1.7 x dearer)
    const auto T = static_cast<std::size_t>(threads);
    block_partners_.resize(T);
    block_coincident_.assign(T, Coincident{});
    const auto bound = [&](std::size_t t) { return block_start(n, t, T); };
#pragma omp parallel num_threads(threads)
    {
#pragma omp for schedule(static, 1)
        for (std::size_t t = 0; t < T; ++t) {
            std::vector<std::uint32_t>& rows = block_partners_[t];
            rows.clear();
            for (std::size_t i = bound(t); i < bound(t + 1); ++i) {
                const std::size_t row_start = rows.size();
                for_each_candidate(p, grid, skin, i, block_coincident_[t], [&](std::uint32_t j) { rows.push_back(j); });
                std::sort(rows.begin() + static_cast<std::ptrdiff_t>(row_start), rows.end());
                offsets_[i + 1] = static_cast<std::uint32_t>(rows.size() - row_start);
            }
        }
#pragma omp single
        {
            for (const Coincident& c : block_coincident_)  // the lowest row's, as one thread finds it
                if (c && !coincident_) coincident_ = c;
            for (std::size_t i = 0; i < n; ++i) offsets_[i + 1] += offsets_[i];
            resize_discarding(partner_, offsets_[n]);
            resize_discarding(history_, std::size_t{offsets_[n]} * width_);
            resize_discarding(row_, offsets_[n]);
        }
#pragma omp for schedule(static, 1)
        for (std::size_t t = 0; t < T; ++t) {
            const std::vector<std::uint32_t>& rows = block_partners_[t];
            std::copy(rows.begin(), rows.end(), partner_.begin() + offsets_[bound(t)]);
            for (std::size_t i = bound(t); i < bound(t + 1); ++i) fill_history(i, carry && i < old_rows);
            fill_rows(bound(t), bound(t + 1));
        }
    }
}

void PairList::insert(std::size_t n, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& added) {
    const std::size_t old = this->rows();
    // laid out in the buffers of the list before (which nothing reads), then swapped in
    resize_discarding(old_offsets_, n + 1);
    old_offsets_[0] = 0;
    std::size_t a = 0;
    for (std::size_t i = 0; i < n; ++i) {
        std::size_t count = i < old ? offsets_[i + 1] - offsets_[i] : 0;
        while (a < added.size() && added[a].first == i) ++count, ++a;
        old_offsets_[i + 1] = old_offsets_[i] + static_cast<std::uint32_t>(count);
    }
    const std::size_t entries = old_offsets_[n];
    resize_discarding(old_partner_, entries);
    resize_discarding(old_history_, entries * width_);
    a = 0;
    for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t e = old_offsets_[i];
        if (i < old) {
            const std::uint32_t from = offsets_[i], count = offsets_[i + 1] - from;
            std::copy_n(partner_.begin() + from, count, old_partner_.begin() + e);
            std::copy_n(history_.begin() + std::size_t{from} * width_, std::size_t{count} * width_,
                        old_history_.begin() + std::size_t{e} * width_);
            e += count;
        }
        for (; a < added.size() && added[a].first == i; ++a, ++e) {
            old_partner_[e] = added[a].second;
            std::fill_n(old_history_.begin() + std::size_t{e} * width_, width_, Vec3{});
        }
    }
    std::swap(offsets_, old_offsets_);
    std::swap(partner_, old_partner_);
    std::swap(history_, old_history_);
    resize_discarding(row_, entries);
    fill_rows(0, n);
}

void PairList::fill_rows(std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
        std::fill(row_.begin() + offsets_[i], row_.begin() + offsets_[i + 1], static_cast<std::uint32_t>(i));
}

// Row i's entries start from no history, or with `carry` take the history of the same pair in
// the old list: both rows are sorted by partner, so one merge pass finds the survivors.
void PairList::fill_history(std::size_t i, bool carry) {
    std::fill_n(history_.data() + std::size_t{offsets_[i]} * width_, std::size_t{offsets_[i + 1] - offsets_[i]} * width_, Vec3{});
    if (!carry) return;
    std::uint32_t o = old_offsets_[i];
    const std::uint32_t oend = old_offsets_[i + 1];
    for (std::uint32_t e = offsets_[i]; e < offsets_[i + 1] && o < oend; ++e) {
        while (o < oend && old_partner_[o] < partner_[e]) ++o;
        if (o < oend && old_partner_[o] == partner_[e])
            std::copy_n(&old_history_[o * width_], width_, &history_[e * width_]);
    }
}

void PairList::permute(const std::vector<std::uint32_t>& new_slot) {
    const std::size_t n = new_slot.size(), entries = size();
    if (coincident_) coincident_ = {new_slot[coincident_.i], new_slot[coincident_.j]};
    // the new list is laid out in the buffers of the one before (which nothing reads), then swapped in
    resize_discarding(old_offsets_, n + 1);
    std::fill(old_offsets_.begin(), old_offsets_.end(), 0u);
    const auto new_row = [&](std::size_t i, std::uint32_t e) { return std::min(new_slot[i], new_slot[partner_[e]]); };
    for (std::size_t i = 0; i < rows(); ++i)
        for (std::uint32_t e = offsets_[i]; e < offsets_[i + 1]; ++e) ++old_offsets_[new_row(i, e) + 1];
    for (std::size_t i = 0; i < n; ++i) old_offsets_[i + 1] += old_offsets_[i];
    // each new entry's partner, and the old entry it comes from
    std::vector<std::uint32_t> next(old_offsets_.begin(), old_offsets_.end() - 1), source(entries);
    resize_discarding(old_partner_, entries);
    for (std::size_t i = 0; i < rows(); ++i)
        for (std::uint32_t e = offsets_[i]; e < offsets_[i + 1]; ++e) {
            const std::uint32_t row = new_row(i, e), k = next[row]++;
            old_partner_[k] = std::max(new_slot[i], new_slot[partner_[e]]);
            source[k] = e;
        }
    // each row in partner order (a row has a few entries: insertion sort), and its records,
    // reversed where the old partner is now the row's particle
    resize_discarding(old_history_, entries * width_);
    for (std::uint32_t r = 0; r < n; ++r) {
        const std::uint32_t first = old_offsets_[r], last = old_offsets_[r + 1];
        for (std::uint32_t k = first + 1; k < last; ++k)
            for (std::uint32_t m = k; m > first && old_partner_[m - 1] > old_partner_[m]; --m) {
                std::swap(old_partner_[m - 1], old_partner_[m]);
                std::swap(source[m - 1], source[m]);
            }
        for (std::uint32_t k = first; k < last; ++k) {
            Vec3* record = old_history_.data() + std::size_t{k} * width_;
            std::copy_n(history_.data() + std::size_t{source[k]} * width_, width_, record);
            if (new_slot[partner_[source[k]]] == r) reverse_record(record, width_);
        }
    }
    std::swap(offsets_, old_offsets_);
    std::swap(partner_, old_partner_);
    std::swap(history_, old_history_);
    resize_discarding(row_, entries);
    fill_rows(0, n);
}

std::ptrdiff_t PairList::find(std::uint32_t i, std::uint32_t j) const {
    if (i >= rows()) return -1;
    const auto first = partner_.begin() + offsets_[i], last = partner_.begin() + offsets_[i + 1];
    const auto it = std::lower_bound(first, last, j);
    return (it != last && *it == j) ? it - partner_.begin() : -1;
}

}  // namespace demmat
