#include "demmat/sim/stage_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <optional>

#include "demmat/sim/observables.hpp"

namespace demmat {

StageRunner::StageRunner(World& world, std::vector<StageSpec> stages, double base_dt)
    : world_(world), stages_(std::move(stages)), base_dt_(base_dt) {
    for (int m = 0; m < world.materials().size(); ++m) {
        max_youngs_modulus_ = std::max(max_youngs_modulus_, world.materials()[m].def.youngs_modulus);
        max_shear_modulus_ = std::max(max_shear_modulus_, world.materials()[m].shear_modulus);
    }
}

StageRunner::Remaining StageRunner::remaining() const {
    Remaining r;
    for (std::size_t k = stage_; k < stages_.size(); ++k) {
        const auto& st = stages_[k];
        const double dt = k == stage_ ? world_.dt() : st.dt.value_or(base_dt_);
        auto steps = static_cast<std::uint64_t>(std::llround(st.duration / dt));
        if (k == stage_) steps -= std::min(steps, stage_steps_);
        r.steps += steps;
        r.at_most = r.at_most || st.kinetic_energy_below.has_value();
    }
    return r;
}

StageRunner::Scale StageRunner::target_scale(const StageSpec& st) const {
    if (!st.stiffness_cap) return {};
    const double e = std::min(1.0, *st.stiffness_cap / max_youngs_modulus_);
    return {e, st.stiffness_cap_G ? std::min(1.0, *st.stiffness_cap_G / max_shear_modulus_) : e};
}

void StageRunner::place_on_bed(const StageSpec& st) {
    const Vec3 g = world_.config().gravity;
    const Vec3 up = norm2(g) > 0 ? -g / norm(g) : Vec3{0, 0, 1};
    std::vector<std::size_t> tool;
    for (std::size_t w = 0; w < world_.walls().size(); ++w) {
        const std::string& name = world_.walls()[w].name();
        for (const auto& n : st.place_on_bed)
            if (name == n || name.rfind(n + "#", 0) == 0) tool.push_back(w);
    }
    // the owned particles (ghosts are copies); distributed, each extreme over all ranks
    const auto& p = world_.particles();
    const Comm& comm = world_.comm();
    if (tool.empty() || world_.particle_count() == 0) return;
    // The smallest gap between the tool and any particle surface if the tool were moved down by s.
    const auto clearance = [&](double s) {
        double c = std::numeric_limits<double>::infinity();
        for (std::size_t w : tool) {
            world_.wall(w).translate(-s * up);
            for (std::size_t i = 0; i < p.owned; ++i)
                c = std::min(c, world_.walls()[w].proximity(p.position[i]).distance - p.radius[i]);
            world_.wall(w).translate(s * up);
        }
        return comm.min(c);
    };
    double highest_top = -std::numeric_limits<double>::infinity(), lowest_bottom = std::numeric_limits<double>::infinity();
    double rmin = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < p.owned; ++i) {
        highest_top = std::max(highest_top, dot(p.position[i], up) + p.radius[i]);
        lowest_bottom = std::min(lowest_bottom, dot(p.position[i], up) - p.radius[i]);
        rmin = std::min(rmin, p.radius[i]);
    }
    highest_top = comm.max(highest_top);
    lowest_bottom = comm.min(lowest_bottom);
    rmin = comm.min(rmin);
    double lowest_tool = std::numeric_limits<double>::infinity(), highest_tool = -lowest_tool;
    for (std::size_t w : tool)
        for (std::size_t k = 0; k < world_.walls()[w].vertex_count(); ++k) {
            lowest_tool = std::min(lowest_tool, dot(world_.walls()[w].vertex(k), up));
            highest_tool = std::max(highest_tool, dot(world_.walls()[w].vertex(k), up));
        }
    if (!std::isfinite(lowest_tool)) return;  // an unbounded tool cannot be placed
    // Start clear: the tool's lowest point `gap` above the highest particle top at least (moved
    // up if it starts lower). The clearance changes by at most |ds| when the tool moves by ds (a
    // distance is 1-Lipschitz), so stepping down by clearance - gap never passes the first s at
    // which it equals gap ("sphere tracing"): the tool stops `gap` above the first particle it
    // would touch, whatever its shape (the tip of a keel; a flat plate, over the highest grain
    // beneath it). A bisection on the clearance, used before, assumed it shrinks steadily as the
    // tool goes down; a plate that passes the bed's bottom is clear again, and was refused.
    double s = std::min(0.0, lowest_tool - highest_top - st.place_gap);
    const double through = highest_tool - lowest_bottom;  // beyond it the tool is below every particle
    const double tolerance = 1e-9 * rmin;
    for (int k = 0; k < 10000; ++k) {
        const double step = clearance(s) - st.place_gap;
        if (step <= tolerance) break;
        s += step;
        if (s > through)
            throw std::runtime_error(fmt::format("stage '{}': place_on_bed: lowering the walls through the whole bed "
                                                 "never brings them near a particle (is the tool over the bed?)",
                                                 st.name));
    }
    const double s_lo = s;
    for (std::size_t w : tool) world_.wall(w).translate(-s_lo * up);
    world_.state_changed();
}

