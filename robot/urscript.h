// URScript programs (../shared/design/robot.md): the motions the executor sends to port 30002,
// and the parser of the same subset that the controller emulator runs. A program is
// `def name():` in column 1, body lines indented, `end` in column 1, each line ending in LF.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace robot::urscript {

/// x, y, z (m) and a rotation vector (rad), in the robot's base frame.
using Pose = std::array<double, 6>;

/// The tool pointing down with yaw theta: rotation vector pi (cos(theta/2), sin(theta/2), 0).
Pose toolDown(double x, double y, double z, double theta);
/// The yaw of a pointing-down tool pose (inverse of toolDown).
double toolYaw(const Pose& p);

struct Move {
  Pose target{};
  double a = 1.2;  ///< m/s^2
  double v = 0.25; ///< m/s
};

/// One statement of the subset: movel, sleep or textmsg.
struct Statement {
  enum class Kind { MoveL, Sleep, Text } kind = Kind::MoveL;
  Move move;
  double seconds = 0;
  std::string text;
};

struct Program {
  std::string name;
  std::vector<Statement> body;
};

/// The program's text. Names are [A-Za-z_][A-Za-z0-9_]*; numbers are written with enough digits
/// to round-trip to 0.01 mm.
std::string write(const Program& p);

/// A program that the emulator cannot run; the message names the line.
class ScriptError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
/// Parses the subset (movel(p[...], a=, v=), sleep(t), textmsg("...")); anything else is a
/// ScriptError naming its line, as the controller's compiler would refuse it.
Program parse(const std::string& text);

}  // namespace robot::urscript
