// STL reader: ASCII and binary unit cubes, format detection, error messages, degenerate
// triangles, conversion to polygon walls, and a deterministic robustness loop over random and
// mutated input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "demmat/geometry/wall.hpp"
#include "demmat/io/stl_reader.hpp"

namespace {

using demmat::Vec3;
using demmat::WallDef;
using demmat::io::mesh_to_wall;
using demmat::io::parse_stl;
using demmat::io::read_stl;
using demmat::io::StlError;
using demmat::io::StlMesh;
using Triangle = std::array<Vec3, 3>;

// The unit cube [0,1]^3 as 12 triangles, two per face.
std::vector<Triangle> cube_triangles() {
    const auto v = [](int i, int j, int k) { return Vec3{double(i), double(j), double(k)}; };
    return {
        {v(0, 0, 0), v(0, 1, 0), v(1, 1, 0)}, {v(0, 0, 0), v(1, 1, 0), v(1, 0, 0)},  // z = 0
        {v(0, 0, 1), v(1, 0, 1), v(1, 1, 1)}, {v(0, 0, 1), v(1, 1, 1), v(0, 1, 1)},  // z = 1
        {v(0, 0, 0), v(1, 0, 0), v(1, 0, 1)}, {v(0, 0, 0), v(1, 0, 1), v(0, 0, 1)},  // y = 0
        {v(0, 1, 0), v(0, 1, 1), v(1, 1, 1)}, {v(0, 1, 0), v(1, 1, 1), v(1, 1, 0)},  // y = 1
        {v(0, 0, 0), v(0, 0, 1), v(0, 1, 1)}, {v(0, 0, 0), v(0, 1, 1), v(0, 1, 0)},  // x = 0
        {v(1, 0, 0), v(1, 1, 0), v(1, 1, 1)}, {v(1, 0, 0), v(1, 1, 1), v(1, 0, 1)},  // x = 1
    };
}

Vec3 unit_normal(const Triangle& t) {
    const Vec3 n = cross(t[1] - t[0], t[2] - t[0]);
    return n / norm(n);
}

enum class Normals { right, zero, wrong };

// ASCII STL in the common exporter layout: line 1 "solid", facet k on lines 2 + 7k .. 8 + 7k
// (facet, outer loop, 3 vertices, endloop, endfacet), then "endsolid".
std::string ascii_stl(const std::vector<Triangle>& tris, Normals normals = Normals::right,
                      const std::string& name = "cube") {
    std::string s = "solid " + name + "\n";
    for (const auto& t : tris) {
        Vec3 n = unit_normal(t);
        if (normals == Normals::zero) n = {};
        if (normals == Normals::wrong) n = Vec3{7.5, -3, 1e3};
        s += fmt::format("  facet normal {:e} {:e} {:e}\n    outer loop\n", n.x, n.y, n.z);
        for (const auto& p : t) s += fmt::format("      vertex {:e} {:e} {:e}\n", p.x, p.y, p.z);
        s += "    endloop\n  endfacet\n";
    }
    s += "endsolid " + name + "\n";
    return s;
}

void put_u32(std::string& s, std::uint32_t v) {
    for (int k = 0; k < 4; ++k) s += static_cast<char>((v >> (8 * k)) & 0xffu);
}
void put_float(std::string& s, float f) { put_u32(s, std::bit_cast<std::uint32_t>(f)); }
void put_vec(std::string& s, const Vec3& p) {
    put_float(s, float(p.x));
    put_float(s, float(p.y));
    put_float(s, float(p.z));
}

// Binary STL: 80-byte header (text, NUL padded), uint32 count, 50 bytes per triangle.
std::string binary_stl(const std::vector<Triangle>& tris, const std::string& header = "binary cube",
                       Normals normals = Normals::right) {
    std::string s = header.substr(0, 80);
    s.resize(80, '\0');
    put_u32(s, static_cast<std::uint32_t>(tris.size()));
    for (const auto& t : tris) {
        put_vec(s, normals == Normals::right ? unit_normal(t) : normals == Normals::zero ? Vec3{} : Vec3{7.5, -3, 1e3});
        for (const auto& p : t) put_vec(s, p);
        s += std::string("\x00\x00", 2);  // attribute byte count
    }
    return s;
}

// A binary record's coordinate: triangle t, vertex v (0..2), axis a (0..2).
std::size_t coord_offset(std::size_t t, std::size_t v, std::size_t a) { return 84 + 50 * t + 12 + 12 * v + 4 * a; }

void set_float(std::string& s, std::size_t at, float f) {
    const auto u = std::bit_cast<std::uint32_t>(f);
    for (int k = 0; k < 4; ++k) s[at + k] = static_cast<char>((u >> (8 * k)) & 0xffu);
}

// Replaces line `line` (1-based) of text, or removes it when `replacement` is empty.
std::string with_line(const std::string& text, std::size_t line, const std::string& replacement) {
    std::string out;
    std::size_t n = 1, pos = 0;
    while (pos < text.size()) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string::npos) end = text.size();
        const std::string current = text.substr(pos, end - pos);
        if (n != line)
            out += current + "\n";
        else if (!replacement.empty())
            out += replacement + "\n";
        pos = end + 1;
        ++n;
    }
    return out;
}

