#include "sim/world.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace sim {
namespace {

constexpr float kMargin = 0.0005f;      // collision margin of the blocks, m
constexpr float kTipHalfHeight = 0.025f;
constexpr float kParkZ = 5.0f;          // where the tip waits between pushes
constexpr float kPenetration = -0.0005f;  // deeper than this counts as an overlap

// Shrinks a convex CCW polygon by d (each edge moves inward), so that a hull with margin d
// has the polygon's exact size.
Polygon shrink(const Polygon& p, double d) {
  const size_t n = p.size();
  Polygon out(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec2& a = p[(i + n - 1) % n];
    const Vec2& b = p[i];
    const Vec2& c = p[(i + 1) % n];
    auto inward = [](const Vec2& u, const Vec2& v) {
      double ex = v[0] - u[0], ey = v[1] - u[1], l = std::hypot(ex, ey);
      return Vec2{-ey / l, ex / l};
    };
    Vec2 n1 = inward(a, b), n2 = inward(b, c);
    // Offset vertex: b + d * (n1 + n2) / (1 + n1.n2).
    double k = d / (1.0 + n1[0] * n2[0] + n1[1] * n2[1]);
    out[i] = {b[0] + k * (n1[0] + n2[0]), b[1] + k * (n1[1] + n2[1])};
  }
  return out;
}

btConvexHullShape* prismHull(const Polygon& poly, double height, const Vec2& com) {
  auto* hull = new btConvexHullShape();
  const Polygon s = shrink(poly, kMargin);
  const btScalar hz = static_cast<btScalar>(height / 2 - kMargin);
  for (const Vec2& p : s)
    for (btScalar z : {-hz, hz})
      hull->addPoint(btVector3(btScalar(p[0] - com[0]), btScalar(p[1] - com[1]), z), false);
  hull->recalcLocalAabb();
  hull->setMargin(kMargin);
  hull->initializePolyhedralFeatures();
  return hull;
}

// Collision shape of a block, in its centre-of-mass frame (the footprint centroid).
btCollisionShape* makeShape(const ShapeGeometry& g, std::vector<btCollisionShape*>& owned) {
  btCollisionShape* shape = nullptr;
  if (g.is_box) {
    shape = new btBoxShape(btVector3(btScalar(g.half_extents[0]), btScalar(g.half_extents[1]),
                                     btScalar(g.half_extents[2])));
  } else if (g.is_cylinder) {
    shape = new btCylinderShapeZ(
        btVector3(btScalar(g.radius), btScalar(g.radius), btScalar(g.height / 2)));
  } else if (g.collision_parts.size() == 1) {
    shape = prismHull(g.collision_parts[0], g.height, g.centroid);
  } else {
    auto* compound = new btCompoundShape(true, static_cast<int>(g.collision_parts.size()));
    for (const Polygon& part : g.collision_parts) {
      btCollisionShape* child = prismHull(part, g.height, g.centroid);
      owned.push_back(child);
      compound->addChildShape(btTransform::getIdentity(), child);
    }
    shape = compound;
  }
  shape->setMargin(kMargin);
  owned.push_back(shape);
  return shape;
}

struct ContactCollector : btCollisionWorld::ContactResultCallback {
  const btCollisionObject* self = nullptr;
  const btCollisionObject* hit = nullptr;
  btScalar threshold = kPenetration;
  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper* a, int,
                           int, const btCollisionObjectWrapper* b, int, int) override {
    const btCollisionObject* other =
        a->getCollisionObject() == self ? b->getCollisionObject() : a->getCollisionObject();
    if (cp.getDistance() < threshold && hit == nullptr && other->getUserIndex() >= 0) hit = other;
    return 0;
  }
};

