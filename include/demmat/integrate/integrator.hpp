#pragma once
// The three time integrators share one interface. A step is
//   begin_step  (predict / drift)  ->  forces at t + force_time_fraction() dt  ->  end_step
// and the world calls nothing else, so a scheme is one file. Translation (eq 29) and rotation
// (eq 30) are integrated by the same scheme. Only slots [0, owned) are integrated.
#include <memory>
#include <string>

#include "demmat/core/parallel.hpp"
#include "demmat/particles/particles.hpp"

namespace demmat {

enum class IntegratorKind { gear5, velocity_verlet, taylor };


IntegratorKind parse_integrator(const std::string& name);  // throws std::invalid_argument
std::string to_string(IntegratorKind kind);

// What the world does to the particles during the integrator's passes, chunk by chunk while a
// chunk's data are in the cache, instead of in passes of its own (docs/performance.md, "Fused
// passes"): [begin, end) is a chunk of the block numbered `block` of block_count(threads,
// owned), whose chunks come in slot order on the block's own thread; a hook writes only the
// chunk's particles and its block's results.
class StepBlockHooks {
public:
    virtual void after_predict(ParticleStore&, std::size_t /*block*/, std::size_t /*begin*/, std::size_t /*end*/) {}
    virtual void before_correct(ParticleStore&, std::size_t /*block*/, std::size_t /*begin*/, std::size_t /*end*/) {}
    virtual void after_correct(ParticleStore&, std::size_t /*block*/, std::size_t /*begin*/, std::size_t /*end*/) {}

protected:
    ~StepBlockHooks() = default;
};

class Integrator {
public:
    virtual ~Integrator() = default;
    virtual IntegratorKind kind() const = 0;
    // Allocates what the scheme carries per particle (Gear's derivatives).
    virtual void prepare(ParticleStore&) const {}
    // Predicts (drifts) every owned particle, chunk by chunk, each chunk then given to
    // hooks->after_predict.
    void begin_step(ParticleStore& p, double dt, StepBlockHooks* hooks = nullptr) const;
    // p.force and p.torque hold the forces evaluated after begin_step. Chunk by chunk:
    // hooks->before_correct (which may still add forces), the correction, hooks->after_correct.
    void end_step(ParticleStore& p, double dt, StepBlockHooks* hooks = nullptr) const;
    // Forces are evaluated at time t + fraction * dt (1: at the predicted/drifted state).
    virtual double force_time_fraction() const = 0;
    // Whether the scheme needs accelerations at the initial state before its first step.
    virtual bool needs_initial_forces() const = 0;
    // Whether end_step writes positions (false: begin_step leaves them as the step ends them).
    virtual bool corrects_positions() const { return true; }
    // Keeps the carried state consistent when dt changes between stages.
    virtual void change_time_step(ParticleStore&, double /*old_dt*/, double /*new_dt*/) const {}

    // OpenMP threads of the per-particle loops (each particle is independent there).
    void set_threads(int threads) { threads_ = threads; }
    int threads() const { return threads_; }

protected:
    // The scheme itself, on slots [begin, end): each particle's update reads and writes only
    // that particle, so blocks may run on any threads in any order.
    virtual void predict(ParticleStore& p, double dt, std::size_t begin, std::size_t end) const = 0;
    virtual void correct(ParticleStore& p, double dt, std::size_t begin, std::size_t end) const = 0;
    // false for a scheme whose predict does nothing (Taylor): begin_step then has no pass to
    // make unless a hook asks for one
    virtual bool predicts() const { return true; }

    int threads_ = 1;
};

std::unique_ptr<Integrator> make_integrator(IntegratorKind kind);

// a = F / m and alpha = T / I for the owned particles, or for slots [begin, end).
void update_accelerations(ParticleStore& p, int threads = 1);
void update_accelerations(ParticleStore& p, std::size_t begin, std::size_t end);

}  // namespace demmat
