#include "robot/robotiq_protocol.h"

#include <algorithm>
#include <cctype>

namespace robot::robotiq {
namespace {

int maxValue(const std::string& var) {
  if (var == "ACT" || var == "GTO" || var == "ATR" || var == "ARD") return 1;
  if (var == "POS" || var == "SPE" || var == "FOR") return 255;
  return -1;
}

bool readable(const std::string& var) {
  static const char* names[] = {"STA", "OBJ", "PRE", "POS", "FLT", "ACT", "GTO", "SPE", "FOR"};
  return std::find(std::begin(names), std::end(names), var) != std::end(names);
}

}  // namespace

std::string setCommand(const std::vector<std::pair<std::string, int>>& vars) {
  if (vars.empty()) throw std::invalid_argument("Robotiq SET: no variables");
  std::string s = "SET";
  for (const auto& [var, value] : vars) {
    const int hi = maxValue(var);
    if (hi < 0) throw std::invalid_argument("Robotiq SET: '" + var + "' is not writable");
    if (value < 0 || value > hi)
      throw std::invalid_argument("Robotiq SET: " + var + " " + std::to_string(value) + " is outside 0.." + std::to_string(hi));
    s += " " + var + " " + std::to_string(value);
  }
  return s + "\n";
}

std::string getCommand(const std::string& var) {
  if (!readable(var)) throw std::invalid_argument("Robotiq GET: '" + var + "' is not readable");
  return "GET " + var + "\n";
}

Reply parseReply(const std::string& line, const std::string& expected_var) {
  Reply r;
  if (line == "ack") return r;
  if (line == "?") {
    r.kind = Reply::Kind::Unreadable;
    return r;
  }
  const size_t sp = line.find(' ');
  auto bad = [&](const std::string& why) {
    return ProtocolError("Robotiq reply '" + line.substr(0, 64) + "': " + why);
  };
  if (sp == std::string::npos || sp == 0) throw bad("expected 'ack', '?' or 'VAR value'");
  r.kind = Reply::Kind::Value;
  r.var = line.substr(0, sp);
  if (!readable(r.var)) throw bad("unknown variable");
  if (!expected_var.empty() && r.var != expected_var) throw bad("expected " + expected_var);
  const std::string num = line.substr(sp + 1);
  if (num.empty() || num.size() > 3 || !std::all_of(num.begin(), num.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
    throw bad("the value is not a number 0..255");
  r.value = std::stoi(num);
  if (r.value > 255) throw bad("the value is not a number 0..255");
  return r;
}

void LineReader::feed(const std::string& bytes) { buffer_ += bytes; }

bool LineReader::next(std::string& line) {
  const size_t lf = buffer_.find('\n');
  if (lf == std::string::npos) {
    if (buffer_.size() > max_line) throw ProtocolError("Robotiq stream: a line longer than 256 bytes");
    return false;
  }
  if (lf > max_line) throw ProtocolError("Robotiq stream: a line longer than 256 bytes");
  line = buffer_.substr(0, lf);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  buffer_.erase(0, lf + 1);
  return true;
}

}  // namespace robot::robotiq
