#include "keyrig/demo/synthetic_clip.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "keyrig/keypoints/layouts.hpp"
#include "keyrig/math/conventions.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::demo {

namespace {

using math::Mat3;
using math::Vec3;
using math::rad_from_deg;

// MediaPipe Pose landmark indices (keypoints::layout_names(Layout::MediaPipe33) order).
enum Landmark : int {
  kNose,
  kLeftEyeInner,
  kLeftEye,
  kLeftEyeOuter,
  kRightEyeInner,
  kRightEye,
  kRightEyeOuter,
  kLeftEar,
  kRightEar,
  kMouthLeft,
  kMouthRight,
  kLeftShoulder,
  kRightShoulder,
  kLeftElbow,
  kRightElbow,
  kLeftWrist,
  kRightWrist,
  kLeftPinky,
  kRightPinky,
  kLeftIndex,
  kRightIndex,
  kLeftThumb,
  kRightThumb,
  kLeftHip,
  kRightHip,
  kLeftKnee,
  kRightKnee,
  kLeftAnkle,
  kRightAnkle,
  kLeftHeel,
  kRightHeel,
  kLeftFootIndex,
  kRightFootIndex,
  kLandmarkCount,
};

// The subject's proportions as fractions of its height (anthropometric averages, rounded). They
// differ on purpose from the demo character's (longer arms, lower hips, narrower shoulders).
struct Subject {
  double ankle_h, ankle_back, thigh, shin, heel_back, foot_fwd, hip_hw, torso, shoulder_hw, upper_arm,
      forearm, neck_to_head, scale;

  explicit Subject(double h)
      : ankle_h(0.039 * h),
        ankle_back(0.029 * h),
        thigh(0.245 * h),
        shin(0.240 * h),
        heel_back(0.030 * h),
        foot_fwd(0.110 * h),
        hip_hw(0.055 * h),
        torso(0.300 * h),
        shoulder_hw(0.105 * h),
        upper_arm(0.180 * h),
        forearm(0.155 * h),
        neck_to_head(0.100 * h),
        scale(h / 1.75) {}