// Position along a straight move of length L with a trapezoidal speed profile.
struct Profile {
  double length, vmax, accel, t_ramp, d_ramp, t_total;
  Profile(double L, double v, double a) : length(L), vmax(v), accel(a) {
    t_ramp = v / a;
    d_ramp = 0.5 * a * t_ramp * t_ramp;
    if (2 * d_ramp > L) {  // triangular: never reaches vmax
      t_ramp = std::sqrt(L / a);
      d_ramp = L / 2;
      vmax = a * t_ramp;
      t_total = 2 * t_ramp;
    } else {
      t_total = 2 * t_ramp + (L - 2 * d_ramp) / v;
    }
  }
  double at(double t) const {
    if (t <= 0) return 0;
    if (t >= t_total) return length;
    if (t < t_ramp) return 0.5 * accel * t * t;
    if (t > t_total - t_ramp) {
      double r = t_total - t;
      return length - 0.5 * accel * r * r;
    }
    return d_ramp + vmax * (t - t_ramp);
  }
};

// The same poses at rest: every object's velocities zeroed.
State withoutVelocities(const State& s) {
  std::vector<float> d = s.data();
  for (int i = 0; i < s.numObjects(); ++i)
    for (int k = 12; k < State::kFloatsPerObject; ++k) d[i * State::kFloatsPerObject + k] = 0;
  return State(s.scene(), std::move(d));
}

}  // namespace

const char* graspOutcomeName(GraspOutcome o) {
  switch (o) {
    case GraspOutcome::Success: return "success";
    case GraspOutcome::CollisionOnDescent: return "collision";
    case GraspOutcome::Empty: return "empty";
    case GraspOutcome::WrongObject: return "wrong-object";
  }
  return "?";
}

struct World::Impl {
  SimConfig cfg;
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  std::unique_ptr<btBroadphaseInterface> broadphase = std::make_unique<btDbvtBroadphase>();
  btSequentialImpulseConstraintSolver solver;
  std::unique_ptr<btDiscreteDynamicsWorld> world;

  std::vector<btCollisionShape*> owned_shapes;
  std::array<btCollisionShape*, kNumShapes> shapes{};
  std::unique_ptr<btStaticPlaneShape> table_shape;
  std::unique_ptr<btRigidBody> table;
  std::unique_ptr<btCylinderShapeZ> tip_shape;
  std::unique_ptr<btRigidBody> tip;

  std::shared_ptr<const Scene> scene;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  long long total_steps = 0;

  explicit Impl(const SimConfig& c) : cfg(c) {
    world = std::make_unique<btDiscreteDynamicsWorld>(&dispatcher, broadphase.get(), &solver,
                                                      &collision_config);
    world->setGravity(btVector3(0, 0, btScalar(-cfg.gravity)));
    btContactSolverInfo& info = world->getSolverInfo();
    info.m_numIterations = cfg.solver_iterations;
    // Resolve every penetration with split impulses, so that correcting the overlap a moving
    // tip makes never adds real velocity (the blocks would otherwise outrun the tip).
    info.m_splitImpulse = 1;
    info.m_splitImpulsePenetrationThreshold = 1e30f;
    // Stiff split-impulse recovery (Bullet's defaults, 0.2 and 0.1, leave a pushed block
    // sunk into the table and tilted by a degree or more after it stops).
    info.m_erp2 = 0.8f;
    info.m_splitImpulseTurnErp = 1.0f;
    for (int i = 0; i < kNumShapes; ++i)
      shapes[i] = makeShape(shapeGeometry(static_cast<ShapeType>(i)), owned_shapes);

    table_shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0);
    btTransform tt = btTransform::getIdentity();
    table = std::make_unique<btRigidBody>(
        btRigidBody::btRigidBodyConstructionInfo(0, nullptr, table_shape.get()));
    table->setWorldTransform(tt);
    table->setFriction(btScalar(cfg.table_friction));
    table->setUserIndex(-1);

    tip_shape = std::make_unique<btCylinderShapeZ>(
        btVector3(btScalar(cfg.tip_radius), btScalar(cfg.tip_radius), kTipHalfHeight));
    tip = std::make_unique<btRigidBody>(
        btRigidBody::btRigidBodyConstructionInfo(0, nullptr, tip_shape.get()));
    tip->setCollisionFlags(tip->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    tip->setActivationState(DISABLE_DEACTIVATION);
    tip->setFriction(btScalar(cfg.tip_friction));
    tip->setUserIndex(-1);
    placeTip(0.5, 0.0, kParkZ);
    addAll();
  }

