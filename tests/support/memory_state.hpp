#pragma once
// A saved state held in memory and read back: the checkpoint's payload without its file, for the
// tests of exact restarts (World::save_state, StageRunner::save_state and the like).
#include <cstddef>
#include <cstring>
#include <vector>

#include "demmat/core/binary_io.hpp"

namespace test_support {

// The bytes that write(writer) puts out.
template <class Write>
std::vector<unsigned char> written_bytes(Write&& write) {
    std::vector<unsigned char> bytes;
    demmat::BinaryWriter writer([&](const unsigned char* d, std::size_t n) { bytes.insert(bytes.end(), d, d + n); });
    write(writer);
    writer.flush();
    return bytes;
}

// A reader of `bytes` from their start (the reader never reads past their size); bytes must
// outlive it.
inline demmat::BinaryReader bytes_reader(const std::vector<unsigned char>& bytes) {
    return demmat::BinaryReader(
        [&bytes, at = std::size_t{0}](unsigned char* d, std::size_t n) mutable {
            std::memcpy(d, bytes.data() + at, n);
            at += n;
        },
        bytes.size());
}

}  // namespace test_support
