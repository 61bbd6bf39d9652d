#include "keyrig/pipeline/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "keyrig/filter/depth_gain.hpp"
#include "keyrig/filter/depth_repair.hpp"
#include "keyrig/filter/root_from_feet.hpp"
#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/skeleton/fk.hpp"

namespace keyrig::pipeline {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using keypoints::KeypointClip;

// Point indices of an expression, named points expanded; empty when something is unknown.
std::vector<int> resolve(const keypoints::JointMap& map, const KeypointClip& clip,
                         const keypoints::PointExpr& e) {
  std::vector<int> out;
  std::vector<std::string> stack(e.mean_of.rbegin(), e.mean_of.rend());
  for (int guard = 0; !stack.empty(); ++guard) {
    if (guard > 1000) return {};
    const std::string name = stack.back();
    stack.pop_back();
    if (const int p = clip.find(name); p >= 0) {
      out.push_back(p);
    } else if (auto np = map.named_points.find(name); np != map.named_points.end()) {
      for (auto r = np->second.mean_of.rbegin(); r != np->second.mean_of.rend(); ++r)
        stack.push_back(*r);
    } else {
      return {};
    }
  }
  return out;
}

// Frames [begin, begin + count) of a clip (for per-frame values of whole-clip measures).
KeypointClip slice(const KeypointClip& c, int begin, int count) {
  KeypointClip s;
  s.names = c.names;
  s.fps = c.fps;
  s.source = c.source;
  const auto n = static_cast<size_t>(c.point_count());
  s.times_s.assign(c.times_s.begin() + begin, c.times_s.begin() + begin + count);
  s.positions.assign(
      c.positions.begin() + static_cast<long>(static_cast<size_t>(begin) * n),
      c.positions.begin() + static_cast<long>(static_cast<size_t>(begin + count) * n));
  s.confidence.assign(
      c.confidence.begin() + static_cast<long>(static_cast<size_t>(begin) * n),
      c.confidence.begin() + static_cast<long>(static_cast<size_t>(begin + count) * n));
  return s;
}

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

Result<std::optional<KeypointClip>> keypoints_as_posed(const skeleton::Skeleton& rig,
                                                       std::span<const skeleton::Pose> poses,
                                                       const KeypointClip& input, int root_joint,
                                                       const EvaluateOptions& options) {
  const solve::SolveParams& params = options.params;
  bool move_keypoints = options.root_motion == RootMotion::Feet;
  if (options.root_motion == RootMotion::Default && rig.joint_count() > 0 && !poses.empty()) {
    // Does the animation move across the floor? Its root-most joint, from where it starts.
    const size_t root = root_joint >= 0 ? static_cast<size_t>(root_joint) : 0;
    std::vector<math::Mat4> world(static_cast<size_t>(rig.joint_count()));
    skeleton::compute_world(rig, poses.front().local, world);
    const math::Vec3 start = math::translation_of(world[root]);
    for (const skeleton::Pose& pose : poses) {
      skeleton::compute_world(rig, pose.local, world);
      const math::Vec3 d = math::translation_of(world[root]) - start;
      if (std::hypot(d.x(), d.z()) > 0.01) {
        move_keypoints = true;
        break;
      }
    }
  }
  if (!move_keypoints) return std::optional<KeypointClip>{};
  KeypointClip moved = input;
  {
    // Steps along the depth axis scaled as pose_clip scales them (the gain measured here on the
    // keypoints as read, pose_clip on the cleaned ones).
    const DepthMode depth = resolve_depth(options.depth, input.layout);
    double depth_gain = depth == DepthMode::Scale ? options.depth_scale : 1.0;
    const std::vector<int> parents = layout_point_tree(input);
    if (depth == DepthMode::Auto && !parents.empty()) {
      auto model = filter::calibrate_depth_model(input, parents, {.min_confidence = params.min_confidence, .quantile = 0.6});
      if (!model) return model.error();
      depth_gain = filter::estimate_depth_gain(input, *model, math::Vec3::UnitZ(), params.min_confidence);
    }
    auto travel = filter::add_root_from_feet(moved, {.min_confidence = params.min_confidence},
                                             options.root_motion == RootMotion::Feet, depth_gain);
    if (!travel) return travel.error();
  }
  return std::optional<KeypointClip>(std::move(moved));
}

Result<eval::EvaluationReport> evaluate(const skeleton::Skeleton& rig,
                                        std::span<const skeleton::Pose> poses,
                                        const KeypointClip& input, const EvaluateOptions& options) {
  const solve::SolveParams& params = options.params;
  KEYRIG_TRY_STATUS(params.validate());
  if (static_cast<int>(poses.size()) != input.frame_count())
    return make_error(ErrorCode::InvalidArgument,
                      "expected one pose per keypoint frame (" +
                          std::to_string(input.frame_count()) + "), got " +
                          std::to_string(poses.size()),
                      input.source);
  auto choice = choose_map(rig, input, options.map_path);
  if (!choice) return choice.error();
  const math::Mat3* axes = choice->body_axes ? &*choice->body_axes : nullptr;
  auto plan = solve::compile_plan(rig, choice->map, input.names, axes);
  if (!plan) return plan.error();
  auto moved = keypoints_as_posed(rig, poses, input, plan->root_joint, options);
  if (!moved) return moved.error();
  const KeypointClip& clip = *moved ? **moved : input;
  const double min_conf = params.min_confidence;

  eval::EvaluationReport r;
  r.keypoints = clip.source;
  r.map = choice->description;
  r.frame_count = clip.frame_count();
  r.fps = clip.fps;
  r.times_s = clip.times_s;
  r.min_confidence = min_conf;
  const auto frames = static_cast<size_t>(clip.frame_count());

  // Direction error per reference.
  const eval::DirectionErrors dir = eval::direction_errors(rig, *plan, clip, poses, min_conf);
  std::vector<double> medians;
  for (size_t k = 0; k < dir.refs.size(); ++k) {
    std::vector<double> v(frames);
    for (size_t f = 0; f < frames; ++f) v[f] = dir.at(static_cast<int>(f), static_cast<int>(k));
    eval::ReferenceReport rr{dir.labels[k], rig.name(dir.joints[k]), eval::summarize(v)};
    if (rr.error_deg.count > 0) medians.push_back(rr.error_deg.median);
    r.references.push_back(std::move(rr));
  }
  r.direction_deg = eval::summarize(dir.error_deg);
  r.per_reference_median_deg = eval::summarize(medians);
  r.frame_direction_mean_deg.assign(frames, kNaN);
  r.frame_direction_max_deg.assign(frames, kNaN);
  for (size_t f = 0; f < frames && !dir.refs.empty(); ++f) {
    const eval::Summary s = eval::summarize(
        std::span<const double>(dir.error_deg).subspan(f * dir.refs.size(), dir.refs.size()));
    r.frame_direction_mean_deg[f] = s.mean;
    r.frame_direction_max_deg[f] = s.max;
  }

  // Positions: joints with a point, as two clips of the same shape (rig metres).
  r.root_scale = solve::estimate_root_scale(*plan, clip, params);
  std::vector<int> pos_joints;
  std::vector<std::vector<int>> pos_points;
  for (const auto& jm : choice->map.joints) {
    if (!jm.point) continue;
    const int j = rig.find(jm.joint);
    std::vector<int> pts = resolve(choice->map, clip, *jm.point);
    if (j < 0 || pts.empty()) continue;
    pos_joints.push_back(j);
    pos_points.push_back(std::move(pts));
  }
  // Skeleton order, so that parents come first.
  std::vector<size_t> order(pos_joints.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return pos_joints[a] < pos_joints[b]; });
  {
    std::vector<int> pj;
    std::vector<std::vector<int>> pp;
    for (size_t i : order) pj.push_back(pos_joints[i]), pp.push_back(pos_points[i]);
    pos_joints = std::move(pj);
    pos_points = std::move(pp);
  }
  r.position_joints = static_cast<int>(pos_joints.size());
  KeypointClip est, ref;
  for (int j : pos_joints) est.names.push_back(rig.name(j));
  ref.names = est.names;
  est.fps = ref.fps = clip.fps;
  est.times_s = ref.times_s = clip.times_s;
  est.source = "animated rig";
  ref.source = clip.source;
  std::vector<math::Mat4> world(static_cast<size_t>(rig.joint_count()));
  for (size_t f = 0; f < frames; ++f) {
    skeleton::compute_world(rig, poses[f].local, world);
    for (size_t i = 0; i < pos_joints.size(); ++i) {
      est.positions.push_back(math::translation_of(world[static_cast<size_t>(pos_joints[i])]));
      est.confidence.push_back(1.0f);
      math::Vec3 p = math::Vec3::Zero();
      float c = 1.0f;
      for (int q : pos_points[i]) {
        p += clip.position(static_cast<int>(f), q);
        c = std::min(c, clip.conf(static_cast<int>(f), q));
      }
      ref.positions.push_back(r.root_scale * p / static_cast<double>(pos_points[i].size()));
      ref.confidence.push_back(c);
    }
  }
  if (!pos_joints.empty()) {
    auto m = eval::mpjpe(est, ref, {}, min_conf);
    if (!m) return m.error();
    r.mpjpe_m = *m;
    auto pa = eval::procrustes_mpjpe(est, ref, {}, min_conf);
    if (!pa) return pa.error();
    r.pa_mpjpe_m = *pa;
    r.frame_mpjpe_m.assign(frames, kNaN);
    r.frame_pa_mpjpe_m.assign(frames, kNaN);
    for (size_t f = 0; f < frames; ++f) {
      const KeypointClip e1 = slice(est, static_cast<int>(f), 1),
                         r1 = slice(ref, static_cast<int>(f), 1);
      if (auto v = eval::mpjpe(e1, r1, {}, min_conf); v && v->count > 0)
        r.frame_mpjpe_m[f] = v->value;
      if (auto v = eval::procrustes_mpjpe(e1, r1, {}, min_conf); v && v->count > 0)
        r.frame_pa_mpjpe_m[f] = v->value;
    }
  }