  ~Impl() {
    removeAll();
    world.reset();
    for (btCollisionShape* s : owned_shapes) delete s;
  }

  void addAll() {
    world->addRigidBody(table.get());
    world->addRigidBody(tip.get());
    for (auto& b : bodies) world->addRigidBody(b.get());
  }

  void removeAll() {
    for (auto it = bodies.rbegin(); it != bodies.rend(); ++it) world->removeRigidBody(it->get());
    world->removeRigidBody(tip.get());
    world->removeRigidBody(table.get());
  }

  // Rebuilds the broadphase so that the pair order (hence the contact order) depends only on
  // the body order, never on the history (see design/sim-notes.md).
  void resetBroadphase() {
    removeAll();
    auto fresh = std::make_unique<btDbvtBroadphase>();
    world->setBroadphase(fresh.get());
    broadphase = std::move(fresh);
    solver.reset();
    addAll();
  }

  double tipCentreZ() const { return cfg.tip_height + kTipHalfHeight; }

  void placeTip(double x, double y, double z) {
    btTransform t(btQuaternion::getIdentity(), btVector3(btScalar(x), btScalar(y), btScalar(z)));
    tip->setWorldTransform(t);
    tip->setInterpolationWorldTransform(t);
    tip->setLinearVelocity(btVector3(0, 0, 0));
    tip->setAngularVelocity(btVector3(0, 0, 0));
    tip->setInterpolationLinearVelocity(btVector3(0, 0, 0));
    tip->setInterpolationAngularVelocity(btVector3(0, 0, 0));
  }

  void buildBodies(const std::shared_ptr<const Scene>& s) {
    removeAll();
    bodies.clear();
    scene = s;
    for (const ObjectSpec& obj : s->objects) {
      const ShapeGeometry& g = shapeGeometry(obj.shape);
      btScalar m = btScalar(cfg.object_mass);
      btVector3 inertia;
      if (cfg.inertia == "unit") {
        inertia = btVector3(1, 1, 1);
      } else {
        inertia = btVector3(btScalar(g.unit_inertia[0] * cfg.object_mass),
                            btScalar(g.unit_inertia[1] * cfg.object_mass),
                            btScalar(g.unit_inertia[2] * cfg.object_mass));
      }
      btRigidBody::btRigidBodyConstructionInfo info(m, nullptr, shapes[int(obj.shape)], inertia);
      info.m_friction = btScalar(cfg.object_friction);
      info.m_rollingFriction = btScalar(cfg.rolling_friction);
      info.m_spinningFriction = btScalar(cfg.rolling_friction);
      auto body = std::make_unique<btRigidBody>(info);
      body->setUserIndex(static_cast<int>(bodies.size()));
      bodies.push_back(std::move(body));
    }
    addAll();
  }

