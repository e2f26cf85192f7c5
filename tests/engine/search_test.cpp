#include "engine/search.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>

#include "engine/episode.h"
#include "engine/planner.h"
#include "nets/batching_server.h"
#include "nets/grasp_oracle.h"
#include "robot/sim_executor.h"
#include "sim/renderer.h"
#include "tests/sim/test_scenes.h"
#include "tests/test_paths.h"

namespace engine {
namespace {

using sim::ShapeType;
using sim::testing::object;

// A planning set-up over the geometric oracle.
struct Rig {
  explicit Rig(SearchConfig c, bool batched = false, double wait_ms = 1.0)
      : cfg(c), pool(c.threads, sim::SimConfig{}), renderer(sim::Workspace{}), direct(oracle) {
    if (batched) server = std::make_unique<nets::BatchingServer>(
                     std::vector<nets::Evaluator*>{&oracle}, nets::ServerConfig{16, wait_ms});
    ctx.pool = &pool;
    ctx.renderer = &renderer;
    ctx.gpn = ctx.ppn = server ? static_cast<nets::AsyncEvaluator*>(server.get()) : &direct;
    ctx.transitions = &transitions;
    ctx.grasps = &grasps;
  }
  SearchConfig cfg;
  sim::SimPool pool;
  sim::Renderer renderer;
  nets::OracleEvaluator oracle;
  nets::DirectEvaluator direct;
  std::unique_ptr<nets::BatchingServer> server;
  TransitionCache transitions;
  GraspCache grasps;
  SearchContext ctx;
};

// The target cube blocked on -x, +x and +y by cubes; -y is free. No grasp exists until the
// +y cube is pushed aside.
std::shared_ptr<const sim::Scene> blockedCase() {
  return sim::testing::scene({object(ShapeType::Cube, 0.50, 0.0),
                              object(ShapeType::Cube, 0.454, 0.0),
                              object(ShapeType::Cube, 0.546, 0.0),
                              object(ShapeType::Cube, 0.50, 0.046)});
}

SearchConfig config(const char* method, int budget, int threads = 1) {
  SearchConfig c;
  c.method = method;
  c.budget = budget;
  c.threads = threads;
  return c;
}

// One search from the blocked case's resting state.
SearchResult searchBlocked(TreeSearch& search, Rig& rig, uint64_t seed) {
  robot::SimExecutor exec(blockedCase(), sim::SimConfig{});
  const robot::Observed o = exec.observe();
  return search.run(o.state, std::make_shared<const sim::Observation>(o.image),
                    rig.oracle.evaluate(o.image, false), seed);
}

TEST(Search, SingleCubeIsGraspedAtOnce) {
  for (const char* m : {"mcts", "more", "ppn"}) {
    Rig rig(config(m, 10));
    robot::SimExecutor exec(sim::testing::scene({object(ShapeType::Cube, 0.5, 0.0)}),
                            sim::SimConfig{});
    auto planner = makePlanner(rig.cfg, rig.ctx, 7);
    const EpisodeResult ep = runEpisode(*planner, exec, {16});
    EXPECT_TRUE(ep.success) << m;
    EXPECT_EQ(ep.actions, 1) << m;
    EXPECT_EQ(ep.pushes, 0) << m;
    EXPECT_EQ(ep.end, "retrieved");
  }
}

TEST(Search, BlockedTargetIsFreedByTheFirstPush) {
  for (const char* m : {"mcts", "more"}) {
    Rig rig(config(m, 50));
    robot::SimExecutor exec(blockedCase(), sim::SimConfig{});
    const robot::Observed before = exec.observe();
    ASSERT_LT(rig.oracle.evaluate(before.image, false).value, 0.8) << "the case is not blocked";
    auto planner = makePlanner(rig.cfg, rig.ctx, 3);
    const Plan p = planner->plan(before);
    ASSERT_EQ(p.action.kind, robot::Action::Kind::Push) << m;
    const robot::Outcome o = exec.execute(p.action);
    ASSERT_TRUE(o.executed);
    const robot::Observed after = exec.observe();
    const nets::GraspResult g = rig.oracle.evaluate(after.image, false);
    EXPECT_GT(g.value, 0.8) << m << ": the chosen push did not free the target";
    // And the physics grasp of the oracle's best pose holds it.
    const robot::Outcome grasp = exec.execute(
        {robot::Action::Kind::Grasp, {}, graspFromResult(g, sim::Workspace{})});
    EXPECT_TRUE(grasp.target_held) << m;
  }
}

// Push values that favour pushes toward +x starting far along x: with a cube near the +x
// border, its push out of the workspace is the best-valued candidate.
class TowardPlusX : public nets::Evaluator {
 public:
  std::vector<nets::GraspResult> evaluateGrasps(const std::vector<nets::GraspQuery>& b) override {
    return std::vector<nets::GraspResult>(b.size());
  }
  std::vector<std::vector<float>> evaluatePushes(const std::vector<nets::PushQuery>& b) override {
    std::vector<std::vector<float>> out;
    for (const nets::PushQuery& q : b) {
      std::vector<float> v;
      for (const nets::PushPoint& p : q.pushes)
        v.push_back(static_cast<float>(p.row / 224.0 + 2 * std::max(0.0, std::cos(p.angle))));
      out.push_back(std::move(v));
    }
    return out;
  }
  std::string name() const override { return "toward +x"; }
};

// search.ppn_valid_pushes: the PPN policy skips a push the tree would reject (here one that
// pushes a cube out of the workspace) for the best-valued push the tree keeps; without it the
// policy pushes at the best value.
TEST(Search, PpnPolicyPushesOnlyWhereTheTreeWould) {
  auto scene = sim::testing::scene({object(ShapeType::Cube, 0.50, 0.0), object(ShapeType::Cube, 0.454, 0.0),
                                    object(ShapeType::Cube, 0.546, 0.0), object(ShapeType::Cube, 0.50, 0.046),
                                    object(ShapeType::Cube, 0.68, 0.12)});
  robot::SimExecutor exec(scene, sim::SimConfig{});
  const robot::Observed o = exec.observe();
  TowardPlusX values;
  auto planWith = [&](bool valid) {
    SearchConfig c = config("ppn", 1);
    c.ppn_valid_pushes = valid;
    Rig rig(c);
    nets::DirectEvaluator pushes(values);
    rig.ctx.ppn = &pushes;
    return makePlanner(rig.cfg, rig.ctx, 5)->plan(o);
  };
  auto rejectedHere = [&](const sim::Push& push) {
    sim::World w(sim::SimConfig{});
    w.load(scene);
    w.restore(o.state);
    Transition t;
    t.report = w.push(push);
    return rejectedTransition(t);
  };
  const Plan best = planWith(false);
  ASSERT_EQ(best.action.kind, robot::Action::Kind::Push) << "the target is not blocked";
  EXPECT_EQ(best.stats.search.simulated, 0);
  ASSERT_TRUE(rejectedHere(best.action.push)) << "the best-valued push is not the one out of the workspace";
  const Plan valid = planWith(true);
  ASSERT_EQ(valid.action.kind, robot::Action::Kind::Push);
  EXPECT_FALSE(rejectedHere(valid.action.push));
  EXPECT_LT(valid.score, best.score);
  EXPECT_GE(valid.stats.search.rejected, 1);
  EXPECT_EQ(valid.stats.search.simulated, valid.stats.search.rejected + 1);
}

// Searches the blocked case through the server and checks that the search leaves no virtual
// loss behind and that its push frees the target in physics; returns the search's result.
SearchResult searchAndFree(const SearchConfig& c, uint64_t seed) {
  Rig rig(c, true);
  TreeSearch search(c, rig.ctx);
  robot::SimExecutor exec(blockedCase(), sim::SimConfig{});
  const SearchResult r = searchBlocked(search, rig, seed);
  EXPECT_TRUE(r.found);
  if (!r.found) return r;
  EXPECT_EQ(search.outstandingVirtualLoss(), 0);
  EXPECT_LE(r.stats.iterations, c.budget);
  EXPECT_GT(r.stats.rollout_steps, 0);
  EXPECT_TRUE(exec.execute({robot::Action::Kind::Push, r.push.push, {}}).executed);
  EXPECT_GT(rig.oracle.evaluate(exec.observe().image, false).value, 0.8) << "the chosen push did not free the target";
  return r;
}

// Random rollouts simulated whole before their grasp values are read (two threads through the
// server) still free the blocked target, and leave no virtual loss behind.
TEST(Search, RolloutsSimulatedAheadFreeTheBlockedTarget) {
  SearchConfig c = config("mcts", 50, 2);
  c.rollout_ahead = 1;
  c.leaf_ahead = 0;
  c.pending = 2;
  EXPECT_EQ(searchAndFree(c, 3).stats.leaves_ahead, 0);
}

// Leaves' rollouts simulated before the leaves' own grasp values come back (search.leaf_ahead),
// for both rollout kinds, through the server with pending leaves: the same, and the speculation
// is counted.
TEST(Search, LeafRolloutsAheadFreeTheBlockedTarget) {
  for (const char* m : {"mcts", "more"}) {
    SCOPED_TRACE(m);
    SearchConfig c = config(m, 40, 3);
    c.leaf_ahead = 1;
    c.pending = 2;
    const SearchResult r = searchAndFree(c, 5);
    EXPECT_GT(r.stats.leaves_ahead, 0);
    EXPECT_LE(r.stats.chains_unused, r.stats.leaves_ahead);
  }
}

// MORE's greedy rollouts read ahead give the rewards of the step-by-step rollouts, so with one
// thread the search is the same: the same push, score, iterations and backed-up tree. Both
// ways ahead: the leaves' rollouts before the leaves' values (leaf_ahead), and the rollouts
// whole before their grasp values (rollout_ahead with greedy_ahead).
TEST(Search, GreedyRolloutsAheadChangeNoDecision) {
  for (const bool leaf : {true, false})
  for (const int budget : {12, 30}) {
    SCOPED_TRACE(leaf ? "leaf_ahead" : "rollout_ahead");
    SearchConfig a = config("more", budget), b = a;
    a.leaf_ahead = 0;
    a.rollout_ahead = 0;
    b.leaf_ahead = leaf ? 2 : 0;
    b.rollout_ahead = leaf ? 0 : 2;
    b.greedy_ahead = true;
    Rig ra(a), rb(b);
    TreeSearch sa(a, ra.ctx), sb(b, rb.ctx);
    const SearchResult x = searchBlocked(sa, ra, 9), y = searchBlocked(sb, rb, 9);
    ASSERT_TRUE(x.found);
    ASSERT_TRUE(y.found);
    EXPECT_EQ(x.stats.leaves_ahead, 0);
    EXPECT_EQ(y.stats.leaves_ahead > 0, leaf);
    EXPECT_EQ(x.child, y.child) << budget;
    EXPECT_EQ(x.score, y.score) << budget;
    EXPECT_EQ(x.stats.iterations, y.stats.iterations) << budget;
    // Answered directly, each grasp value is back before the next push: a graspable state
    // ends its chain there, and a terminal leaf's chain is never simulated.
    EXPECT_EQ(y.stats.rollout_steps, x.stats.rollout_steps) << budget;
    ASSERT_EQ(sa.tree().size(), sb.tree().size()) << budget;
    for (int i = 0; i < sa.tree().size(); ++i) {
      EXPECT_EQ(sa.tree().node(i).visits, sb.tree().node(i).visits) << budget << " node " << i;
      EXPECT_EQ(static_cast<int>(sa.tree().node(i).status), static_cast<int>(sb.tree().node(i).status)) << i;
    }
  }
}

TEST(Search, VirtualLossReturnsToZero) {
  for (const char* vl : {"visits", "weighted"})
    for (const char* m : {"mcts", "more"}) {
      SearchConfig c = config(m, 24, 3);
      c.pending = 2;
      c.virtual_loss = vl;
      Rig rig(c, true);
      TreeSearch search(c, rig.ctx);
      const SearchResult r = searchBlocked(search, rig, 11);
      EXPECT_TRUE(r.found);
      EXPECT_EQ(search.outstandingVirtualLoss(), 0) << m << " " << vl;
      EXPECT_GE(r.stats.iterations, 1);
      EXPECT_LE(r.stats.iterations, c.budget);
      // N(s) of the root is the number of rollouts backed up.
      EXPECT_EQ(search.tree().node(0).node_visits, r.stats.iterations);
    }
}

TEST(Search, OneThreadAndASeedRepeatExactly) {
  for (const char* m : {"mcts", "more"}) {
    std::vector<std::vector<double>> runs;
    for (int k = 0; k < 2; ++k) {
      Rig rig(config(m, 20));
      robot::SimExecutor exec(blockedCase(), sim::SimConfig{});
      auto planner = makePlanner(rig.cfg, rig.ctx, 5);
      std::vector<double> seq;
      runEpisode(*planner, exec, {4}, [&](const StepRecord& r, const robot::Observed&, const Planner&) {
        const robot::Action& a = r.plan.action;
        seq.insert(seq.end(), {double(a.kind == robot::Action::Kind::Push), a.push.x0, a.push.y0,
                               a.push.x1, a.push.y1, a.grasp.x, a.grasp.y, a.grasp.theta,
                               double(r.plan.stats.search.iterations)});
      });
      runs.push_back(seq);
    }
    ASSERT_FALSE(runs[0].empty());
    EXPECT_EQ(runs[0], runs[1]) << m;
  }
}

// search.sample_ahead: plain MCTS samples a leaf's candidates while its grasp value is on its
// way through the server, and the search is the one without it; an evaluator answering
// directly has the value already, so nothing is sampled ahead there.
TEST(Search, CandidatesSampledAheadChangeNoSearch) {
  SearchConfig on = config("mcts", 30), off = on;
  off.sample_ahead = false;
  Rig a(on, true), b(off, true), direct(on);
  TreeSearch sa(on, a.ctx), sb(off, b.ctx), sd(on, direct.ctx);
  const SearchResult ra = searchBlocked(sa, a, 4), rb = searchBlocked(sb, b, 4), rd = searchBlocked(sd, direct, 4);
  ASSERT_TRUE(ra.found);
  ASSERT_TRUE(rb.found);
  EXPECT_EQ(ra.push.start.row, rb.push.start.row);
  EXPECT_EQ(ra.push.start.col, rb.push.start.col);
  EXPECT_EQ(ra.push.angle, rb.push.angle);
  EXPECT_EQ(ra.score, rb.score);
  EXPECT_EQ(ra.stats.iterations, rb.stats.iterations);
  EXPECT_EQ(ra.stats.grasp_evals, rb.stats.grasp_evals);
  EXPECT_EQ(ra.stats.nodes, rb.stats.nodes);
  EXPECT_GT(ra.stats.sampled_ahead, 0);  // the server waits up to 1 ms for a fuller batch
  EXPECT_EQ(rb.stats.sampled_ahead, 0);
  EXPECT_EQ(rd.stats.sampled_ahead, 0);
  EXPECT_EQ(sa.outstandingVirtualLoss(), 0);
  // The planners sample the root's candidates while its grasp value is on its way: the same
  // plan, for both search kinds.
  for (const char* m : {"mcts", "more"}) {
    SearchConfig pon = config(m, 30), poff = pon;
    poff.sample_ahead = false;
    // A 20 ms wait for a fuller batch: the root's value cannot come back before the sampling
    // starts, even on a loaded machine (with 1 ms it did once, under ctest -j2).
    Rig x(pon, true, 20.0), y(poff, true);
    robot::SimExecutor exec(blockedCase(), sim::SimConfig{});
    const robot::Observed o = exec.observe();
    const Plan px = makePlanner(pon, x.ctx, 6)->plan(o), py = makePlanner(poff, y.ctx, 6)->plan(o);
    EXPECT_EQ(px.action.kind, py.action.kind) << m;
    EXPECT_EQ(px.push.start.row, py.push.start.row) << m;
    EXPECT_EQ(px.push.start.col, py.push.start.col) << m;
    EXPECT_EQ(px.push.angle, py.push.angle) << m;
    EXPECT_EQ(px.score, py.score) << m;
    EXPECT_EQ(px.stats.search.iterations, py.stats.search.iterations) << m;
    EXPECT_GE(px.stats.search.sampled_ahead, 1) << m;  // the root at least
    EXPECT_EQ(py.stats.search.sampled_ahead, 0) << m;
  }
}

// An evaluator that draws states itself (as nets.render_states does on the GPU), here with the
// CPU renderer, before the oracle values them.
class DrawingOracle : public nets::Evaluator {
 public:
  explicit DrawingOracle(nets::OracleEvaluator& o) : o_(o) {}
  std::vector<nets::GraspResult> evaluateGrasps(const std::vector<nets::GraspQuery>& batch) override {
    std::vector<nets::GraspQuery> seen = batch;
    std::vector<nets::GraspResult> res;
    for (nets::GraspQuery& q : seen)
      if (!q.obs) {
        EXPECT_TRUE(q.state);
        q.obs = std::make_shared<const sim::Observation>(renderer_.render(*q.state));
        ++drawn;
      }
    res = o_.evaluateGrasps(seen);
    for (size_t i = 0; i < res.size(); ++i)
      if (batch[i].want_obs) res[i].obs = seen[i].obs;
    return res;
  }
  std::vector<std::vector<float>> evaluatePushes(const std::vector<nets::PushQuery>& batch) override {
    for (const nets::PushQuery& q : batch) EXPECT_TRUE(q.obs);
    return o_.evaluatePushes(batch);
  }
  std::string name() const override { return "drawing oracle"; }
  bool rendersStates() const override { return true; }
  int drawn = 0;

