// Mesh walls (geometry/mesh.hpp): a mesh, and a tool of several flat faces, is one wall whose
// contacts are found per closest feature and counted once. Each test compares the mesh with
// the planes a sphere would feel in its place, through the World (one step of the force pass,
// or a whole slide), so that the contact count, the force, the torque and the tangential
// history are all checked as a run sees them.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "demmat/core/binary_io.hpp"
#include "demmat/geometry/mesh.hpp"
#include "demmat/geometry/wall.hpp"
#include "demmat/sim/world.hpp"

#include "memory_state.hpp"

using namespace demmat;

namespace {

using Faces = std::vector<std::vector<Vec3>>;

constexpr double kR = 0.01;       // sphere radius, m
constexpr double kH = 1e-4;       // overlap of the probes, m

MaterialDef grain(double friction = 0.3) {
    MaterialDef m;
    m.name = "grain";
    m.youngs_modulus = 1e7;
    m.poisson_ratio = 0.3;
    m.friction = friction;
    m.density = 2000.0;
    return m;
}

// The mesh as one wall. (The force on "the mesh" is read as the sum over all walls of a world
// that holds nothing else, so that the same test body measures any way of making the mesh.)
void add_mesh(World& world, const Faces& faces, const WallMotion& motion = {}) {
    WallDef w = WallDef::from_mesh(Mesh::from_polygons(faces));
    w.name = "mesh";
    w.motion = motion;
    world.add_wall(w);
}

Vec3 walls_force(const World& w) {
    Vec3 f;
    for (const auto& wall : w.walls()) f += wall.force;
    return f;
}

World make_world(const WorldConfig& c = {}, double friction = 0.3) {
    World w(c);
    w.add_material(grain(friction));
    return w;
}

void add_sphere(World& w, const Vec3& centre, const Vec3& velocity = {}, const Vec3& spin = {}) {
    ParticleDef p;
    p.radius = kR;
    p.position = centre;
    p.velocity = velocity;
    p.angular_velocity = spin;
    w.add_particle(p);
}

void expect_vec_rel(const Vec3& a, const Vec3& b, double rel, const char* what) {
    const double scale = norm(b);
    EXPECT_LE(norm(a - b), rel * scale) << what << ": (" << a.x << ", " << a.y << ", " << a.z << ") against ("
                                        << b.x << ", " << b.y << ", " << b.z << ")";
}

// Flat mesh in z = 0 over [-n s, n s]^2: squares of side s, each cut along the same diagonal,
// so every inner vertex is shared by six triangles.
Faces flat_triangles(int n, double s) {
    Faces f;
    for (int i = -n; i < n; ++i)
        for (int j = -n; j < n; ++j) {
            const Vec3 a{i * s, j * s, 0}, b{(i + 1) * s, j * s, 0}, c{(i + 1) * s, (j + 1) * s, 0},
                d{i * s, (j + 1) * s, 0};
            f.push_back({a, b, c});
            f.push_back({a, c, d});
        }
    return f;
}

struct Probe {
    Vec3 wall_force, particle_force;
    std::size_t contacts;
};

// One step of a sphere at rest at `centre`, no gravity: what the force pass gives.
template <class AddWalls>
Probe probe(const Vec3& centre, AddWalls&& add_walls) {
    WorldConfig c;
    c.dt = 1e-7;
    World w = make_world(c);
    add_walls(w);
    add_sphere(w, centre);
    w.step();
    return {walls_force(w), w.particles().force[0], w.contact_stats().wall_contacts};
}

}  // namespace

// A sphere over a face, over an edge shared by two triangles (a grid edge and a diagonal) and
// over a vertex shared by six triangles of a flat mesh feels what it feels from the plane z = 0:
// one contact, the same force.
TEST(MeshWall, FlatMeshFaceEdgeAndVertexGiveThePlaneForce) {
    const double s = 0.02;
    const Faces faces = flat_triangles(3, s);
    const struct {
        const char* where;
        double x, y;
    } cases[] = {{"face", 0.013, 0.004},          {"grid edge", 0.01, 0.0},   {"diagonal edge", 0.01, 0.01},
                 {"six-triangle vertex", 0.0, 0.0}, {"another vertex", s, -s}, {"near a vertex", 1e-13, -2e-13}};
    for (const auto& k : cases) {
        SCOPED_TRACE(k.where);
        const Vec3 centre{k.x, k.y, kR - kH};
        const Probe plane = probe(centre, [](World& w) { w.add_wall(WallDef::plane_through({0, 0, 0}, {0, 0, 1})); });
        const Probe mesh = probe(centre, [&](World& w) { add_mesh(w, faces); });
        EXPECT_EQ(plane.contacts, 1u);
        EXPECT_EQ(mesh.contacts, 1u);
        expect_vec_rel(mesh.wall_force, plane.wall_force, 1e-12, "force on the wall");
        expect_vec_rel(mesh.particle_force, plane.particle_force, 1e-12, "force on the sphere");
    }
}

