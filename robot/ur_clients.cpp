#include "robot/ur_clients.h"

#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace robot {
namespace {

using Clock = std::chrono::steady_clock;

template <typename TimePoint>
double left(TimePoint deadline) {
  return std::max(0.0, std::chrono::duration<double>(deadline - Clock::now()).count());
}

using rtde::getBig;

}  // namespace

// --- RTDE ---------------------------------------------------------------------------------

const std::vector<std::string>& RtdeClient::outputNames() {
  static const std::vector<std::string> n = {"timestamp",  "actual_TCP_pose", "actual_q",
                                             "robot_mode", "safety_mode",     "runtime_state",
                                             "safety_status_bits"};
  return n;
}

rtde::Frame RtdeClient::await(rtde::Type type) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(cfg_.timeout_s);
  for (;;) {
    rtde::Frame f;
    while (reader_.next(f)) {
      if (f.type == static_cast<uint8_t>(type)) return f;
      if (f.type == static_cast<uint8_t>(rtde::Type::TextMessage)) {
        messages_.push_back(rtde::parseText(f));
        continue;
      }
      if (f.type == static_cast<uint8_t>(rtde::Type::DataPackage)) continue;  // a stale package
      throw rtde::ProtocolError("RTDE " + conn_.peer() + ": expected a frame of type " +
                                std::to_string(static_cast<int>(type)) + ", got " + std::to_string(f.type));
    }
    reader_.feed(conn_.receive(left(deadline)));
  }
}

void RtdeClient::connect() {
  conn_ = tcp::Connection::connect(cfg_.host, cfg_.port, cfg_.timeout_s);
  reader_ = rtde::FrameReader();
  conn_.send(rtde::requestProtocolVersion(2), cfg_.timeout_s);
  if (!rtde::parseAccepted(await(rtde::Type::RequestProtocolVersion), rtde::Type::RequestProtocolVersion))
    throw rtde::ProtocolError("RTDE " + conn_.peer() + ": the controller refused protocol version 2");
  conn_.send(rtde::getUrcontrolVersion(), cfg_.timeout_s);
  version_ = rtde::parseUrcontrolVersion(await(rtde::Type::GetUrcontrolVersion));
  conn_.send(rtde::setupOutputs(cfg_.frequency, outputNames()), cfg_.timeout_s);
  recipe_ = rtde::parseSetupAnswer(await(rtde::Type::SetupOutputs), rtde::Type::SetupOutputs);
  if (recipe_.types.size() != outputNames().size())
    throw rtde::ProtocolError("RTDE " + conn_.peer() + ": the recipe has " + std::to_string(recipe_.types.size()) +
                              " types for " + std::to_string(outputNames().size()) + " outputs");
  const int bad = recipe_.firstRefused();
  if (bad >= 0)
    throw rtde::ProtocolError("RTDE " + conn_.peer() + ": output '" + outputNames()[bad] + "' refused (" +
                              recipe_.types[bad] + ")");
  conn_.send(rtde::start(), cfg_.timeout_s);
  if (!rtde::parseAccepted(await(rtde::Type::Start), rtde::Type::Start))
    throw rtde::ProtocolError("RTDE " + conn_.peer() + ": the controller refused to start streaming");
}

RobotState RtdeClient::decode(const rtde::Frame& f) const {
  const std::vector<rtde::Value> v = rtde::parseDataPackage(f, recipe_);
  RobotState s;
  s.timestamp = std::get<double>(v[0]);
  const auto& p = std::get<std::vector<double>>(v[1]);
  const auto& q = std::get<std::vector<double>>(v[2]);
  for (int i = 0; i < 6; ++i) s.tcp_pose[i] = p[i], s.q[i] = q[i];
  s.robot_mode = std::get<int32_t>(v[3]);
  s.safety_mode = std::get<int32_t>(v[4]);
  s.runtime_state = std::get<uint32_t>(v[5]);
  s.safety_status_bits = std::get<uint32_t>(v[6]);
  return s;
}

RobotState RtdeClient::read() {
  if (!conn_.open()) throw tcp::SocketError("RTDE: not connected");
  const rtde::Frame f = await(rtde::Type::DataPackage);
  return decode(f);
}

RobotState RtdeClient::latest() {
  if (!conn_.open()) throw tcp::SocketError("RTDE: not connected");
  // Everything that has arrived, then the last complete package of it.
  for (;;) {
    const std::string more = conn_.poll(0);
    if (more.empty()) break;
    reader_.feed(more);
  }
  rtde::Frame f, last;
  bool have = false;
  while (reader_.next(f)) {
    if (f.type == static_cast<uint8_t>(rtde::Type::DataPackage)) last = f, have = true;
    else if (f.type == static_cast<uint8_t>(rtde::Type::TextMessage)) messages_.push_back(rtde::parseText(f));
  }
  return have ? decode(last) : read();
}

void RtdeClient::reconnect() {
  close();
  connect();
}

void RtdeClient::close() { conn_.close(); }

// --- dashboard ----------------------------------------------------------------------------

void DashboardClient::connect() {
  conn_ = tcp::Connection::connect(host_, port_, timeout_);
  buffer_.clear();
  const std::string greeting = command("");
  if (greeting.find("Universal Robots Dashboard Server") == std::string::npos)
    throw std::runtime_error("dashboard " + conn_.peer() + ": unexpected greeting '" + greeting + "'");
}

