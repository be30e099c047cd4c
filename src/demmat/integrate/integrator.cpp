#include "demmat/integrate/integrator.hpp"

#include <algorithm>
#include <stdexcept>

#include "demmat/integrate/gear5.hpp"
#include "demmat/integrate/taylor.hpp"
#include "demmat/integrate/velocity_verlet.hpp"

namespace demmat {

IntegratorKind parse_integrator(const std::string& name) {
    if (name == "gear5" || name == "gear") return IntegratorKind::gear5;
    if (name == "verlet" || name == "velocity_verlet") return IntegratorKind::velocity_verlet;
    if (name == "taylor") return IntegratorKind::taylor;
    throw std::invalid_argument("unknown integrator '" + name + "' (expected 'gear5', 'verlet' or 'taylor')");
}

std::string to_string(IntegratorKind kind) {
    switch (kind) {
        case IntegratorKind::gear5: return "gear5";
        case IntegratorKind::velocity_verlet: return "verlet";
        case IntegratorKind::taylor: return "taylor";
    }
    return "?";
}

std::unique_ptr<Integrator> make_integrator(IntegratorKind kind) {
    switch (kind) {
        case IntegratorKind::gear5: return std::make_unique<Gear5>();
        case IntegratorKind::velocity_verlet: return std::make_unique<VelocityVerlet>();
        case IntegratorKind::taylor: return std::make_unique<Taylor>();
    }
    throw std::invalid_argument("unknown integrator kind");
}

namespace {

// A block is walked in chunks of this many particles, each chunk given to the hooks right after
// the scheme, while its data are still in the core's L2 cache: a block is half the particles,
// some 1.2 MB per array of vectors at 10^5, so hooks called per block read them back from L3.
constexpr std::size_t kHookChunk = 512;

template <class Fn>
void for_each_chunk(std::size_t begin, std::size_t end, Fn&& fn) {
    for (std::size_t first = begin; first < end; first += kHookChunk) fn(first, std::min(end, first + kHookChunk));
}

// The hooks of a step that asks for none: they do nothing.
struct NoHooks final : StepBlockHooks {};

}  // namespace

void Integrator::begin_step(ParticleStore& p, double dt, StepBlockHooks* hooks) const {
    if (!hooks && !predicts()) return;  // no pass to make
    NoHooks none;
    StepBlockHooks& h = hooks ? *hooks : none;
    for_each_numbered_block(threads_, p.owned, [&](std::size_t block, std::size_t begin, std::size_t end) {
        for_each_chunk(begin, end, [&](std::size_t first, std::size_t last) {
            predict(p, dt, first, last);
            h.after_predict(p, block, first, last);
        });
    });
}

void Integrator::end_step(ParticleStore& p, double dt, StepBlockHooks* hooks) const {
    NoHooks none;
    StepBlockHooks& h = hooks ? *hooks : none;
    for_each_numbered_block(threads_, p.owned, [&](std::size_t block, std::size_t begin, std::size_t end) {
        for_each_chunk(begin, end, [&](std::size_t first, std::size_t last) {
            h.before_correct(p, block, first, last);
            correct(p, dt, first, last);
            h.after_correct(p, block, first, last);
        });
    });
}

void update_accelerations(ParticleStore& p, int threads) {
    for_each_block(threads, p.owned, [&](std::size_t begin, std::size_t end) { update_accelerations(p, begin, end); });
}

void update_accelerations(ParticleStore& p, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
        p.acceleration[i] = p.force[i] * p.inv_mass[i];
        p.angular_acceleration[i] = p.torque[i] * p.inv_inertia[i];
    }
}

}  // namespace demmat
