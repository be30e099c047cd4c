// Periodic boundaries (simulation.periodic, parallel/halo.hpp) on one process: a contact that
// crosses the seam keeps its spring; a periodic bed evolves as the middle copy of three side by
// side without the boundary; a restart continues bitwise; bad set-ups are refused with the key.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>

#include <fmt/format.h>

#include "demmat/io/scenario.hpp"
#include "demmat/parallel/decomposition.hpp"

#include "small_worlds.hpp"

using namespace demmat;

namespace {

using test_support::kGlass;

// Two spheres stacked between a floor and a ceiling that press them together, the upper one
// 0.3 mm ahead along x, so that the pair straddles x = 0.01, moving along +x across it, the upper
// one sliding on the lower (it is faster). Overlaps 1 um at the walls
// and 1.26 um between the spheres (2^(1/3) more: about equal Hertz forces with R_ij = R / 2).
std::string stack(bool periodic) {
    std::string s = R"(
[simulation]
integrator = "verlet"
dt = 1e-5
gravity = [0.0, 0.0, 0.0]
skin = 0.0003
duration = 1.0
sort_interval = 0
)";
    if (periodic) s += "periodic = [\"x\"]\ndomain = { min = [0.0, -1.0, -1.0], max = [0.01, 1.0, 1.0] }\n";
    s += kGlass;
    s += R"(
[[particles]]
kind = "list"
positions = [[0.0099, 0.005, 0.000999], [0.0102, 0.005, 0.0029751]]
velocities = [[0.3, 0.0, 0.0], [0.32, 0.0, 0.0]]
allow_overlap = true
radius = 0.001
material = "glass"
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "glass"
[[walls]]
name = "ceiling"
type = "plane"
point = [0.0, 0.0, 0.0039741]
normal = [0.0, 0.0, -1.0]
material = "glass"
)";
    return s;
}

struct PairForce {
    bool found = false;
    Vec3 normal_force, tangential_force;
};

PairForce pair_force(World& w) {
    PairForce out;
    const ContactArrays c = w.contacts();
    for (std::size_t k = 0; k < c.size(); ++k) {
        if (c.partner[k] < 0) continue;
        out.found = true;
        out.normal_force = c.normal_force[k] * c.normal[k];
        out.tangential_force = c.force[k] - out.normal_force;
    }
    return out;
}

double rel(const Vec3& a, const Vec3& b) { return std::sqrt(norm2(a - b)) / std::max(std::sqrt(norm2(b)), 1e-300); }

}  // namespace

TEST(Periodic, ContactCrossingTheSeamKeepsItsSpring) {
    auto periodic = io::build_world(io::parse_scenario(stack(true), "stack.toml"));
    auto open = io::build_world(io::parse_scenario(stack(false), "stack.toml"));
    bool crossed = false, straddled = false;
    for (int step = 0; step < 90; ++step) {
        periodic->step();
        open->step();
        const PairForce p = pair_force(*periodic), o = pair_force(*open);
        ASSERT_EQ(p.found, o.found) << "step " << step;
        ASSERT_TRUE(o.found) << "the stack came apart at step " << step;
        // the same force to round-off: wrapping a coordinate by the period (0.01 m) rounds it
        // at 1e-18 m, against overlaps of 1e-7 m: 1e-11 of the force, asserted at 1e-8
        EXPECT_LT(rel(p.normal_force, o.normal_force), 1e-8) << "step " << step;
        EXPECT_LT(rel(p.tangential_force, o.tangential_force), 1e-8) << "step " << step;
        const auto& x = periodic->particles().position;
        const bool a_wrapped = x[0].x < 0.005 || x[1].x < 0.005;
        straddled = straddled || (x[0].x < 0.005) != (x[1].x < 0.005);
        crossed = crossed || a_wrapped;
    }
    EXPECT_TRUE(straddled) << "the pair never straddled the seam";
    EXPECT_TRUE(crossed);
    const PairForce p = pair_force(*periodic);
    EXPECT_GT(std::sqrt(norm2(p.tangential_force)), 0.0);
    for (std::size_t i = 0; i < periodic->particles().owned; ++i) {
        const double x = periodic->particles().position[i].x;
        EXPECT_TRUE(x > -0.001 && x < 0.011) << "periodic coordinate " << x;
    }
}

