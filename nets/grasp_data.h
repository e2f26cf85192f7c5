// Grasp attempts for GPN training: an observation and the grasps tried in it with their
// physics outcomes, in shards on disk (format in docs/data-formats.md, "MOREGRSP").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/observation.h"

namespace nets {

struct GraspAttempt {
  int row = 0, col = 0;  ///< grasp centre pixel
  int angle = 0;         ///< orientation index, theta = 2 pi angle / 16
  uint8_t outcome = 0;   ///< 0 success, 1 collision on descent, 2 empty, 3 wrong object
  bool success() const { return outcome == 0; }
};

struct GraspSample {
  sim::Observation obs;
  std::vector<GraspAttempt> attempts;
  int scene = 0;         ///< generated scene index
  int pushes = 0;        ///< random pushes applied before the observation
  uint64_t state_hash = 0;
};

/// Writes a shard atomically; throws naming the path.
void writeGraspShard(const std::string& path, const std::vector<GraspSample>& samples);
/// Reads a shard; a bad or truncated file is an error naming it and the sample.
std::vector<GraspSample> readGraspShard(const std::string& path);

}  // namespace nets
