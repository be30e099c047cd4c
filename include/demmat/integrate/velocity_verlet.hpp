#pragma once
// Velocity Verlet:
//   x(t+dt) = x(t) + v(t) dt + a(t) dt^2/2
//   a(t+dt) = F(x(t+dt), v*) / m
//   v(t+dt) = v(t) + (a(t) + a(t+dt)) dt/2
// Velocity-dependent forces (the dampers of eqs 21-22 and 27) need a velocity at t+dt before it
// is known. The common choice, the half-step velocity v(t) + a(t) dt/2 (LAMMPS's nve/sphere),
// is only first-order accurate there and makes the whole scheme first order on a damped
// contact. We give the forces the explicit estimate v* = v(t) + a(t) dt, which is second-order
// accurate, so the scheme stays second order with damping (tests/validation/test_integrator_orders.cpp);
// for position-only forces it is the textbook scheme exactly.
#include "demmat/integrate/integrator.hpp"

namespace demmat {

class VelocityVerlet final : public Integrator {
public:
    IntegratorKind kind() const override { return IntegratorKind::velocity_verlet; }
    double force_time_fraction() const override { return 1.0; }
    bool needs_initial_forces() const override { return true; }
    bool corrects_positions() const override { return false; }  // x(t+dt) is the drift's

protected:
    void predict(ParticleStore& p, double dt, std::size_t begin, std::size_t end) const override;
    void correct(ParticleStore& p, double dt, std::size_t begin, std::size_t end) const override;
};

}  // namespace demmat