namespace {

// A granular gas of spheres at 1 m/s in a slab of [0, L) x [0, 0.01] x [0, 0.01] (walls in
// y and z), periodic along x; or `copies` copies side by side along x, open.
std::string gas(int copies, bool periodic, double L = 0.012) {
    std::string s = R"(
[simulation]
integrator = "gear5"
dt = 1e-5
gravity = [0.0, 0.0, 0.0]
skin = 0.0002
duration = 1.0
sort_interval = 50
seed = 7
)";
    if (periodic) s += fmt::format("periodic = [\"x\"]\ndomain = {{ min = [0.0, -1.0, -1.0], max = [{}, 1.0, 1.0] }}\n", L);
    s += kGlass;
    for (int c = 0; c < copies; ++c) {
        const double x0 = (c - (copies - 1) / 2) * L;
        s += fmt::format(R"(
[[particles]]
kind = "lattice"
material = "glass"
region = {{ min = [{}, 0.0, 0.0], max = [{}, 0.01, 0.01] }}
radius = 0.0009
spacing = 0.002
velocity_jitter = 1.0
)", x0, x0 + L);
    }
    for (const char* w : {"floor\"\nnormal = [0.0, 0.0, 1.0]", "front\"\nnormal = [0.0, 1.0, 0.0]"})
        s += fmt::format("[[walls]]\nname = \"{}\ntype = \"plane\"\npoint = [0.0, 0.0, 0.0]\nmaterial = \"glass\"\n", w);
    s += "[[walls]]\nname = \"top\"\ntype = \"plane\"\npoint = [0.0, 0.01, 0.01]\nnormal = [0.0, 0.0, -1.0]\nmaterial = \"glass\"\n";
    s += "[[walls]]\nname = \"back\"\ntype = \"plane\"\npoint = [0.0, 0.01, 0.01]\nnormal = [0.0, -1.0, 0.0]\nmaterial = \"glass\"\n";
    return s;
}

}  // namespace

TEST(Periodic, BedEqualsTheMiddleOfAWiderOpenBed) {
    auto periodic = io::build_world(io::parse_scenario(gas(1, true), "gas.toml"));
    // five copies: what the open ends change travels along the contacts at several m/s (a
    // copy's length in about 170 steps, measured), and must not reach the middle copy's
    // neighbours within the window
    auto wide = io::build_world(io::parse_scenario(gas(5, false), "gas.toml"));
    const std::size_t n = periodic->particles().size();
    ASSERT_EQ(wide->particles().size(), 5 * n);
    // copy c's particle k is id c n + k; each copy drew its own jitter: give every copy the
    // periodic bed's positions (shifted) and velocities
    {
        auto& wp = wide->particles();
        const auto& pp = periodic->particles();
        for (std::size_t i = 0; i < wp.size(); ++i) {
            wp.velocity[i] = pp.velocity[i % n];
            wp.position[i] = pp.position[i % n] + Vec3{(static_cast<double>(i / n) - 2.0) * 0.012, 0, 0};
        }
        wide->state_changed();
    }
    std::size_t seam_contacts = 0;
    for (int step = 0; step < 90; ++step) {
        periodic->step();
        wide->step();
        if (step % 50 == 0)
            for (std::ptrdiff_t j : periodic->contacts().partner)
                seam_contacts += j >= static_cast<std::ptrdiff_t>(periodic->particles().owned);
    }
    EXPECT_GT(seam_contacts, 0u) << "no contact across the seam: the test would show nothing";
    // the middle copy (ids 2n .. 3n-1) against the periodic bed, coordinates taken modulo L
    std::map<ParticleId, Vec3> wide_x;
    const auto& wp = wide->particles();
    for (std::size_t i = 0; i < wp.owned; ++i) wide_x[wp.id[i]] = wp.position[i];
    const auto& pp = periodic->particles();
    double worst = 0;
    ParticleId worst_id = -1;
    Vec3 where;
    for (std::size_t i = 0; i < pp.owned; ++i) {
        Vec3 d = pp.position[i] - wide_x.at(pp.id[i] + 2 * static_cast<ParticleId>(n));
        d.x -= 0.012 * std::round(d.x / 0.012);
        if (std::sqrt(norm2(d)) > worst) worst = std::sqrt(norm2(d)), worst_id = pp.id[i], where = pp.position[i];
    }
    // round-off only: positions differ at 1e-18 m where the copies' coordinates carry the offset,
    // and collisions amplify that; 1e-9 m (1e-6 of a radius) leaves room for that growth while
    // any missed or doubled contact moves a sphere by far more (its speed x dt = 1e-5 m a step)
    EXPECT_LT(worst, 1e-9) << "largest position difference, m, of id " << worst_id << " at (" << where.x << ", "
                           << where.y << ", " << where.z << ")";
}