std::string DashboardClient::command(const std::string& line) {
  if (!conn_.open()) throw tcp::SocketError("dashboard: not connected");
  if (!line.empty()) conn_.send(line + "\n", timeout_);
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_);
  for (;;) {
    const size_t nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      std::string a = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      if (!a.empty() && a.back() == '\r') a.pop_back();
      return a;
    }
    if (buffer_.size() > 4096) throw std::runtime_error("dashboard " + conn_.peer() + ": an answer without a line end");
    buffer_ += conn_.receive(left(deadline));
  }
}

namespace {
void expectPrefix(const std::string& answer, const std::string& want, const std::string& cmd) {
  if (answer.rfind(want, 0) != 0)
    throw std::runtime_error("dashboard '" + cmd + "': expected '" + want + "', got '" + answer + "'");
}
std::string after(const std::string& answer, const std::string& prefix) {
  expectPrefix(answer, prefix, prefix);
  std::string s = answer.substr(prefix.size());
  while (!s.empty() && s.front() == ' ') s.erase(0, 1);
  return s;
}
}  // namespace

void DashboardClient::powerOn() { expectPrefix(command("power on"), "Powering on", "power on"); }
void DashboardClient::brakeRelease() { expectPrefix(command("brake release"), "Brake releasing", "brake release"); }
std::string DashboardClient::robotMode() { return after(command("robotmode"), "Robotmode:"); }
std::string DashboardClient::safetyStatus() { return after(command("safetystatus"), "Safetystatus:"); }

void DashboardClient::unlockProtectiveStop(bool operator_confirmed) {
  if (!operator_confirmed)
    throw std::logic_error("unlock protective stop: needs an explicit operator confirmation; nothing was sent");
  expectPrefix(command("unlock protective stop"), "Protective stop releasing", "unlock protective stop");
}

// --- URScript ---------------------------------------------------------------------------------

void ScriptClient::connect() {
  conn_ = tcp::Connection::connect(host_, port_, timeout_);
  buffer_.clear();
}

void ScriptClient::send(const std::string& program) {
  if (!conn_.open()) throw tcp::SocketError("URScript: not connected");
  drain();
  conn_.send(program, timeout_);
}

std::vector<std::string> ScriptClient::drain(double wait_s) {
  std::vector<std::string> texts;
  std::string more = conn_.poll(wait_s);
  while (!more.empty()) {
    buffer_ += more;
    more = conn_.poll(0);
  }
  while (buffer_.size() >= 5) {
    const int32_t len = getBig<int32_t>(buffer_, 0);
    if (len < 5 || len > (1 << 20))
      throw std::runtime_error("URScript " + conn_.peer() + ": a frame of length " + std::to_string(len));
    if (buffer_.size() < static_cast<size_t>(len)) break;
    const uint8_t type = static_cast<uint8_t>(buffer_[4]);
    if (type == 20 && len >= 15) {
      const uint8_t kind = static_cast<uint8_t>(buffer_[14]);
      const size_t body = kind == 10 ? 23 : 15;  // a runtime exception has line and column first
      if (kind == 0 || kind == 10) texts.push_back(buffer_.substr(std::min<size_t>(body, len), len - std::min<size_t>(body, len)));
    }
    buffer_.erase(0, static_cast<size_t>(len));
  }
  return texts;
}

// --- gripper ----------------------------------------------------------------------------------

void GripperClient::connect() {
  conn_ = tcp::Connection::connect(host_, port_, timeout_);
  lines_ = robotiq::LineReader();
}

robotiq::Reply GripperClient::exchange(const std::string& line, const std::string& var) {
  if (!conn_.open()) throw tcp::SocketError("gripper: not connected");
  conn_.send(line, timeout_);
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_);
  std::string reply;
  while (!lines_.next(reply)) lines_.feed(conn_.receive(left(deadline)));
  const robotiq::Reply r = robotiq::parseReply(reply, var);
  if (r.kind == robotiq::Reply::Kind::Unreadable)
    throw GripperFault("gripper " + conn_.peer() + ": '" + line.substr(0, line.size() - 1) + "' answered '?'");
  return r;
}

int GripperClient::get(const std::string& var) {
  const robotiq::Reply r = exchange(robotiq::getCommand(var), var);
  if (r.kind != robotiq::Reply::Kind::Value)
    throw robotiq::ProtocolError("gripper: GET " + var + " answered without a value");
  return r.value;
}

void GripperClient::activate(double timeout_s) {
  auto until = [&](const std::string& var, int want) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (get(var) != want) {
      if (Clock::now() > deadline)
        throw tcp::Timeout("gripper: " + var + " did not reach " + std::to_string(want) + " in " + std::to_string(timeout_s) + " s");
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  };
  exchange(robotiq::setCommand({{"ACT", 0}, {"ATR", 0}}), "");
  until("ACT", 0);
  until("STA", 0);
  exchange(robotiq::setCommand({{"ACT", 1}}), "");
  until("STA", 3);
  if (const int f = get("FLT")) throw GripperFault("gripper: fault " + std::to_string(f) + " after activation");
}

robotiq::ObjectStatus GripperClient::move(int position, int speed, int force, double timeout_s) {
  exchange(robotiq::setCommand({{"POS", position}, {"SPE", speed}, {"FOR", force}, {"GTO", 1}}), "");
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (get("PRE") != position) {
    if (Clock::now() > deadline) throw tcp::Timeout("gripper: PRE did not echo " + std::to_string(position));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (;;) {
    const int obj = get("OBJ");
    if (obj != 0) {
      if (const int f = get("FLT")) throw GripperFault("gripper: fault " + std::to_string(f));
      return static_cast<robotiq::ObjectStatus>(obj);
    }
    if (Clock::now() > deadline) throw tcp::Timeout("gripper: the fingers did not stop in " + std::to_string(timeout_s) + " s");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace robot
