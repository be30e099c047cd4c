#include "demmat/geometry/wall.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace demmat {

Vec3 RateProfile::rate(double tau) const {
    if (kind == Kind::sine) {
        const double w = 2.0 * M_PI * frequency;
        return amplitude * (w * std::cos(w * tau + phase));
    }
    if (kind == Kind::table) {
        if (!(tau > times.front())) return rates.front();
        if (!(tau < times.back())) return rates.back();
        const std::size_t k =
            static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), tau) - times.begin()) - 1;
        const double s = (tau - times[k]) / (times[k + 1] - times[k]);
        return rates[k] + s * (rates[k + 1] - rates[k]);
    }
    return {};
}

namespace {

// The integral of a table's rate from its first time to tau (negative before it): whole
// trapezoids up to tau's segment, then the part of that one.
Vec3 table_integral(const RateProfile& p, double tau) {
    const auto& t = p.times;
    const auto& r = p.rates;
    if (!(tau > t.front())) return (tau - t.front()) * r.front();
    Vec3 sum;
    std::size_t k = 0;
    for (; k + 1 < t.size() && t[k + 1] <= tau; ++k) sum += (0.5 * (t[k + 1] - t[k])) * (r[k] + r[k + 1]);
    if (k + 1 == t.size()) return sum + (tau - t.back()) * r.back();
    return sum + (0.5 * (tau - t[k])) * (r[k] + p.rate(tau));
}

}  // namespace

Vec3 RateProfile::integral(double a, double b) const {
    if (kind == Kind::sine) {
        const double w = 2.0 * M_PI * frequency;
        return amplitude * (std::sin(w * b + phase) - std::sin(w * a + phase));
    }
    if (kind == Kind::table) return table_integral(*this, b) - table_integral(*this, a);
    return {};
}

namespace {

// The rate of one part of a motion (translation or rotation) at t, and its integral over
// [t0, t1], gated to [start, stop). The constant case is the arithmetic of the constant-velocity
// walls before profiles, kept so that their positions stay the same bits.
Vec3 gated_rate(const WallMotion& m, const RateProfile& p, const Vec3& constant, double t) {
    if (!(t >= m.start && t < m.stop)) return {};
    return p.kind == RateProfile::Kind::constant ? constant : p.rate(t - m.origin);
}

Vec3 gated_integral(const WallMotion& m, const RateProfile& p, const Vec3& constant, double t0, double t1) {
    // time spent moving within [t0, t1]
    const double moving = std::max(0.0, std::min(m.stop, t1) - std::max(m.start, t0));
    if (p.kind == RateProfile::Kind::constant) return constant * moving;
    if (!(moving > 0)) return {};
    const double a = std::max(m.start, t0) - m.origin;
    return p.integral(a, a + moving);
}

}  // namespace

Vec3 WallMotion::velocity_at(double t) const { return gated_rate(*this, translation, velocity, t); }

Vec3 WallMotion::displacement(double t0, double t1) const {
    return gated_integral(*this, translation, velocity, t0, t1);
}

Vec3 WallMotion::angular_velocity_at(double t) const { return gated_rate(*this, rotation, angular_velocity, t); }

Vec3 WallMotion::turned(double t0, double t1) const {
    if (!rotates()) return {};
    return gated_integral(*this, rotation, angular_velocity, t0, t1);
}

Vec3 WallMotion::rotation_axis() const {
    Vec3 a;
    if (rotation.kind == RateProfile::Kind::constant) a = angular_velocity;
    else if (rotation.kind == RateProfile::Kind::sine) a = rotation.amplitude;
    else
        for (const Vec3& r : rotation.rates)
            if (!(r == Vec3{})) {
                a = r;
                break;
            }
    const double n = norm(a);
    return n > 0 ? a / n : Vec3{};
}

