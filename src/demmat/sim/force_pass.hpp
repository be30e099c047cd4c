#pragma once
// The force pass (accumulate_contacts, contact_pass.hpp) and the springs' stored energy for the
// run's law, compiled in kLawParts files (force_pass_part0.cpp ...; law_part, model/law_choice.hpp
// spreads the registry's laws over them): the loop has an instantiation per law, 49 with every
// law compiled, and one file holding them all took minutes to build under the sanitizers,
// alone on one core.
#include <cstddef>
#include <stdexcept>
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

// The laws of one part (law_part<Law>() == Part), each instantiated in force_pass_partN.cpp.
namespace detail {
template <std::size_t Part>
ContactStats force_pass_part(const LawChoice& choice, const ForcePassInput& in) {
    return with_law(choice, [&](auto law) -> ContactStats {
        using Law = decltype(law);
        if constexpr (law_part<Law>() == Part)
            return accumulate_contacts<Law>(in.particles, in.materials, in.search, in.walls, in.history_dt, in.threads,
                                            in.scratch, in.budget, in.vectorised);
        else
            throw std::logic_error("force pass: the law belongs to another part");
    });
}
template <std::size_t Part>
StoredEnergy stored_energy_part(const LawChoice& choice, const ParticleStore& particles, const MaterialTable& materials,
                                NeighborSearch& search, const std::vector<Wall>& walls) {
    return with_law(choice, [&](auto law) -> StoredEnergy {
        using Law = decltype(law);
        if constexpr (law_part<Law>() == Part) return stored_energy<Law>(particles, materials, search, walls);
        else throw std::logic_error("stored energy: the law belongs to another part");
    });
}
extern template ContactStats force_pass_part<0>(const LawChoice&, const ForcePassInput&);
extern template ContactStats force_pass_part<1>(const LawChoice&, const ForcePassInput&);
extern template ContactStats force_pass_part<2>(const LawChoice&, const ForcePassInput&);
extern template StoredEnergy stored_energy_part<0>(const LawChoice&, const ParticleStore&, const MaterialTable&,
                                                   NeighborSearch&, const std::vector<Wall>&);
extern template StoredEnergy stored_energy_part<1>(const LawChoice&, const ParticleStore&, const MaterialTable&,
                                                   NeighborSearch&, const std::vector<Wall>&);
extern template StoredEnergy stored_energy_part<2>(const LawChoice&, const ParticleStore&, const MaterialTable&,
                                                   NeighborSearch&, const std::vector<Wall>&);
static_assert(kLawParts == 3, "one force_pass_partN.cpp and one extern template per part");
}  // namespace detail

}  // namespace demmat
