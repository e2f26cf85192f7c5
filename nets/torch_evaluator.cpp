#include "nets/torch_evaluator.h"

#include <ATen/Context.h>
#ifdef MORE_TORCH_CUDA
#include <ATen/cuda/CUDAEvent.h>
#include <ATen/cuda/CUDAGraph.h>
#include <c10/cuda/CUDACachingAllocator.h>
#include <c10/cuda/CUDAGuard.h>
#include <c10/cuda/CUDAStream.h>
#endif

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <tuple>

#include <sys/prctl.h>

#include "kernels/image_ops.h"
#include "nets/kernel_inputs.h"
#include "nets/network_impl.h"
#include "nets/rotation.h"
#include "nets/rotation_impl.h"
#include "nets/torch_info.h"
#include "sim/state.h"

namespace nets {
namespace F = torch::nn::functional;
using detail::rotate;
using detail::rotationGrid;

namespace {

constexpr double kPi = 3.14159265358979323846;

#ifdef MORE_TORCH_CUDA
// One capture at a time in the process: evaluators warmed up side by side (the replicas of
// several server threads, or of a collection's workers) must not capture into each other's
// graphs or invalidate them.
std::mutex& captureMutex() {
  static std::mutex m;
  return m;
}
#endif

}  // namespace

// With nets.window, the whole-frame grasp passes captured as graphs: up to this many states.
constexpr int64_t kWholeFrameGraphStates = 8;
// A pass is captured as a CUDA graph only while at least this share of the device's memory is
// free (captureGraph): a graph holds its pass's memory for good, and without a limit the graphs
// of fp32 passes at width 1.0 took 73 GiB of an H100's 79 (session 26), so that the next eager
// pass ran out of memory. A pass without a graph runs eagerly, with the same results.
constexpr double kGraphFreeShare = 0.3;

int64_t bucketSize(int64_t n, int64_t cap) {
  // 1, 2, 3, 4, 6, 8, 12, 16, 24, 32, ...: at most a third wasted.
  for (int64_t p = 1;; p *= 2) {
    if (n <= p) return std::min(p, cap);
    if (n <= p + p / 2) return std::min(p + p / 2, cap);
  }
}

struct TorchEvaluator::Impl {
  TorchEvalConfig cfg;
  std::shared_ptr<Network> gpn, ppn;
  torch::Device device{torch::kCPU};
  torch::Dtype dtype = torch::kFloat32;

  // Made once on the device: each network's normalisation.
  torch::Tensor gpn_mean, gpn_stdev, ppn_mean, ppn_stdev;
  torch::Tensor grid_fwd, grid_back;  // the 16 grasp rotations' grids, made on first use
  const torch::Tensor& angleGrids(int64_t big, bool back);

