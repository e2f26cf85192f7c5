// The Bullet world of the tabletop: the table, the blocks, a kinematic push tip and two
// force-limited fingers. Bullet stays inside world.cpp; this header has plain types only.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "sim/scene.h"
#include "sim/sim_config.h"
#include "sim/state.h"

namespace sim {

/// A straight push of the closed gripper tip from (x0, y0) to (x1, y1), metres.
struct Push {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// What a push did.
struct PushReport {
  bool start_blocked = false;       ///< the tip's start overlaps an object: nothing simulated
  bool aborted = false;             ///< the contact force passed max_push_force: tip stopped
  double peak_force = 0;            ///< largest contact force on the tip, N
  double distance = 0;              ///< how far the tip travelled, m
  int steps = 0;                    ///< physics steps taken (push + settle)
  bool settled = false;             ///< every object came to rest before settle_max_steps
  std::vector<int> moved;           ///< objects that moved (see moved_distance / moved_angle)
  std::vector<int> left_workspace;  ///< objects whose origin the push took out of the workspace
  bool target_left = false;         ///< the target left the workspace: the episode fails
  bool cancelled = false;           ///< cut short by its cancel flag: the world holds no valid result
  bool failed() const { return target_left; }
};

/// A top-down grasp centred at (x, y) with the fingers closing along (cos theta, sin theta).
struct Grasp {
  double x = 0, y = 0, theta = 0;
};

enum class GraspOutcome { Success, CollisionOnDescent, Empty, WrongObject };

/// "success", "collision", "empty" or "wrong-object".
const char* graspOutcomeName(GraspOutcome o);

/// What a grasp did. The world is restored to its state before the grasp afterwards.
struct GraspReport {
  GraspOutcome outcome = GraspOutcome::Empty;
  std::vector<int> lifted;        ///< objects lifted with the fingers
  int collided_object = -1;       ///< first object hit on the way down (collision outcome)
  double finger_gap = 0;          ///< distance between the finger pads after closing, m
  double depth = 0;               ///< height of the fingertips above the table, m
  std::vector<int> moved;         ///< with World::grasp's `after`: the objects it moved there
  int steps = 0;
  bool success() const { return outcome == GraspOutcome::Success; }
};

/// One physics world. Not thread-safe: one thread uses a world at a time (see SimPool).
class World {
 public:
  explicit World(const SimConfig& config = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Places the scene's objects at their case poses and lets them come to rest; returns the
  /// resting state (the scene's initial state).
  State load(std::shared_ptr<const Scene> scene);

  /// Pulls every block towards (x, y) with a horizontal acceleration (m/s^2, above the
  /// friction's 4.9 to move them) for `steps` steps, then lets them rest; returns the resting
  /// state. Packs generated arrangements tightly.
  State gather(double x, double y, double accel, int steps);

  /// Restores a state exactly (rebuilding the bodies if it belongs to another scene).
  void restore(const State& state);

  /// The current state.
  State state() const;

  /// Pushes from the current state. The world is first reset canonically (as by
  /// restore(state())), so restore(s); push(a) always gives the same result, bit for bit.
  /// A set `cancel` (checked between physics steps) cuts the push short: the report says
  /// cancelled and nothing else in it, or in the world's state, is a result.
  PushReport push(const Push& push, const std::atomic<bool>* cancel = nullptr);
  PushReport push(const State& from, const Push& p, const std::atomic<bool>* cancel = nullptr) {
    restore(from);
    return push(p, cancel);
  }

  /// Attempts a grasp from the current state; the state is left unchanged. With `after`, it
  /// also receives the scene as the grasp leaves it: the hand carries whatever it lifted out of
  /// the workspace and sets it down there, beside anything set down before (on its case pose's
  /// orientation, x beyond x_max), and the rest comes to rest without the fingers. A collision
  /// on the way down stops the hand before it moves anything, so then `after` is the state
  /// itself.
  GraspReport grasp(const Grasp& grasp, State* after = nullptr);

  /// True when the push tip standing at (x, y) would overlap an object.
  bool tipBlocked(double x, double y) const;

  /// The object the descending open fingers of `grasp` would hit first, or -1 if none.
  int graspDescentCollision(const Grasp& grasp) const;

  /// Height of object i's highest point above the table, m.
  double topHeight(int object) const;

  const SimConfig& config() const;
  int numObjects() const;
  /// Physics steps taken since construction.
  long long totalSteps() const;

 private:
  /// Restores `s` with its velocities zeroed, and returns that state.
  State restAt(const State& s);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sim
