#include "sim/case_generator.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>

#include "sim/renderer.h"
#include "sim/world.h"

namespace sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Tableau colours (the benchmark's palette); the target is always the blue one.
const double kTarget[3] = {78 / 255.0, 121 / 255.0, 167 / 255.0};
const double kPalette[][3] = {{242 / 255.0, 142 / 255.0, 43 / 255.0},
                              {225 / 255.0, 87 / 255.0, 89 / 255.0},
                              {118 / 255.0, 183 / 255.0, 178 / 255.0},
                              {89 / 255.0, 161 / 255.0, 79 / 255.0},
                              {237 / 255.0, 201 / 255.0, 72 / 255.0},
                              {176 / 255.0, 122 / 255.0, 161 / 255.0},
                              {255 / 255.0, 157 / 255.0, 167 / 255.0},
                              {156 / 255.0, 117 / 255.0, 95 / 255.0},
                              {186 / 255.0, 176 / 255.0, 172 / 255.0}};
// Shapes the generator uses (the half cylinder appears in one published case only).
const ShapeType kShapes[] = {ShapeType::Cube,     ShapeType::Rect,    ShapeType::HalfCube,
                             ShapeType::Triangle, ShapeType::Cylinder, ShapeType::Concave};

struct Placed {
  std::vector<Polygon> parts;  // convex parts in world coordinates
};

std::vector<Polygon> placeParts(ShapeType s, double x, double y, double yaw) {
  const double c = std::cos(yaw), sn = std::sin(yaw);
  std::vector<Polygon> out;
  for (const Polygon& part : shapeGeometry(s).collision_parts) {
    Polygon p;
    for (const Vec2& v : part) p.push_back({x + c * v[0] - sn * v[1], y + sn * v[0] + c * v[1]});
    out.push_back(std::move(p));
  }
  return out;
}

// Separating-axis test for convex polygons: true if they come closer than `gap`.
bool convexOverlap(const Polygon& a, const Polygon& b, double gap) {
  for (const Polygon* poly : {&a, &b}) {
    const size_t n = poly->size();
    for (size_t i = 0; i < n; ++i) {
      const Vec2& p = (*poly)[i];
      const Vec2& q = (*poly)[(i + 1) % n];
      double nx = q[1] - p[1], ny = -(q[0] - p[0]);
      const double l = std::hypot(nx, ny);
      nx /= l, ny /= l;
      double amin = 1e9, amax = -1e9, bmin = 1e9, bmax = -1e9;
      for (const Vec2& v : a) amin = std::min(amin, v[0] * nx + v[1] * ny), amax = std::max(amax, v[0] * nx + v[1] * ny);
      for (const Vec2& v : b) bmin = std::min(bmin, v[0] * nx + v[1] * ny), bmax = std::max(bmax, v[0] * nx + v[1] * ny);
      if (amax + gap <= bmin || bmax + gap <= amin) return false;
    }
  }
  return true;
}

bool overlapsAny(const std::vector<Polygon>& parts, const std::vector<Placed>& placed, double gap) {
  for (const Placed& o : placed)
    for (const Polygon& a : parts)
      for (const Polygon& b : o.parts)
        if (convexOverlap(a, b, gap)) return true;
  return false;
}

bool insideWorkspace(const std::vector<Polygon>& parts, const Workspace& ws, double margin) {
  for (const Polygon& p : parts)
    for (const Vec2& v : p)
      if (v[0] < ws.x_min + margin || v[0] > ws.x_max - margin || v[1] < ws.y_min + margin ||
          v[1] > ws.y_max - margin)
        return false;
  return true;
}

// One random arrangement: the target near the middle, the others slid in towards it from
// spread-out directions until they touch the cluster.
Scene arrange(std::mt19937_64& rng, int count, const CaseGeneratorConfig& gen, const Workspace& ws) {
  std::uniform_real_distribution<double> uni(0, 1);
  std::uniform_int_distribution<int> shape_pick(0, int(std::size(kShapes)) - 1);
  std::uniform_int_distribution<int> colour_pick(0, int(std::size(kPalette)) - 1);
  Scene scene;
  std::vector<Placed> placed;
  const double cx = 0.5 * (ws.x_min + ws.x_max) + (uni(rng) - 0.5) * 0.12;
  const double cy = 0.5 * (ws.y_min + ws.y_max) + (uni(rng) - 0.5) * 0.12;
  const double half_height = 0.0225;
  auto add = [&](ShapeType s, const double* rgb, double x, double y, double yaw) {
    ObjectSpec o;
    o.shape = s;
    o.rgb = {rgb[0], rgb[1], rgb[2]};
    o.position = {x, y, half_height};
    o.rpy = {0, 0, yaw};
    scene.objects.push_back(o);
    placed.push_back({placeParts(s, x, y, yaw)});
  };
  add(kShapes[shape_pick(rng)], kTarget, cx, cy, uni(rng) * 2 * kPi);
  const double phase = uni(rng) * 2 * kPi;
  for (int j = 1; j < count; ++j) {
    for (int attempt = 0; attempt < 20; ++attempt) {
      const ShapeType s = kShapes[shape_pick(rng)];
      const double yaw = uni(rng) * 2 * kPi;
      // The first neighbours surround the target; later ones come from anywhere.
      const double phi = j < 5 ? phase + 2 * kPi * (j - 1) / 4 + (uni(rng) - 0.5) * 0.8
                               : uni(rng) * 2 * kPi;
      const double dx = std::cos(phi), dy = std::sin(phi);
      double far = 0.2, near = 0.0;
      if (overlapsAny(placeParts(s, cx + dx * far, cy + dy * far, yaw), placed, gen.gap)) continue;
      // March inwards in 2 mm steps until contact, then bisect to 0.1 mm.
      double d = far;
      while (d > 0 && !overlapsAny(placeParts(s, cx + dx * (d - 0.002), cy + dy * (d - 0.002), yaw),
                                   placed, gen.gap))
        d -= 0.002;
      near = std::max(0.0, d - 0.002);
      far = d;
      for (int k = 0; k < 5; ++k) {
        const double mid = 0.5 * (near + far);
        if (overlapsAny(placeParts(s, cx + dx * mid, cy + dy * mid, yaw), placed, gen.gap))
          near = mid;
        else
          far = mid;
      }
      const auto parts = placeParts(s, cx + dx * far, cy + dy * far, yaw);
      if (!insideWorkspace(parts, ws, 0.04)) continue;
      add(s, kPalette[colour_pick(rng)], cx + dx * far, cy + dy * far, yaw);
      break;
    }
  }
  return scene;
}

}  // namespace



