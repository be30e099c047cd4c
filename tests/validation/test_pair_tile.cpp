// The vectorised pair kernel (sim/pair_tile.hpp) against the scalar force loop it replaces:
// the same bits, lane by lane and over whole runs (pairs and wall contacts). Not a tolerance: the kernel does the scalar
// law's operations in its order (no fused multiply-add), so any difference is a bug.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <sys/mman.h>
#include <unistd.h>

#include <hwy/targets.h>

#include "demmat/core/binary_io.hpp"
#include "demmat/io/scenario.hpp"
#include "demmat/model/law_choice.hpp"
#include "demmat/sim/contact_pass.hpp"
#include "demmat/sim/pair_tile.hpp"
#include "demmat/sim/world.hpp"

using namespace demmat;

namespace {

// The pair numbers the lane-by-lane tests evaluate (frictional, damped, Hertz-Mindlin).
PairParams lane_test_params() {
    PairParams pp;
    pp.e_eff = 5e7;
    pp.g_eff = 2e7;
    pp.gamma_n = 300;
    pp.gamma_t = 150;
    pp.friction = 0.3;
    return pp;
}

// pp as a uniform tile's parameters, in PairTile's field order (e_eff .. force_floor)
std::array<double, 8> uniform_params(const PairParams& pp) {
    return {pp.e_eff,    pp.g_eff,     pp.gamma_n,     pp.gamma_t,
            pp.friction, pp.kt_factor, pp.kt_constant, pp.normal_force_floor};
}

std::vector<unsigned char> state_bytes(const World& w) {
    std::vector<unsigned char> out;
    BinaryWriter writer([&](const unsigned char* d, std::size_t n) { out.insert(out.end(), d, d + n); });
    w.save_state(writer);
    writer.flush();
    return out;
}

// A dense frictional bed settling on a floor, the spheres jittered so that contacts slide,
// stick and part; `contact` and `materials` vary the law's numbers and the pairs.
std::string bed(const std::string& contact, bool two_materials) {
    std::string s = R"(
[simulation]
integrator = "verlet"
dt = 2e-6
gravity = [0.0, 0.0, -9.81]
skin = 0.0003
duration = 1.0
[contact]
)" + contact + R"(
[materials.glass]
E = 1e7
nu = 0.3
gamma_n = 200.0
gamma_t = 100.0
mu = 0.4
density = 2500.0
[materials.steel]
E = 5e7
nu = 0.25
G = 1.5e7
gamma_n = 50.0
gamma_t = 20.0
mu = 0.2
density = 7800.0
[[particles]]
kind = "lattice"
material = "glass"
region = { min = [0.0, 0.0, 0.0], max = [0.036, 0.036, 0.02] }
radius = { distribution = "uniform", min = 0.0009, max = 0.001 }
spacing = 0.00201
velocity_jitter = 0.5
)";
    if (two_materials) s += R"(
[[particles]]
kind = "lattice"
material = "steel"
region = { min = [0.0, 0.0, 0.022], max = [0.036, 0.036, 0.03] }
radius = { distribution = "uniform", min = 0.0008, max = 0.001 }
spacing = 0.00201
velocity_jitter = 0.5
)";
    s += R"(
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0009]
normal = [0.0, 0.0, 1.0]
material = "glass"
)";
    // walls just clear of the outer spheres (the lattice's centres lie in
    // [1.92, 34.08] mm across, [1.96, 18.04] mm up): planes (one of steel, where there are two
    // materials; one moving in and sliding, so that its velocity enters the contacts) and a
    // finite lid that descends, slides and turns, so that wall contacts slide and part too
    s += std::string(R"(
[[walls]]
name = "left"
type = "plane"
point = [0.0009, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
material = ")") + (two_materials ? "steel" : "glass") + R"("
[[walls]]
name = "right"
type = "plane"
point = [0.0351, 0.0, 0.0]
normal = [-1.0, 0.0, 0.0]
material = "glass"
motion = { velocity = [-0.05, 0.0, 0.002] }
[[walls]]
name = "lid"
type = "rectangle"
center = [0.018, 0.018, 0.0191]
u = [0.012, 0.0, 0.0]
v = [0.0, 0.012, 0.0]
material = "glass"
motion = { velocity = [0.3, 0.0, -0.1], angular_velocity = [0.0, 0.0, 20.0] }
)";
    return s;
}

}  // namespace

