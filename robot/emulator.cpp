#include "robot/emulator.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "robot/rtde_protocol.h"
#include "robot/tcp.h"
#include "robot/ur_kinematics.h"
#include "robot/urscript.h"
#include "sim/world.h"

namespace robot {
namespace {

using Clock = std::chrono::steady_clock;
using urscript::Pose;

const char* kRobotModes[] = {"NO_CONTROLLER", "DISCONNECTED", "CONFIRM_SAFETY", "BOOTING", "POWER_OFF",
                             "POWER_ON",      "IDLE",         "BACKDRIVE",      "RUNNING"};
const char* kSafetyModes[] = {"", "NORMAL", "REDUCED", "PROTECTIVE_STOP", "RECOVERY", "SAFEGUARD_STOP",
                              "SYSTEM_EMERGENCY_STOP", "ROBOT_EMERGENCY_STOP", "VIOLATION", "FAULT"};

using rtde::putBig;

// A primary/secondary-interface frame: int32 total length, uint8 type, body.
std::string primaryFrame(uint8_t type, const std::string& body) {
  std::string f;
  putBig<int32_t>(f, static_cast<int32_t>(body.size() + 5));
  f.push_back(static_cast<char>(type));
  return f + body;
}

std::string subPackage(uint8_t type, const std::string& body) {
  std::string f;
  putBig<uint32_t>(f, static_cast<uint32_t>(body.size() + 5));
  f.push_back(static_cast<char>(type));
  return f + body;
}

// ROBOT_MESSAGE (20) with a text (0) or runtime exception (10) body.
std::string robotMessage(uint8_t kind, const std::string& text, uint64_t stamp) {
  std::string b;
  putBig<uint64_t>(b, stamp);
  b.push_back(static_cast<char>(-2));  // source: the controller
  b.push_back(static_cast<char>(kind));
  if (kind == 10) putBig<int32_t>(b, 0), putBig<int32_t>(b, 0);  // line, column
  return primaryFrame(20, b + text);
}

// Output variables the emulator streams, with their RTDE types.
const std::map<std::string, std::string>& outputTypes() {
  static const std::map<std::string, std::string> t = [] {
    std::map<std::string, std::string> m = {
        {"timestamp", "DOUBLE"},         {"actual_TCP_pose", "VECTOR6D"}, {"target_TCP_pose", "VECTOR6D"},
        {"actual_q", "VECTOR6D"},        {"target_q", "VECTOR6D"},        {"actual_TCP_speed", "VECTOR6D"},
        {"robot_mode", "INT32"},         {"safety_mode", "INT32"},        {"runtime_state", "UINT32"},
        {"robot_status_bits", "UINT32"}, {"safety_status_bits", "UINT32"}, {"speed_scaling", "DOUBLE"}};
    for (int i = 0; i < 24; ++i) {
      m["output_int_register_" + std::to_string(i)] = "INT32";
      m["output_double_register_" + std::to_string(i)] = "DOUBLE";
    }
    return m;
  }();
  return t;
}

const std::map<std::string, std::string>& inputTypes() {
  static const std::map<std::string, std::string> t = [] {
    std::map<std::string, std::string> m = {{"speed_slider_mask", "UINT32"},
                                            {"speed_slider_fraction", "DOUBLE"},
                                            {"input_bit_registers0_to_31", "UINT32"}};
    for (int i = 0; i < 48; ++i) {
      m["input_int_register_" + std::to_string(i)] = "INT32";
      m["input_double_register_" + std::to_string(i)] = "DOUBLE";
    }
    return m;
  }();
  return t;
}

double parseTime(const std::string& item, const std::string& v) {
  char* end = nullptr;
  const double t = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || !std::isfinite(t) || t < 0)
    throw std::invalid_argument("--faults: '" + item + "': expected a time in seconds >= 0");
  return t;
}

}  // namespace

