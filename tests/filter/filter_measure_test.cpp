// Measurements behind docs/filtering.md: clean mocap clips from ../shared/data, made noisy with
// eval/noise_model.hpp, cleaned with filter/cleanup.hpp (and posed with pipeline::pose_clip), and
// measured with eval/motion_metrics.hpp against the clean clip. Each test prints its table row
// ("measure: ...") and asserts the targets, which fail when the filter is taken out.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "keyrig/eval/filter_metrics.hpp"
#include "keyrig/eval/motion_metrics.hpp"
#include "keyrig/eval/noise_model.hpp"
#include "keyrig/eval/step_response.hpp"
#include "keyrig/filter/cleanup.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/io/npy_io.hpp"
#include "keyrig/keypoints/body_parts.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "support/data_dir.hpp"

namespace keyrig {
namespace {

using filter::FilterMode;
using keypoints::KeypointClip;

struct Clip {
  io::BvhClip bvh;
  KeypointClip keypoints;
};

Clip load(const std::string& relative, double metres_per_unit) {
  const std::string path = test::require_data_file(relative);
  io::BvhReadOptions o;
  o.metres_per_unit = metres_per_unit;
  auto bvh = io::read_bvh(path, o);
  EXPECT_TRUE(bvh) << bvh.error().to_string();
  if (!bvh) return {};
  KeypointClip k = io::bvh_to_keypoints(*bvh);
  return {std::move(*bvh), std::move(k)};
}

constexpr double kCmuUnit = 0.056444;

// Gaussian tracker noise only (the jitter/lag/MPJPE targets).
eval::NoiseParams gaussian_noise() {
  eval::NoiseParams p;
  p.seed = 7;
  p.position_sigma_m = 0.01;
  return p;
}

// Everything a single-camera tracker does (docs/filtering.md, "tracker" noise).
eval::NoiseParams tracker_noise() {
  eval::NoiseParams p = gaussian_noise();
  p.depth_sigma_m = 0.02;
  p.swap_probability = 0.01;
  p.swap_frames = 3;
  p.teleport_probability = 0.002;
  p.teleport_distance_m = 0.5;
  p.dropout_probability = 0.003;
  p.dropout_max_frames = 12;
  return p;
}

struct Numbers {
  double jitter = 0, lag = 0, mpjpe = 0;
  double noise_jitter = 0;  // jitter of estimate − clean
  double position_lag = 0;  // eval::position_lag_frames
};

Numbers measure(const KeypointClip& estimate, const KeypointClip& clean) {
  Numbers n;
  n.jitter = eval::jitter(estimate).value;
  auto nj = eval::noise_jitter(estimate, clean);
  EXPECT_TRUE(nj);
  if (nj) n.noise_jitter = nj->value;
  auto pl = eval::position_lag_frames(estimate, clean);
  EXPECT_TRUE(pl);
  if (pl) n.position_lag = pl->value;
  auto lag = eval::lag_frames(estimate, clean, 10);
  EXPECT_TRUE(lag);
  if (lag) n.lag = lag->value;
  auto e = eval::mpjpe(estimate, clean);
  EXPECT_TRUE(e);
  if (e) n.mpjpe = e->value;
  return n;
}

KeypointClip cleaned(const KeypointClip& noisy, FilterMode mode,
                     filter::StreamSmoother smoother = filter::StreamSmoother::Fir) {
  KeypointClip c = noisy;
  filter::CleanupParams params;
  params.stream_smoother = smoother;
  auto r = filter::cleanup_clip(c, mode, params);
  EXPECT_TRUE(r);
  return c;
}

void print_row(const char* clip, const char* noise, const char* mode, const Numbers& n, const Numbers& raw,
               const Numbers& clean) {
  std::printf("measure: %-28s %-8s %-8s jitter %8.2f m/s² (clean %6.2f, ×%5.1f less)  noise jitter %8.2f (×%5.1f less)  "
              "lag %5.2f frames (positions %5.2f)  MPJPE %6.2f mm\n",
              clip, noise, mode, n.jitter, clean.jitter, raw.jitter / n.jitter, n.noise_jitter,
              raw.noise_jitter / n.noise_jitter, n.lag, n.position_lag, 1000.0 * n.mpjpe);
}

// Floors of the stream smoother's jitter reduction on one clip (total jitter and noise jitter,
// × less than raw), set just under what the defaults measure (docs/filtering.md); One Euro
// reaches about half of them, and the Kalman filter alone (the default before the designed FIR)
// misses the 120 fps dance's and the 30 fps punch's.
struct StreamFloors {
  double jitter = 1.0;
  double noise_jitter = 1.0;
  bool velocity_lag = true;  // assert lag_frames ≤ 1 (unreliable on very slow clips, see below)
  // Offline: 5× less total jitter (false where the clean motion's own acceleration is more than a
  // fifth of the raw jitter, e.g. running at 30 fps); 5× less noise jitter always.
  bool offline_total = true;
};

// Raw vs stream (the designed FIR, the default; One Euro and the Kalman filter alone printed for
// comparison) vs offline on one clip;
// asserts the targets. Stream: lag in [0, 1] frame by lag_frames and by position_lag_frames,
// MPJPE ≤ raw, the jitter floors. Offline: 5× less jitter (total and noise), |lag| ≤ 0.25 frame,
// MPJPE ≤ raw.
void check_keypoint_targets(const char* name, const KeypointClip& clean, const eval::NoiseParams& noise,
                            const char* noise_name, StreamFloors floors) {
  auto noisy = eval::add_noise(clean, noise);
  ASSERT_TRUE(noisy);
  const Numbers c = {eval::jitter(clean).value, 0.0, 0.0, 0.0, 0.0};
  const Numbers raw = measure(noisy->clip, clean);
  print_row(name, noise_name, "raw", raw, raw, c);
  print_row(name, noise_name, "one-euro", measure(cleaned(noisy->clip, FilterMode::Stream, filter::StreamSmoother::OneEuro), clean),
            raw, c);
  print_row(name, noise_name, "kalman", measure(cleaned(noisy->clip, FilterMode::Stream, filter::StreamSmoother::Kalman), clean), raw, c);
  for (FilterMode mode : {FilterMode::Stream, FilterMode::Offline}) {
    const Numbers f = measure(cleaned(noisy->clip, mode), clean);
    print_row(name, noise_name, std::string(filter::filter_mode_id(mode)).c_str(), f, raw, c);
    EXPECT_LE(f.mpjpe, raw.mpjpe) << name << " " << filter::filter_mode_id(mode);
    if (mode == FilterMode::Stream) {
      EXPECT_GE(raw.jitter / f.jitter, floors.jitter) << name;
      EXPECT_GE(raw.noise_jitter / f.noise_jitter, floors.noise_jitter) << name;
      if (floors.velocity_lag) {
        EXPECT_LE(f.lag, 1.0) << name;
        EXPECT_GE(f.lag, 0.0) << name;  // causal: it cannot lead
      }
      EXPECT_LE(f.position_lag, 1.0) << name;
      EXPECT_GE(f.position_lag, -0.1) << name;
    } else {
      if (floors.offline_total) {
        EXPECT_GE(raw.jitter / f.jitter, 5.0) << name;
      }
      EXPECT_GE(raw.noise_jitter / f.noise_jitter, 5.0) << name;
      EXPECT_LE(std::abs(f.lag), 0.25) << name;  // zero-phase
    }
  }
}

// Tuned on the two walks (CMU 02_01, Bandai walk); the other clips are the check.
TEST(FilterMeasure, CmuWalkKeypoints) {
  const Clip c = load("bvh/cmu/02_01.bvh", kCmuUnit);
  check_keypoint_targets("cmu/02_01 walk 120fps", c.keypoints, gaussian_noise(), "gauss", {5.5, 5.5});
}

TEST(FilterMeasure, CmuDanceKeypoints) {
  const Clip c = load("bvh/cmu/05_06.bvh", kCmuUnit);
  check_keypoint_targets("cmu/05_06 dance 120fps", c.keypoints, gaussian_noise(), "gauss", {5.0, 4.5});
}

// A slow clip (the motion's own acceleration is 6 m/s² at 120 fps): the velocities lag_frames
// correlates are mostly noise; it reads 1.2 frames for the Kalman filter alone and One Euro,
// 0.8 for the default.
TEST(FilterMeasure, CmuSlowKeypoints) {
  const Clip c = load("bvh/cmu/131_02.bvh", kCmuUnit);
  check_keypoint_targets("cmu/131_02 120fps", c.keypoints, gaussian_noise(), "gauss", {6.5, 6.5});
}

TEST(FilterMeasure, BandaiWalkKeypoints) {
  const Clip c = load("bvh/bandai_namco/dataset-1_walk_normal_001.bvh", 0.01);
  check_keypoint_targets("bandai walk 30fps", c.keypoints, gaussian_noise(), "gauss", {1.9, 2.0});
}

TEST(FilterMeasure, BandaiPunchKeypoints) {
  const Clip c = load("bvh/bandai_namco/dataset-1_punch_normal_001.bvh", 0.01);
  check_keypoint_targets("bandai punch 30fps", c.keypoints, gaussian_noise(), "gauss", {2.1, 2.2});
}

TEST(FilterMeasure, BandaiRunKeypoints) {
  const Clip c = load("bvh/bandai_namco/dataset-1_run_normal_001.bvh", 0.01);
  check_keypoint_targets("bandai run 30fps", c.keypoints, gaussian_noise(), "gauss", {1.4, 1.5, true, false});
}

TEST(FilterMeasure, CmuWalkTrackerNoise) {
  const Clip c = load("bvh/cmu/02_01.bvh", kCmuUnit);
  check_keypoint_targets("cmu/02_01 walk 120fps", c.keypoints, tracker_noise(), "tracker", {3.2, 3.2});
}

TEST(FilterMeasure, BandaiWalkTrackerNoise) {
  const Clip c = load("bvh/bandai_namco/dataset-1_walk_normal_001.bvh", 0.01);
  check_keypoint_targets("bandai walk 30fps", c.keypoints, tracker_noise(), "tracker", {1.8, 1.8});
}

// Step response of the stream cleaning (StreamCleanup: outlier stages, then the smoother) at rest:
// every point of a clip steps by `size` along +X at once. Steps well outside the 1 cm noise
// (5 and 10 cm; larger ones in one frame are teleports for the velocity gate, see
// kalman_test.cpp for the smoother alone) are followed within a frame; overshoot reported.
TEST(FilterMeasure, StreamStepResponse) {
  for (double fps : {120.0, 30.0})
    for (double size : {0.02, 0.05, 0.1})
      for (filter::StreamSmoother smoother : {filter::StreamSmoother::Kalman, filter::StreamSmoother::OneEuro, filter::StreamSmoother::Fir}) {
        const std::vector<std::string> names = {"left_wrist", "pelvis", "right_ankle"};
        KeypointClip clip;
        clip.names = names;
        clip.fps = fps;
        const int frames = 120, step = 60;
        for (int f = 0; f < frames; ++f) {
          clip.times_s.push_back(f / fps);
          for (size_t p = 0; p < names.size(); ++p) {
            clip.positions.push_back(math::Vec3(f >= step ? size : 0.0, 1.0 - 0.4 * double(p), 0.0));
            clip.confidence.push_back(1.0f);
          }
        }
        filter::CleanupParams params;
        params.stream_smoother = smoother;
        ASSERT_TRUE(filter::cleanup_clip(clip, FilterMode::Stream, params));
        std::vector<double> x;
        for (int f = 0; f < frames; ++f) x.push_back(clip.position(f, 0).x());
        auto r = eval::step_response(x, step, 0.0, size);
        ASSERT_TRUE(r) << r.error().to_string();
        const bool kalman = smoother == filter::StreamSmoother::Kalman;
        const bool fir = smoother == filter::StreamSmoother::Fir;
        std::printf("measure: step %3.0f mm at %3.0f fps, %-8s: delay %.2f frames, rise %.2f frames, overshoot %.0f %%\n",
                    1000 * size, fps, kalman ? "kalman" : fir ? "fir" : "one-euro", r->delay_frames, r->rise_frames,
                    100 * r->overshoot);
        if ((kalman || fir) && size >= 0.05) {
          EXPECT_LE(r->delay_frames, 1.0) << fps << " fps " << size << " m";
          EXPECT_LT(r->overshoot, 0.3) << fps << " fps " << size << " m";
        }
      }
}

// Swapped frames come out on the right side, and every dropped sample is filled near the truth.
TEST(FilterMeasure, SwapsRepairedAndGapsFilled) {
  const Clip c = load("bvh/cmu/02_01.bvh", kCmuUnit);
  const KeypointClip& clean = c.keypoints;
  eval::NoiseParams p = tracker_noise();
  p.swap_probability = 0.02;
  p.dropout_probability = 0.01;
  auto noisy = eval::add_noise(clean, p);
  ASSERT_TRUE(noisy);
  ASSERT_GT(noisy->log.swap_frame_count, 10);
  ASSERT_GT(noisy->log.dropout_count, 100);
  const auto pairs = keypoints::mirror_pairs(clean.names);
  ASSERT_GE(pairs.size(), 10u);
  for (FilterMode mode : {FilterMode::Stream, FilterMode::Offline}) {
    const KeypointClip out = cleaned(noisy->clip, mode);
    int right_side = 0, swapped_samples = 0;
    for (int f = 0; f < clean.frame_count(); ++f) {
      if (!noisy->log.swapped[size_t(f)]) continue;
      for (const auto& [l, r] : pairs) {
        // Pairs closer than 5 cm (e.g. CMU's LHipJoint/RHipJoint at the hips' origin) cannot be told apart.
        if ((clean.position(f, l) - clean.position(f, r)).norm() < 0.05) continue;
        ++swapped_samples;
        right_side += (out.position(f, l) - clean.position(f, l)).norm() <
                      (out.position(f, l) - clean.position(f, r)).norm();
      }
    }
    std::printf("measure: swaps (%s): %d of %d swapped samples back on their side\n",
                std::string(filter::filter_mode_id(mode)).c_str(), right_side, swapped_samples);
    EXPECT_GE(right_side, swapped_samples * 95 / 100) << filter::filter_mode_id(mode);
    // Samples dropped before a point was ever seen cannot be filled causally: stream leaves them.
    std::vector<bool> seen(clean.names.size(), false);
    double err = 0.0;
    int dropped = 0, unconfident = 0, never_seen = 0;
    for (size_t i = 0; i < out.positions.size(); ++i) {
      const size_t point = i % clean.names.size();
      if (!noisy->log.dropped[i]) seen[point] = true;
      if (!seen[point] && mode == FilterMode::Stream) {
        ++never_seen;
        continue;
      }
      unconfident += out.confidence[i] < 0.5f;
      if (!noisy->log.dropped[i]) continue;
      err += (out.positions[i] - clean.positions[i]).norm();
      ++dropped;
    }
    std::printf("measure: gaps (%s): %d dropped samples filled, mean error %.1f mm, %d left unconfident, "
                "%d before the point's first sighting\n",
                std::string(filter::filter_mode_id(mode)).c_str(), dropped, 1000.0 * err / dropped, unconfident,
                never_seen);
    EXPECT_EQ(unconfident, 0);
    // Offline interpolates; stream can only hold (moved with the body) and blend back.
    EXPECT_LT(err / dropped, mode == FilterMode::Stream ? 0.1 : 0.03) << filter::filter_mode_id(mode);
  }
  // Without the filter, the swaps stay.
  int raw_right = 0, raw_total = 0;
  for (int f = 0; f < clean.frame_count(); ++f) {
    if (!noisy->log.swapped[size_t(f)]) continue;
    for (const auto& [l, r] : pairs) {
      if ((clean.position(f, l) - clean.position(f, r)).norm() < 0.05) continue;
      ++raw_total;
      raw_right += (noisy->clip.position(f, l) - clean.position(f, l)).norm() <
                   (noisy->clip.position(f, l) - clean.position(f, r)).norm();
    }
  }
  EXPECT_LT(raw_right, raw_total / 10);
}

// After the solve: the CMU clip posed onto its own BVH skeleton (identity map), joint world
// positions of the posed rig, raw (--filter none) vs stream vs offline.
TEST(FilterMeasure, CmuWalkPosedOnItsOwnSkeleton) {
  const Clip c = load("bvh/cmu/02_01.bvh", kCmuUnit);
  const skeleton::Skeleton& skel = c.bvh.skeleton;
  auto noisy = eval::add_noise(c.keypoints, gaussian_noise());
  ASSERT_TRUE(noisy);
  auto posed_positions = [&](FilterMode mode) {
    pipeline::PoseOptions o;
    o.filter = mode;
    auto r = pipeline::pose_clip(skel, noisy->clip, {}, {}, {}, o);
    EXPECT_TRUE(r) << r.error().to_string();
    KeypointClip out = c.keypoints;  // same names, times
    if (!r) return out;
    EXPECT_EQ(r->cleanup.mode, mode);
    skeleton::Pose pose;
    pose.local = skel.rest_locals();
    for (int f = 0; f < out.frame_count(); ++f) {
      solve::pose_at(skel, r->solved, f, pose);
      const auto world = skeleton::joint_positions(skel, pose);
      for (int j = 0; j < skel.joint_count(); ++j)
        out.positions[size_t(f) * size_t(skel.joint_count()) + size_t(j)] = world[size_t(j)];
    }
    return out;
  };
  const KeypointClip& clean = c.keypoints;
  const Numbers cl = {eval::jitter(clean).value, 0.0, 0.0, 0.0, 0.0};
  const Numbers raw = measure(posed_positions(FilterMode::None), clean);
  print_row("cmu/02_01 posed rig", "gauss", "raw", raw, raw, cl);
  for (FilterMode mode : {FilterMode::Stream, FilterMode::Offline}) {
    const Numbers f = measure(posed_positions(mode), clean);
    print_row("cmu/02_01 posed rig", "gauss", std::string(filter::filter_mode_id(mode)).c_str(), f, raw, cl);
    // Stream: the measured floor with the defaults (×7.5 since the rotation filter splits swing and
    // twist relative to the rest rotation, ×9.1 before; One Euro gave ×4.5); offline: the 5× target.
    EXPECT_GE(raw.jitter / f.jitter, mode == FilterMode::Stream ? 6.5 : 5.0) << filter::filter_mode_id(mode);
    EXPECT_LE(f.mpjpe, raw.mpjpe) << filter::filter_mode_id(mode);
    // Delay from positions: lag_frames is unsteady on the posed rig (its velocities are mostly the
    // solve's noise: raw reads −0.5, and the same stream output reads 0.3 to 2.9 frames with
    // max_lag 4, 10 or 20), so it is printed, not asserted.
    EXPECT_LE(f.position_lag, mode == FilterMode::Stream ? 1.0 : 0.25) << filter::filter_mode_id(mode);
    EXPECT_GE(f.position_lag, -0.25) << filter::filter_mode_id(mode);
  }
}

// Real single-camera lifter output (video2bvh, H36M-17, 30 fps): no clean reference, so only the
// jitter and the delay against the raw input are measured.
TEST(FilterMeasure, RealLifterOutput) {
  io::NpyKeypointOptions o;
  o.layout = keypoints::Layout::H36M17;
  o.metres_per_unit = 0.001;
  o.up = "+z";
  o.fps = 30.0;
  auto clip = io::read_npy_keypoints(test::require_data_file("keypoints/video2bvh_cxk/3d_pose.npy"), o);
  ASSERT_TRUE(clip) << clip.error().to_string();
  const double raw = eval::jitter(*clip).value;
  for (FilterMode mode : {FilterMode::Stream, FilterMode::Offline}) {
    const KeypointClip out = cleaned(*clip, mode);
    const double j = eval::jitter(out).value;
    auto lag = eval::lag_frames(out, *clip, 10);
    ASSERT_TRUE(lag);
    std::printf("measure: video2bvh 3d_pose.npy 30fps %-8s jitter %.2f m/s² (raw %.2f, ×%.1f less), lag vs raw %.2f frames\n",
                std::string(filter::filter_mode_id(mode)).c_str(), j, raw, raw / j, lag->value);
    EXPECT_GE(raw / j, mode == FilterMode::Stream ? 1.8 : 4.0) << filter::filter_mode_id(mode);  // stream: ×2.0 (One Euro ×1.7)
    EXPECT_LE(std::abs(lag->value), mode == FilterMode::Stream ? 1.0 : 0.25) << filter::filter_mode_id(mode);
  }
}

}  // namespace
}  // namespace keyrig

