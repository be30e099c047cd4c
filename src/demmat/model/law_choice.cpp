#include "demmat/model/law_choice.hpp"

namespace demmat {

NormalModel parse_normal_model(const std::string& name) {
    if (name == "hertz") return NormalModel::hertz;
    if (name == "hooke") return NormalModel::hooke;
    throw std::invalid_argument("unknown normal contact model '" + name + "' (expected 'hertz' or 'hooke')");
}

TangentialModel parse_tangential_model(const std::string& name) {
    if (name == "kohring_mindlin" || name == "mindlin") return TangentialModel::kohring_mindlin;
    if (name == "none") return TangentialModel::none;
    throw std::invalid_argument("unknown tangential contact model '" + name +
                                "' (expected 'kohring_mindlin' or 'none')");
}

std::string to_string(NormalModel m) { return m == NormalModel::hooke ? "hooke" : "hertz"; }
std::string to_string(TangentialModel m) { return m == TangentialModel::none ? "none" : "kohring_mindlin"; }

}  // namespace demmat
