// World::for_each_contact: the contact geometry and forces of the current state for outputs, for
// every compiled law. One translation unit of the engine instantiates them (with the engine's
// flags), instead of every file and program that reads contacts.
#include "demmat/sim/world.hpp"

namespace demmat {

void World::for_each_contact(const ContactVisitor& fn) {
    ensure_ready();
    refresh_lists();
    with_law(config_.law, [&](auto law) { visit_contacts<decltype(law)>(particles_, materials_, search_, walls_, fn); });
}

}  // namespace demmat
