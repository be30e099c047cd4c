// Distributed runs (parallel/halo.hpp, parallel/domain_exchange.cpp) against the serial program, run by CTest
// under `mpirun -np N` for N = 2, 3, 4 (on a 2-core machine, oversubscribed). Each rank builds
// the distributed world and, for comparison, the same world on its own (a Comm of one).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>

#include <fmt/format.h>

#include "demmat/io/scenario.hpp"
#include "demmat/parallel/comm.hpp"
#include "demmat/sim/inserter.hpp"
#include "demmat/sim/observables.hpp"

#include "small_worlds.hpp"

using namespace demmat;

namespace {

struct State {
    Vec3 position, velocity, angular_velocity;
};

// Every particle's state by id, on every rank (gathered at the root and broadcast).
std::map<ParticleId, State> gather_state(const World& w) {
    const Comm& comm = w.comm();
    const ParticleStore& p = w.particles();
    Bytes mine;
    for (std::size_t i = 0; i < p.owned; ++i) {
        const ParticleId id = p.id[i];
        const State s{p.position[i], p.velocity[i], p.angular_velocity[i]};
        mine.insert(mine.end(), reinterpret_cast<const char*>(&id), reinterpret_cast<const char*>(&id) + sizeof id);
        mine.insert(mine.end(), reinterpret_cast<const char*>(&s), reinterpret_cast<const char*>(&s) + sizeof s);
    }
    Bytes all;
    comm.gather(mine, [&](int, const Bytes& b) { all.insert(all.end(), b.begin(), b.end()); });
    comm.broadcast(all);
    std::map<ParticleId, State> out;
    for (std::size_t at = 0; at < all.size(); at += sizeof(ParticleId) + sizeof(State)) {
        ParticleId id;
        State s;
        std::memcpy(&id, all.data() + at, sizeof id);
        std::memcpy(&s, all.data() + at + sizeof id, sizeof s);
        out[id] = s;
    }
    return out;
}

// A world's checkpoint state on every rank (a distributed world's is written by the root: it is
// broadcast, as every rank reads the file), and a world read from it.
Bytes state_of(const World& w) {
    Bytes out;
    BinaryWriter writer([&](const unsigned char* d, std::size_t n) { out.insert(out.end(), d, d + n); });
    w.save_state(writer);
    writer.flush();
    w.comm().broadcast(out);
    return out;
}

void load(World& w, const Bytes& bytes) {
    std::size_t at = 0;
    BinaryReader reader(
        [&](unsigned char* d, std::size_t n) {
            std::memcpy(d, bytes.data() + at, n);
            at += n;
        },
        bytes.size());
    w.load_state(reader);
}

std::unique_ptr<World> make(const std::string& text, bool distributed) {
    // distributed: each rank keeps its share of the bed, as `demmat run` under mpirun does
    return io::build_world(io::parse_scenario(text, "mpi.toml", {}, {}, distributed ? Comm::world() : Comm{}));
}

using test_support::kGlass;

// A dense box of spheres settling under gravity with friction: a floor and four side walls.
std::string bed(const std::string& integrator, int sort_interval = 1000) {
    std::string s = fmt::format(R"(
[simulation]
integrator = "{}"
dt = 1e-5
gravity = [0.0, 0.0, -9.81]
skin = 0.0003
duration = 1.0
sort_interval = {}
)", integrator, sort_interval);
    s += kGlass;
    s += R"(
[[particles]]
kind = "lattice"
material = "glass"
region = { min = [0.0, 0.0, 0.0], max = [0.024, 0.012, 0.016] }
radius = { distribution = "uniform", min = 0.0009, max = 0.001 }
spacing = 0.00201
velocity_jitter = 0.3
)";
    for (const char* w : {R"(point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0])", R"(point = [0.0, 0.0, 0.0]
normal = [1.0, 0.0, 0.0])", R"(point = [0.024, 0.0, 0.0]
normal = [-1.0, 0.0, 0.0])", R"(point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0])", R"(point = [0.0, 0.012, 0.0]
normal = [0.0, -1.0, 0.0])"})
        s += fmt::format("[[walls]]\nname = \"w{}\"\ntype = \"plane\"\n{}\nmaterial = \"glass\"\n", s.size(), w);
    return s;
}

