#include "robot/rtde_protocol.h"

#include <cstring>

namespace robot::rtde {
namespace {

// Reads big-endian numbers from a payload; running past its end is a ProtocolError.
struct Reader {
  const std::string& data;
  size_t pos = 0;
  const char* what;
  template <typename T>
  T get() {
    if (pos + sizeof(T) > data.size())
      throw ProtocolError(std::string("RTDE ") + what + ": truncated at byte " + std::to_string(pos) +
                          " (" + std::to_string(data.size()) + " in the payload)");
    const T v = getBig<T>(data, pos);
    pos += sizeof(T);
    return v;
  }
  std::string rest() {
    std::string r = data.substr(pos);
    pos = data.size();
    return r;
  }
  std::string bytes(size_t n) {
    if (pos + n > data.size()) throw ProtocolError(std::string("RTDE ") + what + ": truncated string");
    std::string r = data.substr(pos, n);
    pos += n;
    return r;
  }
};

// Six big-endian integers of a VECTOR6INT32 / VECTOR6UINT32 value (else `bad()` is thrown).
template <typename T, typename Bad>
void putVector6(std::string& out, const Value& v, const Bad& bad) {
  if (!std::holds_alternative<std::vector<T>>(v) || std::get<std::vector<T>>(v).size() != 6) throw bad();
  for (T x : std::get<std::vector<T>>(v)) putBig(out, x);
}

std::string joinNames(const std::vector<std::string>& names) {
  if (names.empty()) throw std::invalid_argument("RTDE setup: no variable names");
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty() || names[i].find(',') != std::string::npos)
      throw std::invalid_argument("RTDE setup: bad variable name '" + names[i] + "'");
    s += (i ? "," : "") + names[i];
  }
  return s;
}

void expectType(const Frame& f, Type t, const char* what) {
  if (f.type != static_cast<uint8_t>(t))
    throw ProtocolError(std::string("RTDE ") + what + ": expected a frame of type " +
                        std::to_string(static_cast<int>(t)) + ", got " + std::to_string(f.type));
}

}  // namespace

std::string encode(Type type, const std::string& payload) {
  if (payload.size() + 3 > 65535) throw std::invalid_argument("RTDE frame: payload too large");
  std::string out;
  putBig<uint16_t>(out, static_cast<uint16_t>(payload.size() + 3));
  out.push_back(static_cast<char>(type));
  return out + payload;
}

bool FrameReader::next(Frame& out) {
  if (buffer_.size() < 3) return false;
  const uint16_t size = static_cast<uint16_t>((static_cast<uint8_t>(buffer_[0]) << 8) | static_cast<uint8_t>(buffer_[1]));
  if (size < 3) throw ProtocolError("RTDE stream: frame size " + std::to_string(size) + " is below the 3-byte header");
  if (buffer_.size() < size) return false;
  out.type = static_cast<uint8_t>(buffer_[2]);
  out.payload = buffer_.substr(3, size - 3);
  buffer_.erase(0, size);
  return true;
}

std::string requestProtocolVersion(uint16_t version) {
  std::string p;
  putBig<uint16_t>(p, version);
  return encode(Type::RequestProtocolVersion, p);
}
std::string getUrcontrolVersion() { return encode(Type::GetUrcontrolVersion); }
std::string setupOutputs(double frequency, const std::vector<std::string>& names) {
  if (!(frequency > 0 && frequency <= 500)) throw std::invalid_argument("RTDE outputs: frequency must be in (0, 500] Hz");
  std::string p;
  putBig<double>(p, frequency);
  return encode(Type::SetupOutputs, p + joinNames(names));
}
std::string setupInputs(const std::vector<std::string>& names) { return encode(Type::SetupInputs, joinNames(names)); }
std::string start() { return encode(Type::Start); }
std::string pause() { return encode(Type::Pause); }

bool parseAccepted(const Frame& f, Type expected) {
  expectType(f, expected, "answer");
  Reader r{f.payload, 0, "answer"};
  const uint8_t v = r.get<uint8_t>();
  if (r.pos != f.payload.size()) throw ProtocolError("RTDE answer: trailing bytes");
  return v != 0;
}

