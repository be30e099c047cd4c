// World::contacts: the contact geometry and forces of the current state as columns, for every
// compiled law. One translation unit of the engine instantiates them (with the engine's flags),
// instead of every file and program that reads contacts.
#include <functional>

#include "demmat/sim/contact_pass.hpp"
#include "demmat/sim/world.hpp"

namespace demmat {

ContactArrays World::contacts() {
    ensure_ready();
    refresh_lists();
    // one visitor type for both passes, so that each law's visit is instantiated once
    using Visitor = std::function<void(std::size_t, std::ptrdiff_t, const ContactGeometry&, const ContactForce&)>;
    const auto visit = [&](const Visitor& fn) {
        with_law(config_.law, [&](auto law) { visit_contacts<decltype(law)>(particles_, materials_, search_, walls_, fn); });
    };
    // counted first, then filled to the count: at 10^6 particles the columns (154 bytes a contact)
    // are a third of a run's memory, and growing vectors would hold up to twice that
    std::size_t count = 0;
    visit([&](std::size_t, std::ptrdiff_t, const ContactGeometry&, const ContactForce&) { ++count; });
    ContactArrays out;
    out.reserve(count);
    const Vec3* x = particles_.position.data();
    visit([&](std::size_t i, std::ptrdiff_t j, const ContactGeometry& g, const ContactForce& f) {
        out.particle.push_back(i);
        out.partner.push_back(j);
        out.point.push_back(x[i] + g.arm_i());
        out.normal.push_back(g.kin.normal);
        out.overlap.push_back(g.kin.overlap);
        out.velocity.push_back(g.kin.velocity);
        out.normal_force.push_back(f.normal);
        out.force.push_back(f.force);
        out.couple.push_back(f.torque);
        out.sliding.push_back(f.sliding ? 1 : 0);
    });
    return out;
}

}  // namespace demmat
