#include "experiments/replay_camera.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "experiments/png_io.h"

namespace experiments {
namespace fs = std::filesystem;

std::string intrinsicsJson(const robot::Intrinsics& k) {
  const nlohmann::json j = {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy},
                            {"cx", k.cx},       {"cy", k.cy},         {"depth_scale", k.depth_scale}};
  return j.dump(2) + "\n";
}

robot::Intrinsics intrinsicsFromJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw std::invalid_argument(path + ": invalid JSON: " + e.what());
  }
  robot::Intrinsics k;
  auto num = [&](const char* key, double& v) {
    if (!j.contains(key) || !j[key].is_number()) throw std::invalid_argument(path + ": field " + key + ": expected a number");
    v = j[key].get<double>();
  };
  double w, h;
  num("width", w), num("height", h), num("fx", k.fx), num("fy", k.fy), num("cx", k.cx), num("cy", k.cy);
  num("depth_scale", k.depth_scale);
  if (w < 1 || h < 1 || w > 8192 || h > 8192 || w != std::floor(w) || h != std::floor(h))
    throw std::invalid_argument(path + ": field width/height: expected whole numbers in 1..8192");
  if (!(k.fx > 0) || !(k.fy > 0) || !(k.depth_scale > 0))
    throw std::invalid_argument(path + ": fields fx, fy and depth_scale must be positive");
  k.width = static_cast<int>(w), k.height = static_cast<int>(h);
  return k;
}

ReplayCamera::ReplayCamera(const std::string& dir) : dir_(dir) {
  if (!fs::is_directory(dir)) throw std::invalid_argument(dir + ": not a folder of recorded frames");
  k_ = intrinsicsFromJson((fs::path(dir) / "intrinsics.json").string());
  const std::string suffix = "_camera.png";
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
      stems_.push_back(n.substr(0, n.size() - suffix.size()));
  }
  // Numeric order of the digits in the names (step2 before step10).
  auto key = [](const std::string& s) {
    std::string digits;
    for (char c : s)
      if (std::isdigit(static_cast<unsigned char>(c))) digits += c;
    return std::make_pair(digits.size(), digits + s);
  };
  std::sort(stems_.begin(), stems_.end(), [&](const std::string& a, const std::string& b) { return key(a) < key(b); });
  if (stems_.empty()) throw std::invalid_argument(dir + ": no *_camera.png frames");
}

robot::RgbdFrame ReplayCamera::capture() {
  if (next_ >= stems_.size()) throw std::out_of_range(dir_ + ": no more recorded frames");
  last_ = stems_[next_++];
  const std::string c = (fs::path(dir_) / (last_ + "_camera.png")).string();
  const std::string d = (fs::path(dir_) / (last_ + "_depth.png")).string();
  robot::RgbdFrame f;
  f.intrinsics = k_;
  const PngImage img = readPng(c);
  if (img.width != k_.width || img.height != k_.height || img.channels != 3)
    throw std::runtime_error(c + ": expected an RGB image of " + std::to_string(k_.width) + " x " + std::to_string(k_.height));
  f.color = img.pixels;
  int w = 0, h = 0;
  f.depth = readPng16(d, w, h);
  if (w != k_.width || h != k_.height)
    throw std::runtime_error(d + ": expected " + std::to_string(k_.width) + " x " + std::to_string(k_.height));
  return f;
}

}  // namespace experiments
