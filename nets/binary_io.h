// Little-endian binary building and reading for the data shards (private to nets/).
#pragma once

#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace nets::detail {

template <typename T>
void put(std::string& b, T v) {
  char raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof(T));
  b.append(raw, sizeof(T));
}

/// Reads fixed-size values from `data`; running past the end is an error naming the file and
/// the current item ("truncated in <unit> <index>").
struct ByteReader {
  const std::string& data;
  size_t pos;
  const std::string& path;
  const char* unit;
  size_t index = 0;
  template <typename T>
  T get() {
    if (pos + sizeof(T) > data.size())
      throw std::runtime_error(path + ": truncated in " + unit + " " + std::to_string(index));
    T v;
    std::memcpy(&v, data.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
};

/// Run-length encoding of a sequence of fixed-size items: uint32 runs, then (item, uint16 n).
template <typename T>
void putRuns(std::string& b, const std::vector<T>& v) {
  std::string runs;
  uint32_t n = 0;
  for (size_t i = 0; i < v.size();) {
    size_t j = i;
    while (j < v.size() && std::memcmp(&v[j], &v[i], sizeof(T)) == 0 && j - i < 65535) ++j;
    put<T>(runs, v[i]);
    put<uint16_t>(runs, static_cast<uint16_t>(j - i));
    ++n, i = j;
  }
  put<uint32_t>(b, n);
  b += runs;
}

/// Reads what putRuns wrote: exactly `count` items, else an error naming the file, the item
/// ("<unit> <index>") and `what`.
template <typename T>
std::vector<T> getRuns(ByteReader& rd, size_t count, const char* what) {
  std::vector<T> out;
  out.reserve(count);
  const uint32_t n = rd.get<uint32_t>();
  const std::string where = rd.path + ": " + rd.unit + " " + std::to_string(rd.index) + ": " + what;
  for (uint32_t i = 0; i < n; ++i) {
    const T v = rd.get<T>();
    const uint16_t len = rd.get<uint16_t>();
    if (out.size() + len > count) throw std::runtime_error(where + " runs overflow the image");
    out.insert(out.end(), len, v);
  }
  if (out.size() != count)
    throw std::runtime_error(where + " runs cover " + std::to_string(out.size()) + " of " +
                             std::to_string(count) + " pixels");
  return out;
}

/// Writes `bytes` to a temporary file renamed into place: the file is whole or absent.
inline void writeFileAtomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error(tmp + ": cannot write");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::runtime_error(tmp + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

/// The whole file; throws "<path>: cannot open" when it cannot be read.
inline std::string readFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace nets::detail
