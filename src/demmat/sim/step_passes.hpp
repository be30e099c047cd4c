#pragma once
// The world's per-particle work that rides in the integrator's two passes of a step
// (World::step); private to sim/.
#include <algorithm>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <vector>

#include "demmat/core/vec3.hpp"
#include "demmat/integrate/integrator.hpp"
#include "demmat/neighbor/neighbor_search.hpp"
#include "demmat/particles/particles.hpp"
#include "demmat/sim/body_force.hpp"

namespace demmat {

// Whether slots [begin, end) have finite positions, or velocities and spins (the stability
// check's scans).
inline bool positions_are_finite(const ParticleStore& p, std::size_t begin, std::size_t end) {
    return all_finite(components(p.position.data()), 3 * begin, 3 * end);
}
inline bool velocities_are_finite(const ParticleStore& p, std::size_t begin, std::size_t end) {
    return all_finite(components(p.velocity.data()), 3 * begin, 3 * end) &&
           all_finite(components(p.angular_velocity.data()), 3 * begin, 3 * end);
}

// The larger of a and b, NaN if either is (std::max drops a NaN in its first argument): a
// non-number move must reach the skin rule, which then rebuilds.
inline double nan_keeping_max(double a, double b) {
    return a != a || b != b ? std::numeric_limits<double>::quiet_NaN() : std::max(a, b);
}

// The world's per-particle work of a step that rides in the integrator's two passes
// (StepBlockHooks) instead of passes of its own, each chunk while its data are in the cache:
// after the predictor, the largest move since the list build (the skin rule's scan); before the
// corrector, the body forces (the contact forces are complete by then, so each particle gets its
// forces added in the same order as in a pass of their own); whether the state is finite (the
// stability check's scan), each array where it was last written: the positions after the
// predictor of a scheme whose corrector leaves them (velocity Verlet), where the drift has just
// written them, else after the corrector, with the velocities (at 10^6 particles the positions'
// scan after the corrector read them back from memory: 3.5 % of a step). Each block keeps its
// own entries.
class StepPasses final : public StepBlockHooks {
public:
    StepPasses(const NeighborSearch& search, const std::vector<std::unique_ptr<BodyForce>>& body_forces,
               std::size_t blocks, bool measure_moves, bool positions_final_after_predict,
               std::vector<double>& moves, std::vector<char>& finite)
        : search_(search), body_forces_(body_forces), measure_moves_(measure_moves),
          positions_final_after_predict_(positions_final_after_predict), moves_(moves), finite_(finite) {
        moves_.assign(blocks, 0.0);
        finite_.assign(blocks, 1);
    }
    void set_force_time(double t) { force_time_ = t; }

    void after_predict(ParticleStore& p, std::size_t block, std::size_t begin, std::size_t end) override {
        if (positions_final_after_predict_ && !positions_are_finite(p, begin, end)) finite_[block] = 0;
        if (!measure_moves_) return;
        moves_[block] = nan_keeping_max(moves_[block], search_.largest_move2(p, begin, end));
    }
    void before_correct(ParticleStore& p, std::size_t, std::size_t begin, std::size_t end) override {
        for (const auto& f : body_forces_) f->apply(p, force_time_, begin, end);
    }
    void after_correct(ParticleStore& p, std::size_t block, std::size_t begin, std::size_t end) override {
        const bool finite = velocities_are_finite(p, begin, end) &&
                            (positions_final_after_predict_ || positions_are_finite(p, begin, end));
        if (!finite) finite_[block] = 0;
    }

    // the largest squared move of the owned particles (NaN if one was not a number), if measured
    std::optional<double> largest_move2() const {
        if (!measure_moves_) return std::nullopt;
        return std::accumulate(moves_.begin(), moves_.end(), 0.0, nan_keeping_max);
    }
    bool state_finite() const {
        return std::all_of(finite_.begin(), finite_.end(), [](char f) { return f != 0; });
    }

private:
    const NeighborSearch& search_;
    const std::vector<std::unique_ptr<BodyForce>>& body_forces_;
    bool measure_moves_;
    bool positions_final_after_predict_;
    double force_time_ = 0;
    std::vector<double>& moves_;
    std::vector<char>& finite_;
};

}  // namespace demmat