  void prepare(Network& n, torch::Tensor& mean, torch::Tensor& stdev) {
    // The batch norms folded into the convolutions from the fp32 buffers, then cast (a fold
    // from fp16 buffers broke every trained GPN in fp16 until session 38).
    n.impl().net->prepareForInference(device, dtype, channels_last);
    mean = torch::tensor(n.normalisation().mean).view({1, -1, 1, 1}).to(device);
    stdev = torch::tensor(n.normalisation().stdev).view({1, -1, 1, 1}).to(device);
  }
  torch::Tensor pushOutputs(const std::vector<PushQuery>& batch, std::vector<double>& phis, int64_t& n);
  std::vector<GraspResult> graspChunk(const std::vector<GraspQuery>& batch);
  std::vector<GraspResult> graspChunkKernels(const std::vector<GraspQuery>& batch,
                                             std::vector<std::array<int64_t, 4>>& boxes, const torch::Tensor& rgb_h,
                                             const torch::Tensor& height_h, const torch::Tensor& mask_h,
                                             const std::vector<int64_t>& drawn, bool any_map,
                                             const std::function<void(int)>& mark);
  // cfg.render_states: the packed meshes of every shape on the device, made on first use.
  torch::Tensor mesh_vertices, mesh_triangles, mesh_ranges;
  // Draws the states of batch[which] (GraspQuery::state) on the device: colour [R, n, n, 3]
  // and ids [R, n, n] (uint8) and heights [R, n, n]; sets their boxes (the target's pixels,
  // as graspChunk's) and, for the queries that want it, the observation drawn.
  void drawStates(const std::vector<GraspQuery>& batch, const std::vector<int64_t>& which, torch::Tensor& rgb,
                  torch::Tensor& height, torch::Tensor& ids, std::vector<std::array<int64_t, 4>>& boxes,
                  std::vector<GraspResult>& res);
  std::pair<torch::Tensor, torch::Tensor> gatedMaps(const torch::Tensor& rgb_u8, const torch::Tensor& height,
                                                    const torch::Tensor& mask_u8, const torch::Tensor& off,
                                                    int64_t frame, bool direct, const std::function<void(int)>& mark);
  /// States per grasp pass: each is 16 images.
  int64_t chunkStates() const { return std::max<int64_t>(1, cfg.max_images / kGraspAngles); }
  /// Grasp queries may carry states (cfg.render_states through the image kernels).
  bool drawsStates() const { return gpn && cfg.render_states && use_kernels; }
  // One forward pass of n as it is, in the evaluator's precision and layout; float32 out.
  torch::Tensor netForward(Network& n, const torch::Tensor& x) {
    torch::Tensor in = x.to(dtype);
    if (channels_last) in = in.contiguous(at::MemoryFormat::ChannelsLast);
    return n.impl().net->forward(in).to(torch::kFloat32);
  }
  // With cfg.blocking_sync on CUDA: waits for the work queued so far with the calling thread
  // asleep (a blocking-sync event), not spinning on a core the tree threads could use; the copy
  // to the host that follows then finds the results ready.
  // With cfg.poll_us on CUDA: the thread looks at an event every poll_us, asleep in between
  // (its timer slack lowered to 1 us, so that the sleeps are about that long).
  void awaitDevice() const {
#ifdef MORE_TORCH_CUDA
    if (!device.is_cuda()) return;
    if (cfg.poll_us > 0) {
      static thread_local bool fine_slack = false;
      if (!fine_slack) {
        ::prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);  // (where refused, the sleeps are merely longer)
        fine_slack = true;
      }
      at::cuda::CUDAEvent done(cudaEventDisableTiming);
      done.record();
      while (!done.query()) std::this_thread::sleep_for(std::chrono::microseconds(cfg.poll_us));
      return;
    }
    if (!cfg.blocking_sync) return;
    at::cuda::CUDAEvent done(cudaEventBlockingSync | cudaEventDisableTiming);
    done.record();
    done.synchronize();
#endif
  }
#ifdef MORE_TORCH_CUDA
  std::optional<c10::cuda::CUDAStream> stream;  // cfg.own_stream on CUDA
  using StreamScope = std::optional<c10::cuda::CUDAStreamGuard>;
#else
  using StreamScope = std::optional<int>;
#endif
  // For the caller's scope: this evaluator's own stream (cfg.own_stream) is the current one.
  StreamScope onOwnStream() const {
#ifdef MORE_TORCH_CUDA
    if (stream) return StreamScope(std::in_place, *stream);
#endif
    return std::nullopt;
  }
  std::array<double, 5> phase_s{};  // profile: seconds per grasp phase (graspProfile's names)
  int64_t profiled_states = 0;      // grasp states since the last resetProfile
  int64_t windowed_states = 0;      // of those, the ones seen through cfg.window
  bool channels_last = false;
  /// The passes go through kernels/image_ops (cfg.image_kernels resolved for this device).
  bool use_kernels = false;
  // In passes of at most max_images; with bucketing each pass is padded (zero images, results
  // dropped) to the next of a few sizes, so that cudnn's benchmark mode tunes its kernels for
  // about 2 log2(max_images) shapes instead of every batch size the server happens to gather.
  torch::Tensor forward(Network& n, const torch::Tensor& x) {
    const bool bucket = cfg.bucket_shapes == 2 || (cfg.bucket_shapes == 1 && device.is_cuda());
    std::vector<torch::Tensor> outs;
    for (int64_t i = 0; i < x.size(0); i += cfg.max_images) {
      torch::Tensor part = x.slice(0, i, std::min<int64_t>(x.size(0), i + cfg.max_images));
      const int64_t real = part.size(0), size = bucket ? bucketSize(real, cfg.max_images) : real;
      if (size > real) {
        std::vector<int64_t> shape = part.sizes().vec();
        shape[0] = size - real;
        part = torch::cat({part, torch::zeros(shape, part.options())}, 0);
      }
      torch::Tensor y;
#ifdef MORE_TORCH_CUDA
      // A captured pass of this size: one replay instead of a launch per layer. Its output
      // buffer is overwritten by the next replay; torch::cat below copies it out first.
      const auto g = graphs.find({&n, size, part.size(2)});
      if (g != graphs.end()) {
        g->second.in.copy_(part);
        g->second.graph->replay();
        y = g->second.out.to(torch::kFloat32);
      }
#endif
      if (!y.defined()) y = netForward(n, part);
      outs.push_back(y.slice(0, 0, real));
    }
    return torch::cat(outs, 0);
  }
#ifdef MORE_TORCH_CUDA
  struct Graph {
    std::unique_ptr<at::cuda::CUDAGraph> graph;
    torch::Tensor in, out;  // the captured pass's static input and output
  };
  std::map<std::tuple<const Network*, int64_t, int64_t>, Graph> graphs;  // by network, pass size, frame
  decltype(at::cuda::graph_pool_handle()) pool{};              // one memory pool for all
  bool have_pool = false;
#endif
#ifdef MORE_TORCH_CUDA
  // A captured grasp pass (gatedMaps) for `states` states in one frame size: its static inputs
  // and outputs.
  struct GraspGraph {
    std::unique_ptr<at::cuda::CUDAGraph> graph;
    torch::Tensor rgb, height, mask, off, out, ids;
  };
  std::map<std::pair<int64_t, int64_t>, GraspGraph> grasp_graphs;  // by states, frame
  int64_t graphs_skipped = 0;  // passes left eager for want of device memory (captureGraph)
  // `pass` as a CUDA graph: captured on a side stream after two eager runs there (cudnn's
  // tuning and lazy initialisation stay out of the graph). The passes of one evaluator run one
  // after another on one stream, so all its graphs share one memory pool.
  template <class Pass>
  std::unique_ptr<at::cuda::CUDAGraph> captureGraph(const Pass& pass) {
    std::lock_guard<std::mutex> one_at_a_time(captureMutex());
    torch::cuda::synchronize();
    c10::cuda::CUDACachingAllocator::emptyCache();
    size_t free_bytes = 0, total_bytes = 0;
    if (cudaMemGetInfo(&free_bytes, &total_bytes) != cudaSuccess ||
        static_cast<double>(free_bytes) < kGraphFreeShare * static_cast<double>(total_bytes)) {
      ++graphs_skipped;  // this pass stays eager
      return nullptr;
    }
    auto graph = std::make_unique<at::cuda::CUDAGraph>();
    {
      c10::cuda::CUDAStreamGuard on(c10::cuda::getStreamFromPool());
      for (int i = 0; i < 2; ++i) pass();
      c10::cuda::getCurrentCUDAStream().synchronize();
      // What the eager runs took from the device (the allocator keeps its blocks until the
      // cache is emptied) is about what the capture's pool will hold: the pass stays eager
      // where the graph and one more eager pass of its size would leave less than
      // kGraphFreeShare of the device free (session 27: the check before the runs alone let
      // fp32 at width 1.0 fill 64 GiB of graph pools, and the next eager pass ran out of memory).
      size_t free_after = 0;
      if (cudaMemGetInfo(&free_after, &total_bytes) != cudaSuccess ||
          static_cast<double>(free_bytes) - 2.0 * static_cast<double>(free_bytes > free_after ? free_bytes - free_after : 0) <
              kGraphFreeShare * static_cast<double>(total_bytes)) {
        ++graphs_skipped;
        return nullptr;
      }
      // The eager runs' cached blocks (cudnn's workspaces among them) go back to the device
      // first: the capture allocates from the graphs' own pool, and an allocation that failed
      // there would make the allocator free cached blocks, which is not allowed while a stream
      // captures. That was `bench nets --precision fp32 --width 1.0` aborting in this capture on
      // an H100 (session 25; LibTorch 2.11); with the cache emptied it ran (session 26).
      c10::cuda::CUDACachingAllocator::emptyCache();
      if (!have_pool) pool = at::cuda::graph_pool_handle(), have_pool = true;
      // Thread-local: another thread's eager work (a replica already serving) does not end
      // this capture.
      graph->capture_begin(pool, cudaStreamCaptureModeThreadLocal);
      pass();
      graph->capture_end();
    }
    torch::cuda::synchronize();
    return graph;
  }
#endif
  // Captures the whole device part of a grasp call (gatedMaps) for `states` states and the
  // frame size as a CUDA graph (cfg.cuda_graphs).
  void captureGrasps(int64_t states, int64_t frame) {
#ifdef MORE_TORCH_CUDA
    if (grasp_graphs.count({states, frame})) return;
    const int64_t n = 224, big = n + 2 * cfg.pad;
    GraspGraph g;
    const torch::TensorOptions o = torch::TensorOptions().device(device);
    g.rgb = torch::zeros({states, n, n, 3}, o.dtype(torch::kUInt8));
    g.height = torch::zeros({states, 1, n, n}, o.dtype(torch::kFloat32));
    g.mask = torch::zeros({states, 1, n, n}, o.dtype(torch::kUInt8));
    if (frame < big) g.off = torch::zeros({states * kGraspAngles, 1, 1, 4}, o.dtype(torch::kFloat32));
    angleGrids(big, false), angleGrids(big, true);  // made (and kept) outside the graph's pool
    const std::function<void(int)> none = [](int) {};
    g.graph = captureGraph([&] { std::tie(g.out, g.ids) = gatedMaps(g.rgb, g.height, g.mask, g.off, frame, true, none); });
    if (!g.graph) return;  // too little device memory: eager calls
    grasp_graphs.emplace(std::make_pair(states, frame), std::move(g));
#else
    (void)states, (void)frame;
    throw std::invalid_argument("nets.cuda_graphs: this build's LibTorch has no CUDA");
#endif
  }
  // Captures network n's forward pass over `size` frame x frame images as a CUDA graph
  // (cfg.cuda_graphs).
  void capture(Network& n, int64_t size, int64_t frame) {
#ifdef MORE_TORCH_CUDA
    if (graphs.count({&n, size, frame})) return;
    Graph g;
    g.in = torch::zeros({size, n.spec().channels, frame, frame}, torch::TensorOptions().device(device).dtype(dtype));
    if (channels_last) g.in = g.in.contiguous(at::MemoryFormat::ChannelsLast);
    g.graph = captureGraph([&] { g.out = n.impl().net->forward(g.in); });
    if (!g.graph) return;  // too little device memory: eager passes
    graphs.emplace(std::make_tuple(&n, size, frame), std::move(g));
#else
    (void)n, (void)size, (void)frame;
    throw std::invalid_argument("nets.cuda_graphs: this build's LibTorch has no CUDA");
#endif
  }
};

kernels::GateSpec gateSpec(const TorchEvalConfig& cfg) {
  kernels::GateSpec g;
  g.gating = cfg.gating;
  g.pad = cfg.pad;
  g.finger_rows = cfg.finger_rows;
  g.finger_free = cfg.finger_free_px;
  return g;
}

