// The LibTorch this build links, and the devices it can use.
#pragma once

#include <exception>
#include <string>

namespace nets {

/// LibTorch's version string, e.g. "1.13.1".
std::string torchVersion();

/// Number of CUDA devices LibTorch can use (0 on a CPU build or without a GPU).
int torchCudaDevices();

/// Throws std::invalid_argument naming `spec` unless it is "cpu", "cuda" or "cuda:N" with a
/// usable device N; returns the canonical form ("cpu" or "cuda:N").
std::string resolveDevice(const std::string& spec);

/// An exception's message; for LibTorch's errors without the C++ backtrace it carries.
std::string errorMessage(const std::exception& e);

}  // namespace nets
