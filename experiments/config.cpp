#include "experiments/config.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "nets/kernel_inputs.h"

namespace experiments {
namespace {

using nlohmann::json;

// One configurable value: its dotted key, where it lives, its valid range and its meaning.
struct Field {
  std::string key;
  enum Kind { Double, Int, UInt64, String, Bool } kind;
  void* ptr;
  double lo, hi;
  bool lo_open;                      // lo itself excluded
  std::vector<std::string> choices;  // for strings
  std::string doc;
  bool allow_empty = false;          // strings without choices: "" is a valid value
};

std::vector<Field> fields(Config& c) {
  std::vector<Field> f;
  auto d = [&](const std::string& k, double& v, double lo, double hi, bool open, const char* doc) {
    f.push_back({k, Field::Double, &v, lo, hi, open, {}, doc});
  };
  auto i = [&](const std::string& k, int& v, double lo, double hi, const char* doc) {
    f.push_back({k, Field::Int, &v, lo, hi, false, {}, doc});
  };
  f.push_back({"seed", Field::UInt64, &c.seed, 0, 1.8e19, false, {}, "master seed"});
  sim::SimConfig& s = c.sim;
  d("sim.time_step", s.time_step, 0, 0.02, true, "seconds per physics step");
  i("sim.solver_iterations", s.solver_iterations, 1, 200, "solver iterations per step");
  d("sim.gravity", s.gravity, 0, 20, false, "m/s^2");
  d("sim.object_mass", s.object_mass, 0, 10, true, "kg per block");
  d("sim.object_friction", s.object_friction, 0, 2, false, "lateral friction of blocks");
  d("sim.table_friction", s.table_friction, 0, 2, false, "lateral friction of the table (product-combined)");
  d("sim.rolling_friction", s.rolling_friction, 0, 1, false, "rolling/spinning friction (published 0.001)");
  f.push_back({"sim.inertia", Field::String, &s.inertia, 0, 0, false, {"computed", "unit"},
               "block inertia: computed (uniform block) or unit (published diag(1,1,1))"});
  d("sim.tip_radius", s.tip_radius, 0.001, 0.05, false, "push tip radius, m");
  d("sim.tip_height", s.tip_height, 0, 0.04, false, "tip bottom above the table, m");
  d("sim.tip_friction", s.tip_friction, 0, 2, false, "tip lateral friction");
  d("sim.push_speed", s.push_speed, 0, 2, true, "tip cruise speed, m/s");
  d("sim.push_accel", s.push_accel, 0, 50, true, "tip acceleration/deceleration, m/s^2");
  d("sim.max_push_force", s.max_push_force, 0, 1e4, true, "abort a push above this tip force, N");
  i("sim.settle_max_steps", s.settle_max_steps, 0, 10000, "cap on settling steps after a push");
  d("sim.rest_linear", s.rest_linear, 0, 1, true, "rest below this speed, m/s");
  d("sim.rest_angular", s.rest_angular, 0, 10, true, "rest below this angular speed, rad/s");
  d("sim.moved_distance", s.moved_distance, 0, 0.1, true, "moved: origin moved more than this, m");
  d("sim.moved_angle", s.moved_angle, 0, 1, true, "moved: turned more than this, rad");
  d("sim.gripper_opening", s.gripper_opening, 0.02, 0.2, false, "open finger gap, m");
  d("sim.finger_thickness", s.finger_thickness, 0, 0.05, true, "finger pad thickness, m");
  d("sim.finger_width", s.finger_width, 0, 0.05, true, "finger pad width, m");
  d("sim.finger_length", s.finger_length, 0, 0.1, true, "finger pad vertical length, m");
  d("sim.grasp_depth", s.grasp_depth, 0, 0.1, false, "fingertips below the target's top, m");
  d("sim.grasp_force", s.grasp_force, 0, 500, true, "closing force per finger, N");
  d("sim.grasp_close_speed", s.grasp_close_speed, 0, 1, true, "finger closing speed, m/s");
  d("sim.grasp_lift", s.grasp_lift, 0, 1, true, "lift height, m");
  d("sim.grasp_lift_speed", s.grasp_lift_speed, 0, 2, true, "lift speed, m/s");
  d("sim.finger_friction", s.finger_friction, 0, 2, false, "finger pad friction");
  d("sim.finger_spinning_friction", s.finger_spinning_friction, 0, 0.1, false,
    "spinning friction of the finger pads, m (the torsion their contact patch takes about the closing axis; needs rolling friction above 0)");
  d("sim.finger_rolling_friction", s.finger_rolling_friction, 0, 0.1, false,
    "rolling friction of the finger pads, m (about the contact's tangents; 0 also turns the spinning friction off: the pads before session 23)");
  i("sim.load_settle_steps", s.load_settle_steps, 0, 10000, "cap on settling steps of a loaded case");
  sim::CaseGeneratorConfig& g = c.cases;
  i("cases.min_objects", g.min_objects, 2, 30, "objects per case (target included), at least");
  i("cases.max_objects", g.max_objects, 2, 30, "objects per case, at most");
  d("cases.gap", g.gap, 0, 0.01, false, "clearance between placed footprints, m");
  i("cases.max_attempts", g.max_attempts, 1, 100000, "arrangements tried per case");
  d("cases.gather_accel", g.gather_accel, 0, 50, false, "pull towards the target that packs a case, m/s^2");
  i("cases.gather_steps", g.gather_steps, 0, 10000, "steps of that pull");
  f.push_back({"cases.adversarial", Field::Bool, &g.adversarial, 0, 1, false, {},
               "keep only arrangements whose target cannot be grasped before a push"});
  i("cases.grasp_search.stride", g.grasp_search.stride, 1, 16, "grasp centres every n target pixels");
  i("cases.grasp_search.angles", g.grasp_search.angles, 1, 64, "grasp orientations over 2 pi");
  i("cases.grasp_search.max_candidates", g.grasp_search.max_candidates, 1, 100000,
    "collision-free grasps simulated before an arrangement is judged too loose");
  engine::SearchConfig& e = c.search;
  f.push_back({"search.method", Field::String, &e.method, 0, 0, false, {"mcts", "more", "ppn"},
               "planner: plain MCTS, MORE (guided MCTS) or the PPN policy"});
  i("search.budget", e.budget, 1, 100000, "N_max: rollouts per decision");
  i("search.threads", e.threads, 1, 256, "tree threads on one tree");
  i("search.pending", e.pending, 1, 64, "leaves a thread keeps waiting on evaluation");
  f.push_back({"search.virtual_loss", Field::String, &e.virtual_loss, 0, 0, false,
               {"visits", "weighted"}, "virtual loss: visits (WU-UCT) or weighted (KataGo)"});
  d("search.virtual_loss_weight", e.virtual_loss_weight, 0, 100, false,
    "weighted: virtual zero rewards per pending visit");
  d("search.grasp_threshold", e.grasp_threshold, 0, 2, false, "R_g*: graspable above it");
  d("search.reward_delta", e.reward_delta, 0, 1, false, "delta of the terminal reward");
  d("search.discount", e.discount, 0, 1, true, "gamma per level");
  d("search.eta", e.eta, 0, 10, true, "max terminal reward (PPN values clip here)");
  d("search.mcts_c", e.mcts_c, 0, 100, false, "MCTS exploration constant C of (1)");
  i("search.mcts_m", e.mcts_m, 1, 1000, "MCTS best-m of Q (2) while expanding");
  i("search.mcts_m_final", e.mcts_m_final, 1, 1000, "MCTS best-m for the final choice");
  i("search.mcts_depth", e.mcts_depth, 1, 20, "MCTS max depth below the root");
  i("search.more_m", e.more_m, 1, 1000, "MORE best-m of (3)");
  i("search.more_depth", e.more_depth, 1, 20, "MORE max depth below the root");
  f.push_back({"search.early_stop", Field::Bool, &e.early_stop, 0, 1, false, {},
               "stop once a graspable node is expanded and its level is full"});
  f.push_back({"search.collection", Field::Bool, &e.collection, 0, 1, false, {},
               "collection mode: early stops only after min_rollouts"});
  i("search.min_rollouts", e.min_rollouts, 0, 100000, "collection mode's minimum rollouts");
  i("search.action_cap", e.action_cap, 1, 1000, "actions per episode");
  f.push_back({"search.retry_grasps", Field::Bool, &e.retry_grasps, 0, 1, false, {},
               "a failed grasp is followed by more actions (the paper's metrics); false: it ends the episode"});
  f.push_back({"search.ppn_valid_pushes", Field::Bool, &e.ppn_valid_pushes, 0, 1, false, {},
               "the PPN policy pushes at the best value among the pushes the tree keeps (each simulated, at most rollout_tries)"});
  i("search.rollout_tries", e.rollout_tries, 1, 1000, "candidates tried per rollout step");
  i("search.rollout_ahead", e.rollout_ahead, 0, 2,
    "rollouts simulated whole before waiting on their grasp values: 0 never, 1 with several threads, 2 always");
  f.push_back({"search.greedy_ahead", Field::Bool, &e.greedy_ahead, 0, 1, false, {},
               "search.rollout_ahead applies to MORE's greedy rollouts too (they still wait on each state's push values)"});
  i("search.leaf_ahead", e.leaf_ahead, 0, 2,
    "a fresh leaf's rollout simulated before its own grasp value comes back: 0 never (default), 1 with several threads, 2 always");
  f.push_back({"search.sample_ahead", Field::Bool, &e.sample_ahead, 0, 1, false, {},
               "push candidates sampled while a grasp value is on its way: the root's (both planners), plain MCTS's leaves'"});
  i("search.tree_nice", e.tree_nice, 0, 19,
    "tree threads (not the caller's) this much nicer than the process, so the batching server's thread is not queued behind them (0: unchanged)");
  f.push_back({"search.thread_pool", Field::Bool, &e.thread_pool, 0, 1, false, {},
               "tree threads started once and kept between decisions (else started and joined at every decision)"});
  f.push_back({"search.ponder", Field::Bool, &e.ponder, 0, 1, false, {},
               "threads idle at a decision's end simulate the likely next root's first pushes and ask for their grasp values"});
  f.push_back({"search.budget_counts", Field::String, &e.budget_counts, 0, 0, false,
               {"auto", "started", "finished"},
               "the budget counts iterations started, or finished (those in flight at the end are dropped); auto: finished for MORE, started for MCTS"});
  engine::PushSamplerConfig& ps = e.sampler;
  i("search.sampler.min_object_pixels", ps.min_object_pixels, 0, 50176, "skip smaller contours, px");
  d("search.sampler.min_angle_gap", ps.min_angle_gap, 0, 3.15, true, "contour directions differ this much, rad");
  i("search.sampler.corridor_half_width", ps.corridor_half_width, 1, 50, "tip corridor half width, px");
  i("search.sampler.clearance", ps.clearance, 0, 100, "added once the corridor is clear, px");
  i("search.sampler.border", ps.border, 0, 100, "starts keep this far from the border, px");
  i("search.sampler.tip_radius_px", ps.tip_radius_px, 1, 50, "free disc around a start, px");
  d("search.sampler.push_length", ps.push_length, 0, 0.3, true, "push length, m");
  i("server.max_batch", c.server.max_batch, 1, 4096, "states per forward pass");
  d("server.max_wait_ms", c.server.max_wait_ms, 0, 1000, false, "wait for a fuller batch after the first query, ms");
  i("oracle.stride", c.oracle.stride, 1, 16, "grasp oracle: centres on every n-th target pixel");
  i("oracle.safety_px", c.oracle.safety_px, 0, 10, "grasp oracle: pads inflated by this before the collision check, px");
  i("oracle.margin_px", c.oracle.margin_px, 0, 20, "grasp oracle: clearance of the higher value, px");
  d("oracle.push_value", c.oracle.push_value, 0, 10, false, "constant PPN stand-in: every push's value");
  nets::TorchEvalConfig& n = c.nets;
  f.push_back({"nets.gating", Field::Bool, &n.gating, 0, 1, false, {},
               "GPN: the published gating (finger window and finger check)"});
  f.push_back({"nets.finger_check", Field::String, &n.finger_check, 0, 0, false, {"published", "heightmap"},
               "finger check: no object pixel under the fingers (published), or nothing above the fingertips"});
  i("nets.finger_rows", n.finger_rows, 1, 41, "finger check rows across the closing axis (odd; published 11)");
  i("nets.finger_rows_soft", n.finger_rows_soft, 0, 39,
    "a softer finger check (odd, fewer rows than nets.finger_rows; 0 none): a grasp that fails the full check but passes this one keeps nets.finger_soft_value of its value");
  d("nets.finger_soft_value", n.finger_soft_value, 0, 1, false, "the share of its value a grasp keeps that passes only nets.finger_rows_soft (below R_g*: never 'graspable')");
  i("nets.finger_free_px", n.finger_free_px, 0, 61, "finger check: free middle of its 63 columns (published 40)");
  d("nets.window_halve", n.window_halve, 0, 1, false, "GPN gate: halve a grasp when more than this share of the 13 x 40 window across the fingers is other objects (published 0.05; 1 never)");
  d("nets.window_zero", n.window_zero, 0, 1, false, "GPN gate: zero a grasp above this share of other objects in the window (published 0.1; 1 never)");
  f.push_back({"nets.max_window", Field::Bool, &n.max_window, 0, 1, false, {},
               "PPN: a push's value is the max of a 7 x 7 window (else its pixel)"});
  i("nets.max_images", n.max_images, 1, 65536, "images per forward pass");
  i("nets.cpu_max_images", n.cpu_max_images, 1, 65536, "networks on the CPU: images per forward pass (the lesser of this and max_images)");
  i("nets.cpu_threads", n.cpu_threads, 0, 1024, "networks on the CPU: LibTorch's threads (process-wide; 0 every core)");
  i("nets.bucket_shapes", n.bucket_shapes, 0, 2, "pad passes to a few sizes: 0 never, 1 on CUDA, 2 always");
  i("nets.channels_last", n.channels_last, 0, 2, "NHWC weights and inputs: 0 never, 1 on CUDA, 2 always");
  i("nets.window", n.window, 0, 4096, "GPN: only a window of this size around the target in each rotated frame (0: all; a multiple of 32)");
  i("nets.image_kernels", n.image_kernels, 0, 2,
    "rotations, gating and reduction through the image kernels: 0 never, 1 on CUDA (fused kernels; the "
    "composed ops where the gate is not the published one), 2 always (the CPU references on the CPU); "
    "the gate follows the rotation back");
  f.push_back({"nets.render_states", Field::Bool, &n.render_states, 0, 1, false, {},
               "with the image kernels in use (nets.image_kernels): the GPN's server draws the search's leaf states itself (one rasterize "
               "kernel per batch on CUDA) instead of the tree threads rendering them on the CPU"});
  f.push_back({"nets.prepare_grasps", Field::Bool, &n.prepare_grasps, 0, 1, false, {},
               "the batching server's callers pack their grasp queries' images (and find the target's box) before the batch, on "
               "their own threads; the server only uploads them"});
  f.push_back({"nets.cuda_graphs", Field::Bool, &n.cuda_graphs, 0, 1, false, {},
               "CUDA: capture each pass size's forward pass as a CUDA graph at the warm-up"});
  f.push_back({"nets.own_stream", Field::Bool, &n.own_stream, 0, 1, false, {},
               "CUDA: each evaluator (a server thread's replica) runs its passes on a stream of its own"});
  f.push_back({"nets.blocking_sync", Field::Bool, &n.blocking_sync, 0, 1, false, {},
               "CUDA: wait for the device asleep (a blocking-sync event) rather than spinning on a core"});
  i("nets.poll_us", n.poll_us, 0, 10000,
    "CUDA: wait for the device by looking every this many microseconds, asleep in between (0: spin, or nets.blocking_sync)");
  f.push_back({"nets.profile", Field::Bool, &n.profile, 0, 1, false, {},
               "time each phase of a grasp call (synchronising; bench search prints them)"});
  robot::ArmConfig& a = c.robot.arm;
  f.push_back({"robot.host", Field::String, &a.host, 0, 0, false, {}, "the controller's IPv4 address"});
  i("robot.dashboard_port", a.dashboard_port, 1, 65535, "dashboard server port");
  i("robot.script_port", a.script_port, 1, 65535, "URScript (secondary interface) port");
  i("robot.rtde_port", a.rtde_port, 1, 65535, "RTDE port");
  i("robot.gripper_port", a.gripper_port, 1, 65535, "Robotiq URCap socket port");
  d("robot.rtde_frequency", a.rtde_frequency, 0, 500, true, "RTDE output rate, Hz");
  d("robot.table_z", a.table_z, -1, 1, false, "z of the table surface in the base frame, m");
  d("robot.approach_height", a.approach_height, 0.02, 0.5, false, "above the table between actions, m");
  d("robot.travel_v", a.travel_v, 0, 1, true, "free moves: speed, m/s");
  d("robot.travel_a", a.travel_a, 0, 5, true, "free moves: acceleration, m/s^2");
  d("robot.push_v", a.push_v, 0, 0.05, true, "descents and pushes: speed, m/s (at most 0.05)");
  d("robot.push_a", a.push_a, 0, 5, true, "descents and pushes: acceleration, m/s^2");
  d("robot.home_x", a.home_x, -1, 1, false, "home position x, m");
  d("robot.home_y", a.home_y, -1, 1, false, "home position y, m");
  d("robot.home_height", a.home_height, 0.02, 1, false, "home height above the table, m");
  d("robot.tolerance", a.tolerance, 0, 0.05, true, "a move is done this close to its goal, m");
  d("robot.move_timeout", a.move_timeout, 0, 600, true, "seconds per program before the arm stops");
  robot::SafetyLimits& l = a.limits;
  d("robot.limits.x_min", l.x_min, -1.5, 1.5, false, "safety box: x min, m");
  d("robot.limits.x_max", l.x_max, -1.5, 1.5, false, "safety box: x max, m");
  d("robot.limits.y_min", l.y_min, -1.5, 1.5, false, "safety box: y min, m");
  d("robot.limits.y_max", l.y_max, -1.5, 1.5, false, "safety box: y max, m");
  d("robot.limits.z_min", l.z_min, 0, 1, false, "lowest fingertip height above the table, m");
  d("robot.limits.z_max", l.z_max, 0, 1.5, true, "highest tool height above the table, m");
  d("robot.limits.v_max", l.v_max, 0, 1, true, "speed cap, m/s");
  d("robot.limits.a_max", l.a_max, 0, 5, true, "acceleration cap, m/s^2");
  robot::Intrinsics& k = c.robot.intrinsics;
  i("robot.camera.width", k.width, 1, 4096, "colour/depth image width, px");
  i("robot.camera.height", k.height, 1, 4096, "image height, px");
  d("robot.camera.fx", k.fx, 0, 10000, true, "focal length x, px");
  d("robot.camera.fy", k.fy, 0, 10000, true, "focal length y, px");
  d("robot.camera.cx", k.cx, -10000, 10000, false, "principal point x, px");
  d("robot.camera.cy", k.cy, -10000, 10000, false, "principal point y, px");
  d("robot.camera.depth_scale", k.depth_scale, 0, 1, true, "metres per depth unit");
  robot::RealSenseConfig& rs = c.robot.realsense;
  f.push_back({"robot.camera.serial", Field::String, &rs.serial, 0, 0, false, {},
               "RealSense serial number (empty: the first camera found)", true});
  i("robot.camera.fps", rs.fps, 1, 90, "RealSense frame rate");
  i("robot.camera.warmup_frames", rs.warmup_frames, 0, 300, "RealSense: frames dropped after start (auto-exposure)");
  i("robot.camera.average_frames", rs.average_frames, 1, 30, "RealSense: per-pixel depth median over this many frames");
  i("robot.camera.timeout_ms", rs.timeout_ms, 10, 60000, "RealSense: wait per frame, ms");
  f.push_back({"robot.camera.high_accuracy", Field::Bool, &rs.high_accuracy, 0, 1, false, {},
               "RealSense: the D400 High Accuracy depth preset"});
  d("robot.camera.depth_noise", c.robot.depth_noise, 0, 0.05, false, "simulated camera: depth noise sigma, m");
  d("robot.camera.eye_x", c.robot.eye[0], -2, 2, false, "camera position x (before calibration), m");
  d("robot.camera.eye_y", c.robot.eye[1], -2, 2, false, "camera position y, m");
  d("robot.camera.eye_z", c.robot.eye[2], -2, 2, false, "camera position z, m");
  d("robot.camera.at_x", c.robot.at[0], -2, 2, false, "the point the camera looks at: x, m");
  d("robot.camera.at_y", c.robot.at[1], -2, 2, false, "look-at y, m");
  d("robot.camera.at_z", c.robot.at[2], -2, 2, false, "look-at z, m");
  return f;
}

std::string fmtRange(const Field& f) {
  std::ostringstream o;
  o << (f.lo_open ? "(" : "[") << f.lo << ", " << f.hi << "]";
  return o.str();
}

void setField(const Field& f, const json& v, const std::string& source) {
  const std::string where = source + ": " + f.key;
  switch (f.kind) {
    case Field::String: {
      if (!v.is_string()) throw ConfigError(where + ": expected a string");
      const std::string s = v.get<std::string>();
      bool ok = false;
      std::string list;
      for (const auto& c : f.choices) ok |= (c == s), list += (list.empty() ? "" : ", ") + c;
      if (f.choices.empty() && s.empty() && !f.allow_empty) throw ConfigError(where + ": expected a non-empty string");
      if (!f.choices.empty() && !ok) throw ConfigError(where + ": '" + s + "' is not one of " + list);
      *static_cast<std::string*>(f.ptr) = s;
      return;
    }
    case Field::Bool: {
      if (!v.is_boolean()) throw ConfigError(where + ": expected true or false");
      *static_cast<bool*>(f.ptr) = v.get<bool>();
      return;
    }
    default: {
      if (!v.is_number()) throw ConfigError(where + ": expected a number");
      const double x = v.get<double>();
      if (!std::isfinite(x) || x > f.hi || (f.lo_open ? x <= f.lo : x < f.lo))
        throw ConfigError(where + ": " + v.dump() + " is out of range " + fmtRange(f));
      if (f.kind != Field::Double && (!v.is_number_integer() && std::floor(x) != x))
        throw ConfigError(where + ": expected an integer, got " + v.dump());
      if (f.kind == Field::Double) *static_cast<double*>(f.ptr) = x;
      if (f.kind == Field::Int) *static_cast<int*>(f.ptr) = static_cast<int>(x);
      if (f.kind == Field::UInt64)
        *static_cast<uint64_t*>(f.ptr) = v.is_number_unsigned() ? v.get<uint64_t>() : uint64_t(x);
      return;
    }
  }
}

json fieldValue(const Field& f) {
  switch (f.kind) {
    case Field::Double: return *static_cast<double*>(f.ptr);
    case Field::Int: return *static_cast<int*>(f.ptr);
    case Field::UInt64: return *static_cast<uint64_t*>(f.ptr);
    case Field::String: return *static_cast<std::string*>(f.ptr);
    case Field::Bool: return *static_cast<bool*>(f.ptr);
  }
  return nullptr;
}

void checkConsistency(const Config& c, const std::string& source) {
  if (c.oracle.push_value > c.search.eta)
    throw ConfigError(source + ": oracle.push_value is above search.eta");
  if (c.cases.max_objects < c.cases.min_objects)
    throw ConfigError(source + ": cases.max_objects (" + std::to_string(c.cases.max_objects) +
                      ") is below cases.min_objects (" + std::to_string(c.cases.min_objects) + ")");
}

// Walks a JSON object; every leaf must be a known key.
void applyTree(const json& node, const std::string& prefix, std::vector<Field>& fs,
               const std::string& source) {
  if (!node.is_object()) throw ConfigError(source + ": expected a JSON object at '" + prefix + "'");
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it.key().rfind("_comment", 0) == 0) continue;
    const Field* match = nullptr;
    bool is_section = false;
    for (const Field& f : fs) {
      if (f.key == key) match = &f;
      if (f.key.rfind(key + ".", 0) == 0) is_section = true;
    }
    if (match) {
      setField(*match, it.value(), source);
    } else if (is_section && it.value().is_object()) {
      applyTree(it.value(), key, fs, source);
    } else {
      throw ConfigError(source + ": unknown key '" + key + "'");
    }
  }
}

}  // namespace

