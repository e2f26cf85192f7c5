// JSON views of simulator results, for the files the subcommands write.
#pragma once

#include <nlohmann/json.hpp>

#include "sim/observation.h"
#include "sim/state.h"
#include "sim/world.h"

namespace experiments {

/// Objects of a state: shape, colour, origin pose (xyz, quaternion, rpy), centre pixel and,
/// with `obs`, the number of pixels each shows.
nlohmann::json stateJson(const sim::State& state, const sim::Workspace& ws,
                         const sim::Observation* obs = nullptr);

nlohmann::json pushJson(const sim::Push& push, const sim::PushReport& report);

nlohmann::json graspJson(const sim::Grasp& grasp, const sim::GraspReport& report);

}  // namespace experiments
