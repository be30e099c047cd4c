#pragma once
// Walls (eq 28 and section 2.3): infinite planes, finite convex polygons and rigid meshes of
// such polygons (geometry/mesh.hpp: STL meshes, tools of several flat walls), with their own
// material and a prescribed translational motion. A wall acts on a particle like a partner of
// infinite radius and mass (R_ij = R_i, m_ij = m_i); its velocity enters the contact's relative
// velocity. Each wall accumulates the force and torque that the particles exert on it every
// force evaluation (the keel reaction of eqs 45-46 is read from these).
//
// Choices where the paper is silent:
//  - an infinite plane is one-sided: its normal points into the domain and a particle whose
//    centre has crossed it (signed distance < 0) is still pushed back along the normal. A thin
//    plane that let particles through would lose them at the first fast impact.
//  - a finite polygon is two-sided and has no thickness; contact is with its face, an edge or a
//    corner, whichever holds the point closest to the sphere's centre, and the normal runs from
//    that point to the centre.
//  - a mesh is one wall: one material, one motion, one force and torque, its contacts found
//    per closest feature and counted once (mesh.hpp says how).
//  - the torque is taken about the wall's reference point (the plane's point, the polygon's or
//    the mesh's vertex centroid) at its current position.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "demmat/core/vec3.hpp"
#include "demmat/geometry/mesh.hpp"

namespace demmat {

// Translation at a constant velocity between start and stop times, at rest outside. Several
// such pieces (stages) can be chained later without changing the contact code.
struct WallMotion {
    Vec3 velocity;
    double start = -std::numeric_limits<double>::infinity();
    double stop = std::numeric_limits<double>::infinity();

    Vec3 velocity_at(double t) const { return (t >= start && t < stop) ? velocity : Vec3{}; }
    // Displacement between times t0 <= t1.
    Vec3 displacement(double t0, double t1) const;
    Vec3 displacement(double t) const { return displacement(0.0, t); }
};

enum class WallShape { plane, polygon, mesh };

struct WallDef {
    std::string name;
    WallShape shape = WallShape::plane;
    Vec3 point;                  // plane: a point on it
    Vec3 normal;                 // plane: (A, B, C) of eq 28, need not be unit, points into the domain
    std::vector<Vec3> vertices;  // polygon: planar, convex, in order (either orientation)
    std::shared_ptr<const Mesh> mesh;  // mesh: shared, never changed (a copy of the def is cheap)
    int material = 0;
    WallMotion motion;

    // Plane A x + B y + C z + D = 0 (eq 28), normal (A, B, C) towards the domain.
    static WallDef plane(double a, double b, double c, double d, int material = 0);
    static WallDef plane_through(const Vec3& point, const Vec3& normal, int material = 0);
    // Rectangle centred at `centre` with half-edge vectors u and v (perpendicular).
    static WallDef rectangle(const Vec3& centre, const Vec3& u, const Vec3& v, int material = 0);
    static WallDef polygon(std::vector<Vec3> vertices, int material = 0);
    static WallDef from_mesh(std::shared_ptr<const Mesh> mesh, int material = 0);
};

// Validates a definition; returns an empty string when usable, else what is wrong.
std::string validate(const WallDef& def);

// The point of a wall nearest a sphere centre, as contact geometry needs it.
struct WallProximity {
    Vec3 normal;      // unit, from the wall towards the centre (n_ij with the wall as j)
    double distance;  // from the centre to the wall along `normal` (negative: centre behind a plane)
};

class Wall {
public:
    explicit Wall(const WallDef& def);  // throws std::invalid_argument when validate() fails

    const WallDef& def() const { return def_; }
    const std::string& name() const { return def_.name; }
    WallShape shape() const { return def_.shape; }
    int material() const { return def_.material; }

    // Places the wall where its motion has it at time t.
    void move_to(double t);
    // Replaces the motion from time t_now on (a new stage), keeping the wall where it is.
    void set_motion(const WallMotion& motion, double t_now);
    const WallMotion& motion() const { return motion_; }
    // Moves the wall by d at once (placing a tool before a stage).
    void translate(const Vec3& d);
    const Vec3& displacement() const { return displacement_; }
    const Vec3& velocity() const { return velocity_; }
    Vec3 reference_point() const { return reference_ + displacement_; }
    // polygon or mesh vertices where the wall is now
    Vec3 vertex(std::size_t k) const {
        return (mesh_ ? mesh_->vertex(k) : def_.vertices[k]) + displacement_;
    }
    std::size_t vertex_count() const { return mesh_ ? mesh_->vertex_count() : def_.vertices.size(); }
    const Mesh* mesh() const { return mesh_.get(); }
    const Vec3& unit_normal() const { return unit_normal_; }

    // The nearest point of the wall (for a mesh: of all its faces).
    WallProximity proximity(const Vec3& centre) const;
    // Mesh only: the contacts of a sphere (centre, radius) found per feature (mesh.hpp), at
    // most kMaxMeshContacts into out; returns how many.
    std::size_t mesh_contacts(const Vec3& centre, double radius, MeshContact* out) const {
        return mesh_->contacts(centre - displacement_, radius, out);
    }
    // Mesh only: some face lies closer than reach to the point.
    bool mesh_within(const Vec3& point, double reach) const { return mesh_->within(point - displacement_, reach); }

    // Axis-aligned bounds of the wall; infinite for a plane.
    bool is_bounded() const { return def_.shape != WallShape::plane; }
    void bounds(Vec3& lo, Vec3& hi) const;

    // Force and torque exerted by the particles, summed over the last force evaluation.
    Vec3 force, torque;

    // Motion state, for checkpoints: the motion now in force and where it started from.
    struct MotionState {
        WallMotion motion;
        double anchor_time;
        Vec3 anchor_displacement;
    };
    MotionState motion_state() const { return {motion_, anchor_time_, anchor_displacement_}; }
    void restore_motion_state(const MotionState& s, double t_now) {
        motion_ = s.motion;
        anchor_time_ = s.anchor_time;
        anchor_displacement_ = s.anchor_displacement;
        move_to(t_now);
    }

private:
    WallDef def_;
    std::shared_ptr<const Mesh> mesh_;  // = def_.mesh
    Vec3 unit_normal_;                 // plane, polygon; zero for a mesh
    Vec3 reference_;              // at t = 0
    std::vector<Vec3> edge_out_;  // polygon: in-plane outward normal of edge k (vertex k -> k+1)
    WallMotion motion_;
    double anchor_time_ = 0.0;  // the motion counts from here
    Vec3 anchor_displacement_;  // displacement reached at anchor_time_
    Vec3 displacement_;
    Vec3 velocity_;
};

}  // namespace demmat
