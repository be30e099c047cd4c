#include "demmat/parallel/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace demmat {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
const char* kAxis = "xyz";
}  // namespace

Decomposition::Decomposition(const Comm& comm, std::array<bool, 3> periodic, const Vec3& lo, const Vec3& hi,
                             std::array<int, 3> dims)
    : periodic_(periodic), lo_(lo), hi_(hi), dims_(dims) {
    if (dims[0] * dims[1] * dims[2] != comm.size())
        throw std::invalid_argument(fmt::format("decomposition: {} x {} x {} ranks for a run on {}", dims[0], dims[1],
                                                dims[2], comm.size()));
    int r = comm.rank();
    for (int a = 0; a < 3; ++a) {
        coord_[a] = r % dims_[a];
        r /= dims_[a];
        if (periodic_[a] && !(lo_[a] < hi_[a]))
            throw std::invalid_argument(fmt::format("decomposition: periodic {} needs a box with lower < upper", kAxis[a]));
        // evenly spaced to start with; balance() moves them
        cuts_[a].assign(static_cast<std::size_t>(dims_[a]) + 1, 0.0);
        const double a0 = periodic_[a] ? lo_[a] : 0.0, a1 = periodic_[a] ? hi_[a] : 1.0;
        for (int k = 0; k <= dims_[a]; ++k) cuts_[a][k] = a0 + (a1 - a0) * k / dims_[a];
        if (!periodic_[a]) {
            cuts_[a].front() = -kInf;
            cuts_[a].back() = kInf;
        }
    }
}

double Decomposition::cut_area(const std::array<int, 3>& dims, const Vec3& extent) {
    const double ex = std::max(extent.x, 1e-300), ey = std::max(extent.y, 1e-300), ez = std::max(extent.z, 1e-300);
    return (dims[0] - 1) * ey * ez + (dims[1] - 1) * ex * ez + (dims[2] - 1) * ex * ey;
}

std::array<int, 3> Decomposition::choose_dims(int ranks, const Vec3& extent, const std::array<bool, 3>& periodic,
                                              double w) {
    std::array<int, 3> best{ranks, 1, 1};
    double best_area = kInf;
    bool best_fits = false;
    for (int px = 1; px <= ranks; ++px) {
        if (ranks % px) continue;
        for (int py = 1; py <= ranks / px; ++py) {
            if ((ranks / px) % py) continue;
            const std::array<int, 3> dims{px, py, ranks / px / py};
            const double area = cut_area(dims, extent);
            // what any placement of the cuts needs: p layers in a period, or p - 2 inner ones
            // (the outer two reach to infinity) in the extent of an open axis
            bool fits = true;
            for (int a = 0; a < 3; ++a) {
                const int inner = periodic[a] ? dims[a] : dims[a] - 2;
                fits = fits && (dims[a] == 1 || inner <= 0 || extent[a] / inner >= w);
            }
            // a grid whose layers fit the ghost reach beats any that does not
            if ((fits && !best_fits) || (fits == best_fits && area < best_area * (1 - 1e-12))) {
                best_area = area;
                best_fits = fits;
                best = dims;
            }
        }
    }
    return best;
}

