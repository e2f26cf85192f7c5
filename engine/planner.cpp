#include "engine/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <future>
#include <numeric>

namespace engine {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The observed state's grasp value: from the cache, else asked for; `meanwhile` (if any) runs
// while the answer is on its way (not where it is known at once).
nets::GraspResult evaluateRoot(const SearchContext& ctx, const robot::Observed& o,
                               std::shared_ptr<const sim::Observation>& obs, int& evals,
                               const std::function<void()>& meanwhile = {}) {
  obs = std::make_shared<const sim::Observation>(o.image);
  nets::GraspResult g;
  if (ctx.grasps->find(o.state.hash(), g)) return g;
  std::future<nets::GraspResult> f = ctx.gpn->submitGrasp({obs, false});
  if (meanwhile && f.wait_for(std::chrono::seconds(0)) != std::future_status::ready) meanwhile();
  g = f.get();
  ++evals;
  ctx.grasps->insert(o.state.hash(), g);
  return g;
}

class SearchPlanner : public Planner {
 public:
  SearchPlanner(const SearchConfig& cfg, const SearchContext& ctx, uint64_t seed)
      : cfg_(cfg), ctx_(ctx), search_(cfg, ctx), seed_(seed) {}
  Plan plan(const robot::Observed& o) override {
    const auto t0 = std::chrono::steady_clock::now();
    Plan p;
    std::shared_ptr<const sim::Observation> obs;
    const uint64_t seed = seed_ + 1000003ULL * step_;  // run() is given the next one too (search.ponder)
    // search.sample_ahead: the root's candidates sampled while its grasp value is on its way
    // (for nothing where the root turns out graspable).
    std::vector<PushCandidate> root_cands;
    bool sampled = false;
    p.root_grasp = evaluateRoot(ctx_, o, obs, p.stats.grasp_evals, [&] {
      if (!cfg_.sample_ahead) return;
      root_cands = search_.candidates(o.state, *obs, seed);
      sampled = true;
    });
    searched_ = false;
    if (p.root_grasp.value > cfg_.grasp_threshold) {
      p.action.kind = robot::Action::Kind::Grasp;
      p.action.grasp = graspFromResult(p.root_grasp, ctx_.renderer->workspace());
      p.score = p.root_grasp.value;
    } else {
      const SearchResult r = search_.run(o.state, obs, p.root_grasp, seed, sampled ? &root_cands : nullptr,
                                           seed_ + 1000003ULL * (step_ + 1));
      searched_ = true;
      p.stats.search = r.stats;
      p.stats.grasp_evals += r.stats.grasp_evals;
      p.stats.push_evals += r.stats.push_evals;
      if (r.found) {
        p.action.kind = robot::Action::Kind::Push;
        p.action.push = r.push.push;
        p.push = r.push;
        p.score = r.score;
      } else if (p.root_grasp.angle >= 0) {
        // No push leads anywhere: try the best grasp there is.
        p.action.kind = robot::Action::Kind::Grasp;
        p.action.grasp = graspFromResult(p.root_grasp, ctx_.renderer->workspace());
      } else {
        p.stuck = true;
      }
    }
    ++step_;
    p.stats.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return p;
  }
  std::string name() const override { return cfg_.method; }
  const Tree* lastTree() const override { return searched_ ? &search_.tree() : nullptr; }
  const SearchRules* rules() const override { return &search_.rules(); }

 private:
  SearchConfig cfg_;
  SearchContext ctx_;
  TreeSearch search_;
  uint64_t seed_;
  uint64_t step_ = 0;
  bool searched_ = false;
};

class PpnPlanner : public Planner {
 public:
  PpnPlanner(const SearchConfig& cfg, const SearchContext& ctx, uint64_t seed)
      : cfg_(cfg), ctx_(ctx), seed_(seed) {}
  Plan plan(const robot::Observed& o) override {
    const auto t0 = std::chrono::steady_clock::now();
    Plan p;
    std::shared_ptr<const sim::Observation> obs;
    p.root_grasp = evaluateRoot(ctx_, o, obs, p.stats.grasp_evals);
    if (p.root_grasp.value > cfg_.grasp_threshold) {
      p.action.kind = robot::Action::Kind::Grasp;
      p.action.grasp = graspFromResult(p.root_grasp, ctx_.renderer->workspace());
      p.score = p.root_grasp.value;
    } else {
      const auto cands = samplePushes(*obs, ctx_.renderer->workspace(),
                                      (seed_ + 1000003ULL * step_) ^ o.state.hash(), cfg_.sampler);
      if (cands.empty()) {
        p.stuck = true;
      } else {
        std::vector<nets::PushPoint> pts;
        for (const PushCandidate& c : cands) pts.push_back({c.start.row, c.start.col, c.angle});
        const std::vector<float> v = ctx_.ppn->submitPushes({obs, pts}).get();
        ++p.stats.push_evals;
        const size_t best = validBest(o.state, cands, v, p.stats.search);
        p.action.kind = robot::Action::Kind::Push;
        p.action.push = cands[best].push;
        p.push = cands[best];
        p.score = v[best];
      }
    }
    ++step_;
    p.stats.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return p;
  }
  std::string name() const override { return "ppn"; }

 private:
  // The candidate to push: the best value, or with search.ppn_valid_pushes the best of those
  // the tree would keep (tried in value order, ties in sampling order, at most rollout_tries;
  // the best value where all of them are rejected). `stats` counts the pushes simulated and
  // rejected.
  size_t validBest(const sim::State& state, const std::vector<PushCandidate>& cands,
                   const std::vector<float>& v, SearchStats& stats) const {
    std::vector<size_t> order(v.size());
    std::iota(order.begin(), order.end(), size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] > v[b]; });
    if (!cfg_.ppn_valid_pushes || !ctx_.pool || !ctx_.transitions) return order.front();
    sim::SimPool::Lease world = ctx_.pool->acquire();
    const size_t tries = std::min(order.size(), static_cast<size_t>(cfg_.rollout_tries));
    const size_t misses0 = ctx_.transitions->misses();
    size_t pick = order.front();
    for (size_t t = 0; t < tries; ++t) {
      const auto tr = ctx_.transitions->get(state, cands[order[t]].push, *world);
      if (!rejectedTransition(*tr)) {
        pick = order[t];
        break;
      }
      ++stats.rejected;
    }
    stats.simulated += static_cast<long long>(ctx_.transitions->misses() - misses0);
    return pick;
  }

  SearchConfig cfg_;
  SearchContext ctx_;
  uint64_t seed_;
  uint64_t step_ = 0;
};

}  // namespace

sim::Grasp graspFromResult(const nets::GraspResult& g, const sim::Workspace& ws) {
  sim::Grasp out;
  sim::pixelToWorld(ws, {g.row, g.col}, out.x, out.y);
  out.theta = 2 * kPi * g.angle / nets::kGraspAngles;
  return out;
}

std::unique_ptr<Planner> makePlanner(const SearchConfig& cfg, const SearchContext& ctx,
                                     uint64_t seed) {
  if (searchMethod(cfg) == Method::Ppn) return std::make_unique<PpnPlanner>(cfg, ctx, seed);
  return std::make_unique<SearchPlanner>(cfg, ctx, seed);
}

}  // namespace engine