void StageRunner::begin(const StageSpec& st) {
    world_.set_dt(st.dt.value_or(base_dt_));
    world_.set_drag(st.drag);
    const Scale target = target_scale(st);
    ramp_from_ = st.stiffness_ramp ? Scale{world_.stiffness_scale(), world_.shear_stiffness_scale()} : target;
    ramp_to_ = target;
    world_.set_stiffness_scale(ramp_from_.e, ramp_from_.g);
    const double t = world_.time();
    for (std::size_t w = 0; w < world_.walls().size(); ++w) {
        Wall& wall = world_.wall(w);
        const std::string base = wall.name().substr(0, wall.name().find('#'));
        const auto it = st.wall_motion.find(base);
        WallMotion m = wall.def().motion;
        if (it != st.wall_motion.end()) {
            m = it->second;
            m.start += t;
            m.stop += t;
            m.origin += t;
        }
        wall.set_motion(m, t);
    }
    if (!st.place_on_bed.empty()) place_on_bed(st);
    world_.state_changed();
}

void StageRunner::make_inserters() {
    inserters_.clear();
    const auto& specs = stages_[stage_].insert;
    for (std::size_t k = 0; k < specs.size(); ++k) inserters_.emplace_back(specs[k], stage_, k);
}

void StageRunner::insert_due() {
    std::uint64_t shortfall = 0;
    for (auto& ins : inserters_) {
        ins.before_step(world_, stage_steps_);
        shortfall += ins.shortfall();
    }
    world_.set_insertion_shortfall(shortfall);
}

// Why the current stage ends now, or nothing. A pure function of the stage's step count and the
// world's state, checked before every step rather than after one: a run restored from a
// checkpoint written on a stage's last step sees the same state and ends the stage there too.
std::optional<std::string> StageRunner::end_reason(const StageSpec& st, std::uint64_t steps,
                                                   std::uint64_t min_steps) const {
    if (st.kinetic_energy_below && stage_steps_ > 0 && stage_steps_ >= min_steps && stage_steps_ % 50 == 0) {
        const double ke = observe(world_).kinetic;  // over every rank
        if (ke < *st.kinetic_energy_below)
            return fmt::format("kinetic energy {:.3g} J below {:.3g} J", ke, *st.kinetic_energy_below);
    }
    if (stage_steps_ >= steps) return std::string("duration");
    return std::nullopt;
}

