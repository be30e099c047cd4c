#pragma once
// Linked cells as a counting sort: particles binned into cubic cells of edge >= the largest
// interaction distance, so that every partner of a particle lies in its own or the 26 adjacent
// cells. O(N) time and memory; the number of cells is capped at a few per particle, so that a
// particle flying far away cannot make the grid huge (cells grow instead).
#include <cstdint>
#include <vector>

#include "demmat/core/vec3.hpp"

namespace demmat {

class CellGrid {
public:
    void build(const std::vector<Vec3>& position, std::size_t count, double min_cell_size);

    int dim(int axis) const { return dims_[axis]; }
    double cell_size() const { return cell_; }
    const Vec3& origin() const { return lo_; }
    // Cell coordinate of a point along one axis, clamped into the grid.
    int coord(double x, int axis) const;
    std::size_t cell_index(int cx, int cy, int cz) const {
        return (static_cast<std::size_t>(cz) * dims_[1] + cy) * dims_[0] + cx;
    }
    // Particles of one cell: slots [begin, end) of sorted().
    std::uint32_t begin(std::size_t cell) const { return start_[cell]; }
    std::uint32_t end(std::size_t cell) const { return start_[cell + 1]; }
    const std::vector<std::uint32_t>& sorted() const { return sorted_; }
    const std::vector<std::uint32_t>& cell_of() const { return cell_of_; }

private:
    Vec3 lo_;
    double cell_ = 1.0;
    int dims_[3] = {1, 1, 1};
    std::vector<std::uint32_t> start_, sorted_, cell_of_;
};

}  // namespace demmat
