// Mesh wall shape: welding, topology (edges and what meets at them), the face grid, and the
// per-feature contact search described in mesh.hpp.
#include "demmat/geometry/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "demmat/geometry/mesh_builder.hpp"
#include "demmat/geometry/wall.hpp"

namespace demmat {

namespace {

constexpr double kMergeFraction = 1e-9;  // of the reach: two contacts this close are one

Vec3 newell(const Vec3* const* v, std::size_t n) {
    Vec3 s;
    for (std::size_t k = 0; k < n; ++k) {
        const Vec3& a = *v[k];
        const Vec3& b = *v[(k + 1) % n];
        s.x += (a.y - b.y) * (a.z + b.z);
        s.y += (a.z - b.z) * (a.x + b.x);
        s.z += (a.x - b.x) * (a.y + b.y);
    }
    return s;
}

}  // namespace

Mesh::Mesh(std::vector<Vec3> vertices, std::vector<std::uint32_t> face_offsets, std::vector<std::uint32_t> face_vertices)
    : vertices_(std::move(vertices)), face_offsets_(std::move(face_offsets)), face_vertices_(std::move(face_vertices)) {
    if (face_offsets_.size() < 2 || face_offsets_.front() != 0 || face_offsets_.back() != face_vertices_.size())
        throw std::invalid_argument("a mesh needs at least one face");
    for (const Vec3& v : vertices_)
        if (!is_finite(v)) throw std::invalid_argument("mesh vertices must be finite");
    std::vector<Vec3> corners;
    std::vector<const Vec3*> ring;
    face_normal_.resize(face_count());
    for (std::size_t f = 0; f < face_count(); ++f) {
        if (face_offsets_[f + 1] < face_offsets_[f] + 3)
            throw std::invalid_argument(fmt::format("mesh face {}: a face needs at least 3 vertices", f));
        corners.clear();
        ring.clear();
        for (std::uint32_t c = face_offsets_[f]; c < face_offsets_[f + 1]; ++c) {
            if (face_vertices_[c] >= vertices_.size())
                throw std::invalid_argument(fmt::format("mesh face {}: vertex index {} out of range", f, face_vertices_[c]));
            corners.push_back(vertices_[face_vertices_[c]]);
            ring.push_back(&vertices_[face_vertices_[c]]);
        }
        // the polygon wall's own checks: planar, convex, in order, no repeated vertex
        if (auto err = validate(WallDef::polygon(corners)); !err.empty())
            throw std::invalid_argument(fmt::format("mesh face {}: {}", f, err));
        const Vec3 n = newell(ring.data(), ring.size());
        face_normal_[f] = n / norm(n);
    }
    lo_ = hi_ = vertices_.empty() ? Vec3{} : vertices_[face_vertices_[0]];
    for (std::uint32_t v : face_vertices_) {
        const Vec3& p = vertices_[v];
        lo_ = {std::min(lo_.x, p.x), std::min(lo_.y, p.y), std::min(lo_.z, p.z)};
        hi_ = {std::max(hi_.x, p.x), std::max(hi_.y, p.y), std::max(hi_.z, p.z)};
    }
    build_topology();
    build_grid();
}

std::shared_ptr<const Mesh> Mesh::from_polygons(const std::vector<std::vector<Vec3>>& polygons) {
    Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
            std::numeric_limits<double>::infinity()};
    Vec3 hi = -lo;
    for (const auto& poly : polygons)
        for (const Vec3& p : poly) {
            lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
            hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
        }
    MeshBuilder b(lo, hi);
    for (const auto& poly : polygons) b.add(poly.data(), poly.size());
    return std::move(b).build();
}

Vec3 Mesh::vertex_centroid() const {
    Vec3 c;
    for (const Vec3& v : vertices_) c += v;
    return c / static_cast<double>(vertices_.size());
}

