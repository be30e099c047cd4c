#pragma once
// Small worlds and pieces of scenario text that several tests build alike.
#include <cstdint>
#include <memory>

#include "demmat/sim/stage_runner.hpp"
#include "demmat/sim/world.hpp"

namespace test_support {

// A box [0, lx] x [0, ly] open at the top, with nothing in it: a floor at z = 0 and four side
// walls (planes), of material "grain" (E = 1e7 Pa, density 2500 kg/m^3, gamma_n = 100 1/s,
// mu = 0.3). The world's dt, gravity and Comm are config's.
inline std::unique_ptr<demmat::World> open_box(const demmat::WorldConfig& config, double lx, double ly) {
    using demmat::WallDef;
    auto world = std::make_unique<demmat::World>(config);
    demmat::MaterialDef m;
    m.name = "grain";
    m.youngs_modulus = 1e7;
    m.density = 2500;
    m.gamma_n = 100;
    m.friction = 0.3;
    world->add_material(m);
    world->add_wall(WallDef::plane_through({0, 0, 0}, {0, 0, 1}));
    world->add_wall(WallDef::plane_through({0, 0, 0}, {1, 0, 0}));
    world->add_wall(WallDef::plane_through({lx, 0, 0}, {-1, 0, 0}));
    world->add_wall(WallDef::plane_through({0, 0, 0}, {0, 1, 0}));
    world->add_wall(WallDef::plane_through({0, ly, 0}, {0, -1, 0}));
    return world;
}

// Records nothing; stops the run after a given step (as a signal would).
class StopAt final : public demmat::StageObserver {
public:
    explicit StopAt(std::uint64_t step) : step_(step) {}
    bool after_step(demmat::World& world, std::size_t, const demmat::StageSpec&) override {
        return world.step_count() != step_;
    }

private:
    std::uint64_t step_;
};

// The glass of the scenario-text tests, a [materials.glass] table.
inline constexpr const char* kGlass = R"(
[materials.glass]
E = 1e7
nu = 0.3
gamma_n = 100.0
gamma_t = 50.0
mu = 0.5
density = 2500.0
)";

}  // namespace test_support
