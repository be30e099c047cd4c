#include "demmat/sim/stage_runner.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

namespace demmat {

StageRunner::StageRunner(World& world, std::vector<StageSpec> stages, double base_dt)
    : world_(world), stages_(std::move(stages)), base_dt_(base_dt) {
    for (int m = 0; m < world.materials().size(); ++m)
        max_youngs_modulus_ = std::max(max_youngs_modulus_, world.materials()[m].def.youngs_modulus);
}

double StageRunner::planned_duration() const {
    double total = 0;
    for (const auto& st : stages_) total += st.duration;
    return total;
}

double StageRunner::full_stiffness_scale_for(const StageSpec& st) const {
    if (!st.stiffness_cap) return 1.0;
    return std::min(1.0, *st.stiffness_cap / max_youngs_modulus_);
}

void StageRunner::place_on_bed(const StageSpec& st) {
    const Vec3 g = world_.config().gravity;
    const Vec3 up = norm2(g) > 0 ? -g / norm(g) : Vec3{0, 0, 1};
    const auto belongs = [&](const Wall& w) {
        for (const auto& name : st.place_on_bed)
            if (w.name() == name || w.name().rfind(name + "#", 0) == 0) return true;
        return false;
    };
    // the tool's lowest point and its horizontal footprint
    double lowest = std::numeric_limits<double>::infinity();
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const auto& w : world_.walls()) {
        if (!belongs(w) || !w.is_bounded()) continue;
        for (std::size_t k = 0; k < w.vertex_count(); ++k) {
            const Vec3 v = w.vertex(k);
            lowest = std::min(lowest, dot(v, up));
            lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
            hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
        }
    }
    if (!std::isfinite(lowest)) return;
    // the highest particle top under the footprint (ignoring the up direction's extent)
    const auto& p = world_.particles();
    double top = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < p.size(); ++i) {
        const Vec3 x = p.position[i];
        const Vec3 horizontal = x - dot(x, up) * up;
        bool under = true;
        for (int a = 0; a < 3 && under; ++a) {
            if (std::abs(up[a]) > 0.5) continue;  // the vertical axis
            under = horizontal[a] >= lo[a] - p.radius[i] && horizontal[a] <= hi[a] + p.radius[i];
        }
        if (under) top = std::max(top, dot(x, up) + p.radius[i]);
    }
    if (!std::isfinite(top)) return;
    const Vec3 shift = (top + st.place_gap - lowest) * up;
    for (std::size_t w = 0; w < world_.walls().size(); ++w)
        if (belongs(world_.walls()[w])) world_.wall(w).translate(shift);
    world_.state_changed();
}

void StageRunner::begin(const StageSpec& st) {
    world_.set_dt(st.dt.value_or(base_dt_));
    world_.set_drag(st.drag);
    const double target = full_stiffness_scale_for(st);
    ramp_from_ = st.stiffness_ramp ? world_.stiffness_scale() : target;
    ramp_to_ = target;
    world_.set_stiffness_scale(ramp_from_);
    const double t = world_.time();
    for (std::size_t w = 0; w < world_.walls().size(); ++w) {
        Wall& wall = world_.wall(w);
        const std::string base = wall.name().substr(0, wall.name().find('#'));
        const auto it = st.wall_velocity.find(base);
        WallMotion m = wall.def().motion;
        if (it != st.wall_velocity.end()) m = WallMotion{it->second, t, std::numeric_limits<double>::infinity()};
        wall.set_motion(m, t);
    }
    if (!st.place_on_bed.empty()) place_on_bed(st);
    world_.state_changed();
}

std::vector<StageRecord> StageRunner::run(StageObserver& observer) {
    std::vector<StageRecord> records;
    for (std::size_t k = 0; k < stages_.size(); ++k) {
        const auto& st = stages_[k];
        begin(st);
        observer.stage_begin(world_, k, st);
        StageRecord rec{st.name, world_.time(), world_.time(), 0, "duration"};
        const double dt = world_.dt();
        const auto steps = static_cast<std::uint64_t>(std::llround(st.duration / dt));
        const auto min_steps = static_cast<std::uint64_t>(std::llround(st.min_duration / dt));
        bool stopped = false;
        for (std::uint64_t s = 0; s < steps; ++s) {
            if (ramp_from_ != ramp_to_)
                world_.set_stiffness_scale(ramp_from_ *
                                           std::pow(ramp_to_ / ramp_from_, static_cast<double>(s) / static_cast<double>(steps)));
            world_.step();
            ++rec.steps;
            if (!observer.after_step(world_, k, st)) {
                rec.reason = "stopped";
                stopped = true;
                break;
            }
            if (st.kinetic_energy_below && rec.steps >= min_steps && rec.steps % 50 == 0) {
                double ke = 0;
                const auto& p = world_.particles();
                for (std::size_t i = 0; i < p.owned; ++i) ke += 0.5 * p.mass[i] * norm2(p.velocity[i]);
                if (ke < *st.kinetic_energy_below) {
                    rec.reason = fmt::format("kinetic energy {:.3g} J below {:.3g} J", ke, *st.kinetic_energy_below);
                    break;
                }
            }
        }
        if (!stopped && ramp_from_ != ramp_to_) world_.set_stiffness_scale(ramp_to_);
        rec.end = world_.time();
        records.push_back(rec);
        observer.stage_end(world_, rec);
        if (stopped) break;
    }
    return records;
}

}  // namespace demmat