  // Bones between position joints: each joint and its nearest ancestor with a point.
  std::vector<std::pair<int, int>> bones;
  for (size_t b = 0; b < pos_joints.size(); ++b)
    for (int a = rig.parent(pos_joints[b]); a >= 0; a = rig.parent(a)) {
      const auto it = std::find(pos_joints.begin(), pos_joints.end(), a);
      if (it == pos_joints.end()) continue;
      bones.emplace_back(static_cast<int>(it - pos_joints.begin()), static_cast<int>(b));
      break;
    }
  r.input_bone_length_drift = eval::bone_length_drift(ref, bones, min_conf);
  double mismatch = 0.0;
  int mismatch_count = 0;
  for (const auto& [a, b] : bones) {
    const double rig_len =
        (math::translation_of(
             rig.rest_world()[static_cast<size_t>(pos_joints[static_cast<size_t>(a)])]) -
         math::translation_of(
             rig.rest_world()[static_cast<size_t>(pos_joints[static_cast<size_t>(b)])]))
            .norm();
    std::vector<double> lengths;
    for (int f = 0; f < ref.frame_count(); ++f)
      if (ref.conf(f, a) >= min_conf && ref.conf(f, b) >= min_conf)
        lengths.push_back((ref.position(f, a) - ref.position(f, b)).norm());
    const double subject = median(lengths);
    if (!(subject > 1e-9) || !(rig_len > 1e-9)) continue;
    mismatch += std::abs(rig_len / subject - 1.0);
    ++mismatch_count;
  }
  r.proportion_mismatch = mismatch_count ? mismatch / mismatch_count : 0.0;
  r.positions_comparable = r.position_joints >= 3 && r.proportion_mismatch <= 0.10;
  if (r.position_joints < 3)
    r.position_note = "fewer than 3 joints have a keypoint: positions are not compared";
  else if (!r.positions_comparable)
    r.position_note =
        "rig and subject bone lengths differ by " +
        std::to_string(int(std::lround(100 * r.proportion_mismatch))) +
        "% on average: MPJPE and PA-MPJPE mostly measure proportions; use the direction error";
  else
    r.position_note = "rig and subject proportions agree within 10%: MPJPE is comparable";

