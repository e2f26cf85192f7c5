// The evaluation interface the search leans on: a batch of observations in, grasp results
// (GPN) or push values (PPN) out. Behind it: the networks, the batching server, and the
// stand-ins for tests (a geometric grasp oracle, a constant push prior).
#pragma once

#include <future>
#include <memory>
#include <string>
#include <vector>

#include "sim/observation.h"

namespace sim {
class State;
}

namespace nets {

/// Grasp orientations of the GPN: angle index a means theta = 2 pi a / kGraspAngles.
constexpr int kGraspAngles = 16;

/// What an evaluator made of one grasp query ahead of its batch (Evaluator::prepareGrasp), on
/// the submitting thread; opaque to everyone but that evaluator.
struct PreparedGrasp {
  virtual ~PreparedGrasp() = default;
};

/// The grasp evaluation of one state.
struct GraspQuery {
  std::shared_ptr<const sim::Observation> obs;
  bool want_map = false;  ///< also return the full [16, H, W] map
  /// Instead of obs, where the evaluator renders states itself (rendersStates()): the state,
  /// drawn by the evaluator with the others of its batch (on the GPU, in one pass).
  std::shared_ptr<const sim::State> state = nullptr;
  bool want_obs = false;  ///< with state: also return the evaluator's drawing (GraspResult::obs)
  /// Set by Evaluator::prepareGrasp; an evaluator that does not know it works from obs.
  std::shared_ptr<const PreparedGrasp> prepared = nullptr;
};

struct GraspResult {
  float value = 0;   ///< max R over the target's pixels and the 16 orientations
  int row = -1;      ///< pixel of the best grasp (row follows x, column y)
  int col = -1;
  int angle = -1;    ///< orientation index of the best grasp, [0, 16)
  std::vector<float> map;  ///< [16][H][W] when requested, else empty
  /// With GraspQuery::state and want_obs: the observation the evaluator drew of the state.
  std::shared_ptr<const sim::Observation> obs = nullptr;
};

/// One push to value: its start pixel and its direction of motion in the image
/// (atan2(d col, d row), i.e. atan2(dy, dx) in the world frame).
struct PushPoint {
  int row = 0, col = 0;
  double angle = 0;
};

/// The PPN evaluation of many pushes of one state.
struct PushQuery {
  std::shared_ptr<const sim::Observation> obs;
  std::vector<PushPoint> pushes;
};

/// A batched evaluator. Implementations say whether they may be called from several threads
/// at once (the batching server may; a network backend is driven by one server thread).
class Evaluator {
 public:
  virtual ~Evaluator() = default;
  /// One result per query, in order.
  virtual std::vector<GraspResult> evaluateGrasps(const std::vector<GraspQuery>& batch) = 0;
  /// One vector of values (one per push, clipped to [0, eta]) per query, in order.
  virtual std::vector<std::vector<float>> evaluatePushes(const std::vector<PushQuery>& batch) = 0;
  /// A short description ("oracle", "gpn resnet18 w0.25 cuda fp16", ...).
  virtual std::string name() const = 0;
  /// True when grasp queries may carry a state instead of an observation (GraspQuery::state).
  virtual bool rendersStates() const { return false; }
  /// The part of a grasp query's work that needs nothing from the rest of its batch (for a
  /// network: the images copied into the buffer the device reads, the target's box), done
  /// now on the calling thread and kept in q.prepared. The batching server calls it in
  /// submitGrasp, so that many callers do it side by side and its one thread is left with
  /// the batch's own work. Safe from many threads at once; the default does nothing.
  virtual void prepareGrasp(GraspQuery& q) const { (void)q; }
};

/// Grasps from one evaluator, pushes from another (e.g. a trained GPN with a constant prior).
class SplitEvaluator : public Evaluator {
 public:
  SplitEvaluator(Evaluator& grasps, Evaluator& pushes) : g_(grasps), p_(pushes) {}
  std::vector<GraspResult> evaluateGrasps(const std::vector<GraspQuery>& b) override {
    return g_.evaluateGrasps(b);
  }
  std::vector<std::vector<float>> evaluatePushes(const std::vector<PushQuery>& b) override {
    return p_.evaluatePushes(b);
  }
  std::string name() const override {
    return &g_ == &p_ ? g_.name() : g_.name() + " + " + p_.name();
  }
  bool rendersStates() const override { return g_.rendersStates(); }
  void prepareGrasp(GraspQuery& q) const override { g_.prepareGrasp(q); }

 private:
  Evaluator& g_;
  Evaluator& p_;
};

/// The asynchronous face of an evaluator: many threads submit single queries and wait on
/// futures. BatchingServer gathers them into batches; DirectEvaluator answers at once.
class AsyncEvaluator {
 public:
  virtual ~AsyncEvaluator() = default;
  virtual std::future<GraspResult> submitGrasp(GraspQuery q) = 0;
  virtual std::future<std::vector<float>> submitPushes(PushQuery q) = 0;
  virtual std::string name() const = 0;
  /// As Evaluator::rendersStates, of what answers the grasp queries.
  virtual bool rendersStates() const { return false; }
};

/// Answers each query at once on the caller's thread with batches of one (the serial
/// baseline). Safe from many threads only if the wrapped evaluator is.
class DirectEvaluator : public AsyncEvaluator {
 public:
  explicit DirectEvaluator(Evaluator& e) : e_(e) {}
  std::future<GraspResult> submitGrasp(GraspQuery q) override {
    std::promise<GraspResult> p;
    p.set_value(std::move(e_.evaluateGrasps({std::move(q)}).front()));
    return p.get_future();
  }
  std::future<std::vector<float>> submitPushes(PushQuery q) override {
    std::promise<std::vector<float>> p;
    p.set_value(std::move(e_.evaluatePushes({std::move(q)}).front()));
    return p.get_future();
  }
  std::string name() const override { return e_.name() + " (direct)"; }
  bool rendersStates() const override { return e_.rendersStates(); }

 private:
  Evaluator& e_;
};

}  // namespace nets