TEST(PairTile, RunsGiveTheScalarLoopsBits) {
    struct Case {
        const char* contact;
        bool two_materials;
        int threads;
    };
    const Case cases[] = {
        {"", false, 1},  // the paper's law
        {"", true, 1},   // two materials: each lane its own pair's numbers
        {"", false, 2},  // threads: the bands
        {"sliding = \"spring_direction\"", true, 2},
        {"tangential_stiffness = \"mindlin\"\nnormal_force = \"clipped\"\nlever_arm = \"radius\"", true, 1},
    };
    for (const auto& c : cases) {
        auto s = io::parse_scenario(bed(c.contact, c.two_materials), "bed.toml");
        s.world.threads = c.threads;
        s.world.vectorised_kernel = true;
        auto vector = io::build_world(s);
        s.world.vectorised_kernel = false;
        auto scalar = io::build_world(s);
        ASSERT_GE(vector->particles().size(), kParallelMinimum);
        std::size_t sliding = 0, contacts = 0, wall_contacts = 0;
        std::vector<bool> touched(vector->walls().size(), false);
        for (int k = 0; k < 6; ++k) {
            vector->run(100);
            scalar->run(100);
            sliding += vector->contact_stats().sliding;
            contacts += vector->contact_stats().pair_contacts;
            wall_contacts += vector->contact_stats().wall_contacts;
            ASSERT_EQ(vector->contact_stats().pair_contacts, scalar->contact_stats().pair_contacts);
            ASSERT_EQ(vector->contact_stats().wall_contacts, scalar->contact_stats().wall_contacts);
            ASSERT_EQ(vector->contact_stats().sliding, scalar->contact_stats().sliding);
            ASSERT_EQ(vector->contact_stats().max_overlap_ratio, scalar->contact_stats().max_overlap_ratio);
            for (std::size_t w = 0; w < vector->walls().size(); ++w) {  // the reactions, summed in list order
                const Wall &a = vector->walls()[w], &b = scalar->walls()[w];
                ASSERT_EQ(std::memcmp(&a.force, &b.force, sizeof(Vec3)), 0) << a.name();
                ASSERT_EQ(std::memcmp(&a.torque, &b.torque, sizeof(Vec3)), 0) << a.name();
                touched[w] = touched[w] || !(a.force == Vec3{});
            }
        }
        EXPECT_GT(contacts, 6000u) << c.contact;
        EXPECT_GT(wall_contacts, 600u) << c.contact;
        for (std::size_t w = 0; w < touched.size(); ++w)
            EXPECT_TRUE(touched[w]) << vector->walls()[w].name() << " touched nothing";
        EXPECT_GT(sliding, 100u) << "no contact slid: the sliding branch was not exercised (" << c.contact << ")";
        EXPECT_EQ(state_bytes(*vector), state_bytes(*scalar)) << c.contact << ", " << c.threads << " thread(s)";
    }
}

// The same runs on each instruction set the kernel was built for and this CPU has (SSE4, AVX2,
// AVX-512 on x86): their vectors of 2, 4 and 8 lanes split the batches differently (whole
// vectors, the last part-vector of the list, the queue's tails), and each must give the scalar
// loop's bits.
TEST(PairTile, EveryInstructionSetGivesTheScalarBits) {
    struct Case {
        bool two_materials;
        int threads;
    };
    const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
    ASSERT_FALSE(targets.empty());
    for (const std::int64_t target : targets) {
        hwy::SetSupportedTargetsForTest(target);
        ASSERT_EQ(std::string(pair_tile_target()), hwy::TargetName(target));
        std::cout << "kernel on " << pair_tile_target() << "\n";
        for (const Case c : {Case{true, 1}, Case{false, 2}}) {
            auto s = io::parse_scenario(bed("", c.two_materials), "bed.toml");
            s.world.threads = c.threads;
            s.world.vectorised_kernel = true;
            auto vector = io::build_world(s);
            s.world.vectorised_kernel = false;
            auto scalar = io::build_world(s);
            vector->run(300);
            scalar->run(300);
            EXPECT_GT(vector->contact_stats().pair_contacts, 1000u);
            EXPECT_EQ(state_bytes(*vector), state_bytes(*scalar))
                << hwy::TargetName(target) << ", " << c.threads << " thread(s)";
        }
    }
    hwy::SetSupportedTargetsForTest(0);  // the CPU's own again
}

