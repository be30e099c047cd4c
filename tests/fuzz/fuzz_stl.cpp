// libFuzzer target: the STL reader (ASCII and binary) and the walls made from a mesh. Any input
// must give a mesh or an StlError.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "demmat/io/stl_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const auto mesh = demmat::io::parse_stl(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.stl");
        (void)demmat::io::mesh_to_walls(mesh, 0, "mesh");
    } catch (const demmat::io::StlError&) {
    }
    return 0;
}