std::array<double, 3> quatToRpy(double qx, double qy, double qz, double qw) {
  const double roll = std::atan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy));
  const double sp = std::clamp(2 * (qw * qy - qz * qx), -1.0, 1.0);
  const double yaw = std::atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz));
  return {roll, std::asin(sp), yaw};
}

GeneratedCase generateCase(uint64_t seed, int index, const CaseGeneratorConfig& gen,
                           const SimConfig& sim) {
  std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32),
                    static_cast<uint32_t>(index), 0x6d6f7265u};
  std::mt19937_64 rng(seq);
  std::uniform_int_distribution<int> count_pick(gen.min_objects, gen.max_objects);
  World world(sim);
  Renderer renderer(sim.workspace);
  GeneratedCase out;
  for (int attempt = 1; attempt <= gen.max_attempts; ++attempt) {
    const int count = count_pick(rng);
    Scene scene = arrange(rng, count, gen, sim.workspace);
    if (static_cast<int>(scene.objects.size()) != count) continue;
    auto shared = std::make_shared<const Scene>(scene);
    world.load(shared);
    // Pack the arrangement: pull every block towards the target, then let it rest.
    const State rest = world.gather(scene.objects[0].position[0], scene.objects[0].position[1],
                                    gen.gather_accel, gen.gather_steps);
    // The settled arrangement must still be inside the workspace and on the table.
    bool ok = true;
    for (int i = 0; i < rest.numObjects() && ok; ++i) {
      const Pose p = rest.pose(i);
      ok = sim.workspace.contains(p.x, p.y) && std::abs(p.z - 0.0225) < 0.005;
    }
    if (!ok) continue;
    // Keep the settled poses (as the file will hold them), and check what a reader of the
    // file gets: the written scene, loaded and settled again.
    for (int i = 0; i < rest.numObjects(); ++i) {
      const Pose p = rest.pose(i);
      scene.objects[i].position = {p.x, p.y, p.z};
      scene.objects[i].rpy = quatToRpy(p.qx, p.qy, p.qz, p.qw);
    }
    Scene written = parseScene(formatScene(scene), "generated", sim.workspace);
    const State again = world.load(std::make_shared<const Scene>(written));
    GraspSearchResult check;
    if (gen.adversarial) {
      check = searchTargetGrasps(world, renderer.render(again), gen.grasp_search, true);
      if (!check.successes.empty() || !check.exhausted) continue;
    }
    scene.name = "case" + std::to_string(index);
    out.scene = std::move(scene);
    out.attempts = attempt;
    out.check = check;
    return out;
  }
  throw std::runtime_error("cases generate: no adversarial arrangement for case " +
                           std::to_string(index) + " in " + std::to_string(gen.max_attempts) +
                           " attempts");
}

}  // namespace sim
