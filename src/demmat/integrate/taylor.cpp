#include "demmat/integrate/taylor.hpp"

namespace demmat {

void Taylor::correct(ParticleStore& p, double dt, std::size_t begin, std::size_t end) const {
    const double half_dt2 = 0.5 * dt * dt;
    update_accelerations(p, begin, end);
    for (std::size_t i = begin; i < end; ++i) {
        p.position[i] += dt * p.velocity[i] + half_dt2 * p.acceleration[i];
        p.velocity[i] += dt * p.acceleration[i];
        p.rotation[i] += dt * p.angular_velocity[i] + half_dt2 * p.angular_acceleration[i];
        p.angular_velocity[i] += dt * p.angular_acceleration[i];
    }
}

}  // namespace demmat