// Lane by lane against the scalar law, through the force loop's two kernels (filter_touching,
// then evaluate_queued) on pairs chosen for the branches: a fresh contact (empty spring), a
// stuck one, one sliding with slip, one sliding with no slip (eq 17's fallback to the spring's
// direction), a spring already in the tangent plane, a rotated spring, pairs that do not touch
// (one with a spring to clear, one coincident), and a count that is not a multiple of the vector
// width. Each pair is two particles of its own, away from the origin, so the kernels' gathers and
// differences are tested too; on each instruction set the CPU has.
TEST(PairTile, EachLaneIsTheScalarLaw) {
    using Law = ContactLaw<HertzNormal, ViscousNormalDamping, KohringMindlinTangential>;
    using Spring = ContactLaw<HertzNormal, ViscousNormalDamping, SpringCoulombTangential<SpringDirectionSliding>>;
    const PairParams pp = lane_test_params();
    const double dt = 1e-6;
    struct Lane {
        Vec3 xij, vij, wi, wj, spring;
        double ri, rj, mi, mj;
    };
    const Lane lanes[] = {
        {{0.0019, 0, 0}, {-0.1, 0, 0}, {}, {}, {}, 0.001, 0.001, 4e-6, 4e-6},                        // fresh
        {{0.0019, 0.0001, 0}, {-0.01, 0.001, 0}, {0, 0, 1}, {}, {0, 1e-7, 0}, 0.001, 0.001, 4e-6, 4e-6},  // stuck
        {{0.0019, 0, 0}, {0, 2.0, 0.5}, {1, 2, 3}, {-3, 0, 1}, {0, 1e-4, 0}, 0.001, 0.0011, 4e-6, 5e-6},  // slides
        {{0.00195, 0, 0}, {}, {}, {}, {0, 0, 1e-3}, 0.001, 0.001, 4e-6, 4e-6},  // slides, no slip
        {{0.0015, 0.001, 0.0005}, {0.1, -0.2, 0.3}, {5, 0, 0}, {0, 5, 0}, {1e-6, 1e-6, 1e-6}, 0.001, 0.0009,
         4e-6, 3e-6},                                                                 // a spring off the plane
        {{0.003, 0, 0}, {1, 0, 0}, {}, {}, {1e-6, 0, 0}, 0.001, 0.001, 4e-6, 4e-6},  // apart, a spring to clear
        {{0, 0, 0}, {}, {}, {}, {}, 0.001, 0.001, 4e-6, 4e-6},                        // coincident
    };
    constexpr std::size_t n = std::size(lanes);
    // pair k is particles 2k (i) and 2k + 1 (j), list entry k
    Vec3 position[2 * n], velocity[2 * n], spin[2 * n], spring[n];
    double radius[2 * n], mass[2 * n], inertia[2 * n];
    int material[2 * n] = {};
    std::uint32_t row[n], partner[n];
    for (std::size_t k = 0; k < n; ++k) {
        const Lane& l = lanes[k];
        const Vec3 base{0.01 * static_cast<double>(k), 0.002, -0.003}, drift{0.05, -0.02, 0.01};
        position[2 * k + 1] = base, position[2 * k] = base + l.xij;
        velocity[2 * k + 1] = drift, velocity[2 * k] = drift + l.vij;
        spin[2 * k] = l.wi, spin[2 * k + 1] = l.wj;
        radius[2 * k] = l.ri, radius[2 * k + 1] = l.rj;
        mass[2 * k] = l.mi, mass[2 * k + 1] = l.mj;
        inertia[2 * k] = inertia[2 * k + 1] = 1;
        spring[k] = l.spring;
        row[k] = static_cast<std::uint32_t>(2 * k), partner[k] = static_cast<std::uint32_t>(2 * k + 1);
    }
    const auto doubles = [](const Vec3* v) { return reinterpret_cast<const double*>(v); };
    alignas(64) double sphere[4 * 2 * n], motion[8 * 2 * n];
    pack_spheres(doubles(position), radius, 0, 2 * n, sphere);
    pack_motions(doubles(velocity), doubles(spin), mass, 0, 2 * n, motion);
    const PairSources src{{sphere, motion}, doubles(spring)};
    ParticleView view(ParticleStore{});
    view.position = position, view.velocity = velocity, view.angular_velocity = spin;
    view.radius = radius, view.mass = mass, view.inertia = inertia, view.material = material;
    for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
        for (const bool spring_direction : {false, true}) {
            hwy::SetSupportedTargetsForTest(target);
            SCOPED_TRACE(hwy::TargetName(target));
            PairQueue queue;
            std::int64_t forget[PairTile::capacity + kGatherSlack];
            std::size_t forgetting = 0;
            EXPECT_EQ(filter_touching(src, row, partner, n, 0, queue, forget, &forgetting), 2 * n - 1)
                << "the largest partner, up to which the force loop clears the sums";
            ASSERT_EQ(forgetting, 1u);
            {  // the largest partner wherever it lies among the entries: here first, and in a part vector
                std::uint32_t reversed_row[n], reversed_partner[n];
                std::reverse_copy(row, row + n, reversed_row);
                std::reverse_copy(partner, partner + n, reversed_partner);
                PairQueue scratch;
                std::int64_t scratch_forget[PairTile::capacity + kGatherSlack];
                std::size_t scratch_forgetting = 0;
                EXPECT_EQ(filter_touching(src, reversed_row, reversed_partner, n, 0, scratch, scratch_forget,
                                          &scratch_forgetting),
                          2 * n - 1);
                EXPECT_EQ(filter_touching(src, reversed_row + n - 3, reversed_partner + n - 3, 3, 0, scratch,
                                          scratch_forget, &scratch_forgetting),
                          5u);
            }
            EXPECT_EQ(forget[0], 5) << "the apart pair's spring is to be cleared, the coincident one's is empty";
            for (std::size_t k = queue.count; k < queue.count + kGatherSlack; ++k) queue.i[k] = queue.j[k] = 0;
            PairTile tile;
            using T = PairTile;
            const auto params = uniform_params(pp);
            PairTileSettings settings;
            settings.dt = dt;
            settings.spring_direction = spring_direction;
            settings.uniform = params.data();
            evaluate_queued(tile, src, queue, queue.count, settings);
            std::size_t queued = 0, slid = 0;
            for (std::size_t k = 0; k < n; ++k) {
                // the scalar path: the geometry of contact_pass.hpp on the same particles
                ContactGeometry g(LeverArm{});
                const bool touches = pair_geometry(view, row[k], partner[k], g);
                if (!touches) continue;
                const std::size_t q = queued++;  // the touching pairs are queued in list order
                ASSERT_LT(q, queue.count) << "lane " << k << " touches and was not queued";
                ASSERT_EQ(queue.e[q], static_cast<std::int64_t>(k));
                ASSERT_EQ(queue.i[q], static_cast<std::int64_t>(row[k]));
                ASSERT_EQ(queue.j[q], static_cast<std::int64_t>(partner[k]));
                Vec3 new_spring = spring[k];
                const ContactForce f = spring_direction ? Spring::evaluate(pp, g.kin, &new_spring, dt)
                                                        : Law::evaluate(pp, g.kin, &new_spring, dt);
                slid += f.sliding;
                const Vec3 turn = cross(g.kin.normal, f.force);
                const auto same = [&](const char* what, double vector, double scalar) {
                    EXPECT_EQ(std::memcmp(&vector, &scalar, sizeof(double)), 0)
                        << what << ", lane " << k << (spring_direction ? " (spring direction)" : "") << ": " << vector
                        << " vs " << scalar;
                };
                same("Fx", tile[T::fx][q], f.force.x);
                same("Fy", tile[T::fy][q], f.force.y);
                same("Fz", tile[T::fz][q], f.force.z);
                same("spring x", tile[T::hx][q], new_spring.x);
                same("spring y", tile[T::hy][q], new_spring.y);
                same("spring z", tile[T::hz][q], new_spring.z);
                same("|F|", tile[T::magnitude][q], norm(f.force));
                same("turn x", tile[T::turn_x][q], turn.x);
                same("turn y", tile[T::turn_y][q], turn.y);
                same("turn z", tile[T::turn_z][q], turn.z);
                same("lever i", tile[T::lever_i][q], g.lever_i);
                same("lever j", tile[T::lever_j][q], g.lever_j);
                same("h", tile[T::overlap][q], g.kin.overlap);
                EXPECT_EQ(tile[T::sliding][q] != 0.0, f.sliding) << "lane " << k;
            }
            EXPECT_EQ(queued, 5u);
            EXPECT_EQ(queue.count, queued) << "a pair that does not touch was queued";
            EXPECT_GE(slid, 2u) << "the sliding lanes did not slide";
        }
    }
    hwy::SetSupportedTargetsForTest(0);
    EXPECT_NE(std::string(pair_tile_target()), "");
}

