// Insertion during a run (sim/inserter.hpp, a stage's [[stages.insert]]): the count poured by
// time t is floor(rate t), the mass within one particle of mass_rate t; no new particle overlaps
// another or a wall; a full region reports a shortfall instead of hanging; the same seed gives
// the same bits, and a run restored from a checkpoint mid-pour continues bitwise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "demmat/io/scenario.hpp"
#include "demmat/sim/inserter.hpp"
#include "demmat/sim/stage_runner.hpp"
#include "demmat/sim/world.hpp"

#include "memory_state.hpp"
#include "small_worlds.hpp"

using namespace demmat;

namespace {

constexpr double kDt = 1e-5;

// A box 0.1 m wide, open at the top, under gravity, with nothing in it.
std::unique_ptr<World> empty_box(double gravity = -9.81) {
    WorldConfig c;
    c.dt = kDt;
    c.gravity = {0, 0, gravity};
    return test_support::open_box(c, 0.1, 0.1);
}

InsertSpec pour(double count_rate) {
    InsertSpec s;
    s.region_min = {0, 0, 0.05};
    s.region_max = {0.1, 0.1, 0.1};
    s.density = 2500;
    s.radius.kind = RadiusDistribution::Kind::uniform;
    s.radius.min = 0.002;
    s.radius.max = 0.003;
    s.count_rate = count_rate;
    s.velocity = {0, 0, -0.5};
    s.velocity_jitter = 0.1;
    s.seed = 7;
    return s;
}

// Overlap of particle slot i with any other particle or wall (> 0: they overlap).
double worst_overlap(const World& w, std::size_t i) {
    const auto& p = w.particles();
    double worst = -1;
    for (std::size_t j = 0; j < p.size(); ++j)
        if (j != i) worst = std::max(worst, p.radius[i] + p.radius[j] - norm(p.position[i] - p.position[j]));
    for (const auto& wall : w.walls()) worst = std::max(worst, p.radius[i] - wall.proximity(p.position[i]).distance);
    return worst;
}

std::vector<unsigned char> bytes_of(const World& w) {
    return test_support::written_bytes([&](BinaryWriter& out) { w.save_state(out); });
}

class Quiet final : public StageObserver {};

using test_support::StopAt;

}  // namespace

