#pragma once
// A scenario: everything a run needs, read from a TOML file (docs/scenario.md lists every key
// with its unit, default and range). Reading validates all of it, so a run that starts has a
// usable world and never stops half-way on bad input.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "demmat/geometry/wall.hpp"
#include "demmat/io/particle_sources.hpp"
#include "demmat/io/scenario_error.hpp"
#include "demmat/sim/stage.hpp"
#include "demmat/sim/world.hpp"

namespace demmat::io {

struct OutputSpec {
    double vtk_interval = 0;      // s; 0 = only the first and last frames
    double series_interval = 0;   // s; 0 = every 100 steps
    bool contacts = false;        // write the contact network
    bool energy_budget = false;   // series.csv: the energy budget's columns (docs/models.md)
    bool frame_at_stage_end = false;  // a frame after each stage's last step (a stage may say otherwise)
    std::vector<ParticleId> track;
    std::map<std::string, std::vector<std::string>> wall_groups;  // summed force of several walls
    // [output.counters.NAME]: particles crossing a plane, net along its normal (count and mass)
    struct PlaneCounter {
        std::string name;
        Vec3 point, normal;  // normal: unit
    };
    std::vector<PlaneCounter> counters;
};

struct Scenario {
    std::string file;
    WorldConfig world;
    double impact_speed = 1.0;           // m/s, for the collision time
    std::optional<double> dt_fraction;   // dt = T_c / dt_fraction when set
    std::uint64_t seed = 1;
    std::vector<MaterialDef> materials;
    // The bed's definitions, ids given. A distributed run's ranks each keep a share of them (every
    // size-th from the rank-th; World sends them to their owners at the first step), so that no
    // rank ever holds the whole bed; one process keeps all.
    std::vector<ParticleDef> particles;
    std::vector<bool> overlap_allowed;  // per particle: from an entry with allow_overlap = true
    std::size_t bed_size = 0;           // the whole bed's, over every rank's share
    std::vector<std::pair<ParticleId, ParticleId>> bed_ids;  // the whole bed's ids: sorted disjoint [first, last]
    std::vector<WallDef> walls;
    std::vector<StageSpec> stages;
    OutputSpec output;
    // every setting as used, defaults included, as TOML text (run.json records it; its hash
    // ties a checkpoint to the scenario)
    std::string resolved;
};

// The largest scenario file read (64 MiB): a scenario is settings and a few lists; beds of
// particles come from CSV files. Bounds what a wrong file name (a log, a data dump) can cost.
inline constexpr std::uintmax_t kMaxScenarioBytes = std::uintmax_t{64} << 20;

// Reads and validates a scenario file, with "key=value" overrides applied first. The file must
// be a regular file of at most kMaxScenarioBytes (a FIFO or device is refused unopened).
// Throws ScenarioError (file, line, key, what was expected).
// Under mpirun (comm over several ranks) every rank reads the file and keeps its share of the
// bed; the checks that see only a share agree over the ranks, so all throw the same error.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {},
                       const Comm& comm = {});
Scenario parse_scenario(std::string_view text, const std::string& name, const std::vector<std::string>& overrides = {},
                        const GenerationLimits& limits = {}, const Comm& comm = {});

// Builds the world a scenario describes (its dt resolved, T_c checks done by the caller), with
// s.world.comm: collective when that is distributed.
std::unique_ptr<World> build_world(const Scenario& s);

}  // namespace demmat::io