 private:
  nets::OracleEvaluator& o_;
  sim::Renderer renderer_;
};

// With an evaluator that draws the states, the search sends states where nothing needs their
// observation first, takes the drawings back for push sampling, and finds what it finds with
// its own rendering.
TEST(Search, LeavesDrawnByTheEvaluatorGiveTheSameSearch) {
  struct Case {
    const char* method;
    int ahead;
  };
  for (const Case c : {Case{"mcts", 0}, Case{"mcts", 2}, Case{"more", 0}}) {
    SearchConfig cfg = config(c.method, 20);
    cfg.rollout_ahead = c.ahead;
    Rig plain(cfg), drawing(cfg);
    DrawingOracle draw(drawing.oracle);
    nets::DirectEvaluator direct(draw);
    drawing.ctx.gpn = drawing.ctx.ppn = &direct;
    TreeSearch a(cfg, plain.ctx), b(cfg, drawing.ctx);
    const SearchResult ra = searchBlocked(a, plain, 3), rb = searchBlocked(b, drawing, 3);
    ASSERT_TRUE(ra.found) << c.method;
    ASSERT_TRUE(rb.found) << c.method;
    EXPECT_EQ(ra.push.start.row, rb.push.start.row) << c.method << c.ahead;
    EXPECT_EQ(ra.push.start.col, rb.push.start.col) << c.method << c.ahead;
    EXPECT_EQ(ra.push.angle, rb.push.angle) << c.method << c.ahead;
    EXPECT_EQ(ra.score, rb.score) << c.method << c.ahead;
    EXPECT_EQ(ra.stats.iterations, rb.stats.iterations) << c.method << c.ahead;
    EXPECT_EQ(ra.stats.grasp_evals, rb.stats.grasp_evals) << c.method << c.ahead;
    EXPECT_EQ(ra.stats.device_renders, 0);
    EXPECT_GT(rb.stats.device_renders, 0) << c.method << c.ahead;
    EXPECT_EQ(rb.stats.device_renders, draw.drawn) << c.method << c.ahead;
  }
}

TEST(Search, ThreadsShareOneTreeAndStayWithinBudget) {
  // Either way the budget is counted, the tree gets exactly the budget's backups.
  for (const char* counts : {"finished", "started"}) {
    SCOPED_TRACE(counts);
    SearchConfig c = config("mcts", 40, 4);
    c.pending = 3;
    c.early_stop = false;
    c.budget_counts = counts;
    Rig rig(c, true);
    TreeSearch search(c, rig.ctx);
    const SearchResult r = searchBlocked(search, rig, 2);
    EXPECT_EQ(r.stats.iterations, 40);
    EXPECT_EQ(search.outstandingVirtualLoss(), 0);
    EXPECT_GT(rig.server->stats().meanBatch(), 1.0);  // pending leaves of 4 threads batch up
    // Counting started iterations, none is dropped without an early stop.
    if (c.budget_counts == "started") {
      EXPECT_EQ(r.stats.abandoned, 0);
    }
    // Every backed-up visit of a root child is one rollout.
    int visits = 0;
    const Node& root = search.tree().node(0);
    for (int ch = root.first_child; ch < root.first_child + root.num_children; ++ch)
      visits += search.tree().node(ch).visits;
    EXPECT_EQ(visits, 40);
  }
  SearchConfig bad = config("mcts", 40, 4);
  bad.budget_counts = "all";
  Rig rig(bad, true);
  EXPECT_THROW(TreeSearch(bad, rig.ctx), std::invalid_argument);
}

// search.tree_nice: the threads the search starts run nicer; the caller's thread (tree thread
// 0) keeps its priority, and the search is the same search.
TEST(Search, TreeNiceLowersOnlyTheStartedThreadsPriority) {
  SearchConfig c = config("mcts", 24, 3);
  c.tree_nice = 5;
  Rig rig(c, true);
  const id_t me = static_cast<id_t>(::syscall(SYS_gettid));
  errno = 0;
  const int before = ::getpriority(PRIO_PROCESS, me);
  ASSERT_EQ(errno, 0);
  TreeSearch search(c, rig.ctx);
  const SearchResult r = searchBlocked(search, rig, 11);
  EXPECT_TRUE(r.found);
  EXPECT_EQ(r.stats.reniced, 2);
  EXPECT_EQ(::getpriority(PRIO_PROCESS, me), before);
  EXPECT_EQ(search.outstandingVirtualLoss(), 0);
  SearchConfig plain = c;
  plain.tree_nice = 0;
  Rig rig0(plain, true);
  TreeSearch search0(plain, rig0.ctx);
  EXPECT_EQ(searchBlocked(search0, rig0, 11).stats.reniced, 0);
  SearchConfig bad = c;
  bad.tree_nice = 20;
  EXPECT_THROW(TreeSearch(bad, rig.ctx), std::invalid_argument);
}

// search.thread_pool: the threads started by the first decision serve every later one of the
// same search (each reports its renice in every decision), with the full budget each time and
// the virtual loss back at zero; without the pool each decision starts its own.
TEST(Search, KeptTreeThreadsServeEveryDecision) {
  for (bool pool : {true, false}) {
    SCOPED_TRACE(pool ? "pool" : "no pool");
    SearchConfig c = config("mcts", 24, 4);
    c.early_stop = false;
    c.tree_nice = 5;
    c.thread_pool = pool;
    Rig rig(c, true);
    TreeSearch search(c, rig.ctx);
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      const SearchResult r = searchBlocked(search, rig, seed);
      EXPECT_TRUE(r.found);
      EXPECT_EQ(r.stats.iterations, 24);
      EXPECT_EQ(r.stats.reniced, 3);
      EXPECT_EQ(search.outstandingVirtualLoss(), 0);
    }
  }
}

// A grasp evaluator that fails after its first `good` queries (a device lost mid-search).
class FailingGrasps : public nets::AsyncEvaluator {
 public:
  FailingGrasps(nets::AsyncEvaluator& inner, int good) : inner_(inner), good_(good) {}
  std::future<nets::GraspResult> submitGrasp(nets::GraspQuery q) override {
    if (calls_.fetch_add(1) < good_) return inner_.submitGrasp(std::move(q));
    std::promise<nets::GraspResult> p;
    p.set_exception(std::make_exception_ptr(std::runtime_error("device lost")));
    return p.get_future();
  }
  std::future<std::vector<float>> submitPushes(nets::PushQuery q) override { return inner_.submitPushes(std::move(q)); }
  std::string name() const override { return "failing"; }

