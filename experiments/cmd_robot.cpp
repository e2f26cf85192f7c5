// `moretree robot emulate|check`: the controller emulator, and a check of a controller's four
// interfaces (the real one, or the emulator started in-process).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <sstream>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <thread>

#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/solver.h"
#include "experiments/png_io.h"
#include "experiments/replay_camera.h"
#include "robot/scene_estimation.h"
#include "robot/calibration.h"
#include "robot/emulator.h"
#include "robot/ur_arm.h"
#include "robot/ur_executor.h"

namespace experiments {
namespace {

std::atomic<bool> g_interrupted{false};
void onSignal(int) { g_interrupted = true; }

std::string readTextFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The camera pose and depth correction of a `robot calibrate` file.
robot::CalibrationResult loadCalibration(const std::string& path) {
  return robot::calibrationFromJson(readTextFile(path), path);
}

// The arm's ports: the emulator's (on loopback).
void useEmulatorPorts(robot::ArmConfig& a, const robot::ControllerEmulator& emu) {
  a.host = "127.0.0.1";
  a.dashboard_port = emu.ports().dashboard, a.script_port = emu.ports().script;
  a.rtde_port = emu.ports().rtde, a.gripper_port = emu.ports().gripper;
}


robot::EmulatorConfig emulatorConfig(const cxxopts::ParseResult& args, const Config& cfg) {
  robot::EmulatorConfig e;
  e.port_base = args["port-base"].as<int>();
  e.time_scale = args["time-scale"].as<double>();
  e.ready = args.count("ready") > 0;
  e.faults = robot::parseFaults(args["faults"].as<std::string>());
  e.sim = cfg.sim;
  return e;
}

// The emulator of a dry run (robot run, robot calibrate): free ports unless told, powered on.
robot::EmulatorConfig readyEmulator(const cxxopts::ParseResult& args, const Config& cfg) {
  robot::EmulatorConfig ec = emulatorConfig(args, cfg);
  if (ec.port_base < 0) ec.port_base = 0;
  ec.ready = true;
  return ec;
}

void printPorts(const robot::EmulatorPorts& p);

// The cell a command runs on: with --emulator the emulated controller (started here) and the
// simulated D455 rendering its scene; without, the controller at robot.host and the RealSense.
struct Cell {
  std::unique_ptr<robot::ControllerEmulator> emu;
  std::unique_ptr<robot::SimCamera> sim_camera;  // the emulator's camera
  std::unique_ptr<robot::RgbdCamera> real_camera;
  robot::RgbdCamera& camera() { return sim_camera ? *sim_camera : *real_camera; }
};

Cell openCell(const cxxopts::ParseResult& args, const Config& cfg, std::shared_ptr<const sim::Scene> scene,
              robot::ArmConfig& arm, const robot::Intrinsics& k, const robot::CameraPose& pose, double noise) {
  Cell c;
  if (args.count("emulator")) {
    const robot::EmulatorConfig ec = readyEmulator(args, cfg);
    c.emu = std::make_unique<robot::ControllerEmulator>(std::move(scene), ec);
    printPorts(c.emu->ports());
    useEmulatorPorts(arm, *c.emu);
    arm.table_z = ec.table_z;
    robot::ControllerEmulator* e = c.emu.get();
    c.sim_camera = std::make_unique<robot::SimCamera>(k, pose, [e] { return e->state(); }, noise, 0.0, cfg.seed);
  } else {
    c.real_camera = robot::openRealSense(cfg.robot.realsense);
    std::printf("camera: %s; controller at %s\n", c.real_camera->name().c_str(), arm.host.c_str());
  }
  return c;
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
    useEmulatorPorts(ac, *emu);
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

// The cell of the configuration (robot.*), with the camera's pose before calibration.
struct RobotFile {
  robot::ArmConfig arm;
  robot::Intrinsics intrinsics;
  robot::CameraPose camera;
  double depth_noise = 0;
};

RobotFile robotSetup(const Config& cfg) {
  RobotFile r;
  r.arm = cfg.robot.arm;
  r.arm.push_height = cfg.sim.tip_height;
  r.intrinsics = cfg.robot.intrinsics;
  r.camera = cfg.robot.cameraPose();
  r.depth_noise = cfg.robot.depth_noise;
  return r;
}

int robotRun(int argc, char** argv) {
  cxxopts::Options opts("moretree robot run",
                        "Capture, perceive, plan (MORE by default), execute, repeat: one retrieval on the robot, "
                        "or with --emulator on the emulated controller and a simulated D455");
  opts.add_options()("emulator", "run against the emulator, started in this process on free ports (without: the "
                                 "controller at robot.host and the RealSense camera)")
      ("calibration", "camera pose from `robot calibrate` (default: robot.json's camera)",
       cxxopts::value<std::string>()->default_value(""))
      ("method", "mcts | more | ppn (default: more)", cxxopts::value<std::string>()->default_value("more"))
      ("budget", "rollouts per decision (default: search.budget)", cxxopts::value<int>())
      ("threads", "tree threads (default: search.threads)", cxxopts::value<int>())
      ("out", "run folder", cxxopts::value<std::string>()->default_value("runs/robot"));
  addEmulatorOptions(opts);
  addEvalOptions(opts);
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  Config cfg = resolveConfig(args);
  applySearchFlags(args, cfg);
  const EvalOptions eo = evalOptions(args);
  const std::string out = args["out"].as<std::string>();
  makeOutputDir(out);
  RobotFile rf = robotSetup(cfg);
  const std::string calib = args["calibration"].as<std::string>();
  if (!args.count("emulator") && calib.empty())
    throw std::invalid_argument("robot run on the real cell needs --calibration FILE (from `robot calibrate`)");
  robot::UrExecutorConfig xc;
  xc.camera_pose = rf.camera;
  if (!calib.empty()) {  // read before anything is opened: a bad file stops here
    const robot::CalibrationResult c = loadCalibration(calib);
    xc.camera_pose = c.pose;
    xc.depth_scale = c.depth_scale;
  }
  std::shared_ptr<const sim::Scene> scene;
  if (args.count("emulator")) scene = caseOrGenerated(args["case"].as<std::string>(), cfg);
  Cell cell = openCell(args, cfg, scene, rf.arm, rf.intrinsics, rf.camera, rf.depth_noise);
  robot::UrArm arm(rf.arm);
  arm.connect();
  xc.table_z = rf.arm.table_z;
  xc.sim = cfg.sim;
  robot::UrExecutor executor(arm, cell.camera(), xc);
  if (!scene) {
    // The real cell: the scene of the log is the first perception.
    executor.observe();
    auto first = std::make_shared<sim::Scene>(executor.lastScene());
    first->name = "robot";
    scene = first;
    rf.intrinsics = executor.lastFrame().intrinsics;
  }
  writeText(out + "/intrinsics.json", intrinsicsJson(rf.intrinsics));
  size_t sent = 0;
  auto extra = [&](const engine::StepRecord& r, nlohmann::json& j) {
    const std::string stem = out + "/step" + std::to_string(r.step);
    const robot::RgbdFrame& f = executor.lastFrame();
    writePng8(stem + "_camera.png", f.intrinsics.width, f.intrinsics.height, 3, f.color.data());
    writePng16(stem + "_depth.png", f.intrinsics.width, f.intrinsics.height, f.depth.data());
    sim::saveScene(executor.lastScene(), stem + "_scene.txt");
    nlohmann::json cmds = nlohmann::json::array();
    for (; sent < arm.sent().size(); ++sent) cmds.push_back(arm.sent()[sent]);
    j["commands"] = cmds;
    j["fault"] = r.outcome.fault;
    try {
      const robot::RobotState s = arm.state();
      j["robot_state"] = {{"timestamp", s.timestamp}, {"tcp_pose", s.tcp_pose}, {"q", s.q},
                          {"robot_mode", s.robot_mode}, {"safety_mode", s.safety_mode},
                          {"runtime_state", s.runtime_state}, {"safety_status_bits", s.safety_status_bits}};
    } catch (const std::exception& e) {
      j["robot_state_error"] = e.what();
    }
  };
  const engine::EpisodeResult ep = solveIntoFolder(cfg, scene, eo, out, "robot run", &executor, extra);
  if (cell.emu) {
    const robot::EmulatorLog log = cell.emu->log();
    std::printf("emulator: %zu program(s) received, %d run; %d push(es) and %d grasp(s) acted out%s%s\n",
                log.programs.size(), log.programs_run, log.pushes, log.grasps,
                log.target_held ? "; the target is held" : "", log.protective_stop ? "; protective stop" : "");
  }
  if (arm.stopped()) std::printf("the arm is stopped: %s (an operator must reset it)\n", arm.stopReason().c_str());
  return ep.success ? 0 : 3;
}

int robotCalibrate(int argc, char** argv) {
  cxxopts::Options opts("moretree robot calibrate",
                        "The camera-to-robot transform: a checkerboard on the tool visits a grid of poses; corners "
                        "by OpenCV, deprojected with depth, fitted by SVD with a depth-scale correction");
  opts.add_options()("emulator", "against the emulator, with the simulated D455 at the configured camera pose (robot.camera.*, the truth); "
                                 "without: the controller at robot.host and the RealSense, the board on the tool")
      ("depth-gain", "emulator: the simulated camera's depth error factor", cxxopts::value<double>()->default_value("1.01"))
      ("heights", "board heights above the table, m", cxxopts::value<std::string>()->default_value("0.12,0.25"))
      ("out", "calibration JSON", cxxopts::value<std::string>()->default_value("runs/calibration.json"));
  addEmulatorOptions(opts);
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const Config cfg = resolveConfig(args);
  RobotFile rf = robotSetup(cfg);
  const bool emulated = args.count("emulator") > 0;
  Cell cell = openCell(args, cfg, emulated ? caseOrGenerated(args["case"].as<std::string>(), cfg) : nullptr, rf.arm,
                       rf.intrinsics, rf.camera, rf.depth_noise);
  robot::UrArm arm(rf.arm);
  arm.connect();
  const robot::Checkerboard board;
  if (emulated) {
    cell.sim_camera->setDepthGain(args["depth-gain"].as<double>());
    robot::ControllerEmulator* e = cell.emu.get();
    cell.sim_camera->attachCheckerboard(board, [e] { return e->toolPose(); });
  }
  robot::RgbdCamera& cam = cell.camera();
  std::vector<robot::CalibrationSample> samples;
  for (double h : parseDoubleList(args["heights"].as<std::string>(), "--heights"))
    for (double x : {0.40, 0.50, 0.60})
      for (double y : {-0.10, 0.0, 0.10}) {
        const robot::MotionResult r = arm.moveTo(robot::urscript::toolDown(x, y, rf.arm.table_z + h, 2.0 * (x - 0.5)));
        if (!r.ok) throw std::runtime_error("calibration move: " + r.error);
        samples.push_back({cam.capture(), arm.state().tcp_pose});
      }
  const robot::CalibrationResult c = robot::calibrate(samples, board);
  writeText(args["out"].as<std::string>(), robot::calibrationToJson(c));
  double dt = 0, tr = 0;
  for (int i = 0; i < 3; ++i) dt += std::pow(c.pose.t[i] - rf.camera.t[i], 2);
  for (int i = 0; i < 9; ++i) tr += c.pose.R[i] * rf.camera.R[i];
  std::printf("calibration: board in %d of %zu images, %d corners, rms %.2f mm, depth scale %.4f -> %s\n", c.samples,
              samples.size(), c.corners, 1e3 * c.rms, c.depth_scale, args["out"].as<std::string>().c_str());
  if (!emulated) return 0;
  std::printf("against the emulated camera: position error %.2f mm, rotation error %.3f deg\n", 1e3 * std::sqrt(dt),
              std::acos(std::clamp((tr - 1) / 2, -1.0, 1.0)) * 180 / M_PI);
  return 0;
}

int robotPerceive(int argc, char** argv) {
  cxxopts::Options opts("moretree robot perceive",
                        "Replay recorded RGB-D frames through the perception: heightmap and estimated scene per frame");
  opts.add_options()("replay", "folder with intrinsics.json and NAME_camera.png + NAME_depth.png (a robot run folder)",
                     cxxopts::value<std::string>())
      ("calibration", "camera pose from `robot calibrate`", cxxopts::value<std::string>()->default_value(""))
      ("out", "output folder", cxxopts::value<std::string>()->default_value("runs/perceive"));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  if (!args.count("replay")) throw std::invalid_argument("--replay is required");
  const Config cfg = resolveConfig(args);
  const std::string out = args["out"].as<std::string>();
  makeOutputDir(out);
  RobotFile rf = robotSetup(cfg);
  robot::CameraPose pose = rf.camera;
  double depth_scale = 1.0;
  if (const std::string cf = args["calibration"].as<std::string>(); !cf.empty()) {
    const robot::CalibrationResult c = loadCalibration(cf);
    pose = c.pose, depth_scale = c.depth_scale;
  }
  ReplayCamera cam(args["replay"].as<std::string>());
  const sim::Workspace& ws = cfg.sim.workspace;
  for (size_t i = 0; i < cam.frames(); ++i) {
    const robot::RgbdFrame f = cam.capture();
    robot::Heightmap h = robot::heightmapFromRgbd(f, pose, ws, rf.arm.table_z, depth_scale);
    robot::fillHoles(h);
    const sim::Scene scene = robot::estimateScene(h, ws);
    const std::string stem = out + "/" + cam.lastStem();
    writePng8(stem + "_heightmap.png", h.size, h.size, 3, h.color.data());
    sim::saveScene(scene, stem + "_scene.txt");
    std::printf("%s: %zu objects, target at (%.4f, %.4f) m, yaw %.1f deg\n", cam.lastStem().c_str(),
                scene.objects.size(), scene.objects[0].position[0], scene.objects[0].position[1],
                scene.objects[0].rpy[2] * 180 / M_PI);
  }
  std::printf("perceived %zu frame(s) into %s\n", cam.frames(), out.c_str());
  return 0;
}

}  // namespace

int runRobot(int argc, char** argv) {
  return dispatchVerbs("robot",
                       {{"emulate", "the controller emulator on loopback", robotEmulate},
                        {"check", "handshake with a controller's four interfaces and move home", robotCheck},
                        {"calibrate", "the camera-to-robot transform from checkerboard views", robotCalibrate},
                        {"perceive", "recorded RGB-D frames -> heightmaps and scenes (a replay camera)", robotPerceive},
                        {"run", "one retrieval: capture, perceive, plan, execute (--emulator: a dry run)", robotRun}},
                       argc, argv);
}

}  // namespace experiments
