// keyrig/eval/evaluation_report.hpp — the numbers `keyrig eval` reports: how closely an animated
// rig follows a keypoint clip ("is it the tracker or the solver?"), per frame and in summary.
// Plain data, filled by pipeline::evaluate and written by io/eval_report_io.hpp.
//
// Units: angles in degrees; positions, errors and skating in the rig's metres (keypoints scaled
// by `root_scale`, the same factor the solver uses for the root); jitter in m/s² (rig metres);
// times in seconds (the keypoint clip's own). Per-frame series have one entry per keypoint
// frame; NaN marks a frame where a quantity cannot be measured (low confidence, clip edges).
#pragma once

#include <string>
#include <vector>

#include "keyrig/eval/direction_error.hpp"
#include "keyrig/eval/motion_metrics.hpp"

namespace keyrig::eval {

struct ReferenceReport {
  std::string label;  // the plan's label: "LeftUpLeg -> LeftLeg", "Hips reference 0", ...
  std::string joint;  // the joint it orients
  Summary error_deg;  // over the frames where it is measurable
};

struct FootReport {
  std::string name;  // rig joint name
  int input_contact_frames = 0, output_contact_frames = 0;
  Skating input, output;  // metres (rig scale)
};

struct EvaluationReport {
  std::string model, animated, keypoints, animation, map;  // files, animation name, map description
  int frame_count = 0;
  double fps = 0.0;
  std::vector<double> times_s;
  double min_confidence = 0.5;

  // Direction error of every Points reference of the map (DirectionErrors).
  std::vector<ReferenceReport> references;
  Summary direction_deg;             // over all references and frames
  Summary per_reference_median_deg;  // over the references' medians ("mapped bones")
  std::vector<double> frame_direction_mean_deg, frame_direction_max_deg;

  // Joint positions against the points of the map's joints (JointMapping::point).
  double root_scale = 1.0;
  int position_joints = 0;
  Measure mpjpe_m, pa_mpjpe_m;  // PA: per-frame similarity alignment (Umeyama)
  std::vector<double> frame_mpjpe_m, frame_pa_mpjpe_m;
  // Mean relative difference between the rig's bone lengths and the scaled subject's (median over
  // frames) on the same joint pairs; large values mean MPJPE mostly measures proportions.
  double proportion_mismatch = 0.0;
  bool positions_comparable = true;  // proportion_mismatch ≤ 10 %
  std::string position_note;

  // Motion quality.
  Measure input_bone_length_drift;  // dimensionless (std / mean of point distances)
  Measure input_jitter_mps2, output_jitter_mps2;
  std::vector<double> frame_input_jitter_mps2, frame_output_jitter_mps2;
  std::vector<FootReport> feet;  // humanoid rigs: left and right foot

  // Frames held: driven joints the solver would hold for lack of confident references.
  int driven_joints = 0;
  std::vector<int> frame_held_joints;
  int frames_with_held_joints = 0;
  long held_joint_frames = 0;
};

}  // namespace keyrig::eval
