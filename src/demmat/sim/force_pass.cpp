#include "demmat/sim/force_pass.hpp"

namespace demmat {

ContactStats force_pass(const LawChoice& choice, const ForcePassInput& in) {
    switch (law_part(choice)) {
        case 0: return detail::force_pass_part<0>(choice, in);
        case 1: return detail::force_pass_part<1>(choice, in);
        default: return detail::force_pass_part<2>(choice, in);
    }
}

StoredEnergy stored_energies(const LawChoice& choice, const ParticleStore& particles, const MaterialTable& materials,
                             NeighborSearch& search, const std::vector<Wall>& walls) {
    switch (law_part(choice)) {
        case 0: return detail::stored_energy_part<0>(choice, particles, materials, search, walls);
        case 1: return detail::stored_energy_part<1>(choice, particles, materials, search, walls);
        default: return detail::stored_energy_part<2>(choice, particles, materials, search, walls);
    }
}

}  // namespace demmat
