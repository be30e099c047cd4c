#include "demmat/sim/body_force.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "demmat/core/parallel.hpp"

namespace demmat {

void Gravity::apply(ParticleStore& p, double, int threads) const {
    for_each_index(threads, p.owned, [&](std::size_t i) { p.force[i] += p.mass[i] * g_; });
}

double Gravity::potential_energy(const ParticleStore& p) const {
    double e = 0;
    for (std::size_t i = 0; i < p.owned; ++i) e -= p.mass[i] * dot(g_, p.position[i]);
    return e;
}

void BackgroundDrag::apply(ParticleStore& p, double, int threads) const {
    if (rate_ == 0.0) return;
    for_each_index(threads, p.owned, [&](std::size_t i) {
        p.force[i] -= (rate_ * p.mass[i]) * p.velocity[i];
        p.torque[i] -= (rate_ * p.inertia[i]) * p.angular_velocity[i];
    });
}

void ParticleForces::set(const std::vector<ParticleId>& ids, const std::vector<Vec3>& forces) {
    if (ids.size() != forces.size())
        throw std::invalid_argument("particle forces: " + std::to_string(ids.size()) + " ids but " +
                                    std::to_string(forces.size()) + " forces");
    std::unordered_map<ParticleId, Vec3> next;
    next.reserve(ids.size());
    for (std::size_t k = 0; k < ids.size(); ++k) {
        const Vec3& f = forces[k];
        if (!std::isfinite(f.x) || !std::isfinite(f.y) || !std::isfinite(f.z))
            throw std::invalid_argument("particle forces: the force on particle " + std::to_string(ids[k]) +
                                        " is not finite");
        next[ids[k]] = f;
    }
    force_ = std::move(next);
}

void ParticleForces::apply(ParticleStore& p, double, int) const {
    if (force_.empty()) return;
    for (std::size_t i = 0; i < p.owned; ++i)
        if (const auto it = force_.find(p.id[i]); it != force_.end()) p.force[i] += it->second;
}

}  // namespace demmat
