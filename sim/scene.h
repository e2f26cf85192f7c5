// Scenes (a set of blocks on the table) and the benchmark case format.
//
// Case format, one object per line, whitespace separated, plain or %.18e numbers:
//   <shape>.urdf  R G B  x y z  rx ry rz
// Row 0 is the target. Orientation is Rz(rz) * Ry(ry) * Rx(rx).
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/shapes.h"
#include "sim/workspace.h"

namespace sim {

/// One block: its shape, colour and the pose of its origin (the bounding-box centre).
struct ObjectSpec {
  ShapeType shape = ShapeType::Cube;
  std::array<double, 3> rgb{0.5, 0.5, 0.5};  ///< colour in [0, 1]
  std::array<double, 3> position{};          ///< metres, robot base frame
  std::array<double, 3> rpy{};               ///< roll, pitch, yaw in radians
};

/// A tabletop arrangement. objects[0] is the target.
struct Scene {
  std::vector<ObjectSpec> objects;
  std::string name;  ///< where it came from (file stem), for reports
};

/// A malformed case file: the message names file:line and the field.
class CaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses case text; `source` names the file in error messages. Objects must lie inside `ws`.
Scene parseScene(const std::string& text, const std::string& source, const Workspace& ws = {});

/// Reads and parses a case file (throws CaseError naming file:line on any problem).
Scene loadScene(const std::string& path, const Workspace& ws = {});

/// Writes a scene in the case format (%.17g numbers: every double exactly), so that
/// parseScene gives it back bit for bit.
std::string formatScene(const Scene& scene);

/// Writes formatScene(scene) to `path` (throws std::runtime_error naming the path).
void saveScene(const Scene& scene, const std::string& path);

/// The case files (*.txt) of a folder, sorted by name; throws if there are none.
std::vector<std::string> listCaseFiles(const std::string& dir);

}  // namespace sim