// 5000/s at dt = 1e-5 s: one particle every 20 steps, the first at the end of step 20.
TEST(Inserter, CountByTimeTIsFloorOfRateTimesT) {
    auto world = empty_box();
    Inserter ins(pour(5000), 0, 0);
    for (std::uint64_t n = 0; n < 2000; ++n) {
        ins.before_step(*world, n);
        world->step();
        ASSERT_EQ(world->inserted(), (n + 1) / 20) << "after step " << n;
        ASSERT_EQ(world->particles().size(), (n + 1) / 20);
        ASSERT_EQ(ins.shortfall(), 0u);
    }
    // fresh ids, each once, from 0 up (the spatial sort has moved their slots)
    std::vector<ParticleId> ids = world->particles().id;
    std::sort(ids.begin(), ids.end());
    for (std::size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(ids[i], static_cast<ParticleId>(i));
}

// Particles already there keep their ids; poured ones take ids above the highest so far.
TEST(Inserter, FreshIdsAboveEveryExistingId) {
    auto world = empty_box();
    for (ParticleId id : {5, 41, 2}) {
        ParticleDef d;
        d.id = id;
        d.radius = 0.002;
        d.position = {0.01 + 0.01 * static_cast<double>(id % 7), 0.05, 0.01};
        world->add_particle(d);
    }
    Inserter ins(pour(5000), 0, 0);
    for (std::uint64_t n = 0; n < 400; ++n) {
        ins.before_step(*world, n);
        world->step();
    }
    std::vector<ParticleId> ids = world->particles().id;
    std::sort(ids.begin(), ids.end());
    ASSERT_EQ(ids.size(), 3u + 20u);
    EXPECT_EQ(ids[0], 2);
    EXPECT_EQ(ids[1], 5);
    EXPECT_EQ(ids[2], 41);
    for (std::size_t k = 3; k < ids.size(); ++k) EXPECT_EQ(ids[k], static_cast<ParticleId>(42 + k - 3));
    EXPECT_EQ(world->inserted(), 20u);
}

TEST(Inserter, StopsAtTheTotalCount) {
    auto world = empty_box();
    InsertSpec s = pour(5000);
    s.max_count = 30;
    Inserter ins(s, 0, 0);
    for (std::uint64_t n = 0; n < 2000; ++n) {
        ins.before_step(*world, n);
        world->step();
    }
    EXPECT_EQ(world->inserted(), 30u);
    EXPECT_TRUE(ins.finished());
}

// The mass poured by t is at most mass_rate t and short of it by less than one particle's mass.
TEST(Inserter, MassByTimeTWithinOneParticleOfRateTimesT) {
    auto world = empty_box();
    InsertSpec s = pour(0);
    s.mass_rate = 0.5;  // kg/s: a 2.5 mm grain is 0.16 g, about 3000 grains/s
    Inserter ins(s, 0, 0);
    const double largest = 2500 * 4.0 / 3.0 * M_PI * std::pow(0.003, 3);
    for (std::uint64_t n = 0; n < 2000; ++n) {
        ins.before_step(*world, n);
        world->step();
        const double target = 0.5 * kDt * static_cast<double>(n + 1);
        ASSERT_LE(ins.inserted_mass(), target * (1 + 1e-12)) << "after step " << n;
        ASSERT_GT(ins.inserted_mass(), target - largest) << "after step " << n;
    }
    double sum = 0;
    for (std::size_t i = 0; i < world->particles().size(); ++i) sum += world->particles().mass[i];
    EXPECT_DOUBLE_EQ(sum, ins.inserted_mass());
}

// Particles keep falling into the pile below: each new one is checked against every particle
// and wall in the step it appears.
TEST(Inserter, NewParticlesOverlapNothing) {
    auto world = empty_box();
    InsertSpec s = pour(20000);
    s.region_min = {0, 0, 0.0};  // the region reaches down into the pile
    Inserter ins(s, 0, 0);
    std::size_t checked = 0;
    for (std::uint64_t n = 0; n < 6000; ++n) {
        const std::size_t before = world->particles().size();
        ins.before_step(*world, n);
        for (std::size_t i = before; i < world->particles().size(); ++i) {
            ASSERT_LE(worst_overlap(*world, i), 0.0) << "particle " << world->particles().id[i];
            ++checked;
        }
        world->step();
    }
    EXPECT_GT(checked, 1000u);
}

// A particle poured in elsewhere leaves every contact's history as it was: a sphere sliding on
// the floor and a pair in contact keep their tangential springs (the lists' carry by slot
// covers slots appended after the old ones; it once dropped every history at each insertion).
TEST(Inserter, InsertingKeepsEveryContactsSpring) {
    const auto run = [](bool insert) {
        auto world = empty_box(-9.81);
        const auto sphere = [&](Vec3 x, Vec3 v) {
            world->add_particle({.position = x, .velocity = v, .angular_velocity = {}, .radius = 0.002, .material = 0,
                                 .id = -1, .mass = 0});
        };
        sphere({0.05, 0.05, 0.00199}, {0.05, 0, -0.1});             // sliding on the floor
        sphere({0.02, 0.05, 0.01}, {0.05, 0, 0});            // a pair in the air, overlapping by
        sphere({0.02, 0.05 - 0.00399, 0.01}, {-0.05, 0, 0});  //   10 um, sliding past each other
        std::vector<Vec3> tangential;
        for (int n = 0; n < 40; ++n) {
            if (insert && n % 10 == 5)
                world->insert_particles({{.position = {0.08, 0.08, 0.08 - 0.005 * n / 10}, .velocity = {},
                                          .angular_velocity = {}, .radius = 0.002, .material = 0, .id = -1, .mass = 0}});
            world->step();
            const ContactArrays c = world->contacts();
            for (std::size_t k = 0; k < c.size(); ++k)
                if (c.particle[k] < 3) tangential.push_back(c.force[k] - dot(c.force[k], c.normal[k]) * c.normal[k]);
        }
        return tangential;
    };
    const auto with = run(true), without = run(false);
    ASSERT_EQ(with.size(), without.size());
    ASSERT_GT(without.size(), 60u);  // both contacts, every step
    // a lost spring starts again from zero (it was 1 % of the kept one at the next step); what
    // remains is the re-evaluation of the forces when the particle set changes (velocity
    // Verlet's a(t) from the full-step velocity's damping, not the half-step's): about 1e-9
    for (std::size_t k = 0; k < with.size(); ++k)
        EXPECT_LT(norm(with[k] - without[k]), 1e-6 * norm(without[k]))
            << "record " << k << ": " << with[k].x << " " << without[k].x;
}

// A region that holds a few dozen particles, nothing moving them out: the pour stops short,
// says by how much, and every step returns.
TEST(Inserter, FullRegionReportsAShortfall) {
    auto world = empty_box(0.0);
    InsertSpec s = pour(1e6);
    s.region_min = {0, 0, 0};
    s.region_max = {0.02, 0.02, 0.02};
    s.velocity = {};
    s.velocity_jitter = 0;
    s.radius.kind = RadiusDistribution::Kind::constant;
    s.radius.value = 0.003;
    s.attempts = 50;
    Inserter ins(s, 0, 0);
    for (std::uint64_t n = 0; n < 100; ++n) {
        ins.before_step(*world, n);
        world->set_insertion_shortfall(ins.shortfall());
        world->step();
    }
    const auto placed = world->inserted();
    EXPECT_GT(placed, 0u);
    EXPECT_LT(placed, 64u);  // 8 cubes of 0.02 / 0.006: far fewer than the 1000 due
    EXPECT_EQ(ins.shortfall(), 1000u - placed);
    EXPECT_EQ(world->insertion_shortfall(), 1000u - placed);
}

TEST(Inserter, SameSeedSameBitsOtherSeedOtherParticles) {
    const auto run = [](std::uint64_t seed) {
        auto world = empty_box();
        InsertSpec s = pour(20000);
        s.seed = seed;
        Inserter ins(s, 0, 0);
        for (std::uint64_t n = 0; n < 3000; ++n) {
            ins.before_step(*world, n);
            world->step();
        }
        return bytes_of(*world);
    };
    const auto a = run(7), b = run(7), c = run(8);
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c);
}