void Decomposition::balance(const Comm& comm, const Vec3* x, std::size_t n, double w) {
    const std::uint64_t total = comm.sum(static_cast<std::uint64_t>(n));
    for (int a = 0; a < 3; ++a) {
        const int p = dims_[a];
        if (p < 2) continue;
        double lo = kInf, hi = -kInf;
        for (std::size_t i = 0; i < n; ++i) {
            lo = std::min(lo, x[i][a]);
            hi = std::max(hi, x[i][a]);
        }
        lo = comm.min(lo);
        hi = comm.max(hi);
        if (periodic_[a]) lo = lo_[a], hi = hi_[a];
        if (!(lo < hi)) lo = std::isfinite(lo) ? lo : 0.0, hi = lo + 1.0;  // no particles, or all on one plane
        // bisection on each interior cut: the coordinate below which k N / p particles lie
        std::vector<double> below(p - 1, lo), above(p - 1, hi);
        std::vector<std::uint64_t> count(p - 1);
        for (int iter = 0; iter < 60; ++iter) {
            std::fill(count.begin(), count.end(), 0);
            for (std::size_t i = 0; i < n; ++i)
                for (int k = 0; k < p - 1; ++k) count[k] += x[i][a] < 0.5 * (below[k] + above[k]);
            comm.sum(count);
            for (int k = 0; k < p - 1; ++k) {
                const double mid = 0.5 * (below[k] + above[k]);
                (count[k] * static_cast<std::uint64_t>(p) < total * static_cast<std::uint64_t>(k + 1) ? below[k]
                                                                                                      : above[k]) = mid;
            }
        }
        std::vector<double>& c = cuts_[a];
        for (int k = 1; k < p; ++k) c[k] = 0.5 * (below[k - 1] + above[k - 1]);
        // every layer at least w wide: layers between two cuts (and, periodic, the end ones)
        const bool closed = periodic_[a];
        for (int k = 1; k < p; ++k)
            if (k > 1 || closed) c[k] = std::max(c[k], c[k - 1] + w);
        for (int k = p - 1; k >= 1; --k)
            if (k < p - 1 || closed) c[k] = std::min(c[k], c[k + 1] - w);
    }
    check_width(w);
}

// What makes the layers too thin for the width w, or nothing.
std::string Decomposition::width_problem(double w) const {
    for (int a = 0; a < 3; ++a) {
        if (periodic_[a] && !(period(a) >= 2 * w))
            return fmt::format(
                "periodic {}: the period {:.4g} m is shorter than twice the ghost reach {:.4g} m (2 R_max + skin); "
                "widen the box along {}",
                kAxis[a], period(a), w, kAxis[a]);
        const auto& c = cuts_[a];
        for (int k = 0; k < dims_[a]; ++k) {
            const bool open = !std::isfinite(c[k]) || !std::isfinite(c[k + 1]);
            if (!open && !(c[k + 1] - c[k] >= w * (1 - 1e-12)))
                return fmt::format(
                    "{} ranks along {}: a layer would be {:.4g} m thick, thinner than the ghost reach {:.4g} m "
                    "(2 R_max + skin); run on fewer ranks",
                    dims_[a], kAxis[a], c[k + 1] - c[k], w);
        }
    }
    return {};
}

void Decomposition::check_width(double w) const {
    if (auto problem = width_problem(w); !problem.empty()) throw std::runtime_error(problem);
}

bool Decomposition::wide_enough(double w) const { return width_problem(w).empty(); }

int Decomposition::neighbor(int axis, int dir) const {
    std::array<int, 3> c = coord_;
    c[axis] += dir ? 1 : -1;
    if (c[axis] < 0 || c[axis] >= dims_[axis]) {
        if (!periodic_[axis]) return -1;
        c[axis] = (c[axis] + dims_[axis]) % dims_[axis];
    }
    return rank_of(c);
}

double Decomposition::shift(int axis, int dir) const {
    if (!periodic_[axis]) return 0.0;
    if (dir == 0 && coord_[axis] == 0) return period(axis);
    if (dir == 1 && coord_[axis] == dims_[axis] - 1) return -period(axis);
    return 0.0;
}

double Decomposition::imbalance(const Comm& comm, std::size_t owned) {
    const double most = comm.max(static_cast<double>(owned)), least = comm.min(static_cast<double>(owned));
    return least > 0 ? most / least : (most > 0 ? kInf : 1.0);
}

std::string Decomposition::describe() const {
    std::string s = fmt::format("{} x {} x {} ranks", dims_[0], dims_[1], dims_[2]);
    if (any_periodic()) {
        s += "; periodic";
        for (int a = 0; a < 3; ++a)
            if (periodic_[a]) s += fmt::format(" {}", kAxis[a]);
    }
    return s;
}

}  // namespace demmat