// The largest distance between a sphere's two positions; period_x > 0: either side of a seam
// at x (a coordinate wrapped in one run and not yet in the other).
double worst_difference(const std::map<ParticleId, State>& a, const std::map<ParticleId, State>& b,
                        double period_x = 0) {
    double worst = 0;
    for (const auto& [id, s] : a) {
        Vec3 d = s.position - b.at(id).position;
        if (period_x > 0) d.x -= period_x * std::round(d.x / period_x);
        worst = std::max(worst, std::sqrt(norm2(d)));
    }
    return worst;
}

}  // namespace

TEST(Distributed, DenseBedAgreesWithSerial) {
    for (const char* integrator : {"gear5", "verlet"}) {
        auto dist = make(bed(integrator, 500), true);
        auto serial = make(bed(integrator, 500), false);
        const std::size_t n = serial->particles().size();
        double worst_force = 0;
        for (int step = 0; step < 1500; ++step) {
            dist->step();
            serial->step();
            // the floor's reaction, the sum over every rank's contacts with it
            const Vec3 fd = dist->walls()[0].force, fs = serial->walls()[0].force;
            worst_force = std::max(worst_force, std::sqrt(norm2(fd - fs)) / std::max(std::sqrt(norm2(fs)), 1e-3));
        }
        EXPECT_EQ(dist->particle_count(), n);
        const auto a = gather_state(*dist), b = gather_state(*serial);
        ASSERT_EQ(a.size(), n);
        // The ranks add each sphere's contact forces in another order than one process does, so
        // the two runs part at the last bit from the first contact on; over 1500 steps of a
        // settling bed that grows (measured 2026-12-17 on 2-4 ranks: 9e-15 to 4e-13 m with
        // Verlet, about 4e-12 m with Gear; the floor force 2e-11 to 5e-8 relative) but stays far below
        // what one missed or doubled contact would cause (a sphere moves 1e-5 m a step at the
        // start). Bound: 1e-9 m, a millionth of a radius.
        EXPECT_LT(worst_difference(a, b), 1e-9) << integrator;
        EXPECT_LT(worst_force, 1e-6) << integrator << ": floor force, relative";
        const auto e_d = dist->energies(), e_s = serial->energies();
        EXPECT_NEAR(e_d.total(), e_s.total(), 1e-9 * std::abs(e_s.total())) << integrator;
        EXPECT_EQ(dist->contact_stats().pair_contacts + dist->contact_stats().wall_contacts,
                  serial->contact_stats().pair_contacts + serial->contact_stats().wall_contacts)
            << integrator;
    }
}

// Hybrid: ranks x OpenMP threads (2 a rank; a rank's loops use them from 1024 particles, so on
// 2 ranks each rank's 1391 do) against one process on one thread, and against itself.
TEST(Distributed, RanksTimesThreadsAgreeWithSerial) {
    // beyond 2 ranks each rank holds fewer than 1024 (one thread), and 4 x 2 threads on the
    // test machine's 2 cores spin against each other for 20 s
    if (Comm::world().size() > 2) GTEST_SKIP() << "ranks x threads is tested on 1 and 2 ranks";
    std::string text = bed("verlet", 100);
    for (const auto& [from, to] : {std::pair<std::string, std::string>{"max = [0.024, 0.012, 0.016]", "max = [0.048, 0.024, 0.024]"},
                                   {"point = [0.024, 0.0, 0.0]", "point = [0.048, 0.0, 0.0]"},
                                   {"point = [0.0, 0.012, 0.0]", "point = [0.0, 0.024, 0.0]"}}) {
        ASSERT_NE(text.find(from), std::string::npos) << from;
        text.replace(text.find(from), from.size(), to);
    }
    const auto build = [&](bool distributed, int threads) {
        io::Scenario s = io::parse_scenario(text, "mpi.toml", {}, {}, distributed ? Comm::world() : Comm{});
        s.world.threads = threads;
        return io::build_world(s);
    };
    auto hybrid = build(true, 2), again = build(true, 2), serial = build(false, 1);
    for (int step = 0; step < 400; ++step) {
        hybrid->step();
        again->step();
        serial->step();
    }
    const auto a = gather_state(*hybrid), b = gather_state(*serial), c = gather_state(*again);
    ASSERT_GE(a.size(), 2 * 1024u);  // 2783
    ASSERT_EQ(a.size(), b.size());
    EXPECT_LT(worst_difference(a, b), 1e-9);  // the bound of DenseBedAgreesWithSerial, and why
    for (const auto& [id, st] : a) ASSERT_EQ(0, std::memcmp(&st, &c.at(id), sizeof(State))) << "id " << id;
}

