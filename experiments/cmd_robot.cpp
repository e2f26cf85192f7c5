// `moretree robot emulate|check`: the controller emulator, and a check of a controller's four
// interfaces (the real one, or the emulator started in-process).
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <thread>

#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/solver.h"
#include "robot/emulator.h"
#include "robot/ur_arm.h"

namespace experiments {
namespace {

std::atomic<bool> g_interrupted{false};
void onSignal(int) { g_interrupted = true; }

robot::EmulatorConfig emulatorConfig(const cxxopts::ParseResult& args, const Config& cfg) {
  robot::EmulatorConfig e;
  e.port_base = args["port-base"].as<int>();
  e.time_scale = args["time-scale"].as<double>();
  e.ready = args.count("ready") > 0;
  e.faults = robot::parseFaults(args["faults"].as<std::string>());
  e.sim = cfg.sim;
  return e;
}

void addEmulatorOptions(cxxopts::Options& opts) {
  opts.add_options("emulator")
      ("case", "case file the emulated scene starts from (default: a generated case)",
       cxxopts::value<std::string>()->default_value(""))
      ("port-base", "-1: the controller's ports (29999, 30002, 30004, 63352); 0: free ports; P: P..P+3",
       cxxopts::value<int>()->default_value("-1"))
      ("time-scale", "emulated seconds per wall second", cxxopts::value<double>()->default_value("1"))
      ("faults", "pstop=T,drop=T,slow=S,gripper=T (emulated seconds)", cxxopts::value<std::string>()->default_value(""))
      ("ready", "start powered on with the brakes released");
}

void printPorts(const robot::EmulatorPorts& p) {
  std::printf("emulator on 127.0.0.1: dashboard %d, URScript %d, RTDE %d, gripper %d\n", p.dashboard, p.script,
              p.rtde, p.gripper);
  std::fflush(stdout);
}

int robotEmulate(int argc, char** argv) {
  cxxopts::Options opts("moretree robot emulate",
                        "Serve the UR5e controller's dashboard, URScript and RTDE ports and the 2F-85's "
                        "URCap socket on loopback, backed by the simulated scene");
  opts.add_options()("seconds", "stop after this long (0: at Ctrl-C)", cxxopts::value<double>()->default_value("0"));
  addEmulatorOptions(opts);
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const Config cfg = resolveConfig(args);
  robot::ControllerEmulator emu(caseOrGenerated(args["case"].as<std::string>(), cfg), emulatorConfig(args, cfg));
  printPorts(emu.ports());
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  const double limit = args["seconds"].as<double>();
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_interrupted &&
         (limit <= 0 || std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < limit))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  emu.stop();
  const robot::EmulatorLog log = emu.log();
  std::printf("received %zu program(s) (%d run), %zu dashboard and %zu gripper command(s); %d push(es), %d grasp(s)%s%s\n",
              log.programs.size(), log.programs_run, log.dashboard.size(), log.gripper.size(), log.pushes,
              log.grasps, log.target_held ? "; the target is held" : "",
              log.protective_stop ? "; a protective stop happened" : "");
  return 0;
}

int robotCheck(int argc, char** argv) {
  cxxopts::Options opts("moretree robot check",
                        "Check a controller's four interfaces: handshakes, power on and brake release, "
                        "the state stream, gripper activation and one move home");
  opts.add_options()("host", "controller address", cxxopts::value<std::string>()->default_value("127.0.0.1"))
      ("emulator", "start the emulator in this process and check against it")
      ("power-on", "send power on and brake release if the robot is not running");
  addEmulatorOptions(opts);
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const Config cfg = resolveConfig(args);
  std::unique_ptr<robot::ControllerEmulator> emu;
  robot::ArmConfig ac;
  ac.host = args["host"].as<std::string>();
  const int base = args["port-base"].as<int>();
  if (args.count("emulator")) {
    robot::EmulatorConfig ec = emulatorConfig(args, cfg);
    if (ec.port_base < 0) ec.port_base = 0;  // free ports unless told
    emu = std::make_unique<robot::ControllerEmulator>(caseOrGenerated(args["case"].as<std::string>(), cfg), ec);
    printPorts(emu->ports());
    ac.host = "127.0.0.1";
    ac.dashboard_port = emu->ports().dashboard, ac.script_port = emu->ports().script;
    ac.rtde_port = emu->ports().rtde, ac.gripper_port = emu->ports().gripper;
  } else if (base > 0) {
    ac.dashboard_port = base, ac.script_port = base + 1, ac.rtde_port = base + 2, ac.gripper_port = base + 3;
  }
  robot::DashboardClient dash(ac.host, ac.dashboard_port);
  dash.connect();
  std::printf("dashboard %s:%d: robot mode %s, safety %s\n", ac.host.c_str(), ac.dashboard_port,
              dash.robotMode().c_str(), dash.safetyStatus().c_str());
  if (dash.robotMode() != "RUNNING" && (args.count("power-on") || emu)) {
    dash.powerOn();
    dash.brakeRelease();
    std::printf("dashboard: powered on, brakes released: %s\n", dash.robotMode().c_str());
  }
  robot::UrArm arm(ac);
  arm.connect();
  const robot::RobotState s = arm.state();
  std::printf("RTDE %s:%d: tool at (%.4f, %.4f, %.4f) m, robot mode %d, safety mode %d, runtime state %u\n",
              ac.host.c_str(), ac.rtde_port, s.tcp_pose[0], s.tcp_pose[1], s.tcp_pose[2], s.robot_mode,
              s.safety_mode, s.runtime_state);
  std::printf("gripper %s:%d: activated\n", ac.host.c_str(), ac.gripper_port);
  const robot::MotionResult r = arm.home();
  if (!r.ok) throw std::runtime_error("the move home failed: " + r.error);
  const robot::RobotState h = arm.state();
  std::printf("URScript %s:%d: moved home in %.2f s, tool at (%.4f, %.4f, %.4f) m\n", ac.host.c_str(), ac.script_port,
              r.seconds, h.tcp_pose[0], h.tcp_pose[1], h.tcp_pose[2]);
  std::printf("check passed\n");
  return 0;
}

}  // namespace

int runRobot(int argc, char** argv) {
  return dispatchVerbs("robot",
                       {{"emulate", "the controller emulator on loopback", robotEmulate},
                        {"check", "handshake with a controller's four interfaces and move home", robotCheck}},
                       argc, argv);
}

}  // namespace experiments
