// Determinism: the same scenario, seed and thread count give bitwise identical states; another
// thread count changes only the order of the force sums, so the states agree to round-off over
// a short run (chaos amplifies round-off over long ones; docs/architecture.md).
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <utility>

#include "demmat/core/binary_io.hpp"
#include "demmat/core/parallel.hpp"
#include "demmat/io/scenario.hpp"

#include "memory_state.hpp"

using namespace demmat;

namespace {

// A dense box of 5832 spheres (extent 0.0368 m), above the size at which loops go parallel.
std::string box(const std::string& integrator, const std::string& extent = "0.0368") {
    return R"(
[simulation]
integrator = ")" + integrator + R"("
dt = 1e-5
gravity = [0.0, 0.0, -9.81]
skin = 0.0005
duration = 1.0
[materials.glass]
E = 1e7
nu = 0.3
gamma_n = 100.0
gamma_t = 50.0
mu = 0.5
density = 2500.0
[[particles]]
kind = "lattice"
material = "glass"
region = { min = [0.0, 0.0, 0.0], max = [)" + extent + ", " + extent + ", " + extent + R"(] }
radius = { distribution = "uniform", min = 0.0009, max = 0.001 }
spacing = 0.00201
velocity_jitter = 0.3
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "glass"
[[walls]]
name = "side"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
material = "glass"
)";
}

// The box on a floor of two rectangles joined as one mesh wall (scenario key body), rising into
// the bottom layer, so that the mesh contacts, their slots and the mesh's force sums run on the
// threads.
std::string box_on_mesh(const std::string& integrator) {
    std::string text = box(integrator);
    const std::string plane = R"([[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "glass"
)";
    const std::string mesh = R"([[walls]]
name = "floor_a"
type = "rectangle"
center = [0.0092, 0.0184, 0.0]
u = [0.0102, 0.0, 0.0]
v = [0.0, 0.0194, 0.0]
material = "glass"
body = "floor"
motion = { velocity = [0.0, 0.0, 1.0] }
[[walls]]
name = "floor_b"
type = "rectangle"
center = [0.0286, 0.0184, 0.0]
u = [0.0092, 0.0, 0.0]
v = [0.0, 0.0194, 0.0]
material = "glass"
body = "floor"
motion = { velocity = [0.0, 0.0, 1.0] }
)";
    text.replace(text.find(plane), plane.size(), mesh);
    return text;
}

std::vector<Vec3> run(const std::string& integrator, int threads, int steps, bool mesh_floor = false) {
    auto s = io::parse_scenario(mesh_floor ? box_on_mesh(integrator) : box(integrator), "box.toml");
    s.world.threads = threads;
    auto world = io::build_world(s);
    world->run(static_cast<std::uint64_t>(steps));
    EXPECT_GT(world->contact_stats().contacts(), 1000u);  // the test must exercise contacts
    if (mesh_floor) EXPECT_GT(world->contact_stats().wall_contacts, 50u);  // and the mesh
    auto x = world->particles().position;
    x.insert(x.end(), world->particles().velocity.begin(), world->particles().velocity.end());
    return x;
}

}  // namespace

TEST(Determinism, SameThreadsGiveBitwiseIdenticalStates) {
    for (const char* integrator : {"verlet", "gear5"})
        for (int threads : {1, 2, 3}) {
            const auto a = run(integrator, threads, 60), b = run(integrator, threads, 60);
            ASSERT_EQ(a.size(), b.size());
            EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)), 0) << integrator << " " << threads;
        }
}

