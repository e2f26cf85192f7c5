// The Executor: what an episode acts on. execute(action) -> outcome; observe() -> observation.
// A small header of plain types: the simulated world is one backend, the UR5e + Robotiq 2F-85 +
// RGB-D camera another (issue 7). An episode does not know which it drives.
#pragma once

#include <string>

#include "sim/observation.h"
#include "sim/state.h"
#include "sim/world.h"

namespace robot {

/// One atomic action: a straight push of the closed tip, or a top-down grasp.
struct Action {
  enum class Kind { Push, Grasp } kind = Kind::Push;
  sim::Push push;    ///< when kind == Push
  sim::Grasp grasp;  ///< when kind == Grasp
};

const char* actionKindName(Action::Kind k);

/// What executing an action did.
struct Outcome {
  bool executed = false;      ///< false: refused or faulted before or while moving (see error)
  std::string error;          ///< why, when not executed or faulted
  bool fault = false;         ///< the executor stopped (protective stop, e-stop, lost link): the episode ends
  bool target_held = false;   ///< a grasp lifted the target alone
  bool unchanged = false;     ///< the executor knows the scene is as it was before (a simulated
                              ///< grasp that moved nothing)
  bool target_lost = false;   ///< the target left the workspace (a push, or a failed grasp that lifted it with a neighbour)
  sim::PushReport push;       ///< for pushes
  sim::GraspReport grasp;     ///< for grasps
  double seconds = 0;         ///< execution time
};

/// What the planner gets: the image and a simulator state of the scene (the exact state for a
/// simulated executor; the perceived scene loaded into a world on the robot).
struct Observed {
  sim::Observation image;
  sim::State state;
};

class Executor {
 public:
  virtual ~Executor() = default;
  virtual Outcome execute(const Action& action) = 0;
  virtual Observed observe() = 0;
  virtual std::string name() const = 0;
};

}  // namespace robot
