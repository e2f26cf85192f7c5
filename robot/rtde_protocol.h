// The RTDE wire format (UR controller port 30004, ../shared/design/robot.md): frames of
// `uint16 size` (the 3-byte header included), `uint8 type`, payload; big-endian numbers.
// Encoding and decoding only (no sockets): the client and the emulator both build on it.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace robot::rtde {

/// Big-endian numbers, as every UR port writes them (also the primary/secondary frames).
template <typename T>
void putBig(std::string& out, T v) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  for (size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<char>(b[sizeof(T) - 1 - i]));
}
/// The number at `pos` (the caller checks that sizeof(T) bytes are there).
template <typename T>
T getBig(const std::string& s, size_t pos) {
  uint8_t b[sizeof(T)];
  for (size_t i = 0; i < sizeof(T); ++i) b[sizeof(T) - 1 - i] = static_cast<uint8_t>(s[pos + i]);
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

enum class Type : uint8_t {
  RequestProtocolVersion = 86,  // 'V'
  GetUrcontrolVersion = 118,    // 'v'
  TextMessage = 77,             // 'M'
  DataPackage = 85,             // 'U'
  SetupOutputs = 79,            // 'O'
  SetupInputs = 73,             // 'I'
  Start = 83,                   // 'S'
  Pause = 80,                   // 'P'
};

/// A malformed, truncated or unexpected frame; the message says what and where.
class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Frame {
  uint8_t type = 0;
  std::string payload;
};

/// One complete frame as bytes.
std::string encode(Type type, const std::string& payload = {});

/// Splits a byte stream into frames: feed() what arrived, next() the complete frames in order.
/// A declared size below 3 is an error (the stream cannot be resynchronised).
class FrameReader {
 public:
  void feed(const std::string& bytes) { buffer_ += bytes; }
  /// True and the frame if one is complete; false if more bytes are needed.
  bool next(Frame& out);
  size_t buffered() const { return buffer_.size(); }

 private:
  std::string buffer_;
};

// Client requests.
std::string requestProtocolVersion(uint16_t version);
std::string getUrcontrolVersion();
std::string setupOutputs(double frequency, const std::vector<std::string>& names);
std::string setupInputs(const std::vector<std::string>& names);
std::string start();
std::string pause();

// Controller answers, parsed from a frame of the matching type (else ProtocolError).
bool parseAccepted(const Frame& f, Type expected);  ///< V, S, P: uint8 accepted
struct ControllerVersion {
  uint32_t major = 0, minor = 0, bugfix = 0, build = 0;
};
ControllerVersion parseUrcontrolVersion(const Frame& f);
struct Recipe {
  uint8_t id = 0;
  std::vector<std::string> types;  ///< per variable: DOUBLE, VECTOR6D, ..., or NOT_FOUND / IN_USE
  /// The first variable the controller refused (NOT_FOUND, IN_USE), or -1.
  int firstRefused() const;
};
Recipe parseSetupAnswer(const Frame& f, Type expected);
struct Text {
  std::string message, source;
  uint8_t level = 0;  ///< 0 exception, 1 error, 2 warning, 3 info
};
Text parseText(const Frame& f);

/// One variable's value: scalars as numbers, vectors as their elements.
using Value = std::variant<bool, uint8_t, uint32_t, uint64_t, int32_t, double, std::vector<double>,
                           std::vector<int32_t>, std::vector<uint32_t>>;
/// Bytes per value of an RTDE type name; throws ProtocolError for an unknown one.
size_t typeSize(const std::string& type);
/// A data package of a recipe: the values in recipe order (types from the setup answer).
std::string dataPackage(uint8_t recipe, const std::vector<std::string>& types, const std::vector<Value>& values);
std::vector<Value> parseDataPackage(const Frame& f, const Recipe& recipe);

// The controller's side (the emulator): requests parsed, answers encoded.
uint16_t parseProtocolRequest(const Frame& f);
struct OutputsRequest {
  double frequency = 0;
  std::vector<std::string> names;
};
OutputsRequest parseSetupOutputsRequest(const Frame& f);
std::vector<std::string> parseSetupInputsRequest(const Frame& f);
std::string acceptedAnswer(Type type, bool accepted);
std::string urcontrolVersionAnswer(const ControllerVersion& v);
std::string setupAnswer(Type type, const Recipe& r);
std::string textMessage(const Text& t);

}  // namespace robot::rtde