TorchEvaluator::TorchEvaluator(std::shared_ptr<Network> gpn, std::shared_ptr<Network> ppn,
                               const TorchEvalConfig& cfg)
    : impl_(std::make_unique<Impl>()) {
  impl_->cfg = cfg;
  impl_->gpn = std::move(gpn);
  impl_->ppn = std::move(ppn);
  if (cfg.device != "cpu" && cfg.device.rfind("cuda", 0) != 0)
    throw std::invalid_argument("device: expected cpu or cuda[:N], got '" + cfg.device + "'");
  if (cfg.device != "cpu" && !torch::cuda::is_available())
    throw std::runtime_error("device " + cfg.device + ": no CUDA device is visible to LibTorch");
  impl_->device = torch::Device(cfg.device);
  if (cfg.max_images < 1 || cfg.cpu_max_images < 1)
    throw std::invalid_argument("max_images and cpu_max_images: expected at least 1");
  if (impl_->device.is_cpu()) {
    setCpuThreads(cfg.cpu_threads);
    impl_->cfg.max_images = std::min(cfg.max_images, cfg.cpu_max_images);
  }
#ifdef MORE_TORCH_CUDA
  if (cfg.own_stream && impl_->device.is_cuda())
    impl_->stream = c10::cuda::getStreamFromPool(false, impl_->device.index());
#endif
  if (cfg.precision == "fp16") impl_->dtype = torch::kHalf;
  else if (cfg.precision == "bf16") impl_->dtype = torch::kBFloat16;
  else if (cfg.precision != "fp32")
    throw std::invalid_argument("precision: expected fp32, fp16 or bf16, got '" + cfg.precision + "'");
  if (impl_->dtype != torch::kFloat32 && impl_->device.is_cpu())
    throw std::invalid_argument("precision " + cfg.precision + ": reduced precision runs on CUDA only");
  if (impl_->gpn && (impl_->gpn->spec().kind != "gpn" || impl_->gpn->spec().channels != 4))
    throw std::invalid_argument("the grasp network must be a 4-channel GPN");
  if (impl_->ppn && (impl_->ppn->spec().kind != "ppn" || impl_->ppn->spec().channels != 2))
    throw std::invalid_argument("the push network must be a 2-channel PPN");
  if (impl_->device.is_cuda()) at::globalContext().setBenchmarkCuDNN(true);
  impl_->channels_last = cfg.channels_last == 2 || (cfg.channels_last == 1 && impl_->device.is_cuda());
  if (impl_->gpn) impl_->prepare(*impl_->gpn, impl_->gpn_mean, impl_->gpn_stdev);
  if (impl_->ppn) impl_->prepare(*impl_->ppn, impl_->ppn_mean, impl_->ppn_stdev);
  if (cfg.finger_check != "published" && cfg.finger_check != "heightmap")
    throw std::invalid_argument("finger_check: expected published or heightmap, got '" + cfg.finger_check + "'");
  if (cfg.finger_rows < 1 || cfg.finger_rows > 41 || cfg.finger_rows % 2 == 0)
    throw std::invalid_argument("finger_rows: expected an odd number in 1..41");
  if (cfg.finger_rows_soft != 0 &&
      (cfg.finger_rows_soft < 1 || cfg.finger_rows_soft >= cfg.finger_rows || cfg.finger_rows_soft % 2 == 0))
    throw std::invalid_argument("finger_rows_soft: expected 0 (none) or an odd number below finger_rows (" +
                                std::to_string(cfg.finger_rows) + "), got " + std::to_string(cfg.finger_rows_soft));
  if (!(cfg.finger_soft_value >= 0 && cfg.finger_soft_value <= 1))
    throw std::invalid_argument("finger_soft_value: expected 0..1");
  if (cfg.poll_us < 0 || cfg.poll_us > 10000)
    throw std::invalid_argument("nets.poll_us: expected 0..10000, got " + std::to_string(cfg.poll_us));
  if (cfg.poll_us > 0 && cfg.blocking_sync)
    throw std::invalid_argument("nets.poll_us and nets.blocking_sync: choose one way to wait for the device");
  if (cfg.finger_free_px < 0 || cfg.finger_free_px > 61)
    throw std::invalid_argument("finger_free_px: expected 0..61");
  if (cfg.image_kernels < 0 || cfg.image_kernels > 2)
    throw std::invalid_argument("image_kernels: expected 0 (never), 1 (on CUDA) or 2 (always), got " +
                                std::to_string(cfg.image_kernels));
  if (!(cfg.window_halve >= 0 && cfg.window_zero >= 0))
    throw std::invalid_argument("window_halve, window_zero: expected shares of 0 or more");
  // The kernels' gate has only the published finger check and window shares.
  const bool published_gate = cfg.finger_check == "published" && cfg.finger_rows_soft == 0 &&
                              cfg.window_halve == TorchEvalConfig{}.window_halve &&
                              cfg.window_zero == TorchEvalConfig{}.window_zero;
  if (cfg.image_kernels == 2 && !published_gate)
    throw std::invalid_argument("image_kernels=2: the kernels' gate has only finger_check published, no "
                                "finger_rows_soft and the published window shares (1/20, 1/10); got finger_check '" + cfg.finger_check +
                                "', window_halve " + std::to_string(cfg.window_halve) + ", window_zero " +
                                std::to_string(cfg.window_zero) + " (use image_kernels=0 or 1)");
  impl_->use_kernels = cfg.image_kernels == 2 || (cfg.image_kernels == 1 && impl_->device.is_cuda() && published_gate);
  if (cfg.render_states && !impl_->use_kernels)
    throw std::invalid_argument("render_states: needs the image kernels (the states are drawn by kernels::rasterize): "
                                "image_kernels=2, or 1 on CUDA with the published gate");
  if (cfg.render_states && (cfg.raster.size < 1 || !(cfg.raster.resolution > 0)))
    throw std::invalid_argument("render_states: the raster view needs a positive size and resolution");
  const int big = 224 + 2 * cfg.pad;
  if (cfg.window != 0 && (cfg.window < 96 || cfg.window % 32 != 0 || (big - cfg.window) % 32 != 0))
    throw std::invalid_argument("window: expected 0 (the whole frame) or a multiple of 32 from 96 whose "
                                "difference to the padded size " + std::to_string(big) + " is a multiple of 32, got " +
                                std::to_string(cfg.window));
}

TorchEvaluator::~TorchEvaluator() {
#ifdef MORE_TORCH_CUDA
  // The graphs' private pools and the cached blocks go back to the device, so that the next
  // evaluator of the process (bench search makes one per row) can capture its own.
  if (impl_->device.is_cuda()) {
    impl_->grasp_graphs.clear();
    impl_->graphs.clear();
    torch::cuda::synchronize();
    c10::cuda::CUDACachingAllocator::emptyCache();
  }
#endif
}

std::string TorchEvaluator::name() const {
  std::string s;
  if (impl_->gpn) s += "gpn resnet" + std::to_string(impl_->gpn->spec().depth) + " w" + std::to_string(impl_->gpn->spec().width).substr(0, 5);
  if (impl_->ppn) s += std::string(s.empty() ? "" : " + ") + "ppn resnet" + std::to_string(impl_->ppn->spec().depth) + " w" + std::to_string(impl_->ppn->spec().width).substr(0, 5);
  s += " " + impl_->cfg.device + " " + impl_->cfg.precision + (impl_->use_kernels ? " image-kernels" : "");
#ifdef MORE_TORCH_CUDA
  if (impl_->stream) s += " own-stream";
  if (impl_->graphs_skipped > 0)
    s += " (" + std::to_string(impl_->graphs_skipped) + " pass sizes without a CUDA graph: device memory)";
#endif
  return s;
}

bool TorchEvaluator::usesImageKernels() const { return impl_->use_kernels; }

bool TorchEvaluator::rendersStates() const {
  return impl_->drawsStates();
}

double TorchEvaluator::timeForward(const std::string& kind, int images, int iterations,
                                   int warmup) {
  Network* net = kind == "gpn" ? impl_->gpn.get() : kind == "ppn" ? impl_->ppn.get() : nullptr;
  if (!net) throw std::invalid_argument("timeForward: no " + kind + " network");
  torch::InferenceMode guard;
  const int64_t big = 224 + 2 * impl_->cfg.pad;
  // In passes of at most max_images, as the evaluator runs them.
  const int64_t chunk = std::min<int64_t>(images, impl_->cfg.max_images);
  torch::Tensor x = torch::rand({chunk, net->spec().channels, big, big},
                                torch::TensorOptions().device(impl_->device).dtype(impl_->dtype));
  if (impl_->channels_last) x = x.contiguous(at::MemoryFormat::ChannelsLast);
  auto sync = [&] {
    if (impl_->device.is_cuda()) torch::cuda::synchronize();
  };
  auto pass = [&] {
    for (int64_t done = 0; done < images; done += chunk)
      net->impl().net->forward(done + chunk <= images ? x : x.slice(0, 0, images - done));
  };
  for (int i = 0; i < warmup; ++i) pass();
  sync();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < iterations; ++i) pass();
  sync();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
         std::max(1, iterations);
}