void applyJson(Config& cfg, const std::string& text, const std::string& source) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw ConfigError(source + ": invalid JSON: " + e.what());
  }
  auto fs = fields(cfg);
  applyTree(doc, "", fs, source);
  checkConsistency(cfg, source);
}

Config loadConfig(const std::string& file, const std::vector<std::string>& sets) {
  Config cfg;
  if (!file.empty()) {
    std::ifstream in(file);
    if (!in) throw ConfigError(file + ": cannot open config file");
    std::stringstream ss;
    ss << in.rdbuf();
    applyJson(cfg, ss.str(), file);
  }
  auto fs = fields(cfg);
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError("--set '" + s + "': expected section.key=value");
    const std::string key = s.substr(0, eq), value = s.substr(eq + 1);
    const Field* match = nullptr;
    for (const Field& f : fs)
      if (f.key == key) match = &f;
    if (!match) throw ConfigError("--set: unknown key '" + key + "'");
    json v;
    if (match->kind == Field::Bool) {
      if (value != "true" && value != "false")
        throw ConfigError("--set " + key + ": expected true or false, got '" + value + "'");
      v = value == "true";
    } else if (match->kind == Field::String) {
      v = value;
    } else {
      try {
        v = json::parse(value);
      } catch (const json::parse_error&) {
        throw ConfigError("--set " + key + ": '" + value + "' is not a number");
      }
    }
    setField(*match, v, "--set");
  }
  checkConsistency(cfg, "--set");
  return cfg;
}

