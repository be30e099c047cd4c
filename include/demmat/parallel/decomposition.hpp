#pragma once
// How space is split among the ranks, and where it wraps (periodic axes).
//
// The ranks form a px x py x pz grid; along each axis the sub-boxes are separated by cut
// planes shared by a whole layer of ranks (a tensor-product grid, as LAMMPS's `processors`
// and `balance shift`), so that each rank has one neighbour below and one above along each
// axis, and ghosts reach diagonal neighbours by being forwarded axis after axis (halo.hpp).
// The cuts are placed so that every layer holds as nearly as possible the same number of
// particles (balance()), because the beds simulated here fill the lower part of a tall box.
//
// Along a periodic axis the period is [box_lo, box_hi) and the outermost cuts are its ends;
// along any other axis the outermost sub-boxes reach to infinity, so a particle never leaves
// the decomposition (it may leave the scenario's domain, which World handles).
#include <array>
#include <string>
#include <vector>

#include "demmat/core/vec3.hpp"
#include "demmat/parallel/comm.hpp"

namespace demmat {

class Decomposition {
public:
    Decomposition() = default;
    // periodic axes wrap over [lo, hi) (lo < hi checked there); dims: ranks along each axis,
    // whose product is comm.size()
    Decomposition(const Comm& comm, std::array<bool, 3> periodic, const Vec3& lo, const Vec3& hi,
                  std::array<int, 3> dims);

    // The grid of ranks that cuts the fewest (area-weighted) planes through a region spanning
    // extent: the factorisation of `ranks` with the least sum of (p_a - 1) x the cross-section
    // normal to a, among those whose layers can be `min_width` thick (the ghost reach: p_a layers
    // in a period, p_a - 2 inner ones in an open axis's extent) when any can; ties go to the
    // first found, cutting z, then y, then x.
    static std::array<int, 3> choose_dims(int ranks, const Vec3& extent, const std::array<bool, 3>& periodic = {},
                                          double min_width = 0.0);
    // The sum that choose_dims minimises, for a grid dims over extent.
    static double cut_area(const std::array<int, 3>& dims, const Vec3& extent);
    const std::array<int, 3>& dims() const { return dims_; }

    // Cuts moved so that each layer of ranks along each axis holds N / p_a of the particles
    // (positions: this rank's owned ones; counted over all ranks by bisection on the cut's
    // coordinate), kept at least `min_width` apart (the ghost reach, which a layer must not be
    // thinner than). Collective. Throws std::runtime_error when the axis is too short for
    // its layers at that width.
    void balance(const Comm& comm, const Vec3* positions, std::size_t n, double min_width);
    // Throws std::runtime_error if any layer is thinner than width, or a periodic axis shorter
    // than twice it (a particle would then meet two images of one neighbour).
    void check_width(double width) const;
    bool wide_enough(double width) const;  // check_width without the throw

    bool periodic(int axis) const { return periodic_[axis]; }
    bool any_periodic() const { return periodic_[0] || periodic_[1] || periodic_[2]; }
    // Whether ghosts or migration cross this axis at all (more than one layer, or periodic).
    bool exchanges_along(int axis) const { return dims_[axis] > 1 || periodic_[axis]; }
    int dims(int axis) const { return dims_[axis]; }
    int coord(int axis) const { return coord_[axis]; }
    double period(int axis) const { return hi_[axis] - lo_[axis]; }
    double box_lo(int axis) const { return lo_[axis]; }
    double box_hi(int axis) const { return hi_[axis]; }
    // This rank's sub-box along axis: [lower, upper) (+-infinity at an open end).
    double lower(int axis) const { return cuts_[axis][coord_[axis]]; }
    double upper(int axis) const { return cuts_[axis][coord_[axis] + 1]; }
    const std::vector<double>& cuts(int axis) const { return cuts_[axis]; }
    void set_cuts(int axis, std::vector<double> cuts) { cuts_[axis] = std::move(cuts); }
    // The rank below (dir = 0) or above (dir = 1) along axis, wrapping on a periodic axis;
    // -1 past an open end.
    int neighbor(int axis, int dir) const;
    // What a coordinate gains when it crosses to that neighbour: +-period across the seam of a
    // periodic axis, else 0.
    double shift(int axis, int dir) const;
    // The largest over the smallest particle count of the ranks, from each rank's count
    // (collective); 1 is perfect balance.
    static double imbalance(const Comm& comm, std::size_t owned);
    std::string describe() const;  // "2 x 1 x 1 ranks; periodic x"

private:
    std::string width_problem(double width) const;

    std::array<bool, 3> periodic_{};
    Vec3 lo_, hi_;
    std::array<int, 3> dims_{1, 1, 1}, coord_{0, 0, 0};
    std::array<std::vector<double>, 3> cuts_;
    int rank_of(std::array<int, 3> c) const { return (c[2] * dims_[1] + c[1]) * dims_[0] + c[0]; }
};

}  // namespace demmat