TEST(Periodic, RestartContinuesBitwise) {
    const auto scenario = io::parse_scenario(gas(1, true), "gas.toml");
    auto straight = io::build_world(scenario);
    straight->run(120);
    std::vector<unsigned char> saved;
    BinaryWriter w([&](const unsigned char* d, std::size_t n) { saved.insert(saved.end(), d, d + n); });
    straight->save_state(w);
    w.flush();
    straight->run(180);
    auto resumed = io::build_world(scenario);
    std::size_t at = 0;
    BinaryReader r(
        [&](unsigned char* d, std::size_t n) {
            std::memcpy(d, saved.data() + at, n);
            at += n;
        },
        saved.size());
    resumed->load_state(r);
    resumed->run(180);
    const auto &a = straight->particles(), &b = resumed->particles();
    ASSERT_EQ(a.owned, b.owned);
    for (std::size_t i = 0; i < a.owned; ++i) {
        ASSERT_EQ(a.id[i], b.id[i]);
        EXPECT_EQ(0, std::memcmp(&a.position[i], &b.position[i], sizeof(Vec3))) << "id " << a.id[i];
        EXPECT_EQ(0, std::memcmp(&a.velocity[i], &b.velocity[i], sizeof(Vec3))) << "id " << a.id[i];
        EXPECT_EQ(0, std::memcmp(&a.angular_velocity[i], &b.angular_velocity[i], sizeof(Vec3))) << "id " << a.id[i];
    }
}

TEST(Periodic, ThreadsAgreeWithOneThreadAndWithThemselves) {
    // 1250 spheres (above the size at which the loops go parallel): the threads' force bands
    // reach into the ghost slots, whose sums go back to their owners
    auto scenario = io::parse_scenario(gas(1, true, 0.1), "gas.toml");
    ASSERT_GE(scenario.particles.size(), 1024u);
    scenario.world.threads = 2;
    auto two = io::build_world(scenario), again = io::build_world(scenario);
    scenario.world.threads = 1;
    auto one = io::build_world(scenario);
    for (int step = 0; step < 200; ++step) {
        two->step();
        again->step();
        one->step();
    }
    std::map<ParticleId, Vec3> x1;
    for (std::size_t i = 0; i < one->particles().owned; ++i) x1[one->particles().id[i]] = one->particles().position[i];
    double worst = 0;
    const auto &a = two->particles(), &b = again->particles();
    ASSERT_EQ(a.owned, b.owned);
    for (std::size_t i = 0; i < a.owned; ++i) {
        ASSERT_EQ(0, std::memcmp(&a.position[i], &b.position[i], sizeof(Vec3))) << "id " << a.id[i];
        Vec3 d = a.position[i] - x1.at(a.id[i]);
        d.x -= 0.1 * std::round(d.x / 0.1);
        worst = std::max(worst, std::sqrt(norm2(d)));
    }
    EXPECT_LT(worst, 1e-9);  // another order of the force sums, as in test_determinism
}

