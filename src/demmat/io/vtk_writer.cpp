#include "demmat/io/vtk_writer.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string_view>
#include <type_traits>

#include <fmt/format.h>

#include "demmat/io/atomic_file.hpp"

namespace demmat::io {
namespace {

static_assert(std::endian::native == std::endian::little || std::endian::native == std::endian::big,
              "VTK XML knows only little- and big-endian byte orders");
constexpr std::string_view byte_order = std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";

// Arrays of Vec3 go to the file as they lie in memory, as interleaved x y z tuples.
static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_trivially_copyable_v<Vec3> &&
              std::is_standard_layout_v<Vec3>);

template <class T> struct VtkType;
template <> struct VtkType<double> { static constexpr std::string_view name = "Float64"; static constexpr int components = 1; };
template <> struct VtkType<Vec3> { static constexpr std::string_view name = "Float64"; static constexpr int components = 3; };
template <> struct VtkType<std::int64_t> { static constexpr std::string_view name = "Int64"; static constexpr int components = 1; };
template <> struct VtkType<std::int32_t> { static constexpr std::string_view name = "Int32"; static constexpr int components = 1; };
template <> struct VtkType<std::uint8_t> { static constexpr std::string_view name = "UInt8"; static constexpr int components = 1; };

constexpr std::uint8_t vtk_vertex = 1, vtk_line = 3, vtk_polygon = 7;

// Builds the XML header while collecting the arrays, then writes header and data in one pass.
// An array's offset is the byte position of its block (UInt64 byte count, then the values)
// after the '_' that opens the appended section. Arrays that are not stored as they are written
// (connectivity, Int32 copies, the contact fields) are generated value by value as the file is
// written, so a frame of a million particles holds no copy of its data.
class AppendedVtkFile {
public:
    AppendedVtkFile(std::string_view dataset_type, double time) : type_(dataset_type) {
        xml_ = fmt::format(
            "<?xml version=\"1.0\"?>\n"
            "<VTKFile type=\"{0}\" version=\"1.0\" byte_order=\"{1}\" header_type=\"UInt64\">\n"
            "  <{0}>\n"
            "    <FieldData>\n",
            type_, byte_order);
        owned("      ", "TIME", std::vector<double>{time}, true);
        xml_ += "    </FieldData>\n";
    }

    void text(std::string_view s) { xml_ += s; }

    // The values must outlive write().
    template <class T>
    void view(std::string_view indent, std::string_view name, const T* data, std::size_t count) {
        add_block<T>(indent, name, false, count * sizeof(T),
                     [data, count](AtomicFile& file) { file.write(data, count * sizeof(T)); });
    }

    template <class T>
    void owned(std::string_view indent, std::string_view name, std::vector<T> values, bool field_data = false) {
        const auto kept = std::make_shared<const std::vector<T>>(std::move(values));
        add_block<T>(indent, name, field_data, kept->size() * sizeof(T),
                     [kept](AtomicFile& file) { file.write(kept->data(), kept->size() * sizeof(T)); });
    }

    // count values, the k-th being value(k), computed while the file is written; value and what
    // it reads must outlive write().
    template <class T, class Value>
    void generated(std::string_view indent, std::string_view name, std::size_t count, Value value) {
        add_block<T>(indent, name, false, count * sizeof(T), [count, value](AtomicFile& file) {
            std::vector<T> chunk;
            chunk.reserve(std::min<std::size_t>(count, 4096));
            for (std::size_t k = 0; k < count; k += chunk.size()) {
                chunk.clear();
                for (std::size_t c = k; c < count && chunk.size() < 4096; ++c) chunk.push_back(static_cast<T>(value(c)));
                file.write(chunk.data(), chunk.size() * sizeof(T));
            }
        });
    }

    void write(const std::string& path) {
        xml_ += fmt::format("  </{}>\n  <AppendedData encoding=\"raw\">\n   _", type_);
        AtomicFile file(path);
        file.print(xml_);
        for (const Block& b : blocks_) {
            const std::uint64_t bytes = b.bytes;
            file.write(&bytes, sizeof bytes);
            b.emit(file);
        }
        file.print("\n  </AppendedData>\n</VTKFile>\n");
        file.commit();
    }

private:
    struct Block {
        std::size_t bytes;
        std::function<void(AtomicFile&)> emit;  // writes exactly `bytes`
    };

