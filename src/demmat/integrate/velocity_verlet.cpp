#include "demmat/integrate/velocity_verlet.hpp"

namespace demmat {

void VelocityVerlet::begin_step(ParticleStore& p, double dt) const {
    const double half = 0.5 * dt;
    #pragma omp parallel for num_threads(threads_) if (threads_ > 1 && p.owned >= kParallelMinimum) schedule(static)
    for (std::size_t i = 0; i < p.owned; ++i) {
        p.velocity[i] += half * p.acceleration[i];
        p.position[i] += dt * p.velocity[i];
        p.angular_velocity[i] += half * p.angular_acceleration[i];
        p.rotation[i] += dt * p.angular_velocity[i];
    }
}

void VelocityVerlet::end_step(ParticleStore& p, double dt) const {
    update_accelerations(p, threads_);
    const double half = 0.5 * dt;
    #pragma omp parallel for num_threads(threads_) if (threads_ > 1 && p.owned >= kParallelMinimum) schedule(static)
    for (std::size_t i = 0; i < p.owned; ++i) {
        p.velocity[i] += half * p.acceleration[i];
        p.angular_velocity[i] += half * p.angular_acceleration[i];
    }
}

}  // namespace demmat
