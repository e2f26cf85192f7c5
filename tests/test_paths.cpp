#include "tests/test_paths.h"

#include <filesystem>

namespace testing_paths {

std::string sourceDir() { return MORE_SOURCE_DIR; }

std::string sharedCases(const std::string& sub) {
  const std::string p = std::string(MORE_SHARED_CASES) + "/" + sub;
  return std::filesystem::is_directory(p) ? p : std::string();
}

}  // namespace testing_paths