  void restore(const State& s) {
    if (!s.valid()) throw std::invalid_argument("World::restore: empty state");
    if (s.scene() != scene) buildBodies(s.scene());
    const std::vector<float>& d = s.data();
    for (size_t i = 0; i < bodies.size(); ++i) {
      const float* v = &d[i * State::kFloatsPerObject];
      btRigidBody* b = bodies[i].get();
      btTransform t(btMatrix3x3(v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11]),
                    btVector3(v[0], v[1], v[2]));
      b->setCenterOfMassTransform(t);
      btVector3 lin(v[12], v[13], v[14]), ang(v[15], v[16], v[17]);
      b->setLinearVelocity(lin);
      b->setAngularVelocity(ang);
      b->setInterpolationLinearVelocity(lin);
      b->setInterpolationAngularVelocity(ang);
      b->clearForces();
      b->forceActivationState(ACTIVE_TAG);
      b->setDeactivationTime(0);
    }
    placeTip(0.5, 0.0, kParkZ);
    resetBroadphase();
  }

  State snapshot() const {
    std::vector<float> d;
    d.reserve(bodies.size() * State::kFloatsPerObject);
    for (const auto& b : bodies) {
      const btTransform& t = b->getCenterOfMassTransform();
      const btMatrix3x3& m = t.getBasis();
      const btVector3& p = t.getOrigin();
      const btVector3& v = b->getLinearVelocity();
      const btVector3& w = b->getAngularVelocity();
      for (btScalar x : {p.x(), p.y(), p.z()}) d.push_back(x);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) d.push_back(m[r][c]);
      for (btScalar x : {v.x(), v.y(), v.z(), w.x(), w.y(), w.z()}) d.push_back(x);
    }
    return State(scene, std::move(d));
  }

  void step() {
    world->stepSimulation(btScalar(cfg.time_step), 0, btScalar(cfg.time_step));
    ++total_steps;
  }

  bool atRest() const {
    const btScalar lin2 = btScalar(cfg.rest_linear * cfg.rest_linear);
    const btScalar ang2 = btScalar(cfg.rest_angular * cfg.rest_angular);
    for (const auto& b : bodies)
      if (b->getLinearVelocity().length2() > lin2 || b->getAngularVelocity().length2() > ang2)
        return false;
    return true;
  }

  // Steps until every object rests (checked after each step), the cap, or a set cancel flag;
  // returns steps taken.
  int settle(int cap, bool& settled, const std::atomic<bool>* cancel = nullptr) {
    settled = false;
    for (int i = 0; i < cap; ++i) {
      if (cancel && cancel->load(std::memory_order_relaxed)) return i;
      step();
      if (atRest()) {
        settled = true;
        return i + 1;
      }
    }
    return cap;
  }

  // Total normal contact force on a body in the last step, N.
  double contactForce(const btCollisionObject* body) const {
    double impulse = 0;
    const int n = dispatcher.getNumManifolds();
    for (int i = 0; i < n; ++i) {
      const btPersistentManifold* m = dispatcher.getManifoldByIndexInternal(i);
      if (m->getBody0() != body && m->getBody1() != body) continue;
      for (int j = 0; j < m->getNumContacts(); ++j) impulse += m->getContactPoint(j).getAppliedImpulse();
    }
    return impulse / cfg.time_step;
  }

  // Distance the tip can travel along the push before it touches a block.
  double freeTravel(const Push& p, double zc, double length) const {
    struct Callback : btCollisionWorld::ClosestConvexResultCallback {
      using ClosestConvexResultCallback::ClosestConvexResultCallback;
      bool needsCollision(btBroadphaseProxy* proxy) const override {
        return static_cast<const btCollisionObject*>(proxy->m_clientObject)->getUserIndex() >= 0;
      }
    };
    const btVector3 from(btScalar(p.x0), btScalar(p.y0), btScalar(zc));
    const btVector3 to(btScalar(p.x1), btScalar(p.y1), btScalar(zc));
    Callback cb(from, to);
    world->convexSweepTest(tip_shape.get(), btTransform(btQuaternion::getIdentity(), from),
                           btTransform(btQuaternion::getIdentity(), to), cb, 0);
    return cb.hasHit() ? cb.m_closestHitFraction * length : length;
  }

  const btCollisionObject* overlapping(btCollisionObject* probe) const {
    ContactCollector cb;
    cb.self = probe;
    world->contactTest(probe, cb);
    return cb.hit;
  }

  int objectIndex(const btCollisionObject* o) const {
    for (size_t i = 0; i < bodies.size(); ++i)
      if (bodies[i].get() == o) return static_cast<int>(i);
    return -1;
  }

  double topHeight(int i) const {
    const ShapeGeometry& g = shapeGeometry(scene->objects[i].shape);
    const btTransform& t = bodies[i]->getCenterOfMassTransform();
    btVector3 com(btScalar(g.centroid[0]), btScalar(g.centroid[1]), 0);
    double top = -1e9;
    for (const auto& v : g.mesh.vertices)
      top = std::max(top, double((t * (btVector3(v[0], v[1], v[2]) - com)).z()));
    return top;
  }

  PushReport push(const Push& p, const std::atomic<bool>* cancel);
  GraspReport grasp(const Grasp& g, State* after);
  State setAside(const State& held, const std::vector<int>& lifted);
  std::vector<int> movedBetween(const State& before, const State& after) const;
  int descentCollision(const Grasp& g) const;
};

