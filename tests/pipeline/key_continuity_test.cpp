// Consecutive rotation keys of every channel lie in one hemisphere (q · q_prev ≥ 0), after every
// stage: Blender's glTF importer interpolates each quaternion component as its own F-curve, so a
// key followed by its negation (the same rotation) spins the bone through the in-between frames
// when the scene's rate differs from the clip's. The offline foot lock and leveller wrote such
// keys on CesiumMan ← CMU 02_01: 2–32 per leg bone.
#include <gtest/gtest.h>

#include "keyrig/io/gltf.hpp"
#include "keyrig/pipeline/keypoint_source.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/pipeline/rig_file.hpp"
#include "keyrig/solve/solve.hpp"
#include "support/data_dir.hpp"

namespace keyrig {
namespace {

// Consecutive keys of one channel with a negative dot product.
long sign_flips(const solve::SolvedClip& s) {
  const size_t nd = s.rotation_joints.size();
  long flips = 0;
  for (size_t f = 1; nd > 0 && f < s.rotations.size() / nd; ++f)
    for (size_t k = 0; k < nd; ++k)
      if (s.rotations[f * nd + k].dot(s.rotations[(f - 1) * nd + k]) < 0.0) ++flips;
  return flips;
}

TEST(KeyContinuity, KeepSignContinuityFlipsKeysOntoThePreviousHemisphere) {
  solve::SolvedClip s;
  s.rotation_joints = {3, 7};
  const math::Quat a(Eigen::AngleAxisd(0.3, math::Vec3(1, 2, 3).normalized()));
  const math::Quat b(Eigen::AngleAxisd(0.5, math::Vec3(-2, 1, 0.5).normalized()));
  math::Quat na = a, nb = b;
  na.coeffs() *= -1.0;
  nb.coeffs() *= -1.0;
  s.rotations = {a, b, na, b, na, nb, a, nb};  // frames: (a, b), (−a, b), (−a, −b), (a, −b)
  EXPECT_EQ(sign_flips(s), 3);
  solve::keep_sign_continuity(s);
  EXPECT_EQ(sign_flips(s), 0);
  for (size_t i = 0; i < s.rotations.size(); ++i)  // the same rotations, first frame untouched
    EXPECT_NEAR(std::abs(s.rotations[i].dot(i % 2 == 0 ? a : b)), 1.0, 1e-12) << i;
  EXPECT_EQ(s.rotations[0].coeffs(), a.coeffs());
  EXPECT_EQ(s.rotations[1].coeffs(), b.coeffs());
}

TEST(KeyContinuity, PosedClipsHaveNoSignFlipsOfflineOrStreamed) {
  auto rig = pipeline::read_rig_file(test::require_data_file("models/gltf/CesiumMan.glb"));
  ASSERT_TRUE(rig) << rig.error().to_string();
  pipeline::KeypointSourceOptions ko;
  ko.units = "0.056444";
  auto clip = pipeline::read_keypoint_source(test::require_data_file("bvh/cmu/02_01.bvh"), ko, rig->skeleton);
  ASSERT_TRUE(clip) << clip.error().to_string();
  const auto sole = pipeline::rest_sole_height(rig->skeleton, rig->meshes);
  for (const filter::FilterMode mode : {filter::FilterMode::Offline, filter::FilterMode::None, filter::FilterMode::Stream}) {
    auto r = pipeline::pose_clip(rig->skeleton, *clip, {}, {}, {}, {.filter = mode, .rest_sole_height_m = sole});
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_EQ(r->feet, pipeline::FeetMode::Lock);  // the stages that rewrote keys ran
    EXPECT_FALSE(r->contact.empty());
    EXPECT_EQ(sign_flips(r->solved), 0) << static_cast<int>(mode);
  }
}

}  // namespace
}  // namespace keyrig