namespace {

// Sums of `x` ([N, 1, H, W], 0/1 values) over the h x w box whose top-left corner lies `top`
// rows above and `left` columns left of each pixel (zeros outside), from one integral image:
// exact for integer counts (float32 holds every integer below 2^24; 320 x 320 is 102,400), so
// the thresholds decide as a convolution by a box of ones would, without its h x w work per
// pixel.
torch::Tensor boxSums(const torch::Tensor& integral, int64_t h, int64_t w, int64_t top, int64_t left,
                      int64_t pad_top, int64_t pad_left, int64_t height, int64_t width) {
  // integral: [N, 1, P + 1, Q + 1] of the input padded by (pad_top, pad_left) above/left.
  const int64_t r0 = pad_top - top, c0 = pad_left - left;
  auto at = [&](int64_t r, int64_t c) { return integral.narrow(2, r, height).narrow(3, c, width); };
  return at(r0 + h, c0 + w) - at(r0, c0 + w) - at(r0 + h, c0) + at(r0, c0);
}

torch::Tensor integralImage(const torch::Tensor& x, int64_t pad) {
  const torch::Tensor p = F::pad(x, F::PadFuncOptions({pad + 1, pad, pad + 1, pad}));
  return p.cumsum(2).cumsum(3);
}

// A grasp result's best (value, pixel, orientation); none (-1s, value 0) when the value is not
// positive.
void setBest(GraspResult& r, float value, int64_t row, int64_t col, int64_t angle) {
  if (value <= 0) {
    r.value = 0, r.row = r.col = r.angle = -1;
    return;
  }
  r.value = value, r.row = static_cast<int>(row), r.col = static_cast<int>(col), r.angle = static_cast<int>(angle);
}

// With TorchEvalConfig::window w (< big): the top-left corner (row, col) of the w x w window
// of each rotated big x big frame that the GPN sees, for state i at angle a at [i * 16 + a].
// The corners are multiples of 32, the networks' total stride: the window's pixels are the
// full frame's and its features line up with the full frame's, so only the context beyond the
// window's edge is lost. Each window holds the rotated target's box and the finger check's
// reach around it (rows +-reach_rows, columns +-31), unless it meets the frame's edge (beyond
// which both see zeros), and is centred on the target as far as the alignment allows. False
// when some state's target does not fit: that batch runs in the full frame.
bool windowCorners(const std::vector<std::array<int64_t, 4>>& boxes, int64_t pad, int64_t big,
                   int64_t w, int64_t reach_rows, std::vector<std::array<int64_t, 2>>& corners) {
  corners.clear();
  const int64_t middle = (big - w) / 2 / 32 * 32;  // a state without a target: the middle, aligned to 32
  for (const auto& bx : boxes)
    for (int64_t a = 0; a < kGraspAngles; ++a) {
      std::array<int64_t, 2> corner{middle, middle};
      if (bx[0] <= bx[2]) {
        const double phi = rotationToColumns(2 * kPi * a / kGraspAngles);
        double lo[2] = {1e18, 1e18}, hi[2] = {-1e18, -1e18};
        for (double r : {bx[0] - 0.5, bx[2] + 0.5})
          for (double c : {bx[1] - 0.5, bx[3] + 0.5}) {
            double rc[2];
            rotatedPixel(r + pad, c + pad, static_cast<int>(big), phi, rc[0], rc[1]);
            for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], rc[d]), hi[d] = std::max(hi[d], rc[d]);
          }
        for (int d = 0; d < 2; ++d) {
          const double reach = d == 0 ? static_cast<double>(reach_rows) : 31.0;
          const double need0 = std::floor(lo[d]) - reach, need1 = std::ceil(hi[d]) + reach;
          const int64_t best = alignedWindowStart(need0, need1, 0.5 * (lo[d] + hi[d]), w, big);
          if (best < 0) return false;
          corner[d] = best;
        }
      }
      corners.push_back(corner);
    }
  return true;
}

}  // namespace

// The 16 rotations' sampling grids of a big x big image, into (forward) and out of (back)
// the rotated frames: the same for every state, made once per device.
const torch::Tensor& TorchEvaluator::Impl::angleGrids(int64_t big, bool back) {
  torch::Tensor& g = back ? grid_back : grid_fwd;
  if (!g.defined() || g.size(1) != big) {
    std::vector<double> phi_v;
    for (int64_t a = 0; a < kGraspAngles; ++a) phi_v.push_back((back ? -1.0 : 1.0) * rotationToColumns(2 * kPi * a / kGraspAngles));
    const torch::TensorOptions fo = torch::TensorOptions().device(device).dtype(torch::kFloat32);
    g = rotationGrid(torch::tensor(phi_v, torch::kFloat64), big, fo);
  }
  return g;
}

std::vector<GraspResult> TorchEvaluator::evaluateGrasps(const std::vector<GraspQuery>& batch) {
  if (!impl_->gpn) throw std::runtime_error("no grasp network loaded");
  [[maybe_unused]] const auto on_stream = impl_->onOwnStream();
  torch::InferenceMode guard;
  // In chunks of at most max_images / 16 states: each state is 16 images in every step.
  const size_t chunk = std::max<size_t>(1, impl_->cfg.max_images / kGraspAngles);
  impl_->profiled_states += static_cast<int64_t>(batch.size());
  if (batch.size() <= chunk) return impl_->graspChunk(batch);
  std::vector<GraspResult> res;
  for (size_t i = 0; i < batch.size(); i += chunk) {
    const std::vector<GraspQuery> part(batch.begin() + i, batch.begin() + std::min(batch.size(), i + chunk));
    for (GraspResult& r : impl_->graspChunk(part)) res.push_back(std::move(r));
  }
  return res;
}

// The device part of a grasp call, from the uploaded images to the gated maps in the network's
// frames: normalisation, padding, the 16 rotations (into the window with `off`), the GPN and the
// published gating; also the masks as floats. Device ops only, none that waits on the host, so
// that it can be captured as one CUDA graph (`direct`: the network is called as it is, without
// pass splitting or graph lookup).
std::pair<torch::Tensor, torch::Tensor> TorchEvaluator::Impl::gatedMaps(
    const torch::Tensor& rgb_u8, const torch::Tensor& height, const torch::Tensor& mask_u8,
    const torch::Tensor& off, int64_t frame, bool direct, const std::function<void(int)>& mark) {
  Impl& m = *this;
  const int64_t b = rgb_u8.size(0), k = kGraspAngles, pad = m.cfg.pad, big = rgb_u8.size(1) + 2 * pad;
  const bool windowed = off.defined();
  // Each state's images 16 times in a row (repeat_interleave without its host synchronisation).
  auto perAngle = [&](const torch::Tensor& t) {
    std::vector<int64_t> shape = t.sizes().vec(), flat = t.sizes().vec();
    shape.insert(shape.begin() + 1, k);
    flat[0] *= k;
    return t.unsqueeze(1).expand(shape).reshape(flat);
  };
  const torch::Tensor rgb = rgb_u8.permute({0, 3, 1, 2}).to(torch::kFloat32) / 255.0;
  const torch::Tensor ids = mask_u8.to(torch::kFloat32);
  torch::Tensor x = (torch::cat({rgb, height}, 1) - m.gpn_mean) / m.gpn_stdev;
  x = F::pad(x, F::PadFuncOptions({pad, pad, pad, pad}));
  const torch::Tensor ids_p = F::pad(ids, F::PadFuncOptions({pad, pad, pad, pad}));
  mark(0);
  const torch::Tensor grid =
      windowed ? m.angleGrids(big, false).narrow(1, 0, frame).narrow(2, 0, frame).repeat({b, 1, 1, 1}) + off.narrow(3, 0, 2)
               : m.angleGrids(big, false).repeat({b, 1, 1, 1});
  const torch::Tensor xr = rotate(perAngle(x), grid, false);
  mark(1);
  torch::Tensor out = torch::sigmoid(direct ? m.netForward(*m.gpn, xr) : m.forward(*m.gpn, xr));  // [B*16, 1, frame, frame]
  mark(2);
  if (m.cfg.gating) {
    // In the rotated frame the fingers close along the columns: a 13 x 40 window across them
    // counts other objects' pixels (halve above 1/20, zero above 1/10), and 11 x 63 pads with
    // the middle 40 free must not overlap anything.
    const torch::Tensor idr = rotate(perAngle(ids_p), grid, true);
    const torch::Tensor other = (idr > 1.5).to(torch::kFloat32);
    // What the finger check must not touch: any object pixel (published), or with
    // finger_check "heightmap" the pixels higher than the fingertips' depth (the target's top
    // minus grasp_depth), i.e. what the descending fingers would actually hit.
    torch::Tensor any;
    if (m.cfg.finger_check == "heightmap") {
      const torch::Tensor h = x.narrow(1, 3, 1) * m.gpn_stdev.narrow(1, 3, 1) + m.gpn_mean.narrow(1, 3, 1);
      const torch::Tensor on_target = (ids_p == 1.0);
      const torch::Tensor top = torch::where(on_target, h, torch::zeros_like(h)).amax({1, 2, 3}, true);
      const torch::Tensor z0 = (top - m.cfg.grasp_depth).clamp_min(0.001);
      const torch::Tensor obstacle = ((h > z0) & (ids_p > 0.5)).to(torch::kFloat32);
      any = (rotate(perAngle(obstacle), grid, true) > 0.5).to(torch::kFloat32);
    } else {
      any = (idr > 0.5).to(torch::kFloat32);
    }
    const int64_t half = m.cfg.finger_rows / 2, free = m.cfg.finger_free_px;
    const int64_t free0 = (63 - free + 1) / 2;
    const torch::Tensor io = integralImage(other, 31), ia = integralImage(any, 31);
    // The window: rows -6..6, columns -20..19; the pads: rows -half..half, columns -31..31
    // less the free columns -31 + free0 .. -32 + free0 + free.
    const torch::Tensor cnt = boxSums(io, 13, 40, 6, 20, 31, 31, frame, frame);
    // What the two pads of 2 h + 1 rows cover: the 63 columns less the free middle.
    auto padHits = [&](int64_t h) {
      return boxSums(ia, 2 * h + 1, 63, h, 31, 31, 31, frame, frame) -
             boxSums(ia, 2 * h + 1, free, h, 31 - free0, 31, 31, frame, frame);
    };
    const torch::Tensor hit = padHits(half);
    const double area = 13.0 * 40.0;
    torch::Tensor gate = torch::where(cnt > area * m.cfg.window_zero, torch::zeros_like(cnt),
                                      torch::where(cnt > area * m.cfg.window_halve, 0.5 * torch::ones_like(cnt),
                                                   torch::ones_like(cnt)));
    torch::Tensor fingers = (hit < 0.5).to(torch::kFloat32);
    if (m.cfg.finger_rows_soft > 0) {
      // Where the full check fails, the narrower one's pass keeps finger_soft_value.
      const torch::Tensor hit_soft = padHits(m.cfg.finger_rows_soft / 2);
      fingers = fingers + (1.0 - fingers) * (hit_soft < 0.5).to(torch::kFloat32) * m.cfg.finger_soft_value;
    }
    gate = gate * fingers;
    out = out * gate;
  }
  return {out, ids};
}