FaultSpec parseFaults(const std::string& spec) {
  FaultSpec f;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("--faults: '" + item + "': expected name=seconds");
    const std::string k = item.substr(0, eq), v = item.substr(eq + 1);
    if (k == "pstop") f.protective_stop = parseTime(item, v);
    else if (k == "drop") f.drop = parseTime(item, v);
    else if (k == "slow") f.slow = parseTime(item, v);
    else if (k == "gripper") f.gripper_fault = parseTime(item, v);
    else throw std::invalid_argument("--faults: unknown fault '" + k + "' (pstop, drop, slow, gripper)");
  }
  return f;
}

struct ControllerEmulator::Impl {
  EmulatorConfig cfg;
  EmulatorPorts ports;
  std::atomic<bool> running{true};
  tcp::Listener dash_l, script_l, rtde_l, grip_l;
  std::vector<std::thread> threads;
  std::mutex threads_m;

  mutable std::mutex m;
  // The controller.
  double emu_time = 0;  // emulated seconds since start
  int32_t robot_mode = 3, safety_mode = 1;
  uint32_t runtime_state = 1, safety_bits = 0;
  Pose tcp_pose{};
  Joints q{};
  std::vector<urscript::Statement> program;
  size_t pc = 0;
  bool seg_active = false;
  Pose seg_start{};
  double seg_elapsed = 0, seg_duration = 0, seg_length = 0, sleep_left = 0;
  double first_motion = -1;
  std::set<std::string> inputs_in_use;
  bool dropped_once = false;
  // The gripper.
  int act = 0, sta = 0, gto = 0, pre = 0, spe = 255, force = 150, obj = 0, flt = 0;
  double grip_pos = 0;  // 0 open .. 255 closed
  double activated_at = -1, activating_until = -1;
  bool grip_moving = false;
  // The scene.
  sim::World world;
  sim::State state;
  EmulatorLog log;

  explicit Impl(const EmulatorConfig& c) : cfg(c), world(c.sim) {}

  void slow() const {
    if (cfg.faults.slow > 0) std::this_thread::sleep_for(std::chrono::duration<double>(cfg.faults.slow));
  }
  uint64_t stampUs() const { return static_cast<uint64_t>(emu_time * 1e6); }

  void spawn(std::function<void()> f) {
    std::lock_guard<std::mutex> lock(threads_m);
    threads.emplace_back(std::move(f));
  }

  template <typename Session>
  void acceptLoop(tcp::Listener& l, Session session) {
    bool burst = false;  // after a connection, take the others waiting without a pause
    while (running) {
      tcp::Connection c;
      try {
        c = l.accept(burst ? 0.0 : 0.05);
      } catch (const tcp::SocketError&) {
        return;
      }
      burst = c.open();
      if (!c.open()) continue;
      auto conn = std::make_shared<tcp::Connection>(std::move(c));
      spawn([this, conn, session] {
        try {
          (this->*session)(*conn);
        } catch (const std::exception&) {
          // A client that went away, or one that sent what cannot be answered: that session ends.
        }
      });
    }
  }

  // --- motion -------------------------------------------------------------------------------
  static double profile(double t, double total, double a, double v, double length) {
    // Fraction of a trapezoidal (or triangular) move of `length` done at time t.
    if (length <= 0 || t >= total) return 1.0;
    const double ta = std::min(v / a, total / 2);
    const double vp = a * ta;
    double s;
    if (t < ta) s = 0.5 * a * t * t;
    else if (t < total - ta) s = 0.5 * a * ta * ta + vp * (t - ta);
    else {
      const double r = total - t;
      s = length - 0.5 * a * r * r;
    }
    return std::clamp(s / length, 0.0, 1.0);
  }

