#include "demmat/integrate/velocity_verlet.hpp"

#include "demmat/core/vector_clones.hpp"

namespace demmat {

namespace {

// Both halves run over the arrays' components (vec3.hpp: components), which the compiler
// vectorises, to the bits of the same arithmetic on Vec3.

// components [begin, end): x += v dt + a dt^2/2, v += a dt (v*, the forces' estimate of v(t+dt))
DEMMAT_VECTOR_CLONES void drift(double* __restrict x, double* __restrict v, const double* __restrict a, std::size_t begin,
           std::size_t end, double dt) {
    const double half_dt2 = 0.5 * dt * dt;
    for (std::size_t k = begin; k < end; ++k) {
        x[k] += dt * v[k] + half_dt2 * a[k];
        v[k] += dt * a[k];
    }
}

// particles [begin, end): v(t+dt) = v* + (a(t+dt) - a(t)) dt/2 = v(t) + (a(t) + a(t+dt)) dt/2,
// with a(t+dt) = f / m (or torque / I)
DEMMAT_VECTOR_CLONES void kick(double* __restrict v, double* __restrict a, const double* __restrict f, const double* __restrict inv_m,
          std::size_t begin, std::size_t end, double dt) {
    const double half = 0.5 * dt;
    for (std::size_t i = begin; i < end; ++i) {
        const double s = inv_m[i];
        for (std::size_t c = 0; c < 3; ++c) {
            const std::size_t k = 3 * i + c;
            const double a_new = f[k] * s;
            v[k] += half * (a_new - a[k]);
            a[k] = a_new;
        }
    }
}

}  // namespace

void VelocityVerlet::predict(ParticleStore& p, double dt, std::size_t begin, std::size_t end) const {
    drift(components(p.position.data()), components(p.velocity.data()), components(p.acceleration.data()), 3 * begin,
          3 * end, dt);
    drift(components(p.rotation.data()), components(p.angular_velocity.data()),
          components(p.angular_acceleration.data()), 3 * begin, 3 * end, dt);
}

void VelocityVerlet::correct(ParticleStore& p, double dt, std::size_t begin, std::size_t end) const {
    kick(components(p.velocity.data()), components(p.acceleration.data()), components(p.force.data()),
         p.inv_mass.data(), begin, end, dt);
    kick(components(p.angular_velocity.data()), components(p.angular_acceleration.data()),
         components(p.torque.data()), p.inv_inertia.data(), begin, end, dt);
}

}  // namespace demmat