std::string line_of(const std::string& text, std::size_t line) {
    std::size_t pos = 0;
    for (std::size_t n = 1; n < line; ++n) pos = text.find('\n', pos) + 1;
    return text.substr(pos, text.find('\n', pos) - pos);
}

std::filesystem::path temp_file(const std::string& name, const std::string& bytes) {
    const auto path = std::filesystem::temp_directory_path() /
                      fmt::format("demmat_stl_test_{}_{}", ::getpid(), name);
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path;
}

// The StlError message from parsing, or a test failure when it parses or throws anything else.
std::string error_of(const std::string& bytes, const std::string& name) {
    try {
        const StlMesh m = parse_stl(bytes, name);
        ADD_FAILURE() << "parsed with " << m.triangles.size() << " triangles, expected an StlError";
    } catch (const StlError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "threw a non-StlError: " << e.what();
    }
    return {};
}

#define EXPECT_CONTAINS(haystack, needle) \
    EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "'" << (haystack) << "' lacks '" << (needle) << "'"

// ------------------------------------------------------------------------------------------------
// Valid files

TEST(StlReader, AsciiCubeGivesTheTwelveTrianglesExactly) {
    const StlMesh m = parse_stl(ascii_stl(cube_triangles()), "cube.stl");
    EXPECT_FALSE(m.binary);
    EXPECT_EQ(m.solid_name, "cube");
    EXPECT_EQ(m.dropped_degenerate, 0u);
    EXPECT_EQ(m.triangles, cube_triangles());
}

TEST(StlReader, BinaryCubeGivesTheSameTriangles) {
    const StlMesh m = parse_stl(binary_stl(cube_triangles()), "cube.stl");
    EXPECT_TRUE(m.binary);
    EXPECT_EQ(m.solid_name, "binary cube");
    EXPECT_EQ(m.dropped_degenerate, 0u);
    EXPECT_EQ(m.triangles, cube_triangles());
}

TEST(StlReader, BinaryWhoseHeaderBeginsWithSolidIsReadAsBinary) {
    for (const std::string header : {"solid cube", "solid", "  solid exported by a CAD tool", "SOLID x"}) {
        const StlMesh m = parse_stl(binary_stl(cube_triangles(), header), "cube.stl");
        EXPECT_TRUE(m.binary) << header;
        EXPECT_EQ(m.triangles, cube_triangles()) << header;
    }
    EXPECT_EQ(parse_stl(binary_stl(cube_triangles(), "solid cube"), "c.stl").solid_name, "cube");
}

TEST(StlReader, FacetNormalsAreIgnored) {
    const auto cube = cube_triangles();
    for (Normals n : {Normals::zero, Normals::wrong}) {
        EXPECT_EQ(parse_stl(ascii_stl(cube, n), "a.stl").triangles, cube);
        EXPECT_EQ(parse_stl(binary_stl(cube, "b", n), "b.stl").triangles, cube);
    }
    // the winding is kept as written, whichever way the normal points
    std::vector<Triangle> flipped = cube;
    for (auto& t : flipped) std::swap(t[1], t[2]);
    EXPECT_EQ(parse_stl(ascii_stl(flipped, Normals::wrong), "a.stl").triangles, flipped);
    // a non-finite normal in a binary file does not matter either
    std::string bin = binary_stl(cube);
    set_float(bin, 84 + 50 * 3, std::numeric_limits<float>::quiet_NaN());
    EXPECT_EQ(parse_stl(bin, "b.stl").triangles, cube);
}

