#pragma once
// Taylor series expansion scheme (the paper's third scheme, after Taguchi): the forces at the
// start of the step drive a second-order Taylor expansion of the position and a first-order
// one of the velocity:
//   a = F(x(t), v(t)) / m;  x(t+dt) = x + v dt + a dt^2/2;  v(t+dt) = v + a dt
// The velocity update is explicit Euler, so the scheme is first order overall: that is why it
// has the largest errors of Table 2.
#include "demmat/integrate/integrator.hpp"

namespace demmat {

class Taylor final : public Integrator {
public:
    IntegratorKind kind() const override { return IntegratorKind::taylor; }
    double force_time_fraction() const override { return 0.0; }
    bool needs_initial_forces() const override { return false; }

protected:
    void predict(ParticleStore&, double, std::size_t, std::size_t) const override {}
    void correct(ParticleStore& p, double dt, std::size_t begin, std::size_t end) const override;
    bool predicts() const override { return false; }
};

}  // namespace demmat
