// libFuzzer target: the STL reader (ASCII and binary), the mesh wall made from it (welding,
// topology, face grid) and its contact queries. Any input must give a mesh or an StlError (or
// the documented std::invalid_argument when welding leaves no triangle); the queries must
// return finite contacts.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string_view>

#include "demmat/geometry/mesh.hpp"
#include "demmat/geometry/wall.hpp"
#include "demmat/io/stl_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        auto mesh = demmat::io::parse_stl(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.stl");
        const demmat::Wall wall(demmat::io::mesh_to_wall(std::move(mesh), 0, "mesh"));
        // spheres at the vertices and at the face centres' neighbourhood, a radius of the mesh's size
        demmat::Vec3 lo, hi;
        wall.bounds(lo, hi);
        const double r = 0.1 * norm(hi - lo) + 1e-12;
        demmat::MeshContact found[demmat::kMaxMeshContacts];
        for (std::size_t k = 0; k < wall.vertex_count() && k < 64; ++k) {
            const demmat::Vec3 centre = wall.vertex(k) + demmat::Vec3{0.3 * r, -0.2 * r, 0.5 * r};
            const std::size_t m = wall.mesh_contacts(centre, r, found);
            for (std::size_t j = 0; j < m; ++j)
                if (!std::isfinite(found[j].distance) || !(found[j].distance < r)) std::abort();
            if (!std::isfinite(wall.proximity(centre).distance)) std::abort();
        }
    } catch (const demmat::io::StlError&) {
    } catch (const std::invalid_argument&) {
    }
    return 0;
}
