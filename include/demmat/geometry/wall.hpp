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
//    the mesh's vertex centroid) at its current position; a wall that turns also reports the
//    torque about its axis (axis_torque()).
//
// Motion is rigid: a translation T(t) and a rotation R(t) about the pivot c (a point fixed in
// the wall, carried by the translation), so a point p of the wall as defined (at t = 0) is at
// x = c + T + R (p - c). The geometry is never moved point by point: it stays as defined, in the
// body frame, and a query takes the point into that frame (c + R^T (x - c - T)) and turns the
// normal it finds back. T and R follow from the time alone (closed-form integrals of the
// motion's rates, R rebuilt as a quaternion: geometry/rotation.hpp), so nothing drifts and a
// restart is bitwise exact. A wall that has never turned keeps the translation-only arithmetic
// of before, bit for bit.
#include <cstdint>
#include <limits>
#include <optional>
#include <memory>
#include <string>
#include <vector>

#include "demmat/core/vec3.hpp"
#include "demmat/geometry/mesh.hpp"
#include "demmat/geometry/rotation.hpp"

namespace demmat {

// A rate (a velocity, m/s, or an angular velocity, rad/s) that is not constant: a sine or a
// table. Each has a closed-form integral, so that where a wall is follows from the time alone.
// Times tau are the profile's own clock (WallMotion::origin).
struct RateProfile {
    enum class Kind : std::uint8_t { constant, sine, table };
    Kind kind = Kind::constant;  // constant: the rate is WallMotion's velocity or angular_velocity
    // sine: the offset A [sin(2 pi f tau + phase) - sin(phase)], so the rate A 2 pi f cos(2 pi f tau + phase)
    Vec3 amplitude;  // m or rad
    double frequency = 0;  // Hz, > 0
    double phase = 0;      // rad
    // table: the rate at times tau_k (strictly increasing, at least two), linear in between and
    // held at the first and last value beyond the ends (numpy.interp)
    std::vector<double> times;
    std::vector<Vec3> rates;

    Vec3 rate(double tau) const;                  // sine or table
    Vec3 integral(double a, double b) const;      // of rate over [a, b]; sine or table
    friend bool operator==(const RateProfile&, const RateProfile&) = default;
};

// A wall's motion between start and stop times, at rest outside: a translation at `velocity`
// (or along the profile `translation`) and a rotation at `angular_velocity` (or `rotation`) about
// the wall's pivot. A rotation keeps one axis direction within a motion (the rates of a
// rotation's sine or table must be parallel): its angle is then the integral of the rate, and
// the rotation the exponential of that rotation vector. Stages chain motions (Wall::set_motion).
struct WallMotion {
    Vec3 velocity;  // m/s, when translation.kind is constant
    double start = -std::numeric_limits<double>::infinity();
    double stop = std::numeric_limits<double>::infinity();
    Vec3 angular_velocity;  // rad/s, when rotation.kind is constant
    RateProfile translation, rotation;
    double origin = 0;  // s: the profiles' clock is tau = t - origin

    Vec3 velocity_at(double t) const;
    // Displacement between times t0 <= t1.
    Vec3 displacement(double t0, double t1) const;
    Vec3 displacement(double t) const { return displacement(0.0, t); }
    Vec3 angular_velocity_at(double t) const;
    // The rotation vector turned through between t0 <= t1 (the integral of the angular velocity);
    // exactly zero for a motion that does not turn.
    Vec3 turned(double t0, double t1) const;
    // The rotation's axis direction (unit), or zero for a motion that does not turn.
    Vec3 rotation_axis() const;
    bool rotates() const { return !(rotation_axis() == Vec3{}); }
    friend bool operator==(const WallMotion&, const WallMotion&) = default;
};

// What is wrong with a motion, or an empty string.
std::string validate(const WallMotion& m);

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
    // The point the wall turns about, as defined (t = 0); absent: the reference point.
    std::optional<Vec3> pivot;
    // The direction (through the pivot) about which axis_torque() reports the torque; zero: the
    // wall reports none. The scenario sets it to the axis of the wall's rotations.
    Vec3 axis;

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
    // Replaces the motion from time t_now on (a new stage), keeping the wall where it is (and
    // turned as it is).
    void set_motion(const WallMotion& motion, double t_now);
    const WallMotion& motion() const { return motion_; }
    // Moves the wall by d at once (placing a tool before a stage); the pivot moves with it.
    void translate(const Vec3& d);
    const Vec3& displacement() const { return displacement_; }
    const Vec3& velocity() const { return velocity_; }
    const Vec3& angular_velocity() const { return omega_; }
    const Quat& rotation() const { return rotation_; }
    // The velocity of the wall's material at point x: v + omega x (x - pivot). A wall that does
    // not turn now returns its velocity as it is (no + 0 that could flip the sign of a zero).
    Vec3 velocity_at(const Vec3& x) const {
        if (omega_ == Vec3{}) return velocity_;
        return velocity_ + cross(omega_, x - pivot());
    }
    // The pivot where the wall is now.
    Vec3 pivot() const { return pivot_ + displacement_; }
    Vec3 reference_point() const { return turned_ ? to_world(reference_) : reference_ + displacement_; }
    // A point of the wall as defined (t = 0), where the wall now has it, and back.
    Vec3 to_world(const Vec3& p) const { return pivot_ + displacement_ + rot_ * (p - pivot_); }
    Vec3 to_body(const Vec3& x) const { return pivot_ + rot_.transposed_times(x - pivot_ - displacement_); }
    // A point of the wall as defined, where the wall is now: to_world, or (not turned) the
    // translation alone, the arithmetic of walls that only translate.
    Vec3 place(const Vec3& p) const { return turned_ ? to_world(p) : p + displacement_; }
    // polygon or mesh vertices where the wall is now
    Vec3 vertex(std::size_t k) const { return place(mesh_ ? mesh_->vertex(k) : def_.vertices[k]); }
    std::size_t vertex_count() const { return mesh_ ? mesh_->vertex_count() : def_.vertices.size(); }
    const Mesh* mesh() const { return mesh_.get(); }
    // plane, polygon: the normal where the wall is now
    const Vec3& unit_normal() const { return normal_; }

