// `--filter stream` is causal: pose_clip's output for frames [0, k) is identical whether or not
// frames ≥ k exist, with every default stage on (cleaning, root motion from the feet, depth auto,
// solve, rotation filter, ground placement, foot lock) and the full joint limits (`JointLimitMode::All`, more than the default hinges). The offline path, which looks ahead, fails the same check.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/math/conventions.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/pipeline/skeleton_source.hpp"
#include "keyrig/pipeline/stream_pose.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "support/cmu_walk.hpp"
#include "support/data_dir.hpp"

namespace keyrig {
namespace {

using keypoints::KeypointClip;

// The CMU walk as H36M keypoints with monocular-like corruption: depth (Z) squashed ×0.6 about
// the pelvis and 1 cm of Gaussian noise. Seeded.
KeypointClip noisy_walk() {
  KeypointClip c = test::cmu_walk_h36m();
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.01);
  const int pelvis = c.find("pelvis");
  for (int f = 0; f < c.frame_count(); ++f) {
    const double z0 = c.position(f, pelvis).z();
    for (int p = 0; p < c.point_count(); ++p) {
      math::Vec3& q = c.positions[static_cast<size_t>(f * c.point_count() + p)];
      if (p != pelvis) q.z() = z0 + 0.6 * (q.z() - z0);
      q += math::Vec3(n(rng), n(rng), n(rng));
    }
  }
  return c;
}

KeypointClip first_frames(const KeypointClip& c, int k) {
  KeypointClip t = c;
  const auto n = static_cast<size_t>(c.point_count());
  t.times_s.resize(static_cast<size_t>(k));
  t.positions.resize(static_cast<size_t>(k) * n);
  t.confidence.resize(static_cast<size_t>(k) * n);
  return t;
}

// Frames [0, k) of `a` and `b` differ anywhere (bitwise)? Counts the differing values.
long differences(const pipeline::PoseResult& a, const pipeline::PoseResult& b, int k) {
  long d = 0;
  EXPECT_EQ(a.solved.rotation_joints, b.solved.rotation_joints);
  const size_t nj = a.solved.rotation_joints.size(), np = static_cast<size_t>(a.prepared.point_count());
  for (size_t f = 0; f < static_cast<size_t>(k); ++f) {
    for (size_t j = 0; j < nj; ++j) d += a.solved.rotations[f * nj + j].coeffs() != b.solved.rotations[f * nj + j].coeffs();
    d += a.solved.root_translations[f] != b.solved.root_translations[f];
    for (size_t p = 0; p < np; ++p) d += a.prepared.positions[f * np + p] != b.prepared.positions[f * np + p];
    for (size_t l = 0; l < a.contact.size(); ++l) d += a.contact[l][f] != b.contact[l][f];
  }
  return d;
}

TEST(StreamPose, OutputForEarlyFramesDoesNotDependOnLaterFrames) {
  const KeypointClip clip = noisy_walk();
  auto rig = io::load_gltf(test::require_data_file("models/gltf/CesiumMan.glb"));
  ASSERT_TRUE(rig.ok());
  // The rig's sole height, as the CLI passes it: the ground placement is on too.
  const pipeline::PoseOptions stream{.filter = filter::FilterMode::Stream,
                                     .rest_sole_height_m = pipeline::rest_sole_height(rig->skeleton, rig->meshes),
                                     .joint_limits = pipeline::JointLimitMode::All};
  auto full = pipeline::pose_clip(rig->skeleton, clip, {}, {}, {}, stream);
  ASSERT_TRUE(full.ok()) << full.error().to_string();
  // Every stage that used to look at the whole clip is on.
  EXPECT_EQ(full->depth, pipeline::DepthMode::Auto);
  EXPECT_EQ(full->feet, pipeline::FeetMode::Lock);
  EXPECT_EQ(full->ground, pipeline::GroundMode::Place);
  EXPECT_NE(full->ground_offset_m, 0.0);
  EXPECT_EQ(full->joint_limits, pipeline::JointLimitMode::All);
  ASSERT_EQ(full->contact.size(), 2u);
  long contact_frames = 0;
  for (const auto& leg : full->contact)
    for (bool c : leg) contact_frames += c;
  EXPECT_GT(contact_frames, 100);
  for (int k : {1, 40, 150, 257}) {
    auto part = pipeline::pose_clip(rig->skeleton, first_frames(clip, k), {}, {}, {}, stream);
    ASSERT_TRUE(part.ok()) << part.error().to_string();
    EXPECT_EQ(differences(*full, *part, k), 0) << "frames [0, " << k << ")";
  }
  // With a memory short enough (1 s) that the quantiles thin and the ground history drops frames
  // within the clip.
  pipeline::PoseOptions short_memory = stream;
  short_memory.stream_memory_s = 1.0;
  auto short_full = pipeline::pose_clip(rig->skeleton, clip, {}, {}, {}, short_memory);
  ASSERT_TRUE(short_full.ok()) << short_full.error().to_string();
  EXPECT_GT(differences(*full, *short_full, clip.frame_count()), 0);  // the memory matters here
  for (int k : {150, 257}) {
    auto part = pipeline::pose_clip(rig->skeleton, first_frames(clip, k), {}, {}, {}, short_memory);
    ASSERT_TRUE(part.ok()) << part.error().to_string();
    EXPECT_EQ(differences(*short_full, *part, k), 0) << "1 s memory, frames [0, " << k << ")";
  }
  // The walk held in place across the floor (a walk loop's view), and in 3D (a root-relative
  // tracker's: its height from the feet, placed per frame): the root motion from the feet, with
  // the depth gain so far, runs too.
  for (const bool in_3d : {false, true}) {
    KeypointClip spot = clip;
    const int pelvis = clip.find("pelvis");
    for (int f = 0; f < clip.frame_count(); ++f) {
      math::Vec3 shift = clip.position(0, pelvis) - clip.position(f, pelvis);
      if (!in_3d) shift.y() = 0.0;
      for (int p = 0; p < clip.point_count(); ++p) spot.positions[static_cast<size_t>(f * clip.point_count() + p)] += shift;
    }
    auto spot_full = pipeline::pose_clip(rig->skeleton, spot, {}, {}, {}, stream);
    ASSERT_TRUE(spot_full.ok()) << spot_full.error().to_string();
    EXPECT_GT(spot_full->root_travel_m, 1.0);  // the stage moves it (2.9 m on the clean walk)
    for (int k : {40, 257}) {
      auto part = pipeline::pose_clip(rig->skeleton, first_frames(spot, k), {}, {}, {}, stream);
      ASSERT_TRUE(part.ok()) << part.error().to_string();
      EXPECT_EQ(differences(*spot_full, *part, k), 0) << (in_3d ? "held in 3D" : "held across") << ", frames [0, " << k << ")";
    }
  }
  // The check has teeth: offline smoothing, calibration, ground and foot lock look ahead.
  pipeline::PoseOptions offline = stream;
  offline.filter = filter::FilterMode::Offline;
  auto off_full = pipeline::pose_clip(rig->skeleton, clip, {}, {}, {}, offline);
  auto off_part = pipeline::pose_clip(rig->skeleton, first_frames(clip, 150), {}, {}, {}, offline);
  ASSERT_TRUE(off_full.ok() && off_part.ok());
  EXPECT_GT(differences(*off_full, *off_part, 150), 0);
}

// A live source set up by open_stream from a header only (names, layout, fps; no frames) and fed
// frame by frame gives, bit for bit, what `keyrig pose --filter stream` gives for the whole file:
// the same map, plan, defaults and stages (pose_clip_stream runs on open_stream).
TEST(StreamPose, OpenStreamFromAHeaderPosesLikeTheFile) {
  const KeypointClip clip = noisy_walk();
  auto rig = io::load_gltf(test::require_data_file("models/gltf/CesiumMan.glb"));
  ASSERT_TRUE(rig.ok());
  const pipeline::PoseOptions stream{.filter = filter::FilterMode::Stream,
                                     .rest_sole_height_m = pipeline::rest_sole_height(rig->skeleton, rig->meshes)};
  auto file = pipeline::pose_clip(rig->skeleton, clip, {}, {}, {}, stream);
  ASSERT_TRUE(file.ok()) << file.error().to_string();
  const KeypointClip header = first_frames(clip, 0);
  ASSERT_EQ(header.frame_count(), 0);
  auto session = pipeline::open_stream(rig->skeleton, header, {}, "", stream);
  ASSERT_TRUE(session.ok()) << session.error().to_string();
  pipeline::StreamSession& live = **session;
  EXPECT_EQ(live.depth, pipeline::DepthMode::Auto);
  EXPECT_EQ(live.feet, pipeline::FeetMode::Lock);
  EXPECT_EQ(live.ground, pipeline::GroundMode::Place);
  const auto np = static_cast<size_t>(clip.point_count());
  const std::vector<int>& joints = file->solved.rotation_joints;
  skeleton::Pose pose = skeleton::rest_pose(rig->skeleton);
  long differing = 0;
  for (size_t f = 0; f < static_cast<size_t>(clip.frame_count()); ++f) {
    std::vector<math::Vec3> points(clip.positions.begin() + static_cast<long>(f * np), clip.positions.begin() + static_cast<long>((f + 1) * np));
    std::vector<float> confidence(clip.confidence.begin() + static_cast<long>(f * np), clip.confidence.begin() + static_cast<long>((f + 1) * np));
    live.poser->push(clip.times_s[f], points, confidence, pose);
    for (size_t k = 0; k < joints.size(); ++k) {
      const math::Quat& q = pose.local[static_cast<size_t>(joints[k])].rotation;
      const math::Quat& r = file->solved.rotations[f * joints.size() + k];
      differing += q.coeffs() != r.coeffs() && q.coeffs() != -r.coeffs();  // the file's are sign-continuous
    }
    differing += pose.local[static_cast<size_t>(file->solved.root_joint)].translation != file->solved.root_translations[f];
  }
  EXPECT_EQ(differing, 0);
  EXPECT_EQ(live.poser->ground_offset(), file->ground_offset_m);
  // A header that does not fit the rig's map fails as the file would.
  KeypointClip nameless = header;
  nameless.names.assign(nameless.names.size(), "unknown point");
  nameless.layout.clear();
  EXPECT_FALSE(pipeline::open_stream(rig->skeleton, nameless, {}, "", stream).ok());
  // Without a frame rate (it sets the memory, settling speeds and lock release): an error, not 30 fps.
  KeypointClip no_rate = header;
  no_rate.fps = 0.0;
  auto unrated = pipeline::open_stream(rig->skeleton, no_rate, {}, "", stream);
  ASSERT_FALSE(unrated.ok());
  EXPECT_NE(unrated.error().to_string().find("nominal frame rate"), std::string::npos) << unrated.error().to_string();
  // What a stream cannot take is refused whatever options.filter says (image points need the
  // whole clip).
  pipeline::PoseOptions with_images = stream;
  with_images.filter = filter::FilterMode::Offline;
  with_images.image_points = keypoints::ImagePoints{};
  auto imaged = pipeline::open_stream(rig->skeleton, header, {}, "", with_images);
  ASSERT_FALSE(imaged.ok());
  EXPECT_NE(imaged.error().to_string().find("image points"), std::string::npos) << imaged.error().to_string();
}

// The built-in demo streamed: the right elbow straightens to 5° at frame 60, just past the bend
// the upper arm's twist is read from, and that twist jumped 86° in one frame (66° through the
// rotation filter). The stream's twist speed limit (720°/s) holds every joint to ≤ 30° a frame.
TEST(StreamPose, NoJointTurnsFasterThanItsTwistLimitAllowsInTheDemo) {
  auto rig = skeleton::build_skeleton(demo::build_humanoid_desc());
  ASSERT_TRUE(rig);
  const auto clip = demo::synthesize_mediapipe_clip();
  pipeline::PoseOptions o;
  o.filter = filter::FilterMode::Stream;
  auto posed = pipeline::pose_clip(*rig, clip, {}, {}, {}, o);
  ASSERT_TRUE(posed) << posed.error().to_string();
  const auto& s = posed->solved;
  skeleton::Pose a, b;
  double worst = 0.0;
  std::string at;
  for (size_t f = 1; f < s.times_s.size(); ++f) {
    solve::pose_at(*rig, s, static_cast<int>(f - 1), a);
    solve::pose_at(*rig, s, static_cast<int>(f), b);
    for (int j : s.rotation_joints) {
      const auto uj = static_cast<size_t>(j);
      const double d = math::deg_from_rad(a.local[uj].rotation.angularDistance(b.local[uj].rotation));
      if (d > worst) worst = d, at = rig->name(j) + " at frame " + std::to_string(f);
    }
  }
  std::printf("[stream] demo: fastest joint turn %.1f deg/frame (%s)\n", worst, at.c_str());
  EXPECT_LE(worst, 30.0) << at;
}

}  // namespace
}  // namespace keyrig
