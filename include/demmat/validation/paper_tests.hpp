#pragma once
// The paper's validation Tests 1-3 (section 4, Table 1), run through the real engine and
// compared with closed-form solutions by the error of eq 43.
//
//   Table 1: R = 0.05 m, m = 10 kg, E = 3e5 Pa (particle and wall), nu = 0.3,
//            gamma_n = 10 1/s, v0 = 1 m/s, tangential forces off.
//   Test 1: elastic (gamma_n = 0); Test 2: + normal damping; Test 3: + gravity (9.81 m/s^2).
//   Partner: a wall (plane z = 0) or a second particle, equal and at rest.
//
// Choices where the paper is silent (docs/validation.md gives the reasons):
//  - geometry: motion along z; the moving particle starts touching its partner (h = 0 at
//    t = 0, on the time grid) with velocity -v0; in Test 3 gravity points along -z, onto the
//    wall, and acts on both particles of the particle-particle case.
//  - T_c: the undamped collision time of Table 1's pair (Hooke: pi / w0, w0^2 = k / m_ij, the
//    same for the wall and particle cases; Hertz: at v0), for all three tests alike, so that
//    dt = T_c/N is the same step in Tests 1, 2 and 3.
//  - eq 43: the root mean square sqrt(1/N sum (z_analytic - z_method)^2) of the moving
//    particle's position over every step of the window (the printed formula lacks the root;
//    see PAPER.md).
//  - window: from first contact to 2 T_c, one contact plus about one T_c of free flight.
#include <string>
#include <vector>

#include "demmat/integrate/integrator.hpp"
#include "demmat/model/law_choice.hpp"

namespace demmat::validation {

enum class Partner { wall, particle };

struct PaperTestCase {
    int test = 1;  // 1, 2 or 3
    Partner partner = Partner::wall;
    IntegratorKind scheme = IntegratorKind::gear5;
    double steps_per_collision = 10;  // dt = T_c / steps_per_collision
    NormalModel law = NormalModel::hooke;
    double window = 2.0;              // in units of T_c
};

struct PaperTestResult {
    double dt = 0, collision_time = 0;
    double error = 0;  // eq 43, root mean square, m (Hooke only: Hertz has no closed form)
    std::vector<double> time, z_method, z_analytic;
    double rebound_speed = 0;      // speed of the moving particle relative to its partner after the first contact
    double rebound_speed_exact = 0;
    double contact_duration = 0;   // measured: first step without overlap minus the start, interpolated
    double max_overlap = 0;
};

struct Table1 {
    static constexpr double radius = 0.05, mass = 10.0, youngs_modulus = 3e5, poisson_ratio = 0.30,
                            gamma_n = 10.0, speed = 1.0, gravity = 9.81;
};

// Table 1's material (particle and wall alike), with its gamma_n or undamped.
MaterialDef table1_material(bool damped);

// The undamped collision time of Table 1's pair at the impact speed v0. Under Hooke's law it
// is the same for the wall and particle cases (m_ij and R_ij both halve); under Hertz's law the
// particle pair's is 2^(-1/5) of the wall's.
double table1_collision_time(NormalModel law, Partner partner);

PaperTestResult run_paper_test(const PaperTestCase& c);

std::string describe(const PaperTestCase& c);

}  // namespace demmat::validation