  // Hip height with both legs almost straight (a small knee flex keeps the IK well-conditioned).
  double standing_hip_y() const { return ankle_h + 0.99 * (thigh + shin); }
};

struct ArmPose {
  double abduction = rad_from_deg(6);  // away from the body in the frontal plane; 0 = hanging
  double flexion = 0.0;                // forward in the sagittal plane
  double twist = 0.0;                  // external rotation about the upper arm
  double elbow = rad_from_deg(5);      // elbow flexion, ≥ 0 (bends anteriorly only)
};

struct SubjectPose {
  Vec3 pelvis = Vec3::Zero();  // midpoint of the hip landmarks, world
  double torso_yaw = 0.0;      // + turns the chest toward the subject's left (+X)
  double torso_pitch = 0.0;    // + leans forward
  double head_yaw = 0.0;       // + turns the face toward the subject's left
  double head_pitch = 0.0;     // + looks down
  ArmPose left, right;
};

Mat3 rot_x(double a) { return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix(); }
Mat3 rot_y(double a) { return Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix(); }
Mat3 rot_z(double a) { return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(); }

double smoothstep(double x) {
  const double c = std::clamp(x, 0.0, 1.0);
  return c * c * (3.0 - 2.0 * c);
}
// 0 before a, rises over `ramp` to 1, stays 1, falls to 0 at b. Smooth (C1).
double window(double s, double a, double b, double ramp) {
  return smoothstep((s - a) / ramp) * (1.0 - smoothstep((s - (b - ramp)) / ramp));
}

// Knee by two-bone IK in the plane of hip, ankle and the forward direction, so knees always
// bend forward and both segment lengths are exact.
Vec3 knee_position(const Vec3& hip, const Vec3& ankle, double l1, double l2, const Vec3& fwd) {
  const Vec3 v = ankle - hip;
  const double d = v.norm();
  assert(d < l1 + l2 && d > std::abs(l1 - l2));
  const Vec3 n = v / d;
  const double a = (l1 * l1 - l2 * l2 + d * d) / (2.0 * d);
  const double h = std::sqrt(std::max(0.0, l1 * l1 - a * a));
  const Vec3 perp = (fwd - fwd.dot(n) * n).normalized();
  return hip + a * n + h * perp;
}

// Poses one arm. `side` is +1 for the left arm, −1 for the right (mirror in x: rotations about
// the y and z axes change sign, rotations about x do not).
void pose_arm(const Subject& s, const Mat3& torso, const Vec3& shoulder, const ArmPose& arm,
              double side, Vec3& elbow, Vec3& wrist, Vec3& pinky, Vec3& index, Vec3& thumb) {
  const Mat3 upper = torso * rot_z(side * arm.abduction) * rot_x(-arm.flexion) *
                     rot_y(side * arm.twist);
  elbow = shoulder + upper * Vec3(0, -s.upper_arm, 0);
  const Mat3 fore = upper * rot_x(-arm.elbow);
  wrist = elbow + fore * Vec3(0, -s.forearm, 0);
  // Hand points in the forearm frame: palm toward the body, thumb forward.
  const double k = s.scale;
  pinky = wrist + fore * Vec3(side * -0.005 * k, -0.075 * k, -0.025 * k);
  index = wrist + fore * Vec3(side * -0.005 * k, -0.085 * k, 0.025 * k);
  thumb = wrist + fore * Vec3(side * -0.015 * k, -0.050 * k, 0.040 * k);
}

void pose_points(const Subject& s, const SubjectPose& p, std::array<Vec3, kLandmarkCount>& out) {
  const Vec3 fwd = Vec3::UnitZ();
  // Legs: ankles planted under and a little behind the hips (5 cm at 1.75 m: quiet standing keeps
  // the centre of mass that far in front of the ankles, filter/balance.hpp), knees by IK.
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const int o = side;  // left landmarks come first in each MediaPipe pair
    const Vec3 hip = p.pelvis + Vec3(sx * s.hip_hw, 0, 0);
    const Vec3 ankle(sx * s.hip_hw, s.ankle_h, -s.ankle_back);
    out[static_cast<size_t>(kLeftHip + o)] = hip;
    out[static_cast<size_t>(kLeftKnee + o)] = knee_position(hip, ankle, s.thigh, s.shin, fwd);
    out[static_cast<size_t>(kLeftAnkle + o)] = ankle;
    out[static_cast<size_t>(kLeftHeel + o)] = ankle + Vec3(0, -s.ankle_h, -s.heel_back);
    out[static_cast<size_t>(kLeftFootIndex + o)] = ankle + Vec3(0, -s.ankle_h, s.foot_fwd);
  }
  // Torso and shoulders.
  const Mat3 torso = rot_y(p.torso_yaw) * rot_x(p.torso_pitch);
  const Vec3 neck_base = p.pelvis + torso * Vec3(0, s.torso, 0);
  const Vec3 l_sh = neck_base + torso * Vec3(s.shoulder_hw, 0, 0);
  const Vec3 r_sh = neck_base + torso * Vec3(-s.shoulder_hw, 0, 0);
  out[kLeftShoulder] = l_sh;
  out[kRightShoulder] = r_sh;
  pose_arm(s, torso, l_sh, p.left, 1.0, out[kLeftElbow], out[kLeftWrist], out[kLeftPinky],
           out[kLeftIndex], out[kLeftThumb]);
  pose_arm(s, torso, r_sh, p.right, -1.0, out[kRightElbow], out[kRightWrist], out[kRightPinky],
           out[kRightIndex], out[kRightThumb]);
  // Face: offsets (metres at 1.75 m) from the point between the ears, in the head frame.
  const Mat3 head = torso * rot_y(p.head_yaw) * rot_x(p.head_pitch);
  const Vec3 c = neck_base + torso * Vec3(0, s.neck_to_head, 0);
  const double k = s.scale;
  const auto face = [&](double x, double y, double z) { return Vec3(c + head * (k * Vec3(x, y, z))); };
  out[kNose] = face(0, -0.005, 0.100);
  out[kLeftEyeInner] = face(0.015, 0.025, 0.088);
  out[kLeftEye] = face(0.032, 0.027, 0.083);
  out[kLeftEyeOuter] = face(0.046, 0.026, 0.074);
  out[kRightEyeInner] = face(-0.015, 0.025, 0.088);
  out[kRightEye] = face(-0.032, 0.027, 0.083);
  out[kRightEyeOuter] = face(-0.046, 0.026, 0.074);
  out[kLeftEar] = face(0.072, 0.0, -0.005);
  out[kRightEar] = face(-0.072, 0.0, -0.005);
  out[kMouthLeft] = face(0.024, -0.045, 0.085);
  out[kMouthRight] = face(-0.024, -0.045, 0.085);
}

