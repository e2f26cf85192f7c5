// moretree: MORE (guided MCTS for object retrieval from clutter) and its tools.
#include <malloc.h>
#include <unistd.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cxxopts.hpp>
#include <iostream>
#include <string>

#include "experiments/commands.h"
#include "experiments/config.h"
#include "nets/torch_info.h"
#include "sim/scene.h"

namespace experiments {

const std::vector<Command>& commands() {
  static const std::vector<Command> list = {
      {"demo", "the main job: generate a case, push in it, write the renders", runDemo},
      {"solve", "one episode on a case: mcts | more | ppn", runSolve},
      {"collect", "training data: mcts | grasps", runCollect},
      {"train", "training: gpn | ppn", runTrain},
      {"eval", "the grid of cases x methods x budgets x trials into a study; eval gpn: the GPN check; eval ppn: a PPN on push records", runEval},
      {"sweep", "a spec's full product of axes into a study, resumable, over MPI ranks", runSweep},
      {"tables", "the paper-style tables of a study", runTables},
      {"export", "a study as a notebook or figures: notebook | figures", runExport},
      {"nets", "networks: info | init", runNets},
      {"bench", "benchmarks: search | nets", runBench},
      {"robot", "the robot: emulate | check", runRobot},
      {"sim", "simulator: render | push | bench", runSim},
      {"cases", "cases: generate | check", runCases},
      {"config", "configuration: show | keys", runConfig},
      {"info", "versions and devices of this build", runInfo},
  };
  return list;
}

}  // namespace experiments

namespace {

// glibc's allocator keeps up to 512 MiB of freed memory at the top of its heaps instead of
// handing it back at once (its default trims above 128 KiB), and stops moving its mmap
// threshold. A CPU grasp call allocates and frees tens of MB of tensors (16 rotations of a
// 320 px frame); trimmed each time, every next call faulted its pages in again: on 2 cores
// `eval gpn --scenes 5` spent 3.3 s of its 7.9 s in the kernel, 650,000 minor faults (session
// 30). GLIBC_TUNABLES naming glibc.malloc leaves the allocator to the user.
void keepFreedMemory() {
  if (const char* t = std::getenv("GLIBC_TUNABLES"); t && std::strstr(t, "glibc.malloc.")) return;
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
}

// mallopt caps the mmap threshold at 32 MiB on 64-bit, and a training step's tensors are larger
// (a PPN batch of 32 rotated 320 x 320 states, a GPN batch's activations): each was a fresh mmap
// whose pages faulted in again at every step, and CPU training spent half its time in the
// kernel. glibc's tunables take a higher threshold, but only at process start, so `train` and
// `eval ppn` execute themselves once more with them set (about 0.5 s, the libraries' load). On
// 2 cores `train ppn` on 3 scenes went from 41.3 s to 10.2 s with the same losses, and `eval
// ppn` on the 21 held-out scenes of mcts_s28 from 100.3 s to 47.5 s with the same figures;
// `eval gpn` is unchanged (session 37). A PPN's CPU passes are as large (the pushes of a node in
// one batch, each a rotated 320 x 320 state through ResNet-34), so since session 39 every
// subcommand that runs episodes or trains does the same: `demo --ppn data/models/ppn_v2.pt` on 2
// cores went from 57.5 s to 27.3 s (sys 39.9 s to 12.6 s), the same episode. The rest (bench,
// nets, sim, ...) keep keepFreedMemory's mallopt, so the host's timings stay comparable.
// GLIBC_TUNABLES naming glibc.malloc, as always, leaves the allocator to the user; where the
// executable cannot be re-executed, the command goes on with mallopt's settings.
void withTunables(char** argv) {
  const char* t = std::getenv("GLIBC_TUNABLES");
  if (t && std::strstr(t, "glibc.malloc.")) return;
  std::string v = t && *t ? std::string(t) + ":" : std::string();
  v += "glibc.malloc.mmap_threshold=1073741824:glibc.malloc.trim_threshold=4294967295";
  if (setenv("GLIBC_TUNABLES", v.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  if (t) setenv("GLIBC_TUNABLES", t, 1);  // not re-executed: as it was
  else unsetenv("GLIBC_TUNABLES");
}

void usage() {
  std::printf("usage: moretree <subcommand> [flags]\n\nsubcommands:\n");
  for (const auto& c : experiments::commands()) std::printf("  %-8s %s\n", c.name, c.summary);
  std::printf("\n`moretree SUB --help` documents each subcommand's flags and defaults.\n");
}

}  // namespace

int main(int argc, char** argv) {
  // Line-buffered even into a file or pipe, so that a long command's status lines (collect,
  // train, bench) reach its log as they are printed, not at exit.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  if (argc >= 2)
    for (const char* sub : {"demo", "solve", "collect", "train", "eval", "sweep", "robot"})
      if (!std::strcmp(argv[1], sub)) withTunables(argv);
  keepFreedMemory();
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    usage();
    return argc < 2 ? 2 : 0;
  }
  for (const auto& c : experiments::commands()) {
    if (std::strcmp(argv[1], c.name) != 0) continue;
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const cxxopts::exceptions::exception& e) {
      std::fprintf(stderr, "moretree %s: %s\n", c.name, e.what());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "moretree %s: error: %s\n", c.name, nets::errorMessage(e).c_str());
    }
    return 1;
  }
  std::fprintf(stderr, "moretree: unknown subcommand '%s'\n\n", argv[1]);
  usage();
  return 2;
}
