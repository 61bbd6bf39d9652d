#include "keyrig/filter/foot_lock.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/skeleton/fk.hpp"

namespace keyrig::filter {
namespace {

using keypoints::HumanBone;
using math::Vec3;

struct Rig {
  skeleton::Skeleton skel;
  keypoints::HumanoidMatch match;
  std::vector<LegChain> legs;
};
Rig demo_rig() {
  auto s = skeleton::build_skeleton(demo::build_humanoid_desc());
  EXPECT_TRUE(s.ok());
  Rig r{std::move(*s), {}, {}};
  r.match = keypoints::match_humanoid(r.skel);
  r.legs = humanoid_legs(r.skel, r.match);
  return r;
}

// A crouched pose (hips bent 25°, knees 50°, so the legs can reach around) with the root moved
// by `root_offset`: the feet slide with it unless locked.
skeleton::Pose crouch(const Rig& r, const Vec3& root_offset) {
  skeleton::Pose p = skeleton::rest_pose(r.skel);
  const int root = r.match[HumanBone::Hips];
  p.local[static_cast<size_t>(root)].translation += root_offset + Vec3(0.0, -0.12, 0.0);
  for (const LegChain& leg : r.legs) {
    const math::Mat3 up_w = r.skel.rest_world()[static_cast<size_t>(leg.upper)].block<3, 3>(0, 0);
    const Vec3 left_in_upper = (up_w.transpose() * Vec3::UnitX()).normalized();
    // Local rotations act in the parent's frame: the hips use the world axes, so the thigh swings
    // forward about world −X; the shin swings back about the body's left seen from the thigh.
    p.local[static_cast<size_t>(leg.upper)].rotation =
        math::Quat(Eigen::AngleAxisd(-0.44, Vec3::UnitX())) * p.local[static_cast<size_t>(leg.upper)].rotation;
    p.local[static_cast<size_t>(leg.lower)].rotation =
        math::Quat(Eigen::AngleAxisd(0.87, left_in_upper)) * p.local[static_cast<size_t>(leg.lower)].rotation;
  }
  return p;
}

Vec3 foot_of(const Rig& r, const skeleton::Pose& p, int leg) {
  return skeleton::joint_positions(r.skel, p)[static_cast<size_t>(r.legs[static_cast<size_t>(leg)].foot)];
}

TEST(FootLock, HoldsTheFootWhereContactBeganAndKeepsItsOrientation) {
  const Rig r = demo_rig();
  ASSERT_EQ(r.legs.size(), 2u);
  FootLocker locker(r.skel, r.legs, 4);
  const std::vector<bool> contact = {true, false};  // left foot planted, right foot free
  Vec3 start_left = Vec3::Zero();
  for (int f = 0; f < 15; ++f) {
    const Vec3 slide(0.004 * f, 0.0, 0.006 * f);  // up to 8.4 cm of skating without the lock
    skeleton::Pose p = crouch(r, slide);
    const skeleton::Pose solved = p;
    locker.apply(contact, p);
    if (f == 0) start_left = foot_of(r, p, 0);
    EXPECT_LT((foot_of(r, p, 0) - start_left).norm(), 1e-9) << f;
    EXPECT_LT((foot_of(r, p, 1) - foot_of(r, solved, 1)).norm(), 1e-12) << "the free foot is untouched";
    const auto w_lock = skeleton::compute_world(r.skel, p), w_solved = skeleton::compute_world(r.skel, solved);
    const int foot = r.legs[0].foot;
    EXPECT_LT((w_lock[static_cast<size_t>(foot)].block<3, 3>(0, 0) - w_solved[static_cast<size_t>(foot)].block<3, 3>(0, 0))
                  .norm(),
              1e-9);
  }
}

TEST(FootLock, ReleaseBlendsBackOverTheReleaseFrames) {
  const Rig r = demo_rig();
  FootLocker locker(r.skel, r.legs, 4);
  const Vec3 slide(0.05, 0.0, 0.05);
  skeleton::Pose p0 = crouch(r, Vec3::Zero());
  locker.apply({true, true}, p0);
  double previous = 1e9;
  for (int f = 0; f < 6; ++f) {
    skeleton::Pose p = crouch(r, slide);
    const Vec3 solved = foot_of(r, p, 0);
    locker.apply({false, false}, p);
    const double gap = (foot_of(r, p, 0) - solved).norm();
    EXPECT_LT(gap, previous) << f;
    if (f < 4) {
      EXPECT_GT(gap, 1e-4) << f;  // still blending
    } else {
      EXPECT_LT(gap, 1e-12) << f;  // back to the solve after 4 frames
    }
    previous = gap + 1e-15;
  }
}

// Late stance: the body walks on past a planted foot until the straight leg cannot reach it. The
// foot keeps its horizontal place and rises (the heel lifting) instead of being dragged.
TEST(FootLock, AnOutOfReachTargetIsLiftedNotDragged) {
  const Rig r = demo_rig();
  FootLocker locker(r.skel, r.legs, 4);
  skeleton::Pose p0 = crouch(r, Vec3::Zero());
  locker.apply({true, false}, p0);
  const Vec3 planted = foot_of(r, p0, 0);
  const auto rest = skeleton::joint_positions(r.skel, skeleton::rest_pose(r.skel));
  const LegChain& leg = r.legs[0];
  const double reach = (rest[static_cast<size_t>(leg.lower)] - rest[static_cast<size_t>(leg.upper)]).norm() +
                       (rest[static_cast<size_t>(leg.foot)] - rest[static_cast<size_t>(leg.lower)]).norm();
  bool beyond = false;
  for (int f = 1; f <= 20; ++f) {
    skeleton::Pose p = crouch(r, Vec3(0.0, 0.0, 0.02 * f));  // 40 cm forward: out of reach at the end
    const Vec3 hip = skeleton::joint_positions(r.skel, p)[static_cast<size_t>(leg.upper)];
    beyond = beyond || (planted - hip).norm() > reach + 0.01;
    locker.apply({true, false}, p);
    const Vec3 foot = foot_of(r, p, 0);
    EXPECT_LT(Eigen::Vector2d(foot.x() - planted.x(), foot.z() - planted.z()).norm(), 1e-6) << f;
    EXPECT_GE(foot.y(), planted.y() - 1e-9) << f;
    EXPECT_LE((foot - hip).norm(), reach + 1e-6) << f;
  }
  EXPECT_TRUE(beyond) << "the test must take the foot out of reach";
}

// The fade after release adds at most max_release_step_m per frame, however far the lock held
// the foot from its solved place.
TEST(FootLock, ReleaseOfALargeOffsetIsSpreadOverMoreFrames) {
  const Rig r = demo_rig();
  const double cap = 0.004;
  FootLocker locker(r.skel, r.legs, 4, cap);
  skeleton::Pose p0 = crouch(r, Vec3::Zero());
  locker.apply({true, true}, p0);
  const Vec3 slide(0.06, 0.0, 0.06);  // 8.5 cm away: the 4-frame fade would step ~2.5 cm per frame
  Vec3 previous = foot_of(r, p0, 0);
  int frames_off = 0;
  for (int f = 0; f < 60; ++f) {
    skeleton::Pose p = crouch(r, slide);
    const Vec3 solved = foot_of(r, p, 0);
    locker.apply({false, false}, p);
    const Vec3 foot = foot_of(r, p, 0);
    if (f > 0) {
      EXPECT_LE((foot - previous).norm(), cap * 1.05) << f;  // the solved foot stands still
    }
    if ((foot - solved).norm() > 1e-9) frames_off = f + 1;
    previous = foot;
  }
  EXPECT_GT(frames_off, 20);
  EXPECT_LT(frames_off, 40);
}

// A leg held straight (its foot out of reach behind the moving body) released onto a solved leg
// whose knee is bent 50°: the knee's bend catches up at most max_release_bend_step_rad a frame
// faster than the solved knee moves (here it does not move). Without the limit the position fade
// folds it much faster.
TEST(FootLock, TheKneeCatchesUpAtReleaseNoFasterThanItsLimit) {
  const Rig r = demo_rig();
  const double limit = 5.0 * std::numbers::pi / 180.0;
  auto bend = [&](const skeleton::Pose& p) {
    const auto x = skeleton::joint_positions(r.skel, p);
    const LegChain& leg = r.legs[0];
    const Vec3 thigh = x[static_cast<size_t>(leg.lower)] - x[static_cast<size_t>(leg.upper)];
    const Vec3 shin = x[static_cast<size_t>(leg.foot)] - x[static_cast<size_t>(leg.lower)];
    return std::acos(std::clamp(thigh.normalized().dot(shin.normalized()), -1.0, 1.0));
  };
  double fastest[2] = {0.0, 0.0};
  for (int with_limit = 0; with_limit < 2; ++with_limit) {
    FootLocker locker(r.skel, r.legs, 4, 0.0, with_limit ? limit : 0.0);
    skeleton::Pose p0 = crouch(r, Vec3::Zero());
    locker.apply({true, true}, p0);
    const Vec3 away(0.0, 0.0, 0.45);  // the body 45 cm on: the held foot is out of the leg's reach
    skeleton::Pose held = crouch(r, away);
    locker.apply({true, true}, held);
    ASSERT_LT(bend(held), 0.02) << "the held leg must be straight";
    double previous = bend(held), solved = 0.0;
    int frames = 0;
    for (int f = 0; f < 40; ++f) {
      skeleton::Pose p = crouch(r, away);
      solved = bend(p);
      locker.apply({false, false}, p);
      const double now = bend(p);
      fastest[with_limit] = std::max(fastest[with_limit], std::abs(now - previous));
      if (std::abs(now - solved) > 1e-6) frames = f + 1;
      previous = now;
    }
    EXPECT_NEAR(previous, solved, 1e-6);  // released in the end
    if (with_limit) {
      EXPECT_LE(fastest[1], limit + 1e-9);
      EXPECT_GE(frames, static_cast<int>(solved / limit));
    }
  }
  EXPECT_GT(fastest[0], 2.0 * fastest[1]);
  // The knee follows the subject's way: a solved knee straightening (50° → 0° over 10 frames) while
  // the lock's gap closes does not bend the rig's knee.
  FootLocker locker(r.skel, r.legs, 4, 0.0, limit);
  const Vec3 away(0.0, 0.0, 0.45);
  skeleton::Pose p0 = crouch(r, Vec3::Zero());
  locker.apply({true, true}, p0);
  skeleton::Pose held = crouch(r, away);
  locker.apply({true, true}, held);
  double previous = bend(held);
  for (int f = 0; f < 12; ++f) {
    skeleton::Pose p = crouch(r, away);
    const double u = std::min(1.0, f / 10.0);
    for (const LegChain& leg : r.legs)  // unbend the solved knee by u
      p.local[static_cast<size_t>(leg.lower)].rotation =
          r.skel.rest_local(leg.lower).rotation.slerp(1.0 - u, p.local[static_cast<size_t>(leg.lower)].rotation);
    locker.apply({false, false}, p);
    const double now = bend(p);
    EXPECT_LE(now, previous + limit + 1e-9) << f;  // never bends against the subject's way beyond the step
    previous = now;
  }
}

// Contact begins a few centimetres above the floor (anywhere under the entry height): the held
// height eases onto the floor, at most `cap` per frame, and the foot keeps its horizontal place.
// A floor above the foot (a foot dipping through it) lifts it the same way.
TEST(FootLock, TheHeldHeightSettlesOntoTheFloor) {
  const Rig r = demo_rig();
  const double cap = 0.004;
  for (const double drop : {0.03, -0.02}) {
    SCOPED_TRACE(drop);
    FootLocker locker(r.skel, r.legs, 4, cap);
    const skeleton::Pose start = crouch(r, Vec3::Zero());
    const Vec3 landed = foot_of(r, start, 0);
    locker.set_floor(0, landed.y() - drop);  // the right leg's floor stays unknown: held as it landed
    const Vec3 right_landed = foot_of(r, start, 1);
    Vec3 previous = landed;
    int settled_at = -1;
    for (int f = 0; f < 40; ++f) {
      skeleton::Pose p = crouch(r, Vec3(0.002 * f, 0.0, 0.003 * f));  // the body creeps on
      locker.apply({true, true}, p);
      const Vec3 foot = foot_of(r, p, 0);
      EXPECT_LT(Eigen::Vector2d(foot.x() - landed.x(), foot.z() - landed.z()).norm(), 1e-6) << f;
      EXPECT_LE((foot - previous).norm(), cap * (1.0 + 1e-6)) << f;
      const double to_floor = (landed.y() - drop) - foot.y();  // same sign as −drop until on the floor
      EXPECT_LE(to_floor * drop, 1e-12) << "no overshoot, frame " << f;
      EXPECT_LE(std::abs(to_floor), std::abs(drop) + 1e-12) << f;
      if (settled_at < 0 && std::abs(foot.y() - (landed.y() - drop)) < 1e-6) settled_at = f;
      EXPECT_LT((foot_of(r, p, 1) - right_landed).norm(), 1e-9) << f;
      previous = foot;
    }
    // 3 cm at ≤ 4 mm per frame under a smoothstep (steepest slope 1.5): 11 frames and more.
    EXPECT_GE(settled_at, static_cast<int>(1.5 * std::abs(drop) / cap) - 1);
    EXPECT_LT(settled_at, 25);
  }
}

// A floor that moves during a contact (a stream's running estimate), or first arrives after the
// lock began, is taken up by fades: the held foot never steps more than the cap, and a floor that
// goes unknown again leaves the foot where it is.
TEST(FootLock, AFloorThatMovesOrArrivesLateNeverMakesTheFootJump) {
  const Rig r = demo_rig();
  const double cap = 0.004;
  FootLocker locker(r.skel, r.legs, 4, cap);
  const skeleton::Pose start = crouch(r, Vec3::Zero());
  const Vec3 landed = foot_of(r, start, 0);
  Vec3 previous = landed;
  double floor = std::nan("");  // not known at first
  for (int f = 0; f < 80; ++f) {
    if (f == 5) floor = landed.y() - 0.02;   // arrives late
    if (f == 12) floor = landed.y() - 0.05;  // drops 3 cm mid-fade
    if (f == 50) floor = std::nan("");       // unknown again
    locker.set_floor(0, floor);
    skeleton::Pose p = crouch(r, Vec3(0.0, 0.0, 0.001 * f));
    locker.apply({true, false}, p);
    const Vec3 foot = foot_of(r, p, 0);
    EXPECT_LE((foot - previous).norm(), cap * (1.0 + 1e-6)) << f;
    EXPECT_LT(Eigen::Vector2d(foot.x() - landed.x(), foot.z() - landed.z()).norm(), 1e-6) << f;
    if (f < 5) {
      EXPECT_LT(std::abs(foot.y() - landed.y()), 1e-9) << "held as it landed, frame " << f;
    }
    if (f == 49) {
      EXPECT_NEAR(foot.y(), landed.y() - 0.05, 1e-6) << "on the moved floor";
    }
    if (f > 50) {
      EXPECT_LT((foot - previous).norm(), 1e-9) << "an unknown floor leaves the foot, frame " << f;
    }
    previous = foot;
  }
}

TEST(FootLock, LowestFloorIgnoresLegsWithoutOne) {
  const double nan = std::nan("");
  EXPECT_EQ(lowest_floor(std::vector<double>{0.3, 0.1}), 0.1);
  EXPECT_EQ(lowest_floor(std::vector<double>{nan, 0.2}), 0.2);
  EXPECT_EQ(lowest_floor(std::vector<double>{0.2, nan}), 0.2);
  EXPECT_TRUE(std::isnan(lowest_floor(std::vector<double>{nan, nan})));
  EXPECT_TRUE(std::isnan(lowest_floor(std::vector<double>{})));
}

TEST(FootLock, OfflineLockRemovesSlowSkating) {
  const Rig r = demo_rig();
  std::vector<skeleton::Pose> poses;
  std::vector<double> times;
  for (int f = 0; f < 60; ++f) {
    times.push_back(f / 60.0);
    poses.push_back(crouch(r, Vec3(0.0, 0.0, 0.1 * f / 60.0)));  // 10 cm/s of creep
  }
  auto report = lock_feet(r.skel, r.legs, times, poses);
  ASSERT_TRUE(report.ok());
  for (size_t k = 0; k < 2; ++k)
    for (bool c : report->contact[k]) EXPECT_TRUE(c);
  for (int f = 1; f < 60; ++f)
    EXPECT_LT((foot_of(r, poses[static_cast<size_t>(f)], 0) - foot_of(r, poses[0], 0)).norm(), 1e-9) << f;
  std::vector<double> short_times(3);
  EXPECT_EQ(lock_feet(r.skel, r.legs, short_times, poses).error().code, ErrorCode::InvalidArgument);
}

}  // namespace
}  // namespace keyrig::filter
