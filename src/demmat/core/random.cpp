#include "demmat/core/random.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace demmat {

double Rng::normal() {
    if (has_spare_) {
        has_spare_ = false;
        return spare_;
    }
    double u = 0;
    while (u <= 0) u = uniform();
    const double v = uniform(), r = std::sqrt(-2.0 * std::log(u));
    spare_ = r * std::sin(2 * M_PI * v);
    has_spare_ = true;
    return r * std::cos(2 * M_PI * v);
}

double RadiusDistribution::sample(Rng& rng) const {
    switch (kind) {
        case Kind::constant: return value;
        case Kind::uniform: return rng.uniform(min, max);
        case Kind::normal:
        case Kind::lognormal:
            for (int k = 0; k < 100000; ++k) {
                const double z = mean + std * rng.normal();
                const double r = kind == Kind::normal ? z : std::exp(z);
                if (r >= min && r <= max) return r;
            }
            throw std::runtime_error("radius distribution: almost no samples fall within [min, max]");
    }
    return value;
}

double RadiusDistribution::acceptance() const {
    const auto cdf = [&](double x) { return 0.5 * std::erfc(-(x - mean) / (std * M_SQRT2)); };
    if (kind == Kind::normal) return cdf(max) - cdf(min);
    if (kind == Kind::lognormal) return cdf(std::log(max)) - cdf(std::log(min));
    return 1.0;
}

std::string Rng::state() const {
    std::ostringstream text;
    text.precision(17);
    text << engine_ << ' ' << has_spare_ << ' ' << spare_;
    return text.str();
}

void Rng::restore(const std::string& text) {
    std::istringstream in(text);
    in >> engine_ >> has_spare_ >> spare_;
    if (!in) throw std::runtime_error("random generator state is corrupt");
}

}  // namespace demmat