TEST(StlReader, ReadsFilesInBothFormats) {
    const auto a = temp_file("cube_ascii.stl", ascii_stl(cube_triangles()));
    const auto b = temp_file("cube_binary.stl", binary_stl(cube_triangles(), "solid cube"));
    const StlMesh ma = read_stl(a.string()), mb = read_stl(b.string());
    EXPECT_FALSE(ma.binary);
    EXPECT_TRUE(mb.binary);
    EXPECT_EQ(ma.triangles, cube_triangles());
    EXPECT_EQ(mb.triangles, cube_triangles());
    std::filesystem::remove(a);
    std::filesystem::remove(b);
}

TEST(StlReader, AsciiToleratesLayoutVariants) {
    // CRLF, tabs, blank lines, leading whitespace and a byte order mark, upper case, '+' signs,
    // several solids one after another, no final newline
    const std::string text =
        "\xEF\xBB\xBF  \r\n\t\r\nSOLID  My Part \r\n"
        "facet normal 0 0 -1\r\n\touter   loop\r\n"
        "\tvertex +0 0 0\r\n\tVERTEX 0.0 1E0 0\r\n\t vertex 1 +1.0e+00 -0\r\n"
        "\tendloop\r\n\r\nEndFacet\r\nendsolid My Part\r\n"
        "solid second\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 1 0\nvertex 1 0 0\n"
        "endloop\nendfacet\nendsolid";
    const StlMesh m = parse_stl(text, "variants.stl");
    EXPECT_FALSE(m.binary);
    EXPECT_EQ(m.solid_name, "My Part");
    const auto cube = cube_triangles();
    ASSERT_EQ(m.triangles.size(), 2u);
    EXPECT_EQ(m.triangles[0], cube[0]);
    EXPECT_EQ(m.triangles[1], cube[1]);
}

// ------------------------------------------------------------------------------------------------
// Errors

TEST(StlReaderErrors, TruncatedBinarySaysExpectedAndActualSize) {
    for (const std::string header : {"binary cube", "solid cube"}) {
        const std::string bin = binary_stl(cube_triangles(), header);
        ASSERT_EQ(bin.size(), 684u);
        const std::string msg = error_of(bin.substr(0, 674), "cube.stl");
        EXPECT_CONTAINS(msg, "cube.stl");
        EXPECT_CONTAINS(msg, "truncated");
        EXPECT_CONTAINS(msg, "12 triangles");
        EXPECT_CONTAINS(msg, "expected size 684");
        EXPECT_CONTAINS(msg, "actual size 674");
    }
    EXPECT_CONTAINS(error_of(binary_stl(cube_triangles()) + "xx", "cube.stl"), "actual size 686");
    // shorter than a header and not ASCII
    EXPECT_CONTAINS(error_of(std::string("\x01\x02garbage", 9), "short.stl"), "short.stl: not an STL file");
}

TEST(StlReaderErrors, MissingEndloopNamesTheLine) {
    const std::string text = ascii_stl(cube_triangles());
    ASSERT_EQ(line_of(text, 7 + 7 * 3), "    endloop");  // facet 3's endloop
    const std::string msg = error_of(with_line(text, 7 + 7 * 3, ""), "mesh.stl");
    EXPECT_CONTAINS(msg, "mesh.stl:28: expected 'endloop', got 'endfacet'");
}

TEST(StlReaderErrors, MissingEndfacetNamesTheLine) {
    const std::string text = ascii_stl(cube_triangles());
    ASSERT_EQ(line_of(text, 8 + 7 * 5), "  endfacet");  // facet 5's endfacet
    const std::string msg = error_of(with_line(text, 8 + 7 * 5, ""), "mesh.stl");
    EXPECT_CONTAINS(msg, "mesh.stl:43: expected 'endfacet', got 'facet normal");
    // and at the very end of the file
    const std::string cut = text.substr(0, text.rfind("  endfacet"));
    EXPECT_CONTAINS(error_of(cut, "mesh.stl"), "mesh.stl:84: expected 'endfacet' after this line, got end of file");
}

