#include "demmat/integrate/taylor.hpp"

namespace demmat {

void Taylor::end_step(ParticleStore& p, double dt) const {
    update_accelerations(p, threads_);
    const double half_dt2 = 0.5 * dt * dt;
    for_each_index(threads_, p.owned, [&](std::size_t i) {
        p.position[i] += dt * p.velocity[i] + half_dt2 * p.acceleration[i];
        p.velocity[i] += dt * p.acceleration[i];
        p.rotation[i] += dt * p.angular_velocity[i] + half_dt2 * p.angular_acceleration[i];
        p.angular_velocity[i] += dt * p.angular_acceleration[i];
    });
}

}  // namespace demmat