// A roof: two faces meeting at a convex ridge along y. A sphere whose nearest point is on the
// ridge has one contact there, its normal from the ridge point to the centre: the force of a
// plane through the ridge point perpendicular to that normal, and the torque of that force at
// the contact point about the mesh's reference point.
TEST(MeshWall, ConvexRidgeGivesOneContactFromTheRidgePoint) {
    const Faces roof = {{{-0.04, -0.04, -0.02}, {0, -0.04, 0}, {0, 0.04, 0}, {-0.04, 0.04, -0.02}},
                        {{0, -0.04, 0}, {0.04, -0.04, -0.02}, {0.04, 0.04, -0.02}, {0, 0.04, 0}}};
    // face normals lean 0.5 either way (z = 0.5 x and z = -0.5 x): (0.1, 0, 1) lies between them
    const Vec3 ridge_point{0, 0.003, 0};
    const Vec3 n = Vec3{0.1, 0, 1} / norm(Vec3{0.1, 0, 1});
    const Vec3 centre = ridge_point + (kR - kH) * n;
    const Probe plane = probe(centre, [&](World& w) { w.add_wall(WallDef::plane_through(ridge_point, n)); });
    WorldConfig c;
    c.dt = 1e-7;
    World w = make_world(c);
    add_mesh(w, roof);
    add_sphere(w, centre);
    w.step();
    EXPECT_EQ(w.contact_stats().wall_contacts, 1u);
    expect_vec_rel(walls_force(w), plane.wall_force, 1e-12, "force on the ridge");
    ASSERT_EQ(w.walls().size(), 1u);
    // the contact point: R - h/2 from the centre towards the ridge (eq 5)
    const Vec3 contact = w.particles().position[0] - (kR - 0.5 * kH) * n;
    expect_vec_rel(w.walls()[0].torque, cross(contact - w.walls()[0].reference_point(), w.walls()[0].force), 1e-9,
                   "torque about the vertex centroid");
}

// The keel's tip: two rectangles made as the scenario makes them (centre +- u +- v, so their
// shared edge meets only to round-off) joined into one wall. A sphere under the tip has one
// contact, as under a single edge.
TEST(MeshWall, KeelFlanksAreOneWallWithOneContactAtTheTip) {
    const WallDef left = WallDef::rectangle({0.105, 0.53464, 0.005}, {-0.02, 0.03464, 0}, {0, 0, 0.01});
    const WallDef right = WallDef::rectangle({0.145, 0.53464, 0.005}, {0.02, 0.03464, 0}, {0, 0, 0.01});
    const Faces keel = {left.vertices, right.vertices};
    const Vec3 tip{0.125, 0.5, 0.005};  // the tip edge runs along z through here
    const Vec3 down{0, -1, 0};
    const Vec3 centre = tip + (kR - kH) * down;
    const Probe plane = probe(centre, [&](World& w) { w.add_wall(WallDef::plane_through(tip, down)); });
    const Probe mesh = probe(centre, [&](World& w) { add_mesh(w, keel); });
    EXPECT_EQ(mesh.contacts, 1u);
    expect_vec_rel(mesh.wall_force, plane.wall_force, 1e-9, "force on the keel's tip");
}

// A V-groove (faces z = -x and z = x, each of four triangles with seams along y = 0 and the
// diagonals). A sphere touching both faces, centred over the seam y = 0 of both, has two
// contacts, one a face, with the forces of the two planes of the faces.
TEST(MeshWall, ConcaveGrooveGivesOneContactPerFaceLikeTwoPlanes) {
    Faces groove;
    for (double side : {-1.0, 1.0})
        for (double y0 : {-0.04, 0.0}) {
            const double x1 = 0.04 * side;
            const Vec3 a{0, y0, 0}, b{x1, y0, std::abs(x1)}, c{x1, y0 + 0.04, std::abs(x1)}, d{0, y0 + 0.04, 0};
            groove.push_back({a, b, c});
            groove.push_back({a, c, d});
        }
    const Vec3 n_left = Vec3{1, 0, 1} / std::sqrt(2.0), n_right = Vec3{-1, 0, 1} / std::sqrt(2.0);
    // off the middle, so that the two overlaps differ: h = R - (z -+ x) / sqrt 2
    const Vec3 centre{2e-5, 0, (kR - kH) * std::sqrt(2.0)};
    const Probe planes = probe(centre, [&](World& w) {
        w.add_wall(WallDef::plane_through({0, 0, 0}, n_left));
        w.add_wall(WallDef::plane_through({0, 0, 0}, n_right));
    });
    const Probe mesh = probe(centre, [&](World& w) { add_mesh(w, groove); });
    EXPECT_EQ(planes.contacts, 2u);
    EXPECT_EQ(mesh.contacts, 2u);
    expect_vec_rel(mesh.wall_force, planes.wall_force, 1e-10, "force on the groove");
    expect_vec_rel(mesh.particle_force, planes.particle_force, 1e-10, "force on the sphere");
}

