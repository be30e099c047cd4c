#include "demmat/validation/paper_tests.hpp"

#include <cmath>
#include <fmt/format.h>

#include "demmat/sim/time_step.hpp"
#include "demmat/sim/world.hpp"
#include "demmat/validation/linear_contact_solution.hpp"

namespace demmat::validation {

MaterialDef table1_material(bool damped) {
    MaterialDef m;
    m.name = "table1";
    m.youngs_modulus = Table1::youngs_modulus;
    m.poisson_ratio = Table1::poisson_ratio;
    m.gamma_n = damped ? Table1::gamma_n : 0.0;
    m.density = Table1::mass / (4.0 / 3.0 * M_PI * std::pow(Table1::radius, 3));
    return m;
}

namespace {

PairParams table1_pair() {
    MaterialTable t;
    t.add(table1_material(false));
    return t.pair(0, 0);
}

}  // namespace

double table1_collision_time(NormalModel law, Partner partner) {
    const double share = partner == Partner::wall ? 1.0 : 0.5;  // R_ij and m_ij of two equal spheres
    const auto p = table1_pair();
    const double r = share * Table1::radius, m = share * Table1::mass;
    if (law == NormalModel::hooke) return hooke_collision_time(p, r, m, false);
    return hertz_collision_time(p, r, m, Table1::speed);
}

std::string describe(const PaperTestCase& c) {
    return fmt::format("test {} {} {} {} dt=T_c/{:g}", c.test, c.partner == Partner::wall ? "particle-wall" : "particle-particle",
                       to_string(c.scheme), to_string(c.law), c.steps_per_collision);
}

PaperTestResult run_paper_test(const PaperTestCase& c) {
    const double R = Table1::radius, v0 = Table1::speed;
    const bool damped = c.test >= 2, gravity = c.test >= 3;
    PaperTestResult out;
    out.collision_time = table1_collision_time(c.law, c.partner);
    out.dt = out.collision_time / c.steps_per_collision;

    WorldConfig cfg;
    cfg.dt = out.dt;
    cfg.gravity = {0, 0, gravity ? -Table1::gravity : 0.0};
    cfg.law = {c.law, TangentialModel::none};
    cfg.integrator = c.scheme;
    cfg.skin = 0.5 * R;
    World world(cfg);
    const int mat = world.add_material(table1_material(damped));
    world.add_particle({.position = {0, 0, R}, .velocity = {0, 0, -v0}, .angular_velocity = {}, .radius = R, .material = mat, .id = -1, .mass = Table1::mass});
    if (c.partner == Partner::wall) {
        WallDef floor = WallDef::plane(0, 0, 1, 0, mat);
        floor.name = "floor";
        world.add_wall(floor);
    } else {
        world.add_particle({.position = {0, 0, -R}, .velocity = {}, .angular_velocity = {}, .radius = R, .material = mat, .id = -1, .mass = Table1::mass});
    }

    // the analytic reference in the overlap coordinate h
    const double m_eff = c.partner == Partner::wall ? Table1::mass : 0.5 * Table1::mass;
    const double r_eff = c.partner == Partner::wall ? R : 0.5 * R;
    const auto pair = world.materials().pair(mat, mat);
    const double w0 = std::sqrt(HookeNormal::stiffness(pair, r_eff) / m_eff);
    const double g_rel = (gravity && c.partner == Partner::wall) ? Table1::gravity : 0.0;
    const double t_end = c.window * out.collision_time;
    const LinearContactSolution exact(w0, pair.gamma_n, g_rel, v0, t_end + out.dt);
    const auto z_exact = [&](double t) {
        if (c.partner == Partner::wall) return R - exact.overlap(t);
        const double g = gravity ? Table1::gravity : 0.0;
        const double z_cm = -0.5 * v0 * t - 0.5 * g * t * t;  // centre of mass starts at z = 0
        return z_cm + R - 0.5 * exact.overlap(t);
    };
    const auto overlap_now = [&] {
        const auto& p = world.particles();
        return c.partner == Partner::wall ? R - p.position[0].z : 2 * R - (p.position[0].z - p.position[1].z);
    };
    const auto relative_speed = [&] {
        const auto& p = world.particles();
        return c.partner == Partner::wall ? p.velocity[0].z : p.velocity[0].z - p.velocity[1].z;
    };

    const auto steps = static_cast<std::uint64_t>(std::llround(t_end / out.dt));
    double sum2 = 0, h_prev = 0, t_prev = 0;
    bool in_contact = true;
    out.time.push_back(0.0);
    out.z_method.push_back(R);
    out.z_analytic.push_back(R);
    for (std::uint64_t s = 0; s < steps; ++s) {
        world.step();
        const double t = world.time(), z = world.particles().position[0].z, h = overlap_now();
        const double e = z_exact(t) - z;
        sum2 += e * e;
        out.time.push_back(t);
        out.z_method.push_back(z);
        out.z_analytic.push_back(z_exact(t));
        out.max_overlap = std::max(out.max_overlap, h);
        if (in_contact && h <= 0) {
            in_contact = false;
            out.contact_duration = t_prev + (t - t_prev) * h_prev / (h_prev - h);  // linear interpolation of h = 0
            out.rebound_speed = relative_speed();
        }
        h_prev = h;
        t_prev = t;
    }
    out.error = std::sqrt(sum2 / static_cast<double>(steps));
    out.rebound_speed_exact = exact.first_rebound_speed();
    return out;
}

}  // namespace demmat::validation