TEST(StlReaderErrors, MisspelledKeywordSaysWhatWasExpected) {
    const std::string text = with_line(ascii_stl(cube_triangles()), 12, "vertx 1 2 3");
    EXPECT_EQ(error_of(text, "mesh.stl"), "mesh.stl:12: expected 'vertex x y z', got 'vertx 1 2 3'");
    const std::string four = with_line(ascii_stl(cube_triangles()), 14, "vertex 1 2 3");  // over endloop
    EXPECT_CONTAINS(error_of(four, "mesh.stl"), "mesh.stl:14: expected 'endloop', got 'vertex 1 2 3'");
    const std::string extra = with_line(ascii_stl(cube_triangles()), 12, "vertex 1 2 3 4");
    EXPECT_CONTAINS(error_of(extra, "mesh.stl"), "mesh.stl:12: expected 'vertex x y z'");
    const std::string facet = with_line(ascii_stl(cube_triangles()), 9, "facet 0 0 1");
    EXPECT_CONTAINS(error_of(facet, "mesh.stl"), "mesh.stl:9: expected 'facet normal ni nj nk' or 'endsolid name'");
}

TEST(StlReaderErrors, BadNumberNamesTheLineAndTheWord) {
    const std::string text = with_line(ascii_stl(cube_triangles()), 5, "      vertex 1.0.0 0 0");
    const std::string msg = error_of(text, "mesh.stl");
    EXPECT_CONTAINS(msg, "mesh.stl:5: expected a number, got '1.0.0'");
    EXPECT_CONTAINS(msg, "'vertex 1.0.0 0 0'");
    for (const std::string bad : {"1,5", "0x10", "--1", "+-1", "1e", "abc", "1f"}) {
        const std::string t = with_line(ascii_stl(cube_triangles()), 6, "vertex 0 " + bad + " 0");
        EXPECT_CONTAINS(error_of(t, "mesh.stl"), "mesh.stl:6: expected a number, got '" + bad + "'");
    }
    // a bad number in a normal is an error too, though the normal's value is ignored
    const std::string n = with_line(ascii_stl(cube_triangles()), 2, "facet normal 0 0 1.0.0");
    EXPECT_CONTAINS(error_of(n, "mesh.stl"), "mesh.stl:2: expected a number, got '1.0.0'");
    // numbers beyond double or beyond the reader's range
    EXPECT_CONTAINS(error_of(with_line(ascii_stl(cube_triangles()), 4, "vertex 1e400 0 0"), "m.stl"),
                    "m.stl:4: number '1e400' out of range");
    EXPECT_CONTAINS(error_of(with_line(ascii_stl(cube_triangles()), 4, "vertex 1e200 0 0"), "m.stl"),
                    "m.stl:4: coordinate '1e200' out of range");
}

TEST(StlReaderErrors, NonFiniteCoordinates) {
    for (const std::string bad : {"nan", "-nan", "NaN", "inf", "-infinity"}) {
        const std::string text = with_line(ascii_stl(cube_triangles()), 20, "vertex 0 " + bad + " 0");
        EXPECT_CONTAINS(error_of(text, "mesh.stl"), "mesh.stl:20: non-finite coordinate '" + bad + "'");
    }
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
        std::string bin = binary_stl(cube_triangles(), "solid cube");
        set_float(bin, coord_offset(7, 1, 1), bad);
        const std::string msg = error_of(bin, "cube.stl");
        EXPECT_CONTAINS(msg, "cube.stl: binary STL triangle 7 (0-based) has a non-finite coordinate");
    }
}

TEST(StlReaderErrors, NonexistentAndEmptyFiles) {
    const std::string missing = "/nonexistent_dir_for_demmat/no_such_mesh.stl";
    try {
        (void)read_stl(missing);
        ADD_FAILURE() << "read a nonexistent file";
    } catch (const StlError& e) {
        EXPECT_CONTAINS(e.what(), missing);
        EXPECT_CONTAINS(e.what(), "cannot open");
    }
    const auto empty = temp_file("empty.stl", "");
    try {
        (void)read_stl(empty.string());
        ADD_FAILURE() << "read an empty file";
    } catch (const StlError& e) {
        EXPECT_EQ(std::string(e.what()), empty.string() + ": empty file");
    }
    std::filesystem::remove(empty);
    // a directory opens but does not read
    EXPECT_THROW((void)read_stl(std::filesystem::temp_directory_path().string()), StlError);
}

