#include "robot/robotiq_protocol.h"

#include <gtest/gtest.h>

#include <random>

namespace robot::robotiq {
namespace {

TEST(Robotiq, CommandsAreTheDocumentedLines) {
  EXPECT_EQ(setCommand({{"POS", 255}, {"SPE", 255}, {"FOR", 150}, {"GTO", 1}}), "SET POS 255 SPE 255 FOR 150 GTO 1\n");
  EXPECT_EQ(setCommand({{"ACT", 0}, {"ATR", 0}}), "SET ACT 0 ATR 0\n");
  EXPECT_EQ(getCommand("STA"), "GET STA\n");
  EXPECT_THROW(setCommand({{"POS", 256}}), std::invalid_argument);
  EXPECT_THROW(setCommand({{"GTO", 2}}), std::invalid_argument);
  EXPECT_THROW(setCommand({{"OBJ", 1}}), std::invalid_argument);  // read-only
  EXPECT_THROW(setCommand({}), std::invalid_argument);
  EXPECT_THROW(getCommand("XYZ"), std::invalid_argument);
}

TEST(Robotiq, RepliesParse) {
  EXPECT_EQ(parseReply("ack").kind, Reply::Kind::Ack);
  EXPECT_EQ(parseReply("?").kind, Reply::Kind::Unreadable);
  const Reply r = parseReply("STA 3", "STA");
  EXPECT_EQ(r.kind, Reply::Kind::Value);
  EXPECT_EQ(r.value, 3);
  EXPECT_EQ(static_cast<ObjectStatus>(parseReply("OBJ 2", "OBJ").value), ObjectStatus::Held);
  EXPECT_THROW(parseReply("STA 3", "OBJ"), ProtocolError);
  EXPECT_THROW(parseReply("POS 300"), ProtocolError);
  EXPECT_THROW(parseReply("POS -1"), ProtocolError);
  EXPECT_THROW(parseReply("nak"), ProtocolError);
}

TEST(Robotiq, LinesSplitAcrossReadsAndMalformedRepliesGiveClearErrors) {
  LineReader lr;
  for (char c : std::string("ack\r\nSTA 3\nOBJ 1\n")) lr.feed(std::string(1, c));
  std::string line;
  std::vector<std::string> got;
  while (lr.next(line)) got.push_back(line);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0], "ack");
  EXPECT_EQ(got[2], "OBJ 1");
  LineReader flood;
  flood.feed(std::string(300, 'A'));
  EXPECT_THROW(flood.next(line), ProtocolError);
  // Hundreds of corrupted replies: each is a reply or a ProtocolError quoting it.
  const std::vector<std::string> good = {"ack", "?", "STA 3", "OBJ 2", "PRE 255", "FLT 0"};
  std::mt19937 rng(3);
  int errors = 0;
  for (int k = 0; k < 500; ++k) {
    std::string s = good[k % good.size()];
    for (int m = 0; m <= k % 3; ++m) {
      const size_t at = rng() % (s.size() + 1);
      if (rng() % 2) s.insert(at, 1, static_cast<char>(rng() % 128));
      else if (!s.empty()) s.erase(std::min(at, s.size() - 1), 1);
    }
    try {
      parseReply(s);
    } catch (const ProtocolError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("Robotiq reply", 0), 0u) << e.what();
      ++errors;
    }
  }
  EXPECT_GT(errors, 200);
}

}  // namespace
}  // namespace robot::robotiq
