// The force pass and stored energies of the laws of part 1 (force_pass.hpp, law_part).
#include "demmat/sim/force_pass.hpp"

namespace demmat::detail {

template ContactStats force_pass_part<1>(const LawChoice&, const ForcePassInput&);
template StoredEnergy stored_energy_part<1>(const LawChoice&, const ParticleStore&, const MaterialTable&,
                                              NeighborSearch&, const std::vector<Wall>&);

}  // namespace demmat::detail