ControllerVersion parseUrcontrolVersion(const Frame& f) {
  expectType(f, Type::GetUrcontrolVersion, "controller version");
  Reader r{f.payload, 0, "controller version"};
  ControllerVersion v;
  v.major = r.get<uint32_t>();
  v.minor = r.get<uint32_t>();
  v.bugfix = r.get<uint32_t>();
  v.build = r.get<uint32_t>();
  return v;
}

int Recipe::firstRefused() const {
  for (size_t i = 0; i < types.size(); ++i)
    if (types[i] == "NOT_FOUND" || types[i] == "IN_USE") return static_cast<int>(i);
  return -1;
}

Recipe parseSetupAnswer(const Frame& f, Type expected) {
  expectType(f, expected, "setup answer");
  Reader r{f.payload, 0, "setup answer"};
  Recipe rec;
  rec.id = r.get<uint8_t>();
  const std::string list = r.rest();
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = list.find(',', start);
    const std::string t = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (t.empty()) throw ProtocolError("RTDE setup answer: an empty type in '" + list + "'");
    if (t != "NOT_FOUND" && t != "IN_USE") typeSize(t);  // validates
    rec.types.push_back(t);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return rec;
}

Text parseText(const Frame& f) {
  expectType(f, Type::TextMessage, "text message");
  Reader r{f.payload, 0, "text message"};
  Text t;
  t.message = r.bytes(r.get<uint8_t>());
  t.source = r.bytes(r.get<uint8_t>());
  t.level = r.get<uint8_t>();
  if (t.level > 3) throw ProtocolError("RTDE text message: level " + std::to_string(t.level) + " is not 0..3");
  return t;
}

namespace {
std::vector<std::string> splitNames(const std::string& list, const char* what) {
  std::vector<std::string> names;
  size_t start = 0;
  for (;;) {
    const size_t comma = list.find(',', start);
    const std::string n = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (n.empty()) throw ProtocolError(std::string("RTDE ") + what + ": an empty variable name in '" + list + "'");
    names.push_back(n);
    if (comma == std::string::npos) return names;
    start = comma + 1;
  }
}
}  // namespace

uint16_t parseProtocolRequest(const Frame& f) {
  expectType(f, Type::RequestProtocolVersion, "protocol request");
  Reader r{f.payload, 0, "protocol request"};
  const uint16_t v = r.get<uint16_t>();
  if (r.pos != f.payload.size()) throw ProtocolError("RTDE protocol request: trailing bytes");
  return v;
}

OutputsRequest parseSetupOutputsRequest(const Frame& f) {
  expectType(f, Type::SetupOutputs, "outputs setup");
  Reader r{f.payload, 0, "outputs setup"};
  OutputsRequest o;
  o.frequency = r.get<double>();
  o.names = splitNames(r.rest(), "outputs setup");
  return o;
}

std::vector<std::string> parseSetupInputsRequest(const Frame& f) {
  expectType(f, Type::SetupInputs, "inputs setup");
  return splitNames(f.payload, "inputs setup");
}

std::string acceptedAnswer(Type type, bool accepted) { return encode(type, std::string(1, accepted ? 1 : 0)); }

std::string urcontrolVersionAnswer(const ControllerVersion& v) {
  std::string p;
  for (uint32_t x : {v.major, v.minor, v.bugfix, v.build}) putBig<uint32_t>(p, x);
  return encode(Type::GetUrcontrolVersion, p);
}

std::string setupAnswer(Type type, const Recipe& r) {
  std::string p(1, static_cast<char>(r.id));
  for (size_t i = 0; i < r.types.size(); ++i) p += (i ? "," : "") + r.types[i];
  return encode(type, p);
}

std::string textMessage(const Text& t) {
  if (t.message.size() > 255 || t.source.size() > 255) throw std::invalid_argument("RTDE text: longer than 255 bytes");
  std::string p;
  p.push_back(static_cast<char>(t.message.size()));
  p += t.message;
  p.push_back(static_cast<char>(t.source.size()));
  p += t.source;
  p.push_back(static_cast<char>(t.level));
  return encode(Type::TextMessage, p);
}

size_t typeSize(const std::string& t) {
  if (t == "BOOL" || t == "UINT8") return 1;
  if (t == "UINT32" || t == "INT32") return 4;
  if (t == "UINT64" || t == "DOUBLE") return 8;
  if (t == "VECTOR3D") return 24;
  if (t == "VECTOR6D") return 48;
  if (t == "VECTOR6INT32" || t == "VECTOR6UINT32") return 24;
  throw ProtocolError("RTDE: unknown type '" + t + "'");
}

