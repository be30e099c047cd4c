#pragma once
// Closed-form motion of one normal contact under Hooke's law with linear viscous damping
// (the paper's model with alpha = 1), optionally with a constant acceleration pushing the
// bodies together (gravity onto a wall). In the overlap coordinate h:
//   contact (h > 0):  h'' = -w0^2 h - gamma h' + g      (w0^2 = k / m_ij, eqs 19-22)
//   flight  (h <= 0): h'' = g
// The solution is built piece by piece: a damped oscillation about h = g / w0^2 while in
// contact (closed form; the moment it ends is found by bisection on that closed form) and a
// parabola in flight (closed form, including the return to contact when g > 0).
#include <vector>

namespace demmat::validation {

struct LinearContactSolution {
    // w0: undamped angular frequency (rad/s); gamma: damping rate (1/s); g: acceleration
    // towards the partner (m/s^2); approach_speed: -h'(0) < 0 ... given as a positive number
    // with which h grows at t = 0, starting from h = 0.
    LinearContactSolution(double w0, double gamma, double g, double approach_speed, double t_end);

    double overlap(double t) const;          // h(t)
    double overlap_rate(double t) const;     // h'(t)
    double first_contact_end() const;        // time the first contact ends (inf if never)
    double first_rebound_speed() const;      // -h' when the first contact ends (0 if never)

private:
    struct Piece {
        double t0, h0, u0;  // start time, h and h' there
        bool contact;
    };
    void state(const Piece& p, double t, double& h, double& u) const;
    const Piece& piece_at(double t) const;

    double w0_, gamma_, g_, wd_;
    std::vector<Piece> pieces_;
};

// One impact of the damped linear contact without gravity (w0, gamma as above), in closed form.
// With the paper's signed force the contact lasts until the overlap is gone:
//   t_c = pi / w_d,  e = exp(-gamma t_c / 2),  w_d = sqrt(w0^2 - gamma^2 / 4).
// With the force clipped at zero (contact.normal_force = "clipped") the force ends earlier, when
// w0^2 h + gamma h' = 0: with h = v0 / w_d exp(-beta t) sin(w_d t), beta = gamma / 2, that is
//   tan(w_d t*) = -2 beta w_d / (w0^2 - 2 beta^2),  t* = (pi - atan2(2 beta w_d, w0^2 - 2 beta^2)) / w_d,
// and the rebound speed -h'(t*) = v0 exp(-beta t*) (w_d cos phi + beta sin phi) / w_d with
// phi = pi - w_d t*, where cos phi = (w0^2 - 2 beta^2) / w0^2 and sin phi = 2 beta w_d / w0^2 make the
// bracket w_d: e = exp(-beta t*) (Schwager & Poeschel 2007). The bodies then part at that speed
// with no force, the overlap closing later, at t* + h(t*) / -h'(t*).
struct LinearImpact {
    double force_duration;  // s, while the normal force acts
    double restitution;     // rebound speed / approach speed
};
LinearImpact linear_impact_signed(double w0, double gamma);   // throws std::invalid_argument if not underdamped
LinearImpact linear_impact_clipped(double w0, double gamma);  // throws std::invalid_argument if not underdamped

}  // namespace demmat::validation
