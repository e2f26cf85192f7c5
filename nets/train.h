// Training of the GPN from grasp attempts (self-supervised: only successful grasps carry reward
// 1; the loss is on the attempted pixels only).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "nets/grasp_data.h"
#include "nets/network.h"

namespace nets {

struct TrainConfig {
  std::string device = "cpu";
  int epochs = 10;
  int batch = 16;               ///< (state, angle) images per step
  double lr = 1e-4;
  double weight_decay = 0.0;
  int pad = 48;
  /// Each (state, angle) image is cropped to a window x window region of its rotated frame
  /// that holds its labelled pixels, placed as the evaluator places its window (corners on
  /// multiples of 32, the networks' stride, and the labels at least 31 px from the edge where
  /// the frame allows): the same pixels and features as the whole frame, less the context
  /// beyond the window. 0: the whole frame. An image whose labels do not fit runs whole.
  int window = 0;
  uint64_t seed = 1;
  int holdout_every = 10;       ///< scenes with index % holdout_every == 0 are held out (0: none)
  double threshold = 0.8;       ///< R_g*: "graspable" for precision and recall
  int max_steps = 0;            ///< stop after this many steps (0: the epochs decide)
  int log_every = 0;            ///< a progress line every this many steps (0: per epoch only)
  double max_seconds = 0;       ///< stop training after this long (0: no limit)
  /// Loss: the mean over attempts run with physics plus collision_weight times the mean over
  /// colliding descents (labelled without physics).
  double collision_weight = 0.5;
  /// Rare positives: each success of a state with k successes (over all its angles) weighs
  /// rarePositiveWeight(k, rare_positives) in the mean over the attempts run with physics, so
  /// that a state whose grasps seldom hold counts about as much as one where most do. 0: off.
  double rare_positives = 0.0;
  /// Keep the network's normalisation (a warm start from a trained checkpoint) instead of
  /// computing it from the training observations.
  bool keep_normalisation = false;
};

struct TrainReport {
  std::vector<double> epoch_loss;  ///< mean training loss per epoch
  double first_loss = 0, last_loss = 0;  ///< mean loss of the first and the last 10 steps
  int steps = 0;
  long long train_attempts = 0, test_attempts = 0;
  long long windowed_items = 0, whole_items = 0;  ///< training (state, angle) images by TrainConfig::window
  long long weighted_successes = 0;  ///< training successes weighing more than 1 (rare_positives)
  double success_weight = 0;         ///< their summed weight
  // Held-out scenes, "value > threshold" against the physics outcome.
  long long tp = 0, fp = 0, fn = 0, tn = 0;
  double precision() const { return tp + fp ? double(tp) / (tp + fp) : 0.0; }
  double recall() const { return tp + fn ? double(tp) / (tp + fn) : 0.0; }
  // The same over the held-out attempts that ran with physics (collision-free descents).
  long long sim_tp = 0, sim_fp = 0, sim_fn = 0, sim_tn = 0;
  double simPrecision() const { return sim_tp + sim_fp ? double(sim_tp) / (sim_tp + sim_fp) : 0.0; }
  double simRecall() const { return sim_tp + sim_fn ? double(sim_tp) / (sim_tp + sim_fn) : 0.0; }
  double seconds = 0;
};

/// The weight of each success in a state with `successes` of them: max(1, rare / successes)
/// (1 when rare <= 0). Throws on a negative or non-finite `rare`.
double rarePositiveWeight(long long successes, double rare);

/// Trains `net` (a GPN) in place on the samples; normalisation is computed from the training
/// samples and stored in the network. `log` receives one line per epoch.
TrainReport trainGpn(Network& net, const std::vector<GraspSample>& samples, const TrainConfig& cfg,
                     const std::function<void(const std::string&)>& log = {});

}  // namespace nets

#include "nets/push_data.h"

