#include "robot/calibration.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace robot {
namespace {

Eigen::Matrix3d rotationOf(const std::array<double, 6>& p) {
  const Eigen::Vector3d r(p[3], p[4], p[5]);
  return r.norm() < 1e-12 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
}

// Depth at a sub-pixel position (bilinear over the four neighbours that have depth).
bool depthAt(const RgbdFrame& f, double u, double v, double& z) {
  const Intrinsics& k = f.intrinsics;
  const double x = u - 0.5, y = v - 0.5;
  const int u0 = static_cast<int>(std::floor(x)), v0 = static_cast<int>(std::floor(y));
  double sum = 0, wsum = 0;
  for (int dv = 0; dv <= 1; ++dv)
    for (int du = 0; du <= 1; ++du) {
      const int uu = u0 + du, vv = v0 + dv;
      if (uu < 0 || vv < 0 || uu >= k.width || vv >= k.height) continue;
      const uint16_t d = f.depth[static_cast<size_t>(vv) * k.width + uu];
      if (!d) continue;
      const double w = (du ? x - u0 : 1 - (x - u0)) * (dv ? y - v0 : 1 - (y - v0));
      sum += w * d * k.depth_scale;
      wsum += w;
    }
  if (wsum < 0.5) return false;
  z = sum / wsum;
  return true;
}

struct Fit {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  double s = 1, rms = 0;
};

// Umeyama: b = s R a + t in the least squares.
Fit umeyama(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  const size_t n = a.size();
  Eigen::Vector3d ma = Eigen::Vector3d::Zero(), mb = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) ma += a[i] / n, mb += b[i] / n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double va = 0;
  for (size_t i = 0; i < n; ++i) {
    cov += (b[i] - mb) * (a[i] - ma).transpose() / n;
    va += (a[i] - ma).squaredNorm() / n;
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;
  Fit f;
  f.R = svd.matrixU() * S * svd.matrixV().transpose();
  f.s = (svd.singularValues().asDiagonal() * S).trace() / va;
  f.t = mb - f.s * f.R * ma;
  double e = 0;
  for (size_t i = 0; i < n; ++i) e += (f.s * f.R * a[i] + f.t - b[i]).squaredNorm();
  f.rms = std::sqrt(e / n);
  return f;
}

}  // namespace