void Mesh::build_topology() {
    // every corner's edge, sorted by its two vertices, so that the corners of one edge are adjacent
    struct Use {
        std::uint32_t lo, hi, corner, face;
    };
    std::vector<Use> uses;
    uses.reserve(face_vertices_.size());
    for (std::uint32_t f = 0; f < face_count(); ++f) {
        const std::uint32_t b = face_offsets_[f], n = face_offsets_[f + 1] - b;
        for (std::uint32_t k = 0; k < n; ++k) {
            const std::uint32_t u = face_vertices_[b + k], v = face_vertices_[b + (k + 1) % n];
            uses.push_back({std::min(u, v), std::max(u, v), b + k, f});
        }
    }
    std::sort(uses.begin(), uses.end(), [](const Use& a, const Use& b) {
        return a.lo != b.lo ? a.lo < b.lo : a.hi != b.hi ? a.hi < b.hi : a.corner < b.corner;
    });
    face_edge_.assign(face_vertices_.size(), 0);
    edge_face_offsets_.assign(1, 0);
    for (std::size_t k = 0; k < uses.size(); ++k) {
        if (k == 0 || uses[k].lo != uses[k - 1].lo || uses[k].hi != uses[k - 1].hi) {
            if (k > 0) edge_face_offsets_.push_back(static_cast<std::uint32_t>(edge_faces_.size()));
            edge_vertices_.push_back(uses[k].lo);
            edge_vertices_.push_back(uses[k].hi);
        }
        const auto e = static_cast<std::uint32_t>(edge_vertices_.size() / 2 - 1);
        face_edge_[uses[k].corner] = e;
        const bool reversed = face_vertices_[uses[k].corner] != uses[k].lo;
        edge_faces_.push_back(uses[k].face << 1 | (reversed ? 1u : 0u));
    }
    edge_face_offsets_.push_back(static_cast<std::uint32_t>(edge_faces_.size()));
    uses = {};

    vertex_edge_offsets_.assign(vertices_.size() + 1, 0);
    for (std::uint32_t v : edge_vertices_) ++vertex_edge_offsets_[v + 1];
    for (std::size_t v = 0; v < vertices_.size(); ++v) vertex_edge_offsets_[v + 1] += vertex_edge_offsets_[v];
    vertex_edges_.resize(edge_vertices_.size());
    std::vector<std::uint32_t> fill(vertex_edge_offsets_.begin(), vertex_edge_offsets_.end() - 1);
    for (std::size_t e = 0; e < edge_count(); ++e)
        for (int end = 0; end < 2; ++end) vertex_edges_[fill[edge_vertices_[2 * e + end]]++] = static_cast<std::uint32_t>(e);
}

int Mesh::cell_coord(double x, int axis) const {
    const double t = (x - lo_[axis]) / cell_;
    if (!(t >= 0)) return 0;  // below, or NaN
    if (t >= cells_[axis] - 1) return cells_[axis] - 1;
    return static_cast<int>(t);
}

void Mesh::build_grid() {
    // cells about the size of a face (the mean of the faces' largest box edge), so that a query
    // for a sphere smaller than a face visits a few cells and each face sits in a few; coarser
    // when that would make more than 8 cells a face
    const std::size_t nf = face_count();
    // each face's box, computed again where needed rather than stored (48 bytes a face)
    const auto face_box = [&](std::size_t f, Vec3& lo, Vec3& hi) {
        lo = hi = face_vertex(f, 0);
        for (std::size_t k = 1; k < face_size(f); ++k) {
            const Vec3& p = face_vertex(f, k);
            lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
            hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
        }
    };
    double mean = 0;
    for (std::size_t f = 0; f < nf; ++f) {
        Vec3 lo, hi;
        face_box(f, lo, hi);
        mean += std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    }
    cell_ = mean / static_cast<double>(nf);
    const double limit = 8.0 * static_cast<double>(nf) + 1024.0;
    while (true) {
        double total = 1;
        for (int a = 0; a < 3; ++a) total *= std::max(1.0, std::ceil((hi_[a] - lo_[a]) / cell_));
        if (total <= limit) break;
        cell_ *= std::max(1.01, std::cbrt(total / limit));
    }
    for (int a = 0; a < 3; ++a) cells_[a] = static_cast<int>(std::max(1.0, std::ceil((hi_[a] - lo_[a]) / cell_)));
    const std::size_t ncell = static_cast<std::size_t>(cells_[0]) * cells_[1] * cells_[2];
    const auto cell_range = [&](std::size_t f, std::array<int, 3>& c0, std::array<int, 3>& c1) {
        Vec3 lo, hi;
        face_box(f, lo, hi);
        for (int a = 0; a < 3; ++a) {
            c0[a] = cell_coord(lo[a], a);
            c1[a] = cell_coord(hi[a], a);
        }
    };
    const auto index = [&](int x, int y, int z) {
        return (static_cast<std::size_t>(z) * cells_[1] + static_cast<std::size_t>(y)) * cells_[0] + static_cast<std::size_t>(x);
    };
    cell_offsets_.assign(ncell + 1, 0);
    std::array<int, 3> c0, c1;
    for (int pass = 0; pass < 2; ++pass) {
        std::vector<std::uint32_t> fill;
        if (pass == 1) {
            for (std::size_t c = 0; c < ncell; ++c) cell_offsets_[c + 1] += cell_offsets_[c];
            cell_faces_.resize(cell_offsets_[ncell]);
            fill.assign(cell_offsets_.begin(), cell_offsets_.end() - 1);
        }
        for (std::size_t f = 0; f < nf; ++f) {
            cell_range(f, c0, c1);
            for (int z = c0[2]; z <= c1[2]; ++z)
                for (int y = c0[1]; y <= c1[1]; ++y)
                    for (int x = c0[0]; x <= c1[0]; ++x) {
                        if (pass == 0) ++cell_offsets_[index(x, y, z) + 1];
                        else cell_faces_[fill[index(x, y, z)]++] = static_cast<std::uint32_t>(f);
                    }
        }
    }
}