std::string dataPackage(uint8_t recipe, const std::vector<std::string>& types, const std::vector<Value>& values) {
  if (types.size() != values.size()) throw std::invalid_argument("RTDE data: one value per recipe type");
  std::string p;
  p.push_back(static_cast<char>(recipe));
  for (size_t i = 0; i < types.size(); ++i) {
    const std::string& t = types[i];
    const Value& v = values[i];
    auto bad = [&] { return std::invalid_argument("RTDE data: value " + std::to_string(i) + " does not fit " + t); };
    if (t == "BOOL") {
      if (!std::holds_alternative<bool>(v)) throw bad();
      p.push_back(std::get<bool>(v) ? 1 : 0);
    } else if (t == "UINT8") {
      if (!std::holds_alternative<uint8_t>(v)) throw bad();
      p.push_back(static_cast<char>(std::get<uint8_t>(v)));
    } else if (t == "UINT32") {
      if (!std::holds_alternative<uint32_t>(v)) throw bad();
      putBig(p, std::get<uint32_t>(v));
    } else if (t == "INT32") {
      if (!std::holds_alternative<int32_t>(v)) throw bad();
      putBig(p, std::get<int32_t>(v));
    } else if (t == "UINT64") {
      if (!std::holds_alternative<uint64_t>(v)) throw bad();
      putBig(p, std::get<uint64_t>(v));
    } else if (t == "DOUBLE") {
      if (!std::holds_alternative<double>(v)) throw bad();
      putBig(p, std::get<double>(v));
    } else if (t == "VECTOR3D" || t == "VECTOR6D") {
      const size_t n = t == "VECTOR3D" ? 3 : 6;
      if (!std::holds_alternative<std::vector<double>>(v) || std::get<std::vector<double>>(v).size() != n) throw bad();
      for (double x : std::get<std::vector<double>>(v)) putBig(p, x);
    } else if (t == "VECTOR6INT32") {
      putVector6<int32_t>(p, v, bad);
    } else if (t == "VECTOR6UINT32") {
      putVector6<uint32_t>(p, v, bad);
    } else {
      typeSize(t);  // throws for an unknown type
      throw bad();
    }
  }
  return encode(Type::DataPackage, p);
}

std::vector<Value> parseDataPackage(const Frame& f, const Recipe& recipe) {
  expectType(f, Type::DataPackage, "data package");
  Reader r{f.payload, 0, "data package"};
  const uint8_t id = r.get<uint8_t>();
  if (id != recipe.id)
    throw ProtocolError("RTDE data package: recipe " + std::to_string(id) + ", expected " + std::to_string(recipe.id));
  std::vector<Value> out;
  for (const std::string& t : recipe.types) {
    if (t == "BOOL") out.emplace_back(r.get<uint8_t>() != 0);
    else if (t == "UINT8") out.emplace_back(r.get<uint8_t>());
    else if (t == "UINT32") out.emplace_back(r.get<uint32_t>());
    else if (t == "INT32") out.emplace_back(r.get<int32_t>());
    else if (t == "UINT64") out.emplace_back(r.get<uint64_t>());
    else if (t == "DOUBLE") out.emplace_back(r.get<double>());
    else if (t == "VECTOR3D" || t == "VECTOR6D") {
      std::vector<double> v(t == "VECTOR3D" ? 3 : 6);
      for (double& x : v) x = r.get<double>();
      out.emplace_back(std::move(v));
    } else if (t == "VECTOR6INT32") {
      std::vector<int32_t> v(6);
      for (int32_t& x : v) x = r.get<int32_t>();
      out.emplace_back(std::move(v));
    } else if (t == "VECTOR6UINT32") {
      std::vector<uint32_t> v(6);
      for (uint32_t& x : v) x = r.get<uint32_t>();
      out.emplace_back(std::move(v));
    } else {
      throw ProtocolError("RTDE data package: the recipe has the unusable type '" + t + "'");
    }
  }
  if (r.pos != f.payload.size())
    throw ProtocolError("RTDE data package: " + std::to_string(f.payload.size() - r.pos) + " bytes past the recipe");
  return out;
}

}  // namespace robot::rtde
