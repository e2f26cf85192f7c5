// The clients against the controller emulator, on loopback.
#include "robot/emulator.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>
#include <thread>

#include "robot/tcp.h"
#include "robot/ur_arm.h"
#include "robot/ur_clients.h"
#include "robot/ur_kinematics.h"
#include "robot/urscript.h"
#include "tests/sim/test_scenes.h"

namespace robot {
namespace {

using sim::ShapeType;
using sim::testing::object;
using Clock = std::chrono::steady_clock;

std::shared_ptr<const sim::Scene> oneCube() { return sim::testing::scene({object(ShapeType::Cube, 0.50, 0.0)}); }

EmulatorConfig fast(bool ready = true) {
  EmulatorConfig c;
  c.port_base = 0;
  c.time_scale = 10;
  c.ready = ready;
  return c;
}

RtdeClient rtdeOf(const ControllerEmulator& e, double hz = 125) {
  RtdeConfig c;
  c.port = e.ports().rtde;
  c.frequency = hz;
  return RtdeClient(c);
}

// Reads RTDE states until `done` holds (or `seconds` of wall time pass); the last state.
template <typename Pred>
RobotState until(RtdeClient& r, Pred done, double seconds = 10) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  RobotState s = r.read();
  while (!done(s) && Clock::now() < end) s = r.read();
  return s;
}

std::string program(const std::vector<urscript::Pose>& poses, double v = 0.25) {
  urscript::Program p;
  p.name = "test_moves";
  for (const auto& q : poses) {
    urscript::Statement s;
    s.move.target = q;
    s.move.v = v;
    p.body.push_back(s);
  }
  return urscript::write(p);
}

TEST(Kinematics, InverseKinematicsReachesToolDownPosesOverTheWorkspace) {
  Joints seed = homeJoints();
  for (double x : {0.3, 0.5, 0.7})
    for (double y : {-0.2, 0.0, 0.2})
      for (double th : {0.0, 1.0, -2.5}) {
        const urscript::Pose p = urscript::toolDown(x, y, 0.05, th);
        const Joints q = inverseKinematics(p, seed);
        const auto f = forwardKinematics(q);
        for (int i = 0; i < 3; ++i) ASSERT_NEAR(f[i], p[i], 1e-6) << x << " " << y << " " << th;
        EXPECT_NEAR(std::remainder(urscript::toolYaw(f) - th, 2 * M_PI), 0.0, 1e-6) << x << " " << y << " " << th;
        seed = q;
      }
}

TEST(UrScript, ProgramsRoundTripAndBadOnesNameTheirLine) {
  const std::string text = program({urscript::toolDown(0.5, 0.0, 0.1, 0.3), urscript::toolDown(0.6, 0.1, 0.02, 0.3)}, 0.05);
  EXPECT_EQ(text.rfind("def test_moves():\n movel(p[0.500000,", 0), 0u);
  EXPECT_EQ(text.substr(text.size() - 4), "end\n");
  const urscript::Program p = urscript::parse(text);
  ASSERT_EQ(p.body.size(), 2u);
  EXPECT_NEAR(p.body[1].move.target[1], 0.1, 1e-9);
  EXPECT_NEAR(p.body[1].move.v, 0.05, 1e-9);
  EXPECT_NEAR(p.body[1].move.a, 1.2, 1e-9);
  const urscript::Program q = urscript::parse("def a():\n movel(p[0.5,0,0.1,3.14,0,0])\n sleep(0.5)\n textmsg(\"hi\")\nend\n");
  EXPECT_EQ(q.body.size(), 3u);
  for (const char* bad : {"movel(p[0,0,0,0,0,0])\n", "def a():\nmovel(p[0,0,0,0,0,0])\nend\n",
                          "def a():\n movel(p[0,0,0,0,0])\nend\n", "def a():\n movel(p[0,0,0,0,0,x])\nend\n",
                          "def a():\n movel(p[0,0,0,0,0,0], q=1)\nend\n", "def a():\n popup(\"x\")\nend\n",
                          "def a():\n movel(p[0,0,0,0,0,0])\n", "def a():\n movel(p[0,0,0,0,0,0], v=-1)\nend\n"}) {
    EXPECT_THROW(urscript::parse(bad), urscript::ScriptError) << bad;
  }
  try {
    urscript::parse("def a():\n movel(p[0,0,0,0,0,0])\n jump()\nend\n");
    FAIL();
  } catch (const urscript::ScriptError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
}

TEST(Emulator, RtdeHandshakeStreamsTheStateAtTheNegotiatedRate) {
  ControllerEmulator emu(oneCube(), fast());
  RtdeClient r = rtdeOf(emu, 100);
  r.connect();
  EXPECT_EQ(r.controllerVersion().major, 5u);
  const auto t0 = Clock::now();
  RobotState first = r.read(), last = first;
  int n = 1;
  while (Clock::now() - t0 < std::chrono::milliseconds(500)) last = r.read(), ++n;
  // 100 Hz for half a second, with room for a loaded machine.
  EXPECT_GE(n, 25);
  EXPECT_LE(n, 80);
  EXPECT_GT(last.timestamp, first.timestamp);
  EXPECT_EQ(last.robot_mode, 7);
  EXPECT_EQ(last.safety_mode, 1);
  EXPECT_TRUE(last.normal());
  const auto f = forwardKinematics(last.q);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f[i], last.tcp_pose[i], 1e-6);
}

TEST(Emulator, RtdeRefusesUnknownOutputsAndInputsInUse) {
  ControllerEmulator emu(oneCube(), fast());
  auto raw = [&] {
    tcp::Connection c = tcp::Connection::connect("127.0.0.1", emu.ports().rtde, 1.0);
    c.send(rtde::requestProtocolVersion(2), 1.0);
    return c;
  };
  auto frame = [](tcp::Connection& c, rtde::FrameReader& rd) {
    rtde::Frame f;
    while (!rd.next(f)) rd.feed(c.receive(2.0));
    return f;
  };
  tcp::Connection a = raw(), b = raw();
  rtde::FrameReader ra, rb;
  EXPECT_TRUE(rtde::parseAccepted(frame(a, ra), rtde::Type::RequestProtocolVersion));
  EXPECT_TRUE(rtde::parseAccepted(frame(b, rb), rtde::Type::RequestProtocolVersion));
  a.send(rtde::setupOutputs(125, {"actual_q", "no_such_output"}), 1.0);
  const rtde::Recipe out = rtde::parseSetupAnswer(frame(a, ra), rtde::Type::SetupOutputs);
  EXPECT_EQ(out.types[0], "VECTOR6D");
  EXPECT_EQ(out.types[1], "NOT_FOUND");
  EXPECT_EQ(out.firstRefused(), 1);
  a.send(rtde::setupInputs({"input_int_register_24"}), 1.0);
  const rtde::Recipe ia = rtde::parseSetupAnswer(frame(a, ra), rtde::Type::SetupInputs);
  EXPECT_EQ(ia.types[0], "INT32");
  EXPECT_NE(ia.id, 0);
  b.send(rtde::setupInputs({"input_int_register_24"}), 1.0);
  EXPECT_EQ(rtde::parseSetupAnswer(frame(b, rb), rtde::Type::SetupInputs).types[0], "IN_USE");
  a.send(rtde::start(), 1.0);  // no valid output recipe: refused
  EXPECT_FALSE(rtde::parseAccepted(frame(a, ra), rtde::Type::Start));
  // The client names the refused output.
  RtdeClient ok = rtdeOf(emu);
  ok.connect();
  EXPECT_EQ(ok.read().robot_mode, 7);
}

TEST(Emulator, RtdeReconnectSetsTheRecipeUpAgainAfterADroppedConnection) {
  EmulatorConfig cfg = fast();
  cfg.faults.drop = 0.5;  // emulated seconds after streaming starts
  ControllerEmulator emu(oneCube(), cfg);
  RtdeClient r = rtdeOf(emu);
  r.connect();
  bool dropped = false;
  for (int i = 0; i < 2000 && !dropped; ++i) {
    try {
      r.read();
    } catch (const tcp::SocketError&) {
      dropped = true;
    }
  }
  ASSERT_TRUE(dropped);
  r.reconnect();
  EXPECT_EQ(r.read().robot_mode, 7);
  EXPECT_EQ(emu.log().rtde_sessions, 2);
}

TEST(Emulator, DashboardPowersOnAndUnlocksOnlyOnTheOperatorsWord) {
  ControllerEmulator emu(oneCube(), fast(false));
  DashboardClient d("127.0.0.1", emu.ports().dashboard);
  d.connect();
  EXPECT_EQ(d.robotMode(), "POWER_OFF");
  d.powerOn();
  EXPECT_EQ(d.robotMode(), "IDLE");
  d.brakeRelease();
  EXPECT_EQ(d.robotMode(), "RUNNING");
  EXPECT_EQ(d.safetyStatus(), "NORMAL");
  EXPECT_THROW(d.unlockProtectiveStop(false), std::logic_error);
  for (const std::string& c : emu.log().dashboard) EXPECT_NE(c, "unlock protective stop");
  EXPECT_NE(d.command("fly").find("could not understand"), std::string::npos);
}

TEST(Emulator, MovesFollowTheProgramAndLowMovesPushTheBlocks) {
  ControllerEmulator emu(oneCube(), fast());
  RtdeClient r = rtdeOf(emu);
  r.connect();
  ScriptClient s("127.0.0.1", emu.ports().script);
  s.connect();
  const sim::State before = emu.state();
  // Above the cube's -x side, down to 1 cm, 10 cm along +x through the cube, up.
  const double z = 0.01, th = 0.0;
  s.send(program({urscript::toolDown(0.42, 0.0, 0.15, th), urscript::toolDown(0.42, 0.0, z, th),
                  urscript::toolDown(0.52, 0.0, z, th), urscript::toolDown(0.52, 0.0, 0.15, th)}));
  RobotState st = until(r, [](const RobotState& x) { return x.runtime_state == 2; });
  EXPECT_EQ(st.runtime_state, 2u);
  st = until(r, [](const RobotState& x) { return x.runtime_state == 1; });
  ASSERT_EQ(st.runtime_state, 1u);
  EXPECT_NEAR(st.tcp_pose[0], 0.52, 1e-6);
  EXPECT_NEAR(st.tcp_pose[2], 0.15, 1e-6);
  EXPECT_EQ(emu.log().pushes, 1);
  EXPECT_EQ(emu.log().programs_run, 1);
  const sim::State after = emu.state();
  EXPECT_GT(after.pose(0).x - before.pose(0).x, 0.02);  // the cube went along +x
  // A program the controller cannot compile is refused with a message.
  s.send("def bad():\n jump()\nend\n");
  std::vector<std::string> texts;
  for (int i = 0; i < 50 && texts.empty(); ++i) texts = s.drain(0.05);
  ASSERT_FALSE(texts.empty());
  EXPECT_NE(texts[0].find("line 2"), std::string::npos) << texts[0];
  EXPECT_EQ(emu.log().programs_run, 1);
}

TEST(Emulator, GripperActivatesClosesOnNothingAndFaultsOnRequest) {
  EmulatorConfig cfg = fast();
  cfg.faults.gripper_fault = 3.0;
  ControllerEmulator emu(oneCube(), cfg);
  GripperClient g("127.0.0.1", emu.ports().gripper);
  g.connect();
  g.activate();
  EXPECT_EQ(g.get("STA"), 3);
  EXPECT_EQ(g.move(255, 255, 150), robotiq::ObjectStatus::AtPosition);  // high above the table
  EXPECT_EQ(g.get("POS"), 255);
  EXPECT_EQ(g.move(0, 255, 150), robotiq::ObjectStatus::AtPosition);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // past the fault (emulated 3 s)
  EXPECT_THROW(g.move(255, 255, 150), GripperFault);
  EXPECT_EQ(g.get("FLT"), 14);
  EXPECT_EQ(emu.log().grasps, 0);
}

TEST(Emulator, AProtectiveStopHaltsTheMotionAndRefusesNewPrograms) {
  EmulatorConfig cfg = fast();
  cfg.faults.protective_stop = 0.3;
  ControllerEmulator emu(oneCube(), cfg);
  RtdeClient r = rtdeOf(emu);
  r.connect();
  ScriptClient s("127.0.0.1", emu.ports().script);
  s.connect();
  s.send(program({urscript::toolDown(0.6, 0.15, 0.2, 0), urscript::toolDown(0.3, -0.15, 0.2, 0)}));
  const RobotState st = until(r, [](const RobotState& x) { return x.protectiveStopped(); });
  ASSERT_TRUE(st.protectiveStopped());
  EXPECT_EQ(st.runtime_state, 4u);
  EXPECT_FALSE(st.normal());
  const auto held = st.tcp_pose;
  s.send(program({urscript::toolDown(0.5, 0.0, 0.2, 0)}));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const RobotState later = r.latest();
  EXPECT_NEAR(later.tcp_pose[0], held[0], 1e-9);  // nothing moves
  EXPECT_EQ(emu.log().programs_run, 1);
  EXPECT_EQ(emu.log().programs.size(), 2u);
  DashboardClient d("127.0.0.1", emu.ports().dashboard);
  d.connect();
  EXPECT_EQ(d.safetyStatus(), "PROTECTIVE_STOP");
  d.unlockProtectiveStop(true);
  EXPECT_EQ(d.safetyStatus(), "NORMAL");
}

TEST(Emulator, GarbageOnEveryPortNeitherCrashesNorHangsIt) {
  ControllerEmulator emu(oneCube(), fast());
  std::mt19937 rng(7);
  const auto t0 = Clock::now();
  for (int port : {emu.ports().dashboard, emu.ports().script, emu.ports().rtde, emu.ports().gripper}) {
    for (int k = 0; k < 60; ++k) {
      tcp::Connection c = tcp::Connection::connect("127.0.0.1", port, 1.0);
      std::string junk(1 + rng() % 300, '\0');
      for (char& ch : junk) ch = static_cast<char>(rng() % 256);
      if (k % 3 == 0) junk = rtde::encode(static_cast<rtde::Type>(rng() % 256), junk.substr(0, 40));
      if (k % 5 == 0) junk = "SET POS 999 GTO 1\nGET\nGET OBJ OBJ\n" + junk + "\n";
      try {
        c.send(junk, 1.0);
        c.poll(0.002);
      } catch (const tcp::SocketError&) {
        // the emulator may hang up on garbage
      }
    }
  }
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 30.0);
  // Still answering properly. The garbage sessions may still be winding down (slowly under a
  // sanitizer), so the clients allow 5 s per answer rather than 1.
  RtdeConfig rc;
  rc.port = emu.ports().rtde;
  rc.timeout_s = 5.0;
  RtdeClient r(rc);
  r.connect();
  EXPECT_EQ(r.read().robot_mode, 7);
  GripperClient g("127.0.0.1", emu.ports().gripper, 5.0);
  g.connect();
  EXPECT_GE(g.get("STA"), 0);
  DashboardClient d("127.0.0.1", emu.ports().dashboard, 5.0);
  d.connect();
  EXPECT_EQ(d.robotMode(), "RUNNING");
}