 private:
  nets::AsyncEvaluator& inner_;
  int good_;
  std::atomic<int> calls_{0};
};

// An evaluation that fails on any tree thread ends the search with that error, raised by run()
// after every thread has stopped, whether the threads are kept or started per decision.
TEST(Search, AnEvaluationErrorOnAnyThreadEndsTheSearch) {
  for (bool pool : {true, false}) {
    SCOPED_TRACE(pool ? "pool" : "no pool");
    SearchConfig c = config("mcts", 40, 4);
    c.early_stop = false;
    c.thread_pool = pool;
    Rig rig(c, true);
    FailingGrasps failing(*rig.server, 12);
    rig.ctx.gpn = &failing;
    TreeSearch search(c, rig.ctx);
    EXPECT_THROW(searchBlocked(search, rig, 3), std::runtime_error);
  }
}

// search.ponder: threads left idle at the end of a search simulate the likely next root's
// first pushes. One thread is never idle; switched off, nothing is pondered; with four threads
// on one of the project's cases that needs two pushes (so the first leaves the target
// ungraspable) it happens, and the tree's bookkeeping is untouched by it.
TEST(Search, IdleThreadsPonderOnlyWithSeveralThreads) {
  auto scene = std::make_shared<const sim::Scene>(sim::loadScene(testing_paths::sourceDir() + "/data/cases/case000.txt"));
  auto searchCase = [&](TreeSearch& search, Rig& rig, uint64_t seed) {
    robot::SimExecutor exec(scene, sim::SimConfig{});
    const robot::Observed o = exec.observe();
    return search.run(o.state, std::make_shared<const sim::Observation>(o.image),
                      rig.oracle.evaluate(o.image, false), seed, nullptr, seed + 1000003ULL);
  };
  int pondered = 0;
  for (int threads : {1, 4})
    for (bool on : {true, false}) {
      SCOPED_TRACE(std::to_string(threads) + (on ? " threads, pondering" : " threads, not pondering"));
      SearchConfig c = config("mcts", 20, threads);
      c.early_stop = false;
      c.ponder = on;
      Rig rig(c, true);
      TreeSearch search(c, rig.ctx);
      // (Whether a thread idles while another finishes varies from run to run: two seeds
      // each way, and up to twelve with four threads pondering until one of them ponders.)
      for (uint64_t seed = 1; seed <= (threads == 4 && on ? 12u : 2u); ++seed) {
        if (threads == 4 && on && seed > 2 && pondered > 0) break;
        const SearchResult r = searchCase(search, rig, seed);
        EXPECT_TRUE(r.found);
        EXPECT_EQ(r.stats.iterations, 20);
        EXPECT_EQ(search.outstandingVirtualLoss(), 0);
        EXPECT_LE(r.stats.pondered_grasps, r.stats.pondered);
        if (threads == 1 || !on) {
          EXPECT_EQ(r.stats.pondered, 0);
        }
        if (threads == 4 && on) pondered += r.stats.pondered;
      }
    }
  EXPECT_GT(pondered, 0);
}

TEST(Search, EarlyStopInCollectionModeWaitsForTheMinimum) {
  SearchConfig c = config("mcts", 300);
  c.collection = true;
  c.min_rollouts = 50;
  Rig rig(c);
  TreeSearch search(c, rig.ctx);
  const SearchResult r = searchBlocked(search, rig, 2);
  EXPECT_GE(r.stats.iterations, 50);
  EXPECT_LT(r.stats.iterations, 300);
  EXPECT_TRUE(r.stats.early_stop);
}

TEST(SearchConfig, NamesAreChecked) {
  SearchConfig c;
  c.method = "greedy";
  EXPECT_THROW(searchMethod(c), std::invalid_argument);
  c.virtual_loss = "none";
  EXPECT_THROW(searchVirtualLoss(c), std::invalid_argument);
}

}  // namespace
}  // namespace engine
