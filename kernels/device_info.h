// What the kernels library was built with, and which CUDA devices it can see.
#pragma once

#include <string>
#include <vector>

namespace kernels {

/// True when the CUDA kernels were compiled into this build.
bool cudaCompiled();

/// Names of the visible CUDA devices (empty without CUDA, a driver or a device).
std::vector<std::string> cudaDevices();

}  // namespace kernels
