#include "demmat/sim/force_pass.hpp"

namespace demmat {

ContactStats force_pass(const LawChoice& choice, const ForcePassInput& in) {
    switch (law_family(choice)) {
        case LawFamily::cohesive: return detail::force_pass_cohesive(choice, in);
        case LawFamily::hooke: return detail::force_pass_hooke(choice, in);
        default: return detail::force_pass_hertz(choice, in);
    }
}

StoredEnergy stored_energies(const LawChoice& choice, const ParticleStore& particles, const MaterialTable& materials,
                             NeighborSearch& search, const std::vector<Wall>& walls) {
    switch (law_family(choice)) {
        case LawFamily::cohesive: return detail::stored_energy_cohesive(choice, particles, materials, search, walls);
        case LawFamily::hooke: return detail::stored_energy_hooke(choice, particles, materials, search, walls);
        default: return detail::stored_energy_hertz(choice, particles, materials, search, walls);
    }
}

}  // namespace demmat