std::vector<int> World::Impl::movedBetween(const State& before, const State& after) const {
  std::vector<int> moved;
  for (int i = 0; i < after.numObjects(); ++i) {
    const Pose a = before.pose(i), b = after.pose(i);
    const double dist = std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                                  (a.z - b.z) * (a.z - b.z));
    const double dot = std::abs(a.qx * b.qx + a.qy * b.qy + a.qz * b.qz + a.qw * b.qw);
    const double angle = 2 * std::acos(std::min(1.0, dot));
    if (dist > cfg.moved_distance || angle > cfg.moved_angle) moved.push_back(i);
  }
  return moved;
}

PushReport World::Impl::push(const Push& p, const std::atomic<bool>* cancel) {
  PushReport rep;
  if (!scene) throw std::logic_error("World::push: no scene loaded");
  const State before = snapshot();
  restore(before);  // canonical reset: the result depends on the state alone
  const double dx = p.x1 - p.x0, dy = p.y1 - p.y0, length = std::hypot(dx, dy);
  const double zc = tipCentreZ();
  placeTip(p.x0, p.y0, zc);
  if (overlapping(tip.get()) != nullptr) {
    rep.start_blocked = true;
    placeTip(0.5, 0.0, kParkZ);
    return rep;
  }
  if (length > 0) {
    Profile prof(length, cfg.push_speed, cfg.push_accel);
    const int n = static_cast<int>(std::ceil(prof.t_total / cfg.time_step));
    // While every block rests, the steps before the tip's first contact change nothing the
    // push depends on: jump the tip (with its profile velocity) to just before that contact.
    int k0 = 0;
    if (atRest()) {
      const double free = freeTravel(p, zc, length) - 0.002;
      while (k0 < n && prof.at((k0 + 1) * cfg.time_step) <= free) ++k0;
      if (k0 > 0) {
        const double s = prof.at(k0 * cfg.time_step);
        placeTip(p.x0 + dx * s / length, p.y0 + dy * s / length, zc);
      }
    }
    for (int k = k0 + 1; k <= n; ++k) {
      if (cancel && cancel->load(std::memory_order_relaxed)) break;
      const double s = prof.at(k * cfg.time_step);
      btTransform t(btQuaternion::getIdentity(),
                    btVector3(btScalar(p.x0 + dx * s / length), btScalar(p.y0 + dy * s / length),
                              btScalar(zc)));
      tip->setWorldTransform(t);
      step();
      ++rep.steps;
      rep.distance = s;
      const double f = contactForce(tip.get());
      rep.peak_force = std::max(rep.peak_force, f);
      if (f > cfg.max_push_force) {
        rep.aborted = true;
        break;
      }
    }
  }
  // Hold the tip where it stopped (zero velocity) while the blocks come to rest.
  tip->setInterpolationWorldTransform(tip->getWorldTransform());
  rep.steps += settle(cfg.settle_max_steps, rep.settled, cancel);
  placeTip(0.5, 0.0, kParkZ);
  if (cancel && cancel->load(std::memory_order_relaxed)) {
    PushReport cut;
    cut.cancelled = true;
    return cut;
  }

  const State after = snapshot();
  const Workspace& ws = cfg.workspace;
  rep.moved = movedBetween(before, after);
  for (int i = 0; i < after.numObjects(); ++i) {
    const Pose a = before.pose(i), b = after.pose(i);
    // Only an object that was in the workspace can leave it (a grasp sets lifted ones down
    // outside).
    const bool was_in = ws.contains(a.x, a.y) && a.z >= -0.05;
    if (was_in && (!ws.contains(b.x, b.y) || b.z < -0.05)) rep.left_workspace.push_back(i);
  }
  rep.target_left = !rep.left_workspace.empty() && rep.left_workspace.front() == 0;
  return rep;
}

