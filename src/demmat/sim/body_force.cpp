#include "demmat/sim/body_force.hpp"

#include <cmath>
#include <stdexcept>
#include <string>


namespace demmat {

void Gravity::apply(ParticleStore& p, double, std::size_t begin, std::size_t end) const {
    // through raw pointers: a store through p.force[i] could, for all the compiler knows, change
    // the vectors' own pointers, which it would then reload at every particle
    double* __restrict f = components(p.force.data());
    const double* __restrict m = p.mass.data();
    const double g[3] = {g_.x, g_.y, g_.z};
    for (std::size_t i = begin; i < end; ++i)
        for (std::size_t c = 0; c < 3; ++c) f[3 * i + c] += m[i] * g[c];  // F += m g, component by component
}

double Gravity::potential_energy(const ParticleStore& p) const {
    double e = 0;
    for (std::size_t i = 0; i < p.owned; ++i) e -= p.mass[i] * dot(g_, p.position[i]);
    return e;
}

void BackgroundDrag::apply(ParticleStore& p, double, std::size_t begin, std::size_t end) const {
    if (rate_ == 0.0) return;
    for (std::size_t i = begin; i < end; ++i) {
        p.force[i] -= (rate_ * p.mass[i]) * p.velocity[i];
        p.torque[i] -= (rate_ * p.inertia[i]) * p.angular_velocity[i];
    }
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

void ParticleForces::apply(ParticleStore& p, double, std::size_t begin, std::size_t end) const {
    if (force_.empty()) return;
    for (std::size_t i = begin; i < end; ++i)
        if (const auto it = force_.find(p.id[i]); it != force_.end()) p.force[i] += it->second;
}

}  // namespace demmat
