#pragma once
// The order into which World::sort_spatially puts the particle slots, so that the particles a
// particle meets in the force loop lie close to it in memory.
//
// Plain cell order (x fastest, then y, then z) reads the partners of a run of particles as nine
// sequential streams, which the processor prefetches well, but the cells above and below are a
// whole layer of cells away: about 70,000 particles in a bed of 10^6, whose arrays no longer
// fit the caches, and the cost per particle-step then rose by half from 10^5 to 10^6 on this
// project's machine. A Morton (Z-order) curve keeps the neighbours close but breaks the
// streams into short runs: it was 15 % slower than cell order at 10^5, and a single curve
// puts the neighbours across its top-level halves at the far end of the slots, which would
// widen the threads' force bands (sim/contact_pass.hpp) to most of the particles.
//
// So: columns. The two longest axes of the grid are cut into tiles of kSpatialTileCells
// cells; each tile is a column through the whole shortest axis, taken in cell order inside
// (longest axis fastest), and the columns follow one another in cell order of the tiles. The
// streams stay long (a tile's row of cells), a particle's neighbours along the shortest axis
// are one tile layer away, whatever the size of the bed, and partners lie in the same column,
// the next one, or one row of columns on, which bounds the force bands. Measured on the
// dense box of bench/ (one thread): the same cost as cell order at 10^5 and 25 % less at
// 10^6, within 3 % of the 10^5 figure (docs/performance.md).
#include <cstddef>
#include <vector>

#include "demmat/neighbor/cell_grid.hpp"

namespace demmat {

// Tile edge in cells: 32 keeps the runs long enough to stream (8 was 15 % slower at 10^5),
// and two tile layers (2 x 32 x 32 cells, a few thousand particles) within the caches.
inline constexpr int kSpatialTileCells = 32;

// Slots 0..count-1 in column order of the cells of `grid`, which was built on the first
// `count` positions; particles of one cell keep their relative slot order, so the result
// depends only on the positions.
std::vector<std::size_t> spatial_order(const CellGrid& grid, std::size_t count);

}  // namespace demmat