namespace {

struct Motion {
    std::vector<Vec3> floor_force;  // per step
    Vec3 end;                       // where the sphere ended
};

// A sphere on a floor z = 0 under gravity g (its component along -z held by the floor), from
// rest on it at the overlap that carries that component, moving at v with spin w.
template <class AddFloor>
Motion roll(int steps, const Vec3& g, double friction, const Vec3& v, const Vec3& w, AddFloor&& add_floor) {
    WorldConfig c;
    c.dt = 1e-5;
    c.gravity = g;
    World world = make_world(c, friction);
    add_floor(world);
    // resting overlap of Hertz: m |g_z| = 4/3 E* sqrt(R) h^1.5, E* = E / (2 (1 - nu^2)) against
    // a wall of the same material
    const double m = 2000.0 * 4.0 / 3.0 * M_PI * kR * kR * kR, e_star = 1e7 / (2 * (1 - 0.09));
    const double h = std::pow(m * std::abs(g.z) / (4.0 / 3.0 * e_star * std::sqrt(kR)), 2.0 / 3.0);
    add_sphere(world, {0.0013, 0.0007, kR - h}, v, w);
    Motion r;
    for (int s = 0; s < steps; ++s) {
        world.step();
        r.floor_force.push_back(walls_force(world));
    }
    r.end = world.particles().position[0];
    return r;
}

void add_floor_plane(World& w) { w.add_wall(WallDef::plane_through({0, 0, 0}, {0, 0, 1})); }

// Normal (z) and tangential parts of the floor's force equal to 1e-9 at every step.
void expect_same_forces(const Motion& mesh, const Motion& plane) {
    const Vec3 z{0, 0, 1};
    for (std::size_t s = 0; s < plane.floor_force.size(); ++s) {
        SCOPED_TRACE(::testing::Message() << "step " << s);
        const double fn_p = dot(plane.floor_force[s], z), fn_m = dot(mesh.floor_force[s], z);
        const Vec3 ft_p = plane.floor_force[s] - fn_p * z, ft_m = mesh.floor_force[s] - fn_m * z;
        ASSERT_LE(std::abs(fn_m - fn_p), 1e-9 * std::abs(fn_p));
        ASSERT_LE(norm(ft_m - ft_p), 1e-9 * norm(ft_p));
    }
}

}  // namespace

// Sliding across the seams of a tessellated floor (triangles of twice the sphere's radius, so
// it passes grid edges, diagonals and vertices; spun backwards so that it keeps sliding) feels
// nothing of them: at every step the normal and the tangential force equal those of the plane
// to 1e-9, and stay constant to 1e-9 (mu |F_n| along the slip).
TEST(MeshWall, SlidingAcrossATessellatedFloorFeelsNoSeams) {
    const int steps = 8000;  // 0.08 s, within the slide (slip of 2 m/s lost at 3.5 mu g)
    const Vec3 g{0, 0, -9.81}, v{0.8, 0.6, 0}, w{60.0, -80.0, 0};
    const Motion plane = roll(steps, g, 0.1, v, w, add_floor_plane);
    const Faces floor = flat_triangles(8, 2 * kR);
    const Motion mesh = roll(steps, g, 0.1, v, w, [&](World& world) { add_mesh(world, floor); });
    // more than two and a half squares along x, and still on the floor
    EXPECT_GT(mesh.end.x - 0.0013, 2.5 * 2 * kR);
    EXPECT_LT(mesh.end.x, 8 * 2 * kR);
    expect_same_forces(mesh, plane);
    const Vec3 z{0, 0, 1};
    const double fn0 = dot(plane.floor_force[100], z);
    const Vec3 ft0 = plane.floor_force[100] - fn0 * z;
    for (int s = 100; s < steps; ++s) {  // the first steps settle the normal spring
        SCOPED_TRACE(::testing::Message() << "step " << s);
        const double fn = dot(mesh.floor_force[s], z);
        ASSERT_LE(std::abs(fn - fn0), 1e-9 * std::abs(fn0));
        ASSERT_LE(norm(mesh.floor_force[s] - fn * z - ft0), 1e-9 * norm(ft0));
    }
}

