// The stage runner and the clock: time from the step count (no drift from summing dt), what is
// left of a run for an ETA, and a stage ended by its kinetic energy ending on the same step
// when the run is restored from a checkpoint written on that step.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "demmat/sim/stage_runner.hpp"
#include "demmat/sim/world.hpp"

#include "memory_state.hpp"
#include "small_worlds.hpp"

using namespace demmat;

namespace {

std::unique_ptr<World> falling_sphere(double dt) {
    WorldConfig c;
    c.dt = dt;
    c.gravity = {0, 0, -9.81};
    c.integrator = IntegratorKind::velocity_verlet;
    auto world = std::make_unique<World>(c);
    MaterialDef m;
    m.name = "grain";
    m.youngs_modulus = 1e7;
    m.poisson_ratio = 0.3;
    m.density = 2500;
    m.gamma_n = 50;
    m.friction = 0.3;
    world->add_material(m);
    ParticleDef p;
    p.radius = 0.005;
    p.position = {0, 0, 0.0049};  // resting on the floor with a small overlap: it settles
    world->add_particle(p);
    world->add_wall(WallDef::plane_through({0, 0, 0}, {0, 0, 1}));
    return world;
}

using test_support::StopAt;

}  // namespace

// t = t0 + n dt since the last change of dt, not a running sum: after 40000 steps of 1e-5 s the
// time is the product (a running sum drifts away from it, which the last check shows).
TEST(Clock, TimeIsComputedFromTheStepCount) {
    auto world = falling_sphere(1e-5);
    double sum = 0;
    for (int k = 0; k < 40000; ++k) {
        world->step();
        sum += 1e-5;
    }
    EXPECT_EQ(world->time(), 40000 * 1e-5);
    world->set_dt(2e-5);
    for (int k = 0; k < 500; ++k) world->step();
    EXPECT_EQ(world->time(), 40000 * 1e-5 + 500 * 2e-5);
    EXPECT_NE(sum, 40000 * 1e-5) << "the running sum no longer drifts: this test shows nothing";
}

// During a stage of fixed duration the steps left are exact; a stage that may end by its
// condition makes them an upper bound ("at most"); once it has ended early, only the later
// stages count.
TEST(StageRunner, RemainingStepsForTheEta) {
    auto world = falling_sphere(1e-5);
    StageSpec settle, press;
    settle.name = "settle";
    settle.duration = 0.5;  // at most 50000 steps
    settle.kinetic_energy_below = 1e-9;
    settle.min_duration = 0.001;
    press.name = "press";
    press.duration = 0.002;
    press.dt = 2e-5;  // 100 steps at its own dt
    StageRunner runner(*world, {settle, press}, 1e-5);
    EXPECT_EQ(runner.remaining().steps, 50000u + 100u);
    EXPECT_TRUE(runner.remaining().at_most);

    struct Watch final : StageObserver {
        const StageRunner* runner = nullptr;
        std::vector<StageRunner::Remaining> in_press;
        bool after_step(World&, std::size_t index, const StageSpec&) override {
            if (index == 1) in_press.push_back(runner->remaining());
            return true;
        }
    } watch;
    watch.runner = &runner;
    const auto records = runner.run(watch);
    ASSERT_EQ(records.size(), 2u);
    ASSERT_NE(records[0].reason, "duration") << "the settling stage should end by its kinetic energy";
    ASSERT_EQ(watch.in_press.size(), 100u);
    EXPECT_EQ(watch.in_press.front().steps, 99u);
    EXPECT_FALSE(watch.in_press.front().at_most);
    EXPECT_EQ(watch.in_press.back().steps, 0u);
}