namespace nets {

/// One stage of PPN training (method.md: stage 1 batch 8, lr 1e-4, 50 epochs, cosine to 1e-8;
/// stage 2 batch 28, lr 1e-5, 20 epochs). Labels: each push's Q spread over the 3 x 3 patch at
/// its start in the push's rotated frame (pixels inside an object get 0), weighted N(s,a) for
/// searched pushes, 0.001 for rejected ones and 0.0001 for pushes that moved nothing. Loss:
/// Smooth L1 (beta 0.8), the weighted sum over the labelled pixels divided by their number.
struct PpnTrainConfig {
  std::string device = "cpu";
  int epochs = 50;
  int batch = 8;                ///< pushes (rotated images) per step
  double lr = 1e-4;
  double lr_final = 1e-8;       ///< cosine annealing from lr to this (lr_final = lr: constant)
  double beta = 0.8;            ///< Smooth L1
  double eta = 1.2;             ///< labels clipped to [0, eta]; values read as the evaluator does
  int pad = 48;
  uint64_t seed = 1;
  int holdout_every = 10;       ///< scenes with index % holdout_every == 0 are held out (0: none)
  double fraction = 1.0;        ///< train on this share of the training scenes (the data-size ablation)
  /// Searched pushes with fewer visits than this are left out of training and of the held-out
  /// figures (1: every one, the paper's; the collision and thin-air labels always stay).
  int min_visits = 1;
  /// Train only on the states of the trees at most this deep (0: the roots, whose pushes carry
  /// most of the visits; -1: every state, the paper's). The held-out figures keep every depth,
  /// so that runs with other depths compare on the same labels.
  int max_depth = -1;
  double weight_decay = 0.0;    ///< Adam's L2 penalty on the weights (0: none, the paper's)
  /// A listwise ranking term over each state's searched pushes, added to the regression with
  /// this weight (0: off, the paper's loss). A batch is then whole states (their labels
  /// together), and for each state with two or more searched pushes the term is the cross
  /// entropy between softmax(Q / rank_temp) and softmax(value / rank_temp) over those pushes,
  /// the value read as the evaluator reads it (the 7 x 7 max at the start pixel). The
  /// regression alone is dominated by how good a state is; this term sees only which of its
  /// pushes is better.
  double rank_weight = 0.0;
  double rank_temp = 0.1;
  /// With the ranking term, fill each packed batch up to `batch` images with other training
  /// labels of zero weight, so that the network sees one batch shape: cudnn's benchmark mode
  /// tunes its kernels again for every new shape, and whole states make a batch of any size up
  /// to `batch` (session 37's first run on the host spent 314 s on its first 500 steps and 29 s
  /// on the next 420). The fillers count in nothing but batch norm's statistics (they are other
  /// states of the same data). -1: on CUDA only; 0: never; 1: always.
  int fill_batches = -1;
  uint64_t subset_seed = 1;     ///< which scenes that share is (the same for every stage of a run)
  int max_steps = 0;            ///< stop after this many steps (0: the epochs decide)
  int log_every = 0;            ///< a progress line every this many steps (0: per epoch only)
  double max_seconds = 0;       ///< stop after this long (0: no limit)
  bool keep_normalisation = false;  ///< a warm start keeps the checkpoint's normalisation
  /// Resuming: the epochs of this stage already done. The schedule (the cosine and each
  /// epoch's shuffle) goes on from there as if the run had not stopped.
  int first_epoch = 0;
  /// Written after every epoch when set: the network, and Adam's state in checkpoint + ".adam"
  /// (read back when first_epoch > 0).
  std::string checkpoint;
  /// End cleanly before an epoch that would end past this many seconds (0: no limit); unlike
  /// max_seconds, the schedule is not shortened, so a later run can resume it.
  double stop_seconds = 0;
  /// On CUDA, each Adam step as one fused multi-tensor kernel (false: torch::optim::Adam's loop).
  bool fused_adam = true;
};

/// Per epoch: the mean training loss and the held-out figures. val_mae: mean |value - Q| over
/// the held-out searched pushes, the value read as the evaluator reads it (max of the 7 x 7
/// window at the start pixel, clipped to [0, eta]). val_top1: the share of held-out states with
/// two or more searched pushes whose best predicted push is the tree's best by Q; top1_chance:
/// the same share for a push picked at random (ties with the best count). regret: the mean
/// over those states of the best Q less the Q of the best predicted push; regret_chance: the
/// best Q less the states' mean Q (a random pick's regret).
struct PpnEpoch {
  int epoch = 0;
  double train_loss = 0, val_loss = 0, val_mae = 0, val_top1 = 0, lr = 0, seconds = 0;
  double top1_chance = 0, regret = 0, regret_chance = 0;
  /// The same agreement at the tree roots only (depth 0: the states a search decides at, whose
  /// pushes carry most of the visits; deeper states' pushes are mostly labelled by one rollout).
  double root_top1 = 0, root_chance = 0;
  int root_states = 0;
  bool complete = true;  ///< false: a step or time cap cut it short
};

struct PpnTrainReport {
  std::vector<PpnEpoch> epochs;
  double first_loss = 0, last_loss = 0;  ///< mean loss of the first and the last 10 steps
  int steps = 0;
  long long train_labels = 0, test_labels = 0, train_states = 0, test_states = 0;
  int train_scenes = 0, test_scenes = 0;
  int epochs_done = 0;          ///< of the stage, counting a resumed run's earlier epochs
  double seconds = 0;
};

/// Trains `net` (a PPN) in place on push records (collect mcts); `on_epoch` gets each epoch's
/// figures, `log` the progress lines.
PpnTrainReport trainPpn(Network& net, const std::vector<PushRecord>& records, const PpnTrainConfig& cfg,
                        const std::function<void(const PpnEpoch&)>& on_epoch = {},
                        const std::function<void(const std::string&)>& log = {});

/// The held-out figures of `net` (a PPN, left as it is) on every record: each scene held out,
/// cfg's min_visits, pad, eta, beta and device apply; the loss figures use cfg's beta. Returns
/// them as epoch 0; `report` (if given) gets the label and state counts.
PpnEpoch evaluatePpn(Network& net, const std::vector<PushRecord>& records, const PpnTrainConfig& cfg,
                     PpnTrainReport* report = nullptr);

}  // namespace nets