// Rolling without slip across the seams, on a slope (gravity tilted by asin 0.1), the
// tangential spring holds the friction that makes the sphere roll ((2/7) m g sin, far below
// mu |F_n|). At every step the force equals the plane's to 1e-9, so the spring passed from facet
// to facet at each seam: one started afresh there would drop the friction and let it slip.
TEST(MeshWall, RollingDownASlopeAcrossSeamsKeepsTheSpring) {
    const int steps = 8000;
    const Vec3 g = 9.81 * Vec3{0.1, 0, -std::sqrt(1 - 0.01)};
    // rolling at 1 m/s along (0.8, 0.6): v = w x (0, 0, R) gives w = (-60, 80, 0)... of the
    // other sign, as w x (0, 0, -R) = -v at the contact point
    const Vec3 v{0.8, 0.6, 0}, w{-60.0, 80.0, 0};
    const Motion plane = roll(steps, g, 0.5, v, w, add_floor_plane);
    const Faces floor = flat_triangles(8, 2 * kR);
    const Motion mesh = roll(steps, g, 0.5, v, w, [&](World& world) { add_mesh(world, floor); });
    EXPECT_GT(mesh.end.x - 0.0013, 2.5 * 2 * kR);
    EXPECT_LT(mesh.end.x, 8 * 2 * kR);
    // the spring carries friction: a few mN, where sliding friction would be mu m g = 41 mN
    const Vec3 z{0, 0, 1};
    const Vec3 ft_end = plane.floor_force.back() - dot(plane.floor_force.back(), z) * z;
    EXPECT_GT(norm(ft_end), 1e-4);
    EXPECT_LT(norm(ft_end), 0.2 * 0.5 * 0.0822);
    expect_same_forces(mesh, plane);
}

// A sphere's slots with a mesh (its tangential springs) survive what moves them between
// containers: the spatial sort and a checkpoint. Three spheres slide on a tessellated floor;
// sorting every 7 steps, or stopping, saving, rebuilding and restoring at step 3000, gives
// bitwise the same trajectories as a run with neither.
TEST(MeshWall, SlotsSurviveSortAndCheckpointBitwise) {
    const Faces floor = flat_triangles(8, 2 * kR);
    const auto build = [&](std::uint64_t sort_interval) {
        WorldConfig c;
        c.dt = 1e-5;
        c.gravity = {0, 0, -9.81};
        c.sort_interval = sort_interval;
        auto w = std::make_unique<World>(c);
        w->add_material(grain(0.1));
        add_mesh(*w, floor);
        // ids in the reverse of their spatial order, so that the sort moves them
        const Vec3 start[] = {{0.06, 0.05, kR - 2e-6}, {0.0, 0.0, kR - 2e-6}, {-0.06, -0.05, kR - 2e-6}};
        for (const Vec3& x : start) add_sphere(*w, x, {0.8, 0.6, 0}, {60.0, -80.0, 0});
        return w;
    };
    const auto state = [](const World& w) {
        std::vector<Vec3> x(3);
        for (std::size_t i = 0; i < 3; ++i) x[static_cast<std::size_t>(w.particles().id[i])] = w.particles().position[i];
        return x;
    };
    auto plain = build(0);
    plain->run(6000);
    auto sorted = build(7);
    sorted->run(6000);
    EXPECT_EQ(state(*plain), state(*sorted));

    auto first = build(0);
    first->run(3000);
    const auto bytes = test_support::written_bytes([&](BinaryWriter& out) { first->save_state(out); });
    auto second = build(0);
    BinaryReader in = test_support::bytes_reader(bytes);
    second->load_state(in);
    second->run(3000);
    EXPECT_EQ(state(*plain), state(*second));
}

// The nearest point of a mesh (for start checks and placing a tool) and its vertices.
TEST(MeshWall, ProximityAndVerticesOfAMovedMesh) {
    WallDef def = WallDef::from_mesh(Mesh::from_polygons(flat_triangles(2, 1.0)));
    Wall w(def);
    EXPECT_EQ(w.vertex_count(), 25u);  // welded: 5 x 5, not 3 per triangle
    w.translate({0, 0, 1});
    const auto near = w.proximity({0.3, 0.2, 3});
    EXPECT_DOUBLE_EQ(near.distance, 2.0);
    EXPECT_EQ(near.normal, (Vec3{0, 0, 1}));
    const auto corner = w.proximity({5, 2, 1});  // off the edge x = 2: the edge's point
    EXPECT_DOUBLE_EQ(corner.distance, 3.0);
    EXPECT_DOUBLE_EQ(w.vertex(0).z, 1.0);
    const auto far = w.proximity({100, 100, 1});
    EXPECT_NEAR(far.distance, std::sqrt(2.0) * 98, 1e-9);
}

TEST(MeshWall, BadFacesAreRefusedNamingTheFace) {
    const Faces bent = {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5}, {0, 1, 0}}};
    try {
        Mesh::from_polygons(bent);
        FAIL() << "a non-planar face was accepted";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("mesh face 1"), std::string::npos) << e.what();
    }
    EXPECT_THROW(Mesh::from_polygons({}), std::invalid_argument);
}