namespace {

// The target's bounding box in an n x n mask (id 1): row0, col0, row1, col1 (inclusive);
// empty (row0 > row1) where the target has no pixel.
std::array<int64_t, 4> targetBox(const uint8_t* msk, int64_t n) {
  std::array<int64_t, 4> box{n, n, -1, -1};
  for (int64_t r = 0; r < n; ++r) {
    const uint8_t* row = msk + r * n;
    for (int64_t c = 0; c < n; ++c)
      if (row[c] == 1) {
        box[0] = std::min(box[0], r), box[2] = std::max(box[2], r);
        box[1] = std::min(box[1], c), box[3] = std::max(box[3], c);
      }
  }
  return box;
}

// TorchEvaluator::prepareGrasp's work: one state's images in one host buffer of 8 bytes a
// pixel, colour (3) | mask (1) | height (a float32, 4), and the target's box.
struct TorchPreparedGrasp : PreparedGrasp {
  torch::Tensor host;  // uint8 [8 n n]
  int64_t n = 0;
  std::array<int64_t, 4> box{};
};
constexpr int64_t kPreparedBytesPerPixel = 8;

}  // namespace

void TorchEvaluator::prepareGrasp(GraspQuery& q) const {
  const Impl& m = *impl_;
  if (!m.cfg.prepare_grasps || !m.gpn || !q.obs || q.state || q.prepared) return;
  const sim::Observation& o = *q.obs;
  const int64_t n = o.size, area = n * n;
  if (static_cast<int64_t>(o.color.size()) != 3 * area || static_cast<int64_t>(o.mask.size()) != area ||
      static_cast<int64_t>(o.height.size()) != area)
    return;  // left to graspChunk, which reports it
  auto p = std::make_shared<TorchPreparedGrasp>();
  p->n = n;
  p->host = torch::empty({kPreparedBytesPerPixel * area},
                         torch::TensorOptions().dtype(torch::kUInt8).pinned_memory(m.device.is_cuda()));
  uint8_t* dst = p->host.data_ptr<uint8_t>();
  std::memcpy(dst, o.color.data(), 3 * area);
  std::memcpy(dst + 3 * area, o.mask.data(), area);
  std::memcpy(dst + 4 * area, o.height.data(), area * sizeof(float));
  p->box = targetBox(o.mask.data(), n);
  q.prepared = std::move(p);
}

