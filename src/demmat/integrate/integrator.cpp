#include "demmat/integrate/integrator.hpp"

#include <stdexcept>

#include "demmat/integrate/gear5.hpp"
#include "demmat/integrate/taylor.hpp"
#include "demmat/integrate/velocity_verlet.hpp"

namespace demmat {

IntegratorKind parse_integrator(const std::string& name) {
    if (name == "gear5" || name == "gear") return IntegratorKind::gear5;
    if (name == "verlet" || name == "velocity_verlet") return IntegratorKind::velocity_verlet;
    if (name == "taylor") return IntegratorKind::taylor;
    throw std::invalid_argument("unknown integrator '" + name + "' (expected 'gear5', 'verlet' or 'taylor')");
}

std::string to_string(IntegratorKind kind) {
    switch (kind) {
        case IntegratorKind::gear5: return "gear5";
        case IntegratorKind::velocity_verlet: return "verlet";
        case IntegratorKind::taylor: return "taylor";
    }
    return "?";
}

std::unique_ptr<Integrator> make_integrator(IntegratorKind kind) {
    switch (kind) {
        case IntegratorKind::gear5: return std::make_unique<Gear5>();
        case IntegratorKind::velocity_verlet: return std::make_unique<VelocityVerlet>();
        case IntegratorKind::taylor: return std::make_unique<Taylor>();
    }
    throw std::invalid_argument("unknown integrator kind");
}

void update_accelerations(ParticleStore& p, int threads) {
    for_each_index(threads, p.owned, [&](std::size_t i) {
        p.acceleration[i] = p.force[i] * p.inv_mass[i];
        p.angular_acceleration[i] = p.torque[i] * p.inv_inertia[i];
    });
}

}  // namespace demmat
