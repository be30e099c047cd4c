// The stability check after each step: a non-finite state, a pair at zero distance or an
// overlap past the limit stops the run, naming the particle (distributed: every rank, with the
// message of the first rank that found one).
#include <fmt/format.h>

#include "demmat/sim/time_step.hpp"
#include "demmat/sim/world.hpp"

namespace demmat {

void World::check_stability(bool state_finite) const {
    if (!config_.comm.distributed()) {
        const std::string message = local_instability(state_finite);
        if (!message.empty()) throw SimulationUnstable(message);
        return;
    }
    // one rank's unstable particle stops every rank, with that rank's message
    const Comm& comm = config_.comm;
    std::string message = local_instability(state_finite);
    const int first = comm.first_with(!message.empty());
    if (first < 0) return;
    comm.broadcast(message, first);
    throw SimulationUnstable(message);
}

std::string World::local_instability(bool finite) const {
    const auto advice = [&] {
        const auto a = advise_time_step(*this, 1.0, true);
        return fmt::format("dt = {:.3g} s; T_c/30 of the stiffest pair at 1 m/s is {:.3g} s", config_.dt,
                           a.collision_time / 30.0);
    };
    const ParticleStore& p = particles_;
    // the scan of the common case (all finite) was made in the step's corrector pass; the
    // serial one below names the particle
    const auto particle_is_finite = [&](std::size_t i) {
        return is_finite(p.position[i]) && is_finite(p.velocity[i]) && is_finite(p.angular_velocity[i]);
    };
    for (std::size_t i = 0; i < p.owned && !finite; ++i) {
        if (particle_is_finite(i)) continue;
        return (fmt::format(
            "unstable at step {} (t = {:.6g} s): particle id {} has a non-finite state (x = ({}, {}, {}), "
            "v = ({}, {}, {})); {}",
            steps_, time_, p.id[i], p.position[i].x, p.position[i].y, p.position[i].z, p.velocity[i].x,
            p.velocity[i].y, p.velocity[i].z, advice()));
    }
    // a pair at zero distance has no normal (eq 3): the force pass cannot evaluate it, and a
    // run that went on without its force would lose the contact silently
    if (const auto c = search_.pairs().coincident()) {
        const Vec3& x = p.position[c.i];
        return fmt::format(
            "unstable at step {} (t = {:.6g} s): particles id {} and id {} are both at ({:.6g}, {:.6g}, {:.6g}); "
            "at zero distance a contact has no normal; {}",
            steps_, time_, p.id[c.i], p.id[c.j], x.x, x.y, x.z, advice());
    }
    if (local_max_overlap_ratio_ > config_.max_overlap_ratio) {
        const auto i = static_cast<std::size_t>(stats_.worst_particle);
        const std::string partner =
            stats_.worst_partner >= 0
                ? fmt::format("particle id {}", p.id[static_cast<std::size_t>(stats_.worst_partner)])
                : fmt::format("wall '{}'", walls_[static_cast<std::size_t>(-1 - stats_.worst_partner)].name());
        return (fmt::format(
            "unstable at step {} (t = {:.6g} s): particle id {} at ({:.6g}, {:.6g}, {:.6g}) overlaps {} by {:.3g} "
            "of its radius (limit {:.3g}); {}",
            steps_, time_, p.id[i], p.position[i].x, p.position[i].y, p.position[i].z, partner,
            local_max_overlap_ratio_, config_.max_overlap_ratio, advice()));
    }
    return {};
}

}  // namespace demmat
