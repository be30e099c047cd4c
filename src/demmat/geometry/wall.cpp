#include "demmat/geometry/wall.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace demmat {

Vec3 WallMotion::displacement(double t0, double t1) const {
    // time spent moving within [t0, t1]
    const double moving = std::max(0.0, std::min(stop, t1) - std::max(start, t0));
    return velocity * moving;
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
    if (!is_finite(d.motion.velocity)) return "wall velocity must be finite";
    if (!(d.motion.start <= d.motion.stop)) return "wall motion must start before it stops";
    return {};
}

Wall::Wall(const WallDef& def) : def_(def) {
    if (auto err = validate(def_); !err.empty())
        throw std::invalid_argument(fmt::format("wall '{}': {}", def_.name, err));
    if (def_.shape == WallShape::plane) {
        unit_normal_ = def_.normal / norm(def_.normal);
        reference_ = def_.point;
    } else if (def_.shape == WallShape::mesh) {
        mesh_ = def_.mesh;
        reference_ = mesh_->vertex_centroid();
    } else {
        const Vec3 nn = newell_normal(def_.vertices);
        unit_normal_ = nn / norm(nn);
        reference_ = centroid(def_.vertices);
        const std::size_t n = def_.vertices.size();
        for (std::size_t k = 0; k < n; ++k) {
            const Vec3 e = def_.vertices[(k + 1) % n] - def_.vertices[k];
            const Vec3 out = cross(e, unit_normal_);
            edge_out_.push_back(out / norm(out));
        }
    }
    motion_ = def_.motion;
    move_to(0.0);
}

void Wall::move_to(double t) {
    displacement_ = anchor_displacement_ + motion_.displacement(anchor_time_, t);
    velocity_ = motion_.velocity_at(t);
}

void Wall::set_motion(const WallMotion& motion, double t_now) {
    anchor_displacement_ += motion_.displacement(anchor_time_, t_now);
    anchor_time_ = t_now;
    motion_ = motion;
    move_to(t_now);
}

void Wall::translate(const Vec3& d) {
    anchor_displacement_ += d;
    displacement_ += d;
}

namespace {

Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
    const Vec3 ab = b - a;
    const double s = std::clamp(dot(p - a, ab) / norm2(ab), 0.0, 1.0);
    return a + s * ab;
}

}  // namespace

WallProximity Wall::proximity(const Vec3& centre) const {
    const Vec3 rel = centre - reference_point();
    const double signed_distance = dot(rel, unit_normal_);
    if (def_.shape == WallShape::plane) return {unit_normal_, signed_distance};
    if (mesh_) {
        const MeshNearest m = mesh_->nearest(centre - displacement_);
        return {m.normal, m.distance};
    }

    // Face: the projection of the centre falls inside every edge.
    bool inside = true;
    const std::size_t n = def_.vertices.size();
    for (std::size_t k = 0; k < n && inside; ++k)
        if (dot(centre - vertex(k), edge_out_[k]) > 0) inside = false;
    if (inside) {
        const Vec3 nrm = signed_distance >= 0 ? unit_normal_ : -unit_normal_;
        return {nrm, std::abs(signed_distance)};
    }
    // Edge or corner: the nearest point of the boundary.
    double best = std::numeric_limits<double>::infinity();
    Vec3 nearest;
    for (std::size_t k = 0; k < n; ++k) {
        const Vec3 q = closest_on_segment(centre, vertex(k), vertex((k + 1) % n));
        const double d2 = norm2(centre - q);
        if (d2 < best) {
            best = d2;
            nearest = q;
        }
    }
    const double d = std::sqrt(best);
    if (d == 0.0) return {unit_normal_, 0.0};
    return {(centre - nearest) / d, d};
}

void Wall::bounds(Vec3& lo, Vec3& hi) const {
    const double inf = std::numeric_limits<double>::infinity();
    if (!is_bounded()) {
        lo = {-inf, -inf, -inf};
        hi = {inf, inf, inf};
        return;
    }
    if (mesh_) {
        lo = mesh_->lower() + displacement_;
        hi = mesh_->upper() + displacement_;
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
