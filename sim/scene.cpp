#include "sim/scene.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace sim {
namespace {

const char* const kFields[10] = {"R", "G", "B", "x", "y", "z", "rx", "ry", "rz", ""};

double parseNumber(const std::string& tok, const std::string& where, const char* field) {
  errno = 0;
  char* end = nullptr;
  double v = std::strtod(tok.c_str(), &end);
  if (end == tok.c_str() || *end != '\0' || errno == ERANGE)
    throw CaseError(where + ": field " + field + ": '" + tok + "' is not a number");
  if (!std::isfinite(v)) throw CaseError(where + ": field " + field + ": value is " + tok);
  return v;
}

}  // namespace

Scene parseScene(const std::string& text, const std::string& source, const Workspace& ws) {
  Scene scene;
  scene.name = std::filesystem::path(source).stem().string();
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::vector<std::string> tok;
    for (std::string t; ls >> t;) tok.push_back(t);
    if (tok.empty() || tok[0][0] == '#') continue;
    const std::string where = source + ":" + std::to_string(lineno);
    if (tok.size() != 10)
      throw CaseError(where + ": expected 10 fields (shape R G B x y z rx ry rz), found " +
                      std::to_string(tok.size()));
    ObjectSpec obj;
    auto shape = parseShapeName(tok[0]);
    if (!shape)
      throw CaseError(where + ": field shape: unknown shape '" + tok[0] +
                      "' (valid: " + validShapeNames() + ")");
    obj.shape = *shape;
    double v[9];
    for (int i = 0; i < 9; ++i) v[i] = parseNumber(tok[i + 1], where, kFields[i]);
    for (int i = 0; i < 3; ++i) {
      if (v[i] < 0.0 || v[i] > 1.0)
        throw CaseError(where + ": field " + kFields[i] + ": colour " + tok[i + 1] +
                        " is outside [0, 1]");
      obj.rgb[i] = v[i];
      obj.position[i] = v[3 + i];
      obj.rpy[i] = v[6 + i];
    }
    if (!ws.contains(obj.position[0], obj.position[1]))
      throw CaseError(where + ": field x/y: object at (" + tok[4] + ", " + tok[5] +
                      ") is outside the workspace");
    if (obj.position[2] < -0.01 || obj.position[2] > 0.3)
      throw CaseError(where + ": field z: " + tok[6] + " is not on the table (expected 0..0.3)");
    scene.objects.push_back(obj);
  }
  if (scene.objects.empty()) throw CaseError(source + ": no objects (row 0 must be the target)");
  return scene;
}

Scene loadScene(const std::string& path, const Workspace& ws) {
  std::ifstream f(path);
  if (!f) throw CaseError(path + ": cannot open case file");
  std::stringstream ss;
  ss << f.rdbuf();
  return parseScene(ss.str(), path, ws);
}

std::string formatScene(const Scene& scene) {
  std::string out;
  char buf[64];
  for (const ObjectSpec& o : scene.objects) {
    out += shapeName(o.shape);
    out += ".urdf";
    const double* groups[3] = {o.rgb.data(), o.position.data(), o.rpy.data()};
    for (const double* g : groups)
      for (int i = 0; i < 3; ++i) {
        std::snprintf(buf, sizeof buf, " %.17g", g[i]);  // shortest exact form of a double
        out += buf;
      }
    out += '\n';
  }
  return out;
}

void saveScene(const Scene& scene, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write case file");
  f << formatScene(scene);
  if (!f) throw std::runtime_error(path + ": write failed");
}

std::vector<std::string> listCaseFiles(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw CaseError(dir + ": not a folder of case files");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".txt") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw CaseError(dir + ": no case files (*.txt)");
  return files;
}

}  // namespace sim
