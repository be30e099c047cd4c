#pragma once
// Runs a sequence of stages on a world: each stage sets its time step, settling aids (drag,
// stiffness cap or ramp) and wall motions, optionally lowers tools onto the bed, then steps
// until its duration is reached or its stop condition (kinetic energy below a threshold,
// checked every 50 steps after min_duration) holds. An observer sees every step, so outputs
// and progress live outside the engine.
//
// Restarts: whether a stage ends is decided before each step from the stage's step count and
// the world's state alone, never from something remembered between steps. A checkpoint written
// after any step (the last step of a stage included) therefore holds everything the decision
// needs, and a resumed run ends the stage on the same step as an uninterrupted one.
//
// Insertion: the current stage's inserters (sim/inserter.hpp) place what is due just before each
// step, from the stage's step count; their state (random engines, counts) is part of save_state.
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "demmat/core/binary_io.hpp"
#include "demmat/sim/inserter.hpp"
#include "demmat/sim/stage.hpp"
#include "demmat/sim/world.hpp"

namespace demmat {

struct StageRecord {
    std::string name;
    double start = 0, end = 0;
    std::uint64_t steps = 0;
    double wall_seconds = 0;  // wall-clock time the stage took
    std::string reason;  // "duration", "kinetic energy below ..." or "stopped"
};

class StageObserver {
public:
    virtual ~StageObserver() = default;
    virtual void stage_begin(const World&, std::size_t /*index*/, const StageSpec&) {}
    // Returns false to stop the run (a signal, for example).
    virtual bool after_step(World&, std::size_t /*index*/, const StageSpec&) { return true; }
    virtual void stage_end(const World&, const StageRecord&) {}
};

class StageRunner {
public:
    // base_dt: the run's time step, for stages that do not set their own.
    StageRunner(World& world, std::vector<StageSpec> stages, double base_dt);

    // Runs every stage; returns what each did. SimulationUnstable propagates.
    std::vector<StageRecord> run(StageObserver& observer);

    // Where the run is, for checkpoints; restore() before run() continues from there (the
    // world restored from the same checkpoint) without redoing the current stage's set-up.
    void save_state(BinaryWriter& out) const;
    void restore(BinaryReader& in);
    const std::vector<StageRecord>& records() const { return records_; }

    // What is left of the run, for an ETA: the steps of the current stage (from its step count)
    // and of the stages after it, each at its own dt. at_most: one of them may end earlier by its
    // stop condition, so the count is an upper bound.
    struct Remaining {
        std::uint64_t steps = 0;
        bool at_most = false;
    };
    Remaining remaining() const;

private:
    void begin(const StageSpec& st);
    void place_on_bed(const StageSpec& st);
    void make_inserters();  // the current stage's, at their start
    void insert_due();      // before a step
    struct Scale {
        double e = 1, g = 1;
    };
    Scale target_scale(const StageSpec& st) const;
    std::optional<std::string> end_reason(const StageSpec& st, std::uint64_t steps, std::uint64_t min_steps) const;
    double current_stage_wall_seconds() const;

    World& world_;
    std::vector<StageSpec> stages_;
    double base_dt_;
    double max_youngs_modulus_ = 0, max_shear_modulus_ = 0;
    Scale ramp_from_, ramp_to_;
    std::size_t stage_ = 0;            // the stage running
    std::uint64_t stage_steps_ = 0;    // steps done in it
    double stage_start_ = 0;           // simulated time at which it began
    double stage_wall_before_ = 0;     // wall time it took before a restart
    std::chrono::steady_clock::time_point stage_started_;  // wall clock when this process took it up
    bool resumed_ = false;
    std::vector<StageRecord> records_;  // finished stages
    std::vector<Inserter> inserters_;   // the current stage's
};

}  // namespace demmat
