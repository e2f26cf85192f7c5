// Clients of the UR controller's ports and of the Robotiq URCap socket (../shared/design/robot.md),
// over TCP with a timeout on every read: RTDE (30004) streaming the state, the URScript
// sender (30002), the dashboard (29999) and the gripper (63352). They throw tcp::SocketError /
// tcp::Timeout for the connection and a ProtocolError for what the peer said.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "robot/robotiq_protocol.h"
#include "robot/rtde_protocol.h"
#include "robot/tcp.h"

namespace robot {

/// The streamed controller state.
struct RobotState {
  double timestamp = 0;                 ///< controller time, s
  std::array<double, 6> tcp_pose{};     ///< actual_TCP_pose
  std::array<double, 6> q{};            ///< actual_q
  int32_t robot_mode = -1;              ///< 7 running
  int32_t safety_mode = 0;              ///< 1 normal, 3 protective stop, 6/7 e-stop, ...
  uint32_t runtime_state = 0;           ///< 1 stopped, 2 playing, 4 paused
  uint32_t safety_status_bits = 0;      ///< bit 2 protective stop, bit 7 e-stop, bit 10 safety stop
  bool protectiveStopped() const { return safety_mode == 3 || (safety_status_bits & (1u << 2)); }
  bool emergencyStopped() const { return safety_mode == 6 || safety_mode == 7 || (safety_status_bits & (1u << 7)); }
  /// Safe to move: running, normal safety mode, no stop bit.
  bool normal() const { return robot_mode == 7 && safety_mode == 1 && !(safety_status_bits & ((1u << 2) | (1u << 7) | (1u << 10))); }
};

struct RtdeConfig {
  std::string host = "127.0.0.1";
  int port = 30004;
  double frequency = 125;   ///< Hz (e-Series up to 500)
  double timeout_s = 1.0;   ///< every read and write
};

class RtdeClient {
 public:
  explicit RtdeClient(RtdeConfig cfg) : cfg_(std::move(cfg)) {}
  /// Connects, negotiates protocol 2, reads the controller version, sets up the output recipe
  /// (a refused variable is a ProtocolError naming it) and starts streaming.
  void connect();
  /// The next data package (Timeout when none arrives in time). Text messages that arrive in
  /// between are kept (messages()).
  RobotState read();
  /// The newest state: drains what has arrived, or waits for one package.
  RobotState latest();
  /// Closes and connects again, setting the recipe up anew.
  void reconnect();
  void close();
  bool connected() const { return conn_.open(); }
  const rtde::ControllerVersion& controllerVersion() const { return version_; }
  const std::vector<rtde::Text>& messages() const { return messages_; }
  static const std::vector<std::string>& outputNames();

 private:
  rtde::Frame await(rtde::Type type);
  RobotState decode(const rtde::Frame& f) const;
  RtdeConfig cfg_;
  tcp::Connection conn_;
  rtde::FrameReader reader_;
  rtde::Recipe recipe_;
  rtde::ControllerVersion version_;
  std::vector<rtde::Text> messages_;
};

/// The dashboard server: one line out, one line back.
class DashboardClient {
 public:
  DashboardClient(std::string host, int port = 29999, double timeout_s = 2.0)
      : host_(std::move(host)), port_(port), timeout_(timeout_s) {}
  void connect();  ///< reads the greeting
  std::string command(const std::string& line);
  void powerOn();       ///< "Powering on" expected
  void brakeRelease();  ///< "Brake releasing" expected
  std::string robotMode();     ///< e.g. RUNNING
  std::string safetyStatus();  ///< e.g. NORMAL, PROTECTIVE_STOP
  /// Sent only with operator_confirmed (an explicit operator action); otherwise
  /// std::logic_error and nothing is sent.
  void unlockProtectiveStop(bool operator_confirmed);
  void close() { conn_.close(); }

 private:
  std::string host_;
  int port_;
  double timeout_;
  tcp::Connection conn_;
  std::string buffer_;
};

/// The secondary interface: sends URScript programs; drains the state frames it streams.
class ScriptClient {
 public:
  ScriptClient(std::string host, int port = 30002, double timeout_s = 1.0)
      : host_(std::move(host)), port_(port), timeout_(timeout_s) {}
  void connect();
  void send(const std::string& program);
  /// Reads what arrived; returns the texts of ROBOT_MESSAGE runtime exceptions and text
  /// messages (frames parsed by their length, unknown ones skipped).
  std::vector<std::string> drain(double wait_s = 0);
  void close() { conn_.close(); }

 private:
  std::string host_;
  int port_;
  double timeout_;
  tcp::Connection conn_;
  std::string buffer_;
};

/// A gripper fault (FLT non-zero, or `?` answers).
class GripperFault : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class GripperClient {
 public:
  GripperClient(std::string host, int port = 63352, double timeout_s = 1.0)
      : host_(std::move(host)), port_(port), timeout_(timeout_s) {}
  void connect();
  /// SET ACT 0 and ATR 0, wait for STA 0, SET ACT 1, poll until STA 3 (within timeout_s each).
  void activate(double timeout_s = 5.0);
  /// Moves to `position` (0 open .. 255 closed) and waits until the fingers stop; returns OBJ.
  robotiq::ObjectStatus move(int position, int speed, int force, double timeout_s = 5.0);
  int get(const std::string& var);
  void close() { conn_.close(); }

 private:
  robotiq::Reply exchange(const std::string& line, const std::string& var);
  std::string host_;
  int port_;
  double timeout_;
  tcp::Connection conn_;
  robotiq::LineReader lines_;
};

}  // namespace robot
