#include "demmat/validation/linear_contact_solution.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace demmat::validation {

LinearContactSolution::LinearContactSolution(double w0, double gamma, double g, double speed, double t_end)
    : w0_(w0), gamma_(gamma), g_(g) {
    const double wd2 = w0 * w0 - 0.25 * gamma * gamma;
    if (!(wd2 > 0)) throw std::invalid_argument("LinearContactSolution: only underdamped contacts are solved");
    wd_ = std::sqrt(wd2);
    pieces_.push_back({0.0, 0.0, speed, true});
    while (pieces_.back().t0 < t_end) {
        const Piece& p = pieces_.back();
        if (p.contact) {
            // scan for the sign change of h, then bisect
            const double step = M_PI / wd_ / 2000.0;
            double a = p.t0, h, u;
            double b = a + step;
            bool found = false;
            while (b <= t_end + step) {
                state(p, b, h, u);
                if (h <= 0 && u < 0) { found = true; break; }
                a = b;
                b += step;
            }
            if (!found) break;
            for (int k = 0; k < 200; ++k) {
                const double m = 0.5 * (a + b);
                state(p, m, h, u);
                (h > 0 ? a : b) = m;
            }
            state(p, b, h, u);
            pieces_.push_back({b, 0.0, u, false});
        } else {
            if (!(g_ > 0)) break;
            const double tr = p.t0 - 2.0 * p.u0 / g_;  // h = u0 tau + g tau^2 / 2 = 0
            pieces_.push_back({tr, 0.0, -p.u0, true});
        }
    }
}

void LinearContactSolution::state(const Piece& p, double t, double& h, double& u) const {
    const double tau = t - p.t0;
    if (!p.contact) {
        h = p.h0 + p.u0 * tau + 0.5 * g_ * tau * tau;
        u = p.u0 + g_ * tau;
        return;
    }
    const double hp = g_ / (w0_ * w0_);
    const double a = p.h0 - hp, b = (p.u0 + 0.5 * gamma_ * a) / wd_;
    const double e = std::exp(-0.5 * gamma_ * tau), c = std::cos(wd_ * tau), s = std::sin(wd_ * tau);
    h = hp + e * (a * c + b * s);
    u = e * ((-0.5 * gamma_ * a + wd_ * b) * c + (-0.5 * gamma_ * b - wd_ * a) * s);
}

const LinearContactSolution::Piece& LinearContactSolution::piece_at(double t) const {
    std::size_t k = 0;
    while (k + 1 < pieces_.size() && pieces_[k + 1].t0 <= t) ++k;
    return pieces_[k];
}

double LinearContactSolution::overlap(double t) const {
    double h, u;
    state(piece_at(t), t, h, u);
    return h;
}

double LinearContactSolution::overlap_rate(double t) const {
    double h, u;
    state(piece_at(t), t, h, u);
    return u;
}

double LinearContactSolution::first_contact_end() const {
    return pieces_.size() > 1 ? pieces_[1].t0 : std::numeric_limits<double>::infinity();
}

double LinearContactSolution::first_rebound_speed() const { return pieces_.size() > 1 ? -pieces_[1].u0 : 0.0; }

namespace {

double damped_frequency(double w0, double gamma) {
    const double wd2 = w0 * w0 - 0.25 * gamma * gamma;
    if (!(wd2 > 0) || !(gamma >= 0)) throw std::invalid_argument("linear impact: only underdamped contacts are solved");
    return std::sqrt(wd2);
}

}  // namespace

LinearImpact linear_impact_signed(double w0, double gamma) {
    const double wd = damped_frequency(w0, gamma), tc = M_PI / wd;
    return {tc, std::exp(-0.5 * gamma * tc)};
}

LinearImpact linear_impact_clipped(double w0, double gamma) {
    const double wd = damped_frequency(w0, gamma), beta = 0.5 * gamma;
    const double t = (M_PI - std::atan2(2.0 * beta * wd, w0 * w0 - 2.0 * beta * beta)) / wd;
    return {t, std::exp(-beta * t)};
}

}  // namespace demmat::validation