std::vector<GraspResult> TorchEvaluator::Impl::graspChunk(const std::vector<GraspQuery>& batch) {
  if (batch.empty()) return {};
  Impl& m = *this;
  auto t_last = std::chrono::steady_clock::now();
  // With profiling on, each phase is synchronised and timed.
  auto mark = [&](int phase) {
    if (!m.cfg.profile) return;
    if (m.device.is_cuda()) torch::cuda::synchronize();
    const auto now = std::chrono::steady_clock::now();
    m.phase_s[phase] += std::chrono::duration<double>(now - t_last).count();
    t_last = now;
  };
  // Queries with a state instead of an observation (cfg.render_states) are drawn on the device
  // in graspChunkKernels; the images share the observations' size.
  std::vector<int64_t> drawn;
  int64_t n = m.cfg.raster.size;
  for (const GraspQuery& q : batch)
    if (q.obs) {
      n = q.obs->size;
      break;
    }
  const int64_t pad = m.cfg.pad, big = n + 2 * pad;
  const int64_t b = static_cast<int64_t>(batch.size()), k = kGraspAngles;
  // The states' images as they are (colour and mask bytes, heights), copied into pinned host
  // buffers on CUDA and uploaded in one copy each; on the device they become [B, 4, n, n]
  // colour (0..1) and height (m) and [B, 1, n, n] masks. (No torch CPU ops: their thread pool
  // would compete with the tree threads for the cores.) The target's bounding box of each
  // state: the map is truncated to the target, so only that region is rotated back.
  std::vector<std::array<int64_t, 4>> boxes;  // row0, col0, row1, col1 (inclusive); empty: row0 > row1
  bool any_map = false;
  const int64_t area = n * n;
  const torch::TensorOptions host = torch::TensorOptions().pinned_memory(m.device.is_cuda());
  torch::Tensor rgb_h, mask_h, height_h;
  // Every query prepared by its caller (prepareGrasp): one copy of each state's buffer into one
  // device buffer, and the three images are views of it (on the device, so the copies below
  // into a graph's inputs and the uploads of graspChunkKernels stay on the device).
  std::vector<const TorchPreparedGrasp*> prep;
  for (const GraspQuery& q : batch) {
    const auto* p = dynamic_cast<const TorchPreparedGrasp*>(q.prepared.get());
    if (!p || !q.obs || q.state || p->n != n) break;
    prep.push_back(p);
  }
  const bool all_prepared = static_cast<int64_t>(prep.size()) == b;
  if (all_prepared) {
    const torch::Tensor stage =
        torch::empty({b, kPreparedBytesPerPixel * area}, torch::TensorOptions().device(m.device).dtype(torch::kUInt8));
    for (int64_t i = 0; i < b; ++i) {
      stage[i].copy_(prep[i]->host, /*non_blocking=*/true);
      boxes.push_back(prep[i]->box);
      any_map = any_map || batch[i].want_map;
    }
    rgb_h = stage.narrow(1, 0, 3 * area).view({b, n, n, 3});
    mask_h = stage.narrow(1, 3 * area, area).view({b, 1, n, n});
    height_h = stage.narrow(1, 4 * area, 4 * area).view(torch::kFloat32).view({b, 1, n, n});
  } else {
    rgb_h = torch::empty({b, n, n, 3}, host.dtype(torch::kUInt8));
    mask_h = torch::empty({b, 1, n, n}, host.dtype(torch::kUInt8));
    height_h = torch::empty({b, 1, n, n}, host.dtype(torch::kFloat32));
  }
  for (int64_t i = 0; i < b && !all_prepared; ++i) {
    const GraspQuery& q = batch[i];
    any_map = any_map || q.want_map;
    if (!q.obs) {
      if (!q.state) throw std::invalid_argument("grasp batch: a query with neither an observation nor a state");
      if (!m.drawsStates())
        throw std::invalid_argument("grasp batch: a query with a state needs nets.render_states and nets.image_kernels");
      if (n != m.cfg.raster.size)
        throw std::invalid_argument("grasp batch: observations of " + std::to_string(n) + " px beside states drawn at " +
                                    std::to_string(m.cfg.raster.size) + " px");
      drawn.push_back(i);
      boxes.push_back({n, n, -1, -1});  // (drawStates sets it)
      continue;
    }
    if (q.obs->size != n) throw std::invalid_argument("grasp batch: observations must share one size");
    const uint8_t* msk = q.obs->mask.data();
    std::memcpy(rgb_h.data_ptr<uint8_t>() + i * 3 * area, q.obs->color.data(), 3 * area);
    std::memcpy(mask_h.data_ptr<uint8_t>() + i * area, msk, area);
    std::memcpy(height_h.data_ptr<float>() + i * area, q.obs->height.data(), area * sizeof(float));
    boxes.push_back(targetBox(msk, n));
  }
  if (m.use_kernels) return m.graspChunkKernels(batch, boxes, rgb_h, height_h, mask_h, drawn, any_map, mark);
  // Rotation a turns the closing axis (cos theta, sin theta) of (row, col) onto +column. The
  // network sees each whole rotated frame (big x big), or with cfg.window only a window of it
  // around the target (windowCorners): the full frame's grid at (p0 + u, q0 + v) is its grid at
  // (u, v) plus R(phi) (2 q0, 2 p0) / big.
  std::vector<std::array<int64_t, 2>> corners;
  const int64_t w = m.cfg.window;
  const bool windowed = w > 0 && w < big &&
                        windowCorners(boxes, pad, big, w, std::max<int64_t>(6, m.cfg.finger_rows / 2), corners);
  const int64_t frame = windowed ? w : big;
  m.windowed_states += windowed ? b : 0;
  // Per (state, angle) with the window: the grid's move into the window, then the shift out of
  // it, (x, y) each.
  torch::Tensor off_h;
  if (windowed) {
    off_h = torch::empty({b * k, 1, 1, 4}, host.dtype(torch::kFloat32));
    float* offsets = off_h.data_ptr<float>();
    for (int64_t j = 0; j < b * k; ++j) {
      const double phi = rotationToColumns(2 * kPi * (j % k) / kGraspAngles);
      const double tx = 2.0 * corners[j][1] / big, ty = 2.0 * corners[j][0] / big;
      float* o = &offsets[4 * j];
      o[0] = static_cast<float>(std::cos(phi) * tx - std::sin(phi) * ty);
      o[1] = static_cast<float>(std::sin(phi) * tx + std::cos(phi) * ty);
      o[2] = static_cast<float>(static_cast<double>(big - 2 * corners[j][1]) / w - 1);
      o[3] = static_cast<float>(static_cast<double>(big - 2 * corners[j][0]) / w - 1);
    }
  }
  torch::Tensor out, ids, off;  // gated maps [B*16, 1, frame, frame], masks [B, 1, n, n], offsets
#ifdef MORE_TORCH_CUDA
  // A captured pass of the whole device part for this many states (bucketed) and frame: the
  // inputs are copied into its static buffers (the states beyond b keep what they held; their
  // results are dropped) and it is replayed.
  const auto gg = m.grasp_graphs.find({bucketSize(b, m.chunkStates()), frame});
  if (gg != m.grasp_graphs.end()) {
    GraspGraph& g = gg->second;
    g.rgb.narrow(0, 0, b).copy_(rgb_h, /*non_blocking=*/true);
    g.height.narrow(0, 0, b).copy_(height_h, /*non_blocking=*/true);
    g.mask.narrow(0, 0, b).copy_(mask_h, /*non_blocking=*/true);
    if (windowed) g.off.narrow(0, 0, b * k).copy_(off_h, /*non_blocking=*/true);
    mark(0);
    g.graph->replay();
    out = g.out.narrow(0, 0, b * k);
    ids = g.ids.narrow(0, 0, b);
    if (windowed) off = g.off.narrow(0, 0, b * k);
    mark(2);
  }
#endif
  if (!out.defined()) {
    const torch::TensorOptions on_dev = torch::TensorOptions().device(m.device);
    const torch::Tensor rgb = rgb_h.to(on_dev, /*non_blocking=*/true);
    const torch::Tensor height = height_h.to(on_dev, /*non_blocking=*/true);
    const torch::Tensor mask = mask_h.to(on_dev, /*non_blocking=*/true);
    if (windowed) off = off_h.to(on_dev, /*non_blocking=*/true);
    std::tie(out, ids) = m.gatedMaps(rgb, height, mask, off, frame, false, mark);
  }
  const torch::Tensor shift = windowed ? off.narrow(3, 2, 2) : torch::Tensor();  // full frame -> window
  // Back out of the network's frames: a grid of the big frame, or of the window.
  auto toFrame = [&](const torch::Tensor& g) { return windowed ? g * (static_cast<double>(big) / w) + shift : g; };
  mark(3);
  std::vector<GraspResult> res(b);
  if (any_map) {
    // Back to the observation's frame, cropped, truncated to the target: the whole map.
    out = rotate(out, toFrame(m.angleGrids(big, true).repeat({b, 1, 1, 1})), false).view({b, k, big, big});
    out = out.slice(2, pad, pad + n).slice(3, pad, pad + n);
    out = out * (ids == 1.0).to(torch::kFloat32);  // [B, 16, n, n] * [B, 1, n, n]
    out = out.clamp(0.0, 1.0);
    const torch::Tensor flat = out.reshape({b, -1});
    const auto best = flat.max(1);
    m.awaitDevice();
    const torch::Tensor vals = std::get<0>(best).to(torch::kCPU), idx = std::get<1>(best).to(torch::kCPU);
    for (int64_t i = 0; i < b; ++i) {
      GraspResult& r = res[i];
      const int64_t j = idx[i].item<int64_t>();
      setBest(r, vals[i].item<float>(), (j / n) % n, j % n, j / (n * n));
      if (batch[i].want_map) {
        const torch::Tensor mp = out[i].contiguous().to(torch::kCPU);
        r.map.assign(mp.data_ptr<float>(), mp.data_ptr<float>() + mp.numel());
      }
    }
    mark(4);
    return res;
  }
  // Only the target's region: one s x s window per state (s the largest box side of the
  // batch), sampled through the same grid points as the whole map, so the values are the
  // same ones.
  int64_t s = 1;
  for (const auto& bx : boxes)
    if (bx[0] <= bx[2]) s = std::max({s, bx[2] - bx[0] + 1, bx[3] - bx[1] + 1});
  const torch::Tensor& back = m.angleGrids(big, true);
  std::vector<torch::Tensor> crops, crop_masks;
  std::vector<std::array<int64_t, 2>> origin;
  for (int64_t i = 0; i < b; ++i) {
    const auto& bx = boxes[i];
    const int64_t r0 = bx[0] <= bx[2] ? std::clamp<int64_t>((bx[0] + bx[2] + 1 - s) / 2, 0, n - s) : 0;
    const int64_t c0 = bx[0] <= bx[2] ? std::clamp<int64_t>((bx[1] + bx[3] + 1 - s) / 2, 0, n - s) : 0;
    origin.push_back({r0, c0});
    crops.push_back(back.narrow(1, pad + r0, s).narrow(2, pad + c0, s));
    crop_masks.push_back(ids[i].narrow(1, r0, s).narrow(2, c0, s));
  }
  out = rotate(out, toFrame(torch::cat(crops, 0)), false).view({b, k, s, s});
  out = out * (torch::stack(crop_masks) == 1.0).to(torch::kFloat32);
  out = out.clamp(0.0, 1.0);
  const auto best = out.reshape({b, -1}).max(1);
  m.awaitDevice();
  const torch::Tensor vals = std::get<0>(best).to(torch::kCPU), idx = std::get<1>(best).to(torch::kCPU);
  const auto va = vals.accessor<float, 1>();
  const auto ia = idx.accessor<int64_t, 1>();
  for (int64_t i = 0; i < b; ++i) {
    GraspResult& r = res[i];
    const int64_t j = ia[i];
    setBest(r, va[i], origin[i][0] + (j / s) % s, origin[i][1] + j % s, j / (s * s));
  }
  mark(4);
  return res;
}

