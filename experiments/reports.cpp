#include "experiments/reports.h"

#include "sim/case_generator.h"

namespace experiments {

using nlohmann::json;

json stateJson(const sim::State& state, const sim::Workspace& ws, const sim::Observation* obs) {
  json objects = json::array();
  for (int i = 0; i < state.numObjects(); ++i) {
    const sim::ObjectSpec& o = state.scene()->objects[i];
    const sim::Pose p = state.pose(i);
    const sim::Pixel px = sim::worldToPixel(ws, p.x, p.y);
    json j = {{"id", i},
              {"target", i == 0},
              {"shape", sim::shapeName(o.shape)},
              {"rgb", o.rgb},
              {"position", {p.x, p.y, p.z}},
              {"quaternion_xyzw", {p.qx, p.qy, p.qz, p.qw}},
              {"rpy", sim::quatToRpy(p.qx, p.qy, p.qz, p.qw)},
              {"pixel_row_col", {px.row, px.col}}};
    if (obs) j["pixels"] = obs->pixelCount(i);
    objects.push_back(j);
  }
  return {{"scene", state.scene()->name},
          {"state_hash", state.hash()},
          {"image",
           {{"size", ws.size},
            {"resolution_m", ws.resolution},
            {"convention", "row follows +x, column follows +y; pixel (r, c) centre at "
                           "(x_min + (r + 0.5) res, y_min + (c + 0.5) res)"},
            {"x_min", ws.x_min},
            {"y_min", ws.y_min}}},
          {"objects", objects}};
}

json pushJson(const sim::Push& push, const sim::PushReport& r) {
  return {{"push", {push.x0, push.y0, push.x1, push.y1}},
          {"start_blocked", r.start_blocked},
          {"aborted", r.aborted},
          {"peak_force_N", r.peak_force},
          {"distance_m", r.distance},
          {"steps", r.steps},
          {"settled", r.settled},
          {"moved", r.moved},
          {"left_workspace", r.left_workspace},
          {"target_left", r.target_left},
          {"failed", r.failed()}};
}

json graspJson(const sim::Grasp& g, const sim::GraspReport& r) {
  return {{"grasp", {g.x, g.y, g.theta}},
          {"outcome", sim::graspOutcomeName(r.outcome)},
          {"lifted", r.lifted},
          {"collided_object", r.collided_object},
          {"finger_gap_m", r.finger_gap},
          {"depth_m", r.depth},
          {"steps", r.steps}};
}

}  // namespace experiments