    template <class T>
    void add_block(std::string_view indent, std::string_view name, bool field_data, std::size_t bytes,
                   std::function<void(AtomicFile&)> emit) {
        using Type = VtkType<T>;
        xml_ += fmt::format("{}<DataArray type=\"{}\" Name=\"{}\"", indent, Type::name, name);
        if (Type::components != 1) xml_ += fmt::format(" NumberOfComponents=\"{}\"", Type::components);
        // Field data has no points or cells to take its length from.
        if (field_data) xml_ += " NumberOfTuples=\"1\"";
        xml_ += fmt::format(" format=\"appended\" offset=\"{}\"/>\n", offset_);
        blocks_.push_back({bytes, std::move(emit)});
        offset_ += sizeof(std::uint64_t) + bytes;
    }

    std::string type_;
    std::string xml_;
    std::vector<Block> blocks_;
    std::uint64_t offset_ = 0;
};

// Connectivity and offsets of equal-sized cells whose points are numbered consecutively, cell
// after cell, as the particle vertices and contact lines are laid out.
void cells(AppendedVtkFile& f, std::string_view indent, std::size_t cell_count, std::size_t points_per_cell) {
    f.generated<std::int64_t>(indent, "connectivity", cell_count * points_per_cell, [](std::size_t k) { return k; });
    f.generated<std::int64_t>(indent, "offsets", cell_count,
                              [points_per_cell](std::size_t c) { return (c + 1) * points_per_cell; });
}

std::string xml_escape(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    for (char c : s) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            case '\'': out += "&apos;"; break;
            default: out += c;
        }
    }
    return out;
}

// The square that stands for an infinite plane; counter-clockwise seen from the side the normal
// points to, so the drawn face normal agrees with the wall's.
std::vector<Vec3> plane_quad(const Wall& w, const Vec3& lo, const Vec3& hi) {
    if (!is_finite(lo) || !is_finite(hi))
        throw std::invalid_argument(fmt::format("write_walls_vtp: plane wall '{}' needs a finite domain box", w.name()));
    const Vec3& n = w.unit_normal();
    const Vec3 mid = 0.5 * (lo + hi);
    const Vec3 centre = mid - dot(mid - w.reference_point(), n) * n;
    // The axis least aligned with n gives the best-conditioned in-plane direction.
    const Vec3 ax{std::abs(n.x), std::abs(n.y), std::abs(n.z)};
    const Vec3 e = (ax.x <= ax.y && ax.x <= ax.z) ? Vec3{1, 0, 0} : (ax.y <= ax.z ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
    const Vec3 u0 = cross(n, e);
    const Vec3 u = u0 / norm(u0);
    const Vec3 v = cross(n, u);
    const double h = 0.5 * norm(hi - lo);
    return {centre - h * u - h * v, centre + h * u - h * v, centre + h * u + h * v, centre - h * u + h * v};
}

}  // namespace

