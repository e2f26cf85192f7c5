// A snapshot of the full dynamic state of a world: everything that affects the next step.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "sim/scene.h"

namespace sim {

/// The pose of an object's origin (bounding-box centre): position and unit quaternion.
struct Pose {
  double x = 0, y = 0, z = 0;
  double qx = 0, qy = 0, qz = 0, qw = 1;
};

/// How far an object leans: the angle in degrees between the vertical and the nearest of its own
/// axes (0 for an object resting on a face, a box on its side included; 54.7 at most).
double leanDegrees(const Pose& p);
/// An object that leans more than this rests on a neighbour (a push tipped it), not on a face.
constexpr double kLeaningDegrees = 10.0;

/// Poses and velocities of every object of a scene, stored exactly as the simulator holds
/// them (single precision). Cheap to copy (the scene is shared), hashable, comparable.
class State {
 public:
  // Per object: centre of mass xyz, rotation matrix (row-major, 9), linear and angular
  // velocity. The matrix (not a quaternion) is what Bullet holds, so a restore followed by a
  // snapshot gives back the same bits.
  static constexpr int kFloatsPerObject = 18;

  State() = default;
  State(std::shared_ptr<const Scene> scene, std::vector<float> data);

  /// The scene (shapes, colours, target) this state belongs to.
  const std::shared_ptr<const Scene>& scene() const { return scene_; }
  int numObjects() const { return static_cast<int>(data_.size()) / kFloatsPerObject; }
  const std::vector<float>& data() const { return data_; }

  /// The pose of object i's origin (not its centre of mass).
  Pose pose(int i) const;
  /// Speed of object i's centre of mass, m/s.
  double speed(int i) const;

  /// A 64-bit hash of the exact contents (scene identity and every float's bits).
  uint64_t hash() const { return hash_; }
  bool operator==(const State& o) const { return scene_ == o.scene_ && data_ == o.data_; }
  bool operator!=(const State& o) const { return !(*this == o); }
  bool valid() const { return scene_ != nullptr; }

 private:
  std::shared_ptr<const Scene> scene_;
  std::vector<float> data_;
  uint64_t hash_ = 0;
};

struct StateHash {
  size_t operator()(const State& s) const { return static_cast<size_t>(s.hash()); }
};

/// Builds a state from the scene's listed poses, at rest (before any settling).
State stateFromScene(std::shared_ptr<const Scene> scene);

/// The pose of a scene object as given in its case line.
Pose scenePose(const ObjectSpec& obj);

}  // namespace sim