// A run stopped on the very step at which its stage ends by the kinetic energy condition,
// saved and restored into a fresh world, ends that stage at once, as the uninterrupted run
// does, and goes on identically.
TEST(StageRunner, StageEndedByKineticEnergyEndsOnTheSameStepAfterARestore) {
    StageSpec settle, hold;
    settle.name = "settle";
    settle.duration = 0.5;
    settle.kinetic_energy_below = 1e-9;
    hold.name = "hold";
    hold.duration = 0.001;

    auto reference = falling_sphere(1e-5);
    StageRunner full(*reference, {settle, hold}, 1e-5);
    StageObserver none;
    const auto expected = full.run(none);
    ASSERT_EQ(expected.size(), 2u);
    ASSERT_NE(expected[0].reason, "duration");
    const std::uint64_t end = expected[0].steps;

    auto first = falling_sphere(1e-5);
    StageRunner stopped(*first, {settle, hold}, 1e-5);
    StopAt stop(end);
    stopped.run(stop);
    ASSERT_EQ(first->step_count(), end);
    const auto bytes = test_support::written_bytes([&](BinaryWriter& out) {
        first->save_state(out);
        stopped.save_state(out);
    });

    auto second = falling_sphere(1e-5);
    StageRunner resumed(*second, {settle, hold}, 1e-5);
    BinaryReader in = test_support::bytes_reader(bytes);
    second->load_state(in);
    resumed.restore(in);
    const auto got = resumed.run(none);
    ASSERT_EQ(got.size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) {
        EXPECT_EQ(got[k].steps, expected[k].steps) << got[k].name;
        EXPECT_EQ(got[k].reason, expected[k].reason);
        EXPECT_EQ(got[k].start, expected[k].start);
        EXPECT_EQ(got[k].end, expected[k].end);
    }
    EXPECT_EQ(second->step_count(), reference->step_count());
    EXPECT_EQ(second->particles().position[0].z, reference->particles().position[0].z);
}

// place_on_bed lowers a tool until it is `gap` above the first particle it would touch: a flat
// plate over spheres of different heights (the bisection used before refused a plate, whose
// clearance grows again once it passes the bed's bottom) and a V whose tip meets the bed first.
TEST(StageRunner, PlaceOnBedStopsTheToolGapAboveTheFirstParticleItMeets) {
    const double gap = 1e-3;
    const auto lowest_clearance = [](const World& w, std::size_t first_wall) {
        double c = 1e300;
        for (std::size_t k = first_wall; k < w.walls().size(); ++k)
            for (std::size_t i = 0; i < w.particles().size(); ++i)
                c = std::min(c, w.walls()[k].proximity(w.particles().position[i]).distance - w.particles().radius[i]);
        return c;
    };
    for (const bool vee : {false, true}) {
        SCOPED_TRACE(vee ? "V-shaped tool" : "flat plate");
        auto world = falling_sphere(1e-5);
        for (const double x : {0.012, 0.024}) {  // two more spheres, the middle one the highest
            ParticleDef p;
            p.radius = 0.005;
            p.position = {x, 0, x == 0.012 ? 0.012 : 0.0049};
            world->add_particle(p);
        }
        // the plate spans all three spheres; the V's tip is at x = 0.018, between the two
        // highest, each flank 30 mm long at 45 degrees
        WallDef a = vee ? WallDef::rectangle({-0.002, 0, 0.07}, {-0.02, 0, 0.02}, {0, 0.01, 0})
                        : WallDef::rectangle({0.012, 0, 0.05}, {0.03, 0, 0}, {0, 0.01, 0});
        a.name = "tool";
        world->add_wall(a);
        if (vee) {
            WallDef b = WallDef::rectangle({0.038, 0, 0.07}, {0.02, 0, 0.02}, {0, 0.01, 0});
            b.name = "tool";
            world->add_wall(b);
        }
        StageSpec place;
        place.name = "place";
        place.duration = 0;  // placed, not stepped
        place.place_on_bed = {"tool"};
        place.place_gap = gap;
        StageRunner runner(*world, {place}, 1e-5);
        StageObserver none;
        ASSERT_NO_THROW(runner.run(none));
        EXPECT_NEAR(lowest_clearance(*world, 1), gap, 1e-9);
    }
}
