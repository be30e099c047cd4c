#pragma once
// The force pass (accumulate_contacts, contact_pass.hpp) and the springs' stored energy for the
// run's law, compiled in three files, one per law family (force_pass_hertz.cpp,
// force_pass_hooke.cpp, force_pass_cohesive.cpp; LawFamily, model/law_choice.hpp): the loop
// has 49 instantiations, and one file holding them all took minutes to build under the
// sanitizers, alone on one core.
#include <vector>

#include "demmat/geometry/wall.hpp"
#include "demmat/model/law_choice.hpp"
#include "demmat/model/material.hpp"
#include "demmat/neighbor/neighbor_search.hpp"
#include "demmat/sim/contact_pass.hpp"
#include "demmat/particles/particles.hpp"

namespace demmat {

struct ForcePassInput {
    ParticleStore& particles;
    const MaterialTable& materials;
    NeighborSearch& search;
    std::vector<Wall>& walls;
    double history_dt;
    int threads;
    ContactPassScratch& scratch;
    bool budget;
    bool vectorised = true;  // the SIMD pair kernel where the law has one (pair_tile.hpp)
};

ContactStats force_pass(const LawChoice& choice, const ForcePassInput& in);
StoredEnergy stored_energies(const LawChoice& choice, const ParticleStore& particles, const MaterialTable& materials,
                             NeighborSearch& search, const std::vector<Wall>& walls);

// one per family (force_pass_FAMILY.cpp)
namespace detail {
ContactStats force_pass_hertz(const LawChoice& choice, const ForcePassInput& in);
ContactStats force_pass_hooke(const LawChoice& choice, const ForcePassInput& in);
ContactStats force_pass_cohesive(const LawChoice& choice, const ForcePassInput& in);
StoredEnergy stored_energy_hertz(const LawChoice&, const ParticleStore&, const MaterialTable&, NeighborSearch&,
                                 const std::vector<Wall>&);
StoredEnergy stored_energy_hooke(const LawChoice&, const ParticleStore&, const MaterialTable&, NeighborSearch&,
                                 const std::vector<Wall>&);
StoredEnergy stored_energy_cohesive(const LawChoice&, const ParticleStore&, const MaterialTable&, NeighborSearch&,
                                    const std::vector<Wall>&);
}  // namespace detail

}  // namespace demmat