  static Pose interpolate(const Pose& a, const Pose& b, double f) {
    Pose p;
    for (int i = 0; i < 3; ++i) p[i] = a[i] + f * (b[i] - a[i]);
    auto quat = [](const Pose& x) {
      const Eigen::Vector3d r(x[3], x[4], x[5]);
      const double n = r.norm();
      return n < 1e-12 ? Eigen::Quaterniond::Identity() : Eigen::Quaterniond(Eigen::AngleAxisd(n, r / n));
    };
    const Eigen::AngleAxisd aa(quat(a).slerp(f, quat(b)));
    const Eigen::Vector3d r = aa.axis() * aa.angle();
    p[3] = r.x(), p[4] = r.y(), p[5] = r.z();
    return p;
  }

  bool low(const Pose& p) const { return p[2] - cfg.table_z <= cfg.contact_height; }

  // The physics of a finished (or interrupted) straight move from `a` to `b`.
  void actOut(const Pose& a, const Pose& b) {
    const double d = std::hypot(b[0] - a[0], b[1] - a[1]);
    if (!(low(a) && low(b) && d > 0.001) || log.target_held) return;
    world.restore(state);
    world.push({a[0], a[1], b[0], b[1]});
    state = world.state();
    ++log.pushes;
  }

  void protectiveStop() {
    if (seg_active) actOut(seg_start, tcp_pose);
    seg_active = false;
    program.clear();
    pc = 0;
    safety_mode = 3;
    safety_bits |= (1u << 2) | (1u << 10);
    runtime_state = 4;
    log.protective_stop = true;
  }

  void tick(double dt) {
    std::lock_guard<std::mutex> lock(m);
    emu_time += dt;
    const FaultSpec& f = cfg.faults;
    if (f.protective_stop >= 0 && first_motion >= 0 && safety_mode == 1 && !log.protective_stop &&
        emu_time - first_motion >= f.protective_stop)
      protectiveStop();
    if (f.gripper_fault >= 0 && activated_at >= 0 && flt == 0 && emu_time - activated_at >= f.gripper_fault) {
      flt = 14;
      grip_moving = false;
    }
    // The program.
    while (pc < program.size() && safety_mode == 1 && robot_mode == 7) {
      urscript::Statement& st = program[pc];
      if (st.kind == urscript::Statement::Kind::Text) {
        ++pc;
        continue;
      }
      if (st.kind == urscript::Statement::Kind::Sleep) {
        if (!seg_active) seg_active = true, sleep_left = st.seconds;
        sleep_left -= dt;
        if (sleep_left > 0) break;
        seg_active = false;
        ++pc;
        break;
      }
      const urscript::Move& mv = st.move;
      if (!seg_active) {
        seg_active = true;
        seg_start = tcp_pose;
        seg_elapsed = 0;
        seg_length = std::sqrt(std::pow(mv.target[0] - tcp_pose[0], 2) + std::pow(mv.target[1] - tcp_pose[1], 2) +
                               std::pow(mv.target[2] - tcp_pose[2], 2));
        const double ta = mv.v / mv.a;
        seg_duration = seg_length >= mv.v * ta ? seg_length / mv.v + ta : 2 * std::sqrt(seg_length / mv.a);
        seg_duration = std::max(seg_duration, 0.01);  // a pure rotation still takes a moment
        if (first_motion < 0) first_motion = emu_time;
      }
      seg_elapsed += dt;
      const double fr = profile(seg_elapsed, seg_duration, mv.a, mv.v, seg_length);
      tcp_pose = interpolate(seg_start, mv.target, seg_length > 0 ? fr : std::min(1.0, seg_elapsed / seg_duration));
      q = inverseKinematics(tcp_pose, q);
      if (seg_elapsed < seg_duration) break;
      tcp_pose = mv.target;
      actOut(seg_start, tcp_pose);
      seg_active = false;
      ++pc;
      break;
    }
    if (!program.empty() && pc >= program.size()) {
      program.clear();
      pc = 0;
      runtime_state = 1;
    }
    // The gripper.
    if (activating_until >= 0 && emu_time >= activating_until) {
      sta = 3;
      activating_until = -1;
      grip_pos = 0;
      obj = 3;
    }
    if (grip_moving && flt == 0) {
      const double rate = (60.0 + 340.0 * spe / 255.0);  // position units per second
      const double step = rate * dt;
      const bool closing = pre > grip_pos;
      if (std::abs(pre - grip_pos) <= step) {
        grip_pos = pre;
        grip_moving = false;
        obj = 3;
        if (closing && low(tcp_pose) && pre >= 200) grasp();
      } else {
        grip_pos += closing ? step : -step;
      }
    }
  }