int World::Impl::descentCollision(const Grasp& g) const {
  if (!scene) throw std::logic_error("World::grasp: no scene loaded");
  const double z0 = std::max(topHeight(0) - cfg.grasp_depth, 0.001);
  const double tall = 0.3;  // the swept volume of the descent, from far above to z0
  btBoxShape box(btVector3(btScalar(cfg.finger_thickness / 2), btScalar(cfg.finger_width / 2),
                           btScalar(tall / 2)));
  box.setMargin(kMargin);
  const btQuaternion rot(btVector3(0, 0, 1), btScalar(g.theta));
  const double off = cfg.gripper_opening / 2 + cfg.finger_thickness / 2;
  for (int side : {1, -1}) {
    btCollisionObject probe;
    probe.setCollisionShape(&box);
    probe.setWorldTransform(btTransform(
        rot, btVector3(btScalar(g.x + side * off * std::cos(g.theta)),
                       btScalar(g.y + side * off * std::sin(g.theta)), btScalar(z0 + tall / 2))));
    if (const btCollisionObject* hit = overlapping(&probe)) return hit->getUserIndex();
  }
  return -1;
}

GraspReport World::Impl::grasp(const Grasp& g, State* after) {
  GraspReport rep;
  if (!scene) throw std::logic_error("World::grasp: no scene loaded");
  const State before = snapshot();
  restore(before);
  const double z0 = std::max(topHeight(0) - cfg.grasp_depth, 0.001);
  rep.depth = z0;
  rep.collided_object = descentCollision(g);
  if (rep.collided_object >= 0) {
    rep.outcome = GraspOutcome::CollisionOnDescent;
    if (after) *after = before;
    return rep;
  }
  // Two finger pads, servoed every step: along the closing axis a constant force (the
  // gripper's force limit) with the closing speed as a cap; across it and vertically a stiff
  // velocity servo to the hand's pose, which holds still while closing and then lifts.
  const double half_len = cfg.finger_length / 2;
  const btVector3 axis(btScalar(std::cos(g.theta)), btScalar(std::sin(g.theta)), 0);
  const btVector3 across(-axis.y(), axis.x(), 0);
  const btVector3 up(0, 0, 1);
  const btVector3 centre(btScalar(g.x), btScalar(g.y), btScalar(z0 + half_len));
  const btQuaternion rot(up, btScalar(g.theta));
  btBoxShape finger_shape(btVector3(btScalar(cfg.finger_thickness / 2),
                                    btScalar(cfg.finger_width / 2), btScalar(half_len)));
  finger_shape.setMargin(kMargin);
  const btScalar finger_mass = 1.0f;  // heavy pads: contacts barely deflect them
  btVector3 finger_inertia;
  finger_shape.calculateLocalInertia(finger_mass, finger_inertia);
  const double off = cfg.gripper_opening / 2 + cfg.finger_thickness / 2;
  std::vector<std::unique_ptr<btRigidBody>> fingers;
  for (int side : {1, -1}) {
    btRigidBody::btRigidBodyConstructionInfo info(finger_mass, nullptr, &finger_shape,
                                                  finger_inertia);
    info.m_friction = btScalar(cfg.finger_friction);
    // The pads' contact patch resists a squeezed block turning in them (Bullet combines each
    // with the block's friction, and applies the spinning part only where the rolling part is
    // not zero): without it the single contact point Bullet keeps on each side of a cylinder
    // lets the block swing out of a firm grip at random, a pixel from grasps that hold.
    info.m_spinningFriction = btScalar(cfg.finger_spinning_friction);
    info.m_rollingFriction = btScalar(cfg.finger_rolling_friction);
    auto f = std::make_unique<btRigidBody>(info);
    f->setFlags(f->getFlags() | BT_DISABLE_WORLD_GRAVITY);
    f->setActivationState(DISABLE_DEACTIVATION);
    f->setAngularFactor(btVector3(0, 0, 0));
    f->setUserIndex(-1);
    f->setCenterOfMassTransform(btTransform(rot, centre + axis * btScalar(side * off)));
    world->addRigidBody(f.get());
    fingers.push_back(std::move(f));
  }
  // Solver settings while grasping: friction in both tangent directions (with one, Bullet's
  // default along the sliding velocity, a squeezed block slides freely across the pads and
  // squirts out), and Bullet's own penetration recovery (the split-impulse one the push uses
  // kicks a squeezed round block out of the pads).
  struct GraspSolver {
    btContactSolverInfo& info;
    const btContactSolverInfo saved;
    explicit GraspSolver(btContactSolverInfo& i) : info(i), saved(i) {
      const btContactSolverInfo bullet;
      info.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
      info.m_erp2 = bullet.m_erp2;
      info.m_splitImpulseTurnErp = bullet.m_splitImpulseTurnErp;
      info.m_splitImpulsePenetrationThreshold = bullet.m_splitImpulsePenetrationThreshold;
    }
    ~GraspSolver() { info = saved; }
  } grasp_solver(world->getSolverInfo());
  auto gap = [&] {
    return double((fingers[0]->getCenterOfMassPosition() - fingers[1]->getCenterOfMassPosition())
                      .dot(axis)) - cfg.finger_thickness;
  };
  const btScalar dt = btScalar(cfg.time_step);
  auto drive = [&](double lift_z, double lift_v) {
    for (int i = 0; i < 2; ++i) {
      btRigidBody& f = *fingers[i];
      const int side = i == 0 ? 1 : -1;
      const btVector3 d = f.getCenterOfMassPosition() - (centre + up * btScalar(lift_z));
      btScalar v_along = f.getLinearVelocity().dot(axis);
      if (-side * v_along > cfg.grasp_close_speed) v_along = -side * btScalar(cfg.grasp_close_speed);
      const btScalar v_across = -0.5f * d.dot(across) / dt;
      const btScalar v_up = btScalar(lift_v) - 0.5f * d.z() / dt;
      f.setLinearVelocity(axis * v_along + across * v_across + up * v_up);
      f.setAngularVelocity(btVector3(0, 0, 0));
      f.clearForces();
      f.applyCentralForce(axis * btScalar(-side * cfg.grasp_force));
    }
  };

  // Close until the pads stop (or the cap).
  const int close_cap =
      static_cast<int>(std::ceil(cfg.gripper_opening / 2 / cfg.grasp_close_speed / cfg.time_step)) + 120;
  int still = 0;
  double last_gap = gap();
  for (int k = 0; k < close_cap && still < 10; ++k) {
    drive(0, 0);
    step();
    ++rep.steps;
    const double g_now = gap();
    still = std::abs(g_now - last_gap) < 2e-5 ? still + 1 : 0;
    last_gap = g_now;
  }
  // Lift, then hold.
  const int lift_steps = static_cast<int>(std::ceil(cfg.grasp_lift / cfg.grasp_lift_speed / cfg.time_step));
  for (int k = 1; k <= lift_steps + 24; ++k) {
    const bool lifting = k <= lift_steps;
    drive(cfg.grasp_lift * std::min(1.0, double(k) / lift_steps), lifting ? cfg.grasp_lift_speed : 0);
    step();
    ++rep.steps;
  }
  rep.finger_gap = gap();
  const State held = snapshot();
  for (int i = 0; i < held.numObjects(); ++i)
    if (held.pose(i).z - before.pose(i).z > cfg.grasp_lift / 2) rep.lifted.push_back(i);
  if (rep.lifted.empty())
    rep.outcome = GraspOutcome::Empty;
  else if (rep.lifted.size() == 1 && rep.lifted[0] == 0)
    rep.outcome = GraspOutcome::Success;
  else
    rep.outcome = GraspOutcome::WrongObject;

  for (auto& f : fingers) world->removeRigidBody(f.get());
  if (after) {
    *after = setAside(held, rep.lifted);
    rep.moved = movedBetween(before, *after);
  }
  restore(before);
  return rep;
}

