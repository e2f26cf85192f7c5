#include "robot/rtde_protocol.h"

#include <gtest/gtest.h>

#include <random>

namespace robot::rtde {
namespace {

std::string hex(const std::string& s) {
  static const char* d = "0123456789abcdef";
  std::string out;
  for (unsigned char c : s) out += std::string{d[c >> 4], d[c & 15], ' '};
  if (!out.empty()) out.pop_back();
  return out;
}

Frame one(const std::string& bytes) {
  FrameReader r;
  r.feed(bytes);
  Frame f;
  EXPECT_TRUE(r.next(f));
  EXPECT_EQ(r.buffered(), 0u);
  return f;
}

TEST(Rtde, RequestsAreByteExactAsDocumented) {
  EXPECT_EQ(hex(requestProtocolVersion(2)), "00 05 56 00 02");
  EXPECT_EQ(hex(getUrcontrolVersion()), "00 03 76");
  EXPECT_EQ(hex(start()), "00 03 53");
  EXPECT_EQ(hex(pause()), "00 03 50");
  // 'O', double 125.0 (40 5f 40 00 ...), then the names.
  const std::string o = setupOutputs(125.0, {"actual_q", "robot_mode"});
  EXPECT_EQ(hex(o.substr(0, 11)), "00 1e 4f 40 5f 40 00 00 00 00 00");
  EXPECT_EQ(o.substr(11), "actual_q,robot_mode");
  EXPECT_EQ(o.size(), 30u);
  EXPECT_THROW(setupOutputs(0.0, {"actual_q"}), std::invalid_argument);
  EXPECT_THROW(setupInputs({"a,b"}), std::invalid_argument);
}

TEST(Rtde, AnswersParse) {
  EXPECT_TRUE(parseAccepted(one(std::string("\x00\x04\x56\x01", 4)), Type::RequestProtocolVersion));
  EXPECT_FALSE(parseAccepted(one(std::string("\x00\x04\x53\x00", 4)), Type::Start));
  EXPECT_THROW(parseAccepted(one(std::string("\x00\x04\x53\x01", 4)), Type::Pause), ProtocolError);
  const ControllerVersion v = parseUrcontrolVersion(one(encode(Type::GetUrcontrolVersion,
      std::string("\x00\x00\x00\x05\x00\x00\x00\x0b\x00\x00\x00\x01\x00\x00\x27\x10", 16))));
  EXPECT_EQ(v.major, 5u);
  EXPECT_EQ(v.minor, 11u);
  EXPECT_EQ(v.bugfix, 1u);
  EXPECT_EQ(v.build, 10000u);
  const Recipe r = parseSetupAnswer(one(encode(Type::SetupOutputs, std::string("\x01", 1) + "VECTOR6D,INT32,NOT_FOUND")),
                                    Type::SetupOutputs);
  EXPECT_EQ(r.id, 1);
  ASSERT_EQ(r.types.size(), 3u);
  EXPECT_EQ(r.firstRefused(), 2);
  EXPECT_THROW(parseSetupAnswer(one(encode(Type::SetupOutputs, std::string("\x01", 1) + "DOUBLE,QUATERNION")), Type::SetupOutputs),
               ProtocolError);
  const Text t = parseText(one(encode(Type::TextMessage, std::string("\x05", 1) + "hello" + std::string("\x04", 1) + "RTDE" + std::string("\x03", 1))));
  EXPECT_EQ(t.message, "hello");
  EXPECT_EQ(t.source, "RTDE");
  EXPECT_EQ(t.level, 3);
}

TEST(Rtde, DataPackagesRoundTripInRecipeOrder) {
  Recipe r;
  r.id = 3;
  r.types = {"VECTOR6D", "INT32", "UINT32", "UINT64", "BOOL", "DOUBLE", "VECTOR6INT32", "UINT8"};
  const std::vector<Value> values = {std::vector<double>{0.5, -0.1, 0.2, 3.14, 0.0, -1.5},
                                     int32_t{7}, uint32_t{0x80000001u}, uint64_t{1234567890123ULL}, true,
                                     0.008, std::vector<int32_t>{1, -2, 3, -4, 5, -6}, uint8_t{200}};
  const std::string bytes = dataPackage(3, r.types, values);
  EXPECT_EQ(bytes.size(), 3u + 1 + 48 + 4 + 4 + 8 + 1 + 8 + 24 + 1);
  const auto back = parseDataPackage(one(bytes), r);
  ASSERT_EQ(back.size(), values.size());
  for (size_t i = 0; i < values.size(); ++i) EXPECT_TRUE(back[i] == values[i]) << "value " << i;
  Recipe other = r;
  other.id = 4;
  EXPECT_THROW(parseDataPackage(one(bytes), other), ProtocolError);
  EXPECT_THROW(dataPackage(3, {"INT32"}, {0.5}), std::invalid_argument);
}

TEST(Rtde, FramesSplitAcrossReadsAreReassembled) {
  const std::string stream = start() + dataPackage(1, {"DOUBLE"}, {2.5}) + pause();
  FrameReader r;
  std::vector<Frame> got;
  for (char c : stream) {
    r.feed(std::string(1, c));
    Frame f;
    while (r.next(f)) got.push_back(f);
  }
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].type, static_cast<uint8_t>(Type::Start));
  EXPECT_EQ(got[1].payload.size(), 9u);
  EXPECT_EQ(got[2].type, static_cast<uint8_t>(Type::Pause));
  FrameReader bad;
  bad.feed(std::string("\x00\x02\x55", 3));
  Frame f;
  EXPECT_THROW(bad.next(f), ProtocolError);
}

