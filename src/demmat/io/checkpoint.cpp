#include "demmat/io/checkpoint.hpp"

#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "demmat/io/atomic_file.hpp"

namespace demmat::io {

namespace {
constexpr char kMagic[8] = {'D', 'E', 'M', 'M', 'A', 'T', 'C', 'K'};
constexpr std::uint32_t kVersion = 1, kByteOrder = 0x01020304;
constexpr std::size_t kHeader = 8 + 4 + 4 + 8 + 8 + 8;
}  // namespace

std::uint64_t fnv1a64(const unsigned char* data, std::size_t size) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (std::size_t i = 0; i < size; ++i) {
        h ^= data[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

void write_checkpoint(const std::string& path, std::uint64_t scenario_hash, const std::vector<unsigned char>& payload) {
    AtomicFile f(path);
    f.write(kMagic, 8);
    f.write(&kVersion, 4);
    f.write(&kByteOrder, 4);
    f.write(&scenario_hash, 8);
    const std::uint64_t size = payload.size(), sum = fnv1a64(payload.data(), payload.size());
    f.write(&size, 8);
    f.write(&sum, 8);
    f.write(payload.data(), payload.size());
    f.commit();
}

std::vector<unsigned char> read_checkpoint(const std::string& path, std::uint64_t scenario_hash) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(fmt::format("{}: cannot open the checkpoint", path));
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.size() < kHeader || std::memcmp(bytes.data(), kMagic, 8) != 0)
        throw std::runtime_error(fmt::format("{}: not a demmat checkpoint", path));
    std::uint32_t version, order;
    std::uint64_t hash, size, sum;
    std::memcpy(&version, bytes.data() + 8, 4);
    std::memcpy(&order, bytes.data() + 12, 4);
    std::memcpy(&hash, bytes.data() + 16, 8);
    std::memcpy(&size, bytes.data() + 24, 8);
    std::memcpy(&sum, bytes.data() + 32, 8);
    if (order != kByteOrder) throw std::runtime_error(fmt::format("{}: written on a machine of another byte order", path));
    if (version != kVersion)
        throw std::runtime_error(fmt::format("{}: checkpoint format version {}, this demmat reads {}", path, version, kVersion));
    if (hash != scenario_hash)
        throw std::runtime_error(fmt::format("{}: written by a run of another scenario (or other --set values)", path));
    if (size != bytes.size() - kHeader)
        throw std::runtime_error(fmt::format("{}: truncated checkpoint ({} payload bytes, {} expected)", path,
                                             bytes.size() - kHeader, size));
    if (fnv1a64(bytes.data() + kHeader, static_cast<std::size_t>(size)) != sum)
        throw std::runtime_error(fmt::format("{}: checksum mismatch: the checkpoint is corrupt", path));
    return {bytes.begin() + static_cast<std::ptrdiff_t>(kHeader), bytes.end()};
}

}  // namespace demmat::io
