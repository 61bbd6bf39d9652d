// keyrig/demo/synthetic_clip.hpp — synthetic MediaPipe Pose clips for `keyrig demo` and tests.
//
// A parametric subject (its own proportions, deliberately different from the demo character's,
// so that retargeting is exercised) is posed by forward kinematics each frame and emits the 33
// MediaPipe Pose landmarks (keypoints::layout_names(Layout::MediaPipe33), in that order).
//
// Output frame and units: keyrig's (math/conventions.hpp): metres, +Y up, the subject faces +Z
// with its own LEFT side at +X, heels and foot_index points on y = 0 (the feet stay planted in
// every motion, so the clip's lowest foot point is exactly y = 0). Bone lengths (distances
// between landmarks on the same rigid segment, e.g. shoulder–elbow, knee–ankle, ankle–heel) are
// constant over the clip up to rounding.
#pragma once

#include <string>

#include "keyrig/core/result.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"

namespace keyrig::demo {

struct SyntheticMotion {
  enum class Kind {
    // Starts with both arms hanging (A-pose-ish, hands beside the hips); the left arm rises
    // sideways (abduction 6° → 170°, with the external rotation a real shoulder needs) until the
    // left wrist is well above the head at the last frame. The right arm stays down.
    RaiseLeftArm,
    // The mirror image of RaiseLeftArm.
    RaiseRightArm,
    // About 4 s of friendly motion: the left arm rises and waves (elbow flexing in the frontal
    // plane), a slight squat (knees bend forward, feet planted, torso leans forward a little),
    // a torso twist and a head turn toward the waving hand. Timings scale with duration_s.
    // Confidence handling is exercised: right_wrist has confidence 0.3 while 0.375 ≤ t / duration_s <
    // 0.45 (1.5 s ≤ t < 1.8 s for the default 4 s), every other point always 1.
    Demo,
  };
  Kind kind = Kind::Demo;     // which motion; default Demo
  double duration_s = 4.0;    // clip length in seconds, in (0, 3600]; default 4
  double fps = 30.0;          // sample rate in frames per second, in (0, 1000]; default 30
  double subject_height_m = 1.75;  // subject's standing height, in [0.5, 3]; default 1.75

  // InvalidArgument naming the field when a value is outside its documented range or not finite.
  [[nodiscard]] Status validate() const;
};

// The clip: layout "mediapipe33", names = the 33 MediaPipe names, fps = motion.fps,
// frame_count = round(duration_s · fps) + 1 (both ends included), times_s[f] = f / fps,
// source = "<demo>", confidence 1 except as documented for Kind::Demo.
// Precondition (asserted): motion.validate() succeeds. Allocates.
keypoints::KeypointClip synthesize_mediapipe_clip(const SyntheticMotion& motion = {});

// Serialises a 33-point clip in MediaPipe's own world-landmark convention:
//   {"fps": N, "frames": [[{"x":..,"y":..,"z":..,"visibility":..} × 33], ...]}
// MediaPipe world landmarks are metres, with the origin at the midpoint of the two hip landmarks
// (per frame), x right, y DOWN and z away from the camera, the subject facing the camera. From
// keyrig's frame this is p_mp = (x, −y, −z) of (p − hip_midpoint). visibility = confidence.
// Numbers are written with round-trip precision. Reading the result back with
// io::read_keypoints_from_memory therefore restores each frame's positions relative to its hip
// midpoint; the absolute translation is lost (as with real MediaPipe output) and the reader puts
// the lowest confident foot point of the clip on y = 0.
// Precondition (asserted): clip has 33 points and positions/confidence sized accordingly.
// Allocates.
std::string to_mediapipe_world_json(const keypoints::KeypointClip& clip);

}  // namespace keyrig::demo
