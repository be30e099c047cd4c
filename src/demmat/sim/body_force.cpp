#include "demmat/sim/body_force.hpp"

#include "demmat/core/parallel.hpp"

namespace demmat {

void Gravity::apply(ParticleStore& p, double, int threads) const {
#pragma omp parallel for num_threads(threads) if (threads > 1 && p.owned >= kParallelMinimum) schedule(static)
    for (std::size_t i = 0; i < p.owned; ++i) p.force[i] += p.mass[i] * g_;
}

double Gravity::potential_energy(const ParticleStore& p) const {
    double e = 0;
    for (std::size_t i = 0; i < p.owned; ++i) e -= p.mass[i] * dot(g_, p.position[i]);
    return e;
}

void BackgroundDrag::apply(ParticleStore& p, double, int threads) const {
    if (rate_ == 0.0) return;
#pragma omp parallel for num_threads(threads) if (threads > 1 && p.owned >= kParallelMinimum) schedule(static)
    for (std::size_t i = 0; i < p.owned; ++i) {
        p.force[i] -= (rate_ * p.mass[i]) * p.velocity[i];
        p.torque[i] -= (rate_ * p.inertia[i]) * p.angular_velocity[i];
    }
}

}  // namespace demmat
