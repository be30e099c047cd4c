#include "demmat/io/checkpoint.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>
#include <memory>
#include <stdexcept>
#include <vector>

#include "demmat/io/atomic_file.hpp"
#include "demmat/io/input_file.hpp"

namespace demmat::io {

namespace {
constexpr char kMagic[8] = {'D', 'E', 'M', 'M', 'A', 'T', 'C', 'K'};
constexpr std::uint32_t kVersion = 3, kByteOrder = 0x01020304;
constexpr std::size_t kHeader = 8 + 4 + 4 + 8 + 8 + 8;
constexpr std::size_t kLengthAt = 8 + 4 + 4 + 8;  // the payload's length, then its checksum
}  // namespace

std::uint64_t fnv1a64(const unsigned char* data, std::size_t size) {
    Fnv1a64 h;
    h.add(data, size);
    return h.value();
}

void write_checkpoint(const std::string& path, std::uint64_t scenario_hash,
                      const std::function<void(BinaryWriter&)>& write_payload) {
    AtomicFile f(path);
    const std::uint64_t unknown = 0;  // length and checksum, filled in once the payload is written
    f.write(kMagic, 8);
    f.write(&kVersion, 4);
    f.write(&kByteOrder, 4);
    f.write(&scenario_hash, 8);
    f.write(&unknown, 8);
    f.write(&unknown, 8);
    BinaryWriter payload([&](const unsigned char* data, std::size_t size) { f.write(data, size); });
    write_payload(payload);
    payload.flush();
    const std::uint64_t length_and_sum[2] = {payload.size(), payload.checksum()};
    f.overwrite(kLengthAt, length_and_sum, sizeof length_and_sum);
    f.commit();
}

void read_checkpoint(const std::string& path, std::uint64_t scenario_hash,
                     const std::function<void(BinaryReader&)>& read_payload) {
    if (exists_but_not_regular(path))
        throw std::runtime_error(fmt::format("{}: not a regular file, so not a checkpoint", path));
    const FileHandle file(std::fopen(path.c_str(), "rb"));
    if (!file) throw std::runtime_error(fmt::format("{}: cannot open the checkpoint: {}", path, std::strerror(errno)));
    std::FILE* in = file.get();
    unsigned char header[kHeader];
    const std::size_t got = std::fread(header, 1, kHeader, in);
    if (got < kHeader || std::memcmp(header, kMagic, 8) != 0)
        throw std::runtime_error(fmt::format("{}: not a demmat checkpoint", path));
    std::uint32_t version, order;
    std::uint64_t hash, size, sum;
    std::memcpy(&version, header + 8, 4);
    std::memcpy(&order, header + 12, 4);
    std::memcpy(&hash, header + 16, 8);
    std::memcpy(&size, header + 24, 8);
    std::memcpy(&sum, header + 32, 8);
    if (order != kByteOrder) throw std::runtime_error(fmt::format("{}: written on a machine of another byte order", path));
    if (version != kVersion)
        throw std::runtime_error(fmt::format("{}: checkpoint format version {}, this demmat reads {}", path, version, kVersion));
    if (hash != scenario_hash)
        throw std::runtime_error(fmt::format("{}: written by a run of another scenario (or other --set values)", path));
    // the whole payload is checked before any of it is restored: a bad file changes nothing
    std::vector<unsigned char> block(1 << 20);
    Fnv1a64 check;
    std::uint64_t length = 0;
    for (std::size_t n; (n = std::fread(block.data(), 1, block.size(), in)) > 0; length += n) check.add(block.data(), n);
    if (std::ferror(in)) throw std::runtime_error(fmt::format("{}: reading the checkpoint failed: {}", path, std::strerror(errno)));
    if (length != size)
        throw std::runtime_error(fmt::format("{}: truncated checkpoint ({} payload bytes, {} expected)", path, length, size));
    if (check.value() != sum) throw std::runtime_error(fmt::format("{}: checksum mismatch: the checkpoint is corrupt", path));
    block = {};
    if (std::fseek(in, static_cast<long>(kHeader), SEEK_SET) != 0)
        throw std::runtime_error(fmt::format("{}: cannot seek in the checkpoint: {}", path, std::strerror(errno)));
    BinaryReader payload(
        [&](unsigned char* data, std::size_t n) {
            if (std::fread(data, 1, n, in) != n)
                throw std::runtime_error(fmt::format("{}: the checkpoint changed while it was read", path));
        },
        size);
    read_payload(payload);
    if (!payload.done()) throw std::runtime_error(fmt::format("{}: unexpected data after the run state", path));
}

}  // namespace demmat::io