template <class Fn>
void Mesh::for_faces_near(const Vec3& p, double reach, Fn&& fn) const {
    for (int a = 0; a < 3; ++a)
        if (p[a] + reach < lo_[a] || p[a] - reach > hi_[a]) return;
    std::array<int, 3> c0, c1;
    for (int a = 0; a < 3; ++a) {
        c0[a] = cell_coord(p[a] - reach, a);
        c1[a] = cell_coord(p[a] + reach, a);
    }
    for (int z = c0[2]; z <= c1[2]; ++z)
        for (int y = c0[1]; y <= c1[1]; ++y)
            for (int x = c0[0]; x <= c1[0]; ++x) {
                const std::size_t c =
                    (static_cast<std::size_t>(z) * cells_[1] + static_cast<std::size_t>(y)) * cells_[0] + static_cast<std::size_t>(x);
                for (std::uint32_t k = cell_offsets_[c]; k < cell_offsets_[c + 1]; ++k) fn(cell_faces_[k]);
            }
}

Mesh::Closest Mesh::closest_on_face(std::size_t f, const Vec3& p) const {
    const Vec3& n = face_normal_[f];
    const std::uint32_t b = face_offsets_[f], m = face_offsets_[f + 1] - b;
    const std::uint32_t* idx = &face_vertices_[b];
    // strictly inside every edge: the face itself; on an edge's line counts as that edge
    bool inside = true;
    for (std::uint32_t k = 0; k < m && inside; ++k) {
        const Vec3& a = vertices_[idx[k]];
        const Vec3& e = vertices_[idx[(k + 1) % m]];
        if (dot(p - a, cross(e - a, n)) >= 0) inside = false;
    }
    if (inside) {
        const double sd = dot(p - vertices_[idx[0]], n);
        return {p - sd * n, sd >= 0 ? n : -n, std::abs(sd), Feature::face, static_cast<std::uint32_t>(f),
                static_cast<std::uint32_t>(f)};
    }
    Closest best{{}, {}, std::numeric_limits<double>::infinity(), Feature::vertex, 0, static_cast<std::uint32_t>(f)};
    double best2 = std::numeric_limits<double>::infinity();
    for (std::uint32_t k = 0; k < m; ++k) {
        const std::uint32_t ia = idx[k], ib = idx[(k + 1) % m];
        const Vec3& a = vertices_[ia];
        const Vec3 ab = vertices_[ib] - a;
        const double s = dot(p - a, ab) / norm2(ab);
        Vec3 q;
        Feature feature;
        std::uint32_t id;
        if (s <= 0) {
            q = a, feature = Feature::vertex, id = ia;
        } else if (s >= 1) {
            q = vertices_[ib], feature = Feature::vertex, id = ib;
        } else {
            q = a + s * ab, feature = Feature::edge, id = face_edge_[b + k];
        }
        const double d2 = norm2(p - q);
        if (d2 < best2) {
            best2 = d2;
            best.point = q;
            best.feature = feature;
            best.id = id;
        }
    }
    best.distance = std::sqrt(best2);
    best.normal = best.distance > 0 ? (p - best.point) / best.distance : n;
    return best;
}

