#include "demmat/neighbor/cell_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace demmat {

void CellGrid::build(const std::vector<Vec3>& position, std::size_t count, double min_cell_size) {
    const double inf = std::numeric_limits<double>::infinity();
    Vec3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
    for (std::size_t i = 0; i < count; ++i) {
        const Vec3& p = position[i];
        if (!is_finite(p)) continue;  // a blown-up particle must not blow up the grid; coord() clamps it
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    if (!(lo.x <= hi.x)) lo = hi = {};  // no finite position at all
    lo_ = lo;
    cell_ = min_cell_size > 0 ? min_cell_size : 1.0;
    const double max_cells = std::max<double>(64.0, 4.0 * static_cast<double>(count));
    bool fits = false;
    for (int attempt = 0; attempt < 64 && !fits; ++attempt) {
        double total = 1;
        for (int a = 0; a < 3; ++a) {
            const double cells = std::floor((hi[a] - lo[a]) / cell_);  // inf when the extent overflows
            dims_[a] = static_cast<int>(std::min(1e9, std::isfinite(cells) ? cells : 1e9)) + 1;
            total *= dims_[a];
        }
        fits = total <= max_cells;
        if (!fits) cell_ *= std::max(1.01, std::cbrt(total / max_cells));
    }
    if (!fits) {  // extents beyond any grid: one cell holds everything (correct, only slower)
        dims_[0] = dims_[1] = dims_[2] = 1;
        cell_ = std::numeric_limits<double>::max();
    }
    const std::size_t ncell = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
    start_.assign(ncell + 1, 0);
    cell_of_.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
        const Vec3& p = position[i];
        const auto c = cell_index(coord(p.x, 0), coord(p.y, 1), coord(p.z, 2));
        cell_of_[i] = static_cast<std::uint32_t>(c);
        ++start_[c + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
    sorted_.resize(count);
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < count; ++i) sorted_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
}

int CellGrid::coord(double x, int axis) const {
    const double c = std::floor((x - lo_[axis]) / cell_);
    if (!(c >= 0)) return 0;  // also catches NaN
    return static_cast<int>(std::min<double>(c, dims_[axis] - 1));
}

}  // namespace demmat