State World::Impl::setAside(const State& held, const std::vector<int>& lifted) {
  // The lifted objects go down outside the workspace, in a row along +x beyond x_max, each on
  // the orientation its case line gives it (a resting pose) and at the case's height; a slot
  // is taken where an earlier grasp set an object down already.
  std::vector<float> d = held.data();
  const State cased = stateFromScene(held.scene());
  const Workspace& ws = cfg.workspace;
  const double slot = 0.25;  // m between set-down objects: wider than any object here
  int next = 0;
  for (int i = 0; i < held.numObjects(); ++i) {
    const Pose p = held.pose(i);
    if (!ws.contains(p.x, p.y) && std::find(lifted.begin(), lifted.end(), i) == lifted.end()) ++next;
  }
  for (int i : lifted) {
    float* v = &d[i * State::kFloatsPerObject];
    const float* c = &cased.data()[i * State::kFloatsPerObject];
    const Pose pc = cased.pose(i);
    // Keep the case pose's offset from the origin to the centre of mass.
    const double x = ws.x_max + slot * (next + 1), y = 0.5 * (ws.y_min + ws.y_max);
    v[0] = static_cast<float>(c[0] - pc.x + x);
    v[1] = static_cast<float>(c[1] - pc.y + y);
    v[2] = c[2];
    for (int k = 3; k < State::kFloatsPerObject; ++k) v[k] = k < 12 ? c[k] : 0.0f;
    ++next;
  }
  restore(State(held.scene(), std::move(d)));
  bool settled = false;
  settle(cfg.load_settle_steps, settled);
  // Keep the poses, drop the residual velocities (as a loaded case).
  return withoutVelocities(snapshot());
}