  // Jitter, whole clip and per frame (second differences around each frame).
  r.input_jitter_mps2 = eval::jitter(ref, {}, min_conf);
  r.output_jitter_mps2 = eval::jitter(est, {}, min_conf);
  r.frame_input_jitter_mps2.assign(frames, kNaN);
  r.frame_output_jitter_mps2.assign(frames, kNaN);
  for (size_t f = 1; f + 1 < frames; ++f) {
    const auto b = static_cast<int>(f) - 1;
    if (auto v = eval::jitter(slice(ref, b, 3), {}, min_conf); v.count > 0)
      r.frame_input_jitter_mps2[f] = v.value;
    if (auto v = eval::jitter(slice(est, b, 3), {}, min_conf); v.count > 0)
      r.frame_output_jitter_mps2[f] = v.value;
  }

  // Feet of a humanoid rig, when they have points.
  for (keypoints::HumanBone hb :
       {keypoints::HumanBone::LeftFoot, keypoints::HumanBone::RightFoot}) {
    const int j = choice->match[hb];
    const auto it = std::find(pos_joints.begin(), pos_joints.end(), j);
    if (j < 0 || it == pos_joints.end()) continue;
    const int p = static_cast<int>(it - pos_joints.begin());
    eval::FootReport fr;
    fr.name = rig.name(j);
    const std::vector<bool> ci = eval::contact_frames(ref, p, 0.05, 0.3, min_conf);
    const std::vector<bool> co = eval::contact_frames(est, p, 0.05, 0.3, min_conf);
    fr.input_contact_frames = static_cast<int>(std::count(ci.begin(), ci.end(), true));
    fr.output_contact_frames = static_cast<int>(std::count(co.begin(), co.end(), true));
    if (auto s = eval::foot_skating(ref, p, ci, min_conf)) fr.input = *s;
    if (auto s = eval::foot_skating(est, p, co, min_conf)) fr.output = *s;
    r.feet.push_back(std::move(fr));
  }

