// Paths the tests read: the source tree and the published cases beside the checkout.
#pragma once

#include <string>

namespace testing_paths {

/// The repository root.
std::string sourceDir();

/// ../shared/cases/<sub>, or "" when the published cases are not present.
std::string sharedCases(const std::string& sub);

}  // namespace testing_paths