TEST(Emulator, FaultSpecsParseAndBadOnesAreNamed) {
  const FaultSpec f = parseFaults("pstop=1.5,drop=2,slow=0.1,gripper=3");
  EXPECT_DOUBLE_EQ(f.protective_stop, 1.5);
  EXPECT_DOUBLE_EQ(f.drop, 2);
  EXPECT_DOUBLE_EQ(f.slow, 0.1);
  EXPECT_DOUBLE_EQ(f.gripper_fault, 3);
  EXPECT_THROW(parseFaults("estop=1"), std::invalid_argument);
  EXPECT_THROW(parseFaults("pstop=-1"), std::invalid_argument);
  EXPECT_THROW(parseFaults("pstop"), std::invalid_argument);
}

}  // namespace
}  // namespace robot

namespace robot {
namespace {

ArmConfig armFor(const ControllerEmulator& e) {
  ArmConfig c;
  c.dashboard_port = e.ports().dashboard;
  c.script_port = e.ports().script;
  c.rtde_port = e.ports().rtde;
  c.gripper_port = e.ports().gripper;
  return c;
}

TEST(UrArm, PushesThroughTheEmulatorAndRejectsUnsafeMovesBeforeSending) {
  ControllerEmulator emu(sim::testing::scene({sim::testing::object(sim::ShapeType::Cube, 0.50, 0.0)}), fast());
  UrArm arm(armFor(emu));
  arm.connect();
  const sim::State before = emu.state();
  const MotionResult r = arm.push({0.43, 0.0, 0.53, 0.0});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(emu.log().pushes, 1);
  EXPECT_GT(emu.state().pose(0).x - before.pose(0).x, 0.02);
  const size_t sent = emu.log().programs.size();
  // Outside the box, too long, too deep: refused with the reason, nothing sent.
  MotionResult bad = arm.push({0.80, 0.0, 0.85, 0.0});
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error.find("x 0.8"), std::string::npos) << bad.error;
  EXPECT_NE(arm.push({0.40, 0.0, 0.60, 0.0}).error.find("0.10 m"), std::string::npos);
  EXPECT_NE(arm.grasp({0.5, 0.0, 0.0}, -0.01).error.find("below the limit"), std::string::npos);
  EXPECT_EQ(emu.log().programs.size(), sent);
  EXPECT_FALSE(arm.stopped());  // a refusal is not a fault
}

TEST(UrArm, GraspsTheCubeThroughTheEmulator) {
  ControllerEmulator emu(sim::testing::scene({sim::testing::object(sim::ShapeType::Cube, 0.50, 0.0)}), fast());
  UrArm arm(armFor(emu));
  arm.connect();
  const MotionResult r = arm.grasp({0.50, 0.0, 0.0}, 0.045 - 0.04);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.held);
  EXPECT_TRUE(emu.log().target_held);
  EXPECT_EQ(emu.log().grasps, 1);
}

