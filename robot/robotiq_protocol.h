// The Robotiq 2F-85 URCap socket (port 63352, ../shared/design/robot.md): ASCII lines,
// `SET VAR value ...` answered `ack`, `GET VAR` answered `VAR value`, `?` when unreadable.
// Encoding and parsing only (no sockets): the client and the emulator both build on it.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace robot::robotiq {

/// A malformed or unexpected reply; the message quotes it.
class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// OBJ: what the fingers are doing.
enum class ObjectStatus { Moving = 0, StoppedOpening = 1, Held = 2, AtPosition = 3 };

/// `SET A a B b ...\n`. Writable: ACT, GTO, ATR, ARD (0 or 1), POS, SPE, FOR (0..255); anything
/// else, or a value out of range, is std::invalid_argument before anything is sent.
std::string setCommand(const std::vector<std::pair<std::string, int>>& vars);
/// `GET VAR\n`. Readable: STA, OBJ, PRE, POS, FLT, ACT, GTO, SPE, FOR.
std::string getCommand(const std::string& var);

struct Reply {
  enum class Kind { Ack, Value, Unreadable } kind = Kind::Ack;
  std::string var;  ///< for a value
  int value = 0;
};
/// One reply line (without its line end). A value must name `expected_var` (when given).
Reply parseReply(const std::string& line, const std::string& expected_var = {});

/// Splits a byte stream into lines (LF, an optional CR before it dropped).
class LineReader {
 public:
  void feed(const std::string& bytes);
  bool next(std::string& line);
  /// Bytes waiting for their line end; a line longer than `max_line` is a ProtocolError.
  size_t buffered() const { return buffer_.size(); }
  static constexpr size_t max_line = 256;

 private:
  std::string buffer_;
};

}  // namespace robot::robotiq
