#include "demmat/neighbor/neighbor_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "demmat/core/parallel.hpp"

namespace demmat {

bool NeighborSearch::needs_rebuild(const ParticleStore& p, const std::vector<Wall>& walls,
                                   std::optional<double> owned_move2) const {
    if (!valid_ || position_at_build_.size() != p.size() || wall_placement_at_build_.size() != walls.size())
        return true;
    double dp2 = 0;
    if (owned_move2) {
        dp2 = *owned_move2;
    } else {
        const Vec3 *x = p.position.data(), *x0 = position_at_build_.data();
        bool finite = true;
        dp2 = largest_value(threads_, p.owned,  // ghosts move with their owners
                            [&](std::size_t i) { return norm2(x[i] - x0[i]); }, finite);
        if (!finite) return true;  // a NaN keeps it rebuilding
    }
    // the farthest any point of a wall has moved (its translation, plus what a turn moves):
    // the largest of the walls' norms, the same bits as the root of the largest norm2
    double dw = 0;
    for (std::size_t w = 0; w < walls.size(); ++w) dw = std::max(dw, walls[w].travel_since(wall_placement_at_build_[w]));
    const double dp = std::sqrt(dp2);
    return !(dp + std::max(dp, dw) <= skin_);  // NaN rebuilds too
}

double NeighborSearch::largest_move2(const ParticleStore& p, std::size_t begin, std::size_t end) const {
    const Vec3 *x = p.position.data(), *x0 = position_at_build_.data();
    double top = 0;
    bool numbers = true;
    for (std::size_t i = begin; i < end; ++i) {
        const double d2 = norm2(x[i] - x0[i]);
        top = std::max(top, d2);  // drops a NaN, which `numbers` keeps
        numbers = numbers && d2 == d2;
    }
    return numbers ? top : std::numeric_limits<double>::quiet_NaN();
}

bool NeighborSearch::update(const ParticleStore& p, const std::vector<Wall>& walls, std::optional<double> owned_move2) {
    if (!needs_rebuild(p, walls, owned_move2)) return false;
    double max_radius = 0;
    for (double r : p.radius) max_radius = std::max(max_radius, r);
    rebuild(p, walls, max_radius);
    return true;
}

void NeighborSearch::rebuild(const ParticleStore& p, const std::vector<Wall>& walls, double max_radius) {
    const double reach = reach_for(max_radius);
    grid_.build(p.position, p.size(), 2.0 * max_radius + skin_ + reach);
    pairs_.build(p, grid_, skin_, threads_, reach);
    walls_.build(p, grid_, walls, skin_, max_radius, threads_, reach);
    built_reach_ = reach;
    built_reach_coefficient_ = reach_coefficient_;
    position_at_build_.assign(p.position.begin(), p.position.end());
    built_max_radius_ = max_radius;
    built_count_ = p.size();
    wall_placement_at_build_.clear();
    for (const auto& w : walls) wall_placement_at_build_.push_back(w.placement());
    valid_ = true;
    ++builds_;
}

bool NeighborSearch::append(const ParticleStore& p, const std::vector<Wall>& walls) {
    const std::size_t first = position_at_build_.size(), n = p.size();
    constexpr std::size_t kMostAppended = 4096;  // a pair test each between the appended ones
    if (!valid_ || built_count_ == kGridStale || p.owned != n || first >= n || first < built_count_ ||
        n - built_count_ > kMostAppended)
        return false;
    if (walls.size() != wall_placement_at_build_.size() || pairs_.rows() != first) return false;
    for (std::size_t s = first; s < n; ++s)
        if (!(p.radius[s] <= built_max_radius_)) return false;
    const double reach = built_reach_, skin = skin_ + reach;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> added;
    const auto& sorted = grid_.sorted();
    for (std::size_t s = first; s < n; ++s) {
        const Vec3& xs = p.position[s];
        const double rs = p.radius[s] + skin;
        const auto consider = [&](std::uint32_t i) {
            const double r = rs + p.radius[i], d2 = norm2(p.position[i] - xs);
            if (d2 < r * r) added.emplace_back(i, static_cast<std::uint32_t>(s));
            if (d2 == 0.0) pairs_.note_coincident(i, static_cast<std::uint32_t>(s));
        };
        const int cx = grid_.coord(xs.x, 0), cy = grid_.coord(xs.y, 1), cz = grid_.coord(xs.z, 2);
        for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, grid_.dim(2) - 1); ++z)
            for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, grid_.dim(1) - 1); ++y)
                for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, grid_.dim(0) - 1); ++x) {
                    const std::size_t c = grid_.cell_index(x, y, z);
                    for (std::uint32_t k = grid_.begin(c); k < grid_.end(c); ++k) consider(sorted[k]);
                }
        // appended since the build, not in the grid: these and the earlier new ones of this call
        for (std::size_t r = built_count_; r < s; ++r) consider(static_cast<std::uint32_t>(r));
    }
    std::sort(added.begin(), added.end());
    pairs_.insert(n, added);
    walls_.insert(p, first, walls, skin_, reach);
    position_at_build_.insert(position_at_build_.end(), p.position.begin() + static_cast<std::ptrdiff_t>(first),
                              p.position.end());
    ++appends_;
    return true;
}

void NeighborSearch::permute(const std::vector<std::size_t>& order) {
    if (!valid_ || position_at_build_.size() != order.size()) {
        discard();
        return;
    }
    std::vector<std::uint32_t> new_slot(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) new_slot[order[k]] = static_cast<std::uint32_t>(k);
    pairs_.permute(new_slot);
    walls_.permute(new_slot);
    const std::vector<Vec3> built = position_at_build_;
    for (std::size_t k = 0; k < order.size(); ++k) position_at_build_[k] = built[order[k]];
    built_count_ = kGridStale;  // the grid names the old slots: no append until the next build
}

double NeighborSearch::reach_for(double max_radius) const {
    return reach_coefficient_ > 0.0 ? reach_coefficient_ * std::cbrt(max_radius) : 0.0;
}

}  // namespace demmat
