// Push transitions for PPN training, as the search records them: the observation's object
// mask, a push (start pixel and direction) and its label (Q, N), in shards on disk.
//
// Shard format (little-endian), documented in docs/data-formats.md:
//   "MOREPUSH" (8 bytes), uint32 version = 1, uint32 image size, uint32 record count, then per
//   record: int16 start row, int16 start col, float32 angle (rad, atan2(dy, dx)), int16 pushed
//   object, uint8 kind, uint8 depth, float32 Q (mean of the best m), float32 Q max, int32 N,
//   uint64 state hash, int32 scene, int32 target, uint32 n runs, then n runs of (uint8 value,
//   uint16 length): the row-major mask (0 none, 1 target, k + 1 object k) run-length encoded.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace nets {

struct PushRecord {
  enum Kind : uint8_t { Searched = 0, NoMotion = 1, Rejected = 2 };
  int row = 0, col = 0;         ///< start pixel
  float angle = 0;              ///< direction of motion, rad
  int object = -1;              ///< the object it points at
  Kind kind = Searched;         ///< Searched: Q and N from the tree; NoMotion: nothing moved
                                ///< (thin air); Rejected: start blocked or an object left
  int depth = 0;                ///< depth of the state in its tree
  float q = 0, q_max = 0;       ///< mean of the best m rewards, and the best
  int visits = 0;               ///< N(s, a)
  uint64_t state_hash = 0;
  int scene = 0, target = 0;    ///< scene index and which original object is the target
  std::vector<uint8_t> mask;    ///< size * size object ids
};

/// Writes a shard atomically (a temporary file renamed into place); throws naming the path.
void writePushShard(const std::string& path, int size, const std::vector<PushRecord>& records);

/// Reads a shard; a bad or truncated file is an error naming it and the record.
std::vector<PushRecord> readPushShard(const std::string& path, int* size = nullptr);

}  // namespace nets
