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

}  // namespace demmat::validation
