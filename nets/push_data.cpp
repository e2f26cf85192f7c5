#include "nets/push_data.h"

#include "nets/binary_io.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace nets {
namespace {

using detail::getRuns;
using detail::put;
using detail::putRuns;

constexpr char kMagic[8] = {'M', 'O', 'R', 'E', 'P', 'U', 'S', 'H'};
constexpr uint32_t kVersion = 1;



}  // namespace

void writePushShard(const std::string& path, int size, const std::vector<PushRecord>& records) {
  std::string b;
  b.append(kMagic, 8);
  put<uint32_t>(b, kVersion);
  put<uint32_t>(b, static_cast<uint32_t>(size));
  put<uint32_t>(b, static_cast<uint32_t>(records.size()));
  const size_t pixels = static_cast<size_t>(size) * size;
  for (const PushRecord& r : records) {
    if (r.mask.size() != pixels) throw std::invalid_argument(path + ": a record's mask has the wrong size");
    put<int16_t>(b, static_cast<int16_t>(r.row));
    put<int16_t>(b, static_cast<int16_t>(r.col));
    put<float>(b, r.angle);
    put<int16_t>(b, static_cast<int16_t>(r.object));
    put<uint8_t>(b, r.kind);
    put<uint8_t>(b, static_cast<uint8_t>(r.depth));
    put<float>(b, r.q);
    put<float>(b, r.q_max);
    put<int32_t>(b, r.visits);
    put<uint64_t>(b, r.state_hash);
    put<int32_t>(b, r.scene);
    put<int32_t>(b, r.target);
    putRuns(b, r.mask);
  }
  detail::writeFileAtomically(path, b);
}

std::vector<PushRecord> readPushShard(const std::string& path, int* size_out) {
  const std::string data = detail::readFileBytes(path);
  if (data.size() < 20 || std::memcmp(data.data(), kMagic, 8) != 0)
    throw std::runtime_error(path + ": not a push shard (bad magic)");
  detail::ByteReader rd{data, 8, path, "record"};
  const uint32_t version = rd.get<uint32_t>();
  if (version != kVersion)
    throw std::runtime_error(path + ": push shard version " + std::to_string(version) +
                             " (this build reads " + std::to_string(kVersion) + ")");
  const uint32_t size = rd.get<uint32_t>();
  const uint32_t count = rd.get<uint32_t>();
  if (size == 0 || size > 4096) throw std::runtime_error(path + ": bad image size " + std::to_string(size));
  const size_t pixels = static_cast<size_t>(size) * size;
  std::vector<PushRecord> out;
  for (uint32_t k = 0; k < count; ++k) {
    rd.index = k;
    PushRecord r;
    r.row = rd.get<int16_t>();
    r.col = rd.get<int16_t>();
    r.angle = rd.get<float>();
    r.object = rd.get<int16_t>();
    const uint8_t kind = rd.get<uint8_t>();
    if (kind > PushRecord::Rejected)
      throw std::runtime_error(path + ": record " + std::to_string(k) + ": bad kind " + std::to_string(kind));
    r.kind = static_cast<PushRecord::Kind>(kind);
    r.depth = rd.get<uint8_t>();
    r.q = rd.get<float>();
    r.q_max = rd.get<float>();
    r.visits = rd.get<int32_t>();
    r.state_hash = rd.get<uint64_t>();
    r.scene = rd.get<int32_t>();
    r.target = rd.get<int32_t>();
    r.mask = getRuns<uint8_t>(rd, pixels, "mask");
    out.push_back(std::move(r));
  }
  if (rd.pos != data.size()) throw std::runtime_error(path + ": trailing bytes after the last record");
  if (size_out) *size_out = static_cast<int>(size);
  return out;
}

}  // namespace nets