std::vector<StageRecord> StageRunner::run(StageObserver& observer) {
    for (; stage_ < stages_.size(); ++stage_) {
        const auto& st = stages_[stage_];
        if (!resumed_) {
            begin(st);
            stage_steps_ = 0;
            stage_wall_before_ = 0;
            stage_start_ = world_.time();
            make_inserters();
        }
        observer.stage_begin(world_, stage_, st);
        resumed_ = false;
        stage_started_ = std::chrono::steady_clock::now();
        StageRecord rec{st.name, stage_start_, world_.time(), 0, 0.0, "duration"};
        const double dt = world_.dt();
        const auto steps = static_cast<std::uint64_t>(std::llround(st.duration / dt));
        const auto min_steps = static_cast<std::uint64_t>(std::llround(st.min_duration / dt));
        bool stopped = false;
        for (;;) {
            if (auto reason = end_reason(st, steps, min_steps)) {
                rec.reason = std::move(*reason);
                break;
            }
            if (st.stiffness_ramp) {
                const double f = static_cast<double>(stage_steps_) / static_cast<double>(steps);
                world_.set_stiffness_scale(ramp_from_.e * std::pow(ramp_to_.e / ramp_from_.e, f),
                                           ramp_from_.g * std::pow(ramp_to_.g / ramp_from_.g, f));
            }
            if (!inserters_.empty()) insert_due();
            world_.step();
            ++stage_steps_;
            if (!observer.after_step(world_, stage_, st)) {
                rec.reason = "stopped";
                stopped = true;
                break;
            }
        }
        if (!stopped && st.stiffness_ramp) world_.set_stiffness_scale(ramp_to_.e, ramp_to_.g);
        if (!stopped && !inserters_.empty()) {
            // a pour that could not place all it was due says so in the stage's outcome (run.json)
            std::uint64_t due_left = 0;
            for (const auto& ins : inserters_) due_left += ins.shortfall();
            if (due_left > 0) rec.reason += fmt::format("; insertion {} particles short (region full)", due_left);
            inserters_.clear();
            world_.set_insertion_shortfall(0);
        }
        rec.steps = stage_steps_;
        rec.end = world_.time();
        rec.wall_seconds = stage_wall_before_ + current_stage_wall_seconds();
        if (stopped) {
            observer.stage_end(world_, rec);
            auto all = records_;
            all.push_back(rec);
            return all;
        }
        records_.push_back(rec);
        observer.stage_end(world_, rec);
    }
    return records_;
}

double StageRunner::current_stage_wall_seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_started_).count();
}

void StageRunner::save_state(BinaryWriter& out) const {
    out.put<std::uint64_t>(stage_);
    out.put(stage_steps_);
    out.put(stage_start_);
    out.put(stage_wall_before_ + current_stage_wall_seconds());
    out.put(ramp_from_);
    out.put(ramp_to_);
    out.put<std::uint64_t>(records_.size());
    for (const auto& r : records_) {
        out.put_string(r.name);
        out.put(r.start);
        out.put(r.end);
        out.put(r.steps);
        out.put(r.wall_seconds);
        out.put_string(r.reason);
    }
    out.put<std::uint64_t>(inserters_.size());
    for (const auto& ins : inserters_) ins.save_state(out);
}

void StageRunner::restore(BinaryReader& in) {
    stage_ = static_cast<std::size_t>(in.get<std::uint64_t>());
    stage_steps_ = in.get<std::uint64_t>();
    stage_start_ = in.get<double>();
    stage_wall_before_ = in.get<double>();
    ramp_from_ = in.get<Scale>();
    ramp_to_ = in.get<Scale>();
    records_.resize(static_cast<std::size_t>(in.get<std::uint64_t>()));
    for (auto& r : records_) {
        r.name = in.get_string();
        r.start = in.get<double>();
        r.end = in.get<double>();
        r.steps = in.get<std::uint64_t>();
        r.wall_seconds = in.get<double>();
        r.reason = in.get_string();
    }
    if (stage_ >= stages_.size()) throw std::runtime_error("checkpoint: the run had already finished every stage");
    make_inserters();
    if (in.get<std::uint64_t>() != inserters_.size())
        throw std::runtime_error("checkpoint: the stage's insertions differ from the scenario's");
    for (auto& ins : inserters_) ins.load_state(in);
    resumed_ = true;
}

}  // namespace demmat
