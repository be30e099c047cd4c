// Walls that turn and move along profiles (geometry/wall.hpp): the closed forms of each motion
// profile, the pose applied to planes, polygons and meshes, the contact velocity v + omega x r,
// the torque about the axis, exact restarts, and a sphere carried up a turning drum to the
// friction angle.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "demmat/core/binary_io.hpp"
#include "demmat/geometry/mesh.hpp"
#include "demmat/geometry/wall.hpp"
#include "demmat/io/scenario.hpp"
#include "demmat/sim/world.hpp"

using namespace demmat;

namespace {

void expect_vec_near(const Vec3& a, const Vec3& b, double tol) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

// Rodrigues' formula: the rotation by angle about a unit axis, written independently of the
// quaternions the wall uses.
Vec3 rodrigues(const Vec3& v, const Vec3& axis, double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    return c * v + s * cross(axis, v) + (1 - c) * dot(axis, v) * axis;
}

MaterialDef grain(double friction, double gamma = 0.0) {
    MaterialDef m;
    m.name = "grain";
    m.youngs_modulus = 1e7;
    m.poisson_ratio = 0.3;
    m.friction = friction;
    m.gamma_n = gamma;
    m.gamma_t = gamma;
    m.density = 2000.0;
    return m;
}

// A closed cylinder's side as n flat faces: radius r about the y axis, y in [-half, half].
std::vector<std::vector<Vec3>> drum_faces(double r, double half, int n) {
    std::vector<std::vector<Vec3>> faces;
    for (int k = 0; k < n; ++k) {
        const double a = 2 * M_PI * k / n, b = 2 * M_PI * (k + 1) / n;
        const Vec3 p{r * std::cos(a), 0, r * std::sin(a)}, q{r * std::cos(b), 0, r * std::sin(b)};
        faces.push_back({p + Vec3{0, -half, 0}, q + Vec3{0, -half, 0}, q + Vec3{0, half, 0}, p + Vec3{0, half, 0}});
    }
    return faces;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Profiles: closed forms

// x(t) = A [sin(2 pi f (t - t0) + phase) - sin(phase)] while moving (t0 = start = origin),
// still outside [start, stop). Values are ~1e-2 m: 1e-15 is a few ulps of round-off.
TEST(WallMotion, SineTranslationIsItsClosedForm) {
    WallMotion m;
    m.translation.kind = RateProfile::Kind::sine;
    m.translation.amplitude = {0, 0.01, 0.02};
    m.translation.frequency = 3;
    m.translation.phase = 0.4;
    m.start = m.origin = 0.5;
    m.stop = 2.0;
    ASSERT_EQ(validate(m), "");
    const double w = 2 * M_PI * 3;
    for (double t : {0.0, 0.3, 0.5, 0.61, 1.0, 1.77, 2.0, 3.5}) {
        const double tau = std::clamp(t, 0.5, 2.0) - 0.5;
        expect_vec_near(m.displacement(0.0, t), m.translation.amplitude * (std::sin(w * tau + 0.4) - std::sin(0.4)),
                        1e-15);
        const Vec3 v = (t >= 0.5 && t < 2.0) ? m.translation.amplitude * (w * std::cos(w * (t - 0.5) + 0.4)) : Vec3{};
        expect_vec_near(m.velocity_at(t), v, 1e-14);
    }
    // pieces add up, and the velocity is the derivative of the displacement: a central
    // difference over +-1e-5 s errs by A w^3 e^2 / 6 = 2e-9 m/s
    expect_vec_near(m.displacement(0.0, 0.8) + m.displacement(0.8, 1.4), m.displacement(0.0, 1.4), 1e-16);
    const double e = 1e-5;
    expect_vec_near((m.displacement(0.0, 1.2 + e) - m.displacement(0.0, 1.2 - e)) / (2 * e), m.velocity_at(1.2), 1e-8);
}

// A table of rates, linear in between and held beyond the ends: the integral by hand.
// times 0, 1, 3 s; rates (0,0,0), (2,0,0), (2,0,-1) m/s.
TEST(WallMotion, TableTranslationIntegratesTrapezoids) {
    WallMotion m;
    m.translation.kind = RateProfile::Kind::table;
    m.translation.times = {0, 1, 3};
    m.translation.rates = {{0, 0, 0}, {2, 0, 0}, {2, 0, -1}};
    ASSERT_EQ(validate(m), "");
    expect_vec_near(m.velocity_at(-1.0), {0, 0, 0}, 0);  // held at the first rate
    expect_vec_near(m.velocity_at(0.5), {1, 0, 0}, 1e-15);
    expect_vec_near(m.velocity_at(2.0), {2, 0, -0.5}, 1e-15);
    expect_vec_near(m.velocity_at(5.0), {2, 0, -1}, 0);  // held at the last
    expect_vec_near(m.displacement(0.0, 0.5), {0.25, 0, 0}, 1e-15);    // int 2 t dt over [0, 0.5]
    expect_vec_near(m.displacement(0.0, 2.0), {3, 0, -0.25}, 1e-15);   // 1 + 2; -int (t-1)/2 over [1, 2]
    expect_vec_near(m.displacement(0.0, 3.0), {5, 0, -1}, 1e-15);
    expect_vec_near(m.displacement(0.0, 4.0), {7, 0, -2}, 1e-15);      // + 1 s at (2, 0, -1)
    expect_vec_near(m.displacement(0.5, 2.0), {2.75, 0, -0.25}, 1e-15);
    // the same table counted from origin = start = 10 s (as a stage starting at 10 s has it)
    WallMotion later = m;
    later.start = later.origin = 10.0;
    expect_vec_near(later.displacement(0.0, 12.0), {3, 0, -0.25}, 1e-14);
    expect_vec_near(later.velocity_at(9.0), {0, 0, 0}, 0);  // not started: at rest
    // refused: times out of order, one point, rates along several axes for a rotation
    WallMotion bad = m;
    bad.translation.times = {0, 2, 1};
    EXPECT_NE(validate(bad).find("increase"), std::string::npos) << validate(bad);
    bad.translation.times = {0};
    bad.translation.rates = {{1, 0, 0}};
    EXPECT_NE(validate(bad).find("two points"), std::string::npos) << validate(bad);
    WallMotion turn;
    turn.rotation.kind = RateProfile::Kind::table;
    turn.rotation.times = {0, 1};
    turn.rotation.rates = {{0, 0, 1}, {0, 1, 1}};
    EXPECT_NE(validate(turn).find("one axis"), std::string::npos) << validate(turn);
    turn.rotation.rates = {{0, 0, 1}, {0, 0, -3}};  // one axis, either sense
    EXPECT_EQ(validate(turn), "");
}

// ---------------------------------------------------------------------------------------------
// The pose on the geometry

// A square turning about a generic axis through a pivot off its centre, while translating:
// every vertex at c + T + R (p - c), R by Rodrigues; the normal turned; the nearest distance
// of a point above the face as for the moved square. 1e-14: unit-sized coordinates.
TEST(WallMotion, TurningPolygonIsWhereItsPoseSays) {
    WallDef d = WallDef::rectangle({1, 0, 0}, {0.5, 0, 0}, {0, 0.5, 0});
    const Vec3 axis = Vec3{1, 2, 3} / std::sqrt(14.0), pivot{0.2, -0.1, 0.3};
    d.pivot = pivot;
    d.motion.angular_velocity = 1.5 * axis;
    d.motion.velocity = {0, 0, 0.1};
    Wall w(d);
    const double t = 0.7, angle = 1.5 * t;
    w.move_to(t);
    const Vec3 T{0, 0, 0.1 * t};
    for (std::size_t k = 0; k < 4; ++k)
        expect_vec_near(w.vertex(k), pivot + T + rodrigues(d.vertices[k] - pivot, axis, angle), 1e-14);
    expect_vec_near(w.unit_normal(), rodrigues({0, 0, 1}, axis, angle), 1e-15);
    expect_vec_near(w.reference_point(), pivot + T + rodrigues(Vec3{1, 0, 0} - pivot, axis, angle), 1e-14);
    expect_vec_near(w.pivot(), pivot + T, 0);
    // a point 0.3 off the face's centre along the turned normal is 0.3 away, pushed along it
    const Vec3 probe = w.reference_point() + 0.3 * w.unit_normal();
    const WallProximity near = w.proximity(probe);
    EXPECT_NEAR(near.distance, 0.3, 1e-14);
    expect_vec_near(near.normal, w.unit_normal(), 1e-14);
    // to_body undoes to_world
    expect_vec_near(w.to_body(w.to_world({0.3, -0.4, 0.9})), {0.3, -0.4, 0.9}, 1e-15);
    // the rebuild bound covers what each vertex travelled
    const Wall::Placement then = w.placement();
    w.move_to(t + 0.01);
    Wall back(d);
    back.move_to(t);
    for (std::size_t k = 0; k < 4; ++k) EXPECT_LE(norm(w.vertex(k) - back.vertex(k)), w.travel_since(then));
}

// A plane tilting about a horizontal axis in it, and a mesh turning about its own axis: the
// plane's point and normal, the mesh's contacts and nearest point, all turned.
TEST(WallMotion, TurningPlaneAndMeshFollowTheirRotation) {
    WallDef plane = WallDef::plane_through({0, 0, 0}, {0, 0, 1});
    plane.pivot = Vec3{0, 0, 0};
    plane.motion.angular_velocity = {0.5, 0, 0};  // tilts about x
    Wall p(plane);
    p.move_to(0.6);  // 0.3 rad
    const Vec3 n = rodrigues({0, 0, 1}, {1, 0, 0}, 0.3);
    expect_vec_near(p.unit_normal(), n, 1e-15);
    EXPECT_NEAR(p.proximity({0.4, 1, 2}).distance, dot(Vec3{0.4, 1, 2}, n), 1e-15);
    // its rebuild bound is infinite once it has turned: an infinite plane moves far points far
    EXPECT_TRUE(std::isinf(p.travel_since(Wall::Placement{})));

    // an L of two faces turned by 90 degrees about z through the origin: the face that was
    // the x = 1 wall (normal -x) is now the y = 1 wall (normal -y)
    WallDef mesh = WallDef::from_mesh(Mesh::from_polygons(
        {{{1, -1, -1}, {1, 1, -1}, {1, 1, 1}, {1, -1, 1}}, {{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}}}));
    mesh.pivot = Vec3{0, 0, 0};
    mesh.motion.angular_velocity = {0, 0, M_PI / 2};
    Wall m(mesh);
    m.move_to(1.0);
    MeshContact found[kMaxMeshContacts];
    const std::size_t count = m.mesh_contacts({0.1, 0.995, 0.2}, 0.01, found);
    ASSERT_EQ(count, 1u);
    EXPECT_NEAR(found[0].distance, 0.005, 1e-14);
    expect_vec_near(found[0].normal, {0, -1, 0}, 1e-15);
    const WallProximity near = m.proximity({0.1, 0.9, 0.2});
    EXPECT_NEAR(near.distance, 0.1, 1e-14);
    expect_vec_near(near.normal, {0, -1, 0}, 1e-15);
    EXPECT_TRUE(m.mesh_within({0.1, 0.995, 0.2}, 0.01));
    EXPECT_FALSE(m.mesh_within({0.1, -0.995, 0.2}, 0.01));  // where the y = -1 face was
    Vec3 lo, hi;
    m.bounds(lo, hi);
    EXPECT_LE(lo.y, -1.0 + 1e-12);  // the box holds the turned faces
    EXPECT_GE(hi.y, 1.0 - 1e-12);
    for (std::size_t k = 0; k < m.vertex_count(); ++k)
        expect_vec_near(m.vertex(k), rodrigues(m.mesh()->vertex(k), {0, 0, 1}, M_PI / 2), 1e-15);
}

// Sine and table rotations: the angle is the closed-form integral of the rate about the one axis.
TEST(WallMotion, SineAndTableRotationsTurnByTheirAngle) {
    WallDef d = WallDef::rectangle({1, 0, 0}, {0.2, 0, 0}, {0, 0.2, 0});
    d.pivot = Vec3{0, 0, 0};
    d.motion.rotation.kind = RateProfile::Kind::sine;
    d.motion.rotation.amplitude = {0, 0, 0.3};  // rad, about z
    d.motion.rotation.frequency = 1.0;
    d.motion.rotation.phase = 0.2;
    Wall w(d);
    for (double t : {0.1, 0.45, 1.3}) {
        w.move_to(t);
        const double angle = 0.3 * (std::sin(2 * M_PI * t + 0.2) - std::sin(0.2));
        expect_vec_near(w.vertex(0), rodrigues(d.vertices[0], {0, 0, 1}, angle), 1e-15);
        expect_vec_near(w.angular_velocity(), {0, 0, 0.3 * 2 * M_PI * std::cos(2 * M_PI * t + 0.2)}, 1e-14);
    }
    d.motion.rotation.kind = RateProfile::Kind::table;
    d.motion.rotation.times = {0, 1};
    d.motion.rotation.rates = {{0, 0, 0}, {0, 0, 2}};
    Wall tab(d);
    tab.move_to(2.0);  // 1 rad over the ramp, then 2 rad at 2 rad/s
    expect_vec_near(tab.vertex(2), rodrigues(d.vertices[2], {0, 0, 1}, 3.0), 1e-14);
}

// A stage that changes the axis composes the rotations: R = Rx(2 (t - 1)) Rz(1) after t = 1,
// and the wall does not jump at the change (the same bits before and after set_motion).
TEST(WallMotion, SetMotionComposesRotationsWithoutAJump) {
    WallDef d = WallDef::rectangle({1, 0, 0}, {0.2, 0, 0}, {0, 0.2, 0});
    d.pivot = Vec3{0, 0, 0};
    d.motion.angular_velocity = {0, 0, 1};
    Wall w(d);
    w.move_to(1.0);
    const Vec3 before = w.vertex(1);
    WallMotion next;
    next.angular_velocity = {2, 0, 0};
    next.start = next.origin = 1.0;
    w.set_motion(next, 1.0);
    EXPECT_EQ(w.vertex(1), before);
    w.move_to(1.5);
    expect_vec_near(w.vertex(1), rodrigues(rodrigues(d.vertices[1], {0, 0, 1}, 1.0), {1, 0, 0}, 1.0), 1e-15);
    // and a motion state restored into a fresh wall puts it at the same bits
    Wall fresh(d);
    fresh.restore_motion_state(w.motion_state(), 1.5);
    for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(fresh.vertex(k), w.vertex(k));
    EXPECT_EQ(fresh.rotation(), w.rotation());
}

// ---------------------------------------------------------------------------------------------
// Contact velocity and torque through the force pass

// A sphere at rest touching a turntable (a plane turning about its own normal, a polygon, and
// a mesh square, each turning at 3 rad/s about z through the origin): the contact's relative
// velocity is -omega x (C - pivot), C = x - (R - h/2) n the contact point. 1e-15: m/s ~ 0.1.
TEST(WallMotion, ContactVelocityIsOmegaCrossR) {
    const double R = 0.01, h = 1e-4, w = 3.0;
    const Vec3 x{0.05, 0.02, R - h};
    for (int shape = 0; shape < 3; ++shape) {
        WorldConfig c;
        c.gravity = {0, 0, 0};
        c.dt = 1e-6;
        World world(c);
        world.add_material(grain(0.5));
        WallDef d = shape == 0   ? WallDef::plane_through({0, 0, 0}, {0, 0, 1})
                    : shape == 1 ? WallDef::rectangle({0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0})
                                 : WallDef::from_mesh(Mesh::from_polygons(
                                       {{{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}}}));
        d.pivot = Vec3{0, 0, 0};
        d.motion.angular_velocity = {0, 0, w};
        world.add_wall(d);
        ParticleDef p;
        p.radius = R;
        p.position = x;
        world.add_particle(p);
        const ContactArrays contacts = world.contacts();
        for (std::size_t k = 0; k < contacts.size(); ++k) {
            ASSERT_EQ(contacts.partner[k], -1);
            const Vec3 contact_point = contacts.point[k];
            EXPECT_NEAR(contact_point.z, -0.5 * h, 1e-18);
            expect_vec_near(contacts.velocity[k], -cross(Vec3{0, 0, w}, contact_point), 1e-15);
            expect_vec_near(contacts.velocity[k], {w * 0.02, -w * 0.05, 0}, 1e-15);
        }
        EXPECT_EQ(contacts.size(), 1u) << "shape " << shape;
    }
}

// A paddle (two faces of one mesh, off its axis), turned by 0.6 rad and turning at 2 rad/s about
// z, with spheres pressed on both faces, some moving: the torque about the axis that the wall
// reports equals the sum of (C - pivot) x F over its contacts, taken along the axis, F the force
// on the wall (normal and, from the relative velocity omega x r, tangential). The pivot lies far
// from the paddle's centroid, so a torque about the wrong point would differ by about
// |centroid - pivot| |F| ~ 0.05 |F|. 1e-12 of sum |r| |F|: round-off of a few sums.
TEST(WallMotion, AxisTorqueIsTheSumOfMomentsAboutTheAxis) {
    WorldConfig c;
    c.gravity = {0, 0, -9.81};
    c.dt = 2e-5;
    World world(c);
    world.add_material(grain(0.4, 100.0));
    WallDef d = WallDef::from_mesh(Mesh::from_polygons({{{0.02, -0.01, -0.02}, {0.08, -0.01, -0.02}, {0.08, -0.01, 0.02},
                                                          {0.02, -0.01, 0.02}},
                                                         {{0.08, -0.01, -0.02}, {0.08, 0.03, -0.02}, {0.08, 0.03, 0.02},
                                                          {0.08, -0.01, 0.02}}}));
    d.name = "paddle";
    d.pivot = Vec3{0, 0, 0};
    d.axis = {0, 0, 1};
    d.motion.angular_velocity = {0, 0, 2.0};
    world.add_wall(d);
    Wall& paddle = world.wall(0);
    paddle.restore_motion_state({d.motion, 0.0, Vec3{}, quat_from_rotation_vector({0, 0, 0.6})}, 0.0);
    const double R = 0.005, h = 2e-5;
    // (point on a face, the face's outward normal, as defined), each sphere pressed on it by h
    const std::vector<std::pair<Vec3, Vec3>> spots = {{{0.03, -0.01, 0.0}, {0, -1, 0}},
                                                      {{0.06, -0.01, 0.01}, {0, -1, 0}},
                                                      {{0.05, -0.01, -0.01}, {0, 1, 0}},
                                                      {{0.08, 0.01, 0.005}, {1, 0, 0}}};
    for (std::size_t k = 0; k < spots.size(); ++k) {
        ParticleDef p;
        p.radius = R;
        p.position = paddle.to_world(spots[k].first + (R - h) * spots[k].second);
        p.velocity = {0.01 * static_cast<double>(k), -0.02, 0.005};
        world.add_particle(p);
    }
    double expected = 0, scale = 0;
    int contacts = 0, tangential = 0;
    const Wall& wall = world.walls()[0];
    const ContactArrays found = world.contacts();
    for (std::size_t k = 0; k < found.size(); ++k) {
        if (found.partner[k] >= 0) continue;
        ++contacts;
        const Vec3 &f = found.force[k], arm = found.point[k] - wall.pivot();
        expected += dot(cross(arm, -f), wall.def().axis);
        scale += norm(arm) * norm(f);
        if (norm(f - dot(f, found.normal[k]) * found.normal[k]) > 1e-3 * norm(f)) ++tangential;
    }
    ASSERT_EQ(contacts, 4);
    EXPECT_GT(tangential, 0);
    EXPECT_NEAR(wall.axis_torque(), expected, 1e-12 * scale);
    // and it is not the torque about the reference point (what tz says)
    EXPECT_GT(std::abs(wall.axis_torque() - wall.torque.z), 1e-2 * std::abs(expected));
}

// ---------------------------------------------------------------------------------------------
// A sphere carried up a turning drum

// A drum of radius 0.1 m about the y axis (720 faces of one mesh) turning at omega = 2 rad/s;
// inside it one sphere (R = 5 mm, mu = 0.5) that turns with the drum as a block stuck to it
// would: its spin held at omega (inv_inertia = 0), starting with the drum's velocity at its
// centre, so the contact starts at rest. While it sticks it rides with the wall, a circle of
// radius rho about the axis, so the wall must supply its centripetal acceleration omega^2 rho:
// at the angle alpha of the contact normal from the vertical, N = m (g cos(alpha) + omega^2 rho)
// and F_t = m g sin(alpha). It slips once F_t = mu N:
//     sin(alpha) - mu cos(alpha) = mu Fr,  Fr = omega^2 rho / g,
//     alpha_s = atan(mu) + asin(mu Fr / sqrt(1 + mu^2)),
// atan(mu) = 26.57 degrees for a slow drum, here 0.0173 rad (1 degree) more. The angle measured
// is the contact normal's (the face the sphere sits on), so the faceting does not enter.
// Tolerance 3e-4 rad: while it sticks the spring stretches as F_t grows, a creep
// v_t = m g omega cos(alpha) / k_t ~ 1e-5 m/s whose viscous force gamma_t m v_t shifts the slip by
// up to 2e-4 rad (the measured error is 6e-5 rad), and the normal vibration of the start has
// decayed as exp(-gamma_n t / 2) ~ e^-25; leaving out the wall's velocity (omega x r) would never lift it, and leaving out the
// centripetal term would put the slip 0.017 rad lower.
// Why held spin: a sphere whose spin stays zero cannot stick to a turning wall at all (its
// contact point would move at omega rho, the wall's at omega (rho + R)); one free to roll is not
// carried up either: in steady rolling no torque acts on it, so no friction does, and it swings
// about the bottom as a pendulum.
TEST(WallMotion, SphereOnATurningDrumSlipsAtTheFrictionAngle) {
    const double Rd = 0.1, R = 0.005, mu = 0.5, omega = 2.0, g = 9.81;
    WorldConfig c;
    c.gravity = {0, 0, -g};
    c.dt = 5e-5;  // T_c ~ 2.2 ms at rest: ~40 steps
    World world(c);
    world.add_material(grain(mu, 200.0));
    WallDef drum = WallDef::from_mesh(Mesh::from_polygons(drum_faces(Rd, 0.02, 720)));
    drum.name = "drum";
    drum.pivot = Vec3{0, 0, 0};
    drum.axis = {0, 1, 0};
    drum.motion.angular_velocity = {0, omega, 0};
    world.add_wall(drum);
    ParticleDef p;
    p.radius = R;
    // at the bottom, on the middle of a face (the bottom itself is an edge, where a sphere in
    // the concave fold would touch two faces), at about its resting overlap (7.3e-6 m):
    // (m g / (4/3 E* sqrt R))^(2/3)
    const double phi = 1.5 * M_PI + M_PI / 720, rho0 = Rd * std::cos(M_PI / 720) - R + 7.3e-6;
    p.position = {rho0 * std::cos(phi), 0, rho0 * std::sin(phi)};
    p.angular_velocity = {0, omega, 0};
    p.velocity = cross(p.angular_velocity, p.position);
    world.add_particle(p);
    world.particles().inv_inertia[0] = 0.0;  // its spin stays omega
    world.state_changed();
    // (omega about +y carries the bottom towards -x: the sphere rides up the -x side)
    const auto normal_angle = [&] {
        const ContactArrays c = world.contacts();
        EXPECT_EQ(c.size(), 1u);
        const Vec3 n = c.empty() ? Vec3{} : c.normal.back();
        return std::atan2(n.x, n.z);
    };
    const double atan_mu = std::atan(mu);
    double slip_angle = -1, rho = 0;
    for (int s = 0; s < 40000 && slip_angle < 0; ++s) {  // slip expected after ~0.24 s
        world.step();
        if (world.contact_stats().sliding == 0) continue;
        const double a = normal_angle();
        // sticking until then: no slip on the way up
        ASSERT_GT(a, atan_mu - 0.01) << "slipped early, at t = " << world.time();
        const Vec3 x = world.particles().position[0];
        rho = std::sqrt(x.x * x.x + x.z * x.z);
        slip_angle = a;
    }
    ASSERT_GT(slip_angle, 0) << "never slipped";
    const double fr = omega * omega * rho / g;
    const double expected = atan_mu + std::asin(mu * fr / std::sqrt(1 + mu * mu));
    EXPECT_NEAR(slip_angle, expected, 3e-4) << "Fr = " << fr << ", atan(mu) = " << atan_mu;
}

// ---------------------------------------------------------------------------------------------
// Scenario keys

namespace {

const std::string kScene = R"(
[simulation]
dt = 1e-5
duration = 0.01
[materials.grain]
E = 1e7
nu = 0.3
mu = 0.5
density = 2500.0
[[particles]]
kind = "list"
material = "grain"
positions = [[0.0, 0.0, 0.01]]
radius = 0.005
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "grain"
[[walls]]
name = "paddle"
type = "rectangle"
center = [0.0, 0.0, 0.05]
u = [0.02, 0.0, 0.0]
v = [0.0, 0.0, 0.01]
material = "grain"
MOTION
[[stages]]
name = "stir"
duration = 0.01
STAGE
)";

std::string scene(const std::string& motion, const std::string& stage = "") {
    std::string s = kScene;
    s.replace(s.find("MOTION"), 6, motion);
    s.replace(s.find("STAGE"), 5, stage);
    return s;
}

// The ScenarioError of a scene, checked to name the key.
std::string scenario_error(const std::string& text, const std::string& key) {
    try {
        (void)io::parse_scenario(text, "case.toml");
    } catch (const io::ScenarioError& e) {
        EXPECT_EQ(e.key(), key) << e.what();
        return e.what();
    }
    ADD_FAILURE() << "no error (key " << key << ")";
    return {};
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(WallMotion, ScenarioReadsProfilesPivotAndAxis) {
    const auto s = io::parse_scenario(
        scene("motion = { axis_point = [0.0, 0.0, 0.04], angular_velocity = [0.0, 0.0, -2.0], "
              "sine = { amplitude = [0.0, 0.0, 0.003], frequency = 5.0, phase = 0.5 }, start = 0.002 }"),
        "case.toml");
    const WallDef& w = s.walls[1];
    EXPECT_EQ(w.motion.angular_velocity, (Vec3{0, 0, -2}));
    ASSERT_EQ(w.motion.translation.kind, RateProfile::Kind::sine);
    EXPECT_EQ(w.motion.translation.amplitude, (Vec3{0, 0, 0.003}));
    EXPECT_EQ(w.motion.translation.frequency, 5.0);
    EXPECT_EQ(w.motion.translation.phase, 0.5);
    EXPECT_EQ(w.motion.origin, 0.002);  // the sine counts from the start
    ASSERT_TRUE(w.pivot.has_value());
    EXPECT_EQ(*w.pivot, (Vec3{0, 0, 0.04}));
    EXPECT_EQ(w.axis, (Vec3{0, 0, -1}));  // the torque column's axis: the rotation's
    EXPECT_EQ(s.walls[0].axis, Vec3{});  // the floor does not turn: no column

    // a stage's override: a table of angular velocities about the same axis, times from its start
    const auto t = io::parse_scenario(
        scene("", "walls = { paddle = { angular_velocity_table = { time = [0.0, 0.005], "
                  "angular_velocity = [[0.0, 0.0, 0.0], [0.0, 0.0, 4.0]] }, velocity = [0.0, 0.0, -0.1] } }"),
        "case.toml");
    const WallMotion& m = t.stages[0].wall_motion.at("paddle");
    ASSERT_EQ(m.rotation.kind, RateProfile::Kind::table);
    EXPECT_EQ(m.rotation.times, (std::vector<double>{0.0, 0.005}));
    EXPECT_EQ(m.velocity, (Vec3{0, 0, -0.1}));
    EXPECT_EQ(m.start, 0.0);
    EXPECT_EQ(t.walls[1].axis, (Vec3{0, 0, 1}));  // from the stage: the wall's own motion does not turn
}

TEST(WallMotion, ScenarioRefusesBadMotionsNamingTheKey) {
    EXPECT_TRUE(has(scenario_error(scene("motion = { velocity = [0.0, 0.0, 1.0], sine = { amplitude = [0.0, 0.0, 1.0], "
                                         "frequency = 1.0 } }"),
                                   "walls[1].motion.sine"),
                    "give one of velocity, sine and velocity_table"));
    EXPECT_TRUE(has(scenario_error(scene("motion = { sine = { amplitude = [0.0, 0.0, 1.0] } }"),
                                   "walls[1].motion.sine.frequency"),
                    "required"));
    EXPECT_TRUE(has(scenario_error(scene("motion = { sine = { amplitude = [0.0, 0.0, 1.0], frequency = -2.0 } }"),
                                   "walls[1].motion.sine.frequency"),
                    "Hz"));
    EXPECT_TRUE(has(scenario_error(scene("motion = { velocity_table = { time = [0.0, 0.2, 0.1], velocity = [[0.0, 0.0, "
                                         "0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]] } }"),
                                   "walls[1].motion.velocity_table.time"),
                    "increase strictly"));
    EXPECT_TRUE(has(scenario_error(scene("motion = { velocity_table = { time = [0.0, 0.2], velocity = [[0.0, 0.0, 0.0]] "
                                         "} }"),
                                   "walls[1].motion.velocity_table.velocity"),
                    "one velocity per time"));
    EXPECT_TRUE(has(scenario_error(scene("motion = { angular_velocity_table = { time = [0.0, 0.2], angular_velocity = "
                                         "[[0.0, 0.0, 1.0], [1.0, 0.0, 1.0]] } }"),
                                   "walls[1].motion.angular_velocity_table.angular_velocity"),
                    "one axis"));
    // a stage gives no start, stop or pivot of its own, turns the wall about its one axis, and
    // says what the wall does
    scenario_error(scene("", "walls = { paddle = { velocity = [0.0, 0.0, 1.0], start = 0.1 } }"),
                   "stages[0].walls.paddle.start");
    EXPECT_TRUE(has(scenario_error(scene("motion = { angular_velocity = [0.0, 0.0, 1.0] }",
                                         "walls = { paddle = { angular_velocity = [1.0, 0.0, 0.0] } }"),
                                   "stages[0].walls.paddle.angular_velocity"),
                    "one axis"));
    EXPECT_TRUE(has(scenario_error(scene("", "walls = { paddle = { } }"), "stages[0].walls.paddle.velocity"),
                    "is required"));
}