void write_particles_vtu(const std::string& path, const ParticleStore& p, double time) {
    const std::size_t n = p.owned;
    if (n > p.size())
        throw std::invalid_argument(fmt::format("write_particles_vtu: owned = {} exceeds the {} stored slots", n, p.size()));

    AppendedVtkFile f("UnstructuredGrid", time);
    f.text(fmt::format("    <Piece NumberOfPoints=\"{0}\" NumberOfCells=\"{0}\">\n", n));
    f.text("      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    const std::string_view in = "        ";
    f.view(in, "id", p.id.data(), n);
    f.view(in, "radius", p.radius.data(), n);
    f.view(in, "velocity", p.velocity.data(), n);
    f.view(in, "angular_velocity", p.angular_velocity.data(), n);
    // Converted as written: int is not Int32 everywhere.
    f.generated<std::int32_t>(in, "material", n, [&p](std::size_t i) { return p.material[i]; });
    f.view(in, "force_sum", p.force_sum.data(), n);
    f.generated<std::int32_t>(in, "contacts", n, [&p](std::size_t i) { return p.contact_count[i]; });
    f.view(in, "force", p.force.data(), n);
    f.text("      </PointData>\n      <Points>\n");
    f.view(in, "Points", p.position.data(), n);
    f.text("      </Points>\n      <Cells>\n");
    cells(f, in, n, 1);
    f.generated<std::uint8_t>(in, "types", n, [](std::size_t) { return vtk_vertex; });
    f.text("      </Cells>\n    </Piece>\n");
    f.write(path);
}

namespace {

struct IndexArray {
    const char* type;
    const char* name;
    int components;
};

// The .pvtu or .pvtp over the pieces of one frame: the arrays each piece holds (by type and
// components) and the pieces' file names.
void write_parallel_index(const std::string& path, std::string_view kind, std::string_view data, std::string_view points_attributes,
                          const std::vector<IndexArray>& arrays, const std::vector<std::string>& pieces) {
    std::string xml = fmt::format(
        "<?xml version=\"1.0\"?>\n"
        "<VTKFile type=\"P{0}\" version=\"1.0\" byte_order=\"{1}\" header_type=\"UInt64\">\n"
        "  <P{0} GhostLevel=\"0\">\n"
        "    <P{2}{3}>\n",
        kind, byte_order, data, points_attributes);
    const auto array = [&](const IndexArray& a) {
        xml += fmt::format("      <PDataArray type=\"{}\" Name=\"{}\"{}/>\n", a.type, a.name,
                           a.components > 1 ? fmt::format(" NumberOfComponents=\"{}\"", a.components) : "");
    };
    for (const auto& a : arrays) array(a);
    xml += fmt::format("    </P{}>\n    <PPoints>\n", data);
    array({"Float64", "Points", 3});
    xml += "    </PPoints>\n";
    for (const auto& piece : pieces) xml += fmt::format("    <Piece Source=\"{}\"/>\n", xml_escape(piece));
    xml += fmt::format("  </P{}>\n</VTKFile>\n", kind);
    write_text_atomically(path, xml);
}

}  // namespace

void write_particles_pvtu(const std::string& path, const std::vector<std::string>& pieces) {
    // the arrays of write_particles_vtu
    write_parallel_index(path, "UnstructuredGrid", "PointData", " Scalars=\"radius\" Vectors=\"velocity\"",
                         {{"Int64", "id", 1},
                          {"Float64", "radius", 1},
                          {"Float64", "velocity", 3},
                          {"Float64", "angular_velocity", 3},
                          {"Int32", "material", 1},
                          {"Float64", "force_sum", 1},
                          {"Int32", "contacts", 1},
                          {"Float64", "force", 3}},
                         pieces);
}

void write_contacts_pvtp(const std::string& path, const std::vector<std::string>& pieces) {
    // the arrays of write_contacts_vtp
    write_parallel_index(path, "PolyData", "CellData",
                         " Scalars=\"normal_force_magnitude\" Vectors=\"normal_force\"",
                         {{"Float64", "normal_force", 3},
                          {"Float64", "tangential_force", 3},
                          {"Float64", "normal_force_magnitude", 1},
                          {"Int64", "id_a", 1},
                          {"Int64", "id_b", 1}},
                         pieces);
}

void write_walls_vtp(const std::string& path, const std::vector<Wall>& walls, const Vec3& lo, const Vec3& hi,
                     double time) {
    std::vector<Vec3> points;
    std::vector<std::int64_t> offsets;
    std::vector<std::int32_t> index;
    std::vector<Vec3> force, torque;
    for (std::size_t k = 0; k < walls.size(); ++k) {
        const Wall& w = walls[k];
        const auto cell = [&] {
            offsets.push_back(static_cast<std::int64_t>(points.size()));
            index.push_back(static_cast<std::int32_t>(k));
            force.push_back(w.force);
            torque.push_back(w.torque);
        };
        if (w.shape() == WallShape::plane) {
            for (const Vec3& x : plane_quad(w, lo, hi)) points.push_back(x);
            cell();
        } else if (const Mesh* m = w.mesh()) {
            // one cell a face, each carrying its wall's index, force and torque (the force is
            // the whole mesh's, not the face's: a mesh is one wall)
            for (std::size_t f = 0; f < m->face_count(); ++f) {
                for (std::size_t j = 0; j < m->face_size(f); ++j) points.push_back(w.place(m->face_vertex(f, j)));
                cell();
            }
        } else {
            for (std::size_t j = 0; j < w.vertex_count(); ++j) points.push_back(w.vertex(j));
            cell();
        }
    }
    std::vector<std::int64_t> connectivity(points.size());
    for (std::size_t k = 0; k < connectivity.size(); ++k) connectivity[k] = static_cast<std::int64_t>(k);

    AppendedVtkFile f("PolyData", time);
    f.text(fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
                       "NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n",
                       points.size(), offsets.size()));
    const std::string_view in = "        ";
    f.text("      <CellData Scalars=\"wall_index\" Vectors=\"force\">\n");
    f.owned(in, "wall_index", std::move(index));
    f.owned(in, "force", std::move(force));
    f.owned(in, "torque", std::move(torque));
    f.text("      </CellData>\n      <Points>\n");
    f.owned(in, "Points", std::move(points));
    f.text("      </Points>\n      <Polys>\n");
    f.owned(in, "connectivity", std::move(connectivity));
    f.owned(in, "offsets", std::move(offsets));
    f.text("      </Polys>\n    </Piece>\n");
    f.write(path);
}

