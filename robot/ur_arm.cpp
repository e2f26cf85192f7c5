#include "robot/ur_arm.h"

#include <chrono>
#include <cmath>
#include <thread>

namespace robot {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPushLength = 0.10;

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", v);
  return b;
}

}  // namespace

std::string SafetyLimits::check(const urscript::Move& m, double table_z) const {
  const auto& p = m.target;
  for (double v : p)
    if (!std::isfinite(v)) return "a non-finite pose";
  const double h = p[2] - table_z;
  if (p[0] < x_min || p[0] > x_max) return "x " + fmt(p[0]) + " m is outside [" + fmt(x_min) + ", " + fmt(x_max) + "]";
  if (p[1] < y_min || p[1] > y_max) return "y " + fmt(p[1]) + " m is outside [" + fmt(y_min) + ", " + fmt(y_max) + "]";
  if (h < z_min) return "height " + fmt(h) + " m above the table is below the limit " + fmt(z_min);
  if (h > z_max) return "height " + fmt(h) + " m above the table is above the limit " + fmt(z_max);
  if (!(m.v > 0) || m.v > v_max) return "speed " + fmt(m.v) + " m/s is outside (0, " + fmt(v_max) + "]";
  if (!(m.a > 0) || m.a > a_max) return "acceleration " + fmt(m.a) + " m/s^2 is outside (0, " + fmt(a_max) + "]";
  return {};
}

UrArm::UrArm(ArmConfig cfg)
    : cfg_(std::move(cfg)),
      rtde_(RtdeConfig{cfg_.host, cfg_.rtde_port, cfg_.rtde_frequency, 1.0}),
      script_(cfg_.host, cfg_.script_port),
      dash_(cfg_.host, cfg_.dashboard_port),
      gripper_(cfg_.host, cfg_.gripper_port) {}

void UrArm::connect() {
  dash_.connect();
  const std::string mode = dash_.robotMode(), safety = dash_.safetyStatus();
  if (mode != "RUNNING") throw std::runtime_error("robot mode is " + mode + ", not RUNNING: power on and release the brakes first");
  if (safety != "NORMAL") throw std::runtime_error("safety status is " + safety + ", not NORMAL");
  rtde_.connect();
  script_.connect();
  gripper_.connect();
  gripper_.activate();
}

RobotState UrArm::state() { return rtde_.latest(); }

urscript::Move UrArm::move(double x, double y, double h, double theta, double v, double a) const {
  urscript::Move m;
  m.target = urscript::toolDown(x, y, cfg_.table_z + h, theta);
  m.v = v;
  m.a = a;
  return m;
}

MotionResult UrArm::fail(const std::string& why) {
  if (stop_reason_.empty()) stop_reason_ = why;
  MotionResult r;
  r.error = why;
  return r;
}

std::string UrArm::refusal(const std::string& name, const std::vector<urscript::Move>& moves) const {
  for (size_t i = 0; i < moves.size(); ++i) {
    const std::string why = cfg_.limits.check(moves[i], cfg_.table_z);
    if (!why.empty()) return "refused before sending: move " + std::to_string(i + 1) + " of " + name + ": " + why;
  }
  return {};
}

