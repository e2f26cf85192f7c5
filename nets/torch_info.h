// The LibTorch this build links, and the devices it can use.
#pragma once

#include <exception>
#include <string>

namespace nets {

/// LibTorch's version string, e.g. "1.13.1".
std::string torchVersion();

/// Number of CUDA devices LibTorch can use (0 on a CPU build or without a GPU).
int torchCudaDevices();

/// True when `spec` is spelled "cpu", "cuda" or "cuda:N" (N of at most 3 digits); says nothing
/// of whether that device is there.
bool isDeviceName(const std::string& spec);

/// Throws std::invalid_argument naming `spec` unless it is "cpu", "cuda" or "cuda:N" with a
/// usable device N; returns the canonical form ("cpu" or "cuda:N").
std::string resolveDevice(const std::string& spec);

/// Sets the threads LibTorch runs CPU operations on (process-wide): n, or every core for 0.
/// LibTorch 1.13 on Debian otherwise picks 1 on some machines (the 2-core development machine:
/// a network pass then used one core of two). Returns the number set.
int setCpuThreads(int n);

/// An exception's message; for LibTorch's errors without the C++ backtrace it carries.
std::string errorMessage(const std::exception& e);

}  // namespace nets