  void grasp() {
    ++log.grasps;
    world.restore(state);
    const sim::GraspReport r = world.grasp({tcp_pose[0], tcp_pose[1], urscript::toolYaw(tcp_pose)});
    if (!r.lifted.empty()) {
      obj = 2;
      grip_pos = std::max(0.0, 255.0 * (1.0 - r.finger_gap / 0.085));
      if (r.success()) log.target_held = true;
    }
  }

  void motionLoop() {
    auto next = Clock::now();
    const double dt = 0.002;
    while (running) {
      next += std::chrono::microseconds(2000);
      tick(dt * cfg.time_scale);
      std::this_thread::sleep_until(next);
      if (Clock::now() - next > std::chrono::milliseconds(50)) next = Clock::now();  // fell behind
    }
  }

  // --- dashboard ----------------------------------------------------------------------------
  std::string dashboardAnswer(const std::string& cmd) {
    std::lock_guard<std::mutex> lock(m);
    log.dashboard.push_back(cmd);
    if (cmd == "power on") {
      if (robot_mode <= 4) robot_mode = 5;
      return "Powering on";
    }
    if (cmd == "power off") {
      robot_mode = 3;
      program.clear();
      runtime_state = 1;
      return "Powering off";
    }
    if (cmd == "brake release") {
      if (robot_mode == 5) robot_mode = 7;
      return "Brake releasing";
    }
    if (cmd == "robotmode") return std::string("Robotmode: ") + kRobotModes[robot_mode + 1];
    if (cmd == "safetystatus" || cmd == "safetymode") return std::string(cmd == "safetystatus" ? "Safetystatus: " : "Safetymode: ") + kSafetyModes[safety_mode];
    if (cmd == "unlock protective stop") {
      if (safety_mode != 3) return "Cannot unlock protective stop, the robot is not in a protective stop";
      safety_mode = 1;
      safety_bits = 0;
      runtime_state = 1;
      return "Protective stop releasing";
    }
    if (cmd == "close safety popup") return "closing safety popup";
    if (cmd == "stop") {
      if (seg_active) actOut(seg_start, tcp_pose);
      seg_active = false;
      program.clear();
      runtime_state = 1;
      return "Stopped";
    }
    if (cmd == "programState") return runtime_state == 2 ? "PLAYING" : runtime_state == 4 ? "PAUSED" : "STOPPED";
    if (cmd == "quit") return "Disconnected";
    return "could not understand: '" + cmd + "'";
  }

  void dashboardSession(tcp::Connection& c) {
    c.send("Connected: Universal Robots Dashboard Server\n", 1.0);
    std::string buf;
    while (running) {
      buf += c.poll(0.02);
      size_t nl;
      while ((nl = buf.find('\n')) != std::string::npos) {
        std::string cmd = buf.substr(0, nl);
        buf.erase(0, nl + 1);
        if (!cmd.empty() && cmd.back() == '\r') cmd.pop_back();
        const std::string a = dashboardAnswer(cmd);
        slow();
        c.send(a + "\n", 1.0);
        if (cmd == "quit") return;
      }
      if (buf.size() > 4096) return;  // no line end in 4 KiB: not a dashboard client
    }
  }