World::World(const SimConfig& config) : impl_(std::make_unique<Impl>(config)) {}
World::~World() = default;

State World::load(std::shared_ptr<const Scene> scene) {
  if (!scene || scene->objects.empty()) throw std::invalid_argument("World::load: empty scene");
  impl_->restore(stateFromScene(scene));
  bool settled = false;
  impl_->settle(impl_->cfg.load_settle_steps, settled);
  return restAt(impl_->snapshot());
}

State World::restAt(const State& s) {
  // Keep the settled poses, drop the residual velocities.
  State rest = withoutVelocities(s);
  impl_->restore(rest);
  return rest;
}

State World::gather(double x, double y, double accel, int steps) {
  Impl& w = *impl_;
  w.restore(w.snapshot());
  const btVector3 centre(btScalar(x), btScalar(y), 0);
  for (int k = 0; k < steps; ++k) {
    for (auto& b : w.bodies) {
      btVector3 d = centre - b->getCenterOfMassPosition();
      d.setZ(0);
      if (d.length() > 0.001f) b->applyCentralForce(d.normalized() * btScalar(accel * w.cfg.object_mass));
    }
    w.step();
  }
  bool settled = false;
  w.settle(w.cfg.load_settle_steps, settled);
  return restAt(w.snapshot());
}

void World::restore(const State& state) { impl_->restore(state); }
State World::state() const { return impl_->snapshot(); }
PushReport World::push(const Push& p, const std::atomic<bool>* cancel) { return impl_->push(p, cancel); }
GraspReport World::grasp(const Grasp& g, State* after) { return impl_->grasp(g, after); }

bool World::tipBlocked(double x, double y) const {
  const btTransform saved = impl_->tip->getWorldTransform();
  impl_->tip->setWorldTransform(
      btTransform(btQuaternion::getIdentity(),
                  btVector3(btScalar(x), btScalar(y), btScalar(impl_->tipCentreZ()))));
  const bool hit = impl_->overlapping(impl_->tip.get()) != nullptr;
  impl_->tip->setWorldTransform(saved);
  return hit;
}

int World::graspDescentCollision(const Grasp& g) const { return impl_->descentCollision(g); }
double World::topHeight(int object) const { return impl_->topHeight(object); }
const SimConfig& World::config() const { return impl_->cfg; }
int World::numObjects() const { return static_cast<int>(impl_->bodies.size()); }
long long World::totalSteps() const { return impl_->total_steps; }

}  // namespace sim

