#pragma once
// From a coefficient of restitution e to the damping that gives it (docs/models.md,
// "Restitution input"). Each function is dimensionless: it depends on e alone, so one call per
// material pair serves every particle size.
//
//  - Hooke's law, the paper's damping -gamma_n m_ij v_n (eqs 19-22 with alpha = 1): with
//    w0 = sqrt(k_n / m_ij) and gamma_n = 2 zeta w0 the impact is a damped oscillator whose e
//    depends on zeta alone. Signed force: e = exp(-pi zeta / sqrt(1 - zeta^2)), so
//    zeta = -ln e / sqrt(pi^2 + ln^2 e) exactly. Clipped force (contact.normal_force =
//    "clipped"): e = exp(-zeta t*) with t* = (pi - atan2(2 zeta w_d, 1 - 2 zeta^2)) / w_d,
//    w_d = sqrt(1 - zeta^2) (Schwager & Poeschel 2007; validation/linear_contact_solution.hpp),
//    inverted by bisection; it falls from 1 at zeta = 0 to exp(-2) = 0.1353 at critical damping,
//    so a clipped Hooke contact can only be given e > exp(-2).
//  - Tsuji's form (damping_tsuji.hpp), LAMMPS `damping tsuji` (gran_sub_mod_damping.cpp,
//    GranSubModDampingTsuji::init): alpha = sqrt(2) (1.2728 - 4.2783 e + 11.087 e^2
//    - 22.348 e^3 + 27.467 e^4 - 18.022 e^5 + 4.8218 e^6), the fit of Marshall 2009 eq 53 to
//    Tsuji 1992, with LAMMPS's factor sqrt(2) for the reduced mass m_ij. A fit: for Hertz the
//    restitution it gives differs from e by up to about 3e-4 (measured, tests/validation/test_law_choices.cpp).
//  - Hertz with the paper's constant gamma_n: m x'' = -K x^(3/2) - gamma_n m x' (K = 4/3 E*
//    sqrt(R_ij)); with x = v T xi, t = T tau and T = (m_ij / (K v^(1/2)))^(2/5) it becomes
//    xi'' = -xi^(3/2) - g xi', g = gamma_n T, xi(0) = 0, xi'(0) = 1, and e = -xi'(end) depends on g
//    alone. hertz_restitution integrates it (RK4, the end located by bisection on the last step);
//    hertz_damping inverts it by bisection. gamma_n = g / T depends on v: a fixed gamma_n gives e
//    at the calibration speed only; T falls as v^(-1/5), so faster impacts see a smaller g and
//    rebound more (and slower ones less).
//    With the signed force e(g) falls to 0 at g_c = 1.12: a contact damped beyond it creeps out
//    (x' = -x^(3/2) / g) and never separates, which hertz_restitution detects by an invariant
//    region of the phase plane (restitution.cpp) instead of integrating to its time cap. e down
//    to about 1e-6 is reached just below g_c; an e no g reaches within 1e-6 relative is refused
//    (the clipped force, whose e falls as g grows without such a limit, reaches lower values).
namespace demmat {

// zeta with which the linear contact rebounds with e (0 < e <= 1); throws std::invalid_argument
// outside that range, or for a clipped contact with e <= exp(-2).
double hooke_damping_ratio(double e, bool clipped);
// The restitution of the clipped linear contact at damping ratio zeta (0 <= zeta < 1).
double hooke_restitution_clipped(double zeta);

// Tsuji's alpha(e) as LAMMPS computes it (sqrt(2) times the polynomial).
double tsuji_alpha(double e);

// The dimensionless Hertz-dashpot impact: e for dimensionless damping g >= 0, and its inverse.
double hertz_restitution(double g, bool clipped);
double hertz_damping(double e, bool clipped);  // throws std::invalid_argument for e outside (0, 1]
// T of the scaling above for a contact of stiffness factor K = 4/3 E* sqrt(R_ij) (N/m^1.5),
// reduced mass m (kg), at impact speed v (m/s): gamma_n = hertz_damping(e) / T.
double hertz_time_scale(double k, double m, double v);

}  // namespace demmat
