#include "nets/push_data.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace nets {
namespace {

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("moretree_" + name)).string();
}

std::vector<PushRecord> sample(int size) {
  std::vector<PushRecord> rs(3);
  for (int k = 0; k < 3; ++k) {
    PushRecord& r = rs[k];
    r.row = 10 + k, r.col = 200 - k, r.angle = 0.5f * k, r.object = k;
    r.kind = static_cast<PushRecord::Kind>(k);
    r.depth = k, r.q = 0.25f * k, r.q_max = 1.2f, r.visits = 7 * k;
    r.state_hash = 0x123456789abcdefULL + k, r.scene = 4, r.target = k;
    r.mask.assign(size * size, 0);
    for (int i = 0; i < size * size; i += 3 + k) r.mask[i] = static_cast<uint8_t>(1 + (i % 5));
  }
  return rs;
}

TEST(PushData, RoundTripIsExact) {
  const std::string p = tempPath("roundtrip.shard");
  const auto rs = sample(32);
  writePushShard(p, 32, rs);
  int size = 0;
  const auto back = readPushShard(p, &size);
  EXPECT_EQ(size, 32);
  ASSERT_EQ(back.size(), rs.size());
  for (size_t k = 0; k < rs.size(); ++k) {
    EXPECT_EQ(back[k].row, rs[k].row);
    EXPECT_EQ(back[k].col, rs[k].col);
    EXPECT_EQ(back[k].angle, rs[k].angle);
    EXPECT_EQ(back[k].object, rs[k].object);
    EXPECT_EQ(back[k].kind, rs[k].kind);
    EXPECT_EQ(back[k].depth, rs[k].depth);
    EXPECT_EQ(back[k].q, rs[k].q);
    EXPECT_EQ(back[k].q_max, rs[k].q_max);
    EXPECT_EQ(back[k].visits, rs[k].visits);
    EXPECT_EQ(back[k].state_hash, rs[k].state_hash);
    EXPECT_EQ(back[k].target, rs[k].target);
    EXPECT_EQ(back[k].mask, rs[k].mask);
  }
  EXPECT_FALSE(std::filesystem::exists(p + ".tmp"));
}

TEST(PushData, BadFilesAreClearErrors) {
  const std::string p = tempPath("bad.shard");
  writePushShard(p, 16, sample(16));
  std::string data;
  {
    std::ifstream in(p, std::ios::binary);
    data.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto expectError = [&](const std::string& bytes, const std::string& needle) {
    {
      std::ofstream out(p, std::ios::binary);
      out << bytes;
    }
    try {
      readPushShard(p);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  };
  expectError("hello world, not a shard", "bad magic");
  expectError(data.substr(0, data.size() - 5), "truncated in record 2");
  expectError(data + "x", "trailing bytes");
  std::string wrong_version = data;
  wrong_version[8] = 9;
  expectError(wrong_version, "version 9");
  EXPECT_THROW(readPushShard(tempPath("does_not_exist.shard")), std::runtime_error);
  EXPECT_THROW(writePushShard(p, 8, sample(16)), std::invalid_argument);  // mask size
}

}  // namespace
}  // namespace nets
