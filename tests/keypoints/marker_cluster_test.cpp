// Marker clusters: bones oriented by rigid marker sets (keypoints/marker_cluster.hpp), solved by
// the shared solver.
#include <gtest/gtest.h>

#include <random>

#include "keyrig/keypoints/marker_cluster.hpp"
#include "keyrig/math/rotation.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "keyrig/solve/solve.hpp"

namespace keyrig {
namespace {

using math::Quat;
using math::Vec3;

Quat aa(double deg, Vec3 axis) { return Quat(Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized())); }

// pelvis → thigh → shin → foot, with rest rotations that are not identity (so a rest-frame mix-up
// shows), each bone carrying markers at fixed offsets in its own frame.
struct Rig {
  skeleton::Skeleton skel;
  std::vector<std::vector<Vec3>> markers;  // per joint, offsets in the joint's frame
};

Rig make_rig(bool collinear_shin = false) {
  skeleton::SkeletonDesc d;
  auto add = [&](const char* name, int parent, Vec3 t, Quat r) {
    skeleton::JointDesc j;
    j.name = name;
    j.parent = parent;
    j.rest_local.translation = t;
    j.rest_local.rotation = r;
    d.joints.push_back(j);
  };
  add("pelvis", -1, Vec3(0.1, 0.95, -0.2), aa(30, Vec3(0, 1, 0)));
  add("thigh", 0, Vec3(0.09, -0.06, 0.01), aa(170, Vec3(0.1, 0, 1)));
  add("shin", 1, Vec3(0, 0.42, 0), aa(-12, Vec3(1, 0.2, 0)));
  add("foot", 2, Vec3(0, 0.4, 0.02), aa(95, Vec3(1, 0, 0.1)));
  auto s = skeleton::build_skeleton(d);
  EXPECT_TRUE(s) << s.error().to_string();
  Rig rig{*s, {}};
  rig.markers = {
      {Vec3(0.12, 0.05, 0.1), Vec3(-0.12, 0.04, 0.11), Vec3(0.05, 0.08, -0.08), Vec3(-0.06, 0.07, -0.09)},
      {Vec3(0.05, 0.1, 0.02), Vec3(0.06, 0.25, -0.01), Vec3(-0.01, 0.2, 0.06), Vec3(0.02, 0.33, 0.04)},
      collinear_shin ? std::vector<Vec3>{Vec3(0, 0.1, 0), Vec3(0, 0.2, 0), Vec3(0, 0.35, 0)}
                     : std::vector<Vec3>{Vec3(0.04, 0.1, 0.0), Vec3(-0.03, 0.22, 0.03), Vec3(0.0, 0.3, -0.05)},
      {Vec3(0.03, 0.05, 0.02), Vec3(-0.03, 0.12, 0.0), Vec3(0.0, 0.15, 0.04)},
  };
  return rig;
}

keypoints::KeypointClip markers_of(const Rig& rig, const std::vector<skeleton::Pose>& poses, double noise_m,
                                   std::mt19937& rng) {
  keypoints::KeypointClip clip;
  clip.fps = 100;
  for (size_t j = 0; j < rig.markers.size(); ++j)
    for (size_t k = 0; k < rig.markers[j].size(); ++k)
      clip.names.push_back(rig.skel.name(static_cast<int>(j)) + "_m" + std::to_string(k));
  std::normal_distribution<double> n(0.0, noise_m);
  for (size_t f = 0; f < poses.size(); ++f) {
    clip.times_s.push_back(static_cast<double>(f) / clip.fps);
    const auto world = skeleton::compute_world(rig.skel, poses[f]);
    for (size_t j = 0; j < rig.markers.size(); ++j)
      for (const Vec3& m : rig.markers[j]) {
        Vec3 p = math::transform_point(world[j], m);
        if (noise_m > 0) p += Vec3(n(rng), n(rng), n(rng));
        clip.positions.push_back(p);
        clip.confidence.push_back(1.0f);
      }
  }
  return clip;
}

keypoints::JointMap cluster_map(const Rig& rig) {
  keypoints::JointMap map;
  map.source = "test map";
  for (int j = 0; j < rig.skel.joint_count(); ++j) {
    keypoints::JointMapping jm;
    jm.joint = rig.skel.name(j);
    for (size_t k = 0; k < rig.markers[static_cast<size_t>(j)].size(); ++k)
      jm.cluster.push_back(jm.joint + "_m" + std::to_string(k));
    if (j == 0) jm.point = keypoints::PointExpr{jm.cluster};  // the root follows its markers' centroid
    map.joints.push_back(jm);
  }
  map.root = "pelvis";
  return map;
}

// Frame 0 is the rest pose (calibration); the other frames apply known, non-symmetric rotations.
std::vector<skeleton::Pose> known_poses(const Rig& rig, int frames, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<skeleton::Pose> poses{skeleton::rest_pose(rig.skel)};
  for (int f = 1; f < frames; ++f) {
    skeleton::Pose p = skeleton::rest_pose(rig.skel);
    for (int j = 0; j < rig.skel.joint_count(); ++j) {
      auto& t = p.local[static_cast<size_t>(j)];
      t.rotation = (aa(70.0 * u(rng), Vec3(u(rng), u(rng), u(rng))) * t.rotation).normalized();
    }
    p.local[0].translation += Vec3(0.3 * u(rng), 0.05 * u(rng), 0.3 * u(rng));
    poses.push_back(p);
  }
  return poses;
}

struct Solved {
  solve::SolvedClip clip;
  solve::FrameReport totals;
};

Solved solve_clusters(const Rig& rig, const keypoints::KeypointClip& clip, const keypoints::JointMap& map) {
  auto expanded = keypoints::expand_marker_clusters(map, clip);
  EXPECT_TRUE(expanded) << expanded.error().to_string();
  auto plan = solve::compile_plan(rig.skel, *expanded, clip.names);
  EXPECT_TRUE(plan) << plan.error().to_string();
  auto solved = solve::solve_clip(rig.skel, *plan, clip, {.root_scale = 1.0});
  EXPECT_TRUE(solved) << solved.error().to_string();
  return {*solved, solved->totals};
}

double local_error(const Rig& rig, const solve::SolvedClip& s, const std::vector<skeleton::Pose>& truth, int f, int j) {
  skeleton::Pose out = skeleton::rest_pose(rig.skel);
  solve::pose_at(rig.skel, s, f, out);
  return math::angle_of(truth[static_cast<size_t>(f)].local[static_cast<size_t>(j)].rotation.conjugate() *
                        out.local[static_cast<size_t>(j)].rotation);
}

TEST(MarkerCluster, RecoversKnownLocalRotationsExactly) {
  std::mt19937 rng(1234);
  const Rig rig = make_rig();
  const auto poses = known_poses(rig, 30, rng);
  const auto clip = markers_of(rig, poses, 0.0, rng);
  const auto s = solve_clusters(rig, clip, cluster_map(rig));
  double worst = 0.0;
  for (int f = 0; f < clip.frame_count(); ++f)
    for (int j = 0; j < rig.skel.joint_count(); ++j) worst = std::max(worst, local_error(rig, s.clip, poses, f, j));
  EXPECT_LT(worst, 1e-6) << "worst local rotation error " << worst << " rad";
  EXPECT_EQ(s.totals.wahba, clip.frame_count() * rig.skel.joint_count());
}

TEST(MarkerCluster, CalibrationFrameIsTheRestPose) {
  // The same motion with a rotated calibration pose: taking frame 0 of the shifted clip would be
  // wrong, calibration_frame = 5 (the rest pose) recovers the motion.
  std::mt19937 rng(99);
  const Rig rig = make_rig();
  auto poses = known_poses(rig, 12, rng);
  std::swap(poses[0], poses[5]);  // rest pose now at frame 5
  const auto clip = markers_of(rig, poses, 0.0, rng);
  auto map = cluster_map(rig);
  map.calibration_frame = 5;
  const auto s = solve_clusters(rig, clip, map);
  double worst = 0.0;
  for (int f = 0; f < clip.frame_count(); ++f)
    for (int j = 0; j < rig.skel.joint_count(); ++j) worst = std::max(worst, local_error(rig, s.clip, poses, f, j));
  EXPECT_LT(worst, 1e-6);
  map.calibration_frame = 0;  // the wrong frame: errors of tens of degrees
  const auto wrong = solve_clusters(rig, clip, map);
  EXPECT_GT(local_error(rig, wrong.clip, poses, 3, 1), 0.1);
}

TEST(MarkerCluster, GaussianMarkerNoiseKeepsTheErrorSmall) {
  std::mt19937 rng(7);
  const Rig rig = make_rig();
  const auto poses = known_poses(rig, 200, rng);
  for (double sigma : {0.0005, 0.002}) {
    std::mt19937 noise_rng(42);
    const auto clip = markers_of(rig, poses, sigma, noise_rng);
    const auto s = solve_clusters(rig, clip, cluster_map(rig));
    double sum = 0.0, worst = 0.0;
    int n = 0;
    for (int f = 0; f < clip.frame_count(); ++f)
      for (int j = 0; j < rig.skel.joint_count(); ++j) {
        const double e = local_error(rig, s.clip, poses, f, j);
        sum += e;
        worst = std::max(worst, e);
        ++n;
      }
    const double mean = sum / n;
    // Clusters of 3-4 markers 5-25 cm apart, noise in the calibration frame too, and local
    // rotations compound a bone's error with its parent's. Measured (seeds above): σ = 0.5 mm →
    // mean 0.011 rad (0.64°), worst 0.054 rad; σ = 2 mm → mean 0.044 rad, worst 0.20 rad: the
    // error grows linearly with the noise, as a least-squares fit should.
    RecordProperty("mean_error_rad_sigma_" + std::to_string(static_cast<int>(sigma * 1e4)), std::to_string(mean));
    EXPECT_LT(mean, sigma * 30.0) << "sigma " << sigma << " mean " << mean << " worst " << worst;
    EXPECT_LT(worst, sigma * 130.0) << "sigma " << sigma;
    EXPECT_GT(mean, sigma * 0.5);  // the noise does reach the solve (the test is not vacuous)
  }
}

TEST(MarkerCluster, CollinearClusterKeepsDirectionAndPreviousTwist) {
  std::mt19937 rng(5);
  const Rig rig = make_rig(/*collinear_shin=*/true);
  const auto poses = known_poses(rig, 10, rng);
  const auto clip = markers_of(rig, poses, 0.0, rng);
  const auto s = solve_clusters(rig, clip, cluster_map(rig));
  // Each frame the shin's markers fix only its long axis (local +Y): the solved shin points
  // along it exactly, with no NaN, and the solver reports the fallback.
  EXPECT_EQ(s.totals.fallback, clip.frame_count());
  const int shin = rig.skel.find("shin");
  for (int f = 0; f < clip.frame_count(); ++f) {
    skeleton::Pose out = skeleton::rest_pose(rig.skel);
    solve::pose_at(rig.skel, s.clip, f, out);
    const auto got = skeleton::compute_world(rig.skel, out);
    const auto want = skeleton::compute_world(rig.skel, poses[static_cast<size_t>(f)]);
    const Vec3 axis_got = math::rotation_of(got[static_cast<size_t>(shin)]) * Vec3::UnitY();
    const Vec3 axis_want = math::rotation_of(want[static_cast<size_t>(shin)]) * Vec3::UnitY();
    ASSERT_TRUE(axis_got.allFinite());
    EXPECT_LT((axis_got - axis_want).norm(), 1e-6) << "frame " << f;
    // The thigh (a good cluster) is still exact.
    EXPECT_LT(local_error(rig, s.clip, poses, f, rig.skel.find("thigh")), 1e-6);
  }
}

TEST(MarkerCluster, MissingMarkerDropsOnlyItsPairs) {
  std::mt19937 rng(11);
  const Rig rig = make_rig();
  const auto poses = known_poses(rig, 6, rng);
  auto clip = markers_of(rig, poses, 0.0, rng);
  // Hide one of the thigh's four markers in frame 3: three remain, still exact.
  const int m = clip.find("thigh_m2");
  clip.confidence[static_cast<size_t>(3 * clip.point_count() + m)] = 0.0f;
  clip.positions[static_cast<size_t>(3 * clip.point_count() + m)] = Vec3::Zero();
  const auto s = solve_clusters(rig, clip, cluster_map(rig));
  EXPECT_LT(local_error(rig, s.clip, poses, 3, 1), 1e-6);
}

TEST(MarkerCluster, ErrorsNameTheProblem) {
  std::mt19937 rng(3);
  const Rig rig = make_rig();
  auto clip = markers_of(rig, known_poses(rig, 3, rng), 0.0, rng);
  auto map = cluster_map(rig);
  map.calibration_frame = 3;
  auto r = keypoints::expand_marker_clusters(map, clip);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::Format);
  EXPECT_EQ(r.error().where, "test map");
  map.calibration_frame = 0;
  map.joints[1].cluster.push_back("nope");
  r = keypoints::expand_marker_clusters(map, clip);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::NotFound);
  map = cluster_map(rig);
  map.joints[2].cluster.resize(2);
  r = keypoints::expand_marker_clusters(map, clip);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::Format);
  map = cluster_map(rig);
  clip.confidence[static_cast<size_t>(clip.find("foot_m1"))] = 0.0f;  // unseen at calibration
  r = keypoints::expand_marker_clusters(map, clip);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("foot_m1"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace keyrig