TEST(StlReaderErrors, SolidAndNothingElse) {
    for (const std::string text : {"solid", "solid\n", "  solid cube  \n\n", "solid\r\n"}) {
        const std::string msg = error_of(text, "only.stl");
        EXPECT_CONTAINS(msg, "only.stl:1: expected 'facet normal ni nj nk' or 'endsolid name' after this line, "
                             "got end of file");
    }
    EXPECT_EQ(error_of("solid cube\nendsolid cube\n", "none.stl"), "none.stl: empty mesh: no triangles");
    // a missing endsolid, text after it, and a file that never says solid
    const std::string text = ascii_stl(cube_triangles());
    EXPECT_CONTAINS(error_of(text.substr(0, text.rfind("endsolid")), "m.stl"),
                    "m.stl:85: expected 'facet normal ni nj nk' or 'endsolid name' after this line, got end of file");
    EXPECT_CONTAINS(error_of(text + "junk\n", "m.stl"), "m.stl:87: expected 'solid name' or end of file, got 'junk'");
    EXPECT_CONTAINS(error_of("solidcube\n", "m.stl"), "m.stl: not an STL file");
}

TEST(StlReaderErrors, MessagesQuoteBinaryBytesSafely) {
    const std::string text = "solid x\nfacet normal 0 0 1\nouter\x01loop\n";
    EXPECT_CONTAINS(error_of(text, "m.stl"), "m.stl:3: expected 'outer loop', got 'outer\\x01loop'");
    const std::string msg = error_of("solid x\n" + std::string(500, 'q') + "\n", "m.stl");
    EXPECT_CONTAINS(msg, "m.stl:2: expected 'facet normal ni nj nk' or 'endsolid name', got 'qqq");
    EXPECT_LT(msg.size(), 200u);
}

// ------------------------------------------------------------------------------------------------
// Degenerate triangles

TEST(StlReader, DegenerateTrianglesAreDroppedAndCounted) {
    std::vector<Triangle> tris = cube_triangles();
    tris.insert(tris.begin() + 4, Triangle{Vec3{0, 0, 0}, Vec3{1, 1, 1}, Vec3{0.5, 0.5, 0.5}});  // collinear
    tris.insert(tris.begin() + 9, Triangle{Vec3{1, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}});        // repeated vertex
    tris.push_back(Triangle{Vec3{2, 2, 2}, Vec3{2, 2, 2}, Vec3{2, 2, 2}});                        // a point
    for (const StlMesh& m : {parse_stl(ascii_stl(tris, Normals::zero), "d.stl"), parse_stl(binary_stl(tris), "d.stl")}) {
        EXPECT_EQ(m.dropped_degenerate, 3u);
        EXPECT_EQ(m.triangles, cube_triangles());
    }
    const std::vector<Triangle> only_bad(tris.end() - 1, tris.end());
    EXPECT_EQ(error_of(ascii_stl(only_bad), "bad.stl"), "bad.stl: empty mesh: all 1 triangles are degenerate (zero area)");
    EXPECT_CONTAINS(error_of(binary_stl(only_bad), "bad.stl"), "bad.stl: empty mesh");
    EXPECT_EQ(error_of(binary_stl({}), "zero.stl"), "zero.stl: empty mesh: no triangles");
}

// ------------------------------------------------------------------------------------------------
// Walls