  // --- URScript (secondary interface) -------------------------------------------------------
  std::string stateFrame() const {
    std::string mode;
    putBig<uint64_t>(mode, stampUs());
    for (bool b : {true, robot_mode >= 5, robot_mode >= 5, false, safety_mode == 3, runtime_state == 2, runtime_state == 4})
      mode.push_back(static_cast<char>(b));
    mode.push_back(static_cast<char>(robot_mode));
    mode.push_back(0);
    for (int i = 0; i < 3; ++i) putBig<double>(mode, 1.0);
    std::string cart;
    for (double v : tcp_pose) putBig<double>(cart, v);
    for (int i = 0; i < 6; ++i) putBig<double>(cart, 0.0);
    return primaryFrame(16, subPackage(0, mode) + subPackage(4, cart));
  }

  std::string versionFrame() const {
    std::string b;
    putBig<uint64_t>(b, stampUs());
    b.push_back(static_cast<char>(-2));
    b.push_back(3);
    const std::string name = "URControl";
    b.push_back(static_cast<char>(name.size()));
    b += name;
    b.push_back(5), b.push_back(15);
    putBig<int32_t>(b, 2), putBig<int32_t>(b, 0);
    b += "13-12-2026, 00:00:00";
    return primaryFrame(20, b);
  }

  // A complete program text arrived: run it (replacing the running one) or say why not.
  std::string takeProgram(const std::string& text) {
    std::lock_guard<std::mutex> lock(m);
    log.programs.push_back(text);
    urscript::Program p;
    try {
      p = urscript::parse(text);
    } catch (const urscript::ScriptError& e) {
      return robotMessage(10, std::string("compile error: ") + e.what(), stampUs());
    }
    if (robot_mode != 7) return robotMessage(0, "program not started: the robot is not running (power on, brake release)", stampUs());
    if (safety_mode != 1) return robotMessage(0, std::string("program not started: safety mode ") + kSafetyModes[safety_mode], stampUs());
    if (seg_active) actOut(seg_start, tcp_pose);
    program = p.body;
    pc = 0;
    seg_active = false;
    runtime_state = 2;
    ++log.programs_run;
    return {};
  }

  void scriptSession(tcp::Connection& c) {
    {
      std::lock_guard<std::mutex> lock(m);
      c.send(versionFrame(), 1.0);
    }
    std::string buf, prog;
    auto next_state = Clock::now();
    while (running) {
      buf += c.poll(0.01);
      size_t nl;
      while ((nl = buf.find('\n')) != std::string::npos) {
        const std::string line = buf.substr(0, nl);
        buf.erase(0, nl + 1);
        if (prog.empty() && line.rfind("def ", 0) != 0) {
          // A single statement outside a program: only the stops are understood.
          std::string t = line;
          while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
          if (t.empty()) continue;
          std::string answer;
          {
            std::lock_guard<std::mutex> lock(m);
            log.programs.push_back(line + "\n");
            if (t.rfind("stopl(", 0) == 0 || t.rfind("stopj(", 0) == 0) {
              if (seg_active) actOut(seg_start, tcp_pose);
              seg_active = false;
              program.clear();
              runtime_state = 1;
            } else {
              answer = robotMessage(10, "compile error: not understood: '" + t + "'", stampUs());
            }
          }
          if (!answer.empty()) c.send(answer, 1.0);
          continue;
        }
        prog += line + "\n";
        if (line == "end" || line == "end\r") {
          const std::string answer = takeProgram(prog);
          prog.clear();
          slow();
          if (!answer.empty()) c.send(answer, 1.0);
        }
        if (prog.size() > (1u << 20)) return;  // a megabyte without an 'end'
      }
      if (Clock::now() >= next_state) {
        next_state += std::chrono::milliseconds(100);  // 10 Hz
        std::string f;
        {
          std::lock_guard<std::mutex> lock(m);
          f = stateFrame();
        }
        c.send(f, 1.0);
      }
    }
  }