// Hundreds of truncated and corrupted frames: each parse ends in a ProtocolError or a value,
// never a crash or a hang.
TEST(Rtde, MalformedFramesGiveClearErrors) {
  Recipe r;
  r.id = 1;
  r.types = {"VECTOR6D", "INT32", "UINT32", "DOUBLE"};
  const std::vector<std::string> good = {
      dataPackage(1, r.types, {std::vector<double>(6, 0.25), int32_t{3}, uint32_t{4}, 1.0}),
      encode(Type::SetupOutputs, std::string("\x01", 1) + "VECTOR6D,INT32,UINT32,DOUBLE"),
      encode(Type::TextMessage, std::string("\x02", 1) + "hi" + std::string("\x01", 1) + "x" + std::string("\x02", 1)),
      encode(Type::GetUrcontrolVersion, std::string(16, '\x01')), std::string("\x00\x04\x56\x01", 4)};
  std::mt19937 rng(7);
  int errors = 0, parsed = 0;
  for (int k = 0; k < 600; ++k) {
    std::string b = good[k % good.size()];
    if (k % 3 == 0) {
      b = b.substr(0, rng() % b.size());  // truncated payload, header patched to match
      if (b.size() >= 3) b[0] = static_cast<char>(b.size() >> 8), b[1] = static_cast<char>(b.size() & 255);
    } else {
      for (int m = 0; m < 1 + k % 4; ++m) b[3 + rng() % (b.size() - 3 > 0 ? b.size() - 3 : 1)] = static_cast<char>(rng());
    }
    try {
      FrameReader fr;
      fr.feed(b);
      Frame f;
      if (!fr.next(f)) {
        ++errors;  // incomplete: the reader waits for more bytes
        continue;
      }
      switch (static_cast<Type>(f.type)) {
        case Type::DataPackage: parseDataPackage(f, r); break;
        case Type::SetupOutputs: parseSetupAnswer(f, Type::SetupOutputs); break;
        case Type::TextMessage: parseText(f); break;
        case Type::GetUrcontrolVersion: parseUrcontrolVersion(f); break;
        default: parseAccepted(f, Type::RequestProtocolVersion);
      }
      ++parsed;
    } catch (const ProtocolError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("RTDE", 0), 0u) << e.what();
      ++errors;
    }
  }
  EXPECT_GT(errors, 150);
  EXPECT_EQ(errors + parsed, 600);
}

}  // namespace
}  // namespace robot::rtde