// A mesh is one wall (no longer a wall per triangle, which counted a sphere on a shared edge
// twice): the cube's 12 triangles are its faces, its 8 corners welded from their 36 copies.
TEST(StlWalls, MeshToWallGivesOneWeldedMeshWithScaleAndOffset) {
    const StlMesh m = parse_stl(binary_stl(cube_triangles()), "cube.stl");
    const double scale = 2.5;
    const Vec3 offset{1, -2, 3};
    const WallDef w = mesh_to_wall(m, 3, "box", scale, offset);
    EXPECT_EQ(w.name, "box");
    EXPECT_EQ(w.shape, demmat::WallShape::mesh);
    EXPECT_EQ(w.material, 3);
    EXPECT_EQ(demmat::validate(w), "");
    ASSERT_TRUE(w.mesh);
    const demmat::Mesh& mesh = *w.mesh;
    ASSERT_EQ(mesh.face_count(), 12u);
    EXPECT_EQ(mesh.vertex_count(), 8u);
    EXPECT_EQ(mesh.edge_count(), 18u);  // 12 cube edges and 6 face diagonals
    for (std::size_t k = 0; k < 12; ++k)
        for (std::size_t v = 0; v < 3; ++v) EXPECT_EQ(mesh.face_vertex(k, v), scale * m.triangles[k][v] + offset);
    // the cube [0,1]^3 becomes [1,3.5] x [-2,0.5] x [3,5.5]
    EXPECT_EQ(mesh.lower(), offset);
    EXPECT_EQ(mesh.upper(), (Vec3{3.5, 0.5, 5.5}));
    const demmat::Wall wall{w};
    EXPECT_EQ(wall.reference_point(), (Vec3{2.25, -0.75, 4.25}));  // the vertex centroid
    EXPECT_NEAR(wall.proximity({2.25, -0.75, 10}).distance, 10 - 5.5, 1e-12);

    EXPECT_EQ(mesh_to_wall(m, 0, "c").mesh->face_vertex(11, 1), (Vec3{1, 1, 1}));
    EXPECT_THROW(mesh_to_wall(m, 0, "c", 0.0), std::invalid_argument);
    EXPECT_THROW(mesh_to_wall(m, 0, "c", std::nan("")), std::invalid_argument);
    EXPECT_THROW(mesh_to_wall(m, 0, "c", 1.0, Vec3{std::numeric_limits<double>::infinity(), 0, 0}),
                 std::invalid_argument);
    EXPECT_THROW(mesh_to_wall(m, 0, "c", 1e308), std::invalid_argument);  // overflows to inf
    EXPECT_NO_THROW(mesh_to_wall(m, 0, "c", -1.0));                         // a mirror image is fine
}

// Reading streams the file: a binary and an ASCII file larger than the reader's blocks (64 KiB)
// and than its 1024-triangle batches, with lines cut across block ends, read back exactly.
TEST(StlReader, LargeFilesAreReadInBlocksExactly) {
    std::vector<Triangle> tris;
    for (int k = 0; k < 3000; ++k) {
        const double x = 0.001 * k;
        tris.push_back({Vec3{x, 0, 0}, Vec3{x + 0.5, 1, 0.25}, Vec3{x, 1, 1}});
    }
    for (const auto& bytes : {binary_stl(tris), ascii_stl(tris)}) {
        ASSERT_GT(bytes.size(), std::size_t{1} << 17);
        const std::string path = temp_file("large.stl", bytes).string();
        const StlMesh m = read_stl(path);
        ASSERT_EQ(m.triangles.size(), tris.size());
        for (std::size_t k = 0; k < tris.size(); ++k)
            for (std::size_t v = 0; v < 3; ++v) EXPECT_NEAR(norm(m.triangles[k][v] - tris[k][v]), 0.0, 1e-6);
        EXPECT_EQ(m.triangles, parse_stl(bytes, path).triangles);
    }
}

// ------------------------------------------------------------------------------------------------
// Robustness: any bytes give a mesh (of valid, finite triangles) or an StlError, nothing else.

enum class Outcome { mesh, error };

Outcome check_any(const std::string& bytes) {
    try {
        const StlMesh m = parse_stl(bytes, "fuzz.stl");
        EXPECT_FALSE(m.triangles.empty());
        for (const auto& t : m.triangles)
            for (const auto& p : t) EXPECT_TRUE(demmat::is_finite(p));
        // as a wall: valid, or refused when welding leaves no triangle (tiny ones far apart)
        try {
            EXPECT_EQ(demmat::validate(mesh_to_wall(m, 0, "f")), "");
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find("no face is left"), std::string::npos) << e.what();
        }
        return Outcome::mesh;
    } catch (const StlError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("fuzz.stl", 0), 0u) << e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "non-StlError exception: " << e.what();
    } catch (...) {
        ADD_FAILURE() << "non-standard exception";
    }
    return Outcome::error;
}

