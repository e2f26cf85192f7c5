// The networks behind the Evaluator interface: GPN over 16 rotations of the padded RGB-D
// heightmap, PPN over one rotation per push (the push pointing to +x of the image), on the CPU
// or CUDA, in fp32, fp16 or bf16, without autograd.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "kernels/image_ops.h"
#include "nets/evaluator.h"
#include "nets/network.h"

namespace nets {

struct TorchEvalConfig {
  std::string device = "cpu";      ///< cpu | cuda | cuda:N
  std::string precision = "fp32";  ///< fp32 | fp16 | bf16 (the reduced ones on CUDA only)
  int pad = 48;                    ///< 224 -> 320
  bool gating = true;              ///< the published finger-window gating of the grasp map
  int finger_free_px = 40;         ///< free middle of the 63 px finger check (published: 40)
  int finger_rows = 11;            ///< rows of the finger check across the closing axis (published: 11)
  /// A softer finger check beside it (0: none): a grasp whose finger_rows check fails but whose
  /// check over this many rows (odd, fewer than finger_rows) passes keeps finger_soft_value of
  /// its value instead of 0. With finger_soft_value below R_g* such a grasp never looks
  /// "graspable" to a planner, but it stays the best grasp of a state that has no other.
  int finger_rows_soft = 0;
  double finger_soft_value = 0.5;
  /// The 13 x 40 window across the fingers: a grasp's value is halved when more than this share
  /// of the window is other objects' pixels (published 1/20), and zeroed above window_zero
  /// (published 1/10). A share of 1 or more never acts.
  double window_halve = 0.05;
  double window_zero = 0.1;
  /// published: the finger check must not overlap any object's pixel; heightmap: no pixel
  /// higher than the fingertips (the target's top minus grasp_depth).
  std::string finger_check = "published";
  double grasp_depth = 0.04;       ///< m, for finger_check heightmap (sim.grasp_depth)
  bool max_window = true;          ///< a push's value: max of the 7x7 window (else its pixel)
  double eta = 1.2;                ///< push values are clipped to [0, eta]
  bool clip_pushes = true;         ///< false: raw push values (inspection and tests only)
  int max_images = 512;            ///< images per forward pass (larger batches are split)
  /// On the CPU the passes hold at most this many images (the lesser of the two limits). A PPN
  /// node's pushes in one pass of 320 x 320 frames take activations of hundreds of MB, which
  /// glibc maps and unmaps at every pass from a thread's arena: MORE-20 with 2 threads on
  /// data/cases/case001.txt planned its first push in 46.7 s with passes of 512, 37.5 s of 64,
  /// 19.2 s of 32 and 15.6 s of 16 (session 39). On CUDA it does nothing.
  int cpu_max_images = 16;
  /// On the CPU: the threads LibTorch runs the passes on (nets::setCpuThreads, process-wide; 0
  /// every core). Set when an evaluator is made on the CPU.
  int cpu_threads = 0;
  int bucket_shapes = 1;           ///< pad passes to a few sizes: 0 never, 1 on CUDA, 2 always
  int channels_last = 1;           ///< NHWC weights and inputs: 0 never, 1 on CUDA, 2 always
  /// CUDA: the server thread sleeps while it waits for the device (a blocking-sync event)
  /// instead of spinning on a core.
  bool blocking_sync = false;
  /// CUDA: the server thread waits for the device by looking at an event every poll_us
  /// microseconds, asleep in between (0: spin, or blocking_sync), [0, 10000]: a core given
  /// back to the tree threads for at most poll_us of latency a batch.
  int poll_us = 0;
  /// CUDA: this evaluator's passes run on a CUDA stream of its own (from LibTorch's pool)
  /// instead of the default stream, so that the replicas of several server threads
  /// (--server-threads) overlap on the device instead of queueing behind one another. On by
  /// default, with two server threads a CUDA device (docs/benchmarks.md, "Session 27").
  bool own_stream = true;
  /// The GPN sees only a window x window region of each rotated frame around the target
  /// (0: the whole frame). Multiples of 32 keep the window's features aligned with the full
  /// frame's; a batch whose target, with the finger check's reach, does not fit runs whole.
  int window = 160;
  bool profile = false;            ///< time each phase of grasp evaluation (synchronising)
  /// On CUDA, warmup() captures every pass size's forward pass as a CUDA graph, replayed by
  /// later passes of that size (one launch instead of one per layer).
  bool cuda_graphs = true;
  /// The rotations, gating and reduction of both networks' passes through kernels/image_ops
  /// (fused CUDA kernels on CUDA, their CPU references on the CPU) instead of composed torch
  /// ops. The gate is then applied after the map is rotated back (at each pixel's nearest
  /// location in the rotated frame, from the whole frame's ids), the grasp call's own graph is
  /// not captured (the networks' forward graphs stay), and only finger_check "published"
  /// exists. The window (above) is placed as on the default path.
  /// 0 never; 1 on CUDA (the fused kernels) where the gate is the published one, else the
  /// composed ops; 2 always (on the CPU the kernels' references; another gate is an error).
  int image_kernels = 1;
  /// With the image kernels in use: grasp queries may carry a state instead of an observation
  /// (GraspQuery::state), and the evaluator draws the batch's states itself with
  /// kernels::rasterize (on CUDA one kernel for the whole batch, no upload of images), so that
  /// the search's leaves are not rendered on the tree threads' CPUs.
  bool render_states = false;
  /// Grasp queries are prepared by their submitting threads (prepareGrasp, which the batching
  /// server calls in submitGrasp): the packing of a batch's images is then done by the tree
  /// threads side by side instead of by the one server thread. The results are the same.
  bool prepare_grasps = true;
  /// The view rasterize draws (the workspace's image; EvalStack sets it from sim.workspace).
  kernels::RasterSpec raster;
};

/// The image kernels' grasp gate (kernels::graspReduce) of these settings.
kernels::GateSpec gateSpec(const TorchEvalConfig& cfg);

/// The pass size a batch of n images is padded to: the next of 1, 2, 3, 4, 6, 8, 12, ...,
/// at most cap (and at least n when n <= cap).
int64_t bucketSize(int64_t n, int64_t cap);

class TorchEvaluator : public Evaluator {
 public:
  /// Either network may be null (then that half of the interface throws).
  TorchEvaluator(std::shared_ptr<Network> gpn, std::shared_ptr<Network> ppn,
                 const TorchEvalConfig& cfg);
  ~TorchEvaluator() override;
  std::vector<GraspResult> evaluateGrasps(const std::vector<GraspQuery>& batch) override;
  std::vector<std::vector<float>> evaluatePushes(const std::vector<PushQuery>& batch) override;
  std::string name() const override;
  /// cfg.render_states (with the image kernels in use) and a grasp network.
  bool rendersStates() const override;
  /// With cfg.prepare_grasps and a grasp network: the query's images copied into one host
  /// buffer (pinned on CUDA) in the layout the device reads, and its target's box, so that a
  /// batch made only of prepared queries goes up in one copy per state with no packing left
  /// to the serving thread. Thread-safe.
  void prepareGrasp(GraspQuery& q) const override;
  /// Whether the passes go through kernels/image_ops (cfg.image_kernels resolved for the device
  /// and the gate).
  bool usesImageKernels() const;

  /// The push values (windowed and clipped as configured) of pushes in direction `angle`
  /// (as PushPoint::angle) starting at every pixel of `obs`, in the observation's frame: [H*W].
  std::vector<float> pushMap(std::shared_ptr<const sim::Observation> obs, double angle);

  /// Seconds per forward pass of `kind` ("gpn" or "ppn") over `images` random inputs of the
  /// padded size, averaged over `iterations` after `warmup` passes (synchronised on CUDA): the
  /// network alone, for comparison with other implementations.
  double timeForward(const std::string& kind, int images, int iterations, int warmup = 3);

  /// On CUDA, one forward pass of every pass size that batches of up to `max_states` grasp
  /// states (and any push batch) can take, so that cudnn's benchmark mode has tuned them all
  /// before anything is timed. Does nothing on the CPU.
  void warmup(int max_states);

  /// With cfg.profile: seconds spent per phase of grasp evaluation (upload, rotate, forward,
  /// gating, reduce) since the last reset, the states evaluated ("states"), and (with or
  /// without cfg.profile) how many of them the GPN saw through cfg.window ("windowed").
  std::vector<std::pair<std::string, double>> graspProfile() const;
  void resetProfile();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace nets