namespace {

// One VTK line cell a -> b per contact, of n contacts whose fields `lines` gives by index:
// a(k), b(k), normal_force(k), tangential_force(k), id_a(k), id_b(k), read while the file is
// written (lines must outlive f.write).
template <class Lines>
void write_contact_lines(const std::string& path, std::size_t n, const Lines& lines, double time) {
    const Lines* c = &lines;
    AppendedVtkFile f("PolyData", time);
    f.text(fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{}\" "
                       "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
                       2 * n, n));
    const std::string_view in = "        ";
    f.text("      <CellData Scalars=\"normal_force_magnitude\" Vectors=\"normal_force\">\n");
    f.generated<Vec3>(in, "normal_force", n, [c](std::size_t k) { return c->normal_force(k); });
    f.generated<Vec3>(in, "tangential_force", n, [c](std::size_t k) { return c->tangential_force(k); });
    f.generated<double>(in, "normal_force_magnitude", n, [c](std::size_t k) { return norm(c->normal_force(k)); });
    f.generated<std::int64_t>(in, "id_a", n, [c](std::size_t k) { return c->id_a(k); });
    f.generated<std::int64_t>(in, "id_b", n, [c](std::size_t k) { return c->id_b(k); });
    f.text("      </CellData>\n      <Points>\n");
    // each contact a line from a to b
    f.generated<Vec3>(in, "Points", 2 * n, [c](std::size_t k) { return k % 2 == 0 ? c->a(k / 2) : c->b(k / 2); });
    f.text("      </Points>\n      <Lines>\n");
    cells(f, in, n, 2);
    f.text("      </Lines>\n    </Piece>\n");
    f.write(path);
}

struct RecordLines {
    const ContactRecord* c;
    Vec3 a(std::size_t k) const { return c[k].a; }
    Vec3 b(std::size_t k) const { return c[k].b; }
    Vec3 normal_force(std::size_t k) const { return c[k].normal_force; }
    Vec3 tangential_force(std::size_t k) const { return c[k].tangential_force; }
    std::int64_t id_a(std::size_t k) const { return c[k].id_a; }
    std::int64_t id_b(std::size_t k) const { return c[k].id_b; }
};

// a pair's line runs centre to centre, a wall contact's from the centre to the contact point
struct ArrayLines {
    const ContactArrays& c;
    const ParticleStore& p;
    Vec3 a(std::size_t k) const { return p.position[c.particle[k]]; }
    Vec3 b(std::size_t k) const {
        const std::ptrdiff_t j = c.partner[k];
        return j >= 0 ? p.position[static_cast<std::size_t>(j)] : c.point[k];
    }
    Vec3 normal_force(std::size_t k) const { return c.normal_part(k); }
    Vec3 tangential_force(std::size_t k) const { return c.tangential_part(k); }
    std::int64_t id_a(std::size_t k) const { return p.id[c.particle[k]]; }
    std::int64_t id_b(std::size_t k) const {
        const std::ptrdiff_t j = c.partner[k];
        return j >= 0 ? p.id[static_cast<std::size_t>(j)] : j;
    }
};

}  // namespace

void write_contacts_vtp(const std::string& path, const std::vector<ContactRecord>& contacts, double time) {
    write_contact_lines(path, contacts.size(), RecordLines{contacts.data()}, time);
}

void write_contacts_vtp(const std::string& path, const ContactArrays& contacts, const ParticleStore& p, double time) {
    write_contact_lines(path, contacts.size(), ArrayLines{contacts, p}, time);
}

PvdCollection::PvdCollection(std::string path) : path_(std::move(path)) {}

void PvdCollection::add(double time, const std::string& relative_file) {
    if (!std::isfinite(time))
        throw std::invalid_argument(fmt::format("PvdCollection '{}': non-finite time for '{}'", path_, relative_file));
    entries_.emplace_back(time, relative_file);
    try {
        rewrite();
    } catch (...) {
        entries_.pop_back();
        throw;
    }
}

void PvdCollection::rewrite() const {
    std::string xml = fmt::format(
        "<?xml version=\"1.0\"?>\n"
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"{}\">\n"
        "  <Collection>\n",
        byte_order);
    // Shortest representation that reads back to the same double: times stay exact.
    for (const auto& [t, file] : entries_)
        xml += fmt::format("    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t, xml_escape(file));
    xml += "  </Collection>\n</VTKFile>\n";
    write_text_atomically(path_, xml);
}

}  // namespace demmat::io