  // Frames held: the solver's own report, frame by frame.
  solve::SolveWorkspace ws(rig);
  skeleton::Pose scratch = skeleton::rest_pose(rig);
  r.driven_joints = static_cast<int>(plan->driven_joints.size());
  r.frame_held_joints.assign(frames, 0);
  for (size_t f = 0; f < frames; ++f) {
    const auto n = static_cast<size_t>(clip.point_count());
    const solve::FrameReport fr =
        solve::solve_frame(rig, *plan, params, r.root_scale,
                           std::span<const math::Vec3>(clip.positions).subspan(f * n, n),
                           std::span<const float>(clip.confidence).subspan(f * n, n), ws, scratch);
    r.frame_held_joints[f] = fr.held;
    r.held_joint_frames += fr.held;
    if (fr.held > 0) ++r.frames_with_held_joints;
  }
  return r;
}

Result<double> keypoint_root_scale(const skeleton::Skeleton& rig, const KeypointClip& clip,
                                   const solve::SolveParams& params, const std::string& map_path, int* root_joint) {
  KEYRIG_TRY_STATUS(params.validate());
  auto choice = choose_map(rig, clip, map_path);
  if (!choice) return choice.error();
  const math::Mat3* axes = choice->body_axes ? &*choice->body_axes : nullptr;
  auto plan = solve::compile_plan(rig, choice->map, clip.names, axes);
  if (!plan) return plan.error();
  if (root_joint) *root_joint = plan->root_joint;
  return solve::estimate_root_scale(*plan, clip, params);
}

}  // namespace keyrig::pipeline