// The observables' one fused reduction (Comm::sum_and_min) against a collective per value, as
// the series, the frames and the stage runner each made before: the same bits on 2-4 ranks.
TEST(Distributed, ObservablesInOneReductionAreEachSumAlone) {
    auto dist = make(bed("verlet", 200), true);
    dist->run(300);
    const Comm& comm = dist->comm();
    const Observables o = observe(*dist);
    const MotionSums m = motion_sums(dist->particles());
    EXPECT_EQ(o.kinetic, comm.sum(m.kinetic));
    EXPECT_EQ(o.rotational, comm.sum(m.rotational));
    EXPECT_EQ(o.mass, comm.sum(m.mass));
    EXPECT_EQ(o.particles, dist->particle_count());
    for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(o.lo[a], comm.min(m.lo[a])) << a;
        EXPECT_EQ(o.hi[a], comm.max(m.hi[a])) << a;
    }
    EXPECT_EQ(o.kinetic, dist->energies().kinetic);
    EXPECT_EQ(o.contacts, dist->contact_stats().contacts());
}

TEST(Distributed, SameRanksTwiceGiveTheSameBits) {
    auto one = make(bed("gear5", 200), true), two = make(bed("gear5", 200), true);
    one->run(600);
    two->run(600);
    const auto a = gather_state(*one), b = gather_state(*two);
    for (const auto& [id, s] : a) {
        ASSERT_EQ(0, std::memcmp(&s, &b.at(id), sizeof(State))) << "id " << id;
    }
}

TEST(Distributed, SlidingPairAcrossARankBoundaryKeepsItsSpring) {
    // spheres A and B touching across x = 0, A sliding along y on B; five spectators far on each
    // side put the cut of two ranks between A and B
    std::string s = R"(
[simulation]
integrator = "verlet"
dt = 1e-6
gravity = [0.0, 0.0, 0.0]
skin = 0.0002
duration = 1.0
sort_interval = 0
)";
    s += kGlass;
    const auto sphere = [&](double x, double y, double vy) {
        s += fmt::format("[[particles]]\nkind = \"list\"\npositions = [[{}, {}, 0.0]]\nvelocity = [0.0, {}, 0.0]\n"
                         "radius = 0.001\nmaterial = \"glass\"\nallow_overlap = true\n", x, y, vy);
    };
    for (int k = 0; k < 5; ++k) sphere(-0.05, 0.003 * k, 0.0);
    sphere(-0.000999, 0.0, 0.05);   // A
    sphere(0.000999, 0.0, -0.05);   // B: overlap 2 um, sliding at 0.1 m/s
    for (int k = 0; k < 5; ++k) sphere(0.05, 0.003 * k, 0.0);
    auto dist = make(s, true), serial = make(s, false);
    const Comm& comm = dist->comm();
    dist->step();
    serial->step();
    // with two ranks, A and B are owned by different ones
    if (comm.size() == 2) {
        const bool a_here = dist->find(5) >= 0, b_here = dist->find(6) >= 0;
        EXPECT_NE(a_here, b_here) << "rank " << comm.rank();
    }
    double worst = 0, largest = 0;
    for (int step = 0; step < 2000; ++step) {
        dist->step();
        serial->step();
        const auto a = gather_state(*dist), b = gather_state(*serial);
        for (ParticleId id : {5, 6}) {
            const Vec3 va = a.at(id).velocity, vb = b.at(id).velocity;
            worst = std::max(worst, std::sqrt(norm2(va - vb)));
            largest = std::max(largest, std::sqrt(norm2(vb)));
        }
    }
    // the pair is evaluated once, by one rank, with the same inputs in the same order as one
    // process: the histories agree to 1e-12 relative (the issue's bound)
    EXPECT_LT(worst, 1e-12 * largest);
}

// A granular gas periodic along x over 24 mm, walls in y and z: the ranks' layers wrap around
// the seam (with 2 ranks each has the other below and above).
std::string periodic_gas() {
    std::string text = R"(
[simulation]
integrator = "gear5"
dt = 1e-5
gravity = [0.0, 0.0, 0.0]
skin = 0.0002
duration = 1.0
sort_interval = 100
seed = 3
periodic = ["x"]
domain = { min = [0.0, -1.0, -1.0], max = [0.024, 1.0, 1.0] }
)";
    text += kGlass;
    text += R"(
