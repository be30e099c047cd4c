#pragma once
// One stage of a run: what it changes (time step, settling aids, wall motions, tool placement)
// and when it ends. A run is a sequence of them (for example: settle under gravity, then drive
// the keel down).
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "demmat/core/vec3.hpp"
#include "demmat/geometry/wall.hpp"
#include "demmat/sim/inserter.hpp"

namespace demmat {

// What a stage changes and when it ends.
struct StageSpec {
    std::string name;
    double duration = 0;                        // s; 0 = until another condition
    std::optional<double> kinetic_energy_below;  // J: stop once the kinetic energy is below it ...
    double min_duration = 0;                    // ... but not before this (s)
    std::optional<double> dt;                   // s; else the run's dt
    double drag = 0;                            // background drag, 1/s
    std::optional<double> stiffness_cap;        // Pa: contacts use at most this E during the stage
    std::optional<double> stiffness_cap_G;      // Pa: and at most this G (default: G scaled as E)
    bool stiffness_ramp = false;                // stiffness grows log-linearly to the full value over the stage
    // walls whose motion the stage replaces (others follow their own), with times counted from
    // the stage's start: the motion's start, stop and profile origin are shifted by it
    std::map<std::string, WallMotion> wall_motion;
    std::vector<std::string> place_on_bed;      // walls lowered onto the bed at the stage start ...
    double place_gap = 0;                       // ... leaving this gap (m) above the highest particle
    std::optional<double> output_interval;      // s; VTK frames
    std::optional<bool> frame_at_end;           // a frame after the stage's last step (else output.frame_at_stage_end)
    std::vector<InsertSpec> insert;             // particles poured during the stage (sim/inserter.hpp)
};

}  // namespace demmat
