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

class Integrator {
public:
    virtual ~Integrator() = default;
    virtual IntegratorKind kind() const = 0;
    // Allocates what the scheme carries per particle (Gear's derivatives).
    virtual void prepare(ParticleStore&) const {}
    virtual void begin_step(ParticleStore& p, double dt) const = 0;
    // p.force and p.torque hold the forces evaluated after begin_step.
    virtual void end_step(ParticleStore& p, double dt) const = 0;
    // Forces are evaluated at time t + fraction * dt (1: at the predicted/drifted state).
    virtual double force_time_fraction() const = 0;
    // Whether the scheme needs accelerations at the initial state before its first step.
    virtual bool needs_initial_forces() const = 0;
    // Keeps the carried state consistent when dt changes between stages.
    virtual void change_time_step(ParticleStore&, double /*old_dt*/, double /*new_dt*/) const {}

    // OpenMP threads of the per-particle loops (each particle is independent there).
    void set_threads(int threads) { threads_ = threads; }
    int threads() const { return threads_; }

protected:
    int threads_ = 1;
};

std::unique_ptr<Integrator> make_integrator(IntegratorKind kind);

// a = F / m and alpha = T / I for the owned particles.
void update_accelerations(ParticleStore& p, int threads = 1);

}  // namespace demmat