  // --- RTDE ---------------------------------------------------------------------------------
  rtde::Value outputValue(const std::string& name) const {
    auto vec = [](const std::array<double, 6>& a) { return std::vector<double>(a.begin(), a.end()); };
    if (name == "timestamp") return emu_time;
    if (name == "actual_TCP_pose" || name == "target_TCP_pose") return vec(tcp_pose);
    if (name == "actual_q" || name == "target_q") return vec(q);
    if (name == "actual_TCP_speed") return std::vector<double>(6, 0.0);
    if (name == "robot_mode") return robot_mode;
    if (name == "safety_mode") return safety_mode;
    if (name == "runtime_state") return runtime_state;
    if (name == "robot_status_bits") return static_cast<uint32_t>((robot_mode >= 5 ? 1u : 0u) | (runtime_state == 2 ? 2u : 0u));
    if (name == "safety_status_bits") return safety_bits;
    if (name == "speed_scaling") return 1.0;
    if (name.rfind("output_int", 0) == 0) return int32_t{0};
    return 0.0;
  }

  void rtdeSession(tcp::Connection& c) {
    {
      std::lock_guard<std::mutex> lock(m);
      ++log.rtde_sessions;
    }
    rtde::FrameReader reader;
    int version = 1;
    uint8_t next_id = 1;
    rtde::Recipe out_recipe;
    std::vector<std::string> out_names;
    std::map<uint8_t, rtde::Recipe> in_recipes;
    std::vector<std::string> held_inputs;
    double frequency = 125;
    bool streaming = false;
    double stream_start = 0;
    auto next_package = Clock::now();
    auto release = [&] {
      std::lock_guard<std::mutex> lock(m);
      for (const std::string& n : held_inputs) inputs_in_use.erase(n);
    };
    try {
      while (running) {
        reader.feed(c.poll(streaming ? 0.001 : 0.01));
        rtde::Frame f;
        while (reader.next(f)) {
          std::string answer;
          const auto type = static_cast<rtde::Type>(f.type);
          try {
            switch (type) {
              case rtde::Type::RequestProtocolVersion: {
                const uint16_t v = rtde::parseProtocolRequest(f);
                const bool ok = v == 1 || v == 2;
                if (ok) version = v;
                answer = rtde::acceptedAnswer(type, ok);
                break;
              }
              case rtde::Type::GetUrcontrolVersion:
                answer = rtde::urcontrolVersionAnswer({5, 15, 2, 0});
                break;
              case rtde::Type::SetupOutputs: {
                rtde::OutputsRequest req;
                if (version >= 2) {
                  req = rtde::parseSetupOutputsRequest(f);
                } else {
                  rtde::Frame g = f;
                  g.type = static_cast<uint8_t>(rtde::Type::SetupInputs);  // v1: names only
                  req.names = rtde::parseSetupInputsRequest(g);
                  req.frequency = 125;
                }
                rtde::Recipe r;
                for (const std::string& n : req.names) {
                  auto it = outputTypes().find(n);
                  r.types.push_back(it == outputTypes().end() ? "NOT_FOUND" : it->second);
                }
                const bool ok = r.firstRefused() < 0 && req.frequency > 0 && req.frequency <= 500;
                r.id = ok ? next_id++ : 0;
                if (ok) out_recipe = r, out_names = req.names, frequency = req.frequency;
                answer = rtde::setupAnswer(type, r);
                break;
              }
              case rtde::Type::SetupInputs: {
                const std::vector<std::string> names = rtde::parseSetupInputsRequest(f);
                rtde::Recipe r;
                std::lock_guard<std::mutex> lock(m);
                for (const std::string& n : names) {
                  auto it = inputTypes().find(n);
                  if (it == inputTypes().end()) r.types.push_back("NOT_FOUND");
                  else if (inputs_in_use.count(n)) r.types.push_back("IN_USE");
                  else r.types.push_back(it->second);
                }
                const bool ok = r.firstRefused() < 0;
                r.id = ok ? next_id++ : 0;
                if (ok) {
                  for (const std::string& n : names) inputs_in_use.insert(n), held_inputs.push_back(n);
                  in_recipes[r.id] = r;
                }
                answer = rtde::setupAnswer(type, r);
                break;
              }
              case rtde::Type::Start: {
                const bool ok = out_recipe.id != 0;
                if (ok && !streaming) {
                  streaming = true;
                  std::lock_guard<std::mutex> lock(m);
                  stream_start = emu_time;
                  next_package = Clock::now();
                }
                answer = rtde::acceptedAnswer(type, ok);
                break;
              }
              case rtde::Type::Pause:
                streaming = false;
                answer = rtde::acceptedAnswer(type, true);
                break;
              case rtde::Type::DataPackage: {
                if (f.payload.empty()) throw rtde::ProtocolError("RTDE data package: no recipe id");
                auto it = in_recipes.find(static_cast<uint8_t>(f.payload[0]));
                if (it == in_recipes.end()) throw rtde::ProtocolError("RTDE data package: unknown input recipe");
                rtde::parseDataPackage(f, it->second);  // validated; the registers drive nothing here
                break;
              }
              default:
                throw rtde::ProtocolError("unknown package type " + std::to_string(f.type));
            }
          } catch (const rtde::ProtocolError& e) {
            answer = rtde::textMessage({e.what(), "RTDE", 1});
          }
          if (!answer.empty()) {
            slow();
            c.send(answer, 1.0);
          }
        }
        if (streaming && Clock::now() >= next_package) {
          next_package += std::chrono::microseconds(static_cast<int64_t>(1e6 / frequency));
          if (Clock::now() - next_package > std::chrono::milliseconds(100)) next_package = Clock::now();
          std::string pkg;
          {
            std::lock_guard<std::mutex> lock(m);
            if (cfg.faults.drop >= 0 && !dropped_once && emu_time - stream_start >= cfg.faults.drop) {
              dropped_once = true;
              break;  // the connection is dropped
            }
            std::vector<rtde::Value> vals;
            for (const std::string& n : out_names) vals.push_back(outputValue(n));
            pkg = rtde::dataPackage(out_recipe.id, out_recipe.types, vals);
          }
          c.send(pkg, 2.0);
        }
      }
    } catch (...) {
      release();
      throw;
    }
    release();
  }