std::string configToJson(const Config& cfg) {
  Config copy = cfg;
  json doc = json::object();
  for (const Field& f : fields(copy)) {
    std::string pointer = "/" + f.key;  // "sim.time_step" -> "/sim/time_step"
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    doc[json::json_pointer(pointer)] = fieldValue(f);
  }
  return doc.dump(2) + "\n";
}

nets::TorchEvalConfig torchEvalConfig(const Config& cfg) {
  nets::TorchEvalConfig t = cfg.nets;
  t.grasp_depth = cfg.sim.grasp_depth;
  t.raster = nets::rasterSpec(cfg.sim.workspace);
  return t;
}

nets::OracleConfig oracleConfig(const Config& cfg) {
  nets::OracleConfig o = cfg.oracle;
  o.resolution = cfg.sim.workspace.resolution;
  o.opening = cfg.sim.gripper_opening;
  o.finger_thickness = cfg.sim.finger_thickness;
  o.finger_width = cfg.sim.finger_width;
  o.grasp_depth = cfg.sim.grasp_depth;
  return o;
}

void writeResolvedConfig(const Config& cfg, const std::string& dir) {
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/config.json";
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << configToJson(cfg);
}

std::string describeConfig() {
  Config c;
  std::ostringstream o;
  for (const Field& f : fields(c)) {
    o << "  " << f.key;
    for (size_t k = f.key.size(); k < 40; ++k) o << ' ';
    o << fieldValue(f).dump() << "  " << f.doc;
    if (f.kind != Field::String && f.kind != Field::Bool) o << " " << fmtRange(f);
    o << "\n";
  }
  return o.str();
}

}  // namespace experiments
