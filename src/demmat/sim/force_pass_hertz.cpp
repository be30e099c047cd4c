// The force pass and stored energies of the hertz laws (force_pass.hpp).
#include "demmat/sim/force_pass.hpp"

namespace demmat::detail {

ContactStats force_pass_hertz(const LawChoice& choice, const ForcePassInput& in) {
    return with_hertz_law(choice, [&](auto law) {
        return accumulate_contacts<decltype(law)>(in.particles, in.materials, in.search, in.walls, in.history_dt,
                                                  in.threads, in.scratch, in.budget,
                                                  in.vectorised);
    });
}

StoredEnergy stored_energy_hertz(const LawChoice& choice, const ParticleStore& particles, const MaterialTable& materials,
                                  NeighborSearch& search, const std::vector<Wall>& walls) {
    return with_hertz_law(choice, [&](auto law) {
        return stored_energy<decltype(law)>(particles, materials, search, walls);
    });
}

}  // namespace demmat::detail