namespace {

std::string validate_profile(const RateProfile& p, const char* what) {
    if (p.kind == RateProfile::Kind::sine) {
        if (!is_finite(p.amplitude)) return fmt::format("{} sine: the amplitude must be finite", what);
        if (!(p.frequency > 0) || !std::isfinite(p.frequency))
            return fmt::format("{} sine: the frequency must be positive and finite, got {}", what, p.frequency);
        if (!std::isfinite(p.phase)) return fmt::format("{} sine: the phase must be finite", what);
    } else if (p.kind == RateProfile::Kind::table) {
        if (p.times.size() != p.rates.size())
            return fmt::format("{} table: {} times but {} rates", what, p.times.size(), p.rates.size());
        if (p.times.size() < 2) return fmt::format("{} table: needs at least two points", what);
        for (std::size_t k = 0; k < p.times.size(); ++k) {
            if (!std::isfinite(p.times[k]) || !is_finite(p.rates[k]))
                return fmt::format("{} table: point {} is not finite", what, k);
            if (k > 0 && !(p.times[k] > p.times[k - 1]))
                return fmt::format("{} table: times must increase strictly (point {} at {} after {})", what, k,
                                   p.times[k], p.times[k - 1]);
        }
    }
    return {};
}

}  // namespace

std::string validate(const WallMotion& m) {
    if (!is_finite(m.velocity)) return "wall velocity must be finite";
    if (!is_finite(m.angular_velocity)) return "wall angular velocity must be finite";
    if (!(m.start <= m.stop)) return "wall motion must start before it stops";
    if (!std::isfinite(m.origin)) return "wall motion: the profiles' time origin must be finite";
    if (auto e = validate_profile(m.translation, "translation"); !e.empty()) return e;
    if (auto e = validate_profile(m.rotation, "rotation"); !e.empty()) return e;
    // one axis direction: a rotation vector integrated from rates of changing direction is not
    // the rotation they make (rotations about different axes do not commute)
    if (m.rotation.kind == RateProfile::Kind::table) {
        const Vec3 axis = m.rotation_axis();
        for (const Vec3& r : m.rotation.rates)
            if (norm(cross(r, axis)) > 1e-12 * norm(r))
                return "rotation table: every angular velocity must lie along one axis (within one motion a wall "
                       "turns about a fixed axis)";
    }
    return {};
}

WallDef WallDef::plane(double a, double b, double c, double d, int material) {
    WallDef w;
    w.shape = WallShape::plane;
    w.normal = {a, b, c};
    const double n2 = norm2(w.normal);
    w.point = n2 > 0 ? w.normal * (-d / n2) : Vec3{};  // the point of the plane nearest the origin
    w.material = material;
    return w;
}

WallDef WallDef::plane_through(const Vec3& point, const Vec3& normal, int material) {
    WallDef w;
    w.shape = WallShape::plane;
    w.point = point;
    w.normal = normal;
    w.material = material;
    return w;
}

WallDef WallDef::rectangle(const Vec3& centre, const Vec3& u, const Vec3& v, int material) {
    return polygon({centre - u - v, centre + u - v, centre + u + v, centre - u + v}, material);
}

WallDef WallDef::from_mesh(std::shared_ptr<const Mesh> mesh, int material) {
    WallDef w;
    w.shape = WallShape::mesh;
    w.mesh = std::move(mesh);
    w.material = material;
    return w;
}

WallDef WallDef::polygon(std::vector<Vec3> vertices, int material) {
    WallDef w;
    w.shape = WallShape::polygon;
    w.vertices = std::move(vertices);
    w.material = material;
    return w;
}

