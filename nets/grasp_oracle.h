// Stand-ins for the networks, behind the same Evaluator interface: a geometric grasp oracle
// and a constant push prior. They let the search run and be tested without trained weights.
#pragma once

#include "nets/evaluator.h"

namespace nets {

/// The gripper as seen from above, in metres (the simulator's defaults).
struct OracleConfig {
  double resolution = 0.002;        ///< metres per pixel of the observation
  double opening = 0.07;            ///< inner distance of the open fingers
  double finger_thickness = 0.0275; ///< along the closing axis
  double finger_width = 0.022;      ///< across the closing axis
  double grasp_depth = 0.04;        ///< fingertips go this far below the target's top
  int stride = 2;                   ///< grasp centres on every n-th target pixel (1 for maps)
  int safety_px = 1;                ///< pads are inflated by this much before the hard check
                                    ///< (renders sample pixel centres: an edge may hide in a pixel)
  int margin_px = 2;                ///< further clearance that earns the higher value
  double push_value = 0.5;          ///< the constant prior of every push, [0, eta]
};

/// The grasp oracle: a grasp at a target pixel and orientation gets a value when its open
/// fingers descend onto nothing taller than the fingertips, nothing but the target lies
/// between them, and the target's centre lies within the middle half of the pads' width. Values: 0 (no such grasp), else 0.85, plus 0.1 when the fingers also keep
/// `margin_px` of clearance, plus up to 0.05 for closeness to the target's centre; all above
/// the grasp threshold 0.8. Push values are the constant prior. Thread-safe (no state).
class OracleEvaluator : public Evaluator {
 public:
  explicit OracleEvaluator(const OracleConfig& cfg = {});
  std::vector<GraspResult> evaluateGrasps(const std::vector<GraspQuery>& batch) override;
  std::vector<std::vector<float>> evaluatePushes(const std::vector<PushQuery>& batch) override;
  std::string name() const override { return "oracle"; }

  /// The oracle's value of one grasp (pixel, orientation index) of an observation.
  float graspValue(const sim::Observation& obs, int row, int col, int angle) const;
  GraspResult evaluate(const sim::Observation& obs, bool want_map) const;

 private:
  struct Offset {
    int dr, dc;
  };
  struct AngleMasks {
    std::vector<Offset> fingers;  ///< both finger pads
    std::vector<Offset> margin;   ///< the ring of margin_px around them
    std::vector<Offset> between;  ///< the closing region between the pads
  };
  float value(const sim::Observation& obs, const std::vector<uint8_t>& tall,
              const std::vector<uint8_t>& other_tall, int row, int col, int angle,
              double centre_r, double centre_c, double radius) const;

  OracleConfig cfg_;
  double centre_tolerance_ = 0;  ///< px: how far across the pads the target's centre may lie
  std::vector<AngleMasks> masks_;
};

}  // namespace nets