[[particles]]
kind = "lattice"
material = "glass"
region = { min = [0.0, 0.0, 0.0], max = [0.024, 0.01, 0.01] }
radius = 0.0009
spacing = 0.002
velocity_jitter = 1.0
)";
    for (const char* w : {"floor\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]",
                          "front\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]",
                          "top\"\npoint = [0.0, 0.01, 0.01]\nnormal = [0.0, 0.0, -1.0]",
                          "back\"\npoint = [0.0, 0.01, 0.01]\nnormal = [0.0, -1.0, 0.0]"})
        text += fmt::format("[[walls]]\nname = \"{}\ntype = \"plane\"\nmaterial = \"glass\"\n", w);
    return text;
}

TEST(Distributed, CheckpointResumesBitwiseOnAsManyRanksAndOnOne) {
  // a dense bed, and a periodic gas (its images and the particles across the seam come back)
  for (const std::string& text : {bed("gear5", 150), periodic_gas()}) {
    auto straight = make(text, true);
    straight->run(200);
    const Bytes bytes = state_of(*straight);
    straight->run(300);
    auto resumed = make(text, true);
    load(*resumed, bytes);
    resumed->run(300);
    const auto a = gather_state(*straight), b = gather_state(*resumed);
    ASSERT_EQ(a.size(), b.size());
    for (const auto& [id, s] : a) ASSERT_EQ(0, std::memcmp(&s, &b.at(id), sizeof(State))) << "id " << id;
    // on one process: the same run to round-off (another order of the force sums)
    auto alone = make(text, false);
    load(*alone, bytes);
    alone->run(300);
    EXPECT_LT(worst_difference(a, gather_state(*alone), text == periodic_gas() ? 0.024 : 0.0), 1e-9);
  }
}

// A material changed between steps on every rank (World::set_material) is kept by the
// distributed checkpoint: resumed on as many ranks, the run continues bitwise.
TEST(Distributed, AChangedMaterialResumesBitwise) {
    const std::string text = bed("verlet");
    auto straight = make(text, true);
    straight->run(100);
    MaterialDef glass = straight->materials()[0].def;
    glass.youngs_modulus = 3e7;
    glass.friction = 0.3;
    straight->set_material(0, glass);
    straight->run(100);
    const Bytes bytes = state_of(*straight);
    straight->run(200);
    auto resumed = make(text, true);
    load(*resumed, bytes);
    EXPECT_EQ(resumed->materials()[0].def.youngs_modulus, 3e7);
    resumed->run(200);
    const auto a = gather_state(*straight), b = gather_state(*resumed);
    ASSERT_EQ(a.size(), b.size());
    for (const auto& [id, s] : a) ASSERT_EQ(0, std::memcmp(&s, &b.at(id), sizeof(State))) << "id " << id;
}

// Item 6 of the issue: no rank holds the whole bed, neither after reading the scenario nor after
// reading a checkpoint written elsewhere; each holds a share (at most ceil(N / ranks)), the
// shares together are the bed once, and the first step sends every particle to its owner.
TEST(Distributed, NoRankHoldsTheWholeBed) {
    const std::string text = bed("verlet");
    const Comm comm = Comm::world();
    const io::Scenario s = io::parse_scenario(text, "mpi.toml", {}, {}, comm);
    const std::size_t n = s.bed_size, ranks = static_cast<std::size_t>(comm.size());
    const std::size_t most = (n + ranks - 1) / ranks;
    ASSERT_GT(n, 100u);
    EXPECT_LE(s.particles.size(), most);
    auto dist = io::build_world(s);
    const auto held = [&](const World& w) {
        EXPECT_LE(w.particles().size(), most) << "rank " << comm.rank();
        std::uint64_t ids = 0;
        for (std::size_t i = 0; i < w.particles().owned; ++i) ids += static_cast<std::uint64_t>(w.particles().id[i]);
        EXPECT_EQ(comm.sum(std::uint64_t{w.particles().owned}), n);
        EXPECT_EQ(comm.sum(ids), std::uint64_t{n * (n - 1) / 2});  // ids 0 .. n-1, each once
    };
    held(*dist);
    dist->run(50);
    EXPECT_EQ(dist->particle_count(), n);
    // a checkpoint of one process, read on every rank: each keeps an even slice
    auto alone = io::build_world(io::parse_scenario(text, "mpi.toml"));
    alone->run(50);
    auto resumed = io::build_world(s);
    load(*resumed, state_of(*alone));
    held(*resumed);
    resumed->run(50);
    alone->run(50);
    EXPECT_LT(worst_difference(gather_state(*alone), gather_state(*resumed)), 1e-9);
}

