#pragma once
// Checkpoint files: everything a run needs to continue bitwise as if never stopped.
//
// Layout (version 2; version 1 lacked the time origin, the stage's start and wall time, the mesh
// contact slots, rotating wall motions and the insertion state), all integers little-endian on
// the machines we build for:
//   8 bytes   magic "DEMMATCK"
//   u32       format version (2)
//   u32       byte-order mark 0x01020304 (a file from a machine of the other order is refused)
//   u64       hash of the resolved scenario (a checkpoint continues only the run it came from)
//   u64       payload length
//   u64       FNV-1a 64 checksum of the payload
//   payload   world state (World::save_state; it ends with the next free particle id and the
//             inserted and shortfall counts), stage runner state (StageRunner::save_state; it
//             ends with the current stage's inserters: their count, then per inserter its
//             random engine as text, inserted count and mass, pending radius, shortfall),
//             output state
// The file is written to a temporary name, flushed to disk and renamed over the previous
// checkpoint, so a crash while writing leaves the last good checkpoint intact.
//
// Both directions stream: the payload goes to the file as it is serialised (its length and
// checksum are filled into the header afterwards), and is read from the file as it is restored,
// so a checkpoint costs no memory beside the state it holds (at 10^6 particles the payload is
// about 340 bytes a particle: buffered whole, it was the peak of the run).
#include <cstdint>
#include <functional>
#include <string>

#include "demmat/core/binary_io.hpp"

namespace demmat::io {

std::uint64_t fnv1a64(const unsigned char* data, std::size_t size);

// write_payload serialises the state into the writer it is given.
void write_checkpoint(const std::string& path, std::uint64_t scenario_hash,
                      const std::function<void(BinaryWriter&)>& write_payload);

// Checks the whole file first (header, length, checksum), then calls read_payload with a reader
// of its payload, which must read all of it. Throws std::runtime_error naming the file and what
// is wrong (not a checkpoint, another version, another scenario, truncated, checksum mismatch,
// data left over).
void read_checkpoint(const std::string& path, std::uint64_t scenario_hash,
                     const std::function<void(BinaryReader&)>& read_payload);

}  // namespace demmat::io
