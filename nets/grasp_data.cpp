#include "nets/grasp_data.h"

#include "nets/binary_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace nets {
namespace {

using detail::getRuns;
using detail::put;
using detail::putRuns;

constexpr char kMagic[8] = {'M', 'O', 'R', 'E', 'G', 'R', 'S', 'P'};
constexpr uint32_t kVersion = 1;


struct Rgb {
  uint8_t c[3];
};


}  // namespace

void writeGraspShard(const std::string& path, const std::vector<GraspSample>& samples) {
  std::string b;
  b.append(kMagic, 8);
  put<uint32_t>(b, kVersion);
  put<uint32_t>(b, static_cast<uint32_t>(samples.size()));
  for (const GraspSample& s : samples) {
    const int n = s.obs.size;
    const size_t px = static_cast<size_t>(n) * n;
    if (s.obs.color.size() != 3 * px || s.obs.height.size() != px || s.obs.mask.size() != px)
      throw std::invalid_argument(path + ": an observation's images do not match its size");
    put<uint32_t>(b, static_cast<uint32_t>(n));
    put<int32_t>(b, s.scene);
    put<int32_t>(b, s.pushes);
    put<uint64_t>(b, s.state_hash);
    std::vector<Rgb> rgb(px);
    std::memcpy(rgb.data(), s.obs.color.data(), 3 * px);
    putRuns(b, rgb);
    std::vector<uint16_t> h(px);  // tenths of a millimetre
    for (size_t i = 0; i < px; ++i)
      h[i] = static_cast<uint16_t>(std::clamp(std::lround(s.obs.height[i] * 1e4), 0L, 65535L));
    putRuns(b, h);
    putRuns(b, s.obs.mask);
    put<uint32_t>(b, static_cast<uint32_t>(s.attempts.size()));
    for (const GraspAttempt& a : s.attempts) {
      put<int16_t>(b, static_cast<int16_t>(a.row));
      put<int16_t>(b, static_cast<int16_t>(a.col));
      put<uint8_t>(b, static_cast<uint8_t>(a.angle));
      put<uint8_t>(b, a.outcome);
    }
  }
  detail::writeFileAtomically(path, b);
}

std::vector<GraspSample> readGraspShard(const std::string& path) {
  const std::string data = detail::readFileBytes(path);
  if (data.size() < 16 || std::memcmp(data.data(), kMagic, 8) != 0)
    throw std::runtime_error(path + ": not a grasp shard (bad magic)");
  detail::ByteReader rd{data, 8, path, "sample"};
  const uint32_t version = rd.get<uint32_t>();
  if (version != kVersion)
    throw std::runtime_error(path + ": grasp shard version " + std::to_string(version) +
                             " (this build reads " + std::to_string(kVersion) + ")");
  const uint32_t count = rd.get<uint32_t>();
  std::vector<GraspSample> out;
  for (uint32_t k = 0; k < count; ++k) {
    rd.index = k;
    GraspSample s;
    const uint32_t n = rd.get<uint32_t>();
    if (n == 0 || n > 4096) throw std::runtime_error(path + ": sample " + std::to_string(k) + ": bad image size");
    const size_t px = static_cast<size_t>(n) * n;
    s.obs.size = static_cast<int>(n);
    s.scene = rd.get<int32_t>();
    s.pushes = rd.get<int32_t>();
    s.state_hash = rd.get<uint64_t>();
    const std::vector<Rgb> rgb = getRuns<Rgb>(rd, px, "colour");
    s.obs.color.resize(3 * px);
    std::memcpy(s.obs.color.data(), rgb.data(), 3 * px);
    const std::vector<uint16_t> h = getRuns<uint16_t>(rd, px, "height");
    s.obs.height.resize(px);
    for (size_t i = 0; i < px; ++i) s.obs.height[i] = static_cast<float>(h[i] * 1e-4);
    s.obs.mask = getRuns<uint8_t>(rd, px, "mask");
    const uint32_t na = rd.get<uint32_t>();
    for (uint32_t i = 0; i < na; ++i) {
      GraspAttempt a;
      a.row = rd.get<int16_t>();
      a.col = rd.get<int16_t>();
      a.angle = rd.get<uint8_t>();
      a.outcome = rd.get<uint8_t>();
      if (a.angle >= 16 || a.outcome > 3 || a.row < 0 || a.col < 0 || a.row >= static_cast<int>(n) ||
          a.col >= static_cast<int>(n))
        throw std::runtime_error(path + ": sample " + std::to_string(k) + ": attempt " + std::to_string(i) + " out of range");
      s.attempts.push_back(a);
    }
    out.push_back(std::move(s));
  }
  if (rd.pos != data.size()) throw std::runtime_error(path + ": trailing bytes after the last sample");
  return out;
}

}  // namespace nets
