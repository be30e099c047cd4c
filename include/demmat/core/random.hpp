#pragma once
// Random numbers for building beds and pouring particles: one generator (mt19937_64, doubles
// from its top 53 bits, normals by Box-Muller with the second value kept) and the radius
// distributions of the scenario. The generators of io/ and the inserter of sim/ both draw
// through these, so a distribution means the same thing wherever it is used.
#include <cstdint>
#include <random>
#include <string>

namespace demmat {

class Rng {
public:
    explicit Rng(std::uint64_t seed) : engine_(seed) {}
    explicit Rng(std::seed_seq& seed) : engine_(seed) {}
    double uniform() { return static_cast<double>(engine_() >> 11) * 0x1p-53; }  // [0, 1)
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    double normal();  // standard normal (Box-Muller)

    // The whole state as text (the engine and the kept normal), for checkpoints; restore()
    // throws std::runtime_error on text that is not one.
    std::string state() const;
    void restore(const std::string& text);

private:
    std::mt19937_64 engine_;
    bool has_spare_ = false;
    double spare_ = 0;
};

struct RadiusDistribution {
    enum class Kind { constant, uniform, normal, lognormal } kind = Kind::constant;
    double value = 0;          // constant
    double min = 0, max = 0;   // uniform bounds; truncation bounds for normal and lognormal
    double mean = 0, std = 0;  // normal: of R; lognormal: of ln R
    double sample(Rng& rng) const;  // normal/lognormal: resampled until within [min, max]
    double largest() const { return kind == Kind::constant ? value : max; }
    double smallest() const { return kind == Kind::constant ? value : min; }
    // normal/lognormal: the probability that an untruncated sample falls within [min, max]
    double acceptance() const;
};

}  // namespace demmat
