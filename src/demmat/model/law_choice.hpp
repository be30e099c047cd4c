#pragma once
// Run-time choice of the contact law, resolved once per run into a compile-time ContactLaw.
// Adding a law: write its slot file (like normal_hertz.hpp) and add one case here.
#include <stdexcept>
#include <string>

#include "demmat/model/contact_law.hpp"
#include "demmat/model/damping_viscous.hpp"
#include "demmat/model/normal_hertz.hpp"
#include "demmat/model/normal_hooke.hpp"
#include "demmat/model/tangential_kohring_mindlin.hpp"
#include "demmat/model/tangential_none.hpp"

namespace demmat {

enum class NormalModel { hertz, hooke };
enum class TangentialModel { kohring_mindlin, none };

struct LawChoice {
    NormalModel normal = NormalModel::hertz;
    TangentialModel tangential = TangentialModel::kohring_mindlin;
};

NormalModel parse_normal_model(const std::string& name);          // throws std::invalid_argument
TangentialModel parse_tangential_model(const std::string& name);  // throws std::invalid_argument
std::string to_string(NormalModel m);
std::string to_string(TangentialModel m);

// Calls fn(Law{}) with the ContactLaw type that `choice` names.
template <class Fn>
decltype(auto) with_law(const LawChoice& choice, Fn&& fn) {
    auto with_tangential = [&](auto normal) -> decltype(auto) {
        using N = decltype(normal);
        if (choice.tangential == TangentialModel::none)
            return fn(ContactLaw<N, ViscousNormalDamping, NoTangential>{});
        return fn(ContactLaw<N, ViscousNormalDamping, KohringMindlinTangential>{});
    };
    if (choice.normal == NormalModel::hooke) return with_tangential(HookeNormal{});
    return with_tangential(HertzNormal{});
}

}  // namespace demmat
