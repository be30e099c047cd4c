#include "demmat/neighbor/spatial_order.hpp"

#include <algorithm>
#include <cstdint>

namespace demmat {

std::vector<std::size_t> spatial_order(const CellGrid& grid, std::size_t count) {
    const int dims[3] = {grid.dim(0), grid.dim(1), grid.dim(2)};
    // a, b: the two longest axes, tiled; c: the shortest, run through whole within a column
    int axis[3] = {0, 1, 2};
    std::sort(axis, axis + 3, [&](int u, int v) { return dims[u] != dims[v] ? dims[u] > dims[v] : u < v; });
    const int a = axis[0], b = axis[1], c = axis[2];
    const std::uint64_t W = kSpatialTileCells;
    const std::uint64_t tiles_a = (static_cast<std::uint64_t>(dims[a]) + W - 1) / W;
    const std::uint64_t nc = static_cast<std::uint64_t>(dims[c]);
    struct Keyed {
        std::uint64_t rank;
        std::size_t slot;
    };
    std::vector<Keyed> keyed(count);
    const auto& cell_of = grid.cell_of();
    const auto nx = static_cast<std::size_t>(dims[0]), ny = static_cast<std::size_t>(dims[1]);
    for (std::size_t i = 0; i < count; ++i) {
        const std::size_t cell = cell_of[i];  // (cz * ny + cy) * nx + cx
        const std::uint64_t q[3] = {cell % nx, cell / nx % ny, cell / (nx * ny)};
        const std::uint64_t column = q[b] / W * tiles_a + q[a] / W;
        const std::uint64_t within = (q[c] * W + q[b] % W) * W + q[a] % W;
        keyed[i] = {column * (nc * W * W) + within, i};
    }
    std::sort(keyed.begin(), keyed.end(),
              [](const Keyed& x, const Keyed& y) { return x.rank != y.rank ? x.rank < y.rank : x.slot < y.slot; });
    std::vector<std::size_t> order(count);
    for (std::size_t k = 0; k < count; ++k) order[k] = keyed[k].slot;
    return order;
}

}  // namespace demmat
