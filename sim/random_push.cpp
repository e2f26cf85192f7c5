#include "sim/random_push.h"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

namespace sim {

std::optional<Push> randomValidPush(const World& world, std::mt19937_64& rng, double length,
                                    double border, int tries) {
  const State s = world.state();
  const Workspace& ws = world.config().workspace;
  const double tip = world.config().tip_radius;
  std::uniform_int_distribution<int> pick(0, s.numObjects() - 1);
  std::uniform_real_distribution<double> angle(0, 2 * 3.14159265358979323846);
  for (int t = 0; t < tries; ++t) {
    const int i = pick(rng);
    const Pose p = s.pose(i);
    const ShapeGeometry& g = shapeGeometry(s.scene()->objects[i].shape);
    const double reach = std::hypot(g.half_extents[0], g.half_extents[1]);
    const double a = angle(rng);
    const double dx = std::cos(a), dy = std::sin(a);
    const double back = reach + tip + 0.004;
    Push push{p.x - dx * back, p.y - dy * back, 0, 0};
    push.x1 = push.x0 + dx * length;
    push.y1 = push.y0 + dy * length;
    if (push.x0 < ws.x_min + border || push.x0 > ws.x_max - border ||
        push.y0 < ws.y_min + border || push.y0 > ws.y_max - border)
      continue;
    if (world.tipBlocked(push.x0, push.y0)) continue;
    return push;
  }
  return std::nullopt;
}

bool pushBestOfRandom(World& world, std::mt19937_64& rng, int k,
                      const std::function<std::optional<double>(const World&)>& score, long long* simulated) {
  const State before = world.state();
  std::optional<State> best;
  double best_score = 0;
  for (int j = 0; j < k; ++j) {
    const std::optional<Push> push = randomValidPush(world, rng);
    if (!push) break;
    world.push(*push);
    if (simulated) ++*simulated;
    const std::optional<double> v = score(world);
    if (v && (!best || *v > best_score)) best_score = *v, best = world.state();
    world.restore(before);
  }
  if (!best) return false;
  world.restore(*best);
  return true;
}

int pushUntilLeaning(World& world, std::mt19937_64& rng, int tries, double min_lean_deg,
                     long long* simulated) {
  const State before = world.state();
  const Workspace& ws = world.config().workspace;
  for (int t = 0; t < tries; ++t) {
    const std::optional<Push> push = randomValidPush(world, rng);
    if (!push) break;
    world.push(*push);
    if (simulated) ++*simulated;
    const State after = world.state();
    int most = -1;
    double most_lean = min_lean_deg;
    for (int i = 0; i < after.numObjects(); ++i) {
      const Pose p = after.pose(i);
      const double lean = leanDegrees(p);
      if (lean > most_lean && ws.contains(p.x, p.y)) most = i, most_lean = lean;
    }
    if (most >= 0) return most;
    world.restore(before);
  }
  return -1;
}

std::vector<Grasp> freeTargetGrasps(const World& world, const Observation& obs, int stride, int angles) {
  if (stride < 1 || angles < 1) throw std::invalid_argument("freeTargetGrasps: stride and angles must be positive");
  const Workspace& ws = world.config().workspace;
  const int n = obs.size;
  std::vector<Grasp> free;
  for (int r = 0; r < n; r += stride)
    for (int c = 0; c < n; c += stride) {
      if (obs.maskAt(r, c) != 1) continue;
      for (int a = 0; a < angles; ++a) {
        Grasp g;
        pixelToWorld(ws, {r, c}, g.x, g.y);
        g.theta = 2 * 3.14159265358979323846 * a / angles;
        if (world.graspDescentCollision(g) < 0) free.push_back(g);
      }
    }
  return free;
}

int failedGraspState(World& world, const std::vector<Grasp>& candidates, int tries, long long* run) {
  const State before = world.state();
  const Workspace& ws = world.config().workspace;
  int tried = 0;
  for (size_t k = 0; k < candidates.size() && tried < tries; ++k) {
    if (world.graspDescentCollision(candidates[k]) >= 0) continue;
    ++tried;
    if (run) ++*run;
    State after;
    const GraspReport rep = world.grasp(candidates[k], &after);
    if (rep.success() || rep.moved.empty()) continue;
    const Pose t = after.pose(0);
    if (!ws.contains(t.x, t.y)) continue;
    world.restore(after);
    return static_cast<int>(k);
  }
  world.restore(before);
  return -1;
}

State withTarget(const State& s, int target) {
  if (target < 0 || target >= s.numObjects())
    throw std::out_of_range("withTarget: object " + std::to_string(target) + " of " +
                            std::to_string(s.numObjects()));
  if (target == 0) return s;
  auto scene = std::make_shared<Scene>(*s.scene());
  std::swap(scene->objects[0], scene->objects[target]);
  std::swap(scene->objects[0].rgb, scene->objects[target].rgb);
  scene->name += "-target" + std::to_string(target);
  std::vector<float> d = s.data();
  std::swap_ranges(d.begin(), d.begin() + State::kFloatsPerObject,
                   d.begin() + static_cast<std::ptrdiff_t>(target) * State::kFloatsPerObject);
  return State(std::move(scene), std::move(d));
}

}  // namespace sim
