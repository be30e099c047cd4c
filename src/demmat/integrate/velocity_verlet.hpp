#pragma once
// Velocity Verlet (kick-drift-kick):
//   v(t+dt/2) = v(t) + a(t) dt/2;  x(t+dt) = x(t) + v(t+dt/2) dt;  a(t+dt) = F(x(t+dt), v(t+dt/2)) / m;
//   v(t+dt) = v(t+dt/2) + a(t+dt) dt/2
// Second order for position-dependent forces. Velocity-dependent (damping) forces see the
// half-step velocity, as in LAMMPS's nve/sphere; that costs nothing in accuracy at the
// first-order error that damping's jump at contact causes anyway.
#include "demmat/integrate/integrator.hpp"

namespace demmat {

class VelocityVerlet final : public Integrator {
public:
    IntegratorKind kind() const override { return IntegratorKind::velocity_verlet; }
    void begin_step(ParticleStore& p, double dt) const override;
    void end_step(ParticleStore& p, double dt) const override;
    double force_time_fraction() const override { return 1.0; }
    bool needs_initial_forces() const override { return true; }
};

}  // namespace demmat