namespace {

// Newell's method: the polygon's area-weighted normal, robust for any planar polygon.
Vec3 newell_normal(const std::vector<Vec3>& v) {
    Vec3 n;
    for (std::size_t k = 0; k < v.size(); ++k) {
        const Vec3& a = v[k];
        const Vec3& b = v[(k + 1) % v.size()];
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    return n;
}

Vec3 centroid(const std::vector<Vec3>& v) {
    Vec3 c;
    for (const auto& p : v) c += p;
    return c / static_cast<double>(v.size());
}

double extent(const std::vector<Vec3>& v) {
    double e = 0;
    for (const auto& p : v)
        for (const auto& q : v) e = std::max(e, norm(p - q));
    return e;
}

}  // namespace

std::string validate(const WallDef& d) {
    if (d.shape == WallShape::plane) {
        if (!(norm2(d.normal) > 0) || !is_finite(d.normal))
            return "a plane needs a non-zero, finite normal (A, B, C)";
        if (!is_finite(d.point)) return "a plane needs a finite point (or D)";
    } else if (d.shape == WallShape::mesh) {
        if (!d.mesh) return "a mesh wall needs its faces";  // a Mesh checks its faces when built
    } else {
        if (d.vertices.size() < 3)
            return fmt::format("a polygon needs at least 3 vertices, got {}", d.vertices.size());
        for (const auto& p : d.vertices)
            if (!is_finite(p)) return "polygon vertices must be finite";
        const double size = extent(d.vertices);
        for (std::size_t k = 0; k < d.vertices.size(); ++k)
            if (!(norm(d.vertices[(k + 1) % d.vertices.size()] - d.vertices[k]) > 1e-12 * size))
                return "polygon has a repeated vertex (a zero-length edge); do not close the ring by repeating the first vertex";
        const Vec3 nn = newell_normal(d.vertices);
        if (!(norm(nn) > 1e-12 * size * size)) return "polygon vertices are collinear (zero area)";
        const Vec3 n = nn / norm(nn), c = centroid(d.vertices);
        for (const auto& p : d.vertices)
            if (std::abs(dot(p - c, n)) > 1e-9 * size) return "polygon vertices must lie in one plane";
        for (std::size_t k = 0; k < d.vertices.size(); ++k) {
            const Vec3& a = d.vertices[k];
            const Vec3& b = d.vertices[(k + 1) % d.vertices.size()];
            const Vec3& e = d.vertices[(k + 2) % d.vertices.size()];
            if (dot(cross(b - a, e - b), n) < -1e-12 * size * size)
                return "polygon must be convex, with its vertices in order around it";
        }
        // Turning the same way at every vertex is not enough: a star polygon (a pentagram)
        // does too while winding twice. Convex means every vertex lies inside every edge.
        for (std::size_t k = 0; k < d.vertices.size(); ++k) {
            const Vec3& a = d.vertices[k];
            const Vec3& b = d.vertices[(k + 1) % d.vertices.size()];
            for (const auto& p : d.vertices)
                if (dot(cross(b - a, p - a), n) < -1e-12 * size * size)
                    return "polygon must be convex, with its vertices in order around it";
        }
    }
    if (auto e = validate(d.motion); !e.empty()) return e;
    if (d.pivot && !is_finite(*d.pivot)) return "the pivot (axis point) must be finite";
    if (!is_finite(d.axis)) return "the torque axis must be finite";
    return {};
}

Wall::Wall(const WallDef& def) : def_(def) {
    if (auto err = validate(def_); !err.empty())
        throw std::invalid_argument(fmt::format("wall '{}': {}", def_.name, err));
    if (def_.shape == WallShape::plane) {
        body_normal_ = def_.normal / norm(def_.normal);
        reference_ = def_.point;
    } else if (def_.shape == WallShape::mesh) {
        mesh_ = def_.mesh;
        reference_ = mesh_->vertex_centroid();
    } else {
        const Vec3 nn = newell_normal(def_.vertices);
        body_normal_ = nn / norm(nn);
        reference_ = centroid(def_.vertices);
        const std::size_t n = def_.vertices.size();
        for (std::size_t k = 0; k < n; ++k) {
            const Vec3 e = def_.vertices[(k + 1) % n] - def_.vertices[k];
            const Vec3 out = cross(e, body_normal_);
            edge_out_.push_back(out / norm(out));
        }
    }
    if (def_.axis != Vec3{}) def_.axis = def_.axis / norm(def_.axis);
    pivot_ = def_.pivot.value_or(reference_);
    if (def_.shape == WallShape::plane) reach_ = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < vertex_count(); ++k)
        reach_ = std::max(reach_, norm((mesh_ ? mesh_->vertex(k) : def_.vertices[k]) - pivot_));
    normal_ = body_normal_;
    motion_ = def_.motion;
    move_to(0.0);
}

Quat Wall::rotation_at(double t) const {
    const Vec3 turn = motion_.turned(anchor_time_, t);
    if (turn == Vec3{}) return anchor_rotation_;
    return normalized(quat_from_rotation_vector(turn) * anchor_rotation_);
}

