#include "nets/push_data.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace nets {
namespace {

constexpr char kMagic[8] = {'M', 'O', 'R', 'E', 'P', 'U', 'S', 'H'};
constexpr uint32_t kVersion = 1;

template <typename T>
void put(std::string& b, T v) {
  char raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof(T));
  b.append(raw, sizeof(T));
}

struct Reader {
  const std::string& data;
  size_t pos = 0;
  std::string path;
  size_t record = 0;
  template <typename T>
  T get() {
    if (pos + sizeof(T) > data.size())
      throw std::runtime_error(path + ": truncated in record " + std::to_string(record));
    T v;
    std::memcpy(&v, data.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
};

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
    std::string runs;
    uint32_t n = 0;
    for (size_t i = 0; i < pixels;) {
      size_t j = i;
      while (j < pixels && r.mask[j] == r.mask[i] && j - i < 65535) ++j;
      put<uint8_t>(runs, r.mask[i]);
      put<uint16_t>(runs, static_cast<uint16_t>(j - i));
      ++n;
      i = j;
    }
    put<uint32_t>(b, n);
    b += runs;
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error(tmp + ": cannot write");
    out.write(b.data(), static_cast<std::streamsize>(b.size()));
    if (!out) throw std::runtime_error(tmp + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

std::vector<PushRecord> readPushShard(const std::string& path, int* size_out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (data.size() < 20 || std::memcmp(data.data(), kMagic, 8) != 0)
    throw std::runtime_error(path + ": not a push shard (bad magic)");
  Reader rd{data, 8, path};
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
    rd.record = k;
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
    const uint32_t n = rd.get<uint32_t>();
    r.mask.reserve(pixels);
    for (uint32_t i = 0; i < n; ++i) {
      const uint8_t v = rd.get<uint8_t>();
      const uint16_t len = rd.get<uint16_t>();
      if (r.mask.size() + len > pixels)
        throw std::runtime_error(path + ": record " + std::to_string(k) + ": mask runs overflow the image");
      r.mask.insert(r.mask.end(), len, v);
    }
    if (r.mask.size() != pixels)
      throw std::runtime_error(path + ": record " + std::to_string(k) + ": mask runs cover " +
                               std::to_string(r.mask.size()) + " of " + std::to_string(pixels) + " pixels");
    out.push_back(std::move(r));
  }
  if (rd.pos != data.size()) throw std::runtime_error(path + ": trailing bytes after the last record");
  if (size_out) *size_out = static_cast<int>(size);
  return out;
}

}  // namespace nets