// A threaded run saved and restored into a fresh world goes on bitwise as the uninterrupted
// run: the force pass's blocks, the list checks and body forces that ride in the integrator's
// chunks, and the sort all come out the same from the restored state. Sorted every 20 steps:
// the resumed run crosses a sort with the lists it built afresh. (A force pass split by the
// contact counts of the evaluation before, tried and not kept, failed this test on three
// threads when the restore lost the counts.)
TEST(Determinism, ThreadedRunsResumeBitwise) {
    // a close lattice (gaps of 0-0.04 mm) shaken hard, below a loose one at rest, out of touch:
    // contacts come and go, and lie in the first half of the slots until the first sort
    const auto build = [](const std::string& integrator, int threads) {
        std::string text = box(integrator);
        const std::string lattice = text.substr(text.find("[[particles]]"), text.find("[[walls]]") - text.find("[[particles]]"));
        const auto layer = [](const std::string& zmin, const std::string& zmax, const std::string& spacing,
                              const std::string& jitter) {
            return "[[particles]]\nkind = \"lattice\"\nmaterial = \"glass\"\nregion = { min = [0.0, 0.0, " + zmin +
                   "], max = [0.0368, 0.0368, " + zmax + "] }\nradius = { distribution = \"uniform\", min = 0.00096, " +
                   "max = 0.001 }\nspacing = " + spacing + "\nvelocity_jitter = " + jitter + "\n";
        };
        text.replace(text.find(lattice), lattice.size(),
                     layer("0.0", "0.02", "0.002", "1.0") + layer("0.03", "0.06", "0.0022", "0.0"));
        auto s = io::parse_scenario(text, "box.toml", {"simulation.sort_interval=20"});
        s.world.threads = threads;
        return io::build_world(s);
    };
    const auto state = [](const World& world) {
        const auto& p = world.particles();
        std::vector<Vec3> x(p.position);
        for (const auto* a : {&p.velocity, &p.angular_velocity, &p.force, &p.torque}) x.insert(x.end(), a->begin(), a->end());
        return x;
    };
    for (const char* integrator : {"verlet", "gear5", "taylor"})
        for (int threads : {2, 3}) {
            auto whole = build(integrator, threads);
            whole->run(31);
            EXPECT_GT(whole->contact_stats().contacts(), 1000u);
            auto first = build(integrator, threads);
            first->run(30);
            const auto bytes = test_support::written_bytes([&](BinaryWriter& out) { first->save_state(out); });
            auto resumed = build(integrator, threads);
            BinaryReader in = test_support::bytes_reader(bytes);
            resumed->load_state(in);
            // the forces of the first step after the restore, whose order of sums a wrong
            // split would change (the velocities can round such a change away), and 29 on
            for (int steps : {1, 29}) {
                resumed->run(static_cast<std::uint64_t>(steps));
                if (steps > 1) whole->run(static_cast<std::uint64_t>(steps));
                const auto a = state(*whole), b = state(*resumed);
                ASSERT_EQ(a.size(), b.size());
                EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)), 0)
                    << integrator << ", " << threads << " threads, at step " << resumed->step_count();
            }
        }
}

// Below kParallelMinimum particles a step runs on one thread whatever the count asked for
// (README, --threads): two threads then give the bits of one.
TEST(Determinism, SmallSystemsRunOnOneThread) {
    const auto small = [](int threads) {
        auto s = io::parse_scenario(box("verlet", "0.0161"), "box.toml");
        s.world.threads = threads;
        auto world = io::build_world(s);
        EXPECT_LT(world->particles().size(), kParallelMinimum);
        EXPECT_GT(world->particles().size(), 256u);
        world->run(300);
        EXPECT_GT(world->contact_stats().pair_contacts, 50u);  // sums of pair forces, whose order threads change
        return world->particles().position;
    };
    const auto a = small(1), b = small(2);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)), 0);
}

TEST(Determinism, ThreadCountsAgreeToRoundOff) {
    const auto a = run("verlet", 1, 60);
    // three threads: a block's force band then reaches into more than one later block
    for (int threads : {2, 3}) {
        const auto b = run("verlet", threads, 60);
        const std::size_t n = a.size() / 2;
        double worst = 0;
        for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, norm(a[i] - b[i]));
        // positions of order 1e-2 m: round-off of the force sums after 60 steps stays far below 1e-12 m
        EXPECT_LT(worst, 1e-12) << threads << " threads";
    }
}

// The same with the floor a mesh wall: its contacts are found and summed per thread block too.
TEST(Determinism, MeshWallsOnThreadsAreBitwiseRepeatableAndAgreeToRoundOff) {
    const auto a = run("gear5", 2, 60, true), b = run("gear5", 2, 60, true), c = run("gear5", 1, 60, true);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)), 0);
    double worst = 0;
    for (std::size_t i = 0; i < a.size() / 2; ++i) worst = std::max(worst, norm(a[i] - c[i]));
    EXPECT_LT(worst, 1e-12);
}