namespace {

// n doubles (or Vec3s) whose last ends where a page that may not be read begins (unmapped at
// destruction).
class GuardedVectors {
public:
    explicit GuardedVectors(std::size_t n, std::size_t size = sizeof(Vec3))
        : page_(static_cast<std::size_t>(sysconf(_SC_PAGESIZE))) {
        bytes_ = (n * size + page_ - 1) / page_ * page_ + page_;
        void* m = mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (m == MAP_FAILED) throw std::runtime_error("mmap failed");
        map_ = static_cast<char*>(m);
        if (mprotect(map_ + bytes_ - page_, page_, PROT_NONE) != 0) throw std::runtime_error("mprotect failed");
        data_ = map_ + bytes_ - page_ - n * size;
    }
    ~GuardedVectors() { munmap(map_, bytes_); }
    GuardedVectors(const GuardedVectors&) = delete;
    GuardedVectors& operator=(const GuardedVectors&) = delete;
    Vec3* data() const { return reinterpret_cast<Vec3*>(data_); }
    double* doubles() const { return reinterpret_cast<double*>(data_); }

private:
    std::size_t page_, bytes_;
    char* map_;
    char* data_;
};

}  // namespace

// The kernels read a lane's packed rows by whole aligned loads (AVX-512, AVX2: the centre and
// radius one load of four, the velocity, mass and spin two of four) or by gathers: the last slot
// of packed rows that end at an unreadable page is read without a fault (no load reaches past a
// row), on every instruction set, and gives the scalar law's bits.
TEST(PairTile, LaneLoadsStopAtTheArraysEnd) {
    using Law = ContactLaw<HertzNormal, ViscousNormalDamping, KohringMindlinTangential>;
    const PairParams pp = lane_test_params();
    const double dt = 1e-6;
    GuardedVectors position(2), velocity(2), spin(2), spring(1);
    position.data()[0] = {0.0019, 0.0001, 0.0}, position.data()[1] = {0.0, 0.0, 0.0};
    velocity.data()[0] = {-0.1, 0.02, 0.0}, velocity.data()[1] = {0.01, 0.0, -0.03};
    spin.data()[0] = {1.0, 2.0, 3.0}, spin.data()[1] = {-2.0, 0.5, 1.0};
    spring.data()[0] = {0.0, 1e-7, 0.0};
    double radius[2] = {0.001, 0.001}, mass[2] = {4e-6, 5e-6}, inertia[2] = {1, 1};
    int material[2] = {};
    const std::uint32_t row[1] = {0}, partner[1] = {1};  // j is the arrays' last slot
    const auto doubles = [](const Vec3* v) { return reinterpret_cast<const double*>(v); };
    const GuardedVectors sphere(4 * 2, sizeof(double)), motion(8 * 2, sizeof(double));
    pack_spheres(doubles(position.data()), radius, 0, 2, sphere.doubles());
    pack_motions(doubles(velocity.data()), doubles(spin.data()), mass, 0, 2, motion.doubles());
    const PairSources src{{sphere.doubles(), motion.doubles()}, doubles(spring.data())};
    ParticleView view(ParticleStore{});
    view.position = position.data(), view.velocity = velocity.data(), view.angular_velocity = spin.data();
    view.radius = radius, view.mass = mass, view.inertia = inertia, view.material = material;
    ContactGeometry g(LeverArm{});
    ASSERT_TRUE(pair_geometry(view, 0, 1, g));
    Vec3 new_spring = spring.data()[0];
    const ContactForce f = Law::evaluate(pp, g.kin, &new_spring, dt);
    for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
        hwy::SetSupportedTargetsForTest(target);
        SCOPED_TRACE(hwy::TargetName(target));
        PairQueue queue;
        std::int64_t forget[PairTile::capacity + kGatherSlack];
        std::size_t forgetting = 0;
        EXPECT_EQ(filter_touching(src, row, partner, 1, 0, queue, forget, &forgetting), 1u);
        ASSERT_EQ(queue.count, 1u);
        for (std::size_t k = queue.count; k < queue.count + kGatherSlack; ++k) queue.i[k] = queue.j[k] = 0;
        PairTile tile;
        const auto params = uniform_params(pp);
        PairTileSettings settings;
        settings.dt = dt;
        settings.uniform = params.data();
        evaluate_queued(tile, src, queue, 1, settings);
        EXPECT_EQ(std::memcmp(&tile[PairTile::fx][0], &f.force.x, sizeof(double)), 0);
        EXPECT_EQ(std::memcmp(&tile[PairTile::fy][0], &f.force.y, sizeof(double)), 0);
        EXPECT_EQ(std::memcmp(&tile[PairTile::fz][0], &f.force.z, sizeof(double)), 0);
        EXPECT_EQ(std::memcmp(&tile[PairTile::hy][0], &new_spring.y, sizeof(double)), 0);
    }
    hwy::SetSupportedTargetsForTest(0);
}
