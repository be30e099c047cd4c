#pragma once
// Half Verlet list of particle pairs (i < j by slot) within R_i + R_j + skin (+ the contact
// reach of a cohesive law, whose contacts outlast touching), in compressed rows, with each
// entry's contact history stored beside it, so the force loop reads history without a lookup.
// A history record is `width` vectors (the law's ContactLaw::history_width: the tangential
// displacement delta_t of eq 16, then a rolling spring, then a cohesive contact's state), one
// by default. A rebuild carries the history of every pair that is still listed; pairs that left
// the list forget theirs.
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "demmat/core/vec3.hpp"
#include "demmat/neighbor/cell_grid.hpp"
#include "demmat/particles/particles.hpp"

namespace demmat {

class PairList {
public:
    // threads: OpenMP threads for the build; the list is the same for any count
    // reach: added to R_i + R_j + skin (a cohesive law's pull-off separation), 0 otherwise
    void build(const ParticleStore& particles, const CellGrid& grid, double skin, int threads = 1,
               double reach = 0.0);
    // Vectors per history record; changing it empties the list (histories of another width
    // cannot be carried).
    void set_history_width(std::size_t width) {
        if (width != width_) *this = PairList{width};
    }
    std::size_t history_width() const { return width_; }

    std::size_t rows() const { return offsets_.empty() ? 0 : offsets_.size() - 1; }
    std::uint32_t row_begin(std::size_t i) const { return offsets_[i]; }
    std::uint32_t row_end(std::size_t i) const { return offsets_[i + 1]; }
    std::uint32_t partner(std::uint32_t entry) const { return partner_[entry]; }
    // the first vector of an entry's record (delta_t), and the whole record
    Vec3& history(std::uint32_t entry) { return history_[entry * width_]; }
    const Vec3& history(std::uint32_t entry) const { return history_[entry * width_]; }
    Vec3* record(std::uint32_t entry) { return &history_[entry * width_]; }
    const Vec3* record(std::uint32_t entry) const { return &history_[entry * width_]; }
    std::size_t size() const { return partner_.size(); }

    // The arrays as raw pointers, for the force loop: held in locals, they need not be reloaded
    // after each store of a force (which the compiler must assume could change a vector).
    struct View {
        const std::uint32_t* offsets;
        const std::uint32_t* partner;
        const std::uint32_t* row;  // each entry's row (i of the pair): the list read as a flat array of pairs
        Vec3* history;  // record of entry e at history + e * width
    };
    View view() { return {offsets_.data(), partner_.data(), row_.data(), history_.data()}; }
    // The entry of pair (i, j), i < j, or -1 when it is not listed.
    std::ptrdiff_t find(std::uint32_t i, std::uint32_t j) const;
    // A pair at zero distance seen by the last build (the lowest row's, its first partner), or
    // {0, 0} when none: such a pair has no contact normal (eq 3 divides by the distance), so the
    // force pass leaves it out and the world refuses the state (World::local_instability).
    struct Coincident {
        std::uint32_t i = 0, j = 0;
        explicit operator bool() const { return i != j; }
    };
    Coincident coincident() const { return coincident_; }
    // Particles appended after the rows (a pour): the list grows to `rows` rows and takes the
    // pairs `added` (row, partner; row < partner, sorted), each at the end of its row (its
    // partner is a new slot, above every old one), with no history; the old entries keep
    // theirs. The list is then what a build would list for those pairs, in a build's order.
    void insert(std::size_t rows, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& added);
    // A pair at zero distance found while inserting (as a build records one).
    void note_coincident(std::uint32_t i, std::uint32_t j) {
        if (!coincident_) coincident_ = {i, j};
    }
    // Empties the list and the previous one (nothing is carried into the next build) and frees them.
    void release() { *this = PairList{width_}; }
    // The particles were reordered, the particle of old slot s now in slot new_slot[s]: every
    // pair moves to its new row, with its history (seen from the other particle where the two
    // swapped order), and the rows are sorted by partner again, as a build leaves them.
    void permute(const std::vector<std::uint32_t>& new_slot);
    // A record written for row i of pair (i, j), as row j's: delta_t and the rolling spring are
    // i's relative to j and change sign; a cohesive contact's state (the third vector) is the pair's.
    static void reverse_record(Vec3* record, std::size_t width) {
        for (std::size_t v = 0; v < std::min<std::size_t>(width, 2); ++v) record[v] = -record[v];
    }

    PairList() = default;

private:
    explicit PairList(std::size_t width) : width_(width) {}
    std::size_t width_ = 1;
    std::vector<std::uint32_t> offsets_, partner_, row_;
    std::vector<Vec3> history_;
    std::vector<std::uint32_t> old_offsets_, old_partner_;  // kept to reuse their memory
    std::vector<Vec3> old_history_;
    // a threaded build's rows, block by block, before they are copied into place
    std::vector<std::vector<std::uint32_t>> block_partners_;
    Coincident coincident_;
    std::vector<Coincident> block_coincident_;

    void fill_history(std::size_t row, bool carry);
    void fill_rows(std::size_t begin, std::size_t end);
};

}  // namespace demmat