  // --- gripper ------------------------------------------------------------------------------
  std::string gripperAnswer(const std::string& line) {
    std::lock_guard<std::mutex> lock(m);
    log.gripper.push_back(line);
    std::istringstream in(line);
    std::string verb;
    in >> verb;
    if (verb == "GET") {
      std::string var, extra;
      in >> var;
      if (in >> extra) return "?";
      if (flt && (var == "OBJ" || var == "STA" || var == "POS")) return "?";
      int v;
      if (var == "STA") v = sta;
      else if (var == "OBJ") v = grip_moving ? 0 : obj;
      else if (var == "PRE") v = pre;
      else if (var == "POS") v = static_cast<int>(std::lround(grip_pos));
      else if (var == "FLT") v = flt;
      else if (var == "ACT") v = act;
      else if (var == "GTO") v = gto;
      else if (var == "SPE") v = spe;
      else if (var == "FOR") v = force;
      else return "?";
      return var + " " + std::to_string(v);
    }
    if (verb != "SET" || flt) return "?";
    std::string var;
    std::vector<std::pair<std::string, int>> sets;
    while (in >> var) {
      std::string val;
      if (!(in >> val)) return "?";
      char* end = nullptr;
      const long v = std::strtol(val.c_str(), &end, 10);
      if (end != val.c_str() + val.size() || v < 0 || v > 255) return "?";
      sets.push_back({var, static_cast<int>(v)});
    }
    if (sets.empty()) return "?";
    for (auto& [k, v] : sets) {
      if (k == "ACT") {
        if (v == 0) act = 0, sta = 0, gto = 0, obj = 0, grip_moving = false;
        else if (!act) act = 1, sta = 1, activating_until = emu_time + 0.5, activated_at = emu_time;
      } else if (k == "GTO") gto = v;
      else if (k == "POS") pre = v;
      else if (k == "SPE") spe = v;
      else if (k == "FOR") force = v;
      else if (k == "ATR" || k == "ARD") {
      } else return "?";
    }
    if (gto == 1 && sta == 3 && std::abs(pre - grip_pos) > 0.5) grip_moving = true, obj = 0;
    return "ack";
  }

