// solve_wahba against solve_wahba_svd (the reference) on Wahba problems from a real clip: the
// video2bvh dance (../shared/data/keypoints/video2bvh_cxk/3d_pose.npy, Human3.6M-17, 900 frames
// from a monocular pose lifter, so noisy and inconsistent). Per frame, the bone directions of a
// body part at frame 0 ("from", the rest) are matched to the same bones at that frame ("to"), with
// unequal weights, as the solver matches rig rest directions to subject directions: pelvis (two
// hips + spine), thorax (two shoulders + neck), each arm (upper arm + forearm) and each leg
// (thigh + shin), plus a bend normal like the solver's elbow/knee hinges. Same well-posedness,
// same rotation to 1e-12 rad where solve_wahba's quaternion path applies (nearly all problems).
#include <gtest/gtest.h>

#include <Eigen/SVD>

#include "keyrig/io/npy_io.hpp"
#include "keyrig/math/rotation.hpp"
#include "support/data_dir.hpp"

using namespace keyrig;
using math::Vec3;

namespace {

// Human3.6M-17 point indices (keypoints/layouts.hpp order).
enum : int { kPelvis = 0, kRHip = 1, kRKnee = 2, kRAnkle = 3, kLHip = 4, kLKnee = 5, kLAnkle = 6, kSpine = 7,
             kThorax = 8, kNeck = 9, kLShoulder = 11, kLElbow = 12, kLWrist = 13, kRShoulder = 14, kRElbow = 15,
             kRWrist = 16 };

struct Part {
  std::vector<std::pair<int, int>> bones;  // from point → to point
  int bend = -1;                           // with bones[0..1] a chain a→b→c: add their unit normal
};

// Same p'(λ)/λ³ separation as in wahba_fast_test.cpp, from the SVD.
double separation(const std::vector<Vec3>& from, const std::vector<Vec3>& to, const std::vector<double>& w) {
  math::Mat3 b = math::Mat3::Zero();
  for (size_t i = 0; i < from.size(); ++i) b += w[i] * to[i].normalized() * from[i].normalized().transpose();
  const Vec3 s = Eigen::JacobiSVD<math::Mat3>(b).singularValues();
  const double d = b.determinant() < 0.0 ? -1.0 : 1.0;
  const double lambda = s(0) + s(1) + d * s(2);
  return 8.0 * (s(1) + d * s(2)) * (s(0) + d * s(2)) * (s(0) + s(1)) / (lambda * lambda * lambda);
}

}  // namespace

TEST(WahbaReal, AgreesWithTheSvdOnTheDanceClip) {
  io::NpyKeypointOptions o;
  o.metres_per_unit = 0.001;
  o.up = "+z";
  auto clip = io::read_npy_keypoints(test::require_data_file("keypoints/video2bvh_cxk/3d_pose.npy"), o);
  ASSERT_TRUE(clip) << clip.error().to_string();
  ASSERT_EQ(clip->point_count(), 17);
  const auto np = static_cast<size_t>(clip->point_count());
  const std::vector<Part> parts{
      {{{kPelvis, kRHip}, {kPelvis, kLHip}, {kPelvis, kSpine}}},
      {{{kThorax, kLShoulder}, {kThorax, kRShoulder}, {kThorax, kNeck}}},
      {{{kLShoulder, kLElbow}, {kLElbow, kLWrist}}, 1},
      {{{kRShoulder, kRElbow}, {kRElbow, kRWrist}}, 1},
      {{{kLHip, kLKnee}, {kLKnee, kLAnkle}}, 1},
      {{{kRHip, kRKnee}, {kRKnee, kRAnkle}}},
  };
  auto dir = [&](size_t f, int a, int b) { return Vec3(clip->positions[f * np + b] - clip->positions[f * np + a]); };
  int problems = 0, quaternion_path = 0;
  double worst = 0.0;
  for (size_t f = 1; f < static_cast<size_t>(clip->frame_count()); ++f) {
    for (size_t p = 0; p < parts.size(); ++p) {
      std::vector<Vec3> from, to;
      std::vector<double> w;
      for (size_t k = 0; k < parts[p].bones.size(); ++k) {
        const auto [a, b] = parts[p].bones[k];
        from.push_back(dir(0, a, b));
        to.push_back(dir(f, a, b));
        w.push_back(1.0 / static_cast<double>(k + 1));
      }
      if (parts[p].bend >= 0) {
        from.push_back(from[0].normalized().cross(from[1].normalized()));
        to.push_back(to[0].normalized().cross(to[1].normalized()));
        w.push_back(0.5 * to.back().norm());
      }
      const math::WahbaSolution fast = math::solve_wahba(from, to, w);
      const math::WahbaSolution ref = math::solve_wahba_svd(from, to, w);
      ASSERT_EQ(fast.well_posed, ref.well_posed) << "frame " << f << " part " << p;
      if (!ref.well_posed) continue;
      ++problems;
      const bool quaternion = separation(from, to, w) > 0.12;
      quaternion_path += quaternion ? 1 : 0;
      const double err = math::angle_of(fast.rotation * ref.rotation.conjugate());  // radians
      EXPECT_LT(err, quaternion ? 1e-12 : 1e-11) << "frame " << f << " part " << p;
      worst = std::max(worst, err);
    }
  }
  EXPECT_GT(problems, 5000);
  EXPECT_GT(quaternion_path, problems * 9 / 10);  // the fast path is the common one
  RecordProperty("worst_rad", std::to_string(worst));
}
