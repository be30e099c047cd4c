#include "demmat/model/restitution.hpp"

#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace demmat {

namespace {

void check_range(double e) {
    if (!(e > 0.0 && e <= 1.0))
        throw std::invalid_argument(fmt::format("a coefficient of restitution must lie in (0, 1], got {}", e));
}

// bisection for a decreasing f on [lo, hi] with f(lo) >= target >= f(hi)
template <class F>
double bisect_decreasing(F f, double target, double lo, double hi) {
    for (int k = 0; k < 200 && hi - lo > 1e-16 * (1.0 + hi); ++k) {
        const double mid = 0.5 * (lo + hi);
        (f(mid) > target ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

}  // namespace

double hooke_restitution_clipped(double zeta) {
    const double wd = std::sqrt(1.0 - zeta * zeta);
    const double t_end = (M_PI - std::atan2(2.0 * zeta * wd, 1.0 - 2.0 * zeta * zeta)) / wd;
    return std::exp(-zeta * t_end);
}

double hooke_damping_ratio(double e, bool clipped) {
    check_range(e);
    if (e == 1.0) return 0.0;
    if (!clipped) {
        const double l = std::log(e);
        return -l / std::sqrt(M_PI * M_PI + l * l);
    }
    if (!(e > std::exp(-2.0)))
        throw std::invalid_argument(fmt::format(
            "a clipped linear contact rebounds with e > exp(-2) = 0.1353 while underdamped; got e = {}", e));
    return bisect_decreasing(hooke_restitution_clipped, e, 0.0, 1.0 - 1e-15);
}

double tsuji_alpha(double e) {
    check_range(e);
    const double e2 = e * e, e3 = e2 * e;
    const double poly = 1.2728 - 4.2783 * e + 11.087 * e2 - 22.348 * e3 + 27.467 * e2 * e2 - 18.022 * e2 * e3 +
                        4.8218 * e3 * e3;
    return std::sqrt(2.0) * poly;
}

double hertz_restitution(double g, bool clipped) {
    // xi'' = -xi^(3/2) - g xi' from xi = 0, xi' = 1; the contact ends where the force vanishes
    // (clipped: xi^(3/2) + g xi' = 0) or the overlap does (signed: xi = 0)
    const auto acc = [g](double x, double u) { return -(x > 0 ? x * std::sqrt(x) : 0.0) - g * u; };
    const auto ended = [&](double x, double u) { return clipped ? -acc(x, u) <= 0.0 : x <= 0.0; };
    const auto rk4 = [&](double& x, double& u, double h) {
        const double k1x = u, k1u = acc(x, u);
        const double k2x = u + 0.5 * h * k1u, k2u = acc(x + 0.5 * h * k1x, u + 0.5 * h * k1u);
        const double k3x = u + 0.5 * h * k2u, k3u = acc(x + 0.5 * h * k2x, u + 0.5 * h * k2u);
        const double k4x = u + h * k3u, k4u = acc(x + h * k3x, u + h * k3u);
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        u += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
    };
    // the elastic impact lasts 3.218 (dimensionless); 1e-4 per step keeps RK4's error near 1e-13
    // away from xi = 0, where xi^(3/2) is not smooth: the end is found by bisecting the last step
    const double h = 1e-4;
    // A signed contact damped beyond g_c = 1.12 never separates: the overlap creeps towards 0 as
    // x' = -x^(3/2) / g. With v = -x' > 0 on the way out, v' = x^(3/2) - g v, and the region
    // {v <= k x, x <= ((g - k) k)^2} (k = g / 2) is one the flow never leaves (on v = k x,
    // (v - k x)' = x (x^(1/2) - (g - k) k) <= 0; x only falls; v >= 0 stays), inside which
    // x >= x_0 exp(-k t) > 0. Entering it proves e = 0, so creeping contacts end there rather
    // than at the time cap below (which they would reach at 10^8 steps, seconds each).
    const double k_bound = 0.5 * g, x_bound = std::pow((g - k_bound) * k_bound, 2.0);
    const auto never_separates = [&](double x, double u) {
        return !clipped && u < 0.0 && x <= x_bound && -u <= k_bound * x;
    };
    double x = 0.0, u = 1.0;
    for (long k = 0; k < 100000000L; ++k) {
        double xn = x, un = u;
        rk4(xn, un, h);
        if (k > 0 && ended(xn, un)) {
            double lo = 0.0, hi = h;
            for (int b = 0; b < 60; ++b) {
                const double mid = 0.5 * (lo + hi);
                double xm = x, um = u;
                rk4(xm, um, mid);
                (ended(xm, um) ? hi : lo) = mid;
            }
            rk4(x, u, hi);
            return std::max(0.0, -u);
        }
        x = xn;
        u = un;
        if (never_separates(x, u)) return 0.0;
        if (k * h > 1e4) return 0.0;  // overdamped: the contact creeps and never ends in practice
    }
    return 0.0;
}

double hertz_damping(double e, bool clipped) {
    check_range(e);
    if (e == 1.0) return 0.0;
    double hi = 1.0;
    while (hertz_restitution(hi, clipped) > e) {
        hi *= 2.0;
        if (hi > 1e3)
            throw std::invalid_argument(fmt::format("no Hertz damping gives a restitution as low as {}", e));
    }
    const auto restitution = [clipped](double g) { return hertz_restitution(g, clipped); };
    const double g = bisect_decreasing(restitution, e, 0.0, hi);
    // e(g) falls steeply to 0 near g_c for the signed force (the contact then creeps), so below
    // some e the bisection's g resolution cannot reach it: refuse rather than return a g whose
    // restitution is another
    const double reached = restitution(g);
    if (!(std::abs(reached - e) <= 1e-6 * e))
        throw std::invalid_argument(fmt::format(
            "no Hertz damping gives a restitution as low as {} with the {} normal force (the closest is {:.3g}); "
            "contact.normal_force = \"clipped\" reaches lower values",
            e, clipped ? "clipped" : "signed", reached));
    return g;
}

double hertz_time_scale(double k, double m, double v) { return std::pow(m / (k * std::sqrt(v)), 0.4); }

}  // namespace demmat