bool findCorners(const RgbdFrame& f, const Checkerboard& b, std::vector<std::array<double, 2>>& uv) {
  const Intrinsics& k = f.intrinsics;
  cv::Mat rgb(k.height, k.width, CV_8UC3, const_cast<uint8_t*>(f.color.data())), grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  std::vector<cv::Point2f> pts;
  if (!cv::findChessboardCorners(grey, cv::Size(b.cols, b.rows), pts,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return false;
  cv::cornerSubPix(grey, pts, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 0.001));
  uv.clear();
  // OpenCV's corner coordinates put pixel centres at integers; ours at +0.5.
  for (const cv::Point2f& p : pts) uv.push_back({p.x + 0.5, p.y + 0.5});
  return static_cast<int>(uv.size()) == b.cols * b.rows;
}

CalibrationResult calibrate(const std::vector<CalibrationSample>& samples, const Checkerboard& b) {
  // Per sample: the corners in the camera frame and in the base frame, in OpenCV's order and
  // in its reverse (a board may be found rotated by 180 degrees).
  // OpenCV's order may run either way along either axis of the board. A planar board fits all
  // four labellings equally well, each with another camera pose, so the labelling of every view
  // is the one whose pose agrees with the first view's (tried with each of its four).
  struct View {
    std::vector<Eigen::Vector3d> cam, labels[4];
  };
  std::vector<View> views;
  for (const CalibrationSample& s : samples) {
    std::vector<std::array<double, 2>> uv;
    if (!findCorners(s.frame, b, uv)) continue;
    const Intrinsics& k = s.frame.intrinsics;
    const Eigen::Matrix3d Rt = rotationOf(s.tool_pose);
    const Eigen::Vector3d tt(s.tool_pose[0], s.tool_pose[1], s.tool_pose[2]);
    View v;
    bool ok = true;
    const int n = b.cols * b.rows;
    std::vector<Eigen::Vector3d> lab[4];
    for (int c = 0; c < n && ok; ++c) {
      double z;
      if (!depthAt(s.frame, uv[c][0], uv[c][1], z)) {
        ok = false;
        break;
      }
      v.cam.emplace_back((uv[c][0] - k.cx) * z / k.fx, (uv[c][1] - k.cy) * z / k.fy, z);
      const int i = c % b.cols, j = c / b.cols, mi = b.cols - 1 - i, mj = b.rows - 1 - j;
      const std::array<double, 3> ps[4] = {b.corner(i, j), b.corner(mi, mj), b.corner(mi, j), b.corner(i, mj)};
      for (int l = 0; l < 4; ++l) lab[l].push_back(Rt * Eigen::Vector3d(ps[l][0], ps[l][1], ps[l][2]) + tt);
    }
    if (!ok) continue;
    for (int l = 0; l < 4; ++l) v.labels[l] = std::move(lab[l]);
    views.push_back(std::move(v));
  }
  if (views.size() < 3)
    throw std::runtime_error("calibration: the board was found in " + std::to_string(views.size()) + " of " +
                             std::to_string(samples.size()) + " images; at least 3 are needed");
  Fit best;
  best.rms = std::numeric_limits<double>::infinity();
  int used = 0;
  std::vector<std::array<Fit, 4>> fits(views.size());
  for (size_t k = 0; k < views.size(); ++k)
    for (int l = 0; l < 4; ++l) fits[k][l] = umeyama(views[k].cam, views[k].labels[l]);
  for (int first = 0; first < 4; ++first) {
    const Fit& ref = fits[0][first];
    // Pose distance: rotation (Frobenius) plus translation per 10 cm.
    auto dist = [&](const Fit& f) { return (f.R - ref.R).norm() + (f.t - ref.t).norm() / 0.1; };
    std::vector<Eigen::Vector3d> a, c;
    for (size_t k = 0; k < views.size(); ++k) {
      int pick = 0;
      for (int l = 1; l < 4; ++l)
        if (dist(fits[k][l]) < dist(fits[k][pick])) pick = l;
      if (k == 0) pick = first;
      a.insert(a.end(), views[k].cam.begin(), views[k].cam.end());
      c.insert(c.end(), views[k].labels[pick].begin(), views[k].labels[pick].end());
    }
    const Fit g = umeyama(a, c);
    if (g.rms < best.rms) best = g, used = static_cast<int>(a.size());
  }
  CalibrationResult r;
  for (int i = 0; i < 9; ++i) r.pose.R[i] = best.R(i / 3, i % 3);
  for (int i = 0; i < 3; ++i) r.pose.t[i] = best.t[i];
  r.depth_scale = best.s;
  r.rms = best.rms;
  r.corners = used;
  r.samples = static_cast<int>(views.size());
  return r;
}

std::string calibrationToJson(const CalibrationResult& r) {
  nlohmann::json j = {{"format", "moretree-calibration"}, {"version", 1},
                      {"R", r.pose.R}, {"t", r.pose.t}, {"depth_scale", r.depth_scale},
                      {"rms_m", r.rms}, {"corners", r.corners}, {"samples", r.samples}};
  return j.dump(2) + "\n";
}

CalibrationResult calibrationFromJson(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::invalid_argument(source + ": invalid JSON: " + e.what());
  }
  auto numbers = [&](const char* key, size_t n) {
    if (!j.contains(key) || !j[key].is_array() || j[key].size() != n)
      throw std::invalid_argument(source + ": field " + key + ": expected " + std::to_string(n) + " numbers");
    std::vector<double> v;
    for (const auto& x : j[key]) {
      if (!x.is_number()) throw std::invalid_argument(source + ": field " + key + ": expected numbers");
      v.push_back(x.get<double>());
    }
    return v;
  };
  CalibrationResult r;
  const auto R = numbers("R", 9), t = numbers("t", 3);
  std::copy(R.begin(), R.end(), r.pose.R.begin());
  std::copy(t.begin(), t.end(), r.pose.t.begin());
  if (!j.contains("depth_scale") || !j["depth_scale"].is_number() || !(j["depth_scale"].get<double>() > 0))
    throw std::invalid_argument(source + ": field depth_scale: expected a positive number");
  r.depth_scale = j["depth_scale"].get<double>();
  Eigen::Matrix3d M;
  for (int i = 0; i < 9; ++i) M(i / 3, i % 3) = R[i];
  if ((M * M.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || M.determinant() < 0)
    throw std::invalid_argument(source + ": field R: not a rotation matrix");
  return r;
}

}  // namespace robot
