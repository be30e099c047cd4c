// The force pass and stored energies of the cohesive laws (force_pass.hpp).
#include "demmat/sim/force_pass.hpp"

namespace demmat::detail {

ContactStats force_pass_cohesive(const LawChoice& choice, const ForcePassInput& in) {
    return with_cohesive_law(choice, [&](auto law) {
        return accumulate_contacts<decltype(law)>(in.particles, in.materials, in.search, in.walls, in.history_dt,
                                                  in.threads, in.scratch, in.budget,
                                                  in.vectorised);
    });
}

StoredEnergy stored_energy_cohesive(const LawChoice& choice, const ParticleStore& particles, const MaterialTable& materials,
                                  NeighborSearch& search, const std::vector<Wall>& walls) {
    return with_cohesive_law(choice, [&](auto law) {
        return stored_energy<decltype(law)>(particles, materials, search, walls);
    });
}

}  // namespace demmat::detail