TEST(Periodic, BadSetUpsAreRefusedWithTheKey) {
    std::string no_domain = stack(false);
    no_domain.replace(no_domain.find("sort_interval = 0"), 17, "sort_interval = 0\nperiodic = [\"x\"]");
    try {
        io::parse_scenario(no_domain, "stack.toml");
        FAIL() << "periodic without a domain was accepted";
    } catch (const io::ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("simulation.periodic"), std::string::npos) << e.what();
    }
    std::string bad_axis = stack(true);
    bad_axis.replace(bad_axis.find("periodic = [\"x\"]"), 16, "periodic = [\"w\"]");
    EXPECT_THROW(io::parse_scenario(bad_axis, "stack.toml"), io::ScenarioError);
    // a period shorter than twice the ghost reach (2 R_max + skin = 2.3 mm): refused at the start
    std::string narrow = stack(true);
    narrow.replace(narrow.find("max = [0.01,"), 12, "max = [0.004,");
    narrow.replace(narrow.find("0.0099, 0.005, 0.000999"), 6, "0.0016");
    narrow.replace(narrow.find("0.0102, 0.005, 0.0029751"), 6, "0.0016");
    auto world = io::build_world(io::parse_scenario(narrow, "stack.toml"));
    // found by decompose() (what `demmat check` and a run call before the first step: exit 2)
    EXPECT_THROW(world->decompose(), std::runtime_error);
    world = io::build_world(io::parse_scenario(narrow, "stack.toml"));
    try {
        world->step();
        FAIL() << "a period of 4 mm with a ghost reach of 2.3 mm was accepted";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("periodic x"), std::string::npos) << e.what();
    }
}

// A plane whose normal has a component along a periodic axis cuts every image of the period:
// it was accepted by `check` and failed later as "dt too large"; refused at load, naming the
// wall and the axis (a floor normal to another axis is accepted).
TEST(Periodic, PlaneAcrossAPeriodicAxisIsRefused) {
    const std::string text = stack(true) + R"(
[[walls]]
name = "side"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
material = "glass"
)";
    try {
        io::parse_scenario(text, "stack.toml");
        FAIL() << "a plane across the periodic x was accepted";
    } catch (const io::ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("walls[2].normal"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("plane 'side' crosses the periodic axis x"), std::string::npos) << e.what();
    }
    std::string tilted = text;
    tilted.replace(tilted.find("normal = [1.0, 0.0, 0.0]"), 24, "normal = [0.1, 0.0, 1.0]");
    EXPECT_THROW(io::parse_scenario(tilted, "stack.toml"), io::ScenarioError);
    std::string lid = text;
    lid.replace(lid.find("normal = [1.0, 0.0, 0.0]"), 24, "normal = [0.0, 1.0, 0.0]");
    EXPECT_NO_THROW(io::parse_scenario(lid, "stack.toml"));
}

// The grid of ranks (Decomposition::choose_dims): the least cut area, among the grids whose
// layers can hold the ghost reach. 3 ranks along a 0.0125 m period with a 0.0046 m reach cannot
// (0.0042 m a layer), so 1 x 3 x 1 is taken where the area alone takes 3 x 1 x 1 (which was then
// refused: "run on fewer ranks"); an open axis's two outer layers reach to infinity, so 2 ranks
// along any extent fit; with no grid that fits, the area decides.
TEST(Decomposition, GridsFitTheGhostReach) {
    using D = Decomposition;
    const Vec3 flat{0.0125, 0.012, 0.01};
    EXPECT_EQ(D::choose_dims(3, flat, {true, false, false}, 0.0), (std::array<int, 3>{3, 1, 1}));
    EXPECT_EQ(D::choose_dims(3, flat, {true, false, false}, 0.0046), (std::array<int, 3>{1, 3, 1}));
    EXPECT_EQ(D::choose_dims(2, {0.001, 1e-4, 1e-4}, {false, false, false}, 0.01), (std::array<int, 3>{2, 1, 1}));
    EXPECT_EQ(D::choose_dims(2, {0.001, 1e-4, 1e-4}, {true, false, false}, 0.01), (std::array<int, 3>{1, 1, 2}));
    EXPECT_EQ(D::choose_dims(4, {0.2, 0.2, 0.04}, {false, false, false}, 0.007), (std::array<int, 3>{2, 2, 1}));
    EXPECT_EQ(D::choose_dims(4, {0.001, 0.001, 0.001}, {true, true, true}, 0.01), (std::array<int, 3>{1, 2, 2}))
        << "nothing fits: the least area, ties to z then y";
    EXPECT_NEAR(D::cut_area({2, 2, 1}, {0.2, 0.2, 0.04}), 2 * 0.2 * 0.04, 1e-15);
}
