#include "kernels/device_info.h"

namespace kernels {

bool cudaCompiled() { return false; }
std::vector<std::string> cudaDevices() { return {}; }

}  // namespace kernels