// Raising one arm sideways to above the head: abduction 6° → 170°, with the external rotation
// (twist 0 → 90°) a shoulder needs to get there. `u` in [0, 1] is the eased progress.
ArmPose raised_arm(double u) {
  ArmPose a;
  a.abduction = rad_from_deg(6.0 + 164.0 * u);
  a.twist = rad_from_deg(90.0 * u);
  return a;
}

SubjectPose pose_at(const Subject& s, SyntheticMotion::Kind kind, double t_s, double duration_s) {
  SubjectPose p;
  p.pelvis = Vec3(0, s.standing_hip_y(), 0);
  switch (kind) {
    case SyntheticMotion::Kind::RaiseLeftArm:
      p.left = raised_arm(smoothstep(t_s / duration_s));
      return p;
    case SyntheticMotion::Kind::RaiseRightArm:
      p.right = raised_arm(smoothstep(t_s / duration_s));
      return p;
    case SyntheticMotion::Kind::Demo: break;
  }
  // Demo: timings authored for 4 s, scaled to the requested duration.
  const double q = 4.0 * t_s / duration_s;
  // Left arm: up to a waving pose (upper arm just above horizontal, forearm up, palm forward),
  // the wave being elbow flexion 90° ± 30° in the frontal plane.
  const double raise = window(q, 0.2, 3.0, 0.6);
  p.left.abduction = rad_from_deg(6.0 + 94.0 * raise);
  p.left.twist = rad_from_deg(90.0 * raise);
  p.left.elbow = rad_from_deg(5.0 + 85.0 * raise +
                              30.0 * std::sin(2.0 * math::kPi * 1.5 * (q - 0.8)) *
                                  window(q, 0.8, 2.6, 0.3));
  // Slight squat: hips down and back, torso leaning forward, right arm forward for balance.
  const double squat = window(q, 2.0, 3.8, 0.6);
  p.pelvis += Vec3(0, -0.07 * s.scale * squat, -0.03 * s.scale * squat);
  p.torso_pitch = rad_from_deg(12.0 * squat);
  p.right.flexion = rad_from_deg(25.0 * squat);
  p.right.elbow = rad_from_deg(5.0 + 20.0 * squat);
  p.right.abduction = rad_from_deg(6.0 + 3.0 * std::sin(math::kPi * q / 2.0));
  // Torso twist to the left and back.
  p.torso_yaw = rad_from_deg(15.0 * std::sin(math::kPi * (q - 1.0) / 2.0) * window(q, 1.0, 3.6, 0.5));
  // Head: looks toward the waving hand, then a little to the right and down during the squat.
  p.head_yaw = rad_from_deg(25.0 * window(q, 0.4, 2.6, 0.5) - 15.0 * window(q, 2.6, 3.9, 0.4));
  p.head_pitch = rad_from_deg(10.0 * squat);
  return p;
}

bool finite_in(double v, double lo, double hi) { return std::isfinite(v) && v > lo && v <= hi; }

}  // namespace

