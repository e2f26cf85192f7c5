// Random valid pushes for benchmarks and tests: the tip starts in free space outside an
// object and moves 0.10 m towards the object's centre. (The planners' push sampling of the
// method lives in engine/.)
#pragma once

#include <functional>
#include <optional>
#include <random>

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

}  // namespace sim
