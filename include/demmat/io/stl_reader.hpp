#pragma once
// STL triangle meshes as walls: a mesh is one wall (WallDef::from_mesh, geometry/mesh.hpp) whose
// faces are its triangles, with shared vertices welded, so a sphere on a shared edge or vertex
// has one contact. Faces are two-sided, so the facet normals and the winding carry no meaning
// and are ignored.
//
// A file is read a block (64 KiB) at a time, never whole: the triangles (72 bytes each, as
// doubles) are the reader's only memory that grows with the file, and the mesh built from them
// (welded vertices, faces, edges, a face grid) is about as large again.
//
// Formats read:
//  - binary STL: an 80-byte header, a little-endian uint32 triangle count, then per triangle
//    12 little-endian float32 (normal, three vertices) and a 2-byte attribute word (ignored);
//    the file is exactly 84 + 50 * count bytes.
//  - ASCII STL: one statement a line, keywords case-insensitive, any whitespace (CR included):
//        solid [name]
//          facet normal ni nj nk
//            outer loop
//              vertex x y z      (three times)
//            endloop
//          endfacet              (any number of facets)
//        endsolid [name]
//    Several solid ... endsolid blocks may follow one another; solid_name is the first one's.
//
// Detection rule, and why: binary when the size is exactly 84 + 50 * (the header's count),
// whatever the header says. The 80-byte header is free text, and many exporters (SolidWorks among
// them) begin it with "solid", so the leading word alone cannot tell the formats apart, whereas an
// ASCII file whose size happens to match its own bytes 80..83 read as a count is vanishingly rare
// (and if such a file then fails as binary but reads as ASCII, ASCII is taken). Otherwise the file
// is ASCII when its first word (after optional whitespace and a UTF-8 byte order mark) is "solid".
// Otherwise, or when a "solid" file holds control bytes that no text file has and fails as ASCII,
// it is reported as a damaged binary file (the size it should have against the size it has).
//
// Errors throw StlError whose message begins with the file name: for ASCII "name:line: expected
// ..., got '...'", for binary the expected against the actual size, or the (0-based) index of a
// triangle with a non-finite coordinate. A mesh with no triangles left is an error.
//
// Degenerate (zero-area) triangles are dropped and counted: a triangle is kept only when
// |(b - a) x (c - a)| > 1e-10 L^2, L its longest edge, a margin of 100 over the zero-area test of
// validate(), and validate() accepts it as a polygon as it stands (which also drops slivers so
// small against their distance from the origin that rounding leaves them non-planar), so every
// kept triangle makes a valid wall. ASCII coordinates beyond 1e100 in magnitude are refused
// (the area test would overflow); binary float32 cannot reach that.
//
// The reader never trusts the input: every read is bounds-checked, every loop is bounded by the
// input size and the triangle count by what the size allows, so any bytes give a mesh or StlError.
#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "demmat/core/vec3.hpp"
#include "demmat/geometry/wall.hpp"

namespace demmat::io {

class StlError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct StlMesh {
    std::vector<std::array<Vec3, 3>> triangles;  // in file order, degenerate ones left out
    std::string solid_name;                      // ASCII: after "solid"; binary: the header text
    bool binary = false;
    std::size_t dropped_degenerate = 0;  // zero-area triangles left out
};

// Reads an ASCII or binary STL file (format detected as above). Throws StlError.
StlMesh read_stl(const std::string& path);

// The same from bytes in memory; name_for_messages stands for the file name in errors.
StlMesh parse_stl(std::string_view bytes, const std::string& name_for_messages);

// One mesh wall of all the triangles, vertex p placed at scale * p + offset, with the given
// material and name. A triangle that the transform or the weld (mesh_builder.hpp: vertices
// within 1e-9 of the mesh's extent are one) leaves degenerate is left out, as the reader leaves
// out degenerate ones. Throws std::invalid_argument when scale is zero or not finite, offset is
// not finite, or no triangle is left (say an offset so large that their precision is lost).
// Takes the mesh by value and frees its triangles once welded: pass it with std::move.
WallDef mesh_to_wall(StlMesh mesh, int material, const std::string& name, double scale = 1.0,
                     const Vec3& offset = {});

// The triangles placed as above, as polygons, for a tool that joins an STL mesh to other faces
// (scenario `body`). Throws std::invalid_argument for a bad scale or offset.
std::vector<std::vector<Vec3>> mesh_polygons(const StlMesh& mesh, const std::string& name, double scale = 1.0,
                                             const Vec3& offset = {});

}  // namespace demmat::io