Status SyntheticMotion::validate() const {
  if (kind != Kind::RaiseLeftArm && kind != Kind::RaiseRightArm && kind != Kind::Demo)
    return make_error(ErrorCode::InvalidArgument, "unknown SyntheticMotion::Kind", "kind");
  if (!finite_in(duration_s, 0.0, 3600.0))
    return make_error(ErrorCode::InvalidArgument,
                      "expected duration_s in (0, 3600], got " + std::to_string(duration_s),
                      "duration_s");
  if (!finite_in(fps, 0.0, 1000.0))
    return make_error(ErrorCode::InvalidArgument,
                      "expected fps in (0, 1000], got " + std::to_string(fps), "fps");
  if (!(std::isfinite(subject_height_m) && subject_height_m >= 0.5 && subject_height_m <= 3.0))
    return make_error(ErrorCode::InvalidArgument,
                      "expected subject_height_m in [0.5, 3], got " +
                          std::to_string(subject_height_m),
                      "subject_height_m");
  return Ok{};
}

keypoints::KeypointClip synthesize_mediapipe_clip(const SyntheticMotion& motion) {
  assert(motion.validate().ok());
  keypoints::KeypointClip clip;
  clip.layout = std::string(keypoints::layout_id(keypoints::Layout::MediaPipe33));
  clip.names = keypoints::layout_name_strings(keypoints::Layout::MediaPipe33);
  assert(clip.names.size() == kLandmarkCount);
  clip.fps = motion.fps;
  clip.source = "<demo>";
  const Subject subject(motion.subject_height_m);
  const auto frames = static_cast<std::int64_t>(std::llround(motion.duration_s * motion.fps)) + 1;
  clip.times_s.reserve(static_cast<size_t>(frames));
  clip.positions.reserve(static_cast<size_t>(frames) * kLandmarkCount);
  clip.confidence.reserve(static_cast<size_t>(frames) * kLandmarkCount);
  std::array<Vec3, kLandmarkCount> points;
  for (std::int64_t f = 0; f < frames; ++f) {
    const double t_s = static_cast<double>(f) / motion.fps;
    // The last sample may overshoot duration_s by rounding; the motions clamp progress to 1.
    const SubjectPose pose = pose_at(subject, motion.kind, std::min(t_s, motion.duration_s),
                                     motion.duration_s);
    pose_points(subject, pose, points);
    clip.times_s.push_back(t_s);
    const double u = t_s / motion.duration_s;
    for (int i = 0; i < kLandmarkCount; ++i) {
      clip.positions.push_back(points[static_cast<size_t>(i)]);
      const bool dim = motion.kind == SyntheticMotion::Kind::Demo && i == kRightWrist &&
                       u >= 0.375 && u < 0.45;
      clip.confidence.push_back(dim ? 0.3f : 1.0f);
    }
  }
  return clip;
}

std::string to_mediapipe_world_json(const keypoints::KeypointClip& clip) {
  assert(clip.point_count() == kLandmarkCount);
  assert(clip.positions.size() == static_cast<size_t>(clip.frame_count()) * kLandmarkCount);
  assert(clip.confidence.size() == clip.positions.size());
  nlohmann::json frames = nlohmann::json::array();
  for (int f = 0; f < clip.frame_count(); ++f) {
    const Vec3 mid = 0.5 * (clip.position(f, kLeftHip) + clip.position(f, kRightHip));
    nlohmann::json frame = nlohmann::json::array();
    for (int i = 0; i < kLandmarkCount; ++i) {
      const Vec3 p = clip.position(f, i) - mid;
      // keyrig (x = subject's left, y up, z = subject's front, toward the camera) → MediaPipe
      // (x right in the image, y down, z away from the camera): a half turn about x.
      frame.push_back({{"x", p.x()},
                       {"y", -p.y()},
                       {"z", -p.z()},
                       {"visibility", static_cast<double>(clip.conf(f, i))}});
    }
    frames.push_back(std::move(frame));
  }
  nlohmann::json doc = {{"fps", clip.fps}, {"frames", std::move(frames)}};
  return doc.dump();
}

}  // namespace keyrig::demo
