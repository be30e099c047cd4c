#pragma once
// 5th-order Gear predictor-corrector, eqs 33-41, for translation and rotation alike.
// State per particle: x, v, a and the scaled derivatives b_n = d^n x/dt^n dt^n/n! (n = 3..5).
//   predict (33-38):  x += v dt + a dt^2/2 + b3 + b4 + b5
//                     v += a dt + (3 b3 + 4 b4 + 5 b5)/dt
//                     a += (6 b3 + 12 b4 + 20 b5)/dt^2
//                     b3 += 4 b4 + 10 b5;  b4 += 5 b5
//   forces at the predicted positions and velocities (39), a_c = F/m, da = a_c - a_p
//   correct (40-41):  x += c0 da dt^2/2, v += c1 da dt/2, a += c2 da, b_n += c_n da dt^2/2
//   with c = (3/16, 251/360, 1, 11/18, 1/6, 1/60), Allen & Tildesley's values for a second-order
//   equation whose force depends on the velocity.
// At the start the higher derivatives are unknown and set to zero (the paper is silent; it is
// the common choice), and a comes from the forces at the initial state.
#include "demmat/integrate/integrator.hpp"

namespace demmat {

class Gear5 final : public Integrator {
public:
    static constexpr double c0 = 3.0 / 16.0, c1 = 251.0 / 360.0, c2 = 1.0, c3 = 11.0 / 18.0, c4 = 1.0 / 6.0,
                            c5 = 1.0 / 60.0;

    IntegratorKind kind() const override { return IntegratorKind::gear5; }
    void prepare(ParticleStore& p) const override;
    double force_time_fraction() const override { return 1.0; }
    bool needs_initial_forces() const override { return true; }
    // b_n scale with dt^n.
    void change_time_step(ParticleStore& p, double old_dt, double new_dt) const override;

protected:
    void predict(ParticleStore& p, double dt, std::size_t begin, std::size_t end) const override;
    void correct(ParticleStore& p, double dt, std::size_t begin, std::size_t end) const override;
};

}  // namespace demmat