// Pouring (sim/inserter.hpp) on every rank alike: the same particles, with the same ids, go in
// where one process puts them, into an empty box and then onto the pile they make (the free-
// space test sees every rank's spheres near the region).
TEST(Distributed, PouringAgreesWithSerial) {
    const auto box = [](bool distributed) {
        WorldConfig c;
        c.dt = 1e-5;
        c.gravity = {0, 0, -9.81};
        if (distributed) c.comm = Comm::world();
        return test_support::open_box(c, 0.06, 0.03);
    };
    InsertSpec spec;
    spec.region_min = {0, 0, 0.0};  // down to the floor: later particles go in among the first
    spec.region_max = {0.06, 0.03, 0.03};
    spec.density = 2500;
    spec.radius.kind = RadiusDistribution::Kind::uniform;
    spec.radius.min = 0.002;
    spec.radius.max = 0.0025;
    spec.count_rate = 40000;
    spec.velocity = {0, 0, -0.3};
    spec.velocity_jitter = 0.1;
    spec.seed = 11;
    auto dist = box(true), serial = box(false);
    Inserter a(spec, 0, 0), b(spec, 0, 0);
    for (std::uint64_t n = 0; n < 2000; ++n) {
        a.before_step(*dist, n);
        b.before_step(*serial, n);
        dist->step();
        serial->step();
    }
    EXPECT_EQ(a.inserted(), b.inserted());
    EXPECT_EQ(dist->inserted(), serial->inserted());
    EXPECT_GT(b.inserted(), 200u);
    EXPECT_GT(b.shortfall(), 0u);  // the region filled: the free-space test decided
    const auto x = gather_state(*dist), y = gather_state(*serial);
    ASSERT_EQ(x.size(), y.size());
    for (const auto& [id, st] : y) ASSERT_EQ(x.count(id), 1u) << "id " << id;
    EXPECT_LT(worst_difference(x, y), 1e-9);
}

TEST(Distributed, OneRanksUnstableParticleStopsEveryRank) {
    std::string text = bed("verlet");
    // far too long a step: a contact overlaps beyond the limit somewhere
    text.replace(text.find("dt = 1e-5"), 9, "dt = 2e-3");
    auto dist = make(text, true);
    try {
        dist->run(200);
        FAIL() << "the run did not stop";
    } catch (const SimulationUnstable& e) {
        // every rank has the same message, naming the particle
        std::string message = e.what();
        std::string root = message;
        dist->comm().broadcast(root);
        EXPECT_EQ(message, root);
        EXPECT_NE(message.find("particle id"), std::string::npos) << message;
    }
}

TEST(Distributed, PeriodicGasAgreesWithSerial) {
    const std::string text = periodic_gas();
    auto dist = make(text, true), serial = make(text, false);
    for (int step = 0; step < 300; ++step) {
        dist->step();
        serial->step();
    }
    const auto a = gather_state(*dist), b = gather_state(*serial);
    ASSERT_EQ(a.size(), serial->particles().owned);
    double worst = 0;
    for (const auto& [id, st] : a) {
        Vec3 d = st.position - b.at(id).position;
        d.x -= 0.024 * std::round(d.x / 0.024);  // either side of the seam
        worst = std::max(worst, std::sqrt(norm2(d)));
    }
    // another order of the force sums (bound as for the dense bed)
    EXPECT_LT(worst, 1e-9);
    EXPECT_GT(dist->halo()->ghosts(), 0u);  // images across the seam, or the next rank's particles
}

int main(int argc, char** argv) {
    MpiSession mpi(argc, argv);
    ::testing::InitGoogleTest(&argc, argv);
    // only the root reports (every rank runs every test: they are collective)
    if (!Comm::world().is_root()) {
        auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
        delete listeners.Release(listeners.default_result_printer());
    }
    return RUN_ALL_TESTS();
}
