// Random valid pushes for benchmarks and tests: the tip starts in free space outside an
// object and moves 0.10 m towards the object's centre. (The planners' push sampling of the
// method lives in engine/.)
#pragma once

#include <functional>
#include <optional>
#include <random>
#include <vector>

#include "sim/observation.h"
#include "sim/world.h"

namespace sim {

/// A random push at a random object of the world's current state whose start is free and
/// at least `border` metres inside the workspace; nullopt after `tries` failed attempts.
std::optional<Push> randomValidPush(const World& world, std::mt19937_64& rng,
                                    double length = 0.10, double border = 0.03, int tries = 64);

/// Up to `k` random valid pushes from the world's current state, each simulated and scored by
/// `score` in the state it leads to (nullopt: not a candidate), the world restored after each.
/// The world is left in the best-scored state (the first of equals) and true returned; false
/// with the world as it was if no push was valid or none was a candidate. `simulated`, where
/// given, is increased by the pushes simulated.
bool pushBestOfRandom(World& world, std::mt19937_64& rng, int k,
                      const std::function<std::optional<double>(const World&)>& score,
                      long long* simulated = nullptr);

/// Random valid pushes from the world's current state, each from that state, until one leaves
/// an object inside the workspace leaning more than `min_lean_deg` from its nearest face
/// (leanDegrees: tipped onto a neighbour). At most `tries` pushes. Returns that object's index
/// (the most leaning one) with the world left in the state the push led to, or -1 with the world
/// as it was. `simulated`, where given, is increased by the pushes simulated.
int pushUntilLeaning(World& world, std::mt19937_64& rng, int tries, double min_lean_deg,
                     long long* simulated = nullptr);

/// The grasps on the target whose open fingers descend freely: every `stride`-th row and column
/// of the target's pixels in `obs` (a render of the world's current state), each at `angles`
/// orientations (theta = 2 pi a / angles), in that order.
std::vector<Grasp> freeTargetGrasps(const World& world, const Observation& obs, int stride, int angles);

/// The scene a failed grasp leaves, as an episode that goes on after it meets it: of
/// `candidates`, those whose descent is free are run in order, at most `tries` of them, until one
/// fails, moves something and leaves the target inside the workspace. The world is then left in
/// the scene that grasp left (World::grasp's `after`) and the grasp's index returned; -1 leaves the
/// world as it was. `run`, where given, is increased by the grasps run.
int failedGraspState(World& world, const std::vector<Grasp>& candidates, int tries, long long* run = nullptr);

/// The same arrangement with object `target` as the target: its row and row 0 swapped, in the
/// scene and in the state, and the colours left where they were (the target stays the blue
/// one, as the benchmark's). The scene is a new one, named "<name>-target<k>".
State withTarget(const State& s, int target);

}  // namespace sim