bool Mesh::is_local_minimum(const Closest& c, const Vec3& p) const {
    const Vec3 d = p - c.point;
    if (c.feature == Feature::face) return true;
    if (c.feature == Feature::edge) {
        const Vec3& lo = vertices_[edge_vertices_[2 * c.id]];
        const Vec3& hi = vertices_[edge_vertices_[2 * c.id + 1]];
        for (std::uint32_t k = edge_face_offsets_[c.id]; k < edge_face_offsets_[c.id + 1]; ++k) {
            const std::uint32_t use = edge_faces_[k];
            const Vec3 along = (use & 1u) ? lo - hi : hi - lo;  // the edge as its face runs it
            if (dot(d, cross(face_normal_[use >> 1], along)) > 0) return false;  // into that face is closer
        }
        return true;
    }
    const Vec3& v = vertices_[c.id];
    for (std::uint32_t k = vertex_edge_offsets_[c.id]; k < vertex_edge_offsets_[c.id + 1]; ++k) {
        const std::uint32_t e = vertex_edges_[k];
        const std::uint32_t w = edge_vertices_[2 * e] == c.id ? edge_vertices_[2 * e + 1] : edge_vertices_[2 * e];
        if (dot(d, vertices_[w] - v) > 0) return false;  // along that edge is closer
    }
    return true;
}

MeshNearest Mesh::nearest(const Vec3& p) const {
    Vec3 gap;
    for (int a = 0; a < 3; ++a) {
        const double g = std::max({lo_[a] - p[a], p[a] - hi_[a], 0.0});
        (a == 0 ? gap.x : a == 1 ? gap.y : gap.z) = g;
    }
    // a face at distance d <= r has its box inside the query box of reach r, so the nearest one
    // found within r is the nearest of all
    double r = norm(gap) + cell_;
    while (true) {
        Closest best{{}, {}, std::numeric_limits<double>::infinity(), Feature::face, 0, 0};
        for_faces_near(p, r, [&](std::uint32_t f) {
            const Closest c = closest_on_face(f, p);
            if (c.distance < best.distance) best = c;
        });
        bool covers = true;
        for (int a = 0; a < 3; ++a) covers = covers && p[a] - r <= lo_[a] && p[a] + r >= hi_[a];
        if (best.distance <= r || covers) return {best.normal, best.distance};
        r *= 2;
    }
}

bool Mesh::within(const Vec3& p, double reach) const {
    bool found = false;
    for_faces_near(p, reach, [&](std::uint32_t f) {
        if (!found) found = closest_on_face(f, p).distance < reach;
    });
    return found;
}

std::size_t Mesh::contacts(const Vec3& p, double reach, MeshContact* out) const {
    std::array<Closest, kMaxMeshContacts> kept;
    std::size_t m = 0;
    const double merge2 = (kMergeFraction * reach) * (kMergeFraction * reach);
    for_faces_near(p, reach, [&](std::uint32_t f) {
        const Closest c = closest_on_face(f, p);
        if (!(c.distance < reach)) return;
        for (std::size_t k = 0; k < m; ++k)
            if (kept[k].feature == c.feature && kept[k].id == c.id) return;  // reached from another face
        if (!is_local_minimum(c, p)) return;
        for (std::size_t k = 0; k < m; ++k)
            if (norm2(kept[k].point - c.point) <= merge2) return;  // the same point to round-off
        if (m < kMaxMeshContacts) {
            kept[m++] = c;
            return;
        }
        std::size_t worst = 0;
        for (std::size_t k = 1; k < m; ++k)
            if (kept[k].distance > kept[worst].distance) worst = k;
        if (c.distance < kept[worst].distance) kept[worst] = c;
    });
    for (std::size_t k = 0; k < m; ++k) out[k] = {kept[k].normal, kept[k].distance, kept[k].point};
    return m;
}

}  // namespace demmat