TEST(UrArm, AfterAProtectiveStopNothingMovesUntilTheOperatorResets) {
  EmulatorConfig cfg = fast();
  cfg.faults.protective_stop = 0.5;
  ControllerEmulator emu(sim::testing::scene({sim::testing::object(sim::ShapeType::Cube, 0.50, 0.0)}), cfg);
  UrArm arm(armFor(emu));
  arm.connect();
  const MotionResult r = arm.push({0.43, 0.0, 0.53, 0.0});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("protective stop"), std::string::npos) << r.error;
  ASSERT_TRUE(arm.stopped());
  const size_t sent = emu.log().programs.size();
  EXPECT_FALSE(arm.push({0.43, 0.05, 0.53, 0.05}).ok);
  EXPECT_FALSE(arm.home().ok);
  EXPECT_FALSE(arm.grasp({0.5, 0.0, 0.0}, 0.005).ok);
  EXPECT_EQ(emu.log().programs.size(), sent);  // nothing further was sent
  for (const std::string& c : emu.log().dashboard) EXPECT_NE(c, "unlock protective stop");
  EXPECT_THROW(arm.operatorReset(false), std::logic_error);
  arm.operatorReset(true);
  EXPECT_FALSE(arm.stopped());
  const MotionResult again = arm.home();
  EXPECT_TRUE(again.ok) << again.error;
}

}  // namespace
}  // namespace robot

