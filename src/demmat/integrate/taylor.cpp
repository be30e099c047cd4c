#include "demmat/integrate/taylor.hpp"

namespace demmat {

void Taylor::end_step(ParticleStore& p, double dt) const {
    update_accelerations(p, threads_);
    const double half_dt2 = 0.5 * dt * dt;
    #pragma omp parallel for num_threads(threads_) if (threads_ > 1 && p.owned >= kParallelMinimum) schedule(static)
    for (std::size_t i = 0; i < p.owned; ++i) {
        p.position[i] += dt * p.velocity[i] + half_dt2 * p.acceleration[i];
        p.velocity[i] += dt * p.acceleration[i];
        p.rotation[i] += dt * p.angular_velocity[i] + half_dt2 * p.angular_acceleration[i];
        p.angular_velocity[i] += dt * p.angular_acceleration[i];
    }
}

}  // namespace demmat
