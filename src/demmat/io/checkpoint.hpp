#pragma once
// Checkpoint files: everything a run needs to continue bitwise as if never stopped.
//
// Layout (version 1), all integers little-endian on the machines we build for:
//   8 bytes   magic "DEMMATCK"
//   u32       format version (1)
//   u32       byte-order mark 0x01020304 (a file from a machine of the other order is refused)
//   u64       hash of the resolved scenario (a checkpoint continues only the run it came from)
//   u64       payload length
//   u64       FNV-1a 64 checksum of the payload
//   payload   world state (World::save_state), stage runner state, output state
// The file is written to a temporary name, flushed to disk and renamed over the previous
// checkpoint, so a crash while writing leaves the last good checkpoint intact.
#include <cstdint>
#include <string>
#include <vector>

namespace demmat::io {

std::uint64_t fnv1a64(const unsigned char* data, std::size_t size);

void write_checkpoint(const std::string& path, std::uint64_t scenario_hash, const std::vector<unsigned char>& payload);

// Throws std::runtime_error naming the file and what is wrong (not a checkpoint, another
// version, another scenario, truncated, checksum mismatch).
std::vector<unsigned char> read_checkpoint(const std::string& path, std::uint64_t scenario_hash);

}  // namespace demmat::io
