#include "nets/torch_info.h"

#include <torch/torch.h>

#include <stdexcept>

namespace nets {

std::string torchVersion() {
  return std::to_string(TORCH_VERSION_MAJOR) + "." + std::to_string(TORCH_VERSION_MINOR) + "." +
         std::to_string(TORCH_VERSION_PATCH);
}

int torchCudaDevices() { return torch::cuda::is_available() ? int(torch::cuda::device_count()) : 0; }

std::string resolveDevice(const std::string& spec) {
  if (spec == "cpu") return spec;
  int index = 0;
  if (spec.rfind("cuda", 0) == 0) {
    if (spec.size() > 4) {
      if (spec[4] != ':' || spec.size() == 5 ||
          spec.find_first_not_of("0123456789", 5) != std::string::npos)
        throw std::invalid_argument("device '" + spec + "': expected cpu, cuda or cuda:N");
      index = std::stoi(spec.substr(5));
    }
    const int n = torchCudaDevices();
    if (index >= n)
      throw std::invalid_argument("device '" + spec + "': " + std::to_string(n) +
                                  " CUDA device(s) visible");
    return "cuda:" + std::to_string(index);
  }
  throw std::invalid_argument("device '" + spec + "': expected cpu, cuda or cuda:N");
}

std::string errorMessage(const std::exception& e) {
  if (const auto* t = dynamic_cast<const c10::Error*>(&e)) return t->what_without_backtrace();
  return e.what();
}

}  // namespace nets