// A stage that pours, stopped half-way and restored from its state into a fresh world and runner,
// ends bitwise where the uninterrupted stage does.
TEST(Inserter, RestoredMidPourContinuesBitwise) {
    StageSpec fill;
    fill.name = "fill";
    fill.duration = 0.03;
    fill.insert.push_back(pour(20000));
    InsertSpec second = pour(0);
    second.mass_rate = 0.2;
    second.seed = 9;
    fill.insert.push_back(second);

    auto whole = empty_box();
    StageRunner all(*whole, {fill}, kDt);
    Quiet quiet;
    all.run(quiet);

    auto first = empty_box();
    StageRunner stopped(*first, {fill}, kDt);
    StopAt stop(1234);
    stopped.run(stop);
    const auto bytes = test_support::written_bytes([&](BinaryWriter& out) {
        first->save_state(out);
        stopped.save_state(out);
    });

    auto again = empty_box();
    StageRunner resumed(*again, {fill}, kDt);
    BinaryReader in = test_support::bytes_reader(bytes);
    again->load_state(in);
    resumed.restore(in);
    EXPECT_TRUE(in.done());
    resumed.run(quiet);
    EXPECT_GT(whole->inserted(), 600u);
    EXPECT_EQ(again->inserted(), whole->inserted());
    EXPECT_EQ(bytes_of(*again), bytes_of(*whole));
}

namespace {

std::string silo(const std::string& insert) {
    return R"(
[simulation]
dt = 1e-5
domain = { min = [-1, -1, -1], max = [1, 1, 1] }
[materials.grain]
E = 1e7
density = 2500
[materials.steel]
E = 2e11
[[walls]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]
material = "grain"
[[stages]]
name = "fill"
duration = 0.01
[[stages.insert]]
)" + insert;
}

std::string error_of(const std::string& text) {
    try {
        io::parse_scenario(text, "silo.toml");
    } catch (const std::exception& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(InsertScenario, ReadsAPourIntoAnEmptyWorld) {
    const auto s = io::parse_scenario(silo(R"(
material = "grain"
region = { min = [0, 0, 0.1], max = [0.1, 0.1, 0.2] }
radius = { distribution = "uniform", min = 0.002, max = 0.003 }
count_per_second = 500
count = 2000
velocity = [0, 0, -1]
)"), "silo.toml");
    ASSERT_EQ(s.stages.size(), 1u);
    ASSERT_EQ(s.stages[0].insert.size(), 1u);
    const auto& in = s.stages[0].insert[0];
    EXPECT_EQ(in.count_rate, 500);
    EXPECT_EQ(in.max_count, 2000u);
    EXPECT_EQ(in.velocity, (Vec3{0, 0, -1}));
    EXPECT_EQ(in.seed, 1u);
    EXPECT_EQ(in.attempts, 100u);
    EXPECT_EQ(in.density, 2500);
    EXPECT_TRUE(s.particles.empty());
    auto world = io::build_world(s);
    EXPECT_EQ(world->particles().size(), 0u);
}

TEST(InsertScenario, RefusesWhatCannotPour) {
    const std::string ok_region = "region = { min = [0, 0, 0.1], max = [0.1, 0.1, 0.2] }\nradius = 0.002\n";
    EXPECT_NE(error_of(silo("material = \"grain\"\n" + ok_region)).find("count_per_second"), std::string::npos);
    EXPECT_NE(error_of(silo("material = \"grain\"\n" + ok_region + "count_per_second = 1\nmass_per_second = 1\n"))
                  .find("not both"),
              std::string::npos);
    EXPECT_NE(error_of(silo("material = \"steel\"\n" + ok_region + "count_per_second = 1\n")).find("no density"),
              std::string::npos);
    EXPECT_NE(error_of(silo("material = \"grain\"\nregion = { min = [0, 0, 0], max = [0.1, 0.003, 0.1] }\n"
                            "radius = 0.002\ncount_per_second = 1\n"))
                  .find("wider than the largest diameter"),
              std::string::npos);
    EXPECT_NE(error_of(silo("material = \"grain\"\nregion = { min = [0, 0, 0], max = [0.1, 0.1, 2] }\n"
                            "radius = 0.002\ncount_per_second = 1\n"))
                  .find("beyond simulation.domain"),
              std::string::npos);
    EXPECT_NE(error_of(silo("material = \"grain\"\n" + ok_region + "count_per_second = 1e12\n")).find("more than"),
              std::string::npos);
    EXPECT_NE(error_of(silo("material = \"grain\"\n" + ok_region + "count_per_second = 1\nrate = 3\n")).find("rate"),
              std::string::npos);
}