void TorchEvaluator::Impl::drawStates(const std::vector<GraspQuery>& batch, const std::vector<int64_t>& which,
                                      torch::Tensor& rgb, torch::Tensor& height, torch::Tensor& ids,
                                      std::vector<std::array<int64_t, 4>>& boxes, std::vector<GraspResult>& res) {
  if (!mesh_vertices.defined()) {
    torch::Tensor v, t, r;
    packMeshes(v, t, r);
    mesh_vertices = v.to(device), mesh_triangles = t.to(device), mesh_ranges = r.to(device);
  }
  std::vector<sim::State> states;
  states.reserve(which.size());
  for (int64_t i : which) states.push_back(*batch[i].state);
  torch::Tensor poses, shapes, colors;
  packStates(states, poses, shapes, colors);
  height = kernels::rasterize(mesh_vertices, mesh_triangles, mesh_ranges, poses.to(device), shapes.to(device),
                              colors.to(device), cfg.raster, &ids, &rgb);
  // The target's box of each drawn state (rows and columns holding a pixel of id 1; none:
  // row0 = n > row1 = -1, as graspChunk's).
  const int64_t R = height.size(0), n = height.size(1);
  const torch::Tensor target = ids == 1;
  const torch::Tensor idx = torch::arange(n, torch::TensorOptions().device(device).dtype(torch::kInt64)).expand({R, n});
  const torch::Tensor rows = target.any(2), cols = target.any(1);
  const torch::Tensor box = torch::stack({idx.masked_fill(rows.logical_not(), n).amin(1),
                                          idx.masked_fill(cols.logical_not(), n).amin(1),
                                          idx.masked_fill(rows.logical_not(), -1).amax(1),
                                          idx.masked_fill(cols.logical_not(), -1).amax(1)},
                                         1)
                                .to(torch::kCPU);
  const auto ba = box.accessor<int64_t, 2>();
  bool any_obs = false;
  for (int64_t j = 0; j < R; ++j) {
    boxes[which[j]] = {ba[j][0], ba[j][1], ba[j][2], ba[j][3]};
    any_obs = any_obs || batch[which[j]].want_obs;
  }
  if (!any_obs) return;
  const torch::Tensor hc = height.to(torch::kCPU), ic = ids.to(torch::kCPU), cc = rgb.to(torch::kCPU);
  for (int64_t j = 0; j < R; ++j) {
    if (!batch[which[j]].want_obs) continue;
    auto o = std::make_shared<sim::Observation>();
    o->size = static_cast<int>(n);
    const float* hp = hc[j].data_ptr<float>();
    const uint8_t* ip = ic[j].data_ptr<uint8_t>();
    const uint8_t* cp = cc[j].data_ptr<uint8_t>();
    o->height.assign(hp, hp + n * n);
    o->mask.assign(ip, ip + n * n);
    o->color.assign(cp, cp + 3 * n * n);
    res[which[j]].obs = std::move(o);
  }
}

// A grasp call through kernels/image_ops: rotate_pad (into each frame's window around the
// target with cfg.window, as graspChunk places it), the GPN, unrotate_crop, grasp_reduce (the
// gate after the rotation back, the truncation and the best grasp in one pass).
std::vector<GraspResult> TorchEvaluator::Impl::graspChunkKernels(const std::vector<GraspQuery>& batch,
                                                                 std::vector<std::array<int64_t, 4>>& boxes,
                                                                 const torch::Tensor& rgb_h,
                                                                 const torch::Tensor& height_h,
                                                                 const torch::Tensor& mask_h,
                                                                 const std::vector<int64_t>& drawn, bool any_map,
                                                                 const std::function<void(int)>& mark) {
  Impl& m = *this;
  const int64_t b = rgb_h.size(0), k = kGraspAngles, pad = m.cfg.pad, big = rgb_h.size(1) + 2 * pad;
  std::vector<GraspResult> res(b);
  // The images on the device: the observations uploaded (none when every state is drawn), the
  // drawn states written over their rows.
  const torch::TensorOptions on_dev = torch::TensorOptions().device(m.device);
  const bool all_drawn = static_cast<int64_t>(drawn.size()) == b;
  torch::Tensor rgb_u8 = all_drawn ? torch::empty(rgb_h.sizes(), on_dev.dtype(torch::kUInt8))
                                   : rgb_h.to(on_dev, /*non_blocking=*/true);
  torch::Tensor height = all_drawn ? torch::empty(height_h.sizes(), on_dev.dtype(torch::kFloat32))
                                   : height_h.to(on_dev, /*non_blocking=*/true);
  torch::Tensor ids = all_drawn ? torch::empty({b, rgb_h.size(1), rgb_h.size(2)}, on_dev.dtype(torch::kUInt8))
                                : mask_h.to(on_dev, /*non_blocking=*/true).squeeze(1).contiguous();  // [B, n, n]
  if (!drawn.empty()) {
    torch::Tensor d_rgb, d_height, d_ids;
    m.drawStates(batch, drawn, d_rgb, d_height, d_ids, boxes, res);
    const torch::Tensor rows = torch::tensor(drawn, torch::kInt64).to(m.device);
    rgb_u8.index_copy_(0, rows, d_rgb);
    height.index_copy_(0, rows, d_height.unsqueeze(1));
    ids.index_copy_(0, rows, d_ids);
  }
  std::vector<std::array<int64_t, 2>> corners;
  const int64_t w = m.cfg.window;
  const bool windowed = w > 0 && w < big &&
                        windowCorners(boxes, pad, big, w, std::max<int64_t>(6, m.cfg.finger_rows / 2), corners);
  m.windowed_states += windowed ? b : 0;
  torch::Tensor corner_t;
  if (windowed) {
    corner_t = torch::empty({b * k, 2}, torch::kInt64);
    int64_t* cp = corner_t.data_ptr<int64_t>();
    for (int64_t j = 0; j < b * k; ++j) cp[2 * j] = corners[j][0], cp[2 * j + 1] = corners[j][1];
  }
  const torch::Tensor* cw = windowed ? &corner_t : nullptr;
  const torch::Tensor rgb = rgb_u8.permute({0, 3, 1, 2}).to(torch::kFloat32) / 255.0;
  const torch::Tensor x = ((torch::cat({rgb, height}, 1) - m.gpn_mean) / m.gpn_stdev).contiguous();
  mark(0);
  const torch::Tensor xr = kernels::rotatePad(x, k, pad, 0, cw, windowed ? w : 0);  // [B*16, 4, frame, frame]
  mark(1);
  const torch::Tensor out = torch::sigmoid(m.forward(*m.gpn, xr)).to(torch::kFloat32);  // [B*16, 1, frame, frame]
  mark(2);
  const torch::Tensor maps = kernels::unrotateCrop(out, k, pad, cw, big).clamp(0.0, 1.0);  // [B, 16, n, n]
  torch::Tensor gated;
  const torch::Tensor best = kernels::graspReduce(maps, ids, gateSpec(m.cfg), any_map ? &gated : nullptr);
  mark(3);
  m.awaitDevice();
  const torch::Tensor bc = best.to(torch::kCPU).contiguous();
  const auto ba = bc.accessor<float, 2>();
  for (int64_t i = 0; i < b; ++i) {
    GraspResult& r = res[i];
    setBest(r, ba[i][0], static_cast<int64_t>(ba[i][1]), static_cast<int64_t>(ba[i][2]),
            static_cast<int64_t>(ba[i][3]));
    if (batch[i].want_map) {
      const torch::Tensor mp = gated[i].contiguous().to(torch::kCPU);
      r.map.assign(mp.data_ptr<float>(), mp.data_ptr<float>() + mp.numel());
    }
  }
  mark(4);
  return res;
}

std::vector<std::pair<std::string, double>> TorchEvaluator::graspProfile() const {
  static const char* names[] = {"upload", "rotate", "forward", "gating", "reduce"};
  static_assert(sizeof(names) / sizeof(names[0]) == std::tuple_size<decltype(Impl::phase_s)>::value);
  std::vector<std::pair<std::string, double>> out;
  for (size_t i = 0; i < impl_->phase_s.size(); ++i) out.emplace_back(names[i], impl_->phase_s[i]);
  out.emplace_back("states", static_cast<double>(impl_->profiled_states));
  out.emplace_back("windowed", static_cast<double>(impl_->windowed_states));
  return out;
}

void TorchEvaluator::resetProfile() {
  impl_->phase_s = {};
  impl_->profiled_states = 0;
  impl_->windowed_states = 0;
}

