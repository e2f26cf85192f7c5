#include "robot/ur_kinematics.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <cmath>

namespace robot {
namespace {

constexpr double kPi = 3.14159265358979323846;
// UR5e, standard DH: d, a, alpha.
constexpr double kD[6] = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
constexpr double kA[6] = {0, -0.425, -0.3922, 0, 0, 0};
constexpr double kAlpha[6] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};

Eigen::Isometry3d fk(const Joints& q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    Eigen::Isometry3d l = Eigen::Isometry3d::Identity();
    l.rotate(Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()));
    l.translate(Eigen::Vector3d(kA[i], 0, kD[i]));
    l.rotate(Eigen::AngleAxisd(kAlpha[i], Eigen::Vector3d::UnitX()));
    t = t * l;
  }
  return t * Eigen::Translation3d(0, 0, kToolLength);
}

Eigen::Isometry3d toIso(const std::array<double, 6>& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d r(p[3], p[4], p[5]);
  const double n = r.norm();
  if (n > 1e-12) t.rotate(Eigen::AngleAxisd(n, r / n));
  t.pretranslate(Eigen::Vector3d(p[0], p[1], p[2]));
  return t;
}

// Position error and rotation error (axis * angle) taking a to b.
Eigen::Matrix<double, 6, 1> error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = b.translation() - a.translation();
  const Eigen::AngleAxisd d(b.rotation() * a.rotation().transpose());
  e.tail<3>() = d.axis() * d.angle();
  return e;
}

}  // namespace

Joints homeJoints() { return {0.0, -kPi / 2, kPi / 2, -kPi / 2, -kPi / 2, 0.0}; }

std::array<double, 6> forwardKinematics(const Joints& q) {
  const Eigen::Isometry3d t = fk(q);
  const Eigen::AngleAxisd aa(t.rotation());
  const Eigen::Vector3d r = aa.axis() * aa.angle();
  return {t.translation().x(), t.translation().y(), t.translation().z(), r.x(), r.y(), r.z()};
}

Joints inverseKinematics(const std::array<double, 6>& pose, const Joints& seed) {
  const Eigen::Isometry3d goal = toIso(pose);
  Joints q = seed;
  for (int it = 0; it < 200; ++it) {
    const Eigen::Isometry3d cur = fk(q);
    const Eigen::Matrix<double, 6, 1> e = error(cur, goal);
    if (e.norm() < 1e-10) return q;
    Eigen::Matrix<double, 6, 6> j;
    for (int k = 0; k < 6; ++k) {
      Joints d = q;
      d[k] += 1e-7;
      j.col(k) = error(cur, fk(d)) / 1e-7;
    }
    const double lambda = 1e-4;
    const Eigen::Matrix<double, 6, 1> dq =
        j.transpose() * (j * j.transpose() + lambda * Eigen::Matrix<double, 6, 6>::Identity()).ldlt().solve(e);
    for (int k = 0; k < 6; ++k) q[k] += dq[k];
  }
  const Eigen::Matrix<double, 6, 1> e = error(fk(q), goal);
  return e.norm() < 1e-6 ? q : seed;
}

}  // namespace robot
