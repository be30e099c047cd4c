#pragma once
// An overlap found without a neighbour list, for checks of placed particles (the scenario's
// overlap check) whose positions may be anything: many spheres at one point would give a list
// of N^2 / 2 pairs. Spheres binned into cells of edge >= 2 R_max that do not overlap one another
// (by more than `tolerance` of a radius) are at most B to a cell, B the volume of a cell grown
// by R_min on each side over that of a sphere of radius 0.999 R_min; so among the first B + 1 of
// a cell holding more, two overlap. O(N) time and memory, whatever the positions.
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "demmat/core/vec3.hpp"

namespace demmat {

// An overlapping pair (indices into the arrays) of a cell with more spheres than fit, or none:
// none does not mean no overlap (the list-based check finds the rest, its density now bounded).
std::optional<std::pair<std::size_t, std::size_t>> crowded_cell_overlap(const std::vector<Vec3>& position,
                                                                        const std::vector<double>& radius,
                                                                        double tolerance);

}  // namespace demmat