void TorchEvaluator::warmup(int max_states) {
  if (!impl_->device.is_cuda()) return;
  [[maybe_unused]] const auto on_stream = impl_->onOwnStream();
  torch::InferenceMode guard;
  Impl& m = *impl_;
  const int64_t big = 224 + 2 * m.cfg.pad;
  const torch::TensorOptions o = torch::TensorOptions().device(m.device).dtype(torch::kFloat32);
  auto run = [&](Network* net, int64_t step, int64_t most, const std::vector<int64_t>& frames) {
    if (!net) return;
    std::vector<int64_t> done;
    for (int64_t images = step; images <= std::max(step, most); images += step) {
      const int64_t size = bucketSize(std::min<int64_t>(images, m.cfg.max_images), m.cfg.max_images);
      if (std::find(done.begin(), done.end(), size) != done.end()) continue;
      done.push_back(size);
      for (const int64_t frame : frames) {
        m.forward(*net, torch::zeros({size, net->spec().channels, frame, frame}, o));
        if (m.cfg.cuda_graphs) m.capture(*net, size, frame);
      }
    }
  };
  // The GPN runs in the whole frame and, with cfg.window, in the window (graspChunk). With
  // graphs each grasp call's whole device part is captured, per (bucketed) number of states.
  std::vector<int64_t> gpn_frames{big};
  if (m.cfg.window > 0 && m.cfg.window < big) gpn_frames.push_back(m.cfg.window);
  if (m.gpn && m.cfg.cuda_graphs && !m.use_kernels) {
    const int64_t most = std::min<int64_t>(std::max(1, max_states), m.chunkStates());
    std::vector<int64_t> done;
    for (int64_t states = 1; states <= most; ++states) {
      const int64_t size = bucketSize(states, m.chunkStates());
      if (std::find(done.begin(), done.end(), size) != done.end()) continue;
      done.push_back(size);
      for (const int64_t frame : gpn_frames)
        // With a window the whole frame is the fallback: its large passes run eagerly rather
        // than hold graphs of up to 32 x 16 images of 320 x 320 (the device's memory). They are
        // still run once here, so that cudnn's benchmark mode tunes their shapes now and not
        // in the middle of a search.
        if (frame == m.cfg.window || gpn_frames.size() == 1 || size <= kWholeFrameGraphStates)
          m.captureGrasps(size, frame);
        else
          m.forward(*m.gpn, torch::zeros({size * kGraspAngles, m.gpn->spec().channels, frame, frame}, o));
    }
  } else {
    run(m.gpn.get(), kGraspAngles, static_cast<int64_t>(max_states) * kGraspAngles, gpn_frames);
  }
  run(m.ppn.get(), 1, m.cfg.max_images, {big});
  torch::cuda::synchronize();
}

// The PPN's output for every push of the batch, in each push's rotated frame (the push along
// +columns): [P, big, big], windowed and clipped as configured; `phis` gets each rotation.
torch::Tensor TorchEvaluator::Impl::pushOutputs(const std::vector<PushQuery>& batch, std::vector<double>& phis,
                                               int64_t& n) {
  // Each state's mask once, uploaded as bytes (as for grasps); its two channels are made on the
  // device, and each push picks its state's image there.
  n = 0;
  for (const PushQuery& q : batch) {
    if (!q.obs) throw std::invalid_argument("push batch: a query without an observation");
    if (n == 0) n = q.obs->size;
    if (q.obs->size != n) throw std::invalid_argument("push batch: observations must share one size");
  }
  std::vector<int64_t> of_push;
  for (size_t i = 0; i < batch.size(); ++i)
    for (const PushPoint& p : batch[i].pushes) {
      of_push.push_back(static_cast<int64_t>(i));
      phis.push_back(rotationToColumns(p.angle));
    }
  if (of_push.empty()) return {};
  const int64_t area = n * n, states = static_cast<int64_t>(batch.size());
  torch::Tensor mask_h = torch::empty({states, n, n}, torch::TensorOptions().dtype(torch::kUInt8)
                                                         .pinned_memory(device.is_cuda()));
  for (int64_t i = 0; i < states; ++i)
    std::memcpy(mask_h.data_ptr<uint8_t>() + i * area, batch[i].obs->mask.data(), area);
  const int64_t pad = cfg.pad, big = n + 2 * pad;
  const torch::TensorOptions fo = torch::TensorOptions().device(device).dtype(torch::kFloat32);
  const torch::Tensor ids = mask_h.to(torch::TensorOptions().device(device), /*non_blocking=*/true);
  const torch::Tensor dev = torch::stack({ids > 0, ids == 1}, 1).to(torch::kFloat32);  // all objects, target
  torch::Tensor xr;
  if (use_kernels) {
    // Each push's frame straight from its state's image (nearest: the channels are binary);
    // the frames' sources and angles go as host tensors (the kernel's launcher uploads them).
    xr = kernels::rotateFrames(((dev - ppn_mean) / ppn_stdev).contiguous(), torch::tensor(of_push, torch::kInt64),
                               torch::tensor(phis, torch::kFloat64), pad, 0b11);
  } else {
    const torch::Tensor pick = torch::tensor(of_push, torch::kInt64).to(device);
    torch::Tensor x = (dev.index_select(0, pick) - ppn_mean) / ppn_stdev;
    x = F::pad(x, F::PadFuncOptions({pad, pad, pad, pad}));
    xr = rotate(x, rotationGrid(torch::tensor(phis, torch::kFloat64), big, fo), true);
  }
  torch::Tensor out = forward(*ppn, xr).squeeze(1);  // [P, big, big], rotated frame
  if (cfg.max_window) out = F::max_pool2d(out.unsqueeze(1), F::MaxPool2dFuncOptions(7).stride(1).padding(3)).squeeze(1);
  return cfg.clip_pushes ? out.clamp(0.0, cfg.eta) : out;
}

std::vector<std::vector<float>> TorchEvaluator::evaluatePushes(const std::vector<PushQuery>& batch) {
  if (!impl_->ppn) throw std::runtime_error("no push network loaded");
  [[maybe_unused]] const auto on_stream = impl_->onOwnStream();
  torch::InferenceMode guard;
  std::vector<std::vector<float>> res(batch.size());
  for (size_t i = 0; i < batch.size(); ++i) res[i].resize(batch[i].pushes.size());
  std::vector<double> phi_v;
  int64_t n = 0;
  const torch::Tensor t = impl_->pushOutputs(batch, phi_v, n);
  if (!t.defined()) return res;
  const int64_t pad = impl_->cfg.pad, big = n + 2 * pad;
  // Where each start pixel lands in its rotated frame: p = R(-phi) q (normalised
  // coordinates); only those values leave the device.
  std::vector<int64_t> flat;
  int64_t j = 0;
  for (size_t i = 0; i < batch.size(); ++i)
    for (size_t u = 0; u < batch[i].pushes.size(); ++u, ++j) {
      const PushPoint& p = batch[i].pushes[u];
      double pr, pc;
      rotatedPixel(p.row + pad, p.col + pad, static_cast<int>(big), phi_v[j], pr, pc);
      const int64_t row = std::clamp<int64_t>(std::llround(pr), 0, big - 1);
      const int64_t col = std::clamp<int64_t>(std::llround(pc), 0, big - 1);
      flat.push_back((j * big + row) * big + col);
    }
  const torch::Tensor where = torch::tensor(flat, torch::kInt64).to(t.device());
  const torch::Tensor picked = t.reshape({-1}).index_select(0, where);
  impl_->awaitDevice();
  const torch::Tensor vals = picked.to(torch::kCPU).contiguous();
  const float* v = vals.data_ptr<float>();
  j = 0;
  for (size_t i = 0; i < batch.size(); ++i)
    for (size_t u = 0; u < batch[i].pushes.size(); ++u, ++j) res[i][u] = v[j];
  return res;
}

std::vector<float> TorchEvaluator::pushMap(std::shared_ptr<const sim::Observation> obs, double angle) {
  if (!impl_->ppn) throw std::runtime_error("no push network loaded");
  [[maybe_unused]] const auto on_stream = impl_->onOwnStream();
  torch::InferenceMode guard;
  std::vector<double> phi_v;
  int64_t n = 0;
  const torch::Tensor out = impl_->pushOutputs({{obs, {{0, 0, angle}}}}, phi_v, n);
  const int64_t pad = impl_->cfg.pad, big = n + 2 * pad;
  const torch::TensorOptions fo = torch::TensorOptions().device(impl_->device).dtype(torch::kFloat32);
  const torch::Tensor back = rotate(out.unsqueeze(1), rotationGrid(-torch::tensor(phi_v, torch::kFloat64), big, fo), false);
  const torch::Tensor crop = back.squeeze(1)[0].slice(0, pad, pad + n).slice(1, pad, pad + n).contiguous().to(torch::kCPU);
  return {crop.data_ptr<float>(), crop.data_ptr<float>() + crop.numel()};
}

}  // namespace nets