MotionResult UrArm::run(const std::string& name, const std::vector<urscript::Move>& moves) {
  MotionResult r;
  if (stopped()) {
    r.error = "the arm is stopped (" + stop_reason_ + "); an operator must reset it";
    return r;
  }
  // Every move is checked before anything is sent.
  r.error = refusal(name, moves);
  if (!r.error.empty()) return r;
  urscript::Program p;
  p.name = name;
  for (const urscript::Move& m : moves) {
    urscript::Statement s;
    s.move = m;
    p.body.push_back(s);
  }
  const std::string text = urscript::write(p);
  const auto t0 = Clock::now();
  try {
    const RobotState before = rtde_.latest();
    if (!before.normal()) return fail("not ready to move: robot mode " + std::to_string(before.robot_mode) + ", safety mode " + std::to_string(before.safety_mode));
    script_.send(text);
    sent_.push_back(text);
    const auto& goal = moves.back().target;
    bool started = false;
    for (;;) {
      const RobotState s = rtde_.read();
      if (s.protectiveStopped()) return fail("protective stop during " + name);
      if (s.emergencyStopped()) return fail("emergency stop during " + name);
      if (!s.normal()) return fail("safety mode " + std::to_string(s.safety_mode) + " during " + name);
      const double d = std::sqrt(std::pow(s.tcp_pose[0] - goal[0], 2) + std::pow(s.tcp_pose[1] - goal[1], 2) +
                                 std::pow(s.tcp_pose[2] - goal[2], 2));
      started = started || s.runtime_state == 2;
      // Done: stopped after playing; or, for a program so short that no package saw it play,
      // stopped at the goal half a second after sending.
      const double since = std::chrono::duration<double>(Clock::now() - t0).count();
      if (s.runtime_state == 1 && (started || (since > 0.5 && d <= cfg_.tolerance))) {
        if (d > cfg_.tolerance) return fail(name + " ended " + fmt(d) + " m from its goal");
        break;
      }
      for (const std::string& t : script_.drain()) return fail("the controller refused " + name + ": " + t);
      if (std::chrono::duration<double>(Clock::now() - t0).count() > cfg_.move_timeout)
        return fail(name + " did not finish in " + fmt(cfg_.move_timeout) + " s");
    }
  } catch (const tcp::SocketError& e) {
    return fail(std::string("connection lost during ") + name + ": " + e.what());
  } catch (const std::exception& e) {
    return fail(std::string("error during ") + name + ": " + e.what());
  }
  r.ok = true;
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

MotionResult UrArm::push(const sim::Push& p) {
  const double len = std::hypot(p.x1 - p.x0, p.y1 - p.y0);
  if (!(len > 1e-4) || len > kPushLength + 1e-6)
    return {false, "refused before sending: a push must be 0 < length <= 0.10 m, got " + fmt(len) + " m"};
  const double theta = std::atan2(p.y1 - p.y0, p.x1 - p.x0);
  const double up = cfg_.approach_height, low = cfg_.push_height;
  return run("more_push", {move(p.x0, p.y0, up, theta, cfg_.travel_v, cfg_.travel_a),
                           move(p.x0, p.y0, low, theta, cfg_.push_v, cfg_.push_a),
                           move(p.x1, p.y1, low, theta, cfg_.push_v, cfg_.push_a),
                           move(p.x1, p.y1, up, theta, cfg_.travel_v, cfg_.travel_a),
                           move(cfg_.home_x, cfg_.home_y, cfg_.home_height, 0.0, cfg_.travel_v, cfg_.travel_a)});
}

MotionResult UrArm::grasp(const sim::Grasp& g, double depth_z) {
  const auto t0 = Clock::now();
  if (stopped()) return {false, "the arm is stopped (" + stop_reason_ + "); an operator must reset it"};
  const double up = cfg_.approach_height;
  // Checked as a whole before the gripper or the arm does anything.
  const std::vector<urscript::Move> down = {move(g.x, g.y, up, g.theta, cfg_.travel_v, cfg_.travel_a),
                                            move(g.x, g.y, depth_z, g.theta, cfg_.push_v, cfg_.push_a)};
  const std::vector<urscript::Move> lift = {move(g.x, g.y, up, g.theta, cfg_.push_v, cfg_.push_a),
                                            move(cfg_.home_x, cfg_.home_y, cfg_.home_height, 0.0, cfg_.travel_v, cfg_.travel_a)};
  for (const std::string& why : {refusal("more_grasp_descend", down), refusal("more_grasp_lift", lift)})
    if (!why.empty()) return {false, why};
  try {
    if (gripper_.move(0, 255, 150) == robotiq::ObjectStatus::Moving) return fail("the gripper did not open");
  } catch (const std::exception& e) {
    return fail(std::string("gripper: ") + e.what());
  }
  MotionResult r = run("more_grasp_descend", down);
  if (!r.ok) return r;
  robotiq::ObjectStatus closed;
  try {
    closed = gripper_.move(255, 255, 150);
  } catch (const std::exception& e) {
    return fail(std::string("gripper: ") + e.what());
  }
  r = run("more_grasp_lift", lift);
  if (!r.ok) return r;
  try {
    r.held = closed == robotiq::ObjectStatus::Held && gripper_.get("OBJ") == static_cast<int>(robotiq::ObjectStatus::Held);
  } catch (const std::exception& e) {
    return fail(std::string("gripper: ") + e.what());
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

MotionResult UrArm::home() {
  return run("more_home", {move(cfg_.home_x, cfg_.home_y, cfg_.home_height, 0.0, cfg_.travel_v, cfg_.travel_a)});
}

MotionResult UrArm::moveTo(const urscript::Pose& pose) {
  urscript::Move m;
  m.target = pose;
  m.v = cfg_.travel_v;
  m.a = cfg_.travel_a;
  return run("more_move", {m});
}

void UrArm::operatorReset(bool confirmed) {
  if (!confirmed) throw std::logic_error("operator reset: needs an explicit operator confirmation");
  if (dash_.safetyStatus() == "PROTECTIVE_STOP") dash_.unlockProtectiveStop(true);
  rtde_.reconnect();
  const RobotState s = rtde_.read();
  if (!s.normal()) throw std::runtime_error("operator reset: the robot is still not ready (safety mode " + std::to_string(s.safety_mode) + ")");
  stop_reason_.clear();
}

}  // namespace robot
