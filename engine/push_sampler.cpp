#include "engine/push_sampler.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace engine {
namespace {

constexpr double kPi = 3.14159265358979323846;

double angleDiff(double a, double b) {
  double d = std::fmod(std::abs(a - b), 2 * kPi);
  return d > kPi ? 2 * kPi - d : d;
}

// True when any pixel of `mask` (non-zero) lies in the square corridor cross-section at
// (r, c) across direction (dr, dc) with the given half width.
bool corridorHits(const cv::Mat& mask, double r, double c, double dr, double dc, int half) {
  for (int k = -half; k <= half; ++k) {
    const int rr = static_cast<int>(std::lround(r - dc * k));
    const int cc = static_cast<int>(std::lround(c + dr * k));
    if (rr >= 0 && rr < mask.rows && cc >= 0 && cc < mask.cols && mask.at<uint8_t>(rr, cc))
      return true;
  }
  return false;
}

bool discFree(const cv::Mat& any, int r, int c, int radius) {
  for (int dr = -radius; dr <= radius; ++dr)
    for (int dc = -radius; dc <= radius; ++dc) {
      if (dr * dr + dc * dc > radius * radius) continue;
      const int rr = r + dr, cc = c + dc;
      if (rr >= 0 && rr < any.rows && cc >= 0 && cc < any.cols && any.at<uint8_t>(rr, cc))
        return false;
    }
  return true;
}

}  // namespace

std::vector<PushCandidate> samplePushes(const sim::Observation& obs, const sim::Workspace& ws,
                                        uint64_t seed, const PushSamplerConfig& cfg) {
  const int n = obs.size;
  const cv::Mat ids(n, n, CV_8U, const_cast<uint8_t*>(obs.mask.data()));
  // Each object's bounding box, in one pass over the mask: its moments, contour and corridor
  // are then found within the box (one pixel wider, where the image allows: findContours sees
  // the same neighbourhood) instead of over the whole image once an object.
  struct Box {
    int r0, c0, r1, c1;
  };
  std::vector<Box> boxes(256, Box{n, n, -1, -1});
  int max_id = 0;
  for (int r = 0; r < n; ++r) {
    const uint8_t* row = obs.mask.data() + static_cast<size_t>(r) * n;
    for (int c = 0; c < n; ++c)
      if (const int id = row[c]) {
        Box& b = boxes[id];
        b.r0 = std::min(b.r0, r), b.r1 = std::max(b.r1, r);
        b.c0 = std::min(b.c0, c), b.c1 = std::max(b.c1, c);
        max_id = std::max(max_id, id);
      }
  }
  std::vector<PushCandidate> out;
  for (int id = 1; id <= max_id; ++id) {
    const Box& b = boxes[id];
    if (b.r1 < 0) continue;  // not in view
    const int r0 = std::max(0, b.r0 - 1), c0 = std::max(0, b.c0 - 1);
    const cv::Rect roi(c0, r0, std::min(n - 1, b.c1 + 1) - c0 + 1, std::min(n - 1, b.r1 + 1) - r0 + 1);
    const cv::Mat mine = ids(roi) == id;  // the object in its box; (r0, c0) is its origin
    const cv::Moments m = cv::moments(mine, true);
    if (m.m00 < cfg.min_object_pixels) continue;
    // Image coordinates: x = column, y = row. Centroid and principal axis from moments.
    const double cc = c0 + m.m10 / m.m00, cr = r0 + m.m01 / m.m00;
    const double axis = 0.5 * std::atan2(2 * m.mu11, m.mu20 - m.mu02);  // in (col, row)
    std::vector<double> dirs;  // direction of motion in (row, col): angle = atan2(dc, dr)
    for (int k = 0; k < 4; ++k) {
      const double a = axis + k * kPi / 2;  // (col, row) angle
      dirs.push_back(std::atan2(std::cos(a), std::sin(a)));
    }
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mine, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, cv::Point(c0, r0));
    for (const auto& contour : contours)
      for (const cv::Point& p : contour) {
        const double dr = cr - p.y, dc = cc - p.x;
        if (dr * dr + dc * dc < 1e-9) continue;
        const double a = std::atan2(dc, dr);
        bool far = true;
        for (double t : dirs) far = far && angleDiff(a, t) > cfg.min_angle_gap;
        if (far) dirs.push_back(a);
      }
    for (double a : dirs) {
      const double dr = std::cos(a), dc = std::sin(a);  // unit motion in (row, col)
      // Walk back from the centroid until the tip's corridor clears the object.
      double back = 0;
      while (back < n && corridorHits(mine, cr - r0 - dr * back, cc - c0 - dc * back, dr, dc,
                                      cfg.corridor_half_width))
        back += 1;
      back += cfg.clearance;
      std::vector<int> tries = {0};
      tries.insert(tries.end(), cfg.retreats.begin(), cfg.retreats.end());
      for (int extra : tries) {
        const double b = back + extra;
        const int sr = static_cast<int>(std::lround(cr - dr * b));
        const int sc = static_cast<int>(std::lround(cc - dc * b));
        if (sr < cfg.border || sc < cfg.border || sr >= n - cfg.border || sc >= n - cfg.border)
          continue;
        if (!discFree(ids, sr, sc, cfg.tip_radius_px)) continue;
        PushCandidate pc;
        pc.object = id - 1;
        pc.start = {sr, sc};
        double x0, y0;
        sim::pixelToWorld(ws, pc.start, x0, y0);
        // Row follows x and column follows y: the motion (dr, dc) is (dx, dy).
        pc.push = {x0, y0, x0 + dr * cfg.push_length, y0 + dc * cfg.push_length};
        pc.angle = std::atan2(dc, dr);
        out.push_back(pc);
        break;
      }
    }
  }
  // Fisher-Yates with our own index draw, so the order is the same on every platform.
  std::mt19937_64 rng(seed);
  for (size_t i = out.size(); i > 1; --i) std::swap(out[i - 1], out[rng() % i]);
  return out;
}

}  // namespace engine
