#include <cuda_runtime.h>

#include "kernels/device_info.h"

namespace kernels {

bool cudaCompiled() { return true; }

std::vector<std::string> cudaDevices() {
  int n = 0;
  if (cudaGetDeviceCount(&n) != cudaSuccess) {
    cudaGetLastError();  // clear the sticky "no driver" error
    return {};
  }
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i) {
    cudaDeviceProp p{};
    if (cudaGetDeviceProperties(&p, i) == cudaSuccess) names.emplace_back(p.name);
  }
  return names;
}

}  // namespace kernels