    // The nearest point of the wall (for a mesh: of all its faces). A plane that has not turned,
    // the common case of every step's wall contacts, inline (proximity_moved's arithmetic).
    WallProximity proximity(const Vec3& centre) const {
        if (def_.shape == WallShape::plane && !turned_ && !mesh_) return plane_proximity(centre, displacement_);
        return proximity_general(centre);
    }
    // A plane that has never turned and does not turn now, every step's case of a box's walls:
    // its contacts' normal is plane_normal(), the centre's distance dot(x - plane_point(),
    // plane_normal()) (proximity's arithmetic and bits), and its material moves at velocity()
    // everywhere (velocity_at's).
    bool is_translating_plane() const {
        return def_.shape == WallShape::plane && !turned_ && !mesh_ && omega_ == Vec3{};
    }
    Vec3 plane_point() const { return reference_ + displacement_; }
    const Vec3& plane_normal() const { return body_normal_; }
    // Mesh only: the contacts of a sphere (centre, radius) found per feature (mesh.hpp), at
    // most kMaxMeshContacts into out; returns how many. Normals are where the wall is now,
    // points in the body frame.
    std::size_t mesh_contacts(const Vec3& centre, double radius, MeshContact* out) const {
        if (!turned_) return mesh_->contacts(centre - displacement_, radius, out);
        const std::size_t m = mesh_->contacts(to_body(centre), radius, out);
        for (std::size_t j = 0; j < m; ++j) out[j].normal = rot_ * out[j].normal;
        return m;
    }
    // Mesh only: some face lies closer than reach to the point.
    bool mesh_within(const Vec3& point, double reach) const {
        return mesh_->within(turned_ ? to_body(point) : point - displacement_, reach);
    }

    // Axis-aligned bounds of the wall; infinite for a plane.
    bool is_bounded() const { return def_.shape != WallShape::plane; }
    void bounds(Vec3& lo, Vec3& hi) const;

    // Where the wall is, as the contact search records it at a rebuild; travel_since() bounds
    // how far any point of the wall has moved since (the skin rule of neighbor_search.hpp):
    // |dT| + angle * (the farthest vertex from the pivot), since a turn by angle a moves a point
    // at distance r from the axis by 2 r sin(a/2) <= a r. A plane that has turned since has no
    // bound (infinity: the search rebuilds every step while it turns).
    struct Placement {
        Vec3 displacement;
        Quat rotation;
    };
    Placement placement() const { return {displacement_, rotation_}; }
    double travel_since(const Placement& then) const;

    // Force and torque exerted by the particles, summed over the last force evaluation; the
    // torque about the reference point.
    Vec3 force, torque;
    // The torque about the axis def().axis through the pivot (0 when it has none).
    double axis_torque() const {
        if (def_.axis == Vec3{}) return 0.0;
        return dot(torque + cross(reference_point() - pivot(), force), def_.axis);
    }

    // Motion state, for checkpoints: the motion now in force and where it started from.
    struct MotionState {
        WallMotion motion;
        double anchor_time;
        Vec3 anchor_displacement;
        Quat anchor_rotation;
    };
    MotionState motion_state() const { return {motion_, anchor_time_, anchor_displacement_, anchor_rotation_}; }
    void restore_motion_state(const MotionState& s, double t_now) {
        motion_ = s.motion;
        anchor_time_ = s.anchor_time;
        anchor_displacement_ = s.anchor_displacement;
        anchor_rotation_ = s.anchor_rotation;
        move_to(t_now);
    }

private:
    // the rotation at time t of the motion in force
    Quat rotation_at(double t) const;
    WallProximity proximity_general(const Vec3& centre) const;
    // plane, polygon: the nearest point with the wall's geometry as defined moved by offset
    WallProximity proximity_moved(const Vec3& centre, const Vec3& offset) const;
    // the plane of the wall as defined, moved by offset (a polygon's too): its normal and the
    // signed distance of the centre
    WallProximity plane_proximity(const Vec3& centre, const Vec3& offset) const {
        return {body_normal_, dot(centre - (reference_ + offset), body_normal_)};
    }

    WallDef def_;
    std::shared_ptr<const Mesh> mesh_;  // = def_.mesh
    Vec3 body_normal_;            // plane, polygon, as defined; zero for a mesh
    Vec3 normal_;                 // the same where the wall is now
    Vec3 reference_;              // at t = 0
    Vec3 pivot_;                  // at t = 0
    double reach_ = 0;            // farthest vertex from the pivot; infinite for a plane
    std::vector<Vec3> edge_out_;  // polygon: in-plane outward normal of edge k (vertex k -> k+1), as defined
    WallMotion motion_;
    double anchor_time_ = 0.0;  // the motion counts from here
    Vec3 anchor_displacement_;  // displacement reached at anchor_time_
    Quat anchor_rotation_;      // rotation reached at anchor_time_
    Vec3 displacement_;
    Vec3 velocity_;
    Vec3 omega_;
    Quat rotation_;
    Mat3 rot_;
    bool turned_ = false;  // rotation_ is not the identity
};

}  // namespace demmat
