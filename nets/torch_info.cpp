#include "nets/torch_info.h"

#include <torch/torch.h>

#include <algorithm>
#include <stdexcept>
#include <thread>

namespace nets {

std::string torchVersion() {
  return std::to_string(TORCH_VERSION_MAJOR) + "." + std::to_string(TORCH_VERSION_MINOR) + "." +
         std::to_string(TORCH_VERSION_PATCH);
}

int torchCudaDevices() { return torch::cuda::is_available() ? int(torch::cuda::device_count()) : 0; }

bool isDeviceName(const std::string& spec) {
  if (spec == "cpu" || spec == "cuda") return true;
  return spec.rfind("cuda:", 0) == 0 && spec.size() > 5 && spec.size() <= 8 &&
         spec.find_first_not_of("0123456789", 5) == std::string::npos;
}

std::string resolveDevice(const std::string& spec) {
  if (!isDeviceName(spec)) throw std::invalid_argument("device '" + spec + "': expected cpu, cuda or cuda:N");
  if (spec == "cpu") return spec;
  const int index = spec == "cuda" ? 0 : std::stoi(spec.substr(5));
  const int n = torchCudaDevices();
  if (index >= n)
    throw std::invalid_argument("device '" + spec + "': " + std::to_string(n) + " CUDA device(s) visible");
  return "cuda:" + std::to_string(index);
}

int setCpuThreads(int n) {
  if (n < 0) throw std::invalid_argument("cpu threads: expected 0 (every core) or more, got " + std::to_string(n));
  const int threads = n > 0 ? n : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (at::get_num_threads() != threads) at::set_num_threads(threads);
  return threads;
}

std::string errorMessage(const std::exception& e) {
  if (const auto* t = dynamic_cast<const c10::Error*>(&e)) return t->what_without_backtrace();
  return e.what();
}

}  // namespace nets