class Bytes {
public:
    explicit Bytes(std::uint64_t seed) : rng_(seed) {}
    std::uint64_t below(std::uint64_t n) { return n ? rng_() % n : 0; }
    char byte() { return static_cast<char>(rng_() & 0xffu); }
    std::string random(std::size_t n) {
        std::string s;
        for (std::size_t k = 0; k < n; ++k) s += byte();
        return s;
    }
    // Text from STL words, numbers of many shapes and whitespace: gets deep into the parser.
    std::string soup(std::size_t words) {
        static const std::array<const char*, 24> vocab = {
            "solid", "facet", "normal", "outer", "loop", "vertex", "endloop", "endfacet", "endsolid",
            "0", "1", "-1", "1e3", "nan", "inf", "1.0.0", "+2.5", "1e400", "0.5", "\n", "\n", "\r\n", " ", "\t"};
        std::string s = below(2) ? "solid " : "";
        for (std::size_t k = 0; k < words; ++k) {
            s += vocab[below(vocab.size())];
            s += below(3) ? " " : "\n";
        }
        return s;
    }
    std::string mutate(std::string s) {
        const std::uint64_t kind = below(6);
        if (s.empty()) return random(below(100));
        const std::size_t at = below(s.size());
        switch (kind) {
            case 0:  // flip a few bytes
                for (std::uint64_t k = 0, n = 1 + below(4); k < n; ++k) s[below(s.size())] = byte();
                break;
            case 1:  // truncate
                s.resize(at);
                break;
            case 2:  // delete a range
                s.erase(at, below(64));
                break;
            case 3:  // duplicate a range
                s.insert(at, s.substr(below(s.size()), below(64)));
                break;
            case 4:  // insert random bytes
                s.insert(at, random(1 + below(16)));
                break;
            default:  // flip one bit
                s[at] = static_cast<char>(s[at] ^ (1 << below(8)));
                break;
        }
        return s;
    }

private:
    std::mt19937_64 rng_;  // fully specified by the standard: the same sequence everywhere
};

TEST(StlRobustness, RandomBuffersGiveMeshOrStlError) {
    Bytes g(20240611);
    for (int k = 0; k < 2000; ++k) {
        std::string buf;
        switch (k % 5) {
            case 0: buf = g.random(g.below(200)); break;
            case 1: buf = "solid " + g.random(g.below(300)); break;
            case 2: buf = g.soup(g.below(120)); break;
            case 3: {  // a consistent binary size with random records (and sometimes a "solid" header)
                const auto count = static_cast<std::uint32_t>(g.below(8));
                buf = (k % 2 ? std::string("solid x") : g.random(7)) + g.random(73);
                put_u32(buf, count);
                buf += g.random(50 * count);
                break;
            }
            default: {  // a header count that does not fit the size
                buf = g.random(80);
                put_u32(buf, static_cast<std::uint32_t>(g.byte()) << (8 * g.below(4)));
                buf += g.random(g.below(300));
                break;
            }
        }
        check_any(buf);
    }
    check_any(std::string(84, '\xff'));  // count 2^32 - 1: must not try to reserve it
    check_any(std::string(1 << 16, '\n'));
    check_any("solid " + std::string(1 << 16, ' '));
}

TEST(StlRobustness, MutatedValidFilesGiveMeshOrStlError) {
    Bytes g(7);
    std::vector<Triangle> tris = cube_triangles();
    tris.push_back({Vec3{0.1, 0.2, 0.3}, Vec3{-4.5, 6.25, 1e-3}, Vec3{3e5, -2e-5, 7}});
    const std::vector<std::string> seeds = {ascii_stl(tris), binary_stl(tris), binary_stl(tris, "solid cube")};
    int meshes = 0, errors = 0;
    for (int k = 0; k < 3000; ++k) {
        std::string buf = seeds[k % seeds.size()];
        for (std::uint64_t m = 0, n = 1 + g.below(3); m < n; ++m) buf = g.mutate(buf);
        (check_any(buf) == Outcome::mesh ? meshes : errors)++;
    }
    // both outcomes occur: the mutations neither always break nor never break the files
    EXPECT_GT(meshes, 100);
    EXPECT_GT(errors, 100);
}

}  // namespace
