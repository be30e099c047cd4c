#pragma once
// Per-particle forces from the surrounding media (section 2.3): gravity, and any further field
// a run adds. Applied once per force evaluation after the contact forces, on the owned
// particles, block by block (a virtual call per block, not per particle): in a step, within the
// integrator's corrector pass, so each particle's forces are added in the same order either way.
#include <cstddef>
#include <memory>
#include <unordered_map>
#include <vector>

#include "demmat/core/vec3.hpp"
#include "demmat/particles/particles.hpp"

namespace demmat {

class BodyForce {
public:
    virtual ~BodyForce() = default;
    // Adds the force at time t to the owned slots [begin, end); a slot's force depends on that
    // slot alone, so blocks may run on any threads.
    virtual void apply(ParticleStore& p, double t, std::size_t begin, std::size_t end) const = 0;
    // Potential energy of the field, where it has one (for energy balances); 0 otherwise.
    virtual double potential_energy(const ParticleStore&) const { return 0.0; }
};

// F_i += m_i g (eq 31).
class Gravity final : public BodyForce {
public:
    explicit Gravity(const Vec3& g) : g_(g) {}
    void apply(ParticleStore& p, double t, std::size_t begin, std::size_t end) const override;
    double potential_energy(const ParticleStore& p) const override;
    const Vec3& acceleration() const { return g_; }

private:
    Vec3 g_;
};

// Background drag F_i += -c m_i v_i (and T_i += -c I_i w_i): a settling aid that takes kinetic
// energy out of a bed poured under gravity. Not part of the paper's model; active only while
// a run asks for it.
class BackgroundDrag final : public BodyForce {
public:
    explicit BackgroundDrag(double rate) : rate_(rate) {}  // 1/s
    void apply(ParticleStore& p, double t, std::size_t begin, std::size_t end) const override;
    void set_rate(double rate) { rate_ = rate; }
    double rate() const { return rate_; }

private:
    double rate_;
};

// Prescribed forces on chosen particles, by id: F_i += F(id) at every force evaluation, the
// particles not listed getting none (a user's force from Python or a C++ driver; not the
// paper's model). By id, because slots are reordered by the spatial sort. Not part of a
// checkpoint: a driver that resumes sets them again.
class ParticleForces final : public BodyForce {
public:
    // Replaces every force: forces[k] on the particle with id ids[k] (sizes must agree; an id
    // given twice keeps its last force). Throws std::invalid_argument on a size mismatch or a
    // non-finite force.
    void set(const std::vector<ParticleId>& ids, const std::vector<Vec3>& forces);
    void clear() { force_.clear(); }
    std::size_t size() const { return force_.size(); }
    // a lookup per owned particle, cheap beside the contact pass
    void apply(ParticleStore& p, double t, std::size_t begin, std::size_t end) const override;

private:
    std::unordered_map<ParticleId, Vec3> force_;
};

}  // namespace demmat
