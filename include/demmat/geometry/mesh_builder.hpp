#pragma once
// Builds a Mesh from polygons given one at a time, welding their vertices as they come: a
// vertex within the tolerance (1e-9 of the diagonal of the box given up front) of one already
// seen becomes that one, so that shared edges and vertices are one feature each (mesh.hpp).
// The box is given first because the tolerance must be known before the first weld; an STL
// reader knows it once the triangles are read, a scenario once its polygons are.
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "demmat/core/vec3.hpp"
#include "demmat/geometry/mesh.hpp"

namespace demmat {

class MeshBuilder {
public:
    MeshBuilder(const Vec3& lo, const Vec3& hi);
    // Adds one convex planar polygon (any orientation). Checked in build().
    void add(const Vec3* vertices, std::size_t count);
    std::size_t faces() const { return offsets_.size() - 1; }
    // Throws std::invalid_argument when a face is not a valid polygon (after welding), or, with
    // drop_invalid, leaves such faces out (a triangle smaller than the weld tolerance collapses)
    // and counts them in *dropped; then throws only when no face is left.
    std::shared_ptr<const Mesh> build(bool drop_invalid = false, std::size_t* dropped = nullptr) &&;

private:
    std::uint32_t weld(const Vec3& p);
    std::uint64_t key(long long x, long long y, long long z) const;

    Vec3 lo_;
    double tolerance_;
    std::vector<Vec3> vertices_;
    std::vector<std::uint32_t> offsets_{0}, corners_;
    std::unordered_map<std::uint64_t, std::uint32_t> first_;  // cell -> latest vertex in it
    std::vector<std::uint32_t> next_;                           // the vertex before it in that cell
};

}  // namespace demmat