  void gripperSession(tcp::Connection& c) {
    std::string buf;
    while (running) {
      buf += c.poll(0.02);
      size_t nl;
      while ((nl = buf.find('\n')) != std::string::npos) {
        std::string line = buf.substr(0, nl);
        buf.erase(0, nl + 1);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        const std::string a = gripperAnswer(line);
        slow();
        c.send(a + "\n", 1.0);
      }
      if (buf.size() > 1024) return;
    }
  }
};

ControllerEmulator::ControllerEmulator(std::shared_ptr<const sim::Scene> scene, const EmulatorConfig& cfg)
    : impl_(std::make_unique<Impl>(cfg)) {
  if (!(cfg.time_scale > 0 && cfg.time_scale <= 1000)) throw std::invalid_argument("emulator: time_scale must be in (0, 1000]");
  if (cfg.port_base > 65532 || cfg.port_base < -1) throw std::invalid_argument("emulator: port base out of range");
  Impl& m = *impl_;
  m.state = m.world.load(std::move(scene));
  if (cfg.ready) m.robot_mode = 7;
  m.tcp_pose = urscript::toolDown(0.3, 0.0, cfg.table_z + 0.3, 0.0);
  m.q = inverseKinematics(m.tcp_pose, homeJoints());
  auto port = [&](int real, int offset) { return cfg.port_base < 0 ? real : cfg.port_base == 0 ? 0 : cfg.port_base + offset; };
  m.dash_l = tcp::Listener(port(29999, 0));
  m.script_l = tcp::Listener(port(30002, 1));
  m.rtde_l = tcp::Listener(port(30004, 2));
  m.grip_l = tcp::Listener(port(63352, 3));
  m.ports = {m.dash_l.port(), m.script_l.port(), m.rtde_l.port(), m.grip_l.port()};
  m.spawn([&m] { m.motionLoop(); });
  m.spawn([&m] { m.acceptLoop(m.dash_l, &Impl::dashboardSession); });
  m.spawn([&m] { m.acceptLoop(m.script_l, &Impl::scriptSession); });
  m.spawn([&m] { m.acceptLoop(m.rtde_l, &Impl::rtdeSession); });
  m.spawn([&m] { m.acceptLoop(m.grip_l, &Impl::gripperSession); });
}

ControllerEmulator::~ControllerEmulator() { stop(); }

void ControllerEmulator::stop() {
  Impl& m = *impl_;
  m.running = false;
  for (;;) {
    std::vector<std::thread> ts;
    {
      std::lock_guard<std::mutex> lock(m.threads_m);
      ts.swap(m.threads);
    }
    if (ts.empty()) break;
    for (std::thread& t : ts)
      if (t.joinable()) t.join();
  }
}

const EmulatorPorts& ControllerEmulator::ports() const { return impl_->ports; }

EmulatorLog ControllerEmulator::log() const {
  std::lock_guard<std::mutex> lock(impl_->m);
  return impl_->log;
}

sim::State ControllerEmulator::state() const {
  std::lock_guard<std::mutex> lock(impl_->m);
  return impl_->state;
}

std::array<double, 6> ControllerEmulator::toolPose() const {
  std::lock_guard<std::mutex> lock(impl_->m);
  return impl_->tcp_pose;
}

}  // namespace robot
