// Random valid pushes for benchmarks and tests: the tip starts in free space outside an
// object and moves 0.10 m towards the object's centre. (The planners' push sampling of the
// method lives in engine/.)
#pragma once

#include <optional>
#include <random>

#include "sim/world.h"

namespace sim {

/// A random push at a random object of the world's current state whose start is free and
/// at least `border` metres inside the workspace; nullopt after `tries` failed attempts.
std::optional<Push> randomValidPush(const World& world, std::mt19937_64& rng,
                                    double length = 0.10, double border = 0.03, int tries = 64);

}  // namespace sim
