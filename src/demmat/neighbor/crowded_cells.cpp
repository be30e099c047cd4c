#include "demmat/neighbor/crowded_cells.hpp"

#include <algorithm>
#include <cmath>

#include "demmat/neighbor/cell_grid.hpp"

namespace demmat {

std::optional<std::pair<std::size_t, std::size_t>> crowded_cell_overlap(const std::vector<Vec3>& position,
                                                                        const std::vector<double>& radius,
                                                                        double tolerance) {
    const std::size_t n = position.size();
    if (n < 2) return std::nullopt;
    const auto [lo, hi] = std::minmax_element(radius.begin(), radius.end());
    const double r_min = *lo, r_max = *hi;
    if (!(r_min > 0.0)) return std::nullopt;
    CellGrid grid;
    grid.build(position, n, 2.0 * r_max);
    // non-overlapping spheres (overlap <= tolerance R <= 0.001 R) keep balls of 0.999 R disjoint,
    // each inside the cell grown by R_min: at most `fit` of them a cell
    const double grown = grid.cell_size() + 2.0 * r_min, core = 0.999 * r_min;
    const double fit = std::floor(grown * grown * grown / (4.0 / 3.0 * M_PI * core * core * core));
    if (!(fit + 1.0 < static_cast<double>(n))) return std::nullopt;
    const auto b = static_cast<std::size_t>(fit);
    const auto& sorted = grid.sorted();
    const std::size_t cells = static_cast<std::size_t>(grid.dim(0)) * grid.dim(1) * grid.dim(2);
    for (std::size_t c = 0; c < cells; ++c) {
        if (grid.end(c) - grid.begin(c) <= b) continue;
        const std::uint32_t first = grid.begin(c), last = first + static_cast<std::uint32_t>(b) + 1;
        for (std::uint32_t u = first; u < last; ++u)
            for (std::uint32_t v = u + 1; v < last; ++v) {
                const std::size_t i = std::min(sorted[u], sorted[v]), j = std::max(sorted[u], sorted[v]);
                const double reach = radius[i] + radius[j];
                if (reach - std::sqrt(norm2(position[i] - position[j])) > tolerance * radius[i]) return std::pair{i, j};
            }
    }
    return std::nullopt;
}

}  // namespace demmat
