// `moretree info`: what this build links and which devices it sees.
#include <cstdio>
#include <thread>

#include "experiments/cli.h"
#include "experiments/commands.h"
#include "kernels/device_info.h"
#include "nets/torch_info.h"

#ifndef MORE_GIT_COMMIT
#define MORE_GIT_COMMIT "unknown"
#endif

namespace experiments {

int runInfo(int argc, char** argv) {
  cxxopts::Options opts("moretree info", "Print the build's versions and visible devices");
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  std::printf("moretree %s (commit %s)\n", MORE_VERSION, MORE_GIT_COMMIT);
  std::printf("LibTorch %s, CUDA devices for torch: %d\n", nets::torchVersion().c_str(),
              nets::torchCudaDevices());
  std::printf("CUDA kernels compiled: %s\n", kernels::cudaCompiled() ? "yes" : "no");
  for (const std::string& d : kernels::cudaDevices()) std::printf("  device: %s\n", d.c_str());
  std::printf("hardware threads: %u\n", std::thread::hardware_concurrency());
  return 0;
}

}  // namespace experiments
