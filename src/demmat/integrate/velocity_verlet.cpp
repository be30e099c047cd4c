#include "demmat/integrate/velocity_verlet.hpp"

namespace demmat {

void VelocityVerlet::begin_step(ParticleStore& p, double dt) const {
    const double half_dt2 = 0.5 * dt * dt;
#pragma omp parallel for num_threads(threads_) if (threads_ > 1 && p.owned >= kParallelMinimum) schedule(static)
    for (std::size_t i = 0; i < p.owned; ++i) {
        p.position[i] += dt * p.velocity[i] + half_dt2 * p.acceleration[i];
        p.velocity[i] += dt * p.acceleration[i];  // v*: the forces' estimate of v(t+dt)
        p.rotation[i] += dt * p.angular_velocity[i] + half_dt2 * p.angular_acceleration[i];
        p.angular_velocity[i] += dt * p.angular_acceleration[i];
    }
}

void VelocityVerlet::end_step(ParticleStore& p, double dt) const {
    const double half = 0.5 * dt;
#pragma omp parallel for num_threads(threads_) if (threads_ > 1 && p.owned >= kParallelMinimum) schedule(static)
    for (std::size_t i = 0; i < p.owned; ++i) {
        // v(t+dt) = v* + (a(t+dt) - a(t)) dt/2 = v(t) + (a(t) + a(t+dt)) dt/2
        const Vec3 a = p.force[i] * p.inv_mass[i], alpha = p.torque[i] * p.inv_inertia[i];
        p.velocity[i] += half * (a - p.acceleration[i]);
        p.angular_velocity[i] += half * (alpha - p.angular_acceleration[i]);
        p.acceleration[i] = a;
        p.angular_acceleration[i] = alpha;
    }
}

}  // namespace demmat
