// Walls: plane geometry (eq 28), convex polygons, validation, prescribed motion, and the force
// the particles exert on a wall, through the World.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "demmat/geometry/wall.hpp"
#include "demmat/sim/world.hpp"

using namespace demmat;

namespace {

void expect_vec_near(const Vec3& a, const Vec3& b, double tol) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Rotation by `angle` about the unit axis (1, 2, 3)/sqrt(14) (Rodrigues), then a translation:
// a generic placement so that no axis-aligned shortcut can pass the polygon tests.
struct Placement {
    Vec3 axis = Vec3{1, 2, 3} / std::sqrt(14.0);
    double angle = 0.7;
    Vec3 offset{0.3, -1.2, 2.5};
    Vec3 rotate(const Vec3& v) const {
        const double c = std::cos(angle), s = std::sin(angle);
        return c * v + s * cross(axis, v) + (1 - c) * dot(axis, v) * axis;
    }
    Vec3 place(const Vec3& p) const { return rotate(p) + offset; }
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Infinite planes

TEST(Walls, PlaneFromCoefficientsGivesSignedDistance) {
    // x + 2y + 2z - 6 = 0: |N| = 3, unit normal (1, 2, 2)/3; distance (A x + B y + C z + D)/|N|
    const Wall w(WallDef::plane(1, 2, 2, -6));
    expect_vec_near(w.unit_normal(), {1.0 / 3, 2.0 / 3, 2.0 / 3}, 1e-15);
    // (3,3,3): (3 + 6 + 6 - 6)/3 = 3
    auto p = w.proximity({3, 3, 3});
    EXPECT_NEAR(p.distance, 3.0, 1e-14);
    expect_vec_near(p.normal, {1.0 / 3, 2.0 / 3, 2.0 / 3}, 1e-15);
    // (1,1,1): (1 + 2 + 2 - 6)/3 = -1/3, behind the plane
    EXPECT_NEAR(w.proximity({1, 1, 1}).distance, -1.0 / 3.0, 1e-14);
    // origin: -6/3 = -2
    EXPECT_NEAR(w.proximity({0, 0, 0}).distance, -2.0, 1e-14);
    // the point of eq 28 is on the plane: (2/3, 4/3, 4/3)
    EXPECT_NEAR(w.proximity(w.reference_point()).distance, 0.0, 1e-14);
    expect_vec_near(w.reference_point(), {2.0 / 3, 4.0 / 3, 4.0 / 3}, 1e-15);
}

TEST(Walls, PlaneNormalNeedNotBeUnitAndSetsTheSide) {
    // -4 z + 8 = 0 is z = 2 with the domain below it
    const Wall w(WallDef::plane(0, 0, -4, 8));
    expect_vec_near(w.unit_normal(), {0, 0, -1}, 0);
    EXPECT_NEAR(w.proximity({5, -7, 0}).distance, 2.0, 1e-15);
    EXPECT_NEAR(w.proximity({5, -7, 3}).distance, -1.0, 1e-15);
    // plane_through gives the same plane
    const Wall v(WallDef::plane_through({1, 1, 2}, {0, 0, -0.5}));
    EXPECT_NEAR(v.proximity({5, -7, 0}).distance, 2.0, 1e-15);
}

// A plane is one-sided: behind it the normal does not flip, the particle is pushed back into
// the domain. Through the World: a particle whose centre is 0.2 R behind the floor has an
// overlap h = 1.2 R and feels 4/3 E* sqrt(R) h^1.5 upward.
TEST(Walls, PlaneIsOneSided) {
    const Wall w(WallDef::plane_through({0, 0, 0}, {0, 0, 1}));
    const auto p = w.proximity({0.1, 0.2, -0.002});
    EXPECT_NEAR(p.distance, -0.002, 1e-16);
    expect_vec_near(p.normal, {0, 0, 1}, 0);

    WorldConfig c;
    c.dt = 1e-7;
    c.integrator = IntegratorKind::taylor;  // forces at the initial state are kept after the step
    c.law.tangential = TangentialModel::none;
    c.max_overlap_ratio = 2.0;
    World world(c);
    MaterialDef m;
    m.name = "grain";
    m.youngs_modulus = 1e7;
    m.poisson_ratio = 0.3;
    m.density = 2000;
    world.add_material(m);
    world.add_wall(WallDef::plane_through({0, 0, 0}, {0, 0, 1}));
    ParticleDef pd;
    pd.radius = 0.01;
    pd.position = {0, 0, -0.002};
    world.add_particle(pd);
    world.step();
    // E* = 1e7 / 1.82 = 5.49451e6 Pa, h = 0.012 m: 4/3 * 5.49451e6 * 0.1 * 0.012^1.5 = 963.0287 N
    expect_vec_near(world.particles().force[0], {0, 0, 963.0286725365557}, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Convex polygons: a 2 x 1 rectangle, face / edge / corner, both sides, in a generic placement.

namespace {

struct ProximityCase {
    Vec3 point;   // in the rectangle's frame: centre 0, edges along x (half 1) and y (half 0.5)
    Vec3 normal;  // expected, same frame
    double distance;
};

const std::vector<ProximityCase> kRectangleCases = {
    // face, above and below: the normal points to the side the centre is on
    {{0.3, 0.2, 0.4}, {0, 0, 1}, 0.4},
    {{0.3, 0.2, -0.4}, {0, 0, -1}, 0.4},
    {{-0.9, -0.45, 0.01}, {0, 0, 1}, 0.01},
    // edge x = 1: nearest point (1, 0.2, 0), offset (0.3, 0, 0.4), distance 0.5
    {{1.3, 0.2, 0.4}, {0.6, 0, 0.8}, 0.5},
    {{1.3, 0.2, -0.4}, {0.6, 0, -0.8}, 0.5},
    // edge y = -0.5, in the polygon's plane: distance 0.25 along -y
    {{0.0, -0.75, 0.0}, {0, -1, 0}, 0.25},
    // corner (1, 0.5, 0): offset (0.3, 0.4, 1.2), |.| = 1.3
    {{1.3, 0.9, 1.2}, {0.3 / 1.3, 0.4 / 1.3, 1.2 / 1.3}, 1.3},
    {{1.3, 0.9, -1.2}, {0.3 / 1.3, 0.4 / 1.3, -1.2 / 1.3}, 1.3},
    // corner (-1, -0.5, 0): offset (-0.6, -0.8, 0), distance 1
    {{-1.6, -1.3, 0.0}, {-0.6, -0.8, 0}, 1.0},
};

}  // namespace

TEST(Walls, RectangleFaceEdgeCornerAxisAligned) {
    const Wall w(WallDef::rectangle({0, 0, 0}, {1, 0, 0}, {0, 0.5, 0}));
    for (const auto& c : kRectangleCases) {
        SCOPED_TRACE("point (" + std::to_string(c.point.x) + ", " + std::to_string(c.point.y) + ", " +
                     std::to_string(c.point.z) + ")");
        const auto p = w.proximity(c.point);
        EXPECT_NEAR(p.distance, c.distance, 1e-14);
        expect_vec_near(p.normal, c.normal, 1e-14);
    }
}

TEST(Walls, RectangleFaceEdgeCornerGenericPlacementBothOrientations) {
    const Placement t;
    std::vector<Vec3> corners = {{-1, -0.5, 0}, {1, -0.5, 0}, {1, 0.5, 0}, {-1, 0.5, 0}};
    for (auto& v : corners) v = t.place(v);
    for (bool reversed : {false, true}) {
        std::vector<Vec3> vs = corners;
        if (reversed) vs = {corners[3], corners[2], corners[1], corners[0]};
        const Wall w(WallDef::polygon(vs));
        for (const auto& c : kRectangleCases) {
            SCOPED_TRACE(std::string(reversed ? "reversed " : "") + "distance " + std::to_string(c.distance));
            const auto p = w.proximity(t.place(c.point));
            EXPECT_NEAR(p.distance, c.distance, 1e-13);
            expect_vec_near(p.normal, t.rotate(c.normal), 1e-13);
        }
    }
}

TEST(Walls, TriangleFaceAndCorner) {
    // triangle (0,0,0), (2,0,0), (0,2,0): face under (0.5, 0.5); from (1.5, 1.5, 0) the
    // hypotenuse x + y = 2 is nearest at (1, 1): distance (1.5 + 1.5 - 2)/sqrt(2) = sqrt(0.5)
    const Wall w(WallDef::polygon({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}}));
    auto p = w.proximity({0.5, 0.5, -0.3});
    EXPECT_NEAR(p.distance, 0.3, 1e-15);
    expect_vec_near(p.normal, {0, 0, -1}, 1e-15);
    p = w.proximity({1.5, 1.5, 0});
    EXPECT_NEAR(p.distance, std::sqrt(0.5), 1e-15);
    expect_vec_near(p.normal, {std::sqrt(0.5), std::sqrt(0.5), 0}, 1e-15);
    // beyond the corner (2,0,0) along its outward diagonal
    p = w.proximity({3, -1, 0});
    EXPECT_NEAR(p.distance, std::sqrt(2.0), 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Validation

TEST(Walls, ValidateAcceptsGoodWalls) {
    EXPECT_EQ(validate(WallDef::plane(0, 0, 1, 0)), "");
    EXPECT_EQ(validate(WallDef::rectangle({0, 0, 0}, {1, 0, 0}, {0, 0, 2})), "");
    EXPECT_EQ(validate(WallDef::polygon({{0, 0, 0}, {0, 2, 0}, {2, 0, 0}})), "");  // clockwise is fine
    // a regular hexagon, tilted
    const Placement t;
    std::vector<Vec3> hex;
    for (int k = 0; k < 6; ++k) hex.push_back(t.place({std::cos(k * M_PI / 3), std::sin(k * M_PI / 3), 0}));
    EXPECT_EQ(validate(WallDef::polygon(hex)), "");
}

TEST(Walls, ValidateRejectsZeroOrNonFiniteNormal) {
    EXPECT_TRUE(contains(validate(WallDef::plane(0, 0, 0, 1)), "normal"));
    EXPECT_TRUE(contains(validate(WallDef::plane_through({0, 0, 0}, {0, 0, 0})), "normal"));
    EXPECT_NE(validate(WallDef::plane_through({0, 0, 0}, {std::numeric_limits<double>::quiet_NaN(), 0, 1})), "");
    WallDef w = WallDef::plane(0, 0, 0, 1);
    w.name = "lid";
    try {
        Wall wall(w);
        FAIL() << "a plane with a zero normal was accepted";
    } catch (const std::invalid_argument& e) {
        EXPECT_TRUE(contains(e.what(), "lid")) << e.what();
    }
}

TEST(Walls, ValidateRejectsNonPlanarPolygon) {
    const std::string err = validate(WallDef::polygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0.1}, {0, 1, 0}}));
    EXPECT_TRUE(contains(err, "plane")) << err;
}

TEST(Walls, ValidateRejectsNonConvexPolygon) {
    // a dart: the vertex (1, 0.5) is a reflex corner
    std::string err = validate(WallDef::polygon({{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {1, 0.5, 0}, {0, 2, 0}}));
    EXPECT_TRUE(contains(err, "convex")) << err;
    // vertices out of order: a bow tie
    err = validate(WallDef::polygon({{0, 0, 0}, {1, 1, 0}, {1, 0, 0}, {0, 1, 0}}));
    EXPECT_NE(err, "");
    // a pentagram turns the same way at every vertex but winds twice: not convex either
    std::vector<Vec3> star;
    for (int k = 0; k < 5; ++k) {
        const double a = 2 * M_PI * ((2 * k) % 5) / 5;
        star.push_back({std::cos(a), std::sin(a), 0});
    }
    err = validate(WallDef::polygon(star));
    EXPECT_TRUE(contains(err, "convex")) << "pentagram accepted";
}

TEST(Walls, ValidateRejectsCollinearAndTooFewVertices) {
    std::string err = validate(WallDef::polygon({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}));
    EXPECT_TRUE(contains(err, "collinear")) << err;
    err = validate(WallDef::polygon({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}}));
    EXPECT_TRUE(contains(err, "collinear")) << err;
    err = validate(WallDef::polygon({{0, 0, 0}, {1, 0, 0}}));
    EXPECT_TRUE(contains(err, "3 vertices")) << err;
}

TEST(Walls, ValidateRejectsMotionStoppingBeforeItStarts) {
    WallDef w = WallDef::plane(0, 0, 1, 0);
    w.motion.velocity = {0, 0, 1};
    w.motion.start = 2;
    w.motion.stop = 1;
    EXPECT_NE(validate(w), "");
    w.motion.stop = 3;
    EXPECT_EQ(validate(w), "");
}

// ---------------------------------------------------------------------------------------------
// Prescribed motion

TEST(Walls, MotionDisplacementWithStartAndStop) {
    WallMotion m;
    m.velocity = {0, -0.1, 0};
    m.start = 0.2;
    m.stop = 0.5;
    // moving only within [0.2, 0.5): displacement = v * (time spent moving in [0, t])
    expect_vec_near(m.displacement(0.1), {0, 0, 0}, 0);
    expect_vec_near(m.displacement(0.3), {0, -0.01, 0}, 1e-16);   // 0.1 s of motion
    expect_vec_near(m.displacement(0.5), {0, -0.03, 0}, 1e-16);   // 0.3 s
    expect_vec_near(m.displacement(10.0), {0, -0.03, 0}, 1e-16);  // stays where it stopped
    expect_vec_near(m.velocity_at(0.1), {0, 0, 0}, 0);
    expect_vec_near(m.velocity_at(0.2), {0, -0.1, 0}, 0);
    expect_vec_near(m.velocity_at(0.49), {0, -0.1, 0}, 0);
    expect_vec_near(m.velocity_at(0.5), {0, 0, 0}, 0);  // stop is exclusive
    // no start given: moving from t = 0 (the defined position is the position at t = 0)
    WallMotion always;
    always.velocity = {1, 2, 3};
    expect_vec_near(always.displacement(0.25), {0.25, 0.5, 0.75}, 1e-16);
    expect_vec_near(always.displacement(0.0), {0, 0, 0}, 0);
}

TEST(Walls, MovedWallIsWhereItsMotionSays) {
    WallDef d = WallDef::rectangle({0, 0, 1}, {1, 0, 0}, {0, 1, 0});
    d.motion.velocity = {0, 0, -2};
    d.motion.start = 0.1;
    Wall w(d);
    w.move_to(0.35);  // moved 0.25 s at 2 m/s down: z = 1 - 0.5 = 0.5
    expect_vec_near(w.reference_point(), {0, 0, 0.5}, 1e-15);
    expect_vec_near(w.vertex(0), {-1, -1, 0.5}, 1e-15);
    expect_vec_near(w.velocity(), {0, 0, -2}, 0);
    EXPECT_NEAR(w.proximity({0.2, 0.3, 0.8}).distance, 0.3, 1e-15);
    Vec3 lo, hi;
    w.bounds(lo, hi);
    expect_vec_near(lo, {-1, -1, 0.5}, 1e-15);
    expect_vec_near(hi, {1, 1, 0.5}, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Wall forces through the World

namespace {

// R = 0.01 m class grains: E = 1e7 Pa, nu = 0.3, rho = 2000 kg/m^3.
MaterialDef grain(double gamma_n, double friction = 0.0) {
    MaterialDef m;
    m.name = "grain";
    m.youngs_modulus = 1e7;
    m.poisson_ratio = 0.3;
    m.gamma_n = gamma_n;
    m.gamma_t = gamma_n;
    m.friction = friction;
    m.density = 2000;
    return m;
}

double mass_of(double r) { return 2000.0 * 4.0 / 3.0 * M_PI * r * r * r; }

}  // namespace

// A particle dropped onto a floor from contact settles; the floor then carries its weight,
// F_wall = -m g z, and at every step F_wall is minus the particle's contact force.
TEST(Walls, FloorCarriesTheWeightOfASettledParticle) {
    WorldConfig c;
    c.dt = 1e-5;
    c.gravity = {0, 0, -9.81};
    c.integrator = IntegratorKind::velocity_verlet;
    World world(c);
    world.add_material(grain(200.0, 0.5));
    world.add_wall(WallDef::plane_through({0, 0, 0}, {0, 0, 1}));
    ParticleDef p;
    p.radius = 0.01;
    p.position = {0.02, -0.03, 0.01};  // touching, at rest
    world.add_particle(p);
    const double m = mass_of(0.01), g = 9.81;
    for (int s = 0; s < 15000; ++s) {  // 0.15 s: the bounce decays as exp(-gamma_n t / 2) = exp(-15)
        world.step();
        // contact force on the particle = its total force minus its weight
        const Vec3 contact = world.particles().force[0] - m * c.gravity;
        const Vec3 on_wall = world.walls()[0].force;
        ASSERT_NEAR(on_wall.z, -contact.z, 1e-15 * (1 + std::abs(contact.z))) << "step " << s;
        ASSERT_NEAR(on_wall.x, -contact.x, 1e-15) << "step " << s;
    }
    // settled: m g = 0.0821841 N down, within the decayed bounce (exp(-15) ~ 3e-7 of m g)
    expect_vec_near(world.walls()[0].force, {0, 0, -m * g}, 1e-5 * m * g);
}

// Several particles on one wall: its force is the sum, its torque the sum of moments about the
// wall's reference point (the origin here): r_c x F with r_c = (x_i, y_i, -h_i/2) and
// F = (0, 0, -W_i) gives (-y_i W_i, x_i W_i, 0).
TEST(Walls, ForcesOfSeveralParticlesOnOneWallSum) {
    WorldConfig c;
    c.dt = 1e-5;
    c.gravity = {0, 0, -9.81};
    World world(c);  // Gear
    world.add_material(grain(200.0, 0.5));
    world.add_wall(WallDef::plane_through({0, 0, 0}, {0, 0, 1}));
    const double radii[] = {0.01, 0.006, 0.015};
    const Vec3 where[] = {{0.0, 0.0, 0}, {0.1, 0.02, 0}, {-0.05, 0.2, 0}};
    double weight = 0;
    Vec3 moment;
    for (int k = 0; k < 3; ++k) {
        ParticleDef p;
        p.radius = radii[k];
        p.position = where[k] + Vec3{0, 0, radii[k]};
        world.add_particle(p);
        const double w = mass_of(radii[k]) * 9.81;
        weight += w;
        moment += Vec3{-where[k].y * w, where[k].x * w, 0};
    }
    world.run(15000);
    const Vec3 f = world.walls()[0].force;
    expect_vec_near(f, {0, 0, -weight}, 1e-5 * weight);  // 3 weights: 0.0822 + 0.0177 + 0.2774 N
    Vec3 sum;
    for (int k = 0; k < 3; ++k) sum += world.particles().force[k] - world.particles().mass[k] * c.gravity;
    expect_vec_near(f, -sum, 1e-15);
    expect_vec_near(world.walls()[0].torque, moment, 1e-5 * norm(moment));
}

// The wall's velocity enters the relative velocity. A particle at rest, overlapping a wall by
// h0 = 1e-5 m, the wall moving at V = 0.1 m/s towards it. At the initial state
// (Taylor evaluates forces there): elastic 4/3 E* sqrt(R) h0^1.5 = 0.02316687 N, and normal
// damping -gamma_n m v_n with v_n = (v_i - v_wall) . n = -V: +gamma_n m V = 50 * 8.37758e-3 *
// 0.1 = 0.04188790 N. A wall at rest gives the elastic part only.
TEST(Walls, MovingWallVelocityEntersDamping) {
    const double elastic = 0.023166869305262856, damping = 0.04188790204786391;
    for (double v : {0.1, 0.0}) {
        WorldConfig c;
        c.dt = 1e-6;
        c.integrator = IntegratorKind::taylor;
        World world(c);
        world.add_material(grain(50.0, 0.5));
        WallDef w = WallDef::plane_through({0, 0, 0}, {1, 0, 0});
        w.motion.velocity = {v, 0, 0};
        world.add_wall(w);
        ParticleDef p;
        p.radius = 0.01;
        p.position = {0.01 - 1e-5, 0.0, 0.0};
        world.add_particle(p);
        world.step();
        const double expected = elastic + (v > 0 ? damping : 0.0);
        expect_vec_near(world.particles().force[0], {expected, 0, 0}, 1e-12);
        expect_vec_near(world.walls()[0].force, {-expected, 0, 0}, 1e-12);
    }
}

// Elastically, a wall of infinite mass moving at V into a particle at rest sends it off at 2V
// (in the wall's frame the particle comes in at V and leaves at V).
TEST(Walls, MovingWallPushesRestingParticleToTwiceItsSpeed) {
    WorldConfig c;
    // T_c at V = 0.1 m/s: h_max = (15 m V^2 / (16 E* sqrt R))^(2/5) = 1.154e-4 m, T_c = 2.94 h_max/V
    // = 3.4 ms; dt = 1e-5 s is T_c/340
    c.dt = 1e-5;
    c.integrator = IntegratorKind::velocity_verlet;
    c.law.tangential = TangentialModel::none;
    World world(c);
    world.add_material(grain(0.0));
    WallDef w = WallDef::plane_through({0, 0, 0}, {1, 0, 0});
    w.motion.velocity = {0.1, 0, 0};
    world.add_wall(w);
    ParticleDef p;
    p.radius = 0.01;
    p.position = {0.01, 0.0, 0.0};  // just touching
    world.add_particle(p);
    world.run(1000);  // 10 ms, three contact times
    EXPECT_EQ(world.contact_stats().wall_contacts, 0u);
    EXPECT_NEAR(world.particles().velocity[0].x, 0.2, 1e-4);
    EXPECT_NEAR(world.walls()[0].displacement().x, 0.1 * world.time(), 1e-12);
}

// A floor sliding sideways at V under a resting sphere drags it by kinetic friction: while the
// contact slips, a = mu g along the floor's motion (friction mu m g is the only horizontal force).
// The floor's torque is that of its force at the contact point C = x - (R - h/2) z (eq 5),
// about its reference point, which moves with it: the friction's lever arm is C's height -h/2.
TEST(Walls, SlidingFloorDragsParticleByFriction) {
    WorldConfig c;
    c.dt = 1e-5;
    c.gravity = {0, 0, -9.81};
    c.integrator = IntegratorKind::velocity_verlet;  // positions stay where the forces were evaluated
    World world(c);
    world.add_material(grain(200.0, 0.4));
    WallDef floor = WallDef::plane_through({0, 0, 0}, {0, 0, 1});
    floor.motion.velocity = {0, 1.0, 0};
    world.add_wall(floor);
    ParticleDef p;
    p.radius = 0.01;
    // resting overlap (m g / (4/3 E* sqrt R))^(2/3) = 2.326e-5 m
    p.position = {0, 0, 0.01 - 2.3260203455172344e-05};
    world.add_particle(p);
    // slip speed falls at (1 + 2.5) mu g = 13.7 m/s^2: the contact slides for 1/13.7 = 73 ms
    world.run(500);
    const double t0 = world.time(), v0 = world.particles().velocity[0].y;
    world.run(3000);
    EXPECT_EQ(world.contact_stats().sliding, 1u);
    const double a = (world.particles().velocity[0].y - v0) / (world.time() - t0);
    EXPECT_NEAR(a, 0.4 * 9.81, 0.01 * 0.4 * 9.81);
    EXPECT_NEAR(world.particles().velocity[0].x, 0.0, 1e-9);
    const Wall& w = world.walls()[0];
    const Vec3 x = world.particles().position[0];
    EXPECT_NEAR(w.reference_point().y, world.time(), 1e-12);  // the floor moved 1 m/s * t
    const double h = 0.01 - x.z;
    const Vec3 contact_point = x - Vec3{0, 0, 0.01 - 0.5 * h};
    // |torque| ~ 3e-3 N m; taking the centre instead of C would change it by R |F_y| = 3e-4 N m
    expect_vec_near(w.torque, cross(contact_point - w.reference_point(), w.force), 1e-12);
    EXPECT_NEAR(w.force.y, -0.4 * world.particles().mass[0] * 9.81, 1e-3 * 0.4 * 0.0822);
}

// A polygon is two-sided: a particle under a horizontal rectangle is pushed down, one above up.
TEST(Walls, PolygonPushesFromBothSides) {
    for (double side : {1.0, -1.0}) {
        WorldConfig c;
        c.dt = 1e-6;
        c.integrator = IntegratorKind::taylor;
        c.law.tangential = TangentialModel::none;
        World world(c);
        world.add_material(grain(0.0));
        world.add_wall(WallDef::rectangle({0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}));
        ParticleDef p;
        p.radius = 0.01;
        p.position = {0.02, 0.03, side * (0.01 - 1e-5)};
        world.add_particle(p);
        world.step();
        expect_vec_near(world.particles().force[0], {0, 0, side * 0.023166869305262856}, 1e-12);
    }
}

TEST(Walls, ValidateRejectsRepeatedVertices) {
    using namespace demmat;
    // a ring closed by repeating its first vertex would give a zero-length edge with no normal
    const auto closed = WallDef::polygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}});
    EXPECT_NE(validate(closed).find("repeated vertex"), std::string::npos);
    EXPECT_TRUE(validate(WallDef::polygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}})).empty());
}