// Reordering the particles in memory (cell order, every sort_interval steps) must carry every
// per-particle field and every contact history with its particle: the same run sorted at step
// 30 (the lattice's order is not the grid's cell order, and contacts then carry histories) and
// never sorted agree, particle by particle (by id), to round-off.
TEST(Determinism, SpatialSortingChangesOnlyTheOrderOfSums) {
    for (const char* integrator : {"verlet", "gear5"}) {
        std::vector<std::vector<Vec3>> by_id;
        bool reordered = false;
        std::size_t sliding = 0;
        for (const char* interval : {"30", "0"}) {
            auto s = io::parse_scenario(box(integrator), "box.toml", {std::string("simulation.sort_interval=") + interval});
            auto world = io::build_world(s);
            world->run(60);
            sliding += world->contact_stats().sliding;
            const auto& p = world->particles();
            std::vector<Vec3> state(2 * p.size());
            for (std::size_t i = 0; i < p.size(); ++i) {
                const auto id = static_cast<std::size_t>(p.id[i]);
                reordered |= id != i;
                state[2 * id] = p.position[i];
                state[2 * id + 1] = p.angular_velocity[i];
            }
            by_id.push_back(state);
        }
        EXPECT_TRUE(reordered) << "sorting left every particle in its slot: the test exercises nothing";
        EXPECT_GT(sliding, 0u) << "no sliding contact: histories are not exercised";
        double worst_x = 0, worst_w = 0;
        for (std::size_t k = 0; k < by_id[0].size(); k += 2) {
            worst_x = std::max(worst_x, norm(by_id[0][k] - by_id[1][k]));
            worst_w = std::max(worst_w, norm(by_id[0][k + 1] - by_id[1][k + 1]));
        }
        // as between thread counts: positions ~1e-2 m agree far below 1e-12 m; spins of order
        // 100 rad/s far below 1e-6 rad/s (a lost history would change them at once by far more)
        EXPECT_LT(worst_x, 1e-12) << integrator;
        EXPECT_LT(worst_w, 1e-6) << integrator;
    }
}

// Across a sort, each contact keeps its own tangential history and no pair gains one: a sorted
// and an unsorted run agree bitwise up to the sort (at the start of step 31) and to round-off
// in the one step after it, so their nonzero histories, keyed by particle ids, must be the same
// set with the same values to round-off. (The rebuild after a sort once carried histories from
// the previous list by slot number, which after the permutation named other particles.)
TEST(Determinism, SortingKeepsEveryContactsOwnHistory) {
    using Key = std::pair<ParticleId, ParticleId>;
    std::vector<std::map<Key, Vec3>> histories;
    // longer in y than in x: the sort runs y fastest, the lattice was generated x fastest, so
    // the sort moves nearly every particle
    std::string scenario = box("verlet");
    const std::string cube = "max = [0.0368, 0.0368, 0.0368]";
    scenario.replace(scenario.find(cube), cube.size(), "max = [0.0184, 0.0736, 0.0368]");
    std::size_t moved = 0;
    for (const char* interval : {"30", "0"}) {
        auto s = io::parse_scenario(scenario, "box.toml", {std::string("simulation.sort_interval=") + interval});
        auto world = io::build_world(s);
        world->run(31);
        const auto& p = world->particles();
        for (std::size_t i = 0; i < p.size(); ++i) moved += p.id[i] != static_cast<ParticleId>(i);
        const PairList& pairs = world->neighbor_search().pairs();
        std::map<Key, Vec3> by_id;
        for (std::size_t i = 0; i < pairs.rows(); ++i)
            for (std::uint32_t e = pairs.row_begin(i); e < pairs.row_end(i); ++e) {
                if (pairs.history(e) == Vec3{}) continue;
                const ParticleId a = p.id[i], b = p.id[pairs.partner(e)];
                by_id[{std::min(a, b), std::max(a, b)}] = pairs.history(e);
            }
        histories.push_back(by_id);
    }
    ASSERT_GT(moved, 1000u) << "the sort left the particles in place: the test exercises nothing";
    ASSERT_GT(histories[1].size(), 500u) << "too few contacts with history: the test exercises nothing";
    EXPECT_EQ(histories[0].size(), histories[1].size());
    std::size_t differing = 0;
    for (const auto& [key, h] : histories[1]) {
        const auto it = histories[0].find(key);
        // histories of order 1e-7 m; another order of the force sums in one step changes them by
        // round-off only, while a history handed to the wrong pair is off by its whole size
        differing += it == histories[0].end() || norm(it->second - h) > 1e-9 * norm(h);
    }
    EXPECT_EQ(differing, 0u);
}
