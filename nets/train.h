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
  uint64_t seed = 1;
  int holdout_every = 10;       ///< scenes with index % holdout_every == 0 are held out (0: none)
  double threshold = 0.8;       ///< R_g*: "graspable" for precision and recall
  int max_steps = 0;            ///< stop after this many steps (0: the epochs decide)
  int log_every = 0;            ///< a progress line every this many steps (0: per epoch only)
  double max_seconds = 0;       ///< stop training after this long (0: no limit)
  /// Loss: the mean over attempts run with physics plus collision_weight times the mean over
  /// colliding descents (labelled without physics).
  double collision_weight = 0.5;
  /// Keep the network's normalisation (a warm start from a trained checkpoint) instead of
  /// computing it from the training observations.
  bool keep_normalisation = false;
};

struct TrainReport {
  std::vector<double> epoch_loss;  ///< mean training loss per epoch
  double first_loss = 0, last_loss = 0;  ///< mean loss of the first and the last 10 steps
  int steps = 0;
  long long train_attempts = 0, test_attempts = 0;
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

/// Trains `net` (a GPN) in place on the samples; normalisation is computed from the training
/// samples and stored in the network. `log` receives one line per epoch.
TrainReport trainGpn(Network& net, const std::vector<GraspSample>& samples, const TrainConfig& cfg,
                     const std::function<void(const std::string&)>& log = {});

}  // namespace nets
