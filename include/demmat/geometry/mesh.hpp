#pragma once
// The shape of a rigid mesh wall: convex planar polygons (STL triangles, the rectangles of a
// tool such as the keel) whose shared vertices are welded, so that shared edges and vertices
// are one feature each. The paper has only planes and finite flat walls (eq 28, section 5);
// everything here is a choice where it is silent:
//
//  - Contacts are the local minima of the distance from the sphere centre to the surface, one
//    per closest feature (face interior, edge, vertex), found like this: every face near the
//    centre gives its closest point and the feature that holds it (the face when the centre
//    projects strictly inside it, else the nearest point of its boundary: an edge, or a vertex
//    at an end of one). A face point is always a local minimum. An edge point q is one only if
//    moving from q into none of the faces of that edge brings it closer: dot(c - q, t_F) <= 0
//    for each such face F, t_F the in-plane direction from the edge into F. A vertex v is one
//    only if no edge at v leads closer: dot(c - v, w - v) <= 0 for each edge (v, w) (the face
//    sectors between convex edges then lead no closer either). A feature reached from several
//    faces counts once, and a point within 1e-9 of the reach of an earlier one is that one
//    again (round-off at a seam, the centre exactly over an edge or a vertex).
//    So a flat mesh gives one contact wherever the sphere is (face, shared edge, vertex shared
//    by any number of faces), a convex ridge one contact at the ridge with its normal from the
//    ridge point, and a concave groove one contact on each face the sphere touches: what the
//    same sphere would get from the planes of those faces.
//  - At most kMaxMeshContacts contacts per sphere and mesh; beyond that (a sphere in a cone of
//    many thin facets) the deepest are kept.
//  - Vertices closer than 1e-9 of the mesh's extent are welded into one (a mesh's facets
//    meet exactly in a conforming mesh; the keel's flanks, computed from their own centres,
//    meet to round-off). A T-junction (an edge ending on the middle of another) is not welded;
//    its features count separately.
//  - Faces are two-sided and have no thickness (like a single polygon wall); the mesh need not
//    be closed or oriented.
//  - Faces are found through a uniform grid of cells over the mesh's box, each face listed in
//    every cell its box overlaps, so a query visits the faces near the centre only.
//  - Everything is in the body frame (the mesh as defined): the wall takes a query point into
//    it (minus the displacement, and turned back when the wall has turned: Wall::to_body) and
//    turns the normals found back out, so the faces, their topology and the grid never move.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "demmat/core/vec3.hpp"

namespace demmat {

inline constexpr std::size_t kMaxMeshContacts = 8;

// One local minimum of the distance from a sphere centre to the mesh.
struct MeshContact {
    Vec3 normal;      // unit, from the mesh towards the centre
    double distance;  // >= 0
    Vec3 point;       // the closest point, body frame
};

struct MeshNearest {
    Vec3 normal;  // unit, from the mesh towards the point (a face's normal when on it)
    double distance;
};

class Mesh {
public:
    // Faces as index lists into `vertices`: face f has vertices face_vertices[face_offsets[f]
    // .. face_offsets[f + 1]), planar, convex, in order around it. Vertices must already be
    // welded (from_polygons does it). Throws std::invalid_argument naming the bad face.
    Mesh(std::vector<Vec3> vertices, std::vector<std::uint32_t> face_offsets, std::vector<std::uint32_t> face_vertices);

    // Welds the polygons' vertices (1e-9 of the extent) and builds the mesh.
    static std::shared_ptr<const Mesh> from_polygons(const std::vector<std::vector<Vec3>>& polygons);

    std::size_t vertex_count() const { return vertices_.size(); }
    const Vec3& vertex(std::size_t k) const { return vertices_[k]; }
    std::size_t face_count() const { return face_offsets_.size() - 1; }
    std::size_t face_size(std::size_t f) const { return face_offsets_[f + 1] - face_offsets_[f]; }
    const Vec3& face_vertex(std::size_t f, std::size_t k) const { return vertices_[face_vertices_[face_offsets_[f] + k]]; }
    std::size_t edge_count() const { return edge_vertices_.size() / 2; }
    Vec3 vertex_centroid() const;
    const Vec3& lower() const { return lo_; }
    const Vec3& upper() const { return hi_; }

    // The nearest point of the mesh to p, for anything off the step path (start checks, placing
    // a tool, building the contact list): exact, through the grid, searching farther until found.
    MeshNearest nearest(const Vec3& p) const;
    // Whether some face lies closer than reach to p.
    bool within(const Vec3& p, double reach) const;
    // The contacts of a sphere centred at p: the local minima closer than reach, counted once
    // (file header). Writes at most kMaxMeshContacts into out, returns how many.
    std::size_t contacts(const Vec3& p, double reach, MeshContact* out) const;

private:
    enum class Feature : std::uint8_t { face, edge, vertex };
    struct Closest {
        Vec3 point;
        Vec3 normal;  // unit, towards the query point (the face's normal when on it)
        double distance;
        Feature feature;
        std::uint32_t id;    // face, edge or vertex index
        std::uint32_t face;  // the face it was found from
    };
    Closest closest_on_face(std::size_t f, const Vec3& p) const;
    bool is_local_minimum(const Closest& c, const Vec3& p) const;
    // fn(face) for every face listed in a cell that the box [p - reach, p + reach] overlaps
    // (a face may come more than once)
    template <class Fn>
    void for_faces_near(const Vec3& p, double reach, Fn&& fn) const;
    void build_topology();
    void build_grid();
    int cell_coord(double x, int axis) const;

    std::vector<Vec3> vertices_;
    std::vector<std::uint32_t> face_offsets_, face_vertices_;
    std::vector<Vec3> face_normal_;          // unit, right-handed with the face's vertex order
    std::vector<std::uint32_t> face_edge_;   // edge of corner k (vertex k -> k + 1), beside face_vertices_
    std::vector<std::uint32_t> edge_vertices_;         // 2 per edge, lower index first
    std::vector<std::uint32_t> edge_face_offsets_;     // faces of each edge
    std::vector<std::uint32_t> edge_faces_;            // face << 1 | (1 when it runs the edge high -> low)
    std::vector<std::uint32_t> vertex_edge_offsets_, vertex_edges_;  // edges at each vertex
    Vec3 lo_, hi_;                                     // the box of the vertices
    double cell_ = 1.0;                                // grid cell size
    std::array<int, 3> cells_{1, 1, 1};
    std::vector<std::uint32_t> cell_offsets_, cell_faces_;
};

}  // namespace demmat
