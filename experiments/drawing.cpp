#include "experiments/drawing.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <opencv2/imgproc.hpp>

#include "engine/planner.h"

namespace experiments {
namespace {

// cv::Point is (x = column, y = row).
cv::Point2f toPoint(const sim::Workspace& ws, double x, double y) {
  return {static_cast<float>((y - ws.y_min) / ws.resolution),
          static_cast<float>((x - ws.x_min) / ws.resolution)};
}

}  // namespace

void drawPush(std::vector<uint8_t>& rgb, int size, const sim::Workspace& ws, const sim::Push& p,
              const uint8_t c[3]) {
  cv::Mat img(size, size, CV_8UC3, rgb.data());
  cv::arrowedLine(img, toPoint(ws, p.x0, p.y0), toPoint(ws, p.x1, p.y1),
                  cv::Scalar(c[0], c[1], c[2]), 2, cv::LINE_AA, 0, 0.2);
  cv::circle(img, toPoint(ws, p.x0, p.y0), 3, cv::Scalar(c[0], c[1], c[2]), -1, cv::LINE_AA);
}

void drawGrasp(std::vector<uint8_t>& rgb, int size, const sim::SimConfig& cfg,
               const sim::Grasp& g, const uint8_t c[3]) {
  const sim::Workspace& ws = cfg.workspace;
  cv::Mat img(size, size, CV_8UC3, rgb.data());
  const double off = cfg.gripper_opening / 2 + cfg.finger_thickness / 2;
  const cv::Scalar colour(c[0], c[1], c[2]);
  for (int side : {-1, 1}) {
    const double fx = g.x + side * off * std::cos(g.theta);
    const double fy = g.y + side * off * std::sin(g.theta);
    // The pad's closing axis in image coordinates: world (cos, sin) -> (col, row) = (sin, cos).
    const float angle_deg =
        static_cast<float>(std::atan2(std::cos(g.theta), std::sin(g.theta)) * 180 / M_PI);
    const cv::RotatedRect pad(toPoint(ws, fx, fy),
                              cv::Size2f(static_cast<float>(cfg.finger_thickness / ws.resolution),
                                         static_cast<float>(cfg.finger_width / ws.resolution)),
                              angle_deg);
    cv::Point2f pts[4];
    pad.points(pts);
    std::vector<cv::Point> poly(pts, pts + 4);
    cv::polylines(img, poly, true, colour, 2, cv::LINE_AA);
  }
  cv::line(img, toPoint(ws, g.x - off * std::cos(g.theta), g.y - off * std::sin(g.theta)),
           toPoint(ws, g.x + off * std::cos(g.theta), g.y + off * std::sin(g.theta)), colour, 1,
           cv::LINE_AA);
  cv::circle(img, toPoint(ws, g.x, g.y), 3, colour, -1, cv::LINE_AA);
}

void blendJet(std::vector<uint8_t>& rgb, int size, const std::vector<float>& values, float vmax,
              const std::vector<uint8_t>& where, float alpha) {
  const size_t px = static_cast<size_t>(size) * size;
  if (values.size() != px || rgb.size() != 3 * px || (!where.empty() && where.size() != px))
    throw std::invalid_argument("blendJet: sizes do not match the image");
  cv::Mat grey(size, size, CV_8UC1);
  for (size_t i = 0; i < px; ++i)
    grey.data[i] = static_cast<uint8_t>(std::lround(255.0 * std::clamp(values[i] / std::max(vmax, 1e-6f), 0.0f, 1.0f)));
  cv::Mat jet;
  cv::applyColorMap(grey, jet, cv::COLORMAP_JET);  // BGR
  for (size_t i = 0; i < px; ++i) {
    if (!where.empty() && where[i] == 0) continue;
    for (int c = 0; c < 3; ++c)
      rgb[3 * i + c] = static_cast<uint8_t>(std::lround((1 - alpha) * rgb[3 * i + c] + alpha * jet.data[3 * i + 2 - c]));
  }
}

std::vector<uint8_t> graspPicture(const sim::Observation& obs, const nets::GraspResult& g, const sim::SimConfig& cfg,
                                  const std::vector<sim::Grasp>& also) {
  const int n = obs.size;
  const size_t px = static_cast<size_t>(n) * n;
  if (g.map.size() != px * nets::kGraspAngles) throw std::invalid_argument("graspPicture: the grasp result has no full map");
  std::vector<float> best(px, 0.0f);
  for (int a = 0; a < nets::kGraspAngles; ++a)
    for (size_t i = 0; i < px; ++i) best[i] = std::max(best[i], g.map[a * px + i]);
  std::vector<uint8_t> img = obs.color;
  std::vector<uint8_t> on(obs.mask.size());
  for (size_t i = 0; i < on.size(); ++i) on[i] = obs.mask[i] == 1;
  blendJet(img, n, best, 1.0f, on, 0.8f);
  const uint8_t white[3] = {255, 255, 255}, green[3] = {40, 230, 40};
  for (const sim::Grasp& a : also) drawGrasp(img, n, cfg, a, green);
  if (g.angle >= 0) drawGrasp(img, n, cfg, engine::graspFromResult(g, cfg.workspace), white);
  return img;
}

}  // namespace experiments
