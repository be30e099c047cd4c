#include "demmat/validation/released_reading.hpp"

#include <cmath>

#include "demmat/sim/time_step.hpp"
#include "demmat/sim/world.hpp"
#include "demmat/validation/paper_tests.hpp"

namespace demmat::validation {

namespace {

double pair_e_star() {
    MaterialTable t;
    t.add(table1_material(false));
    return t.pair(0, 0).e_eff;
}

// z of the moving sphere's centre when the pair's centre of mass is at z_cm and their centres
// are d apart (the moving sphere above).
double upper_z(double z_cm, double d) { return z_cm + 0.5 * d; }

// the centre of mass: starts at z = R + gap / 2 (the partner's centre at 0, the moving one at
// 2R + gap), moves at -v0 / 2 and falls under gravity in Test 3
double centre_of_mass(int test, double t) {
    const double g = test >= 3 ? Table1::gravity : 0.0;
    return Table1::radius + 0.5 * kReleaseGap - 0.5 * Table1::speed * t - 0.5 * g * t * t;
}

}  // namespace

ReleasedReference::ReleasedReference(int test) : test_(test) {
    const double R = Table1::radius, m_eff = 0.5 * Table1::mass, r_eff = 0.5 * R;
    const double k = (4.0 / 3.0) * pair_e_star() * std::sqrt(r_eff);
    const double gamma = test >= 2 ? Table1::gamma_n : 0.0;
    const double tc = table1_collision_time(NormalModel::hertz, Partner::particle);
    t_contact_ = kReleaseGap / Table1::speed;
    h_step_ = tc / 20000.0;
    // the overlap h = -gap, its rate u = dh/dt; m_eff h'' = -(k h^1.5 + gamma m_eff h') (the
    // paper's signed force: the dashpot acts, attractive or not, while h > 0)
    const auto accel = [&](double h, double u) { return h > 0 ? -(k * std::pow(h, 1.5) / m_eff + gamma * u) : 0.0; };
    double h = 0, u = Table1::speed;
    gap_.push_back(0.0);
    for (int n = 0; n < 10000000; ++n) {
        const double k1h = u, k1u = accel(h, u);
        const double k2h = u + 0.5 * h_step_ * k1u, k2u = accel(h + 0.5 * h_step_ * k1h, u + 0.5 * h_step_ * k1u);
        const double k3h = u + 0.5 * h_step_ * k2u, k3u = accel(h + 0.5 * h_step_ * k2h, u + 0.5 * h_step_ * k2u);
        const double k4h = u + h_step_ * k3u, k4u = accel(h + h_step_ * k3h, u + h_step_ * k3u);
        const double h_next = h + h_step_ / 6.0 * (k1h + 2 * k2h + 2 * k3h + k4h);
        const double u_next = u + h_step_ / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u);
        if (h_next <= 0) {
            // the end of the contact within this step, by linear interpolation of h
            const double f = h / (h - h_next);
            t_separation_ = t_contact_ + (static_cast<double>(n) + f) * h_step_;
            v_after_ = -(u + f * (u_next - u));
            gap_.push_back(-h_next);
            break;
        }
        h = h_next;
        u = u_next;
        gap_.push_back(-h);
    }
}

double ReleasedReference::z(double t) const {
    const double R = Table1::radius, cm = centre_of_mass(test_, t);
    if (t <= t_contact_) return upper_z(cm, 2 * R + kReleaseGap - Table1::speed * t);
    if (t >= t_separation_) return upper_z(cm, 2 * R + v_after_ * (t - t_separation_));
    // within the contact: the tabulated gap, interpolated linearly (the table's step is
    // T_c / 20000, its interpolation error ~1e-11 m, far below every error measured)
    const double x = (t - t_contact_) / h_step_;
    const auto n = static_cast<std::size_t>(x);
    const double f = x - static_cast<double>(n);
    const double gap = n + 1 < gap_.size() ? gap_[n] + f * (gap_[n + 1] - gap_[n]) : gap_.back();
    return upper_z(cm, 2 * R + gap);
}

ReleasedResult run_released_test(int test, IntegratorKind scheme, double steps_per_collision) {
    const double R = Table1::radius;
    ReleasedResult out;
    out.collision_time = table1_collision_time(NormalModel::hertz, Partner::particle);
    out.dt = out.collision_time / steps_per_collision;
    WorldConfig cfg;
    cfg.dt = out.dt;
    cfg.gravity = {0, 0, test >= 3 ? -Table1::gravity : 0.0};
    cfg.law = {NormalModel::hertz, TangentialModel::none};
    cfg.integrator = scheme;
    cfg.skin = 0.5 * R;
    cfg.sort_interval = 0;  // slot 0 stays the moving sphere
    World world(cfg);
    const int mat = world.add_material(table1_material(test >= 2));
    ParticleDef moving, target;
    moving.position = {0, 0, 2 * R + kReleaseGap};
    moving.velocity = {0, 0, -Table1::speed};
    moving.radius = target.radius = R;
    moving.material = target.material = mat;
    moving.mass = target.mass = Table1::mass;
    world.add_particle(moving);
    world.add_particle(target);
    const ReleasedReference reference(test);
    const double t_end = reference.contact_start() + 2.0 * out.collision_time;
    const auto steps = static_cast<std::uint64_t>(std::ceil(t_end / out.dt));
    double sum2 = 0;
    out.time.push_back(0.0);
    out.z_method.push_back(world.particles().position[0].z);
    out.z_reference.push_back(reference.z(0.0));
    for (std::uint64_t s = 0; s < steps; ++s) {
        world.step();
        const double t = world.time(), z = world.particles().position[0].z, e = reference.z(t) - z;
        sum2 += e * e;
        out.time.push_back(t);
        out.z_method.push_back(z);
        out.z_reference.push_back(reference.z(t));
    }
    out.error = std::sqrt(sum2 / static_cast<double>(steps));
    return out;
}

}  // namespace demmat::validation