void Wall::move_to(double t) {
    displacement_ = anchor_displacement_ + motion_.displacement(anchor_time_, t);
    velocity_ = motion_.velocity_at(t);
    omega_ = motion_.angular_velocity_at(t);
    rotation_ = rotation_at(t);
    turned_ = !(rotation_ == Quat{});
    rot_ = matrix_of(rotation_);
    normal_ = turned_ ? rot_ * body_normal_ : body_normal_;
}

void Wall::set_motion(const WallMotion& motion, double t_now) {
    anchor_displacement_ += motion_.displacement(anchor_time_, t_now);
    anchor_rotation_ = rotation_at(t_now);
    anchor_time_ = t_now;
    motion_ = motion;
    move_to(t_now);
}

void Wall::translate(const Vec3& d) {
    anchor_displacement_ += d;
    displacement_ += d;
}

double Wall::travel_since(const Placement& then) const {
    const double moved = norm(displacement_ - then.displacement);
    if (rotation_ == then.rotation) return moved;
    return moved + rotation_angle(rotation_ * conjugate(then.rotation)) * reach_;  // infinite for a plane
}

namespace {

Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
    const Vec3 ab = b - a;
    const double s = std::clamp(dot(p - a, ab) / norm2(ab), 0.0, 1.0);
    return a + s * ab;
}

}  // namespace

WallProximity Wall::proximity_general(const Vec3& centre) const {
    if (mesh_) {
        if (!turned_) {
            const MeshNearest m = mesh_->nearest(centre - displacement_);
            return {m.normal, m.distance};
        }
        const MeshNearest m = mesh_->nearest(to_body(centre));
        return {rot_ * m.normal, m.distance};
    }
    if (!turned_) return proximity_moved(centre, displacement_);
    // in the body frame, the normal turned back: distances do not change under a rotation
    WallProximity near = proximity_moved(to_body(centre), Vec3{});
    near.normal = rot_ * near.normal;
    return near;
}

WallProximity Wall::proximity_moved(const Vec3& centre, const Vec3& offset) const {
    if (def_.shape == WallShape::plane) return plane_proximity(centre, offset);
    const double signed_distance = plane_proximity(centre, offset).distance;

    // Face: the projection of the centre falls inside every edge.
    bool inside = true;
    const std::size_t n = def_.vertices.size();
    const auto corner = [&](std::size_t k) { return def_.vertices[k] + offset; };
    for (std::size_t k = 0; k < n && inside; ++k)
        if (dot(centre - corner(k), edge_out_[k]) > 0) inside = false;
    if (inside) {
        const Vec3 nrm = signed_distance >= 0 ? body_normal_ : -body_normal_;
        return {nrm, std::abs(signed_distance)};
    }
    // Edge or corner: the nearest point of the boundary.
    double best = std::numeric_limits<double>::infinity();
    Vec3 nearest;
    for (std::size_t k = 0; k < n; ++k) {
        const Vec3 q = closest_on_segment(centre, corner(k), corner((k + 1) % n));
        const double d2 = norm2(centre - q);
        if (d2 < best) {
            best = d2;
            nearest = q;
        }
    }
    const double d = std::sqrt(best);
    if (d == 0.0) return {body_normal_, 0.0};
    return {(centre - nearest) / d, d};
}

void Wall::bounds(Vec3& lo, Vec3& hi) const {
    const double inf = std::numeric_limits<double>::infinity();
    if (!is_bounded()) {
        lo = {-inf, -inf, -inf};
        hi = {inf, inf, inf};
        return;
    }
    if (mesh_ && !turned_) {
        lo = mesh_->lower() + displacement_;
        hi = mesh_->upper() + displacement_;
        return;
    }
    if (mesh_) {  // the box of the turned corners of the mesh's box: it holds the mesh
        lo = {inf, inf, inf};
        hi = {-inf, -inf, -inf};
        const Vec3 &a = mesh_->lower(), &b = mesh_->upper();
        for (int c = 0; c < 8; ++c) {
            const Vec3 p = to_world({c & 1 ? b.x : a.x, c & 2 ? b.y : a.y, c & 4 ? b.z : a.z});
            lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
            hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
        }
        return;
    }
    lo = {inf, inf, inf};
    hi = {-inf, -inf, -inf};
    for (std::size_t k = 0; k < vertex_count(); ++k) {
        const Vec3 p = vertex(k);
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
}

}  // namespace demmat