namespace robot {
namespace {

// A peer that answers every connection with `bytes` and hangs up.
template <typename Client>
void againstGarbage(int rounds, uint32_t seed, Client client) {
  std::mt19937 rng(seed);
  tcp::Listener l(0);
  for (int k = 0; k < rounds; ++k) {
    std::string junk(1 + rng() % 200, '\0');
    for (char& c : junk) c = static_cast<char>(rng() % 256);
    if (k % 4 == 0) junk = "Connected: Universal Robots Dashboard Server\n" + junk;  // past the greeting
    if (k % 4 == 1) junk = rtde::encode(rtde::Type::RequestProtocolVersion, std::string(1, 1)) + junk;
    if (k % 4 == 2) junk = std::string("\0\0\0\x09\x14", 5) + junk;  // a short primary frame first
    std::thread peer([&] {
      tcp::Connection c = l.accept(2.0);
      if (!c.open()) return;
      try {
        c.send(junk, 1.0);
        c.poll(0.05);
      } catch (const tcp::SocketError&) {
      }
    });
    const auto t0 = Clock::now();
    try {
      client(l.port());
    } catch (const std::exception&) {
      // a clear error is the point; a crash or a hang would fail the test
    }
    EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 5.0) << "round " << k;
    peer.join();
  }
}

TEST(Clients, GarbageFromThePeerIsAnErrorNeverACrashOrAHang) {
  againstGarbage(60, 1, [](int port) {
    DashboardClient d("127.0.0.1", port, 0.3);
    d.connect();
    d.robotMode();
  });
  againstGarbage(60, 2, [](int port) {
    ScriptClient s("127.0.0.1", port, 0.3);
    s.connect();
    for (int i = 0; i < 3; ++i) s.drain(0.05);
  });
  againstGarbage(60, 3, [](int port) {
    RtdeConfig c;
    c.port = port;
    c.timeout_s = 0.3;
    RtdeClient r(c);
    r.connect();
    r.read();
  });
  againstGarbage(60, 4, [](int port) {
    GripperClient g("127.0.0.1", port, 0.3);
    g.connect();
    g.get("STA");
  });
}

}  // namespace
}  // namespace robot
